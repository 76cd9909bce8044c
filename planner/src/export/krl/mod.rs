//! The KRL program for a KR C4: `NAME.src`/`NAME.dat` and its modules `NAME_Mnn.src`/`.dat`,
//! whose motion is the checked path.
//!
//! - Approach and retreat lines are `LIN` motions to E6POS points (TCP in `$BASE`, with the
//!   Status and Turn of the planned configuration, so the controller keeps it); transfers
//!   are `PTP` motions to E6AXIS points (degrees).
//! - `$BASE` is the cell's `robot.base_pose` (so that, with the controller's `$ROBROOT` set to
//!   the same pose, `$BASE` is the robot's base frame the cell is described in); `$TOOL` the
//!   cell's TCP in KUKA's FLANGE frame (x out of the flange: tool0 = FLANGE · Ry(90°), the
//!   ROS-Industrial convention); `$LOAD` the cell's `krl.payload`, by default the gripper's
//!   assumed mass halfway to the TCP plus the heaviest disc at the TCP.
//! - Speeds from the plan: `$VEL_AXIS` of each PTP is the planned peak speed of its segment in
//!   % of the axis limit (the controller's own limits are the published ones, so these
//!   percentages mean the same to both); `$VEL.CP` of each LIN the cell's `line_speed` [m/s],
//!   lower inside a speed zone the line passes. `$ACC.CP` is the cell's `line_acceleration`
//!   [m/s²] (an absolute value). `$ACC_AXIS` is left at the controller's `BAS(#INITMOV)`
//!   value: KUKA publishes no axis acceleration, so a percentage of one would mean
//!   something different to the controller than to the plan. The controller times every
//!   motion itself: the program's cycle time is not the planned one (stream
//!   `trajectory.csv` over RSI for that); its PATH is the one checked here.
//! - Approximation only where checked ([`check`]): a corner the plan passes without stopping
//!   is written `C_PTP` (`krl.cptp`) between two PTP motions or `C_DIS` (`krl.cdis`) at the
//!   top of a retreat; the program is written, read back ([`reader`]), and its motion
//!   modelled and checked; a corner whose region is not proven free gets half, a quarter,
//!   then an exact stop. The top of an approach (a PTP into a LIN) is an exact stop: the
//!   published data bound the blend on the line's side by nothing smaller than half the
//!   line, and that region reaches the bar (the check refused most such corners).
//! - Structure: `BAS(#INITMOV, 0)`, the settings, a first PTP from wherever the robot stands
//!   to HOME (`krl.home`, by default the plan's first configuration: that PTP is the only
//!   motion not checked, start near HOME), then one call per module of at most
//!   `krl.max_motion_lines` motions; modules end at a gripper step where they can, else
//!   with an exact stop. The gripper is `$OUT[krl.gripper_output]` (TRUE closes), followed
//!   by `WAIT FOR` the feedback input with a `$TIMER` timeout that halts the program, or by
//!   `WAIT SEC` the dwell.

pub mod check;
pub mod program;
pub mod reader;
mod region;
pub mod segments;
pub mod settings;
pub mod writer;

use nalgebra::Vector3;
use serde::Serialize;

use self::program::{Approx, Frame, Load, Program, Step, Target, Wait};
use super::{GripperAction, KrlStep, PlanOutput};

/// Halvings of an approximation tried before an exact stop.
const HALVINGS: usize = 2;

/// The figures of the KRL program.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct KrlSummary {
    /// The main program's name.
    pub name: String,
    /// Modules called from it.
    pub modules: usize,
    /// Motion instructions (HOME's not counted).
    pub motions: usize,
    /// Corners the plan passes that the program approximates, as checked.
    pub corners_approximated: usize,
    /// Of the corners the plan passes, those written smaller or as exact stops because the
    /// check did not prove the approximation free.
    pub corners_reduced: usize,
    /// The program's own least clearance (the model's motion) \[m\].
    pub least_clearance: f64,
    /// Its two bodies.
    pub least_clearance_bodies: [String; 2],
    /// The largest distance of a LIN's TCP (or a line's PTP segment's) from its vertical \[m\].
    pub max_line_deviation: f64,
    /// Vertical lines written as PTP segments along the line because a LIN would change the
    /// configuration, which the controller cannot.
    pub lines_as_ptp: usize,
}

/// The files and figures of the KRL program.
#[derive(Debug, Clone, PartialEq)]
pub struct KrlProgram {
    /// File name and text, the main program first.
    pub files: Vec<(String, String)>,
    /// The figures.
    pub summary: KrlSummary,
}

/// Why no KRL program was written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum KrlError {
    /// The robot could not be loaded.
    #[error("robot for the KRL program")]
    Plan(#[from] crate::pipeline::PlanError),
    /// The robot's geometry does not define KUKA's Status and Turn.
    #[error("the robot's Status and Turn")]
    Robot(#[from] robots::RobotError),
    /// The settings or a name are not allowed.
    #[error("KRL settings")]
    Settings(#[from] settings::KrlSettingsError),
    /// The written text does not read back (a bug of the writer).
    #[error("the written KRL does not read back")]
    Read(#[from] reader::ReadError),
    /// The program's motion is not safe even with exact stops.
    #[error("the KRL program's motion fails its check")]
    Check(#[from] check::CheckError),
    /// The plan's steps are not the pattern the exporter knows.
    #[error("the plan's KRL steps: {0}")]
    Steps(String),
}

/// One motion as built from the plan, before it is written.
struct Planned {
    step: Step,
    /// What the plan allows: the corner is passed.
    wanted: Approx,
    /// The plan's step (index in `PlanOutput::krl`) it comes from.
    source: usize,
}

fn zone_speed(cell: &crate::cell::Cell, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let mut v = cell.motion.line_speed;
    for z in &cell.speed_zones {
        let inside = (0..=20).any(|k| {
            let p = a + (b - a) * (k as f64 / 20.0);
            (0..3).all(|i| (p[i] - z.center[i]).abs() <= z.size[i] / 2.0)
        });
        if inside {
            v = v.min(z.max_speed);
        }
    }
    v
}

/// The program's steps from the plan's: a step right before or after a gripper step is a line
/// (it must be vertical: its ends' TCPs one above the other), written LIN to an E6POS point,
/// or, where `as_ptp` says so for its index, as PTP segments along it ([`segments`]); every
/// other is a PTP.
fn planned_steps(
    plan: &PlanOutput,
    robot: &robots::Robot,
    as_ptp: &dyn Fn(usize) -> bool,
) -> Result<Vec<Planned>, KrlError> {
    let cell = &plan.cell;
    let k = &cell.krl;
    let status = robots::KukaStatus::of(robot)?;
    let base = cell.robot.base_pose.to_isometry();
    let mut out = Vec::new();
    let mut prev: Option<crate::export::Joints> = None;
    let n = plan.krl.len();
    for (i, s) in plan.krl.iter().enumerate() {
        match s {
            KrlStep::Ptp {
                target,
                approximate,
                vel_axis,
                ..
            } => {
                let near_gripper = |j: Option<usize>| {
                    j.and_then(|j| plan.krl.get(j))
                        .is_some_and(|s| matches!(s, KrlStep::Gripper { .. }))
                };
                let lin = near_gripper(Some(i + 1)) || near_gripper(i.checked_sub(1));
                let last = i + 1 == n
                    || plan.krl[i + 1..]
                        .iter()
                        .all(|s| !matches!(s, KrlStep::Ptp { .. }));
                let step = if lin {
                    let from = prev.ok_or_else(|| steps_error("a line with no start"))?;
                    let (a, b) = (robot.tcp_pose(&from), robot.tcp_pose(target));
                    let (ta, tb) = (a.translation.vector, b.translation.vector);
                    if (ta.x - tb.x).hypot(ta.y - tb.y) > 1e-4 {
                        return Err(steps_error("a line that is not vertical"));
                    }
                    if as_ptp(i) {
                        let chain = segments::split_line(robot, &from, target)
                            .map_err(|e| KrlError::Steps(format!("a line as PTP segments: {e}")))?;
                        for q in chain {
                            out.push(Planned {
                                step: Step::Move {
                                    lin: false,
                                    on_line: true,
                                    target: Target::Axis(robot.kuka_axes.to_kuka_deg(&q)),
                                    approx: Approx::Exact,
                                    vel_axis: vel_axis.map(|v| f64::from(v).max(1.0)),
                                    vel_cp: 0.0,
                                },
                                wanted: Approx::Exact,
                                source: i,
                            });
                        }
                        prev = Some(*target);
                        continue;
                    }
                    let (st, tu) = status.status_turn(robot, target);
                    Step::Move {
                        lin: true,
                        on_line: false,
                        target: Target::Pos {
                            frame: Frame::from_isometry(&(base.inverse() * base * b)),
                            s: u32::from(st),
                            t: u32::from(tu),
                        },
                        approx: Approx::Exact,
                        vel_axis: [0.0; 6],
                        vel_cp: zone_speed(cell, &ta, &tb),
                    }
                } else {
                    Step::Move {
                        lin: false,
                        on_line: false,
                        target: Target::Axis(robot.kuka_axes.to_kuka_deg(target)),
                        approx: Approx::Exact,
                        vel_axis: vel_axis.map(f64::from),
                        vel_cp: 0.0,
                    }
                };
                // the top of an approach: KUKA bounds the blend of a PTP into a LIN on the LIN's
                // side by nothing smaller than half the line, a region that reaches down to the
                // bar: an exact stop (see the module docs)
                let into_line = !lin && near_gripper(Some(i + 2)) && !near_gripper(Some(i + 1));
                let wanted = match (*approximate && !last && !into_line, lin) {
                    (false, _) => Approx::Exact,
                    (true, false) => Approx::Ptp(k.cptp),
                    (true, true) => Approx::Dis(k.cdis * 1e3),
                };
                out.push(Planned {
                    step,
                    wanted,
                    source: i,
                });
                prev = Some(*target);
            }
            KrlStep::Gripper { action, dwell, .. } => {
                let close = *action == GripperAction::Close;
                let input = if close { k.closed_input } else { k.open_input };
                let wait = match input {
                    Some(input) => Wait::Input {
                        input,
                        timeout: k.input_timeout,
                        timer: k.timer,
                    },
                    None => Wait::Sec(*dwell),
                };
                out.push(Planned {
                    step: Step::Gripper {
                        output: k.gripper_output,
                        close,
                        wait,
                    },
                    wanted: Approx::Exact,
                    source: i,
                });
            }
        }
    }
    Ok(out)
}

fn steps_error(what: &str) -> KrlError {
    KrlError::Steps(what.into())
}

/// Splits the steps into modules of at most `max` motions: at the last gripper step where
/// one is in the module, else after an exact stop.
fn split(steps: Vec<Planned>, max: usize) -> Vec<Vec<Planned>> {
    let mut modules = Vec::new();
    let mut cur: Vec<Planned> = Vec::new();
    let moves = |v: &[Planned]| {
        v.iter()
            .filter(|p| matches!(p.step, Step::Move { .. }))
            .count()
    };
    for p in steps {
        if matches!(p.step, Step::Move { .. }) && moves(&cur) >= max {
            match cur
                .iter()
                .rposition(|p| matches!(p.step, Step::Gripper { .. }))
            {
                Some(g) => {
                    let tail = cur.split_off(g + 1);
                    modules.push(cur);
                    cur = tail;
                }
                None => {
                    if let Some(last) = cur.last_mut() {
                        last.wanted = Approx::Exact;
                    }
                    modules.push(std::mem::take(&mut cur));
                }
            }
        }
        cur.push(p);
    }
    if !cur.is_empty() {
        modules.push(cur);
    }
    modules
}

/// The steps of a module with the approximation of each at its level.
fn with_levels(steps: &[Planned], levels: &[usize]) -> Vec<Step> {
    steps
        .iter()
        .zip(levels)
        .map(|(p, &l)| match &p.step {
            Step::Move {
                lin,
                on_line,
                target,
                vel_axis,
                vel_cp,
                ..
            } => Step::Move {
                lin: *lin,
                on_line: *on_line,
                target: *target,
                approx: with_level(p.wanted, l),
                vel_axis: *vel_axis,
                vel_cp: *vel_cp,
            },
            other => other.clone(),
        })
        .collect()
}

fn with_level(wanted: Approx, level: usize) -> Approx {
    let f = 0.5f64.powi(level as i32);
    match wanted {
        _ if level > HALVINGS => Approx::Exact,
        Approx::Exact => Approx::Exact,
        Approx::Ptp(c) => Approx::Ptp((c * f).round().max(1.0)),
        Approx::Dis(d) => Approx::Dis(((d * f) * 100.0).round() / 100.0),
    }
}

/// Checks, before any planning, that a KRL program can be written for `cell`: its KRL settings
/// and names, and a robot whose geometry defines KUKA's Status and Turn (a robot that does not
/// load is left to the planner to report).
///
/// # Errors
/// [`KrlError::Settings`], [`KrlError::Robot`] naming the robot and what its geometry lacks.
pub fn precheck(cell: &crate::cell::Cell) -> Result<(), KrlError> {
    cell.krl.validate(cell)?;
    if let Ok(robot) = crate::pipeline::robot_for(cell) {
        robots::KukaStatus::of(&robot)?;
    }
    Ok(())
}

/// The KRL program of `plan`: built from the plan's steps, written, read back and checked;
/// the corners the check does not prove are reduced until it does.
///
/// # Errors
/// [`KrlError`]: a setting or name not allowed, the robot, or a motion that fails its check
/// with exact stops too.
pub fn from_plan(plan: &PlanOutput) -> Result<KrlProgram, KrlError> {
    build(plan, false)
}

/// [`from_plan`], with every line written as PTP segments when `all_lines_as_ptp`; else only
/// those whose LIN the check finds the controller cannot run.
fn build(plan: &PlanOutput, all_lines_as_ptp: bool) -> Result<KrlProgram, KrlError> {
    let cell = &plan.cell;
    cell.krl.validate(cell)?;
    let robot = crate::pipeline::robot_for(cell)?;
    let mut as_ptp = std::collections::BTreeSet::new();
    loop {
        let steps = planned_steps(plan, &robot, &|i| all_lines_as_ptp || as_ptp.contains(&i))?;
        let lines_as_ptp = {
            let mut s: Vec<usize> = steps
                .iter()
                .filter(|p| matches!(p.step, Step::Move { on_line: true, .. }))
                .map(|p| p.source)
                .collect();
            s.dedup();
            s.len()
        };
        let modules = split(steps, cell.krl.max_motion_lines);
        match checked(plan, &robot, &modules, lines_as_ptp) {
            Err(KrlError::Check(check::CheckError::Line {
                module,
                point,
                reason,
            })) => {
                // the LIN the controller cannot run: that line as PTP segments
                let source = modules.iter().enumerate().find_map(|(m, steps)| {
                    (writer::module_name(&cell.krl.name, m) == module).then(|| {
                        steps
                            .iter()
                            .filter(|p| matches!(p.step, Step::Move { .. }))
                            .nth(point - 1)
                            .map(|p| p.source)
                    })?
                });
                match source {
                    Some(i) if as_ptp.insert(i) => {}
                    _ => {
                        return Err(KrlError::Check(check::CheckError::Line {
                            module,
                            point,
                            reason,
                        }))
                    }
                }
            }
            other => return other,
        }
    }
}

/// The program of the modules' steps: written, read back and checked, the corners the check
/// does not prove reduced until it does.
fn checked(
    plan: &PlanOutput,
    robot: &robots::Robot,
    modules: &[Vec<Planned>],
    lines_as_ptp: usize,
) -> Result<KrlProgram, KrlError> {
    let cell = &plan.cell;
    let name = cell.krl.name.clone();
    let first = modules
        .iter()
        .flatten()
        .find_map(|p| match p.step {
            Step::Move {
                target: Target::Axis(q),
                ..
            } => Some(q),
            _ => None,
        })
        .ok_or_else(|| steps_error("no motion"))?;
    let tcp = robot.tool.tcp;
    let payload = cell.krl.payload(cell, tcp.translation.vector.norm());
    let f = check::flange_to_tool0();
    let com = f * nalgebra::Point3::from(Vector3::from(payload.center_of_mass));
    let j = f.rotation * Vector3::from(payload.inertia);
    let mut program = Program {
        name: name.clone(),
        base: Frame::from_isometry(&cell.robot.base_pose.to_isometry()),
        tool: Frame::from_isometry(&(f * tcp)),
        load: Load {
            mass: payload.mass,
            center: Frame {
                xyz: [com.x * 1e3, com.y * 1e3, com.z * 1e3],
                abc: [0.0; 3],
            },
            inertia: [j.x.abs(), j.y.abs(), j.z.abs()],
        },
        acc_cp: cell.motion.line_acceleration,
        home: cell
            .krl
            .home
            .map(|h| robot.kuka_axes.to_kuka_deg(&h))
            .unwrap_or(first),
        home_vel: 20.0,
        modules: Vec::new(),
    };
    let mut levels: Vec<Vec<usize>> = modules.iter().map(|m| vec![0; m.len()]).collect();
    let mut reduced = 0;
    let mut first: Option<check::CheckReport> = None;
    let mut recheck: Vec<(usize, usize)> = Vec::new();
    // the files last checked and what they read as (a module whose text did not change
    // reads as before)
    let mut last: Option<(Vec<(String, String)>, Program)> = None;
    let (approximated, checked_files, checked_program) = loop {
        program.modules = modules
            .iter()
            .enumerate()
            .map(|(m, steps)| {
                (
                    writer::module_name(&name, m),
                    with_levels(steps, &levels[m]),
                )
            })
            .collect();
        let files = writer::render(&program, &[]);
        let before = last.as_ref().map(|(f, p)| (f.as_slice(), p));
        let read = reader::read_reusing(&files, &name, before)?;
        let scope = match first {
            None => check::Scope::All,
            Some(_) => check::Scope::Corners(&recheck),
        };
        let report = check::check(&read, robot, cell, scope)?;
        let failed = report.failed.clone();
        let approximated = report.approximated;
        first.get_or_insert(report);
        if failed.is_empty() {
            break (approximated, files, read);
        }
        last = Some((files, read));
        recheck.clear();
        for (m, k, exact) in failed {
            if levels[m][k] == 0 {
                reduced += 1;
            }
            levels[m][k] = if exact {
                HALVINGS + 1
            } else {
                levels[m][k] + 1
            };
            if levels[m][k] <= HALVINGS {
                recheck.push((m, k));
            }
        }
    };
    // the motions' figures come from the first, full check (the same points throughout)
    let full = first.ok_or_else(|| steps_error("not checked"))?;
    let summary = KrlSummary {
        name: name.clone(),
        modules: program.modules.len(),
        motions: program
            .steps()
            .filter(|s| matches!(s, Step::Move { .. }))
            .count(),
        corners_approximated: approximated,
        corners_reduced: reduced,
        least_clearance: full.least_clearance,
        least_clearance_bodies: [full.least_pair.0, full.least_pair.1],
        max_line_deviation: full.max_line_deviation,
        lines_as_ptp,
    };
    let header = header_lines(plan, &summary);
    let files = with_header(&program, &header, &checked_files, &checked_program)?;
    Ok(KrlProgram { files, summary })
}

/// The files of `program` with `header`: the main program with it, and the modules as
/// checked (`checked`, read as `read`; the header is in the main program only), read back:
/// what the files say is what was checked (the header is comments only).
fn with_header(
    program: &Program,
    header: &[String],
    checked: &[(String, String)],
    read: &Program,
) -> Result<Vec<(String, String)>, KrlError> {
    let mut files = writer::render_main(program, header);
    files.extend(checked[2..].iter().cloned());
    // the modules' text is the text checked: they read as they did
    if reader::read_reusing(&files, &program.name, Some((checked, read)))? != *read {
        return Err(steps_error("the header changed the program"));
    }
    Ok(files)
}

/// The comment lines at the top of the main program.
fn header_lines(plan: &PlanOutput, k: &KrlSummary) -> Vec<String> {
    let s = &plan.summary;
    let c = &plan.cell.krl;
    let mut h = vec![
        format!(
            "Towers of Hanoi, {} discs, {} moves: generated by `tamp plan`.",
            s.discs, s.moves
        ),
        format!(
            "{} motions in {} modules; {} corners approximated (checked), {} reduced by the check.",
            k.motions, k.modules, k.corners_approximated, k.corners_reduced
        ),
        format!(
            "Checked motion (PTP joint-linear, LIN Cartesian, corners as regions): least clearance {:.1} mm ({} - {}).",
            k.least_clearance * 1e3,
            k.least_clearance_bodies[0],
            k.least_clearance_bodies[1]
        ),
        format!(
            "{} vertical lines as PTP segments to XL points (a LIN would change the configuration); lines within {:.3} mm.",
            k.lines_as_ptp,
            k.max_line_deviation * 1e3
        ),
        "Set $ROBROOT to the cell's robot.base_pose: $BASE below is that pose, the E6POS points".into(),
        "are in the robot's base frame. $TOOL is the TCP in FLANGE (x out of the flange).".into(),
        "Speeds from the plan ($VEL_AXIS % of the axis limits, $VEL.CP m/s); $ACC_AXIS is the".into(),
        "controller's (KUKA publishes no axis acceleration). The controller times the motions".into(),
        format!(
            "itself: planned cycle {:.3} s is that of trajectory.csv streamed over RSI.",
            s.cycle_time
        ),
        format!(
            "The first PTP goes to HOME from wherever the robot stands: start near HOME."
        ),
    ];
    h.push(match (c.closed_input, c.open_input) {
        (None, None) => format!(
            "Gripper: $OUT[{}] TRUE closes, FALSE opens; WAIT SEC = dwell.",
            c.gripper_output
        ),
        (a, b) => format!(
            "Gripper: $OUT[{}] TRUE closes, FALSE opens; closed input {}, open input {} (HALT after {:.1} s).",
            c.gripper_output,
            a.map_or("none".into(), |i| format!("$IN[{i}]")),
            b.map_or("none".into(), |i| format!("$IN[{i}]")),
            c.input_timeout
        ),
    });
    for z in &plan.cell.speed_zones {
        let lo: Vec<String> = (0..3)
            .map(|i| format!("{:.1}", 1e3 * (z.center[i] - z.size[i] / 2.0)))
            .collect();
        let hi: Vec<String> = (0..3)
            .map(|i| format!("{:.1}", 1e3 * (z.center[i] + z.size[i] / 2.0)))
            .collect();
        h.push(format!(
            "Speed zone {}: TCP at most {:.0} mm/s in X {} ... {}, Y {} ... {}, Z {} ... {} mm",
            z.name,
            1e3 * z.max_speed,
            lo[0],
            hi[0],
            lo[1],
            hi[1],
            lo[2],
            hi[2]
        ));
        h.push("  (robot base frame); configure it in the safety controller too.".into());
    }
    h
}

#[cfg(test)]
mod tests;

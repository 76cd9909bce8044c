//! The thin layer between the bindings and the planner library: every path into `planner`,
//! `motion`, `robots` and `kinematics` that the bindings use is here, in plain Rust types, so
//! that a move inside the library is a change of a few lines in this file only.

use std::path::Path;

use kinematics::IkSolutions;
use nalgebra::Isometry3;

pub use planner::cell::{Cell, CellError};
pub use planner::export::{ExportError, PlanOutput};
pub use planner::pipeline::PlanError;
pub use planner::reach::ReachError;

/// The joint values of one configuration \[rad\].
pub use kinematics::Joints;

/// A finished plan: what the exporters write, and motion in the loop's report as JSON.
pub struct Planned {
    /// The plan's samples, events, cell, summary, scene.
    pub output: PlanOutput,
    /// Motion in the loop's report (`None` for rules-only, fewest moves).
    pub in_the_loop: Option<serde_json::Value>,
}

/// The plan options by name: `timing` (`optimised`, `blended`, `stops`), `feasibility` (`rules`,
/// `motion`), `task_costs` (`moves`, `time`). `Err` names the option and what it accepts.
pub fn plan_options(
    discs: Option<usize>,
    timing: &str,
    feasibility: &str,
    task_costs: &str,
) -> Result<planner::pipeline::PlanOptions, String> {
    use planner::feasibility::Feasibility;
    use planner::pipeline::TimingMode;
    let bad = |name: &str, value: &str, expected: &str| {
        format!("{name} = {value:?}: expected {expected}")
    };
    Ok(planner::pipeline::PlanOptions {
        discs,
        timing: match timing {
            "optimised" => TimingMode::Optimised,
            "blended" => TimingMode::Blended,
            "stops" => TimingMode::Stops,
            _ => {
                return Err(bad(
                    "timing",
                    timing,
                    "\"optimised\", \"blended\" or \"stops\"",
                ))
            }
        },
        feasibility: match feasibility {
            "rules" => Feasibility::Rules,
            "motion" => Feasibility::Motion,
            _ => return Err(bad("feasibility", feasibility, "\"rules\" or \"motion\"")),
        },
        task_costs: task_costs_by_name(task_costs)
            .ok_or_else(|| bad("task_costs", task_costs, "\"moves\" or \"time\""))?,
    })
}

fn task_costs_by_name(name: &str) -> Option<planner::feasibility::TaskCosts> {
    use planner::feasibility::TaskCosts;
    match name {
        "moves" => Some(TaskCosts::Moves),
        "time" => Some(TaskCosts::Time),
        _ => None,
    }
}

/// Plans the cell (`tamp plan`).
pub fn plan(cell: &Cell, options: &planner::pipeline::PlanOptions) -> Result<Planned, PlanError> {
    let plan = planner::pipeline::plan(cell, options)?;
    Ok(Planned {
        in_the_loop: plan
            .in_the_loop
            .as_ref()
            .and_then(|r| serde_json::to_value(r).ok()),
        output: plan.output,
    })
}

/// Writes every file `tamp plan` writes into `dir` (replaced whole), with `report.html` when
/// `report` is set.
pub fn write(dir: &Path, output: &PlanOutput, report: bool) -> Result<(), String> {
    let chain = |e: &dyn std::error::Error| planner::error_chain(e);
    planner::export::write_all(dir, output, None).map_err(|e| chain(&e))?;
    if report {
        let robot = planner::pipeline::robot_for(&output.cell).map_err(|e| chain(&e))?;
        let input =
            planner::report::from_plan(output, &robot, &planner::report::ReportOptions::default())
                .map_err(|e| chain(&e))?;
        planner::report::write(&dir.join("report.html"), &input).map_err(|e| chain(&e))?;
    }
    Ok(())
}

/// The text of `trajectory.json`.
pub fn trajectory_json(output: &PlanOutput) -> String {
    planner::export::json::render(output)
}

/// The ROS 2 `FollowJointTrajectory` goal YAML.
pub fn ros2(
    output: &PlanOutput,
    frame_id: Option<String>,
    joint_names: Option<Vec<String>>,
) -> String {
    planner::export::ros2::render(
        output,
        &planner::export::ros2::Ros2Options {
            frame_id,
            joint_names,
        },
    )
}

/// Writes the ROS 2 goal YAML to `path` (whole or not at all).
pub fn write_ros2(
    path: &Path,
    output: &PlanOutput,
    frame_id: Option<String>,
    joint_names: Option<Vec<String>>,
) -> Result<(), ExportError> {
    planner::export::ros2::write(
        path,
        output,
        &planner::export::ros2::Ros2Options {
            frame_id,
            joint_names,
        },
    )
}

/// Rounds as the files do (1e-9).
pub fn round9(x: f64) -> f64 {
    planner::export::round9(x)
}

/// The reach check of a layout (`tamp reach CELL [--cycle-time]`) as its JSON.
pub fn reach(cell: &Cell, cycle_time: Option<&str>) -> Result<serde_json::Value, String> {
    let options = reach_options(cycle_time)?;
    let robot = planner::reach::robot_for_cell(cell).map_err(|e| planner::error_chain(&e))?;
    let report = planner::reach::check(cell, &robot, &options);
    serde_json::to_value(report).map_err(|e| e.to_string())
}

fn reach_options(cycle_time: Option<&str>) -> Result<planner::reach::ReachOptions, String> {
    let cycle_time = match cycle_time {
        None => None,
        Some(name) => Some(
            task_costs_by_name(name)
                .ok_or_else(|| format!("task_costs = {name:?}: expected \"moves\" or \"time\""))?,
        ),
    };
    Ok(planner::reach::ReachOptions {
        cycle_time,
        ..planner::reach::ReachOptions::default()
    })
}

/// One grid axis: first, last, step \[m\].
pub type Axis = (f64, f64, f64);

/// The result of a sweep, grid-ordered (y outer, x inner).
pub struct Swept {
    /// The x values \[m\].
    pub xs: Vec<f64>,
    /// The y values \[m\].
    pub ys: Vec<f64>,
    /// Per layout: workable, worst limit margin \[rad\], cycle time \[s\], moves, reason.
    pub points: Vec<planner::reach::SweepPoint>,
    /// The CSV `tamp reach --sweep` writes.
    pub csv: String,
    /// The SVG heat map `tamp reach --sweep` writes.
    pub svg: String,
    /// The cycle-time heat map (with a cycle time).
    pub cycle_time_svg: Option<String>,
    /// Wall-clock time \[s\].
    pub seconds: f64,
    /// Threads of the pool that checked the layouts.
    pub threads: usize,
}

/// The sweep of `tamp reach --sweep` on the Rust thread pool, whole or one shard of it
/// (`shard` = (K, N), as `--shard K/N`).
pub fn sweep(
    cell: &Cell,
    x: Axis,
    y: Axis,
    bar: Option<u8>,
    cycle_time: Option<&str>,
    shard: Option<(u64, u64)>,
) -> Result<Sweep, SweepFailure> {
    use planner::reach::{GridAxis, SweepSpec};
    let axis = |(min, max, step): Axis| GridAxis { min, max, step };
    let spec = SweepSpec {
        x: axis(x),
        y: axis(y),
        bar,
    };
    let options = reach_options(cycle_time).map_err(SweepFailure::Option)?;
    let robot = planner::reach::robot_for_cell(cell).map_err(SweepFailure::Reach)?;
    if let Some((index, count)) = shard {
        let shard = planner::reach::Shard { index, count };
        let part = planner::reach::sweep_shard(cell, &robot, &spec, shard, &options, &|| {})
            .map_err(|e| match e {
                planner::reach::ShardError::Reach(r) => SweepFailure::Reach(r),
                other => SweepFailure::Option(other.to_string()),
            })?;
        return Ok(Sweep::Part(Box::new(part)));
    }
    let result = planner::reach::sweep(cell, &robot, &spec, &options, &|| {})
        .map_err(SweepFailure::Reach)?;
    Ok(Sweep::Whole(swept(result)))
}

/// A whole sweep's figures and files.
fn swept(result: planner::reach::SweepResult) -> Swept {
    let spec = result.spec;
    Swept {
        xs: (0..result.nx).map(|i| spec.x.value(i)).collect(),
        ys: (0..result.ny).map(|i| spec.y.value(i)).collect(),
        csv: result.csv(),
        svg: result.svg(),
        cycle_time_svg: result.cycle_time.map(|_| result.cycle_time_svg()),
        seconds: result.seconds,
        threads: rayon::current_num_threads(),
        points: result.points,
    }
}

/// A sweep done whole, or one shard of it.
pub enum Sweep {
    /// The whole grid.
    Whole(Swept),
    /// One shard: its layouts and its part file.
    Part(Box<planner::reach::SweepPart>),
}

/// The merge of part files (name, text) into the whole sweep, as `tamp reach --merge`.
pub fn merge_sweep(parts: &[(String, String)]) -> Result<Swept, String> {
    let parts = parts
        .iter()
        .map(|(name, text)| planner::reach::SweepPart::from_csv(name, text))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    planner::reach::merge(&parts)
        .map(swept)
        .map_err(|e| e.to_string())
}

/// The version of the format of `trajectory.json` that this package writes and reads.
pub const TRAJECTORY_FORMAT_VERSION: u32 = planner::export::json::FORMAT_VERSION;

/// The `format_version` of a `trajectory.json` text; `Err` names what is wrong.
pub fn trajectory_format_version(name: &str, text: &str) -> Result<u64, String> {
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("{name} is not JSON: {e}"))?;
    v.get("format_version")
        .and_then(serde_json::Value::as_u64)
        .ok_or_else(|| {
            format!(
                "{name} has no format_version: expected a trajectory.json written by tamp \
                 (format {TRAJECTORY_FORMAT_VERSION}; files written before versions have none)"
            )
        })
}

/// Why a sweep did not run.
pub enum SweepFailure {
    /// A bad option (named).
    Option(String),
    /// The grid or the cell.
    Reach(ReachError),
}

/// Limits of a retiming: per joint, `None` keeps the built-in Agilus's.
#[derive(Default)]
pub struct RetimeLimits {
    /// \[rad/s\]
    pub max_velocity: Option<Joints>,
    /// \[rad/s²\]
    pub max_acceleration: Option<Joints>,
    /// \[rad/s³\]
    pub max_jerk: Option<Joints>,
}

/// A retimed path, sampled and validated.
pub struct Retimed {
    /// The samples.
    pub samples: Vec<motion::sample::Sample>,
    /// Its duration \[s\].
    pub duration: f64,
    /// The validation of the samples, as JSON.
    pub validation: serde_json::Value,
    /// The joint names.
    pub joint_names: Vec<String>,
}

/// `tamp retime`: times `waypoints` (optional `stops`) within the limits, samples at `period`
/// and validates the samples; `Err` says why (a timing error or a limit the samples break).
pub fn retime(
    waypoints: Vec<Joints>,
    stops: Option<Vec<bool>>,
    limits: &RetimeLimits,
    period: f64,
    limit_jerk: bool,
    via_tolerance: f64,
) -> Result<Retimed, String> {
    use motion::sample::Timed as _;
    use motion::timing::{JointPath, OptimalOptions};
    let robot = robots::Robot::agilus();
    let mut l = robot.limits;
    for (given, slot) in [
        (limits.max_velocity, &mut l.max_velocity),
        (limits.max_acceleration, &mut l.max_acceleration),
        (limits.max_jerk, &mut l.max_jerk),
    ] {
        if let Some(v) = given {
            *slot = v;
        }
    }
    let path = match stops {
        Some(s) => JointPath::with_stops(waypoints, s),
        None => JointPath::new(waypoints),
    };
    let options = OptimalOptions {
        limit_jerk,
        via_tolerance,
        period,
        ..OptimalOptions::default()
    };
    // As `tamp retime`: the ranges, the size budget, and the samples checked as written
    // (finite differences included) before anything is returned.
    let timed = motion::timing::retime_checked(&path, &l, &options)
        .map_err(|e| planner::error_chain(&e))?;
    Ok(Retimed {
        duration: timed.trajectory.duration(),
        validation: serde_json::to_value(&timed.validation).unwrap_or_default(),
        joint_names: robot.chain.joint_names().to_vec(),
        samples: timed.samples,
    })
}

/// The robot of a cell (its tool as TCP), or the built-in Agilus with tool0 as TCP.
pub fn robot(cell: Option<&Cell>) -> Result<robots::Robot, PlanError> {
    match cell {
        Some(c) => planner::pipeline::robot_for(c),
        None => Ok(robots::Robot::agilus()),
    }
}

/// Forward kinematics: the TCP pose; KUKA {X, Y, Z, A, B, C} \[mm, deg\].
pub fn fk(robot: &robots::Robot, q: &Joints) -> Result<(Isometry3<f64>, [f64; 6]), String> {
    robot
        .limits
        .check(q)
        .map_err(|e| planner::error_chain(&e))?;
    let tcp = robot.tcp_pose(q);
    Ok((tcp, kinematics::pose::kuka_xyzabc(&tcp)))
}

/// Inverse kinematics: every solution within the limits, nearest `near` first when given.
pub fn ik(robot: &robots::Robot, tcp: &Isometry3<f64>, near: Option<&Joints>) -> IkSolutions {
    let mut all = robot.inverse(tcp);
    if let Some(q) = near {
        all.sort_closest_to(q);
    }
    all
}

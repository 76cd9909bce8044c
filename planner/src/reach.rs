//! Reachability of a layout: can the robot reach every pose the Hanoi task needs, and how well?
//!
//! The poses come from [`task_poses`], which uses the cell's own pose functions
//! ([`Cell::approach_pose`], [`Cell::grasp_pose`]), so the pipeline and `tamp reach` ask the robot
//! for the same poses. For each bar: the approach pose above it, the grasp pose at every level
//! (0 … discs − 1), and the straight vertical descent between them, walked in small steps so that
//! a change of IK branch (a flip of the wrist, the elbow) or a pose out of reach half-way shows.
//!
//! ```
//! let cell = planner::cell::Cell::default();
//! let robot = planner::reach::robot_for_cell(&cell).unwrap();
//! let report = planner::reach::check(&cell, &robot, &planner::reach::ReachOptions::default());
//! assert!(report.workable, "{:?}", report.reason);
//! assert_eq!(report.bars.len(), 3);
//! ```
//!
//! Once every pose is reachable, the check follows the task program as `tamp plan` does (its
//! approach joints, its transfers, its collision world with the discs where they stand at each
//! step): a pick or a place where the gripper or the carried disc hits a bar, a fixture, the
//! table or another disc, or a transfer the planner cannot make, makes the layout unworkable
//! with a reason naming the bodies and the pose ([`ReachFailure::Collision`],
//! [`ReachFailure::NoTransfer`]).
//!
//! [`sweep()`] moves one bar (or the whole row) over a grid and checks every layout, in parallel
//! (rayon), with the same result whatever the number of threads.
//!
//! With [`ReachOptions::cycle_time`] a workable layout also gets the cycle time of the plan
//! `tamp plan` would make for it ([`crate::feasibility::predicted_cycle_time`], equal to the
//! planned `cycle_time` with the default optimised timing): the fewest-moves plan (the rules-only
//! solution the check follows anyway, timed without learning again) or the time-cost plan
//! (learned per layout with motion in the loop). The sweep then names the fastest layout and
//! draws a second map ([`SweepResult::cycle_time_svg`]).
//!
//! A sweep too large for one machine is split into interleaved shards ([`sweep_shard`], one
//! part file each) and merged back ([`merge`]) into the same CSV and maps, byte for byte.

mod failure;
mod map;
pub mod places;
mod replay;
pub mod shard;
pub mod sweep;

use nalgebra::Isometry3;
use robots::Robot;
use serde::Serialize;

use crate::cell::{Cell, CellError};
use crate::feasibility::{PredictedCycle, TaskCosts};

pub use failure::ReachFailure;
pub use replay::TaskCheck;
pub use shard::{merge, sweep_shard, Shard, ShardError, SweepPart};
pub use sweep::{parse_grid, sweep, GridAxis, SweepPoint, SweepReason, SweepResult, SweepSpec};

/// Joint values A1 … A6 \[rad\].
pub use kinematics::Joints;

/// Why a reach check could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReachError {
    /// The robot of the cell could not be loaded.
    #[error("cannot load the cell's robot")]
    Robot(#[source] Box<crate::pipeline::PlanError>),
    /// A grid axis gives no point: `max` below `min`.
    #[error("the grid axis {axis} is empty: max {max} is below min {min}")]
    EmptyGrid {
        /// `x` or `y`.
        axis: String,
        /// Its minimum \[m\].
        min: f64,
        /// Its maximum \[m\].
        max: f64,
    },
    /// A grid step that is zero, negative or not finite.
    #[error("the grid axis {axis} has step {}: expected a step of at least 1e-4 m", kinematics::Readable(*step))]
    BadStep {
        /// `x` or `y`.
        axis: String,
        /// The step \[m\].
        step: f64,
    },
    /// The grid text does not parse.
    #[error("cannot read the grid `{text}`: {expected}")]
    BadGrid {
        /// The text given.
        text: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A grid with too many points.
    #[error("the grid has {count} points; at most {max} are allowed")]
    TooManyPoints {
        /// Points asked for.
        count: u64,
        /// The most allowed.
        max: u64,
    },
    /// A bar index outside 1..=3.
    #[error("bar {bar} does not exist: bars are numbered 1 to 3")]
    BarOutOfRange {
        /// The index given.
        bar: i64,
    },
    /// A place index outside a stacking cell's places.
    #[error("place {place} does not exist: the cell has {places} places")]
    PlaceOutOfRange {
        /// The index given (1-based).
        place: u8,
        /// The cell's number of places.
        places: usize,
    },
    /// The cell itself is invalid.
    #[error("invalid cell")]
    Cell(#[from] CellError),
}

/// Which pose of a bar's pick or place.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Above the bar at the transfer height (start of the descent, end of the retreat).
    Approach,
    /// The vertical straight line between approach and grasp.
    Descent,
    /// At the disc, at a given level.
    Grasp,
    /// The vertical straight line back up from the grasp to the approach.
    Retreat,
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Phase::Approach => "approach",
            Phase::Descent => "descent",
            Phase::Grasp => "grasp",
            Phase::Retreat => "retreat",
        })
    }
}

/// One TCP pose the task needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskPose {
    /// The bar (1 … 3).
    pub bar: u8,
    /// The level (0 = on the base); `None` for the approach, which serves every level.
    pub level: Option<usize>,
    /// Approach or grasp.
    pub phase: Phase,
    /// The TCP pose in the base frame.
    pub pose: Isometry3<f64>,
}

/// Every pose the task can need, bar by bar: the approach, then the grasp at each level
/// 0 … discs − 1 (any bar may hold any level: all discs start on bar 1 and end on another).
/// The pipeline asks the robot for exactly these poses.
pub fn task_poses(cell: &Cell) -> Vec<TaskPose> {
    let mut out = Vec::new();
    for bar in 1..=cell.bars.len() {
        out.push(TaskPose {
            bar: bar as u8,
            level: None,
            phase: Phase::Approach,
            pose: cell.approach_pose(bar),
        });
        for level in 0..cell.discs.count {
            out.push(TaskPose {
                bar: bar as u8,
                level: Some(level),
                phase: Phase::Grasp,
                pose: cell.grasp_pose(bar, level),
            });
        }
    }
    out
}

/// The robot a cell describes: its model (or URDF and sidecar), with the cell's tool (TCP and
/// gripper) and limit overrides applied — the pipeline's robot ([`crate::pipeline::robot_for`]).
///
/// # Errors
/// [`ReachError::Robot`] when the robot files cannot be loaded or the limits are bad.
pub fn robot_for_cell(cell: &Cell) -> Result<Robot, ReachError> {
    crate::pipeline::robot_for(cell).map_err(|e| ReachError::Robot(Box::new(e)))
}

/// Options of the reach check.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachOptions {
    /// Step along each descent \[m\] (2 mm, as the pipeline walks its lines).
    pub descent_step: f64,
    /// Largest change of any joint between two descent steps before it counts as a change of
    /// configuration \[rad\] (0.1, the pipeline's threshold).
    pub max_joint_step: f64,
    /// When a bar's approach pose is out of reach, its grasp poses are reported with the
    /// solution nearest these joints (the pipeline's start, {A1 0°, A2 −90°, A3 90°, A4 0°,
    /// A5 90°, A6 0°}) \[rad\]. The approach solutions themselves are the pipeline's
    /// ([`crate::pipeline::approach_joints`]).
    pub reference: Joints,
    /// A condition number of the Jacobian above this is reported as near-singular (a warning).
    pub singular_condition: f64,
    /// Also predict the cycle time of every workable layout, for the plan `tamp plan` makes
    /// with these task costs ([`crate::feasibility::predicted_cycle_time`]); `None` (the
    /// default): no prediction, the report as without it.
    pub cycle_time: Option<TaskCosts>,
}

impl Default for ReachOptions {
    fn default() -> Self {
        Self {
            descent_step: 0.002,
            max_joint_step: 0.1,
            reference: crate::pipeline::HOME,
            singular_condition: 1e3,
            cycle_time: None,
        }
    }
}

/// What the check found for one pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseCheck {
    /// The bar.
    pub bar: u8,
    /// The level (`None`: the approach).
    pub level: Option<usize>,
    /// Approach or grasp.
    pub phase: Phase,
    /// TCP position in the base frame \[m\].
    pub tcp: [f64; 3],
    /// Reachable within the joint limits.
    pub reachable: bool,
    /// Number of IK solutions within the limits.
    pub solutions: usize,
    /// The solution chosen (nearest to the reference for the approach, the end of the descent
    /// for a grasp) \[rad\].
    pub chosen: Option<Joints>,
    /// Per joint, the distance of the chosen solution to the nearer limit \[rad\].
    pub limit_margins: Option<Joints>,
    /// Yoshikawa manipulability of the chosen solution, √det(J Jᵀ) (tool0 Jacobian, base frame).
    pub manipulability: Option<f64>,
    /// Condition number of that Jacobian (largest over smallest singular value).
    pub condition: Option<f64>,
    /// Least distance from the robot and gripper to the table, the bars and the fixtures (discs
    /// left out) at the chosen joints \[m\]; a figure. The verdict's collision check follows the
    /// task with the discs where they stand ([`ReachReport::task`]). `None` when not computed.
    pub clearance: Option<f64>,
}

/// What the check found along one descent.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DescentCheck {
    /// The bar.
    pub bar: u8,
    /// The level the descent goes to.
    pub level: usize,
    /// Steps checked.
    pub steps: usize,
    /// Largest joint change between two steps \[rad\].
    pub largest_joint_step: f64,
    /// Every step reachable and no configuration change.
    pub continuous: bool,
}

/// The verdict for one bar.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BarVerdict {
    /// The bar.
    pub bar: u8,
    /// Every pose of this bar reachable and every descent continuous.
    pub workable: bool,
    /// The first failure, if any.
    pub reason: Option<ReachFailure>,
    /// The reason as text.
    pub reason_text: Option<String>,
    /// Least margin to a joint limit over this bar's poses \[rad\].
    pub worst_limit_margin: Option<f64>,
    /// Largest Jacobian condition number over this bar's poses.
    pub worst_condition: Option<f64>,
}

/// The result of [`check`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachReport {
    /// Every bar the task uses workable, and the task followed without a collision or a
    /// transfer the planner cannot make.
    pub workable: bool,
    /// The failure `tamp plan` would meet first, if any: the first bar the task visits with a
    /// pose out of reach, else the first transfer it cannot make, else the first collision.
    pub reason: Option<ReachFailure>,
    /// The reason as text.
    pub reason_text: Option<String>,
    /// Per bar.
    pub bars: Vec<BarVerdict>,
    /// Every approach and grasp pose.
    pub poses: Vec<PoseCheck>,
    /// Every descent.
    pub descents: Vec<DescentCheck>,
    /// Following the task (`None` when a pose is out of reach: it is not followed then).
    pub task: Option<TaskCheck>,
    /// Remarks that do not make the layout unworkable (near-singular poses).
    pub warnings: Vec<String>,
    /// The predicted cycle time, when [`ReachOptions::cycle_time`] asks for it (left out of
    /// the JSON otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cycle_time: Option<CycleTimeCheck>,
}

/// The cycle time of a layout, as [`ReachOptions::cycle_time`] asks for it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleTimeCheck {
    /// Whose plan: `moves` (the fewest-moves plan, `tamp plan`'s default) or `time` (the plan of
    /// `tamp plan --task-costs time`).
    pub task_costs: TaskCosts,
    /// The prediction (`None` when the layout is not workable, or the prediction failed).
    pub predicted: Option<PredictedCycle>,
    /// Why a workable layout got no prediction.
    pub error: Option<String>,
}

impl CycleTimeCheck {
    /// The predicted cycle time \[s\], if any.
    pub fn seconds(&self) -> Option<f64> {
        self.predicted.as_ref().map(|p| p.cycle_time)
    }
}

impl ReachReport {
    /// Least margin to a joint limit over all poses \[rad\].
    pub fn worst_limit_margin(&self) -> Option<f64> {
        self.bars
            .iter()
            .filter_map(|b| b.worst_limit_margin)
            .min_by(f64::total_cmp)
    }
}

fn margins(robot: &Robot, q: &Joints) -> Joints {
    let l = &robot.limits;
    std::array::from_fn(|i| (q[i] - l.lower[i]).min(l.upper[i] - q[i]))
}

/// The fixed part of the cell for clearances: table, bars and fixtures (no discs: at a grasp the
/// fingers stand around one). `None` when the world refuses the cell.
fn bare_world(cell: &Cell, robot: &Robot) -> Option<motion::world::CollisionWorld> {
    crate::pipeline::fixed_world(cell, robot).ok()
}

/// Manipulability and condition number of the tool0 Jacobian at `q`.
fn dexterity(robot: &Robot, q: &Joints) -> (f64, f64) {
    let j = robot.chain.jacobian(q);
    let sv = j.svd(false, false).singular_values;
    let max = sv.iter().copied().fold(0.0, f64::max);
    let min = sv.iter().copied().fold(f64::INFINITY, f64::min);
    let manip = sv.iter().product::<f64>();
    let cond = if min > 1e-12 {
        max / min
    } else {
        f64::INFINITY
    };
    (manip, cond)
}

fn pose_check(
    robot: &Robot,
    world: Option<&motion::world::CollisionWorld>,
    tp: &TaskPose,
    chosen: Option<Joints>,
    solutions: usize,
) -> PoseCheck {
    let t = tp.pose.translation.vector;
    let (manip, cond) = match &chosen {
        Some(q) => {
            let (m, c) = dexterity(robot, q);
            (Some(m), Some(c))
        }
        None => (None, None),
    };
    PoseCheck {
        bar: tp.bar,
        level: tp.level,
        phase: tp.phase,
        tcp: [t.x, t.y, t.z],
        reachable: chosen.is_some(),
        solutions,
        chosen,
        limit_margins: chosen.as_ref().map(|q| margins(robot, q)),
        manipulability: manip,
        condition: cond,
        clearance: match (world, &chosen) {
            (Some(w), Some(q)) => w.distance(q).ok().flatten().map(|d| d.distance),
            _ => None,
        },
    }
}

/// Walks the straight line from `from` (joints `start`) down to `to`; returns the joints of
/// every step after the start (empty on a failure), the check, and the first failure.
fn walk_descent(
    robot: &Robot,
    bar: u8,
    level: usize,
    from: &Isometry3<f64>,
    to: &Isometry3<f64>,
    start: Joints,
    options: &ReachOptions,
) -> (Vec<Joints>, DescentCheck, Option<ReachFailure>) {
    use motion::cartesian::{walk, LineWalk, WalkError};
    let step = if options.descent_step > 0.0 {
        options.descent_step
    } else {
        ReachOptions::default().descent_step
    };
    let line = LineWalk {
        step,
        max_joint_step: options.max_joint_step,
    };
    let n =
        (((to.translation.vector - from.translation.vector).norm() / step).ceil() as usize).max(1);
    let mut check = DescentCheck {
        bar,
        level,
        steps: n,
        largest_joint_step: 0.0,
        continuous: false,
    };
    match walk(robot, from, to, start, &line) {
        Ok(walked) => {
            check.largest_joint_step = walked.largest_joint_step;
            check.continuous = true;
            (walked.joints[1..].to_vec(), check, None)
        }
        Err(e) => {
            let failure = match e {
                WalkError::Unreachable {
                    z,
                    why,
                    largest_joint_step,
                    ..
                } => {
                    check.largest_joint_step = largest_joint_step;
                    ReachFailure::Unreachable {
                        bar,
                        level: Some(level),
                        phase: Phase::Descent,
                        z,
                        why,
                    }
                }
                WalkError::Jump {
                    z,
                    largest_joint_step,
                    ..
                } => {
                    check.largest_joint_step = largest_joint_step;
                    let (joint, step) = e.largest_jump().unwrap_or((0, 0.0));
                    ReachFailure::ConfigurationChange {
                        bar,
                        level,
                        z,
                        joint: joint + 1,
                        step,
                    }
                }
            };
            (Vec::new(), check, Some(failure))
        }
    }
}

/// Checks every pose the task needs (see [`task_poses`]) and gives a verdict per bar and for the
/// layout. The cell is assumed valid (see [`Cell::validate`]); [`check_layout`] validates first.
pub fn check(cell: &Cell, robot: &Robot, options: &ReachOptions) -> ReachReport {
    let mut report = ReachReport {
        workable: true,
        reason: None,
        reason_text: None,
        bars: Vec::new(),
        poses: Vec::new(),
        descents: Vec::new(),
        task: None,
        warnings: Vec::new(),
        cycle_time: options.cycle_time.map(|costs| CycleTimeCheck {
            task_costs: costs,
            predicted: None,
            error: None,
        }),
    };
    // The program `tamp plan` follows by default, and the order in which it first visits the
    // bars: plan meets a bar's failure on its first visit.
    let (spec, learn) = crate::pipeline::task_spec(cell);
    let (program, sequence) = match task::solve(&spec, &learn) {
        Ok(s) => (s.program, s.optimised),
        Err(e) => {
            let f = ReachFailure::InvalidLayout {
                message: crate::error_chain(&e),
            };
            report.workable = false;
            report.reason_text = Some(f.to_string());
            report.reason = Some(f);
            return report;
        }
    };
    let mut visits: Vec<u8> = Vec::new();
    for step in &program.steps {
        if let task::TaskStep::Move { bar, .. } = *step {
            if !visits.contains(&bar) {
                visits.push(bar);
            }
        }
    }
    let poses = task_poses(cell);
    let world = bare_world(cell, robot);
    let above = crate::pipeline::approach_joints(cell, robot);
    let mut descents = replay::Descents::new();
    for bar in 1..=cell.bars.len() as u8 {
        let (verdict, bar_checks, bar_descents) = check_bar(
            robot,
            world.as_ref(),
            &poses,
            &above,
            bar,
            options,
            &mut descents,
        );
        report.descents.extend(bar_descents);
        for p in &bar_checks {
            report.warnings.extend(pose_warnings(p, options));
        }
        report.bars.push(verdict);
        report.poses.extend(bar_checks);
    }
    for b in &report.bars {
        if let (false, Some(why)) = (visits.contains(&b.bar), &b.reason_text) {
            report.warnings.push(format!(
                "bar {} is not used by the task of {} disc(s), so this does not count: {why}",
                b.bar, cell.discs.count
            ));
        }
    }
    report.reason = visits
        .iter()
        .find_map(|&bar| report.bars.get(usize::from(bar) - 1)?.reason.clone());
    if report.reason.is_none() {
        // Every pose the task visits reachable: follow it for collisions and transfers.
        follow_task(&mut report, cell, robot, &program, &above, &descents);
    }
    report.workable = report.reason.is_none();
    report.reason_text = report.reason.as_ref().map(ToString::to_string);
    if let Some(costs) = options.cycle_time {
        let workable = report.workable;
        report.cycle_time = Some(cycle_time_check(
            cell, robot, &spec, &learn, costs, &sequence, workable,
        ));
    }
    report
}
/// The poses of `bar` (its approach, then every grasp with its descent): their checks, the
/// bar's verdict (the first failure), and the descents walked (kept in `descents` when whole).
fn check_bar(
    robot: &Robot,
    world: Option<&motion::world::CollisionWorld>,
    poses: &[TaskPose],
    above: &[crate::pipeline::ApproachSolution],
    bar: u8,
    options: &ReachOptions,
    descents: &mut replay::Descents,
) -> (BarVerdict, Vec<PoseCheck>, Vec<DescentCheck>) {
    let mut failure: Option<ReachFailure> = None;
    let mut bar_checks: Vec<PoseCheck> = Vec::new();
    let mut walked = Vec::new();
    let mine: Vec<&TaskPose> = poses.iter().filter(|p| p.bar == bar).collect();
    let approach = mine
        .iter()
        .find(|p| p.phase == Phase::Approach)
        .copied()
        .copied();
    let mut start = None;
    if let Some(a) = &approach {
        let solutions = robot.inverse(&a.pose).len();
        match above[usize::from(bar) - 1] {
            Ok(q) => start = Some(q),
            Err(why) => {
                failure = Some(ReachFailure::Unreachable {
                    bar,
                    level: None,
                    phase: Phase::Approach,
                    z: a.pose.translation.vector.z,
                    why,
                })
            }
        }
        bar_checks.push(pose_check(robot, world, a, start, solutions));
    }
    for g in mine.iter().filter(|p| p.phase == Phase::Grasp) {
        let level = g.level.unwrap_or(0);
        let sols = robot.inverse(&g.pose);
        let mut end = None;
        if let (Some(a), Some(q0)) = (&approach, start) {
            let (path, dc, fail) = walk_descent(robot, bar, level, &a.pose, &g.pose, q0, options);
            end = path.last().copied();
            if fail.is_none() {
                descents.insert((bar, level), path);
            }
            walked.push(dc);
            if failure.is_none() {
                failure = fail;
            }
        }
        if sols.is_empty() && failure.is_none() {
            failure = Some(ReachFailure::Unreachable {
                bar,
                level: Some(level),
                phase: Phase::Grasp,
                z: g.pose.translation.vector.z,
                why: sols.unreachable,
            });
        }
        // Without a continuous descent, report the grasp's own nearest solution.
        let chosen = end.or_else(|| {
            sols.nearest(&start.unwrap_or(options.reference))
                .map(|s| s.joints)
        });
        bar_checks.push(pose_check(robot, world, g, chosen, sols.len()));
    }
    let verdict = BarVerdict {
        bar,
        workable: failure.is_none(),
        reason_text: failure.as_ref().map(ToString::to_string),
        reason: failure,
        worst_limit_margin: bar_checks
            .iter()
            .filter_map(|p| p.limit_margins)
            .flat_map(|m| m.into_iter())
            .min_by(f64::total_cmp),
        worst_condition: bar_checks
            .iter()
            .filter_map(|p| p.condition)
            .max_by(f64::total_cmp),
    };
    (verdict, bar_checks, walked)
}

/// The warnings of one pose: the robot touching the table or a bar, a near singularity.
fn pose_warnings(p: &PoseCheck, options: &ReachOptions) -> Vec<String> {
    let mut out = Vec::new();
    let at = || {
        format!(
            "bar {}, {}{}",
            p.bar,
            p.level.map_or(String::new(), |l| format!("level {l}, ")),
            p.phase
        )
    };
    if let Some(d) = p.clearance.filter(|d| *d < 0.0) {
        out.push(format!(
            "{}: the robot touches the table or a bar ({:.1} mm deep)",
            at(),
            -d * 1e3
        ));
    }
    if let Some(c) = p.condition.filter(|c| *c > options.singular_condition) {
        out.push(format!(
            "{}: near a singularity (condition number {:.0})",
            at(),
            c
        ));
    }
    out
}

/// Follows the task program through the cell (collisions, transfers), every pose it visits
/// being reachable; a failure is the report's reason and its bar's.
fn follow_task(
    report: &mut ReachReport,
    cell: &Cell,
    robot: &Robot,
    program: &task::TaskProgram,
    above: &[crate::pipeline::ApproachSolution],
    descents: &replay::Descents,
) {
    let above: Vec<Joints> = above
        .iter()
        .map(|a| a.unwrap_or(crate::pipeline::HOME))
        .collect();
    let failure = match replay::follow_task(cell, robot, program, &above, descents) {
        Ok((task, failure)) => {
            report.task = Some(task);
            failure
        }
        Err(e) => Some(ReachFailure::InvalidLayout {
            message: crate::error_chain(&e),
        }),
    };
    if let Some(f) = failure {
        if let Some(b) = f
            .bar()
            .and_then(|b| report.bars.get_mut(usize::from(b) - 1))
        {
            b.workable = false;
            b.reason_text = Some(f.to_string());
            b.reason = Some(f.clone());
        }
        report.reason = Some(f);
    }
}

/// The cycle time the model predicts for the plan of a `workable` layout (none for another);
/// the fewest-moves plan is the rules-only `sequence` learned already, timed as it is.
fn cycle_time_check(
    cell: &Cell,
    robot: &Robot,
    spec: &task::HanoiSpec,
    learn: &task::LearnOptions,
    costs: TaskCosts,
    sequence: &[task::StateAction<task::HanoiState>],
    workable: bool,
) -> CycleTimeCheck {
    let mut c = CycleTimeCheck {
        task_costs: costs,
        predicted: None,
        error: None,
    };
    if workable {
        let predicted = crate::feasibility::predicted_cycle_time(
            cell,
            robot,
            spec,
            learn,
            costs,
            Some(sequence),
        );
        match predicted {
            Ok(p) => c.predicted = Some(p),
            Err(e) => c.error = Some(crate::error_chain(&e)),
        }
    }
    c
}

/// As [`check`], after validating the cell: an invalid layout is not workable, with the
/// validation error as the reason.
pub fn check_layout(cell: &Cell, robot: &Robot, options: &ReachOptions) -> ReachReport {
    match cell.validate() {
        Ok(()) => check(cell, robot, options),
        Err(e) => {
            let f = ReachFailure::InvalidLayout {
                message: format!("{e}"),
            };
            ReachReport {
                workable: false,
                reason_text: Some(f.to_string()),
                reason: Some(f),
                bars: Vec::new(),
                poses: Vec::new(),
                descents: Vec::new(),
                task: None,
                warnings: Vec::new(),
                cycle_time: options.cycle_time.map(|costs| CycleTimeCheck {
                    task_costs: costs,
                    predicted: None,
                    error: None,
                }),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agilus_cell() -> (Cell, Robot) {
        let cell = Cell::default();
        let robot = robot_for_cell(&cell).unwrap();
        (cell, robot)
    }

    #[test]
    fn a_transfer_without_a_disc_names_the_empty_gripper() {
        let empty = ReachFailure::NoTransfer {
            bar: 2,
            disc: 0,
            carrying: false,
            iterations: 100,
            detours_forbidden: false,
        };
        let text = empty.to_string();
        assert!(text.contains("empty to bar 2 (empty gripper)"), "{text}");
        assert!(!text.contains("disc 0"), "{text}");
        let blocked = ReachFailure::TransferBlocked {
            bar: 3,
            disc: 2,
            message: "m".into(),
        };
        assert!(blocked.to_string().contains("bar 3 (disc 2)"));
        let blocked = ReachFailure::TransferBlocked {
            bar: 3,
            disc: 0,
            message: "m".into(),
        };
        assert!(blocked.to_string().contains("bar 3 (empty gripper)"));
    }

    #[test]
    fn the_default_cell_is_workable_and_every_pose_is_checked() {
        let (cell, robot) = agilus_cell();
        let r = check(&cell, &robot, &ReachOptions::default());
        assert!(r.workable, "{:?}", r.reason_text);
        // 3 bars × (approach + 3 levels), 3 × 3 descents.
        assert_eq!(r.poses.len(), 12);
        assert_eq!(r.descents.len(), 9);
        for p in &r.poses {
            let q = p.chosen.unwrap();
            let tcp = robot.tcp_pose(&q).translation.vector;
            let err = (tcp - nalgebra::Vector3::from(p.tcp)).norm();
            assert!(err < 1e-6, "{p:?}");
            assert!(p.solutions >= 1);
            assert!(p.limit_margins.unwrap().iter().all(|m| *m >= 0.0));
            assert!(p.manipulability.unwrap() > 0.0);
            assert!(p.condition.unwrap() >= 1.0);
            let c = p.clearance.unwrap();
            assert!(c > 0.0 && c < 0.2, "{p:?}");
        }
        assert!(r.descents.iter().all(|d| d.continuous && d.steps >= 2));
        // The task was followed: 7 moves, a direct transfer before each pick and each place,
        // and every line checked at least once per millimetre of TCP travel.
        let task = r.task.unwrap();
        assert_eq!(task.moves, 7);
        assert_eq!(task.direct_transfers + task.detours, 14);
        assert!(task.states_checked > 28 * 50, "{task:?}");
    }

    #[test]
    fn a_bar_the_robot_stands_on_makes_the_first_transfer_fail_with_the_bodies() {
        // The whole row pulled to 0.2 m with its table: the table's edge is inside the base.
        let (mut cell, robot) = agilus_cell();
        let spec = SweepSpec {
            x: GridAxis {
                min: 0.2,
                max: 0.2,
                step: 1.0,
            },
            y: GridAxis {
                min: 0.0,
                max: 0.0,
                step: 1.0,
            },
            bar: None,
        };
        cell = spec.layout(&cell, 0.25, 0.0);
        let r = check_layout(&cell, &robot, &ReachOptions::default());
        match r.reason {
            Some(ReachFailure::TransferBlocked {
                bar: 1,
                ref message,
                ..
            }) => {
                assert!(message.contains("`table`"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_bar_out_of_reach_fails_with_its_number_and_the_distance() {
        let (mut cell, robot) = agilus_cell();
        cell.bars[2].position = [1.4, 0.2, 0.0];
        let r = check(&cell, &robot, &ReachOptions::default());
        assert!(!r.workable);
        assert!(r.bars[0].workable && r.bars[1].workable && !r.bars[2].workable);
        let text = r.reason_text.unwrap();
        assert!(text.starts_with("bar 3"), "{text}");
        assert!(text.contains("out of reach by"), "{text}");
    }

    #[test]
    fn the_task_poses_are_the_cells_poses() {
        let (cell, _) = agilus_cell();
        let poses = task_poses(&cell);
        assert_eq!(poses.len(), 3 * (1 + cell.discs.count));
        let g = poses
            .iter()
            .find(|p| p.bar == 2 && p.level == Some(1))
            .unwrap();
        assert_eq!(g.pose, cell.grasp_pose(2, 1));
        assert_eq!(poses[0].pose, cell.approach_pose(1));
    }

    #[test]
    fn the_cells_tool_and_limit_scales_reach_the_robot() {
        let mut cell = Cell::default();
        cell.tool.tcp.xyz = [0.0, 0.0, 0.2];
        cell.limits.velocity_scale = 0.5;
        let robot = robot_for_cell(&cell).unwrap();
        assert_eq!(robot.tool.tcp.translation.vector.z, 0.2);
        let agilus = Robot::agilus();
        assert!((robot.limits.max_velocity[0] - 0.5 * agilus.limits.max_velocity[0]).abs() < 1e-12);
    }

    #[test]
    fn an_invalid_layout_is_unworkable_with_the_validation_error() {
        let (mut cell, robot) = agilus_cell();
        cell.bars[1].position = cell.bars[0].position;
        let r = check_layout(&cell, &robot, &ReachOptions::default());
        assert!(!r.workable);
        assert!(matches!(r.reason, Some(ReachFailure::InvalidLayout { .. })));
    }
}

//! The pipeline of `tamp plan`: cell → task program → poses → IK with configuration
//! continuity → vertical straight-line approach and retreat, joint transfers → timing → one
//! trajectory with gripper events and dwell → validation → [`PlanOutput`] for the exporters.
//!
//! ```no_run
//! let cell = planner::cell::Cell::default();
//! let plan = planner::pipeline::plan(&cell, &planner::pipeline::PlanOptions::default()).unwrap();
//! assert_eq!(plan.output.summary.moves, 7);
//! ```
//!
//! Timing ([`TimingMode::Blended`], the default): each gripper-to-gripper piece (retreat line
//! up, transfer, approach line down) is timed by `motion::timing::retime` within the position,
//! velocity, acceleration and jerk limits, section by section between stops at the gripper and
//! at the top of every line. Then each line top where a line meets a transfer is passed
//! without stopping where that fits (`TopCorner`): the transfer begins before the line ends,
//! the two motions added up as one section (`motion::timing::corner_overlap`, jerk-limited,
//! velocity and acceleration continuous), as long as the TCP keeps to the vertical line until
//! it is within half the cell's `approach_height` of the top, so the carried disc leaves the
//! line only well above every bar. Should the validation refuse a plan with passed tops (a
//! fixture near a bar that the rule knows nothing of), the plan is timed again stopping at
//! every top and validated again. A line, the IK points of a straight Cartesian line, follows a natural cubic
//! spline through them with a jerk-limited S-curve of its parameter; a direct transfer is one
//! straight joint segment with a synchronised S-curve; a transfer with planned detours stops
//! at each detour waypoint (the planner checked the straight segments between them), each
//! segment an S-curve. Where a line turns too much for the spline, the timing layer's
//! blends within `VIA_TOLERANCE` and its moving-average jerk filter take over.
//! [`TimingMode::Stops`] stops
//! at every waypoint: synchronised joint-space S-curves for transfers, S-curves along the line
//! (the cell's `line_speed`, `line_acceleration` and `line_jerk`, by default ten times the acceleration, as jerk) for approach and
//! retreat. The summary's `point_to_point_cycle_time` is the same waypoints with a stop at
//! each, every segment (lines too) a synchronised joint-space S-curve at the robot's velocity,
//! acceleration and jerk limits, plus the same gripper dwells. The validation checks every
//! sample against all four limits, the jerk both as reported and as the finite difference of
//! the accelerations at the sample period.

use std::time::Instant;

use kinematics::Joints;
use motion::timing::JointPath;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use robots::{Gripper, JointLimits, Primitive, Robot, RobotError, Tool};
use task::{HanoiSpec, LearnOptions, TaskError, TaskProgram, TaskStep};

use crate::cell::{Cell, CellError, DiscShape};
use crate::export::{
    matrix4, DiscPose, Event, EventKind, Geometry, GripperAction, KrlStep, LimitMargin, PlanOutput,
    Point, Scene, SceneDisc, SceneObject, StageTime, Summary, ZoneSpeed,
};
use motion::zone::SpeedZone;

/// How the joint path is timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimingMode {
    /// The timing layer (`motion::timing::retime`): jerk-limited, stopping for the gripper and
    /// at each detour waypoint, passing the tops of the lines without stopping where the
    /// motions fit together near the top (`TopCorner`), not stopping at the waypoints in
    /// between.
    #[default]
    Blended,
    /// Stop at every waypoint: synchronised S-curves for transfers, S-curves along the line
    /// for approach and retreat.
    Stops,
}

/// Options of [`plan`] beyond the cell.
#[derive(Debug, Clone, Default)]
pub struct PlanOptions {
    /// Override of the cell's disc count.
    pub discs: Option<usize>,
    /// How the path is timed.
    pub timing: TimingMode,
    /// Which moves the task layer may use: the rules only, or also what the motion layer can do.
    pub feasibility: crate::feasibility::Feasibility,
    /// What the task layer minimises: moves, or motion time.
    pub task_costs: crate::feasibility::TaskCosts,
}

/// A finished plan: the files' content and the task program it came from.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Everything the exporters write.
    pub output: PlanOutput,
    /// The task program.
    pub program: TaskProgram,
    /// What motion in the loop did (`None` for rules-only, fewest moves).
    pub in_the_loop: Option<crate::feasibility::LoopReport>,
}

/// Why no plan could be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The cell is invalid.
    #[error("invalid cell")]
    Cell(#[from] CellError),
    /// The robot could not be loaded or its limits are bad.
    #[error("robot")]
    Robot(#[from] RobotError),
    /// The task layer failed.
    #[error("task")]
    Task(#[from] TaskError),
    /// A pose of the program has no IK solution.
    #[error(
        "the {what} pose of disc {disc} on bar {bar} at level {level} is out of reach: {reason}"
    )]
    Unreachable {
        /// `pick`, `place`, `approach above` …
        what: &'static str,
        /// The disc.
        disc: usize,
        /// The bar.
        bar: u8,
        /// The level.
        level: usize,
        /// Why, from the IK.
        reason: String,
    },
    /// A straight line would need a change of configuration.
    #[error(
        "the {what} line of disc {disc} on bar {bar} crosses a singularity: joint A{joint} jumps by {jump:.3} rad"
    )]
    ConfigurationJump {
        /// Approach or retreat.
        what: &'static str,
        /// The disc.
        disc: usize,
        /// The bar.
        bar: u8,
        /// The joint (1-based).
        joint: usize,
        /// The jump \[rad\].
        jump: f64,
    },
    /// The timing layer refused the path.
    #[error("timing")]
    Timing(#[from] motion::timing::TimingError),
    /// The collision world refused the cell.
    #[error("collision world")]
    World(#[from] motion::world::WorldError),
    /// No collision-free transfer was found.
    #[error("no collision-free transfer {what} bar {bar} (disc {disc}) within {iterations} planner iterations")]
    NoTransfer {
        /// `to` (carrying) or `empty to`.
        what: &'static str,
        /// Disc carried, or the disc about to be picked.
        disc: usize,
        /// The bar moved to.
        bar: u8,
        /// The planner's budget.
        iterations: usize,
    },
    /// A transfer cannot start or end where it must (its start or goal configuration is in
    /// collision, or too close to an obstacle).
    #[error("the transfer {what} bar {bar} (disc {disc}) cannot be planned")]
    TransferEnds {
        /// `to` (carrying) or `empty to`.
        what: &'static str,
        /// Disc carried, or the disc about to be picked.
        disc: usize,
        /// The bar moved to.
        bar: u8,
        /// What the collision world says.
        #[source]
        source: motion::world::WorldError,
    },
    /// The final check found a collision.
    #[error("validation: collision between {a} and {b} at t = {time:.3} s")]
    Collision {
        /// One body.
        a: String,
        /// The other.
        b: String,
        /// When \[s\].
        time: f64,
    },
    /// A sample breaks a joint limit.
    #[error("validation: {quantity} of joint {joint} at t = {time:.3} s is {value:.4}, limit {limit:.4}")]
    LimitExceeded {
        /// `position`, `velocity`, `acceleration`, `jerk` (as reported) or `jerk between
        /// samples` (the finite difference of the accelerations at the sample period).
        quantity: &'static str,
        /// The joint name.
        joint: String,
        /// When \[s\].
        time: f64,
        /// The value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// A sample moves the TCP faster than a reduced-speed zone allows.
    #[error("validation: the TCP moves at {speed:.4} m/s in speed zone {zone:?} at t = {time:.3} s, limit {limit:.4} m/s")]
    ZoneSpeedExceeded {
        /// The zone.
        zone: String,
        /// When \[s\].
        time: f64,
        /// The TCP's speed [m/s].
        speed: f64,
        /// The zone's limit [m/s].
        limit: f64,
    },
    /// With motion in the loop, the goal cannot be reached: the moves the robot cannot make
    /// cut every way to it.
    #[error("motion in the loop forbids every way to the goal; impossible moves: {avoided}")]
    GoalBlocked {
        /// The impossible moves with their reasons, `; `-separated.
        avoided: String,
        /// What the task layer found.
        #[source]
        source: TaskError,
    },
}

pub use motion::timing::SCurve;

/// The synchronised joint-space S-curve from `q0` to `q1`: one profile of the path parameter
/// in 0 … 1, as fast as the most limiting axis allows (speed, acceleration and jerk).
pub fn joint_s_curve(q0: &Joints, q1: &Joints, limits: &JointLimits) -> SCurve {
    let mut v = f64::INFINITY;
    let mut a = f64::INFINITY;
    let mut j = f64::INFINITY;
    for i in 0..6 {
        let d = (q1[i] - q0[i]).abs();
        if d > 0.0 {
            v = v.min(limits.max_velocity[i] / d);
            a = a.min(limits.max_acceleration[i] / d);
            j = j.min(limits.max_jerk[i] / d);
        }
    }
    if !v.is_finite() {
        return SCurve::new(0.0, 1.0, 1.0, 1.0);
    }
    SCurve::new(1.0, v, a, j)
}

/// Duration \[s\] of the synchronised joint-space trapezoid from `q0` to `q1` (rest to rest) at
/// the velocity and acceleration limits, the jerk unbounded: the classic point-to-point
/// reference.
pub fn joint_trapezoid_duration(q0: &Joints, q1: &Joints, limits: &JointLimits) -> f64 {
    (0..6)
        .map(|i| {
            let d = (q1[i] - q0[i]).abs();
            let (v, a) = (limits.max_velocity[i], limits.max_acceleration[i]);
            if d * a >= v * v {
                d / v + v / a
            } else {
                2.0 * (d / a).sqrt()
            }
        })
        .fold(0.0, f64::max)
}

/// Jerk of the TCP along an approach or retreat line in the stop-everywhere timing when the cell
/// gives no `line_jerk`, per unit
/// of the cell's `line_acceleration` [1/s]: ten, the ratio of the robot's own jerk and
/// acceleration limits.
const LINE_JERK_PER_ACCELERATION: f64 = 10.0;

#[derive(Debug, Clone)]
enum Segment {
    /// A straight joint motion: `profile` of the parameter in 0 … 1, or, when set, `capped`
    /// (its speed capped near a reduced-speed zone; `profile` then is the segment slowed as a
    /// whole, for the KRL speeds).
    Joint {
        q0: Joints,
        q1: Joints,
        profile: SCurve,
        capped: Option<motion::timing::capped::CappedCurve>,
    },
    Line {
        from: Isometry3<f64>,
        direction: Vector3<f64>,
        q0: Joints,
        q1: Joints,
        profile: SCurve,
    },
    Dwell {
        q: Joints,
        duration: f64,
    },
}

impl Segment {
    fn duration(&self) -> f64 {
        match self {
            Segment::Joint {
                capped: Some(c), ..
            } => c.duration,
            Segment::Joint { profile, .. } | Segment::Line { profile, .. } => profile.duration,
            Segment::Dwell { duration, .. } => *duration,
        }
    }

    fn end(&self) -> Joints {
        match self {
            Segment::Joint { q1, .. } | Segment::Line { q1, .. } => *q1,
            Segment::Dwell { q, .. } => *q,
        }
    }
}

/// The robot of a cell, with its tool and the cell's limit overrides.
pub fn robot_for(cell: &Cell) -> Result<Robot, PlanError> {
    let mut robot = match (&cell.robot.urdf, &cell.robot.sidecar) {
        (Some(u), Some(s)) => Robot::from_files(u, s)?,
        _ => Robot::agilus(),
    };
    let g = &cell.tool.gripper;
    robot = robot.with_tool(Tool {
        tcp: cell.tool.tcp.to_isometry(),
        gripper: Gripper {
            body_length: g.body[2],
            body_half_x: g.body[0] / 2.0,
            body_half_y: g.body[1] / 2.0,
            finger_length: g.finger_length,
            finger_thickness: g.finger_thickness,
            finger_width: g.finger_width,
            max_opening: g.max_opening,
        },
    });
    let l = &cell.limits;
    let lim = &mut robot.limits;
    if let Some(v) = l.lower {
        lim.lower = v;
    }
    if let Some(v) = l.upper {
        lim.upper = v;
    }
    if let Some(v) = l.max_velocity {
        lim.max_velocity = v;
    }
    if let Some(v) = l.max_acceleration {
        lim.max_acceleration = v;
    }
    if let Some(v) = l.max_jerk {
        lim.max_jerk = v;
    }
    lim.max_velocity = lim.max_velocity.map(|v| v * l.velocity_scale);
    lim.max_acceleration = lim.max_acceleration.map(|v| v * l.acceleration_scale);
    lim.max_jerk = lim.max_jerk.map(|v| v * l.jerk_scale);
    lim.validate()?;
    Ok(robot)
}

/// The joints the plan starts near: lower arm up, upper arm forward, wrist pointing down.
pub const HOME: Joints = [
    0.0,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
    0.0,
    std::f64::consts::FRAC_PI_2,
    0.0,
];

/// Largest step of any joint between two IK points of a straight line \[rad\]; more is a change
/// of configuration.
const MAX_LINE_JUMP: f64 = 0.1;

/// The IK answer for one approach pose: the joints, or why there are none.
pub type ApproachSolution = Result<Joints, Option<kinematics::Unreachable>>;

/// The joints the robot stands at above each bar ([`Cell::approach_pose`]), as `tamp plan`,
/// `tamp reach` and the in-the-loop model all take them: above bar 1 the IK solution nearest
/// [`HOME`] (every plan starts there), above the other bars the solution nearest bar 1's
/// (nearest [`HOME`] when bar 1 is out of reach). One choice per bar whatever the order of the
/// moves, so every line of a bar is walked from the same configuration and a check of a bar
/// holds for every visit. One entry per bar, bar 1 first.
pub fn approach_joints(cell: &Cell, robot: &Robot) -> Vec<ApproachSolution> {
    let solve = |bar: usize, near: &Joints| {
        let sols = robot.inverse_near(&cell.approach_pose(bar), near);
        sols.solutions
            .first()
            .map(|s| s.joints)
            .ok_or(sols.unreachable)
    };
    let first = solve(1, &HOME);
    let near = first.unwrap_or(HOME);
    (1..=cell.bars.len())
        .map(|bar| if bar == 1 { first } else { solve(bar, &near) })
        .collect()
}

/// Why [`transfer_path`] gives no transfer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TransferRefusal {
    /// The direct motion collides and the cell forbids detours with a disc.
    NoDetoursWithDisc,
    /// The planner found no path within its budget.
    NoPath {
        /// The planner's budget.
        iterations: usize,
    },
}

/// A transfer as `tamp plan` makes it: the waypoints after the start, and whether it is a
/// planned detour (not the direct motion).
pub(crate) struct Transfer {
    pub(crate) waypoints: Vec<Joints>,
    pub(crate) detour: bool,
}

/// The transfer from `q0` to `q1` in `world` as every part of tamp plans it: the direct joint
/// motion when it is free, else RRT-Connect with shortcuts (the cell's seed, its check
/// resolution but at least 2 mm) — carrying a disc only when the cell allows detours
/// (`motion.carry_detours`).
///
/// # Errors
/// The planner's: a start or goal in collision, joints outside the limits.
pub(crate) fn transfer_path(
    cell: &Cell,
    world: &motion::world::CollisionWorld,
    q0: &Joints,
    q1: &Joints,
    carrying: bool,
) -> Result<Result<Transfer, TransferRefusal>, motion::world::WorldError> {
    use motion::planner::PlanStatus;
    let options = motion::planner::PlanOptions {
        seed: cell.motion.seed,
        resolution: cell.motion.check_resolution.max(0.002),
        ..motion::planner::PlanOptions::default()
    };
    let planned = motion::planner::plan_path(world, q0, q1, &options)?;
    Ok(match planned.status {
        PlanStatus::Direct => Ok(Transfer {
            waypoints: vec![*q1],
            detour: false,
        }),
        PlanStatus::Solved if !carrying || cell.motion.carry_detours => Ok(Transfer {
            waypoints: planned.path.into_iter().skip(1).collect(),
            detour: true,
        }),
        PlanStatus::Solved => Err(TransferRefusal::NoDetoursWithDisc),
        _ => Err(TransferRefusal::NoPath {
            iterations: options.max_iterations,
        }),
    })
}

/// The task of a cell: its Hanoi (all discs from bar 1 to bar 3) and the learning options
/// (the cell's seed) with which `tamp plan` solves it.
pub fn task_spec(cell: &Cell) -> (HanoiSpec, LearnOptions) {
    (
        HanoiSpec {
            discs: cell.discs.count,
            start_bar: 1,
            goal_bar: 3,
        },
        LearnOptions {
            seed: cell.motion.seed,
            ..LearnOptions::default()
        },
    )
}

/// A [`PlanError::Unreachable`] for the approach pose above `bar`.
fn approach_error(
    above: &[ApproachSolution],
    bar: u8,
    disc: usize,
    level: usize,
) -> Result<Joints, PlanError> {
    above[usize::from(bar) - 1].map_err(|why| PlanError::Unreachable {
        what: "approach above",
        disc,
        bar,
        level,
        reason: why.map_or_else(|| "no IK solution".into(), |u| u.to_string()),
    })
}

/// How far \[rad\] (per joint) the joint-space chord between two waypoints of a line may pass
/// from the IK points of the line between them (about 0.1 mm at the TCP).
const LINE_CHORD_TOLERANCE: f64 = 2e-4;

/// The waypoints of a straight line from its IK points at equal steps (`walked`, the start
/// first): the fewest, greedily, such that every chord between consecutive waypoints passes
/// each IK point it spans within [`LINE_CHORD_TOLERANCE`] at the same fraction of the way.
/// Returns the waypoints after the start; the last is the end of the line. A line that one
/// chord follows is one straight segment, which the timing layer gives a jerk-limited
/// S-curve.
pub(crate) fn line_waypoints(walked: &[Joints]) -> Vec<Joints> {
    let mut out = Vec::new();
    let Some(&end) = walked.last() else {
        return out;
    };
    let mut from = 0;
    let spans = |a: usize, b: usize| {
        (a + 1..b).all(|m| {
            let f = (m - a) as f64 / (b - a) as f64;
            (0..6).all(|j| {
                let chord = walked[a][j] + f * (walked[b][j] - walked[a][j]);
                (walked[m][j] - chord).abs() <= LINE_CHORD_TOLERANCE
            })
        })
    };
    for k in 2..walked.len() {
        if !spans(from, k) {
            from = k - 1;
            out.push(walked[from]);
        }
    }
    if walked.len() > 1 {
        out.push(end);
    }
    out
}

struct Builder<'a> {
    cell: &'a Cell,
    robot: &'a Robot,
    segments: Vec<Segment>,
    krl: Vec<KrlStep>,
    events: Vec<Event>,
    time: f64,
    q: Joints,
    /// Waypoints of the gripper-to-gripper pieces done so far, and of the current one, with
    /// their stops (the gripper and the top of every line) and which stops are line tops.
    pieces: Vec<Piece>,
    current: Piece,
    /// The KRL step that ends at each line top where a line meets a transfer: (piece,
    /// waypoint in the piece, step).
    top_steps: Vec<(usize, usize, usize)>,
    /// The world while planning (planning clearances, the carried disc attached).
    world: motion::world::CollisionWorld,
    /// Planner calls that needed more than the direct motion.
    planned: usize,
    /// The cell's reduced-speed zones.
    zones: Vec<SpeedZone>,
    /// Per segment, how many times slower it runs for the zones when slowed as a whole (1:
    /// not slowed).
    zone_factors: Vec<f64>,
}

impl Builder<'_> {
    fn ik(
        &self,
        pose: &Isometry3<f64>,
        near: &Joints,
        what: &'static str,
        disc: usize,
        bar: u8,
        level: usize,
    ) -> Result<Joints, PlanError> {
        let sols = self.robot.inverse_near(pose, near);
        match sols.solutions.first() {
            Some(s) => Ok(s.joints),
            None => Err(PlanError::Unreachable {
                what,
                disc,
                bar,
                level,
                reason: sols
                    .unreachable
                    .map(|u| u.to_string())
                    .unwrap_or_else(|| "no IK solution".into()),
            }),
        }
    }

    fn percent(value: f64, limit: f64) -> u32 {
        ((value / limit * 100.0).ceil() as u32).clamp(1, 100)
    }

    fn push(&mut self, seg: Segment, approximate: bool) {
        // the KRL speeds below are those of the motion slowed as a whole (a PTP motion has
        // one speed), also where a joint motion is capped near the zones only
        let (seg, factor) = zoned(self.robot, &self.zones, seg);
        self.zone_factors.push(factor);
        let (vel, acc) = match &seg {
            Segment::Joint {
                q0, q1, profile, ..
            }
            | Segment::Line {
                q0, q1, profile, ..
            } => {
                let mut vel = [1; 6];
                let mut acc = [1; 6];
                // joint segments: exact peaks; lines: chord estimate
                let scale = match seg {
                    Segment::Joint { .. } => 1.0,
                    _ => 1.0 / profile.length.max(1e-12),
                };
                for i in 0..6 {
                    let d = (q1[i] - q0[i]).abs() * scale;
                    let l = &self.robot.limits;
                    vel[i] = Self::percent(d * profile.peak, l.max_velocity[i]);
                    acc[i] = Self::percent(d * profile.acceleration, l.max_acceleration[i]);
                }
                (vel, acc)
            }
            Segment::Dwell { .. } => ([0; 6], [0; 6]),
        };
        if !matches!(seg, Segment::Dwell { .. }) {
            self.krl.push(KrlStep::Ptp {
                target: seg.end(),
                approximate,
                vel_axis: vel,
                acc_axis: acc,
            });
        }
        self.time += seg.duration();
        self.q = seg.end();
        self.segments.push(seg);
    }

    /// A transfer to `q1`: direct when that motion is free, else RRT-Connect with shortcuts
    /// ([`transfer_path`]).
    fn transfer(
        &mut self,
        q1: Joints,
        disc: usize,
        bar: u8,
        carrying: bool,
    ) -> Result<(), PlanError> {
        let planned =
            transfer_path(self.cell, &self.world, &self.q, &q1, carrying).map_err(|source| {
                PlanError::TransferEnds {
                    what: if carrying { "to" } else { "empty to" },
                    disc,
                    bar,
                    source,
                }
            })?;
        match planned {
            Ok(t) => {
                self.planned += usize::from(t.detour);
                // A detour stops at each of its waypoints: the planner checked the straight
                // segments between them, and the jerk filter would cut their corners.
                let (detour, last) = (t.detour, t.waypoints.len().saturating_sub(1));
                for (k, q) in t.waypoints.into_iter().enumerate() {
                    self.joint_move(q);
                    if detour && k < last {
                        if let Some(stop) = self.current.path.stops.last_mut() {
                            *stop = true;
                        }
                        if let Some(KrlStep::Ptp { approximate, .. }) = self.krl.last_mut() {
                            *approximate = false;
                        }
                    }
                }
                Ok(())
            }
            Err(refusal) => Err(PlanError::NoTransfer {
                what: if carrying { "to" } else { "empty to" },
                disc,
                bar,
                iterations: match refusal {
                    TransferRefusal::NoPath { iterations } => iterations,
                    TransferRefusal::NoDetoursWithDisc => {
                        motion::planner::PlanOptions::default().max_iterations
                    }
                },
            }),
        }
    }

    fn joint_move(&mut self, q1: Joints) {
        let profile = joint_s_curve(&self.q, &q1, &self.robot.limits);
        self.waypoint(q1, false);
        self.push(
            Segment::Joint {
                q0: self.q,
                q1,
                profile,
                capped: None,
            },
            true,
        );
    }

    fn line(
        &mut self,
        from: Isometry3<f64>,
        to: Isometry3<f64>,
        what: &'static str,
        disc: usize,
        bar: u8,
        level: usize,
    ) -> Result<(), PlanError> {
        let delta = to.translation.vector - from.translation.vector;
        let length = delta.norm();
        let m = &self.cell.motion;
        let profile = SCurve::new(
            length,
            m.line_speed,
            m.line_acceleration,
            m.line_jerk
                .unwrap_or(LINE_JERK_PER_ACCELERATION * m.line_acceleration),
        );
        // The top of every line is a stop: the jerk filter then never mixes the line with the
        // transfer, so the robot keeps to the vertical line near the bar. The blended timing
        // passes it where the line and the transfer fit together above the bar (`TopCorner`).
        let retreat = what == "retreat";
        if !retreat {
            if let Some(top) = self.current.path.stops.last_mut() {
                *top = true;
            }
            // a corner the blended timing may round, when a transfer led here
            if self.current.path.waypoints.len() > 1 {
                self.mark_top();
            }
            // ... and so no approximation there in KRL either (until the timing passes it)
            if let Some(KrlStep::Ptp { approximate, .. }) = self.krl.last_mut() {
                *approximate = false;
            }
        }
        // walk the line to check continuity and find the end configuration
        let steps = ((length / 0.002).ceil() as usize).max(1);
        let mut q = self.q;
        let mut walked = vec![q];
        for k in 1..=steps {
            let p = Isometry3::from_parts(
                Translation3::from(from.translation.vector + delta * (k as f64 / steps as f64)),
                from.rotation,
            );
            let next = self.ik(&p, &q, what, disc, bar, level)?;
            for j in 0..6 {
                let jump = (next[j] - q[j]).abs();
                if jump > MAX_LINE_JUMP {
                    return Err(PlanError::ConfigurationJump {
                        what,
                        disc,
                        bar,
                        joint: j + 1,
                        jump,
                    });
                }
            }
            q = next;
            walked.push(q);
        }
        let mut kept = line_waypoints(&walked);
        kept.pop();
        for w in kept {
            self.waypoint(w, false);
        }
        self.waypoint(q, retreat);
        let direction = if length > 0.0 { delta / length } else { delta };
        self.push(
            Segment::Line {
                from,
                direction,
                q0: self.q,
                q1: q,
                profile,
            },
            false,
        );
        if retreat {
            self.mark_top();
        }
        Ok(())
    }

    /// Marks the last waypoint of the current piece, reached by the last KRL step, as a line
    /// top that meets a transfer.
    fn mark_top(&mut self) {
        let w = self.current.path.waypoints.len() - 1;
        self.current.tops[w] = true;
        if let Some(step) = self.krl.len().checked_sub(1) {
            self.top_steps.push((self.pieces.len(), w, step));
        }
    }

    /// Appends a waypoint to the current piece.
    fn waypoint(&mut self, q: Joints, stop: bool) {
        self.current.path.waypoints.push(q);
        self.current.path.stops.push(stop);
        self.current.tops.push(false);
    }

    fn gripper(&mut self, kind: EventKind, disc: usize, bar: u8) {
        let dwell = self.cell.motion.gripper_dwell;
        self.events.push(Event {
            time: self.time,
            kind,
            disc,
            bar,
        });
        self.krl.push(KrlStep::Gripper {
            action: match kind {
                EventKind::Pick => GripperAction::Close,
                EventKind::Place => GripperAction::Open,
            },
            disc,
            bar,
            dwell,
        });
        let q = self.q;
        let piece = std::mem::replace(&mut self.current, Piece::start(q));
        self.pieces.push(piece);
        self.push(Segment::Dwell { q, duration: dwell }, false);
    }
}

/// How far a blended trajectory may pass from a waypoint that is not a stop (per joint) \[rad\].
/// The tops of the lines are stops for `retime` (passed afterwards, [`TopCorner`]), so this
/// applies to the line's own intermediate IK points (nearly collinear, cut by far less) and to
/// the transfer's waypoints.
const VIA_TOLERANCE: f64 = 0.05;

/// Fractions of the acceleration limits also tried for each section before the jerk filter
/// (`motion::timing::TimingOptions::filter_acceleration_scales`): short sections come out
/// shorter with a gentler base profile and a shorter filter window.
const FILTER_ACCELERATION_SCALES: [f64; 4] = [0.85, 0.7, 0.55, 0.4];

/// A gripper-to-gripper piece as the blended timing takes it: its waypoints with their stops,
/// and which of the stops are line tops where a line meets a transfer (corners the timing may
/// pass without stopping, [`TopCorner`]).
#[derive(Debug, Clone)]
pub(crate) struct Piece {
    /// The waypoints and stops.
    pub(crate) path: JointPath,
    /// Per waypoint: a line top that meets a transfer.
    pub(crate) tops: Vec<bool>,
}

impl Piece {
    /// A piece that starts (at rest) at `q`.
    pub(crate) fn start(q: Joints) -> Self {
        Self {
            path: JointPath::with_stops(vec![q], vec![true]),
            tops: vec![false],
        }
    }
}

/// How the blended timing passes the top of a line that meets a transfer: the transfer begins
/// before the line ends, the two motions overlapping as one section
/// ([`motion::timing::corner_overlap`]), as long as the TCP keeps within `lateral` of the
/// line's vertical while it is more than `drop` below the top. At the top the carried disc's
/// bottom clears every bar top and stack top by the cell's `approach_height`; with `drop` half
/// of it the disc is still that far above them wherever it leaves the vertical line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TopCorner {
    /// How far below the top \[m\] the TCP may leave the vertical line.
    pub(crate) drop: f64,
    /// How far \[m\] from the vertical line the TCP may be further down.
    pub(crate) lateral: f64,
}

/// Fraction of the cell's `approach_height` the TCP may be below a line top while it leaves
/// the vertical line ([`TopCorner::drop`]).
const TOP_CORNER_DROP: f64 = 0.5;

/// Horizontal distance \[m\] from the vertical line the TCP keeps further below the top
/// ([`TopCorner::lateral`]): the 0.1 mm of the line's own spline and as much again for the
/// transfer's start.
const TOP_CORNER_LATERAL: f64 = 5e-4;

impl TopCorner {
    /// The rule for `cell`'s line tops.
    pub(crate) fn for_cell(cell: &Cell) -> Self {
        Self {
            drop: TOP_CORNER_DROP * cell.motion.approach_height,
            lateral: TOP_CORNER_LATERAL,
        }
    }

    /// Whether the TCP at `tcp` keeps the rule for the top at `top`.
    fn keeps(&self, top: &Vector3<f64>, tcp: &Vector3<f64>) -> bool {
        tcp.z >= top.z - self.drop || (tcp.x - top.x).hypot(tcp.y - top.y) <= self.lateral
    }
}

/// How many times slower the shorter section at a line top may run so that the two motions
/// overlap more (tried in order by [`time_piece`]).
const CORNER_SLOW_DOWNS: [f64; 6] = [1.0, 1.005, 1.01, 1.02, 1.04, 1.08];

/// A timed piece: the trajectory, and per waypoint of the piece whether it is a line top
/// passed without stopping.
#[derive(Debug, Clone)]
pub(crate) struct TimedPiece {
    /// The trajectory.
    pub(crate) timed: motion::timing::TimedPath,
    /// Per waypoint of the piece: a top passed without stopping.
    pub(crate) rounded: Vec<bool>,
}

/// Times one gripper-to-gripper piece (its waypoints and stops, repeats dropped) with the
/// timing layer, jerk-limited section by section (stop to stop): a single segment as an
/// S-curve, a gently turning line as a spline through its points with an S-curve of its
/// parameter, anything else time-optimal with blends within [`VIA_TOLERANCE`] and the
/// moving-average filter. The piece stops at the gripper and at each detour waypoint. At the
/// top of a line that meets a transfer, with a `corner` rule, the transfer begins before the
/// line ends by as much as the limits and the rule allow (one section through a smooth
/// corner, the robot keeping to the vertical line while near the bar); without one, or where
/// no overlap fits, the robot stops there. With speed zones, each section is slowed down as a
/// whole, and the tops are passed only where that is faster. The pipeline and the in-the-loop
/// time model both use it, so predicted and planned cycle times agree. `None` when the piece
/// does not move.
pub(crate) fn time_piece(
    robot: &Robot,
    zones: &[SpeedZone],
    corner: Option<&TopCorner>,
    piece: &Piece,
) -> Result<Option<TimedPiece>, motion::timing::TimingError> {
    use motion::sample::Timed;
    use motion::timing::{retime, TimingOptions};
    let options = TimingOptions {
        via_tolerance: VIA_TOLERANCE,
        limit_jerk: true,
        filter_acceleration_scales: FILTER_ACCELERATION_SCALES.to_vec(),
        ..TimingOptions::default()
    };
    let n = piece.path.waypoints.len();
    let mut pts: Vec<Joints> = Vec::with_capacity(n);
    let mut stops: Vec<bool> = Vec::with_capacity(n);
    // per kept point, the piece's waypoints it stands for
    let mut owners: Vec<Vec<usize>> = Vec::with_capacity(n);
    for (i, q) in piece.path.waypoints.iter().enumerate() {
        let stop = piece.path.stops.get(i).copied().unwrap_or(false);
        match (pts.last(), stops.last_mut(), owners.last_mut()) {
            (Some(p), Some(s), Some(o)) if joint_gap(p, q) <= 1e-9 => {
                *s |= stop;
                o.push(i);
            }
            _ => {
                pts.push(*q);
                stops.push(stop);
                owners.push(vec![i]);
            }
        }
    }
    if pts.len() < 2 {
        return Ok(None);
    }
    let plain = retime(
        &JointPath::with_stops(pts.clone(), stops),
        &robot.limits,
        &options,
    )?;
    // the kept points that are interior line tops: the corners the timing may pass
    let tops: Vec<usize> = match corner {
        Some(_) => (1..pts.len() - 1)
            .filter(|&k| {
                owners[k]
                    .iter()
                    .any(|&i| piece.tops.get(i).copied().unwrap_or(false))
            })
            .collect(),
        None => Vec::new(),
    };
    // The zones first: a transfer through one is capped near it, and its ends, near the bars,
    // can still be joined to the lines.
    let mut zoned = plain;
    if !zones.is_empty() {
        motion::zone::slow_down_for_zones(&mut zoned.trajectory, robot, zones);
    }
    // The trajectory with the tops of `chosen` (a bit set over `tops`) passed where that
    // gains time, one after the other, and which were passed.
    let with = |chosen: usize| -> (motion::timing::TimedPath, Vec<bool>) {
        let mut t = zoned.clone();
        let mut rounded = vec![false; n];
        for (c, &k) in tops.iter().enumerate() {
            let Some(rule) = corner.filter(|_| chosen & (1 << c) != 0) else {
                continue;
            };
            let traj = &t.trajectory;
            let at = traj.waypoint_times[k];
            let Some(s) = (1..traj.sections.len()).find(|&s| (traj.starts[s] - at).abs() < 1e-9)
            else {
                continue;
            };
            let top = robot.tcp_pose(&pts[k]).translation.vector;
            if let Some((overlap, slowed, factor)) = corner_at(robot, &options, rule, &top, traj, s)
            {
                let mut factors = vec![1.0; traj.sections.len()];
                factors[slowed] = factor;
                t.trajectory.slow_down(&factors);
                t.trajectory.overlap_sections(s, overlap);
                for &i in &owners[k] {
                    rounded[i] = true;
                }
            }
        }
        if !zones.is_empty() {
            motion::zone::slow_down_for_zones(&mut t.trajectory, robot, zones);
        }
        (t, rounded)
    };
    let all = (1usize << tops.len()) - 1;
    let mut best = with(all);
    if !zones.is_empty() && tops.len() <= 3 {
        // a passed top joins the line to the transfer: a zone that slows one slows both
        for chosen in (0..all).rev() {
            let t = with(chosen);
            if t.0.trajectory.duration() < best.0.trajectory.duration() {
                best = t;
            }
        }
    }
    Ok(Some(TimedPiece {
        timed: best.0,
        rounded: best.1,
    }))
}

/// How section `s` of `traj` may begin before section `s − 1` ends at a line top at `top`
/// (the TCP there): the overlap \[s\], the section slowed down for it (the shorter one) and by
/// how much, when that gains time. The jerks add where both motions use a joint, and a
/// slightly slower shorter section (the line) leaves room for the other's: the factors of
/// [`CORNER_SLOW_DOWNS`] are tried in order until one gains no more than the best so far. The
/// overlap never reaches back into an earlier overlap of section `s − 1`.
fn corner_at(
    robot: &Robot,
    options: &motion::timing::TimingOptions,
    rule: &TopCorner,
    top: &Vector3<f64>,
    traj: &motion::timing::Trajectory,
    s: usize,
) -> Option<(f64, usize, f64)> {
    let (first, next) = (&traj.sections[s - 1], &traj.sections[s]);
    let earlier = match first.parts().split_last() {
        Some((_, before)) => before
            .iter()
            .map(|(begin, part)| begin + part.duration())
            .fold(0.0, f64::max),
        None => 0.0,
    };
    let own = first.duration() - earlier * first.time_scale();
    let most = (0.5 * next.duration()).min(match first.parts().last() {
        Some(_) => own,
        None => 0.5 * own,
    });
    let slowed = if first.duration() <= next.duration() {
        s - 1
    } else {
        s
    };
    let short = traj.sections[slowed].duration();
    let pair = |factor: f64| {
        let mut pair = [first.clone(), next.clone()];
        pair[slowed + 1 - s].slow_down(factor);
        pair
    };
    let mut keeps = |q: &Joints| rule.keeps(top, &robot.tcp_pose(q).translation.vector);
    // (gain, overlap, factor), compared on the 1 ms grid; the best is confirmed
    let mut best: Option<(f64, f64, f64)> = None;
    for &factor in &CORNER_SLOW_DOWNS {
        let [a, b] = pair(factor);
        let margin = options.limit_margin;
        let overlap =
            motion::timing::rough_corner_overlap(&a, &b, &robot.limits, margin, most, &mut keeps);
        let gain = overlap - (factor - 1.0) * short;
        match best {
            Some((g, _, _)) if gain <= g && g > 0.0 => break,
            Some((g, _, _)) if gain <= g => {}
            _ => best = Some((gain, overlap, factor)),
        }
    }
    let (_, rough, factor) = best.filter(|b| b.0 > 0.0)?;
    let [a, b] = pair(factor);
    let overlap = motion::timing::confirm_corner_overlap(
        &a,
        &b,
        &robot.limits,
        options.limit_margin,
        rough,
        &mut keeps,
    );
    (overlap - (factor - 1.0) * short > 0.0).then_some((overlap, slowed, factor))
}

/// `seg` as it runs with the zones: a straight joint motion capped near them when that is
/// faster ([`capped_segment`]), its profile (and a line's) slowed as a whole by the factor
/// the zones need ([`zone_factor`], returned too; its KRL speeds and the stop-everywhere
/// timing of a line use it).
fn zoned(robot: &Robot, zones: &[SpeedZone], mut seg: Segment) -> (Segment, f64) {
    let factor = zone_factor(robot, zones, &seg);
    let capped = capped_segment(robot, zones, &seg, factor);
    if let Segment::Joint { profile, .. } | Segment::Line { profile, .. } = &mut seg {
        *profile = profile.stretched(factor);
    }
    if let Segment::Joint { capped: c, .. } = &mut seg {
        *c = capped;
    }
    (seg, factor)
}

/// A capped profile for the straight joint segment `seg` that needs to run `factor` (> 1)
/// times slower as a whole for the zones, when one is faster and keeps the zones
/// (`motion::zone::capped_straight` at the robot's full limits, as [`joint_s_curve`]).
fn capped_segment(
    robot: &Robot,
    zones: &[SpeedZone],
    seg: &Segment,
    factor: f64,
) -> Option<motion::timing::capped::CappedCurve> {
    let Segment::Joint {
        q0, q1, profile, ..
    } = seg
    else {
        return None;
    };
    if factor <= 1.0 {
        return None;
    }
    let dir: Joints = std::array::from_fn(|i| q1[i] - q0[i]);
    let limits = motion::zone::straight_limits(robot, &dir, 1.0);
    let whole = factor * profile.duration;
    let curve = motion::zone::capped_straight(robot, zones, q0, &dir, 1.0, limits, whole)?;
    let candidate = Segment::Joint {
        q0: *q0,
        q1: *q1,
        profile: *profile,
        capped: Some(curve.clone()),
    };
    (zone_factor(robot, zones, &candidate) <= 1.0).then_some(curve)
}

/// How many times slower segment `seg` must run for the TCP to keep the zones' speeds
/// (`motion::zone::slow_down_factor` on its samples; 1 without zones).
fn zone_factor(robot: &Robot, zones: &[SpeedZone], seg: &Segment) -> f64 {
    let q0 = match seg {
        Segment::Joint { q0, .. } => *q0,
        // a line's TCP follows the line at the speed of its profile
        Segment::Line {
            from,
            direction,
            profile,
            ..
        } => {
            return motion::zone::slow_down_factor_tcp(zones, profile.duration, |t| {
                let (s, speed, _, _) = profile.at(t);
                (
                    nalgebra::Point3::from(from.translation.vector + direction * s),
                    speed.abs(),
                )
            })
        }
        Segment::Dwell { .. } => return 1.0,
    };
    let duration = seg.duration();
    let mut near = q0;
    motion::zone::slow_down_factor(robot, zones, duration, |t| {
        let p = evaluate(robot, seg, t, &near);
        near = p.positions;
        (p.positions, p.velocities)
    })
}

/// What [`blended`] gives: the samples, the end time of every piece but the last (= the
/// gripper events), the total duration, and per piece and waypoint whether it is a line top
/// passed without stopping.
type Blended = (Vec<Point>, Vec<f64>, f64, Vec<Vec<bool>>);

/// Times every gripper-to-gripper piece with the timing layer ([`time_piece`]), joins them
/// with the dwells and samples the whole on one grid.
fn blended(
    robot: &Robot,
    zones: &[SpeedZone],
    corner: Option<&TopCorner>,
    pieces: &[Piece],
    dwell: f64,
    period: f64,
) -> Result<Blended, PlanError> {
    use motion::sample::Timed;
    // (start, trajectory or rest pose, duration)
    let mut spans: Vec<(f64, Option<motion::timing::Trajectory>, Joints, f64)> = Vec::new();
    let mut ends = Vec::new();
    let mut t = 0.0;
    // The same piece (bit for bit: same bars, levels and detour) recurs often; it is timed
    // once. Only looked up, never iterated: the output does not depend on the map's order.
    let mut timed_pieces: std::collections::HashMap<Vec<u64>, Option<TimedPiece>> =
        std::collections::HashMap::new();
    let mut rounded = Vec::with_capacity(pieces.len());
    let debug = std::env::var_os("TAMP_DEBUG_TIMING").is_some();
    for (i, piece) in pieces.iter().enumerate() {
        let last = *piece.path.waypoints.last().unwrap_or(&[0.0; 6]);
        let key: Vec<u64> = piece
            .path
            .waypoints
            .iter()
            .flat_map(|q| q.map(f64::to_bits))
            .chain(piece.path.stops.iter().map(|&s| u64::from(s)))
            .chain(piece.tops.iter().map(|&s| u64::from(s)))
            .collect();
        let timed = match timed_pieces.get(&key) {
            Some(known) => known.clone(),
            None => {
                let fresh = time_piece(robot, zones, corner, piece)?;
                timed_pieces.insert(key, fresh.clone());
                fresh
            }
        };
        rounded.push(
            timed
                .as_ref()
                .map_or_else(|| vec![false; piece.tops.len()], |t| t.rounded.clone()),
        );
        if let Some(TimedPiece { timed, .. }) = timed {
            let d = timed.trajectory.duration();
            if debug {
                eprintln!(
                    "piece {i}: {d:.3} s {:?} stops {:?}",
                    timed.stats, piece.path.stops
                );
                for (k, sec) in timed.trajectory.sections.iter().enumerate() {
                    eprintln!(
                        "  section {k} at {:.3}: {:.3} s, window {:.3}",
                        t + timed.trajectory.starts[k],
                        sec.duration(),
                        sec.window
                    );
                }
            }
            spans.push((t, Some(timed.trajectory), last, d));
            t += d;
        }
        if i + 1 < pieces.len() {
            ends.push(t);
            spans.push((t, None, last, dwell));
            t += dwell;
        }
    }
    let total = t;
    let count = (total / period).floor() as usize;
    let mut times: Vec<f64> = (0..=count).map(|k| k as f64 * period).collect();
    if total - count as f64 * period > 1e-6 {
        times.push(total);
    }
    let mut out = Vec::with_capacity(times.len());
    let mut k = 0;
    for time in times {
        while k + 1 < spans.len() && time > spans[k].0 + spans[k].3 + 1e-12 {
            k += 1;
        }
        let (start, traj, at, _) = &spans[k];
        let p = match traj {
            Some(tr) => {
                let s = tr.sample_at(time - start);
                Point {
                    time,
                    positions: s.positions,
                    velocities: s.velocities,
                    accelerations: s.accelerations,
                    jerks: s.jerks,
                }
            }
            None => Point { time, ..rest(at) },
        };
        out.push(p);
    }
    Ok((out, ends, total, rounded))
}

pub(crate) fn joint_gap(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max)
}

/// A sample at rest at `q` (the time is set by the caller).
fn rest(q: &Joints) -> Point {
    Point {
        time: 0.0,
        positions: *q,
        velocities: [0.0; 6],
        accelerations: [0.0; 6],
        jerks: [0.0; 6],
    }
}

/// Evaluates the segments at `t` within segment `seg` (local time `tau`).
fn evaluate(robot: &Robot, seg: &Segment, tau: f64, near: &Joints) -> Point {
    match seg {
        Segment::Joint {
            q0,
            q1,
            profile,
            capped,
        } => {
            let (s, sd, sdd, sddd) = match capped {
                Some(c) => c.at(tau),
                None => profile.at(tau),
            };
            let mut p = rest(q0);
            for i in 0..6 {
                let d = q1[i] - q0[i];
                p.positions[i] = q0[i] + d * s;
                p.velocities[i] = d * sd;
                p.accelerations[i] = d * sdd;
                p.jerks[i] = d * sddd;
            }
            p
        }
        Segment::Line {
            from,
            direction,
            profile,
            ..
        } => {
            // positions by IK on the line; derivatives by the chain rule over the path
            // parameter s [m] (d1, d2, d3 = first to third derivative of q in s, by central
            // differences of the IK): q̇ = d1 ṡ, q̈ = d2 ṡ² + d1 s̈,
            // jerk = d3 ṡ³ + 3 d2 ṡ s̈ + d1 (d s̈/dt); exact rest at the ends
            let at = |s: f64, near: &Joints| -> Joints {
                let pose = Isometry3::from_parts(
                    Translation3::from(from.translation.vector + direction * s),
                    from.rotation,
                );
                robot
                    .inverse_near(&pose, near)
                    .solutions
                    .first()
                    .map(|s| s.joints)
                    .unwrap_or(*near)
            };
            let (s, sd, sdd, sddd) = profile.at(tau);
            let q = at(s, near);
            let h = 5e-4;
            let qp = at(s + h, &q);
            let qm = at(s - h, &q);
            let qpp = at(s + 2.0 * h, &qp);
            let qmm = at(s - 2.0 * h, &qm);
            let mut p = rest(&q);
            for i in 0..6 {
                let d1 = (qp[i] - qm[i]) / (2.0 * h);
                let d2 = (qp[i] - 2.0 * q[i] + qm[i]) / (h * h);
                let d3 = (qpp[i] - 2.0 * qp[i] + 2.0 * qm[i] - qmm[i]) / (2.0 * h * h * h);
                p.velocities[i] = d1 * sd;
                p.accelerations[i] = d2 * sd * sd + d1 * sdd;
                p.jerks[i] = d3 * sd * sd * sd + 3.0 * d2 * sd * sdd + d1 * sddd;
            }
            p
        }
        Segment::Dwell { q, .. } => rest(q),
    }
}

fn sample(robot: &Robot, segments: &[Segment], period: f64) -> Vec<Point> {
    let total: f64 = segments.iter().map(Segment::duration).sum();
    let count = (total / period).floor() as usize;
    let mut times: Vec<f64> = (0..=count).map(|k| k as f64 * period).collect();
    if total - count as f64 * period > 1e-6 {
        times.push(total);
    }
    let mut out = Vec::with_capacity(times.len());
    let (mut seg, mut start) = (0, 0.0);
    let mut near = segments.first().map(Segment::end).unwrap_or([0.0; 6]);
    if let Some(Segment::Joint { q0, .. } | Segment::Line { q0, .. }) = segments.first() {
        near = *q0;
    }
    for t in times {
        while seg + 1 < segments.len() && t > start + segments[seg].duration() + 1e-12 {
            start += segments[seg].duration();
            seg += 1;
        }
        let mut p = evaluate(robot, &segments[seg], t - start, &near);
        p.time = t;
        near = p.positions;
        out.push(p);
    }
    out
}

/// The blended timing of `pieces` (the builder's, the current one last) with the top rule
/// `corner` (none: stop at every line top): the samples and the cycle time; sets the gripper
/// events' times and the KRL approximation of the tops (passed: approximated).
fn timed_blended(
    robot: &Robot,
    cell: &Cell,
    b: &mut Builder,
    pieces: &[Piece],
    corner: Option<&TopCorner>,
) -> Result<(Vec<Point>, f64), PlanError> {
    let (points, ends, total, rounded) = blended(
        robot,
        &b.zones,
        corner,
        pieces,
        cell.motion.gripper_dwell,
        cell.motion.sample_period,
    )?;
    for (e, t) in b.events.iter_mut().zip(ends) {
        e.time = t;
    }
    // the robot does not stop at a top passed by the timing: approximated in KRL too
    let last = b.krl.iter().rposition(|s| matches!(s, KrlStep::Ptp { .. }));
    for &(piece, waypoint, step) in &b.top_steps {
        let passed = rounded
            .get(piece)
            .and_then(|r| r.get(waypoint))
            .copied()
            .unwrap_or(false);
        if let Some(KrlStep::Ptp { approximate, .. }) = b.krl.get_mut(step) {
            *approximate = passed && Some(step) != last;
        }
    }
    Ok((points, total))
}

/// Checks every sample against the position, velocity, acceleration and jerk limits; the jerk
/// twice: as reported by the timing, and as the finite difference of the accelerations between
/// consecutive samples (what a controller replaying the samples sees). Returns the worst margin.
fn validate_limits(robot: &Robot, points: &[Point]) -> Result<LimitMargin, PlanError> {
    let l = &robot.limits;
    let names = robot.chain.joint_names();
    let mut worst = LimitMargin {
        quantity: "velocity".into(),
        joint: names[0].clone(),
        margin: 1.0,
        time: 0.0,
    };
    let tol = 1e-6;
    for (k, p) in points.iter().enumerate() {
        let next = points.get(k + 1).filter(|n| n.time > p.time);
        for (i, name) in names.iter().enumerate().take(6) {
            let q = p.positions[i];
            let range = l.upper[i] - l.lower[i];
            let fd = next.map_or(0.0, |n| {
                (n.accelerations[i] - p.accelerations[i]) / (n.time - p.time)
            });
            let rate = |quantity: &'static str, value: f64, limit: f64| {
                (quantity, 1.0 - value.abs() / limit, value, limit)
            };
            let checks = [
                (
                    "position",
                    (q - l.lower[i]).min(l.upper[i] - q) / range,
                    q,
                    if q < l.lower[i] {
                        l.lower[i]
                    } else {
                        l.upper[i]
                    },
                ),
                rate("velocity", p.velocities[i], l.max_velocity[i]),
                rate("acceleration", p.accelerations[i], l.max_acceleration[i]),
                rate("jerk", p.jerks[i], l.max_jerk[i]),
                rate("jerk between samples", fd, l.max_jerk[i]),
            ];
            for (quantity, margin, value, limit) in checks {
                if margin < -tol {
                    return Err(PlanError::LimitExceeded {
                        quantity,
                        joint: name.clone(),
                        time: p.time,
                        value,
                        limit,
                    });
                }
                if margin < worst.margin {
                    worst = LimitMargin {
                        quantity: quantity.into(),
                        joint: name.clone(),
                        margin,
                        time: p.time,
                    };
                }
            }
        }
    }
    Ok(worst)
}

/// Checks every sample whose TCP lies in a reduced-speed zone against the zone's speed (the
/// TCP's speed from the Jacobian and the sample's joint velocities), and returns per zone the
/// highest speed inside and the time spent inside.
fn validate_zones(
    robot: &Robot,
    zones: &[SpeedZone],
    points: &[Point],
    period: f64,
) -> Result<Vec<ZoneSpeed>, PlanError> {
    let mut out: Vec<ZoneSpeed> = zones
        .iter()
        .map(|z| ZoneSpeed {
            zone: z.name.clone(),
            max_speed: z.max_speed,
            peak_speed: 0.0,
            time_inside: 0.0,
        })
        .collect();
    if zones.is_empty() {
        return Ok(out);
    }
    let mut jac = nalgebra::Matrix6xX::zeros(robot.chain.dof());
    for p in points {
        let (tcp, v) = motion::zone::tcp_motion(robot, &p.positions, &p.velocities, &mut jac);
        let speed = v.norm();
        for (zone, report) in zones.iter().zip(&mut out) {
            if !zone.contains(&tcp) {
                continue;
            }
            if speed > zone.max_speed * (1.0 + 1e-6) {
                return Err(PlanError::ZoneSpeedExceeded {
                    zone: zone.name.clone(),
                    time: p.time,
                    speed,
                    limit: zone.max_speed,
                });
            }
            report.peak_speed = report.peak_speed.max(speed);
            report.time_inside += period;
        }
    }
    Ok(out)
}

/// Gap left between stacked discs, and between a disc and what it stands on, in the collision
/// model only: resting contact is not a collision \[m\].
const CONTACT_GAP: f64 = 1e-4;

/// The collision world of the cell at the start: robot, gripper (open for the largest disc),
/// table, bars, and every disc on bar 1.
pub fn collision_world(
    cell: &Cell,
    robot: &Robot,
) -> Result<motion::world::CollisionWorld, PlanError> {
    let n = cell.discs.count;
    let mut world = fixed_world(cell, robot)?;
    for d in 1..=n {
        world.add_obstacle(disc_obstacle(cell, d, 1, n - d)?)?;
    }
    Ok(world)
}

/// The robot with its open gripper and the cell's fixed bodies: table, bars and fixtures, no
/// discs, no clearances. [`collision_world`] adds the discs; `reach` measures clearance in it.
pub(crate) fn fixed_world(
    cell: &Cell,
    robot: &Robot,
) -> Result<motion::world::CollisionWorld, PlanError> {
    use motion::world::{CollisionWorld, Obstacle, WorldOptions};
    let mut world = CollisionWorld::new(
        robot,
        cell.open_opening(cell.discs.count.max(1)),
        WorldOptions {
            default_clearance: 0.0,
        },
    )?;
    let t = &cell.table;
    world.add_obstacle(Obstacle::cuboid(
        "table",
        Isometry3::translation(t.center[0], t.center[1], t.top - t.size[2] / 2.0),
        Vector3::new(t.size[0] / 2.0, t.size[1] / 2.0, t.size[2] / 2.0),
    ))?;
    for (i, b) in cell.bars.iter().enumerate() {
        world.add_obstacle(Obstacle::cylinder(
            format!("bar_{}", i + 1),
            Isometry3::translation(b.position[0], b.position[1], b.position[2] + b.height / 2.0),
            b.height / 2.0,
            b.radius,
        ))?;
    }
    for f in &cell.obstacles {
        world.add_obstacle(Obstacle::cuboid(
            f.name.clone(),
            Isometry3::translation(f.center[0], f.center[1], f.center[2]),
            Vector3::new(f.size[0] / 2.0, f.size[1] / 2.0, f.size[2] / 2.0),
        ))?;
    }
    Ok(world)
}

pub(crate) fn disc_obstacle(
    cell: &Cell,
    disc: usize,
    bar: usize,
    level: usize,
) -> Result<motion::world::Obstacle, PlanError> {
    use motion::world::Obstacle;
    let c = cell.disc_center(bar, level);
    let pose = Isometry3::translation(c.x, c.y, c.z);
    let half = cell.discs.thickness / 2.0 - CONTACT_GAP;
    let r = cell.disc_diameters()[disc - 1] / 2.0;
    Ok(match cell.discs.shape {
        DiscShape::Ring => Obstacle::ring(
            format!("disc_{disc}"),
            pose,
            half,
            cell.hole_diameter() / 2.0,
            r,
        )?,
        DiscShape::Cube => Obstacle::cuboid(format!("disc_{disc}"), pose, Vector3::new(r, r, half)),
    })
}

/// The world the transfers are planned in: [`collision_world`] with the cell's clearances.
pub(crate) fn planning_world(
    cell: &Cell,
    robot: &Robot,
) -> Result<motion::world::CollisionWorld, PlanError> {
    let mut world = collision_world(cell, robot)?;
    let c = &cell.clearances;
    let names: Vec<String> = world.body_names().iter().map(|s| s.to_string()).collect();
    let statics: Vec<&String> = names
        .iter()
        .filter(|n| {
            *n == "table"
                || n.starts_with("bar_")
                || n.starts_with("disc_")
                || cell.obstacles.iter().any(|f| &f.name == *n)
        })
        .collect();
    let robot_bodies: Vec<&String> = names.iter().filter(|n| !statics.contains(n)).collect();
    for r in &robot_bodies {
        for s in &statics {
            world.set_clearance(r, s, c.robot)?;
        }
        for r2 in &robot_bodies {
            if r < r2 && !world.is_allowed(r, r2) {
                world.set_clearance(r, r2, c.self_collision)?;
            }
        }
    }
    Ok(world)
}

/// The final check: the straight joint-space motion between every pair of consecutive samples,
/// with the carried disc attached between its pick and its place; and the least distance
/// between the robot (links, gripper) and anything else, every 25th sample.
///
/// Soundness: pair by pair, along each stretch of samples the world stays the same on
/// (`CollisionWorld::certify_path`), every state between samples is proven free, either by a
/// margin measured at an earlier sample (no point of a body moves more than the displacement
/// bound of the joints' total variation since that sample; for a self pair only the joints
/// between its bodies) or, near contacts where margins are too small for that (the disc on the
/// bar, pick and place), by a swept proof: the hull of each part's poses over the next samples,
/// grown by the bound on how far the motion between samples strays from straight chords, is
/// separated from the other body. Both are stronger than any finite-resolution check. Where
/// neither proves a pair, the sample pair is checked by `check_motion` at `check_resolution`,
/// which never lets a point move more than the resolution between checked states.
fn validate_collisions(
    cell: &Cell,
    robot: &Robot,
    points: &[Point],
    events: &[Event],
) -> Result<(crate::export::LeastClearance, usize), PlanError> {
    let mut world = collision_world(cell, robot)?;
    let resolution = cell.motion.check_resolution;
    let mut least = crate::export::LeastClearance {
        distance: f64::INFINITY,
        body_a: String::new(),
        body_b: String::new(),
        time: 0.0,
    };
    let mut checks = 0;
    let mut next_event = 0;
    let mut certificates = motion::world::PairCertificates::default();
    let mut fallbacks = 0usize;
    let positions: Vec<Joints> = points.iter().map(|p| p.positions).collect();
    // The current stretch of samples the world stays the same along: `start..=end`.
    let (mut start, mut end) = (0, 0);
    for (k, p) in points.iter().enumerate() {
        let mut changed = k == 0;
        while next_event < events.len() && events[next_event].time <= p.time + 1e-9 {
            let e = &events[next_event];
            match e.kind {
                EventKind::Pick => {
                    world.attach_obstacle(&format!("disc_{}", e.disc), &p.positions)?
                }
                EventKind::Place => {
                    world.detach_to_world(&p.positions)?;
                }
            }
            next_event += 1;
            changed = true;
        }
        if changed {
            certificates.clear();
            start = k;
            end = match events.get(next_event) {
                Some(e) => (k + 1..points.len())
                    .find(|&j| e.time <= points[j].time + 1e-9)
                    .unwrap_or(points.len() - 1),
                None => points.len() - 1,
            };
        }
        // check_motion checks both ends: the state alone only for the last sample
        if k + 1 == points.len() {
            if let Some(c) = world.in_collision(&p.positions) {
                return Err(PlanError::Collision {
                    a: c.a,
                    b: c.b,
                    time: p.time,
                });
            }
        } else {
            // Each certificate attempt counts as a check, as each state of `check_motion` does.
            checks += 1;
            if !world.certify_path(&mut certificates, &positions[start..=end], k - start)? {
                // Near a contact: the 1 mm check of the segment.
                let c = world.check_motion(&p.positions, &points[k + 1].positions, resolution)?;
                fallbacks += 1;
                checks += c.states_checked;
                if let Some(c) = c.collision {
                    return Err(PlanError::Collision {
                        a: c.contact.a,
                        b: c.contact.b,
                        time: p.time + c.fraction * (points[k + 1].time - p.time),
                    });
                }
            }
        }
        // the least distance on a 100 ms grid (the motion checks above cover every sample)
        if k % 25 != 0 {
            continue;
        }
        // the robot's clearance: the carried disc is set down onto its support, so its pairs
        // are checked (above) but not counted here
        let carried = world.attached().map(str::to_owned);
        let is_carried = |d: &motion::world::DistanceReport| {
            carried
                .as_deref()
                .is_some_and(|c| d.body_a == c || d.body_b == c)
        };
        let pairs = world.closest_pairs(&p.positions, least.distance.min(0.1))?;
        if let Some(d) = pairs.into_iter().find(|d| !is_carried(d)) {
            if d.distance < least.distance {
                least = crate::export::LeastClearance {
                    distance: d.distance,
                    body_a: d.body_a,
                    body_b: d.body_b,
                    time: p.time,
                };
            }
        }
    }
    if std::env::var_os("TAMP_DEBUG_VALIDATION").is_some() {
        eprintln!(
            "validation: {} samples, {} fallbacks, {} margins, {} swept proofs, {} states",
            points.len(),
            fallbacks,
            certificates.measured,
            certificates.swept,
            checks
        );
    }
    Ok((least, checks))
}

fn geometry_of(cell: &Cell, disc: usize) -> Geometry {
    let d = cell.disc_diameters()[disc - 1];
    let t = cell.discs.thickness;
    match cell.discs.shape {
        DiscShape::Ring => Geometry::Cylinder {
            radius: d / 2.0,
            height: t,
            inner_radius: Some(cell.hole_diameter() / 2.0),
        },
        DiscShape::Cube => Geometry::Box { size: [d, d, t] },
    }
}

fn primitive_geometry(p: &Primitive) -> Option<Geometry> {
    match *p {
        Primitive::Cuboid { half_extents } => Some(Geometry::Box {
            size: [
                2.0 * half_extents.x,
                2.0 * half_extents.y,
                2.0 * half_extents.z,
            ],
        }),
        Primitive::Cylinder {
            half_height,
            radius,
        } => Some(Geometry::Cylinder {
            radius,
            height: 2.0 * half_height,
            inner_radius: None,
        }),
        _ => None,
    }
}

fn static_scene(cell: &Cell) -> Vec<SceneObject> {
    let t = &cell.table;
    let mut out = vec![SceneObject {
        name: "table".into(),
        geometry: Geometry::Box { size: t.size },
        pose: matrix4(&Isometry3::translation(
            t.center[0],
            t.center[1],
            t.top - t.size[2] / 2.0,
        )),
    }];
    for (i, b) in cell.bars.iter().enumerate() {
        out.push(SceneObject {
            name: format!("bar_{}", i + 1),
            geometry: Geometry::Cylinder {
                radius: b.radius,
                height: b.height,
                inner_radius: None,
            },
            pose: matrix4(&Isometry3::translation(
                b.position[0],
                b.position[1],
                b.position[2] + b.height / 2.0,
            )),
        });
    }
    for f in &cell.obstacles {
        out.push(SceneObject {
            name: f.name.clone(),
            geometry: Geometry::Box { size: f.size },
            pose: matrix4(&Isometry3::translation(
                f.center[0],
                f.center[1],
                f.center[2],
            )),
        });
    }
    out
}

/// Plans the whole cell: learning, poses, IK, segments, timing, validation, scene.
///
/// # Errors
/// [`PlanError`] for an invalid cell, an unreachable pose (which disc, bar, level, why), a
/// configuration change along a line, or a limit broken by a sample.
pub fn plan(cell: &Cell, options: &PlanOptions) -> Result<Plan, PlanError> {
    plan_with_progress(cell, options, &mut |_| {})
}

/// [`plan`], calling `progress` with the name of each stage as it starts.
pub fn plan_with_progress(
    cell: &Cell,
    options: &PlanOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<Plan, PlanError> {
    let started = Instant::now();
    let mut stages = Vec::new();
    let stage = |name: &str, since: &mut Instant, stages: &mut Vec<StageTime>| {
        stages.push(StageTime {
            stage: name.into(),
            seconds: since.elapsed().as_secs_f64(),
        });
        *since = Instant::now();
    };
    let mut clock = Instant::now();
    progress("cell");
    let cell = match options.discs {
        Some(n) => cell.clone().with_discs(n),
        None => cell.clone(),
    };
    cell.validate()?;
    let robot = robot_for(&cell)?;
    stage("cell", &mut clock, &mut stages);

    progress("task");
    let n = cell.discs.count;
    let (spec, learn) = task_spec(&cell);
    let (program, in_the_loop) = crate::feasibility::task_program(
        &cell,
        &robot,
        &spec,
        &learn,
        options.feasibility,
        options.task_costs,
    )?;
    stage("task", &mut clock, &mut stages);

    progress("motion");
    let mut b = Builder {
        cell: &cell,
        robot: &robot,
        segments: Vec::new(),
        krl: Vec::new(),
        events: Vec::new(),
        time: 0.0,
        q: HOME,
        pieces: Vec::new(),
        current: Piece {
            path: JointPath::with_stops(Vec::new(), Vec::new()),
            tops: Vec::new(),
        },
        top_steps: Vec::new(),
        world: planning_world(&cell, &robot)?,
        planned: 0,
        zones: cell.speed_zones.iter().map(|z| z.to_zone()).collect(),
        zone_factors: Vec::new(),
    };
    let above = approach_joints(&cell, &robot);
    let start = approach_error(&above, 1, n, n - 1)?;
    b.q = start;
    b.waypoint(start, true);
    b.krl.push(KrlStep::Ptp {
        target: start,
        approximate: false,
        vel_axis: [20; 6],
        acc_axis: [20; 6],
    });
    let mut moves = 0;
    let mut held: Option<usize> = None;
    for step in &program.steps {
        match *step {
            TaskStep::Move { bar, level, .. } => {
                let disc = held.unwrap_or(0);
                let q1 = approach_error(&above, bar, disc, level)?;
                b.transfer(q1, disc, bar, held.is_some())?;
            }
            TaskStep::Pick { disc, bar, level } | TaskStep::Place { disc, bar, level } => {
                let picking = matches!(step, TaskStep::Pick { .. });
                let what = if picking { "pick" } else { "place" };
                let top = cell.approach_pose(bar.into());
                let grasp = cell.grasp_pose(bar.into(), level);
                b.ik(&grasp, &b.q, what, disc, bar, level)?;
                b.line(top, grasp, what, disc, bar, level)?;
                if picking {
                    b.gripper(EventKind::Pick, disc, bar);
                    b.world.attach_obstacle(&format!("disc_{disc}"), &b.q)?;
                    held = Some(disc);
                } else {
                    b.gripper(EventKind::Place, disc, bar);
                    b.world.detach_to_world(&b.q)?;
                    held = None;
                    moves += 1;
                }
                b.line(grasp, top, "retreat", disc, bar, level)?;
            }
        }
    }
    stage("motion", &mut clock, &mut stages);

    if let Some(KrlStep::Ptp { approximate, .. }) = b
        .krl
        .iter_mut()
        .rev()
        .find(|s| matches!(s, KrlStep::Ptp { .. }))
    {
        *approximate = false;
    }
    progress("timing");
    let period = cell.motion.sample_period;
    let corner = TopCorner::for_cell(&cell);
    let mut pieces = Vec::new();
    let (mut points, mut cycle_time) = match options.timing {
        TimingMode::Stops => (
            sample(&robot, &b.segments, period),
            b.segments.iter().map(Segment::duration).sum(),
        ),
        TimingMode::Blended => {
            pieces = std::mem::take(&mut b.pieces);
            pieces.push(b.current.clone());
            timed_blended(&robot, &cell, &mut b, &pieces, Some(&corner))?
        }
    };
    let (mut p2p, mut trapezoids) = (0.0, 0.0);
    for (seg, &factor) in b.segments.iter().zip(&b.zone_factors) {
        let (s_curve, trapezoid) = match seg {
            Segment::Joint { q0, q1, .. } | Segment::Line { q0, q1, .. } => {
                // the references keep the zones too, as the planned motions do: each segment
                // capped near the zones, or else slowed as a whole, as its own S-curve needs.
                // A joint segment is that S-curve, zoned already; a line's is zoned here.
                let profile = joint_s_curve(q0, q1, &robot.limits);
                let (capped, slower) = match seg {
                    Segment::Joint { capped, .. } => (capped.clone(), factor),
                    _ => match zoned(
                        &robot,
                        &b.zones,
                        Segment::Joint {
                            q0: *q0,
                            q1: *q1,
                            profile,
                            capped: None,
                        },
                    ) {
                        (Segment::Joint { capped, .. }, f) => (capped, f),
                        (_, f) => (None, f),
                    },
                };
                let trapezoid = joint_trapezoid_duration(q0, q1, &robot.limits);
                match capped {
                    // the trapezoid keeps its ratio to the S-curve
                    Some(c) => (c.duration, c.duration / profile.duration * trapezoid),
                    None => (slower * profile.duration, slower * trapezoid),
                }
            }
            Segment::Dwell { duration, .. } => (*duration, *duration),
        };
        p2p += s_curve;
        trapezoids += trapezoid;
    }
    stage("timing", &mut clock, &mut stages);

    progress("validation");
    let zones = b.zones.clone();
    let validate = |points: &[Point], events: &[Event]| -> Result<_, PlanError> {
        let worst = validate_limits(&robot, points)?;
        let speed_zones = validate_zones(&robot, &zones, points, period)?;
        let (least, checks) = validate_collisions(&cell, &robot, points, events)?;
        Ok((worst, speed_zones, least, checks))
    };
    let mut validated = validate(&points, &b.events);
    let passed_tops = b.krl.iter().enumerate().any(|(k, s)| {
        matches!(
            s,
            KrlStep::Ptp {
                approximate: true,
                ..
            }
        ) && b.top_steps.iter().any(|t| t.2 == k)
    });
    let mut fallback = false;
    if validated.is_err() && options.timing == TimingMode::Blended && passed_tops {
        // A passed top that the validation refuses (a fixture the top rule knows nothing
        // of): the whole plan stops at the tops instead, and is validated again.
        (points, cycle_time) = timed_blended(&robot, &cell, &mut b, &pieces, None)?;
        validated = validate(&points, &b.events);
        fallback = true;
    }
    let line_tops_passed = b
        .top_steps
        .iter()
        .filter(|t| {
            matches!(
                b.krl.get(t.2),
                Some(KrlStep::Ptp {
                    approximate: true,
                    ..
                })
            )
        })
        .count();
    let (worst, speed_zones, least, checks) = validated?;
    stage("validation", &mut clock, &mut stages);

    progress("scene");
    let scene = build_scene(&cell, &robot, &b.events, cycle_time);
    stage("scene", &mut clock, &mut stages);

    let waypoints = b
        .krl
        .iter()
        .filter(|s| matches!(s, KrlStep::Ptp { .. }))
        .count();
    let summary = Summary {
        discs: n,
        moves,
        cycle_time,
        point_to_point_cycle_time: p2p,
        cycle_time_ratio: if p2p > 0.0 { cycle_time / p2p } else { 1.0 },
        trapezoid_cycle_time: trapezoids,
        trapezoid_ratio: if trapezoids > 0.0 {
            cycle_time / trapezoids
        } else {
            1.0
        },
        planning_time: started.elapsed().as_secs_f64(),
        stages,
        samples: points.len(),
        sample_period: cell.motion.sample_period,
        waypoints,
        worst_limit_margin: worst,
        least_clearance: Some(least),
        collision_checks: checks,
        line_tops: b.top_steps.len(),
        line_tops_passed,
        line_tops_fallback: fallback,
        speed_zones,
        krl: None,
    };
    let output = PlanOutput {
        joint_names: robot.chain.joint_names().to_vec(),
        points,
        events: b.events,
        cell: cell.resolved(),
        summary,
        scene,
        krl: b.krl,
    };
    Ok(Plan {
        output,
        program,
        in_the_loop,
    })
}

fn build_scene(cell: &Cell, robot: &Robot, events: &[Event], cycle_time: f64) -> Scene {
    let n = cell.discs.count;
    // where each disc rests: (bar, level); all on bar 1, disc n at the bottom
    let mut rest: Vec<(usize, usize)> = (1..=n).map(|d| (1, n - d)).collect();
    let mut since = vec![0.0; n];
    let mut poses: Vec<Vec<DiscPose>> = vec![Vec::new(); n];
    let tcp_in_disc = cell.grasp_rotation().inverse();
    let carried =
        matrix4(&(robot.tool.tcp * Isometry3::from_parts(Translation3::identity(), tcp_in_disc)));
    let mut counts = [n, 0, 0];
    let resting = |cell: &Cell, bar: usize, level: usize| {
        let c = cell.disc_center(bar, level);
        matrix4(&Isometry3::from_parts(c.into(), UnitQuaternion::identity()))
    };
    for e in events {
        let d = e.disc - 1;
        let (bar, level) = rest[d];
        match e.kind {
            EventKind::Pick => {
                poses[d].push(DiscPose {
                    from: crate::export::round9(since[d]),
                    to: crate::export::round9(e.time),
                    attached_to: None,
                    pose: resting(cell, bar, level),
                });
                counts[bar - 1] -= 1;
            }
            EventKind::Place => {
                poses[d].push(DiscPose {
                    from: crate::export::round9(since[d]),
                    to: crate::export::round9(e.time),
                    attached_to: Some("tool0".into()),
                    pose: carried,
                });
                let b = usize::from(e.bar);
                rest[d] = (b, counts[b - 1]);
                counts[b - 1] += 1;
            }
        }
        since[d] = e.time;
    }
    for d in 0..n {
        let (bar, level) = rest[d];
        poses[d].push(DiscPose {
            from: crate::export::round9(since[d]),
            to: crate::export::round9(cycle_time),
            attached_to: None,
            pose: resting(cell, bar, level),
        });
    }
    let discs = poses
        .into_iter()
        .enumerate()
        .map(|(i, poses)| SceneDisc {
            name: format!("disc_{}", i + 1),
            disc: i + 1,
            geometry: geometry_of(cell, i + 1),
            poses,
        })
        .collect();
    let opening = if n > 0 { cell.open_opening(n) } else { 0.0 };
    let tool = robot
        .tool
        .gripper
        .shapes(opening)
        .iter()
        .zip(robots::GRIPPER_PARTS)
        .filter_map(|(s, name)| {
            primitive_geometry(&s.primitive).map(|geometry| SceneObject {
                name: name.into(),
                geometry,
                pose: matrix4(&s.pose),
            })
        })
        .collect();
    Scene {
        frame: "base_link".into(),
        base_pose: matrix4(&cell.robot.base_pose.to_isometry()),
        static_objects: static_scene(cell),
        discs,
        tool,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest |jerk| / limit over the samples: reported, and by finite differences of the
    /// accelerations at the sample period.
    fn jerk_ratios(plan: &Plan, robot: &Robot) -> (f64, f64) {
        let j = &robot.limits.max_jerk;
        let points = &plan.output.points;
        let reported = points
            .iter()
            .flat_map(|p| (0..6).map(move |i| p.jerks[i].abs() / j[i]))
            .fold(0.0, f64::max);
        let between = points
            .windows(2)
            .flat_map(|w| {
                let dt = w[1].time - w[0].time;
                (0..6)
                    .map(move |i| (w[1].accelerations[i] - w[0].accelerations[i]).abs() / dt / j[i])
            })
            .fold(0.0, f64::max);
        (reported, between)
    }

    /// The largest horizontal distance of the TCP from a bar's axis while it is below the top
    /// of the lines by more than a passed top's drop ([`TopCorner::drop`], plus 1 mm) and
    /// within 3 cm of that axis \[m\].
    fn off_the_line(plan: &Plan, robot: &Robot) -> f64 {
        let cell = &plan.output.cell;
        let top = cell.transfer_height() - TopCorner::for_cell(cell).drop - 1e-3;
        let mut worst: f64 = 0.0;
        for p in &plan.output.points {
            let tcp = robot.tcp_pose(&p.positions).translation.vector;
            for bar in &cell.bars {
                let d = (tcp.x - bar.position[0]).hypot(tcp.y - bar.position[1]);
                if tcp.z < top && d < 0.03 {
                    worst = worst.max(d);
                }
            }
        }
        worst
    }

    #[test]
    fn both_timings_keep_the_jerk_limit_and_the_vertical_lines() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        for timing in [TimingMode::Blended, TimingMode::Stops] {
            let options = PlanOptions {
                timing,
                ..PlanOptions::default()
            };
            let plan = plan(&cell, &options).unwrap();
            let (reported, between) = jerk_ratios(&plan, &robot);
            assert!(
                reported <= 1.0 + 1e-9,
                "{timing:?}: reported jerk {reported}"
            );
            assert!(
                between <= 1.0 + 1e-6,
                "{timing:?}: jerk between samples {between}"
            );
            // the jerk is used, not just kept far below its limit
            assert!(
                reported > 0.5 && between > 0.5,
                "{timing:?}: {reported} {between}"
            );
            let off = off_the_line(&plan, &robot);
            assert!(
                off < 5e-4,
                "{timing:?}: {off} m off the vertical line near a bar"
            );
        }
    }

    /// Per piece (between the start, the end of each gripper dwell and the end), the least of
    /// `max_j |q̇_j| / max_velocity_j` over its samples more than 30 ms from both its ends:
    /// near 0 where the robot stops inside the piece.
    fn least_speed_inside_pieces(plan: &Plan, robot: &Robot) -> Vec<f64> {
        let out = &plan.output;
        let end = out.points.last().map_or(0.0, |p| p.time);
        let dwell = out.cell.motion.gripper_dwell;
        let mut bounds = vec![(0.0, 0.0)];
        bounds.extend(out.events.iter().map(|e| (e.time, e.time + dwell)));
        bounds.push((end, end));
        let vmax = &robot.limits.max_velocity;
        bounds
            .windows(2)
            .map(|w| {
                out.points
                    .iter()
                    .filter(|p| p.time > w[0].1 + 0.03 && p.time < w[1].0 - 0.03)
                    .map(|p| {
                        (0..6)
                            .map(|j| p.velocities[j].abs() / vmax[j])
                            .fold(0.0, f64::max)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .filter(|v| v.is_finite())
            .collect()
    }

    #[test]
    fn line_tops_are_passed_without_stopping_and_krl_approximates_them() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        let blended = plan(&cell, &PlanOptions::default()).unwrap();
        let least = least_speed_inside_pieces(&blended, &robot);
        // start, 3 moves of pick + place, the final retreat: 7 pieces, none at rest inside
        assert_eq!(least.len(), 7, "{least:?}");
        assert!(least.iter().all(|&v| v > 3e-3), "{least:?}");
        // the same measure finds the stops of the stop-everywhere timing
        let stops = PlanOptions {
            timing: TimingMode::Stops,
            ..PlanOptions::default()
        };
        let stopping = least_speed_inside_pieces(&plan(&cell, &stops).unwrap(), &robot);
        assert!(stopping.iter().any(|&v| v < 1e-3), "{stopping:?}");
        // KRL stops (no C_PTP) only where the robot does: the start, the repeated start
        // above bar 1 before the first descent, each grasp, and the end
        let exact = blended
            .output
            .krl
            .iter()
            .filter(|s| {
                matches!(
                    s,
                    KrlStep::Ptp {
                        approximate: false,
                        ..
                    }
                )
            })
            .count();
        assert_eq!(exact, blended.output.events.len() + 3);
    }

    /// Over a plan of `cell` (default timing): the least distance between the carried disc and
    /// any bar \[m\], and the farthest the TCP is off a bar's axis (within 5 cm of it) while
    /// more than 2 mm below the line tops \[m\].
    fn carried_clearance(cell: &Cell, robot: &Robot) -> (f64, f64) {
        let out = plan(cell, &PlanOptions::default()).unwrap().output;
        let mut world = collision_world(cell, robot).unwrap();
        let top = cell.transfer_height();
        let (mut least, mut cut): (f64, f64) = (f64::INFINITY, 0.0);
        let mut next = 0;
        for p in &out.points {
            while next < out.events.len() && out.events[next].time <= p.time + 1e-9 {
                let e = &out.events[next];
                match e.kind {
                    EventKind::Pick => world
                        .attach_obstacle(&format!("disc_{}", e.disc), &p.positions)
                        .unwrap(),
                    EventKind::Place => {
                        world.detach_to_world(&p.positions).unwrap();
                    }
                }
                next += 1;
            }
            let Some(carried) = world.attached().map(str::to_owned) else {
                continue;
            };
            for d in world.closest_pairs(&p.positions, 0.05).unwrap() {
                let bar = [&d.body_a, &d.body_b].iter().any(|b| b.starts_with("bar_"));
                if bar && (d.body_a == carried || d.body_b == carried) {
                    least = least.min(d.distance);
                }
            }
            let tcp = robot.tcp_pose(&p.positions).translation.vector;
            for b in &cell.bars {
                let off = (tcp.x - b.position[0]).hypot(tcp.y - b.position[1]);
                if tcp.z < top - 2e-3 && off < 0.05 {
                    cut = cut.max(off);
                }
            }
        }
        (least, cut)
    }

    #[test]
    fn the_carried_ring_clears_the_bars_through_the_passed_tops() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        let (least, cut) = carried_clearance(&cell, &robot);
        // the corners are cut: the ring leaves the vertical line below the top ...
        assert!(cut > 2e-3, "{cut}");
        // ... and keeps clear of every bar meanwhile (the hole is 3 mm wider than the bar)
        assert!(least > 2e-3 && least.is_finite(), "{least}");
    }

    /// Figures: `cargo test --release -p tamp --lib -- --ignored carried_clearance_figures
    /// --nocapture`.
    #[test]
    #[ignore]
    fn carried_clearance_figures() {
        for n in 1..=6 {
            let cell = Cell::default().with_discs(n);
            let robot = robot_for(&cell).unwrap();
            let (least, cut) = carried_clearance(&cell, &robot);
            println!(
                "n = {n}: carried disc to bar {:.2} mm, TCP off the axis below the top {:.1} mm",
                least * 1e3,
                cut * 1e3
            );
        }
    }

    #[test]
    fn a_passed_top_that_does_not_validate_falls_back_to_the_stop() {
        // A lip beside bar 1 towards bar 3, just outside the ring's rim (45 mm) and 4 to 8 mm
        // below the carried ring's bottom at the top: the vertical line and a transfer from
        // the top miss it, a corner that leaves the line below the top hits it.
        let cell = Cell::default().with_discs(1);
        let robot = robot_for(&cell).unwrap();
        let bar = cell.bars[0].position;
        let mut lipped = cell.clone();
        lipped.obstacles.push(crate::cell::Fixture {
            name: "lip".into(),
            center: [bar[0], bar[1] + 0.052, 0.096],
            size: [0.01, 0.01, 0.004],
        });
        let passed = plan(&cell, &PlanOptions::default()).unwrap().output;
        match validate_collisions(&lipped, &robot, &passed.points, &passed.events) {
            Err(PlanError::Collision { a, b, .. }) => assert!(a == "lip" || b == "lip"),
            other => panic!("{other:?}"),
        }
        let stopping = plan(&lipped, &PlanOptions::default()).unwrap();
        let stopped = &stopping.output;
        let s = &stopped.summary;
        assert!(
            s.cycle_time > passed.summary.cycle_time + 0.2,
            "{}",
            s.cycle_time
        );
        // stopping at every top: the robot comes to rest inside the pieces, and KRL does not
        // approximate the tops
        let least = least_speed_inside_pieces(&stopping, &robot);
        assert!(least.iter().any(|&v| v < 1e-3), "{least:?}");
        let exact = |o: &PlanOutput| {
            o.krl
                .iter()
                .filter(|s| {
                    matches!(
                        s,
                        KrlStep::Ptp {
                            approximate: false,
                            ..
                        }
                    )
                })
                .count()
        };
        assert!(exact(stopped) > exact(&passed));
        // the summary says so
        assert!(s.line_tops_fallback && s.line_tops_passed == 0 && s.line_tops > 0);
        let p = &passed.summary;
        assert!(!p.line_tops_fallback && p.line_tops_passed > 0, "{p:?}");
        assert!(p.line_tops_passed <= p.line_tops && p.line_tops == s.line_tops);
    }

    #[test]
    fn validation_finds_a_small_box_put_on_the_planned_path() {
        let cell = Cell::default();
        let robot = robot_for(&cell).unwrap();
        let out = plan(&cell, &PlanOptions::default()).unwrap().output;
        // The planned trajectory itself validates, with the summary's least clearance.
        let (least, _) = validate_collisions(&cell, &robot, &out.points, &out.events).unwrap();
        assert_eq!(Some(least), out.summary.least_clearance);
        // A 6 mm cube at the TCP halfway through the first carry (the disc in the gripper),
        // and one 5 mm beside the path of a link far from any near contact.
        let t = 0.5 * (out.events[0].time + out.events[1].time);
        let k = out.points.iter().position(|p| p.time >= t).unwrap();
        let tcp = robot.tcp_pose(&out.points[k].positions).translation.vector;
        let mut frames = Vec::new();
        robot.chain.frames(&out.points[k].positions, &mut frames);
        let elbow = frames[3].translation.vector;
        for (name, at) in [("on the tcp", tcp), ("at the elbow", elbow)] {
            let mut blocked = cell.clone();
            blocked.obstacles.push(crate::cell::Fixture {
                name: "intruder".into(),
                center: [at.x, at.y, at.z],
                size: [0.006; 3],
            });
            match validate_collisions(&blocked, &robot, &out.points, &out.events) {
                Err(PlanError::Collision { a, b, time }) => {
                    assert!(a == "intruder" || b == "intruder", "{name}: {a}, {b}");
                    assert!(time <= out.points[k].time + 1e-9, "{name}: at {time} s");
                }
                other => panic!("{name}: {other:?}"),
            }
        }
    }

    #[test]
    fn validation_finds_the_tcp_too_fast_in_a_speed_zone_and_both_timings_keep_it() {
        let cell = Cell::default().with_discs(1);
        let robot = robot_for(&cell).unwrap();
        let out = plan(&cell, &PlanOptions::default()).unwrap().output;
        // A box around the TCP halfway through the carry 1 -> 3, where it moves fast.
        let t = 0.5 * (out.events[0].time + out.events[1].time);
        let k = out.points.iter().position(|p| p.time >= t).unwrap();
        let tcp = robot.tcp_pose(&out.points[k].positions).translation.vector;
        let mut zoned = cell.clone();
        zoned.speed_zones.push(crate::cell::SpeedZoneSpec {
            name: "window".into(),
            center: [tcp.x, tcp.y, tcp.z],
            size: [0.1; 3],
            max_speed: 0.2,
        });
        let zones: Vec<SpeedZone> = zoned.speed_zones.iter().map(|z| z.to_zone()).collect();
        let period = cell.motion.sample_period;
        match validate_zones(&robot, &zones, &out.points, period) {
            Err(PlanError::ZoneSpeedExceeded {
                zone, speed, limit, ..
            }) => {
                assert_eq!(zone, "window");
                assert!(speed > limit && limit == 0.2, "{speed} {limit}");
            }
            other => panic!("{other:?}"),
        }
        // Planned with the zone, in both timings: slower, and within the zone's speed.
        for timing in [TimingMode::Blended, TimingMode::Stops] {
            let options = PlanOptions {
                timing,
                ..PlanOptions::default()
            };
            let fast = plan(&cell, &options).unwrap().output.summary;
            let slow = plan(&zoned, &options).unwrap().output;
            let z = &slow.summary.speed_zones[0];
            assert!(
                z.time_inside > 0.2 && z.peak_speed <= 0.2,
                "{timing:?}: {z:?}"
            );
            assert!(
                slow.summary.cycle_time > fast.cycle_time + 0.5,
                "{timing:?}"
            );
            let again = validate_zones(&robot, &zones, &slow.points, period).unwrap();
            assert_eq!(&again[0], z);
        }
    }

    #[test]
    fn the_cells_line_jerk_times_the_lines_of_the_stops_timing() {
        let cell = Cell::default().with_discs(1);
        let stops = PlanOptions {
            timing: TimingMode::Stops,
            ..PlanOptions::default()
        };
        let with = |jerk: Option<f64>| {
            let mut c = cell.clone();
            c.motion.line_jerk = jerk;
            plan(&c, &stops).unwrap().output.summary.cycle_time
        };
        let default = with(None);
        // the default is ten times the line acceleration, exactly
        assert_eq!(with(Some(10.0 * cell.motion.line_acceleration)), default);
        assert!(with(Some(2.0)) > default + 0.1, "a gentler jerk is slower");
        let mut bad = cell.clone();
        bad.motion.line_jerk = Some(0.0);
        let e = plan(&bad, &stops).unwrap_err();
        assert!(
            crate::error_chain(&e).contains("motion.line_jerk = 0"),
            "{e:?}"
        );
    }

    #[test]
    fn trapezoid_is_the_jerk_free_bound_of_the_s_curve() {
        let limits = Robot::agilus().limits;
        let q0 = [0.0; 6];
        for q1 in [
            [0.01, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.5, -0.7, 0.4, 2.0, 0.3, -1.0],
        ] {
            let t = joint_trapezoid_duration(&q0, &q1, &limits);
            let s = joint_s_curve(&q0, &q1, &limits).duration;
            assert!(t > 0.0 && t < s, "trapezoid {t} s against S-curve {s} s");
            // with a jerk limit so large it no longer matters, the S-curve tends to it
            let mut fast = limits;
            fast.max_jerk = [1e9; 6];
            let s = joint_s_curve(&q0, &q1, &fast).duration;
            assert!((s - t).abs() < 1e-3 * t, "{s} vs {t}");
        }
    }

    #[test]
    fn default_cell_plans_seven_moves_within_limits() {
        let plan = plan(&Cell::default(), &PlanOptions::default()).unwrap();
        let s = &plan.output.summary;
        assert_eq!(s.moves, 7);
        assert_eq!(plan.output.events.len(), 14);
        assert!(s.worst_limit_margin.margin >= 0.0);
        let (reported, between) = jerk_ratios(&plan, &robot_for(&plan.output.cell).unwrap());
        assert!(
            reported <= 1.0 + 1e-9 && between <= 1.0 + 1e-6,
            "{reported} {between}"
        );
        assert!(
            s.cycle_time > 1.0 && s.cycle_time < 60.0,
            "{}",
            s.cycle_time
        );
        // consecutive samples move every joint by little (no configuration jump)
        for w in plan.output.points.windows(2) {
            for i in 0..6 {
                assert!((w[1].positions[i] - w[0].positions[i]).abs() < 0.05);
            }
        }
        // every pick and place happens with the TCP on the disc's centre
        let robot = robot_for(&plan.output.cell).unwrap();
        let mut counts = [3usize, 0, 0];
        for e in &plan.output.events {
            let p = plan
                .output
                .points
                .iter()
                .find(|p| (p.time - e.time).abs() < 0.5 * s.sample_period + 1e-9 || p.time > e.time)
                .unwrap();
            let tcp = robot.tcp_pose(&p.positions).translation.vector;
            let bar = usize::from(e.bar);
            let level = match e.kind {
                EventKind::Pick => {
                    counts[bar - 1] -= 1;
                    counts[bar - 1]
                }
                EventKind::Place => {
                    counts[bar - 1] += 1;
                    counts[bar - 1] - 1
                }
            };
            let want = plan.output.cell.disc_center(bar, level).coords;
            assert!((tcp - want).norm() < 2e-3, "{e:?}: {tcp} vs {want}");
        }
        assert_eq!(counts, [0, 0, 3]);
    }

    #[test]
    fn unreachable_bar_names_disc_bar_and_level() {
        let mut cell = Cell::default();
        cell.table.center = [0.9, 0.0];
        cell.table.size = [1.2, 1.2, 0.04];
        cell.bars[2].position = [1.3, 0.2, 0.0];
        let e = plan(&cell, &PlanOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("bar 3") && e.contains("out of reach"), "{e}");
    }
}

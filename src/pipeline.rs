//! The pipeline of `tamp plan`: cell → task program → poses → IK with configuration
//! continuity → vertical straight-line approach and retreat, joint transfers → timing → one
//! trajectory with gripper events and dwell → validation → [`PlanOutput`] for the exporters.
//!
//! ```no_run
//! let cell = tamp::cell::Cell::default();
//! let plan = tamp::pipeline::plan(&cell, &tamp::pipeline::PlanOptions::default()).unwrap();
//! assert_eq!(plan.output.summary.moves, 7);
//! ```
//!
//! Timing ([`TimingMode::Blended`], the default): each gripper-to-gripper piece (retreat line
//! up, transfer, approach line down) is one path for `motion::timing::retime`, stopping only at
//! its ends (the gripper), time-optimal under the velocity and acceleration limits, with
//! circular blends within [`VIA_TOLERANCE`] at the corners. [`TimingMode::Stops`] stops at
//! every waypoint. The summary's `point_to_point_cycle_time` is the same waypoints with a stop
//! at each, every segment a synchronised joint-space trapezoid at the same limits (no jerk
//! limit, like the blended timing), plus the same gripper dwells.

use std::time::Instant;

use kinematics::Joints;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use robots::{Gripper, JointLimits, Primitive, Robot, RobotError, Tool};
use task::{HanoiSpec, LearnOptions, TaskError, TaskProgram, TaskStep};

use crate::cell::{Cell, CellError, DiscShape};
use crate::export::{
    matrix4, DiscPose, Event, EventKind, Geometry, GripperAction, KrlStep, LimitMargin, PlanOutput,
    Point, Scene, SceneDisc, SceneObject, StageTime, Summary,
};

/// How the joint path is timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimingMode {
    /// The timing layer (`motion::timing::retime`): time-optimal along a blended path under
    /// the velocity and acceleration limits, stopping only for the gripper.
    #[default]
    Blended,
    /// Stop at every waypoint: synchronised trapezoids for transfers, trapezoids along the line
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
        /// The jump [rad].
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
    /// The final check found a collision.
    #[error("validation: collision between {a} and {b} at t = {time:.3} s")]
    Collision {
        /// One body.
        a: String,
        /// The other.
        b: String,
        /// When [s].
        time: f64,
    },
    /// A sample breaks a joint limit.
    #[error("validation: {quantity} of joint {joint} at t = {time:.3} s is {value:.4}, limit {limit:.4}")]
    LimitExceeded {
        /// `position`, `velocity` or `acceleration`.
        quantity: &'static str,
        /// The joint name.
        joint: String,
        /// When [s].
        time: f64,
        /// The value.
        value: f64,
        /// The limit.
        limit: f64,
    },
}

/// A trapezoidal profile from 0 to `length` with peak speed `v` and acceleration `a`
/// (triangular when `length` is too short to reach `v`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trapezoid {
    /// Distance [path unit].
    pub length: f64,
    /// Peak speed reached [unit/s].
    pub peak: f64,
    /// Acceleration [unit/s²].
    pub acceleration: f64,
    /// Time spent accelerating [s].
    pub ramp: f64,
    /// Total duration [s].
    pub duration: f64,
}

impl Trapezoid {
    /// The fastest profile over `length` within `max_speed` and `max_acceleration`.
    pub fn new(length: f64, max_speed: f64, max_acceleration: f64) -> Trapezoid {
        let length = length.max(0.0);
        if length == 0.0 {
            return Trapezoid {
                length,
                peak: 0.0,
                acceleration: max_acceleration,
                ramp: 0.0,
                duration: 0.0,
            };
        }
        let full = max_speed * max_speed / max_acceleration;
        let (peak, ramp, duration) = if length >= full {
            let ramp = max_speed / max_acceleration;
            (max_speed, ramp, length / max_speed + ramp)
        } else {
            let ramp = (length / max_acceleration).sqrt();
            (max_acceleration * ramp, ramp, 2.0 * ramp)
        };
        Trapezoid {
            length,
            peak,
            acceleration: max_acceleration,
            ramp,
            duration,
        }
    }

    /// Position, speed and acceleration at `t` (clamped to the profile).
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        if self.duration == 0.0 {
            return (self.length, 0.0, 0.0);
        }
        let t = t.clamp(0.0, self.duration);
        let a = self.acceleration;
        if t < self.ramp {
            (0.5 * a * t * t, a * t, a)
        } else if t <= self.duration - self.ramp {
            let s0 = 0.5 * a * self.ramp * self.ramp;
            (s0 + self.peak * (t - self.ramp), self.peak, 0.0)
        } else {
            let r = self.duration - t;
            (self.length - 0.5 * a * r * r, a * r, -a)
        }
    }
}

/// The synchronised joint-space trapezoid from `q0` to `q1`: one profile of the path parameter
/// in 0 … 1, as fast as the most limiting axis allows.
pub fn joint_trapezoid(q0: &Joints, q1: &Joints, limits: &JointLimits) -> Trapezoid {
    let mut v = f64::INFINITY;
    let mut a = f64::INFINITY;
    for i in 0..6 {
        let d = (q1[i] - q0[i]).abs();
        if d > 0.0 {
            v = v.min(limits.max_velocity[i] / d);
            a = a.min(limits.max_acceleration[i] / d);
        }
    }
    if !v.is_finite() {
        return Trapezoid::new(0.0, 1.0, 1.0);
    }
    Trapezoid::new(1.0, v, a)
}

#[derive(Debug, Clone)]
enum Segment {
    Joint {
        q0: Joints,
        q1: Joints,
        profile: Trapezoid,
    },
    Line {
        from: Isometry3<f64>,
        direction: Vector3<f64>,
        q0: Joints,
        q1: Joints,
        profile: Trapezoid,
    },
    Dwell {
        q: Joints,
        duration: f64,
    },
}

impl Segment {
    fn duration(&self) -> f64 {
        match self {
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

/// Largest step of any joint between two IK points of a straight line [rad]; more is a change
/// of configuration.
const MAX_LINE_JUMP: f64 = 0.1;

struct Builder<'a> {
    cell: &'a Cell,
    robot: &'a Robot,
    segments: Vec<Segment>,
    krl: Vec<KrlStep>,
    events: Vec<Event>,
    time: f64,
    q: Joints,
    /// Waypoints of the gripper-to-gripper pieces done so far, and of the current one.
    pieces: Vec<Vec<Joints>>,
    current: Vec<Joints>,
    /// The world while planning (planning clearances, the carried disc attached).
    world: motion::world::CollisionWorld,
    /// Planner calls that needed more than the direct motion.
    planned: usize,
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
        let (vel, acc) = match &seg {
            Segment::Joint { q0, q1, profile }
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

    /// A transfer to `q1`: direct when that motion is free, else RRT-Connect with shortcuts.
    fn transfer(
        &mut self,
        q1: Joints,
        disc: usize,
        bar: u8,
        carrying: bool,
    ) -> Result<(), PlanError> {
        let options = motion::planner::PlanOptions {
            seed: self.cell.motion.seed,
            resolution: self.cell.motion.check_resolution.max(0.002),
            ..motion::planner::PlanOptions::default()
        };
        let planned = motion::planner::plan_path(&self.world, &self.q, &q1, &options)?;
        match planned.status {
            motion::planner::PlanStatus::Direct => self.joint_move(q1),
            motion::planner::PlanStatus::Solved if !carrying || self.cell.motion.carry_detours => {
                self.planned += 1;
                for q in planned.path.iter().skip(1) {
                    self.joint_move(*q);
                }
            }
            _ => {
                return Err(PlanError::NoTransfer {
                    what: if carrying { "to" } else { "empty to" },
                    disc,
                    bar,
                    iterations: options.max_iterations,
                })
            }
        }
        Ok(())
    }

    fn joint_move(&mut self, q1: Joints) {
        let profile = joint_trapezoid(&self.q, &q1, &self.robot.limits);
        self.current.push(q1);
        self.push(
            Segment::Joint {
                q0: self.q,
                q1,
                profile,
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
        let profile = Trapezoid::new(length, m.line_speed, m.line_acceleration);
        // walk the line to check continuity and find the end configuration
        let steps = ((length / 0.002).ceil() as usize).max(1);
        let mut q = self.q;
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
            if k % 25 == 0 && k < steps {
                self.current.push(q);
            }
        }
        self.current.push(q);
        let direction = if length > 0.0 { delta / length } else { delta };
        self.push(
            Segment::Line {
                from,
                direction,
                q0: self.q,
                q1: q,
                profile,
            },
            what == "retreat",
        );
        Ok(())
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
        let piece = std::mem::replace(&mut self.current, vec![q]);
        self.pieces.push(piece);
        self.push(Segment::Dwell { q, duration: dwell }, false);
    }
}

/// How far a blended trajectory may pass from a waypoint that is not a stop (per joint) [rad].
/// A blend never takes more than half of either segment, so at the top of an approach or a
/// retreat it leaves the vertical line only in its upper half; the collision validation
/// confirms it.
const VIA_TOLERANCE: f64 = 0.05;

/// Times one gripper-to-gripper piece (its waypoints, repeats dropped) with the timing layer:
/// one path stopping only at its ends, time-optimal under the velocity and acceleration limits
/// with blends within [`VIA_TOLERANCE`]. The pipeline and the in-the-loop time model both use
/// it, so predicted and planned cycle times agree. `None` when the piece does not move.
pub(crate) fn time_piece(
    robot: &Robot,
    piece: &[Joints],
) -> Result<Option<motion::timing::TimedPath>, motion::timing::TimingError> {
    use motion::timing::{retime, JointPath, TimingOptions};
    let options = TimingOptions {
        via_tolerance: VIA_TOLERANCE,
        limit_jerk: false,
        ..TimingOptions::default()
    };
    let mut pts: Vec<Joints> = Vec::with_capacity(piece.len());
    for q in piece {
        if pts.last().is_none_or(|p: &Joints| joint_gap(p, q) > 1e-9) {
            pts.push(*q);
        }
    }
    if pts.len() < 2 {
        return Ok(None);
    }
    retime(&JointPath::new(pts), &robot.limits, &options).map(Some)
}

/// Times every gripper-to-gripper piece with the timing layer, joins them with the dwells
/// and samples the whole on one grid. Returns the samples, the end time of every piece but the
/// last (= the gripper events), and the total duration.
fn blended(
    robot: &Robot,
    pieces: &[Vec<Joints>],
    dwell: f64,
    period: f64,
) -> Result<(Vec<Point>, Vec<f64>, f64), PlanError> {
    use motion::sample::Timed;
    // (start, trajectory or rest pose, duration)
    let mut spans: Vec<(f64, Option<motion::timing::Trajectory>, Joints, f64)> = Vec::new();
    let mut ends = Vec::new();
    let mut t = 0.0;
    for (i, piece) in pieces.iter().enumerate() {
        let last = *piece.last().unwrap_or(&[0.0; 6]);
        if let Some(timed) = time_piece(robot, piece)? {
            let d = timed.trajectory.duration();
            if std::env::var_os("TAMP_DEBUG_TIMING").is_some() {
                eprintln!("piece {i}: {d:.3} s {:?}", timed.stats);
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
        let (start, traj, rest, _) = &spans[k];
        let p = match traj {
            Some(tr) => {
                let s = tr.sample_at(time - start);
                Point {
                    time,
                    positions: s.positions,
                    velocities: s.velocities,
                    accelerations: s.accelerations,
                }
            }
            None => Point {
                time,
                positions: *rest,
                velocities: [0.0; 6],
                accelerations: [0.0; 6],
            },
        };
        out.push(p);
    }
    Ok((out, ends, total))
}

pub(crate) fn joint_gap(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max)
}

/// Evaluates the segments at `t` within segment `seg` (local time `tau`).
fn evaluate(robot: &Robot, seg: &Segment, tau: f64, near: &Joints) -> Point {
    match seg {
        Segment::Joint { q0, q1, profile } => {
            let (s, sd, sdd) = profile.at(tau);
            let mut p = Point {
                time: 0.0,
                positions: [0.0; 6],
                velocities: [0.0; 6],
                accelerations: [0.0; 6],
            };
            for i in 0..6 {
                let d = q1[i] - q0[i];
                p.positions[i] = q0[i] + d * s;
                p.velocities[i] = d * sd;
                p.accelerations[i] = d * sdd;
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
            // parameter s [m]: q' = dq/ds ṡ, q'' = d²q/ds² ṡ² + dq/ds s̈ (exact rest at the ends)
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
            let (s, sd, sdd) = profile.at(tau);
            let q = at(s, near);
            let h = 1e-4;
            let qp = at(s + h, &q);
            let qm = at(s - h, &q);
            let mut p = Point {
                time: 0.0,
                positions: q,
                velocities: [0.0; 6],
                accelerations: [0.0; 6],
            };
            for i in 0..6 {
                let d1 = (qp[i] - qm[i]) / (2.0 * h);
                let d2 = (qp[i] - 2.0 * q[i] + qm[i]) / (h * h);
                p.velocities[i] = d1 * sd;
                p.accelerations[i] = d2 * sd * sd + d1 * sdd;
            }
            p
        }
        Segment::Dwell { q, .. } => Point {
            time: 0.0,
            positions: *q,
            velocities: [0.0; 6],
            accelerations: [0.0; 6],
        },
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
    for p in points {
        for (i, name) in names.iter().enumerate().take(6) {
            let q = p.positions[i];
            let range = l.upper[i] - l.lower[i];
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
                (
                    "velocity",
                    1.0 - p.velocities[i].abs() / l.max_velocity[i],
                    p.velocities[i],
                    l.max_velocity[i],
                ),
                (
                    "acceleration",
                    1.0 - p.accelerations[i].abs() / l.max_acceleration[i],
                    p.accelerations[i],
                    l.max_acceleration[i],
                ),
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

/// Gap left between stacked discs, and between a disc and what it stands on, in the collision
/// model only: resting contact is not a collision [m].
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
    let spec = HanoiSpec {
        discs: n,
        start_bar: 1,
        goal_bar: 3,
    };
    let learn = LearnOptions {
        seed: cell.motion.seed,
        ..LearnOptions::default()
    };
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
        current: Vec::new(),
        world: planning_world(&cell, &robot)?,
        planned: 0,
    };
    let first_bar = 1u8;
    let start = b.ik(
        &cell.approach_pose(1),
        &HOME,
        "approach above",
        n,
        first_bar,
        n - 1,
    )?;
    b.q = start;
    b.current.push(start);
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
                let above = cell.approach_pose(bar.into());
                let disc = held.unwrap_or(0);
                let q1 = b.ik(&above, &b.q, "approach above", disc, bar, level)?;
                b.transfer(q1, disc, bar, held.is_some())?;
            }
            TaskStep::Pick { disc, bar, level } | TaskStep::Place { disc, bar, level } => {
                let picking = matches!(step, TaskStep::Pick { .. });
                let what = if picking { "pick" } else { "place" };
                let above = cell.approach_pose(bar.into());
                let grasp = cell.grasp_pose(bar.into(), level);
                b.ik(&grasp, &b.q, what, disc, bar, level)?;
                b.line(above, grasp, what, disc, bar, level)?;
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
                b.line(grasp, above, "retreat", disc, bar, level)?;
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
    let (points, cycle_time) = match options.timing {
        TimingMode::Stops => (
            sample(&robot, &b.segments, period),
            b.segments.iter().map(Segment::duration).sum(),
        ),
        TimingMode::Blended => {
            let mut pieces = std::mem::take(&mut b.pieces);
            pieces.push(std::mem::take(&mut b.current));
            let (points, ends, total) =
                blended(&robot, &pieces, cell.motion.gripper_dwell, period)?;
            for (e, t) in b.events.iter_mut().zip(ends) {
                e.time = t;
            }
            (points, total)
        }
    };
    let mut p2p = 0.0;
    for seg in &b.segments {
        p2p += match seg {
            Segment::Joint { q0, q1, .. } | Segment::Line { q0, q1, .. } => {
                joint_trapezoid(q0, q1, &robot.limits).duration
            }
            Segment::Dwell { duration, .. } => *duration,
        };
    }
    stage("timing", &mut clock, &mut stages);

    progress("validation");
    let worst = validate_limits(&robot, &points)?;
    let (least, checks) = validate_collisions(&cell, &robot, &points, &b.events)?;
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
        planning_time: started.elapsed().as_secs_f64(),
        stages,
        samples: points.len(),
        sample_period: cell.motion.sample_period,
        waypoints,
        worst_limit_margin: worst,
        least_clearance: Some(least),
        collision_checks: checks,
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

    #[test]
    fn trapezoid_reaches_the_end_at_rest() {
        let t = Trapezoid::new(1.0, 2.0, 4.0);
        assert!((t.duration - 1.0).abs() < 1e-12); // 0.5 s ramps, 0 s cruise: exactly full
        let (s, v, _) = t.at(t.duration);
        assert!((s - 1.0).abs() < 1e-12 && v.abs() < 1e-12);
        let short = Trapezoid::new(0.25, 2.0, 4.0);
        assert!((short.duration - 0.5).abs() < 1e-12);
        assert!((short.at(0.25).0 - 0.125).abs() < 1e-12);
        let long = Trapezoid::new(3.0, 2.0, 4.0);
        assert!((long.duration - 2.0).abs() < 1e-12);
        assert!((long.at(1.0).1 - 2.0).abs() < 1e-12);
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
    fn default_cell_plans_seven_moves_within_limits() {
        let plan = plan(&Cell::default(), &PlanOptions::default()).unwrap();
        let s = &plan.output.summary;
        assert_eq!(s.moves, 7);
        assert_eq!(plan.output.events.len(), 14);
        assert!(s.worst_limit_margin.margin >= 0.0);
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

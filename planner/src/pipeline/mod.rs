//! The pipeline of `tamp plan`: cell → task program → poses → IK with configuration
//! continuity → vertical straight-line approach and retreat, joint transfers → timing → one
//! trajectory with gripper events and dwell → validation → [`PlanOutput`](crate::export::PlanOutput) for the exporters.
//!
//! ```no_run
//! let cell = planner::cell::Cell::default();
//! let plan = planner::pipeline::plan(&cell, &planner::pipeline::PlanOptions::default()).unwrap();
//! assert_eq!(plan.output.summary.moves, 7);
//! ```
//!
//! Timing ([`TimingMode::Optimised`], the default, is the blended timing below with its lines
//! raised and the convex retime where they pay; see its docs). [`TimingMode::Blended`]: each gripper-to-gripper piece (retreat line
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
//! segment an S-curve — unless the whole piece as one smooth path through the detour's
//! waypoints, timed time-optimally (or blended passing them), is certified collision-free and
//! is faster (`detours`, named "smooth detour" in the summary's pieces); with the optimised
//! timing, a detour piece's lines are raised as those of the direct pieces and its waypoints
//! dropped where that is certified ("detour, lines raised"). Where a line turns too much for
//! the spline, the timing layer's blends within `VIA_TOLERANCE` and its moving-average jerk
//! filter take over.
//! [`TimingMode::Stops`] stops
//! at every waypoint: synchronised joint-space S-curves for transfers, S-curves along the line
//! (the cell's `line_speed`, `line_acceleration` and `line_jerk`, by default ten times the acceleration, as jerk) for approach and
//! retreat. The summary's `point_to_point_cycle_time` is the same waypoints with a stop at
//! each, every segment (lines too) a synchronised joint-space S-curve at the robot's velocity,
//! acceleration and jerk limits, plus the same gripper dwells. The validation checks every
//! sample against all four limits, the jerk both as reported and as the finite difference of
//! the accelerations at the sample period.

pub mod budget;
mod builder;
mod corner;
#[cfg(test)]
mod cycle_figures;
pub(crate) mod detours;
mod error;
pub(crate) mod lines;
mod optimised;
pub(crate) mod parts;
mod plan;
pub(crate) mod poses;
pub(crate) mod raised;
mod robot;
pub(crate) mod sample;
mod scene;
mod segments;
mod task;
pub(crate) mod timing;
pub(crate) mod transfers;
mod validation;
pub(crate) mod world;

pub use error::{LimitQuantity, LineKind, Load, Names, PlanError, PoseKind};
pub use plan::{plan, plan_with_progress, Plan, PlanOptions, TimingMode};
pub use poses::{approach_joints, ApproachSolution};
pub use robot::{robot_for, Axes, LimitOverride, HOME};
pub use segments::{joint_s_curve, joint_trapezoid_duration, SCurve};
pub use task::{stacking_program, task_spec};
pub use world::collision_world;

pub(crate) use transfers::{transfer_path, TransferRefusal};
pub(crate) use world::{fixed_world, planning_world};

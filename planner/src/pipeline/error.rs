//! Why no plan could be made: one error type for every stage.

use robots::RobotError;
use task::TaskError;

use crate::cell::CellError;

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

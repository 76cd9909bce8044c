//! Errors of the timing layer.

/// Why a path could not be timed (bad input; a result with a status covers everything else).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TimingError {
    /// The path has fewer than two waypoints.
    #[error("a path needs at least two waypoints, got {count}")]
    TooFewWaypoints {
        /// Number of waypoints given.
        count: usize,
    },
    /// The stop flags do not match the waypoints.
    #[error("{stops} stop flags for {waypoints} waypoints")]
    StopCountMismatch {
        /// Number of waypoints.
        waypoints: usize,
        /// Number of stop flags.
        stops: usize,
    },
    /// A waypoint coordinate is NaN or infinite.
    #[error("waypoint {waypoint}, joint {joint}: value {value} is not a finite number")]
    NonFiniteWaypoint {
        /// Index of the waypoint (0-based).
        waypoint: usize,
        /// Index of the joint (0-based).
        joint: usize,
        /// The offending value.
        value: f64,
    },
    /// A waypoint lies outside the position limits.
    #[error(
        "waypoint {waypoint}, joint A{}: {} rad is outside [{}, {}] rad by {} rad",
        .joint + 1,
        kinematics::Readable(*value),
        kinematics::Readable(*lower),
        kinematics::Readable(*upper),
        kinematics::Readable(*excess)
    )]
    WaypointOutOfLimits {
        /// Index of the waypoint (0-based).
        waypoint: usize,
        /// Index of the joint (0-based).
        joint: usize,
        /// The position `[rad]`.
        value: f64,
        /// Lower limit `[rad]`.
        lower: f64,
        /// Upper limit `[rad]`.
        upper: f64,
        /// How far outside `[rad]`.
        excess: f64,
    },
    /// A limit is zero, negative, NaN or infinite (or a position range is empty).
    #[error("joint {joint}: {quantity} {value} must be a finite positive number")]
    InvalidLimit {
        /// Index of the joint (0-based).
        joint: usize,
        /// Which limit.
        quantity: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An option is out of range.
    #[error("option {name} = {value} is out of range (expected {expected})")]
    InvalidOption {
        /// Name of the option.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// The solver found no time parameterisation of a section.
    #[error("no time parameterisation found for the section from waypoint {first} to {last}")]
    NoSolution {
        /// First waypoint of the section (0-based).
        first: usize,
        /// Last waypoint of the section.
        last: usize,
    },
    /// A number is outside its physical range.
    #[error("{quantity}{} = {value:.4e} {unit} is outside its range {lower:e} … {upper:e} {unit}", joint_name(*.joint))]
    OutOfRange {
        /// What the number is (a limit, the period, an option).
        quantity: &'static str,
        /// The joint (0-based) for a per-joint number.
        joint: Option<usize>,
        /// The value given.
        value: f64,
        /// Smallest allowed value.
        lower: f64,
        /// Largest allowed value.
        upper: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// The work or the output would exceed its budget; nothing was done.
    #[error("{what}: the estimate {estimate:.3e} exceeds the budget of {budget:.3e} ({cause})")]
    TooMuchWork {
        /// What would be too large (samples, grid points).
        what: &'static str,
        /// The estimate.
        estimate: f64,
        /// The budget.
        budget: f64,
        /// Why it is that large.
        cause: String,
    },
    /// The timed trajectory, as sampled, breaks a limit even after slowing down: nothing is
    /// returned.
    #[error("the trajectory as sampled breaks the {limit} limit of A{} at t = {time:.4} s by {:.3} %", .joint + 1, 100.0 * .excess)]
    LimitBroken {
        /// Which limit.
        limit: crate::validate::Limit,
        /// The joint (0-based).
        joint: usize,
        /// The time `[s]`.
        time: f64,
        /// By how much, as a fraction of the limit.
        excess: f64,
    },
}

/// ` of A{j+1}` for a per-joint number.
fn joint_name(joint: Option<usize>) -> String {
    joint.map(|j| format!(" of A{}", j + 1)).unwrap_or_default()
}

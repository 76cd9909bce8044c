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
        "waypoint {waypoint}, joint {joint}: {value} rad is outside [{lower}, {upper}] rad by {excess} rad"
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
}

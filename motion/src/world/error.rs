//! Errors of the collision world, the planner and Cartesian moves.

use thiserror::Error;

/// Bad input to the collision world, the path planner or a Cartesian move.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum WorldError {
    /// A size is negative, zero, or not finite.
    #[error("body `{body}`: {what} is {value}, expected a finite positive number [m]")]
    InvalidSize {
        /// The body.
        body: String,
        /// Which size.
        what: &'static str,
        /// The value given \[m\].
        value: f64,
    },
    /// A pose has a NaN or infinite component, or a non-unit rotation.
    #[error("body `{body}`: pose is not finite or its rotation is not a unit quaternion")]
    NonFinitePose {
        /// The body.
        body: String,
    },
    /// A ring whose hole is not smaller than its outer radius.
    #[error("body `{body}`: hole radius {inner} m is not smaller than outer radius {outer} m")]
    InvalidRing {
        /// The body.
        body: String,
        /// Hole radius \[m\].
        inner: f64,
        /// Outer radius \[m\].
        outer: f64,
    },
    /// Two bodies share a name.
    #[error("a body named `{name}` already exists")]
    DuplicateBody {
        /// The name.
        name: String,
    },
    /// No body has this name.
    #[error("no body named `{name}`")]
    UnknownBody {
        /// The name.
        name: String,
    },
    /// Two static obstacles overlap (e.g. a disc wider than the gap between two bars).
    #[error("obstacles `{a}` and `{b}` overlap by {depth} m (allowed: touching)")]
    ObstaclesOverlap {
        /// First obstacle.
        a: String,
        /// Second obstacle.
        b: String,
        /// Penetration depth \[m\].
        depth: f64,
    },
    /// A clearance is negative or not finite.
    #[error("clearance between `{a}` and `{b}` is {value} m, expected finite and ≥ 0")]
    InvalidClearance {
        /// First body.
        a: String,
        /// Second body.
        b: String,
        /// The value \[m\].
        value: f64,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {joint} is {value}, expected a finite angle [rad]")]
    NonFiniteJoint {
        /// Joint index (0-based).
        joint: usize,
        /// The value.
        value: f64,
    },
    /// A joint value is outside its limits.
    #[error("joint {joint} is {value} rad, outside its limits [{lower}, {upper}] rad")]
    JointOutOfLimits {
        /// Joint index (0-based).
        joint: usize,
        /// The value \[rad\].
        value: f64,
        /// Lower limit \[rad\].
        lower: f64,
        /// Upper limit \[rad\].
        upper: f64,
    },
    /// An option is out of range.
    #[error("option `{option}` is {value}, expected {expected}")]
    InvalidOption {
        /// The option.
        option: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The start configuration of a path is in collision.
    #[error("start configuration in collision: `{a}` and `{b}` are {distance:.4} m apart (clearance {clearance:.4} m)")]
    StartInCollision {
        /// First body.
        a: String,
        /// Second body.
        b: String,
        /// Signed distance \[m\].
        distance: f64,
        /// Required clearance \[m\].
        clearance: f64,
    },
    /// The goal configuration of a path is in collision.
    #[error("goal configuration in collision: `{a}` and `{b}` are {distance:.4} m apart (clearance {clearance:.4} m)")]
    GoalInCollision {
        /// First body.
        a: String,
        /// Second body.
        b: String,
        /// Signed distance \[m\].
        distance: f64,
        /// Required clearance \[m\].
        clearance: f64,
    },
    /// The kinematic model is not a serial chain of revolute joints.
    #[error("frame {frame}: distance to its parent frame varies with the joints ({min} m to {max} m); only revolute serial chains are supported")]
    UnsupportedChain {
        /// Frame index.
        frame: usize,
        /// Smallest distance seen \[m\].
        min: f64,
        /// Largest distance seen \[m\].
        max: f64,
    },
}

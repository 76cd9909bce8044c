//! Motion: collision world and planning (branch `world`); timing, optimisation, sampling and
//! validation of trajectories (branch `timing`).
#![warn(missing_docs)]

/// Joint values of a six-axis arm `[rad]`.
pub type Joints = [f64; 6];

pub mod optimise;
pub mod sample;
pub mod timing;
pub mod validate;

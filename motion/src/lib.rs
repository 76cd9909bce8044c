//! Motion: collision world and planning (branch `world`); timing, optimisation, sampling and
//! validation of trajectories (branch `timing`).
#![warn(missing_docs)]

pub use kinematics::Joints;

pub mod optimise;
pub mod sample;
pub mod timing;
pub mod validate;

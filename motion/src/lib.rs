//! Motion: the collision world and collision-free joint paths ([`world`], [`cartesian`],
//! [`planner`]; see [`world`] for why parry3d-f64 0.25); timing, optimisation, sampling and
//! validation of trajectories ([`timing`], [`optimise`], [`sample`], [`validate`]).
#![warn(missing_docs)]

pub use kinematics::Joints;

pub mod cartesian;
pub mod optimise;
pub mod planner;
pub mod sample;
pub mod timing;
pub mod validate;
pub mod world;

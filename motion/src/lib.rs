//! Motion: the collision world and collision-free joint paths ([`world`], [`cartesian`],
//! [`planner`]); time parameterisation, trajectory optimisation, sampling and validation
//! ([`timing`], [`optimise`], [`sample`], [`validate`]); reduced-speed zones ([`zone`]). See [`world`] for why parry3d-f64 0.25
//! (nalgebra throughout, f64).
#![warn(missing_docs)]

pub use kinematics::Joints;

pub mod cartesian;
pub mod optimise;
pub mod planner;
pub mod sample;
pub mod timing;
pub mod validate;
pub mod world;
pub mod zone;

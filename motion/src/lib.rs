//! Motion: the collision world and collision-free joint paths ([`world`], [`cartesian`],
//! [`planner`]). See [`world`] for why parry3d-f64 0.25 (nalgebra throughout, f64).
#![warn(missing_docs)]

pub mod cartesian;
pub mod planner;
pub mod world;

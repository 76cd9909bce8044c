//! Kinematics of serial arms: chains loaded from URDF, forward kinematics to every frame, the
//! geometric Jacobian, analytic (OPW) and numeric inverse kinematics, and the KUKA pose convention.
//!
//! ```
//! use kinematics::{Opw, Joints};
//! let opw = Opw::kuka_kr6_r900_sixx();
//! let q: Joints = [0.1, -1.2, 1.4, 0.3, 0.8, -0.2];
//! let pose = opw.forward(&q);
//! let all = opw.inverse(&pose);
//! assert!(all.solutions.iter().any(|s| s.joints.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9)));
//! ```
#![warn(missing_docs)]

pub mod chain;
mod error;
pub mod numeric;
pub mod opw;
pub mod pose;
mod readable;
mod solutions;
pub mod trig;
mod urdf_checks;

pub use chain::{Chain, ChainJoint, JointKind};
pub use error::KinematicsError;
pub use numeric::{NumericIkOptions, NumericIkResult, NumericIkStatus};
pub use opw::{IkSolution, IkSolutions, Opw, Singularities, Unreachable};
pub use readable::Readable;

/// Joint values of a six-axis arm \[rad\].
pub type Joints = [f64; 6];

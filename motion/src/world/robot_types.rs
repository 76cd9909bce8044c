//! The robot types the world consumes, and the robot as an [`ArmModel`].

use nalgebra::Isometry3;
use robots::Robot;
pub use robots::{Primitive, Shape};

use super::{ArmModel, Joints};

impl ArmModel for Robot {
    fn frame_count(&self) -> usize {
        self.chain.frame_names().len()
    }

    fn frames(&self, q: &Joints, out: &mut Vec<Isometry3<f64>>) {
        self.chain.frames(q, out)
    }

    fn lower_limits(&self) -> Joints {
        self.limits.lower
    }

    fn upper_limits(&self) -> Joints {
        self.limits.upper
    }
}

//! The robot types the world consumes, and the robot as an [`ArmModel`] and a
//! [`TcpKinematics`](crate::cartesian::TcpKinematics).

use nalgebra::Isometry3;
use robots::Robot;
pub use robots::{Primitive, Shape};

use super::{ArmModel, Joints};
use crate::cartesian::TcpKinematics;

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

impl TcpKinematics for Robot {
    fn tcp_pose(&self, q: &Joints) -> Isometry3<f64> {
        Robot::tcp_pose(self, q)
    }

    fn inverse(&self, tcp: &Isometry3<f64>) -> Vec<Joints> {
        Robot::inverse(self, tcp)
            .solutions
            .into_iter()
            .map(|s| s.joints)
            .collect()
    }
}

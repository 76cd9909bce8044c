//! The one place where URDF joint values meet the KUKA controller's axis values A1…A6.
//!
//! `A_i \[deg\] = (sign_i · q_i + offset_i) in degrees`. For the built-in Agilus the description
//! was written so that the map is the identity (in radians): see the tests, which check the
//! mastering pose and the direction of each axis against the robot's geometry.

use kinematics::Joints;
use serde::{Deserialize, Serialize};

/// The map between URDF joint values \[rad\] and KUKA axis values A1…A6 \[deg\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KukaAxisMap {
    /// Sign per axis (+1 or −1).
    pub signs: [f64; 6],
    /// Offset per axis \[rad\].
    pub offsets: Joints,
}

impl Default for KukaAxisMap {
    /// The identity: A_i = q_i (in degrees).
    fn default() -> Self {
        KukaAxisMap {
            signs: [1.0; 6],
            offsets: [0.0; 6],
        }
    }
}

impl KukaAxisMap {
    /// KUKA axis values A1…A6 \[deg\] of joint values \[rad\].
    pub fn to_kuka_deg(&self, q: &Joints) -> [f64; 6] {
        std::array::from_fn(|i| (self.signs[i] * q[i] + self.offsets[i]).to_degrees())
    }

    /// Joint values \[rad\] of KUKA axis values A1…A6 \[deg\].
    pub fn from_kuka_deg(&self, a: &[f64; 6]) -> Joints {
        std::array::from_fn(|i| (a[i].to_radians() - self.offsets[i]) * self.signs[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Robot;
    use nalgebra::Vector3;

    fn frames(r: &Robot, a: [f64; 6]) -> Vec<nalgebra::Isometry3<f64>> {
        let q = r.kuka_axes.from_kuka_deg(&a);
        let mut f = Vec::new();
        r.frames(&q, &mut f);
        f
    }

    #[test]
    fn round_trip() {
        let m = KukaAxisMap {
            signs: [1.0, -1.0, 1.0, -1.0, 1.0, 1.0],
            offsets: [0.0, 0.5, -0.2, 0.0, 0.1, 0.0],
        };
        let q = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6];
        let back = m.from_kuka_deg(&m.to_kuka_deg(&q));
        assert!(q.iter().zip(&back).all(|(a, b)| (a - b).abs() < 1e-12));
    }

    #[test]
    fn agilus_mastering_pose_has_the_lower_arm_vertical_and_the_upper_arm_forward() {
        let r = Robot::agilus();
        assert_eq!(r.kuka_axes, KukaAxisMap::default());
        let f = frames(&r, [0.0, -90.0, 90.0, 0.0, 0.0, 0.0]);
        let (a2, a3, wrist, tool0) = (
            f[2].translation.vector,
            f[3].translation.vector,
            f[5].translation.vector,
            f[8],
        );
        // Lower arm A2 → A3 vertical, pointing up.
        let lower = (a3 - a2).normalize();
        assert!((lower - Vector3::z()).norm() < 1e-12, "{lower}");
        // Upper arm A3 → wrist horizontal, pointing forward (+x), 35 mm above A3.
        assert!((wrist.z - a3.z - 0.035).abs() < 1e-12);
        assert!(wrist.x - a3.x > 0.4 && wrist.y.abs() < 1e-12);
        // Tool pointing forward.
        assert!((tool0.rotation * Vector3::z() - Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn agilus_axis_directions_follow_kuka() {
        let r = Robot::agilus();
        let home = [0.0, -90.0, 90.0, 0.0, 0.0, 0.0];
        let tcp = |a: [f64; 6]| frames(&r, a)[8];
        // A1 +: the arm turns clockwise seen from above (the KUKA A1 axis points down).
        let mut a = home;
        a[0] = 30.0;
        assert!(tcp(a).translation.y < -0.1);
        // A2 +: the lower arm tilts forward and down from vertical.
        let mut a = home;
        a[1] = -60.0;
        let f = frames(&r, a);
        assert!(f[3].translation.x > f[2].translation.x + 0.2);
        // A3 +: the upper arm turns down.
        let mut a = home;
        a[2] = 120.0;
        assert!(tcp(a).translation.z < tcp(home).translation.z - 0.2);
        // A5 +: the hand bends down.
        let mut a = home;
        a[4] = 45.0;
        let z = tcp(a).rotation * Vector3::z();
        assert!(z.z < -0.6, "{z}");
        // A4 +: about the forearm axis pointing back (URDF axis −x), counterclockwise seen from
        // behind the robot looking forward: a hand bent down swings to the right (−y).
        let mut a = home;
        a[3] = 90.0;
        a[4] = 45.0;
        let z = tcp(a).rotation * Vector3::z();
        assert!(z.y < -0.6, "{z}");
        // A6 +: about the flange axis the same way: the tool z stays, tool x turns to −y… at home
        // tool x points down (−z); after +90° it points to the right (−y).
        let mut a = home;
        a[5] = 90.0;
        let t = tcp(a);
        assert!((t.rotation * Vector3::z() - Vector3::x()).norm() < 1e-12);
        assert!((tcp(home).rotation * Vector3::x() + Vector3::z()).norm() < 1e-12);
        assert!(
            (t.rotation * Vector3::x() + Vector3::y()).norm() < 1e-12,
            "{}",
            t.rotation * Vector3::x()
        );
    }
}

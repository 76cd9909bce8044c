//! KUKA's Status and Turn of a configuration, from the axis values and the chain's forward
//! kinematics: for any six-axis robot whose geometry defines them, analytic IK or not.
//!
//! With `A1 … A6` the controller's axis values ([`KukaAxisMap`]):
//! - Turn bit `i` is set when `A(i+1) < 0`.
//! - Status bit 2 is set when `A5 ≤ 0`.
//! - (An axis within [`ZERO_DEG`] of 0 counts as 0.)
//! - Status bit 1 is set when `A3 ≥ φ3`, the value of A3 with the arm stretched: the wrist
//!   point as far from A2's axis as it gets, on the extension of the line from A2's axis
//!   through A3's (A2 and A3 must be parallel).
//! - Status bit 0 (overhead) is set when the wrist point is on the negative side of A1's axis
//!   along the X axis of the A1 coordinate system: the base frame's X turned about A1's axis
//!   by `A1`.
//!
//! The wrist point is the point of A4's axis nearest A5's axis (their intersection on a
//! spherical wrist; A4 and A5 must not be parallel). None of it depends on A4 … A6 but through
//! the signs of their values, and φ3 is a constant of the robot, found once.

use kinematics::{JointKind, Joints};
use nalgebra::{Isometry3, Unit, UnitQuaternion, Vector3};

use crate::{KukaAxisMap, Robot, RobotError};

/// Least sine of the angle between two axes that must not be parallel, and most between two
/// that must be; least length of a lever arm \[m\].
const TOLERANCE: f64 = 1e-6;

/// An axis value within this of 0 counts as 0 \[deg\]: numeric IK lands on either side of an
/// axis at 0 within its rounding, and the program must not depend on which.
pub const ZERO_DEG: f64 = 1e-9;

/// What a robot's Status needs from its geometry, found once from its chain.
#[derive(Debug, Clone, PartialEq)]
pub struct KukaStatus {
    map: KukaAxisMap,
    /// The index in `Chain::frames` of the frame each moving joint makes.
    frames: [usize; 6],
    /// Each moving joint's unit axis in the frame it makes.
    axes: [Vector3<f64>; 6],
    /// A1's axis in the base frame: a point and the unit direction.
    a1_point: Vector3<f64>,
    a1_axis: Unit<Vector3<f64>>,
    /// The base frame's X, perpendicular to A1's axis, at A1 = 0.
    x_at_zero: Vector3<f64>,
    /// The joint value of A1 at which the controller's A1 is 0 \[rad\].
    q1_at_zero: f64,
    /// φ3: the controller's A3 with the arm stretched \[deg\], in (−180°, 180°].
    stretched_a3_deg: f64,
}

fn missing(robot: &Robot, what: &str) -> RobotError {
    RobotError::NoKukaStatus {
        robot: robot.name.clone(),
        missing: what.to_string(),
    }
}

/// The point of line (p, u) nearest the line (r, v), if they are not parallel.
fn nearest_on(
    p: &Vector3<f64>,
    u: &Vector3<f64>,
    r: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let c = u.dot(v);
    let den = 1.0 - c * c;
    if den < TOLERANCE * TOLERANCE {
        return None;
    }
    let d = r - p;
    let t = (d.dot(u) - d.dot(v) * c) / den;
    Some(p + u * t)
}

/// `v` without its part along the unit `axis`.
fn across(v: &Vector3<f64>, axis: &Vector3<f64>) -> Vector3<f64> {
    v - axis * v.dot(axis)
}

impl KukaStatus {
    /// The Status geometry of `robot`.
    ///
    /// # Errors
    /// [`RobotError::NoKukaStatus`] naming the robot and what its geometry lacks: six revolute
    /// axes, A2 parallel to A3, A4 not parallel to A5, a wrist point off A3's axis, an A1
    /// axis not along the base frame's X.
    pub fn of(robot: &Robot) -> Result<Self, RobotError> {
        let joints = robot.chain.joints();
        let mut frames = [0; 6];
        let mut axes = [Vector3::zeros(); 6];
        let mut k = 0;
        for (i, j) in joints.iter().enumerate() {
            match j.kind {
                JointKind::Fixed => continue,
                JointKind::Revolute => {}
                _ => return Err(missing(robot, "six revolute axes (a joint that slides)")),
            }
            if k == 6 {
                return Err(missing(robot, "six axes (more moving joints)"));
            }
            // the base frame comes first in `frames`, then the frame of each joint
            frames[k] = i + 1;
            axes[k] = j.axis.normalize();
            k += 1;
        }
        if k != 6 {
            return Err(missing(robot, "six axes"));
        }
        let map = robot.kuka_axes;
        let q1_at_zero = -map.offsets[0] * map.signs[0];
        let mut me = KukaStatus {
            map,
            frames,
            axes,
            a1_point: Vector3::zeros(),
            a1_axis: Vector3::z_axis(),
            x_at_zero: Vector3::x(),
            q1_at_zero,
            stretched_a3_deg: 0.0,
        };
        let mut q: Joints = [0.0; 6];
        q[0] = q1_at_zero;
        let mut f = Vec::new();
        robot.frames(&q, &mut f);
        let (p1, z1) = me.axis(&f, 0);
        me.a1_point = p1;
        me.a1_axis = Unit::new_normalize(z1);
        let x = across(&Vector3::x(), &z1);
        if x.norm() < TOLERANCE {
            return Err(missing(
                robot,
                "an X axis of the A1 coordinate system (A1's axis is along the base frame's X)",
            ));
        }
        me.x_at_zero = x.normalize();
        let ((p2, z2), (p3, z3)) = (me.axis(&f, 1), me.axis(&f, 2));
        if z2.cross(&z3).norm() > TOLERANCE {
            return Err(missing(
                robot,
                "the stretched arm of Status bit 1 (A2 and A3 are not parallel)",
            ));
        }
        let w = me
            .wrist(&f)
            .ok_or_else(|| missing(robot, "a wrist point (A4 and A5 are parallel)"))?;
        let (u, v) = (across(&(p3 - p2), &z3), across(&(w - p3), &z3));
        if u.norm() < TOLERANCE || v.norm() < TOLERANCE {
            return Err(missing(
                robot,
                "the stretched arm of Status bit 1 (the wrist point or A3 on the axis before it)",
            ));
        }
        // the angle from the lever A2 → A3 to A3 → wrist about A3's axis, at A3 = 0: the arm
        // is stretched at the joint value −θ
        let theta = u.cross(&v).dot(&z3).atan2(u.dot(&v));
        let phi = (map.signs[2] * -theta + map.offsets[2]).to_degrees();
        me.stretched_a3_deg = if phi > 180.0 {
            phi - 360.0
        } else if phi <= -180.0 {
            phi + 360.0
        } else {
            phi
        };
        Ok(me)
    }

    /// A point and the unit direction of axis `k` (0 = A1) in the base frame, from the frames.
    fn axis(&self, f: &[Isometry3<f64>], k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let frame = &f[self.frames[k]];
        (frame.translation.vector, frame.rotation * self.axes[k])
    }

    fn wrist(&self, f: &[Isometry3<f64>]) -> Option<Vector3<f64>> {
        let ((p4, z4), (p5, z5)) = (self.axis(f, 3), self.axis(f, 4));
        nearest_on(&p4, &z4, &p5, &z5)
    }

    /// φ3: the controller's A3 with the arm stretched \[deg\].
    pub fn stretched_a3_deg(&self) -> f64 {
        self.stretched_a3_deg
    }

    /// Status and Turn of joint values `q` of `robot` (the robot this was found for).
    pub fn status_turn(&self, robot: &Robot, q: &Joints) -> (u8, u8) {
        let a = self.map.to_kuka_deg(q);
        let mut f = Vec::with_capacity(self.frames[5] + 1);
        robot.frames(q, &mut f);
        // A4 and A5 were found not parallel: the angle between them is a constant
        let w = self
            .wrist(&f)
            .unwrap_or(f[self.frames[3]].translation.vector);
        let x =
            UnitQuaternion::from_axis_angle(&self.a1_axis, q[0] - self.q1_at_zero) * self.x_at_zero;
        let mut status = 0u8;
        if (w - self.a1_point).dot(&x) < 0.0 {
            status |= 1;
        }
        if a[2] >= self.stretched_a3_deg {
            status |= 2;
        }
        if a[4] <= ZERO_DEG {
            status |= 4;
        }
        let mut turn = 0u8;
        for (i, v) in a.iter().enumerate() {
            if *v < -ZERO_DEG {
                turn |= 1 << i;
            }
        }
        (status, turn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_agilus_status_and_turn_from_its_chain_are_the_analytic_ones() {
        let r = Robot::agilus();
        let opw = r.opw.clone().unwrap();
        let s = KukaStatus::of(&r).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let mut seen = std::collections::BTreeSet::new();
        for _ in 0..20_000 {
            let q: Joints =
                std::array::from_fn(|i| rng.gen_range(r.limits.lower[i]..r.limits.upper[i]));
            let ours = s.status_turn(&r, &q);
            assert_eq!(ours, opw.status_turn(&q), "{q:?}");
            seen.insert(ours.0);
        }
        // every Status occurs, so each bit was compared both ways
        assert_eq!(seen.len(), 8, "{seen:?}");
        // the arm stretched: the wrist point furthest from A2's axis
        let phi = s.stretched_a3_deg();
        let reach = |a3: f64| {
            let q = [0.0, -1.0, a3.to_radians(), 0.3, 0.5, 0.0];
            let mut f = Vec::new();
            r.frames(&q, &mut f);
            (s.wrist(&f).unwrap() - f[2].translation.vector).norm()
        };
        assert!(
            reach(phi) > reach(phi + 1.0) && reach(phi) > reach(phi - 1.0),
            "{phi}"
        );
    }

    #[test]
    fn a_robot_whose_geometry_has_no_status_is_refused_naming_it() {
        let mut r = Robot::agilus();
        // A3 turned to be perpendicular to A2: no planar arm, no stretched A3
        let at = crate::AGILUS_URDF.find("<joint name=\"a3\"").unwrap();
        let (head, tail) = crate::AGILUS_URDF.split_at(at);
        let text = format!(
            "{head}{}",
            tail.replacen("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 1\"/>", 1)
        );
        let parallel = kinematics::Chain::from_urdf_str(&text, "base_link", "tool0").unwrap();
        let before = r.chain.joints()[2].axis;
        r.chain = parallel;
        assert_ne!(r.chain.joints()[2].axis, before, "the URDF edit took");
        let e = KukaStatus::of(&r).unwrap_err().to_string();
        assert!(e.contains(&r.name) && e.contains("A2 and A3"), "{e}");
    }
}

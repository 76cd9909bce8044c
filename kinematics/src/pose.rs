//! The KUKA pose convention {X, Y, Z, A, B, C} at the edge: millimetres and degrees, with the
//! rotation R = Rz(A) · Ry(B) · Rx(C) (A about z, then B about the new y, then C about the new x).
//! Inside the project poses are `Isometry3<f64>` in metres and radians.

use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::KinematicsError;

/// The KUKA {X, Y, Z, A, B, C} of a pose: X, Y, Z \[mm\], A, B, C \[deg\], with A and C in (−180, 180]
/// and B in [−90, 90]. At B = ±90° (gimbal lock) C is set to 0 and A carries the rotation.
///
/// # Example
/// ```
/// use kinematics::pose::{from_kuka_xyzabc, kuka_xyzabc};
/// let p = from_kuka_xyzabc([100.0, -20.0, 300.0, 30.0, 45.0, -60.0]);
/// let xyzabc = kuka_xyzabc(&p);
/// assert!((xyzabc[3] - 30.0).abs() < 1e-9 && (xyzabc[4] - 45.0).abs() < 1e-9);
/// ```
pub fn kuka_xyzabc(pose: &Isometry3<f64>) -> [f64; 6] {
    let t = pose.translation.vector * 1000.0;
    let m = pose.rotation.to_rotation_matrix();
    let m = m.matrix();
    // R = Rz(a) Ry(b) Rx(c): m20 = -sin b, m21 = cos b sin c, m22 = cos b cos c,
    // m10 = sin a cos b, m00 = cos a cos b.
    let sb = (-m[(2, 0)]).clamp(-1.0, 1.0);
    let cb = (m[(2, 1)].powi(2) + m[(2, 2)].powi(2)).sqrt();
    let b = sb.atan2(cb);
    let (a, c) = if cb > 1e-12 {
        (m[(1, 0)].atan2(m[(0, 0)]), m[(2, 1)].atan2(m[(2, 2)]))
    } else {
        // Gimbal lock: c = 0, a from the remaining rotation about z.
        ((-m[(0, 1)]).atan2(m[(1, 1)]), 0.0)
    };
    [
        t.x,
        t.y,
        t.z,
        a.to_degrees(),
        b.to_degrees(),
        c.to_degrees(),
    ]
}

/// The pose of a KUKA {X, Y, Z, A, B, C}: X, Y, Z \[mm\], A, B, C \[deg\].
pub fn from_kuka_xyzabc(xyzabc: [f64; 6]) -> Isometry3<f64> {
    let [x, y, z, a, b, c] = xyzabc;
    from_xyz_abc_rad(
        [x / 1000.0, y / 1000.0, z / 1000.0],
        [a.to_radians(), b.to_radians(), c.to_radians()],
    )
}

/// The pose of a position \[m\] and KUKA angles A, B, C \[rad\] (R = Rz(A) · Ry(B) · Rx(C)).
pub fn from_xyz_abc_rad(xyz: [f64; 3], abc: [f64; 3]) -> Isometry3<f64> {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), abc[0])
        * Rotation3::from_axis_angle(&Vector3::y_axis(), abc[1])
        * Rotation3::from_axis_angle(&Vector3::x_axis(), abc[2]);
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// As [`from_kuka_xyzabc`], refusing NaN or infinite components.
///
/// # Errors
/// [`KinematicsError::NonFinitePose`] naming the component.
pub fn try_from_kuka_xyzabc(xyzabc: [f64; 6]) -> Result<Isometry3<f64>, KinematicsError> {
    const NAMES: [&str; 6] = ["X", "Y", "Z", "A", "B", "C"];
    for (i, v) in xyzabc.iter().enumerate() {
        if !v.is_finite() {
            return Err(KinematicsError::NonFinitePose {
                component: NAMES[i],
                value: *v,
            });
        }
    }
    Ok(from_kuka_xyzabc(xyzabc))
}

/// Checks that every component of a pose is finite.
///
/// # Errors
/// [`KinematicsError::NonFinitePose`] naming the component.
pub fn check_finite_pose(pose: &Isometry3<f64>) -> Result<(), KinematicsError> {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    let items = [
        ("x", t.x),
        ("y", t.y),
        ("z", t.z),
        ("qx", q.x),
        ("qy", q.y),
        ("qz", q.z),
        ("qw", q.w),
    ];
    for (name, v) in items {
        if !v.is_finite() {
            return Err(KinematicsError::NonFinitePose {
                component: name,
                value: v,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_axes_follow_the_kuka_convention() {
        // A = 90°: x axis goes to y.
        let p = from_kuka_xyzabc([0.0, 0.0, 0.0, 90.0, 0.0, 0.0]);
        let x = p.rotation * Vector3::x();
        assert!((x - Vector3::y()).norm() < 1e-12);
        // B = 90°: x axis goes to −z (rotation about y).
        let p = from_kuka_xyzabc([0.0, 0.0, 0.0, 0.0, 90.0, 0.0]);
        assert!((p.rotation * Vector3::x() + Vector3::z()).norm() < 1e-12);
        // C = 90°: y axis goes to z.
        let p = from_kuka_xyzabc([0.0, 0.0, 0.0, 0.0, 0.0, 90.0]);
        assert!((p.rotation * Vector3::y() - Vector3::z()).norm() < 1e-12);
        // Order: A then B about the new y: Rz(90) Ry(90) maps x to -z, z to y·… check z.
        let p = from_kuka_xyzabc([0.0, 0.0, 0.0, 90.0, 90.0, 0.0]);
        assert!((p.rotation * Vector3::z() - Vector3::y()).norm() < 1e-12);
    }

    #[test]
    fn round_trip_over_a_grid() {
        for a in [-179.0, -90.0, -10.0, 0.0, 45.0, 179.0] {
            for b in [-89.0, -30.0, 0.0, 30.0, 89.0] {
                for c in [-179.0, -45.0, 0.0, 120.0, 180.0] {
                    let v = [12.5, -300.0, 800.0, a, b, c];
                    let p = from_kuka_xyzabc(v);
                    let w = kuka_xyzabc(&p);
                    let q = from_kuka_xyzabc(w);
                    assert!((p.translation.vector - q.translation.vector).norm() < 1e-12);
                    assert!(p.rotation.angle_to(&q.rotation) < 1e-9, "{v:?} -> {w:?}");
                    assert!((w[0] - 12.5).abs() < 1e-9 && (w[2] - 800.0).abs() < 1e-9);
                    assert!((w[4] - b).abs() < 1e-7, "{v:?} -> {w:?}");
                }
            }
        }
    }

    #[test]
    fn gimbal_lock_keeps_the_rotation() {
        for a in [-120.0, 0.0, 35.0] {
            for c in [-50.0, 0.0, 20.0] {
                for b in [90.0, -90.0] {
                    let p = from_kuka_xyzabc([0.0, 0.0, 0.0, a, b, c]);
                    let w = kuka_xyzabc(&p);
                    assert_eq!(w[5], 0.0);
                    let q = from_kuka_xyzabc(w);
                    assert!(p.rotation.angle_to(&q.rotation) < 1e-9);
                }
            }
        }
    }

    #[test]
    fn non_finite_components_are_named() {
        let e = try_from_kuka_xyzabc([0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("`Y`"), "{e}");
    }
}

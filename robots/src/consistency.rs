//! The robot description checked against itself: the sidecar's OPW model against the URDF chain.

use kinematics::{Chain, Joints, Opw};

use crate::RobotError;

/// Largest distance between the OPW model's tool0 and the chain's \[m\] (and rotation \[rad\]).
pub const OPW_TOLERANCE: f64 = 1e-9;

/// The joint vectors the two models are compared at: zero, each axis alone at ±1 rad, and a few
/// mixed configurations \[rad\]. Limits do not matter: both are exact models of the same arm.
fn probes() -> Vec<Joints> {
    let mut out = vec![[0.0; 6]];
    for i in 0..6 {
        for s in [-1.0, 1.0] {
            let mut q = [0.0; 6];
            q[i] = s;
            out.push(q);
        }
    }
    out.extend([
        [0.3, -1.2, 1.1, 0.4, -0.7, 1.0],
        [-2.0, -0.4, -1.3, 2.2, 1.5, -2.5],
        [1.1, 0.5, 2.0, -1.7, 0.2, 0.9],
        [2.7, -2.9, 0.6, 0.1, -1.9, 3.0],
    ]);
    out
}

/// Checks that the OPW model and the chain give the same tool0 pose at [`probes`] to
/// [`OPW_TOLERANCE`].
///
/// # Errors
/// [`RobotError::OpwMismatch`] with the joint vector where they differ most.
pub fn opw_matches_chain(opw: &Opw, chain: &Chain) -> Result<(), RobotError> {
    let mut worst: Option<(f64, f64, f64, Joints)> = None;
    for q in probes() {
        let (a, b) = (opw.forward(&q), chain.forward(&q));
        let by_m = (a.translation.vector - b.translation.vector).norm();
        let by_rad = a.rotation.angle_to(&b.rotation);
        // NaN (a model that does not evaluate) counts as the worst mismatch.
        let bad = if by_m.is_nan() || by_rad.is_nan() {
            f64::INFINITY
        } else {
            by_m.max(by_rad)
        };
        if bad > OPW_TOLERANCE && worst.as_ref().is_none_or(|w| w.0 < bad) {
            worst = Some((bad, by_m, by_rad, q));
        }
    }
    match worst {
        None => Ok(()),
        Some((_, by_m, by_rad, q)) => Err(RobotError::OpwMismatch {
            joints_deg: format!(
                "({})",
                q.map(|v| format!("{:.1}", v.to_degrees())).join(", ")
            ),
            by_m,
            by_rad,
        }),
    }
}

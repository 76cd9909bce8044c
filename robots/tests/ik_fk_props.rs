//! Property tests: IK of FK returns the original joints. For the built-in Agilus (analytic
//! IK), among every solution of the TCP pose of random joints within the limits; for the same
//! robot without its OPW table (numeric IK), the solution nearest a seed a little off.

use proptest::prelude::*;
use robots::{Robot, AGILUS_SIDECAR, AGILUS_URDF};

/// Fractions of the limits (inside 95 % of each range) turned into joints.
fn joints(robot: &Robot, f: [f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let (lo, hi) = (robot.limits.lower[i], robot.limits.upper[i]);
        let mid = 0.5 * (lo + hi);
        mid + 0.95 * 0.5 * (hi - lo) * f[i]
    })
}

/// Away from singularities, where the joints of a pose are unique on their branch: the
/// Jacobian's condition number below 1e3.
fn regular(robot: &Robot, q: &[f64; 6]) -> bool {
    let sv = robot.chain.jacobian(q).svd(false, false).singular_values;
    let (max, min) = sv
        .iter()
        .fold((0.0f64, f64::INFINITY), |(a, b), &s| (a.max(s), b.min(s)));
    min > 1e-9 && max / min < 1e3
}

fn distance(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (0..6).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

fn numeric_agilus() -> Robot {
    let (a, b) = (
        AGILUS_SIDECAR.find("[opw]").unwrap(),
        AGILUS_SIDECAR.find("[tool]").unwrap(),
    );
    let sidecar = format!("{}{}", &AGILUS_SIDECAR[..a], &AGILUS_SIDECAR[b..]);
    Robot::from_strs(AGILUS_URDF, "a.urdf", &sidecar, "a.toml").unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn analytic_ik_of_fk_holds_the_original_joints(f in prop::array::uniform6(-1.0f64..1.0)) {
        let robot = Robot::agilus();
        let q = joints(&robot, f);
        prop_assume!(regular(&robot, &q));
        let tcp = robot.tcp_pose(&q);
        let ik = robot.inverse(&tcp);
        let nearest = ik
            .solutions
            .iter()
            .map(|s| distance(&s.joints, &q))
            .fold(f64::INFINITY, f64::min);
        prop_assert!(nearest < 1e-7, "q {:?}: nearest of {} solutions {:.3e} rad away", q, ik.len(), nearest);
        for s in &ik.solutions {
            let p = robot.tcp_pose(&s.joints);
            prop_assert!((p.translation.vector - tcp.translation.vector).norm() < 1e-9);
            prop_assert!(p.rotation.angle_to(&tcp.rotation) < 1e-9);
            prop_assert!(robot.limits.contains(&s.joints));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn numeric_ik_of_fk_near_a_seed_returns_the_original_joints(
        f in prop::array::uniform6(-1.0f64..1.0),
        off in prop::array::uniform6(-0.05f64..0.05),
    ) {
        let robot = numeric_agilus();
        prop_assert!(robot.opw.is_none());
        let q = joints(&robot, f);
        prop_assume!(regular(&robot, &q));
        let seed: [f64; 6] = std::array::from_fn(|i| q[i] + off[i]);
        let ik = robot.inverse_near(&robot.tcp_pose(&q), &seed);
        prop_assert!(!ik.is_empty(), "q {:?}: no solution", q);
        let d = distance(&ik.solutions[0].joints, &q);
        prop_assert!(d < 1e-7, "q {:?}: the first solution is {:.3e} rad away", q, d);
    }
}

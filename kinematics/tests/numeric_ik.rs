//! Numeric IK on the Agilus chain and on a chain with a prismatic joint.

use kinematics::{Chain, NumericIkOptions, Opw};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const AGILUS: &str = include_str!("../../robots/src/agilus/agilus.urdf");
const HOME: [f64; 6] = [
    0.0,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
    0.0,
    0.5,
    0.0,
];

fn success_rate(samples: usize, seed: u64) -> (f64, usize, f64) {
    let chain = Chain::from_urdf_str(AGILUS, "base_link", "tool0").unwrap();
    let opw = Opw::kuka_kr6_r900_sixx();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let options = NumericIkOptions::default();
    let mut ok = 0;
    let mut iterations = Vec::with_capacity(samples);
    let mut restarts = 0;
    for k in 0..samples {
        let q: Vec<f64> = (0..6)
            .map(|i| rng.gen_range(opw.lower[i]..=opw.upper[i]))
            .collect();
        let target = chain.forward(&q);
        let r = chain
            .inverse_numeric(
                &target,
                &HOME,
                &NumericIkOptions {
                    seed: k as u64,
                    ..options
                },
            )
            .unwrap();
        iterations.push(r.iterations);
        restarts += r.restarts;
        if r.converged() {
            ok += 1;
            let p = chain.forward(&r.joints);
            assert!((p.translation.vector - target.translation.vector).norm() < 1e-8);
            assert!(chain.check_joints(&r.joints).is_ok());
        }
    }
    iterations.sort_unstable();
    (
        ok as f64 / samples as f64,
        iterations[samples / 2],
        restarts as f64 / samples as f64,
    )
}

#[test]
fn numeric_ik_converges_on_random_reachable_poses() {
    let (rate, median, restarts) = success_rate(1_000, 11);
    println!("numeric IK: 1000 poses, success {:.2} %, median iterations {median}, mean restarts {restarts:.3}", rate * 100.0);
    assert!(rate >= 0.995, "{rate}");
}

/// The quality bar: `cargo test -p kinematics --release --test numeric_ik -- --ignored --nocapture`.
#[test]
#[ignore]
fn numeric_ik_10000() {
    let (rate, median, restarts) = success_rate(10_000, 2026);
    println!("numeric IK: 10000 poses, success {:.3} %, median iterations {median}, mean restarts {restarts:.3}", rate * 100.0);
    assert!(rate >= 0.999, "{rate}");
}

#[test]
fn not_converged_reports_the_residual() {
    let chain = Chain::from_urdf_str(AGILUS, "base_link", "tool0").unwrap();
    let target = nalgebra::Isometry3::translation(3.0, 0.0, 0.0);
    let r = chain
        .inverse_numeric(
            &target,
            &HOME,
            &NumericIkOptions {
                restarts: 2,
                ..Default::default()
            },
        )
        .unwrap();
    assert!(!r.converged());
    assert!(r.error_m > 1.9, "{}", r.error_m);
    assert_eq!(r.restarts, 2);
    assert!(chain.check_joints(&r.joints).is_ok());
}

#[test]
fn bad_input_is_refused() {
    let chain = Chain::from_urdf_str(AGILUS, "base_link", "tool0").unwrap();
    let t = chain.forward(&HOME);
    assert!(chain
        .inverse_numeric(&t, &[0.0; 5], &Default::default())
        .is_err());
    let mut bad = t;
    bad.translation.x = f64::NAN;
    assert!(chain
        .inverse_numeric(&bad, &HOME, &Default::default())
        .is_err());
    let o = NumericIkOptions {
        tolerance_m: -1.0,
        ..Default::default()
    };
    assert!(chain.inverse_numeric(&t, &HOME, &o).is_err());
}

#[test]
fn works_on_a_chain_with_a_prismatic_joint() {
    let urdf = r#"<robot name="r">
      <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" velocity="1" effort="0"/></joint>
      <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0 0 0.2"/>
        <axis xyz="1 0 0"/><limit lower="0" upper="0.5" velocity="1" effort="0"/></joint>
      <joint name="j3" type="revolute"><parent link="c"/><child link="d"/><origin xyz="0 0 0.1"/>
        <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="0"/></joint>
    </robot>"#;
    let chain = Chain::from_urdf_str(urdf, "a", "d").unwrap();
    // A 3-joint chain cannot match a full pose in general; target a reachable one.
    let q = [0.7, 0.3, -0.4];
    let t = chain.forward(&q);
    let r = chain
        .inverse_numeric(&t, &[0.0, 0.1, 0.0], &Default::default())
        .unwrap();
    assert!(r.converged(), "{r:?}");
    assert!((r.joints[1] - 0.3).abs() < 1e-6);
}

//! FK ∘ IK round trip of the analytic IK over random configurations within the limits.

use kinematics::{Chain, Joints, Opw};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const AGILUS: &str = include_str!("../../robots/src/agilus/agilus.urdf");

struct Report {
    samples: usize,
    near_singular: usize,
    worst_m: f64,
    worst_rad: f64,
    worst_original: f64,
    solutions: usize,
}

fn round_trip(samples: usize, seed: u64) -> Report {
    let chain = Chain::from_urdf_str(AGILUS, "base_link", "tool0").unwrap();
    let opw = Opw::kuka_kr6_r900_sixx();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut r = Report {
        samples,
        near_singular: 0,
        worst_m: 0.0,
        worst_rad: 0.0,
        worst_original: 0.0,
        solutions: 0,
    };
    for _ in 0..samples {
        let mut q: Joints = [0.0; 6];
        for (i, v) in q.iter_mut().enumerate() {
            *v = rng.gen_range(opw.lower[i]..=opw.upper[i]);
        }
        let pose = chain.forward(&q);
        let all = opw.inverse(&pose);
        assert!(
            !all.is_empty(),
            "no solution for {q:?}: {:?}",
            all.unreachable
        );
        r.solutions += all.len();
        for s in &all.solutions {
            let p = chain.forward(&s.joints);
            let em = (p.translation.vector - pose.translation.vector).norm();
            let er = p.rotation.angle_to(&pose.rotation);
            r.worst_m = r.worst_m.max(em);
            r.worst_rad = r.worst_rad.max(er);
            assert!(
                em < 1e-10 && er < 1e-9,
                "{q:?} -> {:?}: {em:e} m {er:e} rad",
                s.joints
            );
            assert!(opw.lower.iter().zip(&s.joints).all(|(l, v)| v >= l));
            assert!(opw.upper.iter().zip(&s.joints).all(|(u, v)| v <= u));
            assert!(s.joints.iter().all(|v| v.is_finite()));
        }
        if q[4].abs() < 1e-3 {
            r.near_singular += 1;
            continue;
        }
        let d = all
            .solutions
            .iter()
            .map(|s| {
                s.joints
                    .iter()
                    .zip(&q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        r.worst_original = r.worst_original.max(d);
        assert!(
            d < 1e-8,
            "original {q:?} not among the solutions (nearest at {d:e})"
        );
    }
    r
}

fn print(r: &Report) {
    println!(
        "round trip: {} samples, {} solutions ({:.2} per pose), {} with |A5| < 1e-3; \
         worst pose error {:.2e} m, {:.2e} rad; worst distance of the original {:.2e} rad",
        r.samples,
        r.solutions,
        r.solutions as f64 / r.samples as f64,
        r.near_singular,
        r.worst_m,
        r.worst_rad,
        r.worst_original
    );
}

#[test]
fn round_trip_5000() {
    print(&round_trip(5_000, 7));
}

/// The full quality bar: `cargo test -p kinematics --release --test opw_round_trip -- --ignored --nocapture`.
#[test]
#[ignore]
fn round_trip_100000() {
    print(&round_trip(100_000, 2026));
}

#[test]
fn exact_wrist_singularity_yields_finite_solutions_and_is_reported() {
    let chain = Chain::from_urdf_str(AGILUS, "base_link", "tool0").unwrap();
    let opw = Opw::kuka_kr6_r900_sixx();
    let q = [0.3, -1.4, 1.2, 0.7, 0.0, -0.2];
    let pose = chain.forward(&q);
    let all = opw.inverse(&pose);
    assert!(!all.is_empty());
    assert!(all.solutions.iter().any(|s| s.singularities.wrist));
    for s in &all.solutions {
        assert!(s.joints.iter().all(|v| v.is_finite()));
        assert_eq!(s.singularities.wrist, s.joints[4].abs() < 1e-3);
        let p = chain.forward(&s.joints);
        assert!((p.translation.vector - pose.translation.vector).norm() < 1e-10);
        assert!(p.rotation.angle_to(&pose.rotation) < 1e-9);
    }
    // With a hint, A4 keeps the hint's value and the original is found.
    let near = opw.inverse_near(&pose, &q);
    let best = near.solutions[0].joints;
    assert!(
        best.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9),
        "{best:?}"
    );
}

#[test]
fn shoulder_singularity_and_stretched_elbow_yield_no_nan() {
    let opw = Opw::kuka_kr6_r900_sixx();
    // Wrist centre on the A1 axis: pointing down at (0, 0, z).
    let down = nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let pose = nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(0.0, 0.0, 0.6), down);
    let all = opw.inverse(&pose);
    for s in &all.solutions {
        assert!(s.joints.iter().all(|v| v.is_finite()));
        assert!(s.singularities.shoulder);
        assert!(s.error_m < 1e-10);
    }
    // Arm stretched: A3 at the stretched angle, tool pointing along the arm.
    let phi = (0.035f64).atan2(0.420);
    let q = [0.0, -1.0, phi, 0.0, 0.3, 0.0];
    let all = opw.inverse(&opw.forward(&q));
    assert!(!all.is_empty());
    assert!(all.solutions.iter().any(|s| s.singularities.elbow));
    assert!(all
        .solutions
        .iter()
        .all(|s| s.joints.iter().all(|v| v.is_finite())));
}

#[test]
fn unreachable_poses_say_why() {
    let opw = Opw::kuka_kr6_r900_sixx();
    let pose = nalgebra::Isometry3::translation(2.0, 0.0, 0.4);
    let all = opw.inverse(&pose);
    assert!(all.is_empty());
    match all.unreachable {
        Some(kinematics::Unreachable::OutOfReach { by_m }) => {
            assert!(by_m > 0.9 && by_m < 1.2, "{by_m}")
        }
        other => panic!("{other:?}"),
    }
    // Reachable wrist centre but only with A2 beyond its limit: straight up behind, tool down.
    let q = [0.0, 0.9, 0.3, 0.0, 0.5, 0.0];
    let mut wide = opw.clone();
    wide.upper[1] = 3.0;
    let pose = wide.forward(&q);
    let all = opw.inverse(&pose);
    if all.is_empty() {
        assert!(
            matches!(
                all.unreachable,
                Some(kinematics::Unreachable::JointLimits { .. })
            ),
            "{:?}",
            all.unreachable
        );
    }
}

#[test]
fn status_and_turn_follow_kuka() {
    let opw = Opw::kuka_kr6_r900_sixx();
    // Mastering-like pose with A5 > 0 and all axes ≥ 0 except A2.
    let q = [0.1, -1.5, 1.5, 0.2, 0.4, 0.3];
    let all = opw.inverse(&opw.forward(&q));
    let s = all
        .solutions
        .iter()
        .find(|s| s.joints.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9))
        .unwrap();
    assert_eq!(s.status, 0b010, "front, A3 ≥ φ, A5 > 0");
    assert_eq!(s.turn, 0b000010, "only A2 < 0");
    // Every solution: bit 2 iff A5 ≤ 0; turn bits iff negative.
    for s in &all.solutions {
        assert_eq!(opw.status_turn(&s.joints), (s.status, s.turn));
        assert_eq!(s.status & 4 != 0, s.joints[4] <= 0.0);
        for i in 0..6 {
            assert_eq!(s.turn & (1 << i) != 0, s.joints[i] < 0.0);
        }
    }
    // Overhead: the lower arm leaning back puts the wrist centre behind A1.
    let q = [0.2, -2.9, 0.4, 0.0, 0.5, 0.0];
    let pose = opw.forward(&q);
    let wrist = pose.translation.vector - pose.rotation * nalgebra::Vector3::z() * opw.c4;
    let x_a1 = wrist.x * (-q[0]).cos() + wrist.y * (-q[0]).sin();
    assert!(x_a1 < 0.0);
    let all = opw.inverse(&pose);
    let s = all
        .solutions
        .iter()
        .find(|s| s.joints.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9))
        .unwrap();
    assert_eq!(s.status & 1, 1);
    assert!(
        all.solutions.iter().any(|s| s.status & 1 == 0),
        "the front branches exist too"
    );
}

#[test]
fn closest_to_sorts_by_distance() {
    let opw = Opw::kuka_kr6_r900_sixx();
    let q = [0.1, -1.2, 1.4, 0.3, 0.8, -0.2];
    let all = opw.inverse(&opw.forward(&q)).closest_to(&q);
    assert!(all.solutions[0]
        .joints
        .iter()
        .zip(&q)
        .all(|(a, b)| (a - b).abs() < 1e-9));
    let d: Vec<f64> = all
        .solutions
        .iter()
        .map(|s| kinematics::opw::joint_distance(&s.joints, &q))
        .collect();
    assert!(d.windows(2).all(|w| w[0] <= w[1]));
}

#[test]
fn the_nearest_solution_alone_is_the_first_of_all_sorted_by_distance() {
    let chain = Chain::from_urdf_str(AGILUS, "base_link", "tool0").unwrap();
    let opw = Opw::kuka_kr6_r900_sixx();
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let (mut compared, mut none, mut copies) = (0, 0, 0);
    for _ in 0..3000 {
        let q: Joints = std::array::from_fn(|i| rng.gen_range(opw.lower[i]..=opw.upper[i]));
        // near the pose's own configuration (a walk), or anywhere
        let near: Joints = match rng.gen_bool(0.5) {
            true => std::array::from_fn(|i| q[i] + rng.gen_range(-0.05..0.05)),
            false => std::array::from_fn(|i| rng.gen_range(opw.lower[i]..=opw.upper[i])),
        };
        // within reach, or sometimes out of it
        let mut pose = chain.forward(&q);
        if rng.gen_bool(0.05) {
            pose.translation.vector *= 3.0;
        }
        let all = opw.inverse_near(&pose, &near);
        let one = opw.inverse_nearest(&pose, &near);
        match all.solutions.first() {
            Some(first) => {
                assert_eq!(one.solutions.len(), 1);
                assert_eq!(&one.solutions[0], first, "for {q:?} near {near:?}");
                compared += 1;
                copies += usize::from(all.solutions.len() > 8);
            }
            None => {
                assert!(one.solutions.is_empty());
                assert_eq!(one.unreachable, all.unreachable);
                none += 1;
            }
        }
    }
    assert!(
        compared > 2500 && none > 50 && copies > 500,
        "{compared} {none} {copies}"
    );
}

//! Property tests (fixed seeds, so every run draws the same cases): IK of FK returns the
//! original joints. For the built-in Agilus (analytic IK), among every solution of the TCP pose
//! of random joints within the limits; for the same robot without its OPW table (numeric IK),
//! the solution nearest a seed a little off — where the seed is unambiguously nearest the
//! original: near the elbow singularity the other elbow branch can be as near (see
//! `numeric_ik_next_to_the_elbow_singularity_takes_either_branch_from_a_seed_between_them`).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use robots::{Robot, AGILUS_SIDECAR, AGILUS_URDF};

/// `cases` drawn from a fixed seed: the same cases in every run (CI must be deterministic).
fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Fractions of the limits (inside 95 % of each range) turned into joints.
fn joints(robot: &Robot, f: [f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let (lo, hi) = (robot.limits.lower[i], robot.limits.upper[i]);
        let mid = 0.5 * (lo + hi);
        mid + 0.95 * 0.5 * (hi - lo) * f[i]
    })
}

/// Away from singularities, where the joints of a pose are unique on their branch: the
/// Jacobian's condition number below 1e3. Not a bound on how near the other branches are
/// (see [`branch_gap`]).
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

fn euclidean(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (0..6).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

/// The Euclidean joint distance from `q` to the nearest other IK solution of its TCP pose
/// (the analytic IK of the same kinematics): what a seed must stay well inside for `q` to be
/// the solution nearest it. Next to the elbow singularity the two elbow branches are this
/// close (0.069 rad 0.028 rad from it), although the Jacobian's condition number is only
/// a few hundred there.
fn branch_gap(q: &[f64; 6]) -> f64 {
    let robot = Robot::agilus();
    robot
        .inverse(&robot.tcp_pose(q))
        .solutions
        .iter()
        .map(|s| euclidean(&s.joints, q))
        .filter(|d| *d > 1e-6)
        .fold(f64::INFINITY, f64::min)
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
    #![proptest_config(config(256, 0x1b_f4a1))]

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
    #![proptest_config(config(48, 0x1b_f4a2))]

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
        // q is the solution nearest the seed, by a margin: the seed within 40 % of the way to
        // the nearest other solution.
        prop_assume!(euclidean(&seed, &q) < 0.4 * branch_gap(&q));
        let ik = robot.inverse_near(&robot.tcp_pose(&q), &seed);
        prop_assert!(!ik.is_empty(), "q {:?}: no solution", q);
        let d = distance(&ik.solutions[0].joints, &q);
        prop_assert!(d < 1e-7, "q {:?}: the first solution is {:.3e} rad away", q, d);
    }
}

/// The case that once failed with random seeds (proptest seed `cc c8bd05aa…`): q 0.028 rad
/// from the elbow singularity (A3 = 0.0831), the seed 0.041 rad off on A3, towards it. The two
/// elbow branches are 0.069 rad apart there and the seed lies between them, 0.0409 rad from q
/// and 0.0431 rad from the other (0.029 rad in the largest joint change): either is right, and
/// the numeric IK gives the other. The property holds where the seed is unambiguously nearest
/// (the `branch_gap` condition excludes this case); from a seed a quarter as far off, q.
#[test]
fn numeric_ik_next_to_the_elbow_singularity_takes_either_branch_from_a_seed_between_them() {
    let robot = numeric_agilus();
    let q = joints(
        &robot,
        [
            0.0,
            0.0,
            -0.1133456531929689,
            0.0,
            -0.32797994300946093,
            0.0,
        ],
    );
    let tcp = robot.tcp_pose(&q);
    let analytic: Vec<[f64; 6]> = Robot::agilus()
        .inverse(&tcp)
        .solutions
        .iter()
        .map(|s| s.joints)
        .collect();
    let other = *analytic
        .iter()
        .filter(|s| euclidean(s, &q) > 1e-6)
        .min_by(|a, b| euclidean(a, &q).total_cmp(&euclidean(b, &q)))
        .unwrap();
    // the other elbow branch, 0.069 rad away
    let gap = euclidean(&other, &q);
    assert!((0.06..0.08).contains(&gap), "{gap}");
    assert!((other[2] - q[2] - 0.0567).abs() < 1e-3, "{other:?}");
    let seed = {
        let mut s = q;
        s[2] += 0.040877219173180365;
        s
    };
    let (to_q, to_other) = (euclidean(&seed, &q), euclidean(&seed, &other));
    assert!(
        (to_q - to_other).abs() < 0.1 * to_q,
        "{to_q} {to_other}: the seed lies between the branches"
    );
    assert!(to_q > 0.4 * branch_gap(&q), "excluded by the property");
    let first = robot.inverse_near(&tcp, &seed).solutions[0].joints;
    assert!(
        analytic.iter().any(|s| distance(s, &first) < 1e-7),
        "{first:?} is an IK solution"
    );
    // a seed clearly nearer q: q
    let mut near = q;
    near[2] += 0.01;
    let first = robot.inverse_near(&tcp, &near).solutions[0].joints;
    assert!(distance(&first, &q) < 1e-7, "{first:?} against {q:?}");
}

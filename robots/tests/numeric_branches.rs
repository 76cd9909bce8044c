//! A robot without OPW parameters: its numeric IK finds the branches the analytic one does.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robots::{Robot, AGILUS_SIDECAR, AGILUS_URDF};

/// The built-in sidecar without its `[opw]` table.
pub fn sidecar_without_opw() -> String {
    let (a, b) = (
        AGILUS_SIDECAR.find("[opw]").unwrap(),
        AGILUS_SIDECAR.find("[tool]").unwrap(),
    );
    format!("{}{}", &AGILUS_SIDECAR[..a], &AGILUS_SIDECAR[b..])
}

fn numeric_agilus() -> Robot {
    let r = Robot::from_strs(AGILUS_URDF, "a.urdf", &sidecar_without_opw(), "a.toml").unwrap();
    assert!(r.opw.is_none());
    r
}

#[test]
fn numeric_ik_finds_every_analytic_branch() {
    let (analytic, numeric) = (Robot::agilus(), numeric_agilus());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut total, mut found, mut extra) = (0, 0, 0);
    let started = std::time::Instant::now();
    for _ in 0..60 {
        let q: [f64; 6] = std::array::from_fn(|i| {
            let (lo, hi) = (analytic.limits.lower[i], analytic.limits.upper[i]);
            rng.gen_range(lo * 0.95..hi * 0.95)
        });
        let tcp = analytic.tcp_pose(&q);
        let a = analytic.inverse(&tcp);
        let n = numeric.inverse(&tcp);
        for s in &n.solutions {
            let p = numeric.tcp_pose(&s.joints);
            assert!((p.translation.vector - tcp.translation.vector).norm() < 1e-10);
            assert!(numeric.limits.contains(&s.joints));
        }
        let close = |x: &[f64; 6], y: &[f64; 6]| (0..6).all(|i| (x[i] - y[i]).abs() < 1e-6);
        total += a.len();
        found += a
            .solutions
            .iter()
            .filter(|s| n.solutions.iter().any(|m| close(&m.joints, &s.joints)))
            .count();
        for s in &a.solutions {
            if !n.solutions.iter().any(|m| close(&m.joints, &s.joints)) {
                eprintln!(
                    "missed {:?} branch {} of {}",
                    s.joints.map(|v| (v.to_degrees() * 10.0).round() / 10.0),
                    s.branch,
                    a.len()
                );
            }
        }
        extra += n
            .solutions
            .iter()
            .filter(|m| !a.solutions.iter().any(|s| close(&m.joints, &s.joints)))
            .count();
        // The nearest to the original is the original.
        let near = numeric.inverse_near(&tcp, &q);
        assert!(
            close(&near.solutions[0].joints, &q),
            "{:?} {:?}",
            near.solutions[0].joints,
            q
        );
    }
    eprintln!(
        "numeric found {found} of {total} analytic solutions, {extra} others, in {:?}",
        started.elapsed()
    );
    assert_eq!(extra, 0);
    assert_eq!(found, total);
}

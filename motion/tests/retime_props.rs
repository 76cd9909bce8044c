//! Property tests of the checked retiming: random paths and limit scales never give a written
//! trajectory that the finite-difference check refuses, and raising a limit never makes a
//! feasible retiming infeasible. The cases are drawn from a fixed seed, so every run (CI's
//! included) checks the same ones.

use motion::timing::{retime_checked, JointLimits, JointPath, OptimalOptions};
use motion::validate::{breach, validate};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// Base limits multiplied by the scales (1 … 1000 keeps every limit within its range).
fn limits(scale_v: f64, scale_a: f64, scale_j: f64) -> JointLimits {
    let mut l = robots::Robot::agilus().limits;
    l.max_velocity = [0.1 * scale_v; 6];
    l.max_acceleration = [1.0 * scale_a; 6];
    l.max_jerk = [10.0 * scale_j; 6];
    l
}

fn path(points: Vec<[f64; 6]>, agilus: &JointLimits) -> JointPath {
    // inside the Agilus' position range, scaled into its middle half
    let waypoints = points
        .iter()
        .map(|p| {
            std::array::from_fn(|j| {
                let (lo, hi) = (agilus.lower[j], agilus.upper[j]);
                0.5 * (lo + hi) + 0.25 * (hi - lo) * p[j]
            })
        })
        .collect();
    JointPath::new(waypoints)
}

fn points() -> impl Strategy<Value = Vec<[f64; 6]>> {
    prop::collection::vec(prop::array::uniform6(-1.0f64..1.0), 2..5)
}

proptest! {
    // A fixed seed and case count (whatever PROPTEST_RNG_SEED / PROPTEST_CASES say): the same
    // cases in CI on every run, a dozen retimings each, a few seconds in all.
    #![proptest_config(ProptestConfig {
        cases: 12,
        rng_seed: RngSeed::Fixed(15),
        ..ProptestConfig::default()
    })]

    #[test]
    fn written_trajectories_pass_the_finite_difference_check(
        pts in points(),
        sv in 1.0f64..1000.0,
        sa in 1.0f64..1000.0,
        sj in 1.0f64..1000.0,
        jerk in any::<bool>(),
    ) {
        let lim = limits(sv, sa, sj);
        let path = path(pts, &lim);
        let options = OptimalOptions { limit_jerk: jerk, ..OptimalOptions::default() };
        let r = retime_checked(&path, &lim, &options);
        let r = match r {
            Ok(r) => r,
            Err(e) => return Err(TestCaseError::fail(format!("refused: {e}"))),
        };
        // checked again, independently of what retime_checked reported
        let report = validate(&r.samples, &lim, jerk, None);
        prop_assert_eq!(breach(&report, 0.01), None);
        prop_assert!(report.fd_acceleration.margin >= -motion::validate::FD_TOLERANCE);
    }

    #[test]
    fn raising_a_limit_keeps_a_retiming_feasible(
        pts in points(),
        s in 1.0f64..100.0,
        raise in 1.0f64..10.0,
        which in 0usize..3,
    ) {
        let lim = limits(s, s, s);
        let path = path(pts, &lim);
        let options = OptimalOptions { limit_jerk: true, ..OptimalOptions::default() };
        let base = retime_checked(&path, &lim, &options);
        prop_assume!(base.is_ok());
        let mut higher = lim;
        match which {
            0 => higher.max_velocity = lim.max_velocity.map(|v| v * raise),
            1 => higher.max_acceleration = lim.max_acceleration.map(|v| v * raise),
            _ => higher.max_jerk = lim.max_jerk.map(|v| v * raise),
        }
        let raised = retime_checked(&path, &higher, &options);
        prop_assert!(raised.is_ok(), "raising limit {} by {}: {:?}", which, raise, raised.err());
    }
}

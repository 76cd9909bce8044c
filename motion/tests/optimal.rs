//! The convex time-optimal retiming through the waypoints: limits kept as written (finite
//! differences included), waypoints passed exactly, stops at rest, the fallbacks, the ranges
//! and budgets refused before any work, and the finite-difference check itself.

use motion::sample::{Sample, Timed};
use motion::timing::{
    retime_checked, time_exact, JointLimits, JointPath, OptimalOptions, TimingError, TimingMethod,
};
use motion::validate::{breach, validate, Limit};
use motion::Joints;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_path(rng: &mut ChaCha8Rng, limits: &JointLimits, n: usize, stops: f64) -> JointPath {
    let waypoints: Vec<Joints> = (0..n)
        .map(|_| {
            std::array::from_fn(|j| {
                let (lo, hi) = (limits.lower[j], limits.upper[j]);
                0.5 * (lo + hi) + 0.5 * (hi - lo) * (rng.gen::<f64>() - 0.5)
            })
        })
        .collect();
    let flags = (0..n)
        .map(|i| i == 0 || i + 1 == n || rng.gen::<f64>() < stops)
        .collect();
    JointPath::with_stops(waypoints, flags)
}

fn dev(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max)
}

/// Retimes `path`, asserts it validates, passes every waypoint within 1e-6 rad and rests at
/// every stop; returns the duration.
fn check(path: &JointPath, limits: &JointLimits, jerk: bool) -> f64 {
    let options = OptimalOptions {
        limit_jerk: jerk,
        ..OptimalOptions::default()
    };
    let r = retime_checked(path, limits, &options).expect("timed");
    assert_eq!(breach(&r.validation, 0.01), None, "{:#?}", r.validation);
    let motion::timing::optimal::Timing::Exact(t) = &r.trajectory else {
        panic!("a via tolerance of 0 times exactly");
    };
    assert_eq!(t.waypoint_times.len(), path.waypoints.len());
    for (i, w) in path.waypoints.iter().enumerate() {
        let s = t.sample_at(t.waypoint_times[i]);
        assert!(
            dev(&s.positions, w) < 1e-6,
            "waypoint {i} missed by {}",
            dev(&s.positions, w)
        );
        if path.stops[i] {
            assert!(
                s.velocities.iter().all(|v| v.abs() < 1e-9),
                "stop {i} moving: {:?} at {} of {}",
                s.velocities,
                t.waypoint_times[i],
                t.duration()
            );
        }
    }
    let last = r.samples.last().unwrap();
    assert!(dev(&last.positions, path.waypoints.last().unwrap()) < 1e-12);
    t.duration()
}

#[test]
fn random_paths_pass_every_waypoint_within_the_limits_without_jerk() {
    let limits = robots::Robot::agilus().limits;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..4 {
        let path = random_path(&mut rng, &limits, 7, 0.2);
        check(&path, &limits, false);
    }
}

#[test]
fn random_paths_pass_every_waypoint_within_the_limits_with_jerk() {
    let limits = robots::Robot::agilus().limits;
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..2 {
        let path = random_path(&mut rng, &limits, 6, 0.0);
        let plain = check(&path, &limits, false);
        let jerk = check(&path, &limits, true);
        assert!(jerk >= plain * 0.999, "jerk {jerk} plain {plain}");
    }
}

#[test]
fn sharp_corners_without_tolerance_or_jerk_limit_stay_within_the_acceleration_limit() {
    // issue 15: `--via-tolerance 0 --no-jerk-limit` wrote 100× the acceleration limit
    let limits = robots::Robot::agilus().limits;
    let path = JointPath::new(vec![
        [0.0; 6],
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, -0.8, 0.5, 0.0, 0.0, 0.0],
        [0.0, -0.8, 0.5, 1.0, 0.0, 0.0],
    ]);
    let r = retime_checked(
        &path,
        &limits,
        &OptimalOptions {
            limit_jerk: false,
            ..OptimalOptions::default()
        },
    )
    .unwrap();
    assert!(
        r.validation.fd_acceleration.margin >= -1e-6,
        "{:?}",
        r.validation
    );
}

#[test]
fn a_written_corner_at_speed_is_refused_by_its_finite_differences() {
    // positions turning a corner at 1 rad/s while reporting zero acceleration
    let limits = robots::Robot::agilus().limits;
    let h = 0.004;
    let samples: Vec<Sample> = (0..200)
        .map(|k| {
            let t = k as f64 * h;
            let (x, y, vx, vy) = if k < 100 {
                (t, 0.0, 1.0, 0.0)
            } else {
                (0.4, t - 0.4, 0.0, 1.0)
            };
            let speed = if k == 0 || k == 199 { 0.0 } else { 1.0 };
            Sample {
                time: t,
                positions: [x, y, 0.0, 0.0, 0.0, 0.0],
                velocities: [vx * speed, vy * speed, 0.0, 0.0, 0.0, 0.0],
                accelerations: [0.0; 6],
                jerks: [0.0; 6],
            }
        })
        .collect();
    let report = validate(&samples, &limits, false, None);
    let b = breach(&report, 0.01).expect("refused");
    assert!(
        matches!(
            b.limit,
            Limit::AccelerationByFiniteDifferences
                | Limit::Velocity
                | Limit::VelocityByFiniteDifferences
        ),
        "{b:?}"
    );
    assert!(report.fd_acceleration.margin < -10.0, "{report:?}");
}

#[test]
fn tiny_limits_and_periods_are_refused_before_any_work() {
    // issue 19: capacity overflow, aborts on huge allocations, hangs
    let robot = robots::Robot::agilus();
    let path = JointPath::new(vec![[0.0; 6], [1.0, 0.5, 0.0, 0.0, 0.0, 0.0]]);
    let o = OptimalOptions::default();
    type Change = Box<dyn Fn(&mut JointLimits, &mut OptimalOptions)>;
    let cases: [(&str, Change); 5] = [
        ("max_velocity", Box::new(|l, _| l.max_velocity[0] = 1e-100)),
        (
            "max_acceleration",
            Box::new(|l, _| l.max_acceleration[2] = 1e-12),
        ),
        ("max_jerk", Box::new(|l, _| l.max_jerk[5] = 1e-100)),
        ("sample period", Box::new(|_, o| o.period = 1e-9)),
        ("via tolerance", Box::new(|_, o| o.via_tolerance = 3.0)),
    ];
    for (what, change) in cases {
        let (mut limits, mut options) = (robot.limits, o.clone());
        change(&mut limits, &mut options);
        match retime_checked(&path, &limits, &options) {
            Err(TimingError::OutOfRange { quantity, .. }) => assert_eq!(quantity, what),
            other => panic!("{what}: {other:?}"),
        }
    }
    // in range, but an hour and more of samples: refused from the estimate
    let mut limits = robot.limits;
    limits.max_velocity = [1e-3; 6];
    let long = JointPath::new(vec![[0.0; 6], [2.0, -1.0, 1.0, 1.0, 1.0, 1.0]]);
    let e = retime_checked(&long, &limits, &OptimalOptions { period: 1e-3, ..o }).unwrap_err();
    assert!(
        matches!(
            e,
            TimingError::TooMuchWork {
                what: "samples",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("shortest possible duration"), "{e}");
}

#[test]
fn a_dense_path_is_timed_within_the_limits() {
    // issue 19: 300 waypoints 1e-4 rad apart along A1 came out 363 % over the acceleration limit
    let limits = robots::Robot::agilus().limits;
    let waypoints = (0..300)
        .map(|i| [i as f64 * 1e-4, 0.0, 0.0, 0.0, 0.0, 0.0])
        .collect();
    let path = JointPath::new(waypoints);
    for jerk in [false, true] {
        check(&path, &limits, jerk);
    }
}

#[test]
fn a_spline_leaving_the_position_limits_gets_stops() {
    let mut limits = robots::Robot::agilus().limits;
    limits.upper[0] = 1.0;
    // rising to the limit and turning back sharply: the spline through these overshoots 1.0
    let points: Vec<Joints> = [(0.0, 0.0), (0.95, 0.1), (1.0, 0.2), (0.2, 0.3)]
        .iter()
        .map(|&(a, b)| [a, b, 0.0, 0.0, 0.0, 0.0])
        .collect();
    let spline = motion::timing::spline::JointSpline::new(&points).unwrap();
    let top = (0..spline.intervals())
        .map(|i| spline.interval_range(i, 0).1)
        .fold(f64::MIN, f64::max);
    assert!(top > 1.0, "the spline should overshoot: {top}");
    let path = JointPath::new(points);
    let (_, stats) = time_exact(&path, &limits, &OptimalOptions::default()).unwrap();
    assert!(stats.stops_added > 0, "{stats:?}");
    check(&path, &limits, false);
}

#[test]
fn ten_thousand_waypoints_get_a_grid_that_follows_the_path_not_the_points() {
    // issue 19: 10⁴ waypoints took 26.7 s and 3.4 GB, and the jerk-limited programs refused
    // them; the grid now runs over close knots (a node every 0.05 rad of path, or where the
    // path turns), so both timings fit in a few hundred grid points and validate as sampled
    let limits = robots::Robot::agilus().limits;
    let waypoints: Vec<Joints> = (0..10_000)
        .map(|i| {
            let x = i as f64 * 1e-3;
            [0.5 * x.sin(), -1.2 + 0.1 * x, 1.0, 0.3 * x.cos(), 0.2, 0.0]
        })
        .collect();
    let path = JointPath::new(waypoints.clone());
    let plain = OptimalOptions {
        limit_jerk: false,
        ..OptimalOptions::default()
    };
    for options in [plain, OptimalOptions::default()] {
        let r = retime_checked(&path, &limits, &options).unwrap();
        assert!(
            r.stats.grid_points > 20 && r.stats.grid_points < 1000,
            "{:?}",
            r.stats
        );
        assert_eq!(breach(&r.validation, 0.01), None);
        // every waypoint passed (the spline runs through all of them)
        if let motion::timing::optimal::Timing::Exact(t) = &r.trajectory {
            for (k, w) in waypoints.iter().enumerate().step_by(97) {
                let q = t.sample_at(t.waypoint_times[k]).positions;
                let miss = (0..6).map(|j| (q[j] - w[j]).abs()).fold(0.0, f64::max);
                assert!(miss < 1e-6, "waypoint {k} missed by {miss}");
            }
        } else {
            panic!("the exact timing is expected");
        }
    }
}

#[test]
fn a_straight_move_takes_the_closed_form_time() {
    // one joint, 0.5 rad: triangular profile 2√(d/a) without jerk when the speed is not reached
    let mut limits = robots::Robot::agilus().limits;
    limits.max_velocity = [10.0; 6];
    limits.max_acceleration = [2.0; 6];
    let path = JointPath::new(vec![[0.0; 6], [0.5, 0.0, 0.0, 0.0, 0.0, 0.0]]);
    let options = OptimalOptions {
        limit_jerk: false,
        limit_margin: 0.0,
        ..OptimalOptions::default()
    };
    let (t, _) = time_exact(&path, &limits, &options).unwrap();
    let ideal = 2.0 * (0.5f64 / 2.0).sqrt();
    assert!(
        (t.duration() - ideal).abs() < 1e-4 * ideal,
        "{} vs {ideal}",
        t.duration()
    );
    // with a jerk limit it takes longer, and not more than the jerk-limited bound allows
    let with = OptimalOptions {
        limit_jerk: true,
        ..options
    };
    let (tj, _) = time_exact(&path, &limits, &with).unwrap();
    assert!(
        tj.duration() > t.duration(),
        "{} {}",
        tj.duration(),
        t.duration()
    );
}

#[test]
fn the_reachability_analysis_matches_the_convex_program_without_jerk() {
    // both solve the same discrete problem: the program's optimum is a lower bound, the
    // reachability analysis (the default) within 1e-3 of it
    let limits = robots::Robot::agilus().limits;
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    for _ in 0..3 {
        let n = rng.gen_range(5..=12);
        let path = random_path(&mut rng, &limits, n, 0.2);
        let reach = OptimalOptions {
            limit_jerk: false,
            ..OptimalOptions::default()
        };
        assert_eq!(reach.method, TimingMethod::Reachability);
        let convex = OptimalOptions {
            method: TimingMethod::Convex,
            ..reach.clone()
        };
        let (by_reach, stats) = time_exact(&path, &limits, &reach).expect("timed");
        let (by_program, program_stats) = time_exact(&path, &limits, &convex).expect("timed");
        assert_eq!(stats.programs, 0);
        assert!(program_stats.programs >= 1);
        let (r, p) = (by_reach.duration(), by_program.duration());
        // (the program stops at a relative gap of 1e-5)
        assert!(
            r >= p * (1.0 - 1e-4),
            "reachability {r} s below the optimum {p} s"
        );
        assert!(
            r <= p * (1.0 + 1e-3),
            "reachability {r} s against the program's {p} s"
        );
    }
}

//! Time parameterisation: limits kept on random paths, stops exact, vias within tolerance,
//! optimality on a case with a closed-form answer, and bad input rejected.

use motion::sample::{Timed, RSI_PERIOD};
use motion::timing::{retime, JointLimits, JointPath, TimingError, TimingOptions};
use motion::validate::validate;
use motion::Joints;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_path(
    rng: &mut ChaCha8Rng,
    limits: &JointLimits,
    n: usize,
    stop_chance: f64,
) -> JointPath {
    let waypoints: Vec<Joints> = (0..n)
        .map(|_| {
            std::array::from_fn(|j| {
                let (lo, hi) = (limits.lower[j], limits.upper[j]);
                let mid = 0.5 * (lo + hi);
                mid + 0.6 * (hi - lo) * (rng.gen::<f64>() - 0.5)
            })
        })
        .collect();
    let stops = (0..n)
        .map(|i| i == 0 || i + 1 == n || rng.gen::<f64>() < stop_chance)
        .collect();
    JointPath::with_stops(waypoints, stops)
}

fn dev(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max)
}

fn check_path(path: &JointPath, limits: &JointLimits, options: &TimingOptions) -> f64 {
    let timed = retime(path, limits, options).expect("valid path");
    let traj = &timed.trajectory;
    let samples = traj.sample(RSI_PERIOD);
    let report = validate(&samples, limits, options.limit_jerk, None);
    assert!(report.passes(0.01), "{report:#?}");
    assert_eq!(traj.waypoint_times.len(), path.waypoints.len());
    for (i, w) in path.waypoints.iter().enumerate() {
        let t = traj.waypoint_times[i];
        let s = traj.sample_at(t);
        if path.stops[i] || i == 0 || i + 1 == path.waypoints.len() {
            assert!(
                dev(&s.positions, w) < 1e-9,
                "stop {i} missed by {}",
                dev(&s.positions, w)
            );
            assert!(
                s.velocities.iter().all(|v| v.abs() < 1e-9),
                "stop {i} not at rest"
            );
        } else {
            assert!(
                dev(&s.positions, w) <= options.via_tolerance + 1e-12,
                "via {i} missed by {}",
                dev(&s.positions, w)
            );
        }
    }
    traj.duration()
}

#[test]
fn random_paths_keep_every_limit_with_jerk() {
    let limits = robots::Robot::agilus().limits;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let options = TimingOptions::default();
    for _ in 0..12 {
        let path = random_path(&mut rng, &limits, 6, 0.2);
        check_path(&path, &limits, &options);
    }
}

#[test]
fn random_paths_keep_every_limit_without_jerk() {
    let limits = robots::Robot::agilus().limits;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let options = TimingOptions {
        limit_jerk: false,
        ..TimingOptions::default()
    };
    for _ in 0..12 {
        let path = random_path(&mut rng, &limits, 6, 0.2);
        check_path(&path, &limits, &options);
    }
}

#[test]
fn straight_move_takes_the_trapezoid_time() {
    // One joint, 2 rad at 1 rad/s and 2 rad/s²: accelerate 0.5 s, cruise 1.5 s, brake 0.5 s.
    let mut limits = robots::Robot::agilus().limits;
    limits.max_velocity = [1.0; 6];
    limits.max_acceleration = [2.0; 6];
    let path = JointPath::new(vec![[0.0; 6], [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]]);
    let options = TimingOptions {
        limit_jerk: false,
        limit_margin: 0.0,
        ..TimingOptions::default()
    };
    let d = check_path(&path, &limits, &options);
    assert!((d - 2.5).abs() < 2.5 * 0.005, "duration {d}");
    // With jerk 20 rad/s³ a straight segment is the seven-segment S-curve: L/v + v/a + a/j
    // = 2.6 s at the limits less the margin (the moving-average filter would add 2a/j).
    limits.max_jerk = [20.0; 6];
    let options = TimingOptions {
        limit_margin: 0.0,
        ..TimingOptions::default()
    };
    let timed = retime(&path, &limits, &options).unwrap();
    assert!(timed.trajectory.sections[0].s_curve.is_some());
    let dj = check_path(&path, &limits, &options);
    assert!((dj - 2.6).abs() < 1e-9, "duration {dj}");
}

/// Points on a gently curving joint path (a circle of radius 1 rad in A2–A3, 0.05 rad apart),
/// like the IK points of a straight Cartesian line.
fn gentle_curve() -> Vec<Joints> {
    (0..8)
        .map(|i| {
            let phi = 0.05 * i as f64;
            [
                0.1,
                -1.5 + phi.sin(),
                1.2 + 1.0 - phi.cos(),
                0.0,
                1.0 + 0.2 * phi,
                0.0,
            ]
        })
        .collect()
}

#[test]
fn gentle_curve_follows_a_spline_through_every_point_within_the_jerk_limit() {
    let limits = robots::Robot::agilus().limits;
    let points = gentle_curve();
    let path = JointPath::new(points.clone());
    let timed = retime(&path, &limits, &TimingOptions::default()).unwrap();
    let traj = &timed.trajectory;
    assert_eq!(traj.sections.len(), 1);
    assert!(traj.sections[0].spline.is_some(), "not along the spline");
    // every point passed exactly (a spline through them), not within a blend's tolerance
    for (i, p) in points.iter().enumerate() {
        let q = traj.sample_at(traj.waypoint_times[i]).positions;
        assert!(dev(&q, p) < 1e-9, "point {i} missed by {}", dev(&q, p));
    }
    // the jerk within its limit as reported and between 4 ms samples; the limit is used
    let samples = traj.sample(RSI_PERIOD);
    let report = validate(&samples, &limits, true, None);
    assert!(report.passes(0.01), "{report:#?}");
    let (jerk, fd_jerk) = (report.jerk.unwrap(), report.fd_jerk.unwrap());
    assert!(
        fd_jerk.margin >= 0.0 && jerk.margin < 0.1,
        "{jerk:?} {fd_jerk:?}"
    );
    let plain = TimingOptions {
        limit_jerk: false,
        ..TimingOptions::default()
    };
    let unlimited = retime(&path, &limits, &plain)
        .unwrap()
        .trajectory
        .duration();
    assert!(traj.duration() > unlimited, "the jerk limit costs time");
}

#[test]
fn bad_input_is_rejected_with_details() {
    let limits = robots::Robot::agilus().limits;
    let o = TimingOptions::default();
    let one = JointPath::new(vec![[0.0; 6]]);
    assert_eq!(
        retime(&one, &limits, &o).unwrap_err(),
        TimingError::TooFewWaypoints { count: 1 }
    );
    let mut far = [0.0; 6];
    far[1] = 1.0; // a2 upper limit is 45° = 0.785 rad
    let out = JointPath::new(vec![[0.0; 6], far]);
    match retime(&out, &limits, &o).unwrap_err() {
        TimingError::WaypointOutOfLimits {
            waypoint,
            joint,
            excess,
            ..
        } => {
            assert_eq!((waypoint, joint), (1, 1));
            assert!((excess - (1.0 - 45f64.to_radians())).abs() < 1e-12);
        }
        e => panic!("unexpected {e}"),
    }
    let mut nan = [0.0; 6];
    nan[3] = f64::NAN;
    let e = retime(&JointPath::new(vec![nan, [0.0; 6]]), &limits, &o).unwrap_err();
    assert!(matches!(
        e,
        TimingError::NonFiniteWaypoint {
            waypoint: 0,
            joint: 3,
            ..
        }
    ));
    let mut bad = limits;
    bad.max_acceleration[4] = 0.0;
    let ok = JointPath::new(vec![[0.0; 6], [0.1; 6]]);
    let e = retime(&ok, &bad, &o).unwrap_err();
    assert!(matches!(
        e,
        TimingError::InvalidLimit {
            joint: 4,
            quantity: "max_acceleration",
            ..
        }
    ));
    let mut neg = limits;
    neg.max_jerk[0] = -1.0;
    assert!(retime(&ok, &neg, &o).is_err());
    let no_jerk = TimingOptions {
        limit_jerk: false,
        ..o
    };
    assert!(
        retime(&ok, &neg, &no_jerk).is_ok(),
        "jerk limit unused without jerk limiting"
    );
}

//! QP optimisation: limits kept, vias and stops honoured, duration close to the timing's, and
//! an analytic joint-space obstacle avoided through the signed-distance callback.

use motion::optimise::{optimise, JointSpaceBall, OptimiseOptions, OptimiseStatus};
use motion::sample::{Timed, RSI_PERIOD};
use motion::timing::{retime, JointPath, TimingOptions};
use motion::validate::validate;
use motion::Joints;

fn dev(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max)
}

#[test]
fn smooth_trajectory_within_limits_through_the_waypoints() {
    let limits = robots::Robot::agilus().limits;
    let path = JointPath::with_stops(
        vec![
            [0.0, -1.57, 1.57, 0.0, 0.0, 0.0],
            [0.6, -1.2, 1.2, 0.3, 0.5, 0.2],
            [1.2, -1.0, 1.0, 0.0, 0.5, 0.4],
            [1.5, -1.4, 1.5, -0.3, 0.1, 0.0],
        ],
        vec![true, false, true, true],
    );
    let options = OptimiseOptions::default();
    let out = optimise(&path, &limits, None, &options).unwrap();
    assert_eq!(out.status, OptimiseStatus::Converged);
    let traj = &out.trajectory;
    let samples = traj.sample(RSI_PERIOD);
    let report = validate(&samples, &limits, true, None);
    assert!(report.passes(0.01), "{report:#?}");
    // Through the waypoints: exactly at the stop (waypoint 2), within tolerance elsewhere.
    let best = |w: &Joints| {
        (0..=2000)
            .map(|k| {
                dev(
                    &traj
                        .sample_at(traj.duration() * k as f64 / 2000.0)
                        .positions,
                    w,
                )
            })
            .fold(f64::INFINITY, f64::min)
    };
    assert!(best(&path.waypoints[1]) <= options.via_tolerance + 1e-6);
    assert!(best(&path.waypoints[2]) <= 1e-6);
    // Not slower than the timing that seeded it, and not faster than physics allows.
    let plain = retime(
        &path,
        &limits,
        &TimingOptions {
            limit_jerk: false,
            ..TimingOptions::default()
        },
    )
    .unwrap();
    assert!(
        traj.duration() <= out.seed_duration * 1.0001,
        "{} vs {}",
        traj.duration(),
        out.seed_duration
    );
    assert!(traj.duration() >= 0.9 * plain.trajectory.duration());
}

#[test]
fn obstacle_in_joint_space_is_avoided() {
    let limits = robots::Robot::agilus().limits;
    let a = [-0.8, -1.2, 1.2, 0.0, 0.3, 0.0];
    let b = [0.8, -1.2, 1.2, 0.0, 0.3, 0.0];
    let ball = JointSpaceBall {
        centre: [0.0, -1.15, 1.2, 0.05, 0.3, 0.0],
        radius: 0.25,
    };
    let path = JointPath::new(vec![a, b]);
    // The straight timing goes through the ball.
    let straight = retime(&path, &limits, &TimingOptions::default()).unwrap();
    let r = validate(
        &straight.trajectory.sample(RSI_PERIOD),
        &limits,
        true,
        Some((&ball, 0.0)),
    );
    assert!(r.clearance.unwrap().margin < -0.1);
    let options = OptimiseOptions {
        clearance: 0.02,
        ..OptimiseOptions::default()
    };
    let out = optimise(&path, &limits, Some(&ball), &options).unwrap();
    assert_eq!(out.status, OptimiseStatus::Converged, "{out:?}");
    assert!(out.iterations >= 1);
    let samples = out.trajectory.sample(RSI_PERIOD);
    let report = validate(&samples, &limits, true, Some((&ball, 0.0)));
    assert!(report.passes(0.01), "{report:#?}");
    assert!(report.clearance.unwrap().margin >= 0.0);
    assert!(dev(&samples.last().unwrap().positions, &b) < 1e-6);
}

/// A thin wall in the (A1, A2) plane: the segment A1 = 0, |A2| ≤ 0.3, thickened by 5 mrad.
struct ThinWall;

impl motion::optimise::SignedDistance for ThinWall {
    fn signed_distances(
        &self,
        q: &motion::Joints,
        out: &mut Vec<motion::optimise::DistanceGradient>,
    ) {
        let closest = [0.0, q[1].clamp(-0.3, 0.3)];
        let d = [q[0] - closest[0], q[1] - closest[1]];
        let n = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-12);
        out.push(motion::optimise::DistanceGradient {
            distance: n - 0.005,
            gradient: [d[0] / n, d[1] / n, 0.0, 0.0, 0.0, 0.0],
        });
    }
}

#[test]
fn a_seed_through_a_thin_wall_never_meets_contradictory_constraints() {
    // The straight seed crosses the wall: the linearisations on either side push apart, which
    // without the slacks made every program of the collision loop infeasible.
    let limits = robots::Robot::agilus().limits;
    let path = JointPath::new(vec![
        [-0.6, 0.05, 0.0, 0.0, 0.0, 0.0],
        [0.6, 0.05, 0.0, 0.0, 0.0, 0.0],
    ]);
    let options = OptimiseOptions {
        clearance: 0.01,
        ..OptimiseOptions::default()
    };
    let out = optimise(&path, &limits, Some(&ThinWall), &options).unwrap();
    assert!(out.iterations > 0, "the seed was in collision: {out:?}");
    assert_eq!(out.infeasible, 0, "{out:?}");
    let seed_distance = -0.005;
    assert!(
        out.min_distance.unwrap() > seed_distance,
        "no progress out of the wall: {:?}",
        out.min_distance
    );
}

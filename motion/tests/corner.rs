//! Corners passed without stopping: two sections overlapped into one
//! (`Section::overlapped`, `corner_overlap`) keep every limit, keep the caller's rule, pass the
//! former stop in motion, and stay one section that can be slowed down.

use motion::sample::Timed;
use motion::timing::{corner_overlap, retime, JointLimits, JointPath, TimingOptions, Trajectory};
use motion::Joints;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The trajectory a → b → c stopping at b: two sections.
fn two_sections(a: Joints, b: Joints, c: Joints, limits: &JointLimits) -> Trajectory {
    let path = JointPath::with_stops(vec![a, b, c], vec![true, true, true]);
    let timed = retime(&path, limits, &TimingOptions::default()).unwrap();
    assert_eq!(timed.trajectory.sections.len(), 2);
    timed.trajectory
}

/// The largest ratio to its limit of |velocity|, |acceleration|, |jerk| on a 0.25 ms grid and
/// of the finite-difference jerk between 4 ms samples.
fn worst_ratio(traj: &Trajectory, limits: &JointLimits) -> f64 {
    let mut worst: f64 = 0.0;
    let d = traj.duration();
    let n = (d / 2.5e-4).ceil() as usize;
    for k in 0..=n {
        let s = traj.sample_at(d * k as f64 / n as f64);
        for j in 0..6 {
            worst = worst
                .max(s.velocities[j].abs() / limits.max_velocity[j])
                .max(s.accelerations[j].abs() / limits.max_acceleration[j])
                .max(s.jerks[j].abs() / limits.max_jerk[j]);
        }
    }
    let samples = traj.sample(0.004);
    for w in samples.windows(2) {
        let dt = w[1].time - w[0].time;
        if dt <= 0.0 {
            continue;
        }
        for j in 0..6 {
            let fd = (w[1].accelerations[j] - w[0].accelerations[j]) / dt;
            worst = worst.max(fd.abs() / limits.max_jerk[j]);
        }
    }
    worst
}

#[test]
fn overlapped_corners_keep_every_limit_and_the_rule_and_do_not_stop() {
    let limits = robots::Robot::agilus().limits;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut passed = 0;
    for case in 0..40 {
        // a "line" mostly on joints 1 and 2, then a "transfer" mostly on joints 0 and 5,
        // sharing a little of joint 1 (same or opposite sign)
        let b: Joints = [0.1, -1.4, 1.5, 0.0, 1.2, 0.1];
        let mut a = b;
        a[1] += rng.gen_range(0.05..0.2);
        a[2] -= rng.gen_range(0.05..0.2);
        let mut c = b;
        c[0] += rng.gen_range(0.2..0.8);
        c[5] -= rng.gen_range(0.2..0.8);
        c[1] += rng.gen_range(-0.05..0.05);
        let plain = two_sections(a, b, c, &limits);
        // the rule: joint 0 may leave b only once joint 1 is within 0.02 rad of b
        let mut rule = |q: &Joints| (q[1] - b[1]).abs() <= 0.02 || (q[0] - b[0]).abs() <= 1e-3;
        let (first, next) = (&plain.sections[0], &plain.sections[1]);
        let most = 0.5 * first.duration().min(next.duration());
        let overlap = corner_overlap(first, next, &limits, 0.002, most, &mut rule);
        assert!((0.0..=most).contains(&overlap), "case {case}: {overlap}");
        let mut merged = plain.clone();
        merged.overlap_sections(1, overlap);
        assert_eq!(merged.sections.len(), 1);
        assert!((merged.duration() - (plain.duration() - overlap)).abs() < 1e-9);
        // the sum is within every limit, the ends are the same, the rule holds throughout the
        // overlap (before it and after it the motion is the plain one)
        let worst = worst_ratio(&merged, &limits);
        assert!(worst <= 1.0 + 1e-6, "case {case}: {worst}");
        let d = merged.duration();
        let begin = plain.starts[1] - overlap;
        for k in 0..=2000 {
            let q = merged
                .sample_at(begin + overlap * k as f64 / 2000.0)
                .positions;
            assert!(rule(&q), "case {case}: rule broken at {q:?}");
        }
        let end = merged.sample_at(d);
        let gap = |x: &Joints, y: &Joints| (0..6).map(|j| (x[j] - y[j]).abs()).fold(0.0, f64::max);
        assert!(gap(&end.positions, &c) < 1e-12);
        assert_eq!(end.positions, plain.sample_at(plain.duration()).positions);
        assert!(end.velocities.iter().all(|v| *v == 0.0));
        assert!(gap(&merged.sample_at(0.0).positions, &a) < 1e-12);
        if overlap > 0.0 {
            passed += 1;
            // in motion where the plain trajectory stopped at b
            let at = plain.starts[1] - overlap;
            let s = merged.sample_at(at);
            assert!(s.velocities.iter().any(|v| v.abs() > 1e-2), "case {case}");
            // one section that can be slowed down: the same path, the derivatives scaled
            let mut slow = merged.clone();
            slow.slow_down(&[2.0]);
            assert!((slow.duration() - 2.0 * d).abs() < 1e-9);
            let (x, y) = (merged.sample_at(0.3 * d), slow.sample_at(0.6 * d));
            for j in 0..6 {
                assert!((x.positions[j] - y.positions[j]).abs() < 1e-12);
                assert!((x.velocities[j] / 2.0 - y.velocities[j]).abs() < 1e-9);
                assert!((x.jerks[j] / 8.0 - y.jerks[j]).abs() < 1e-6);
            }
        }
    }
    // most corners of this kind overlap; the others are where the jerks of the end of the
    // first and the start of the second add up on joint 1 beyond its limit at once (26 of 40)
    assert!(passed >= 20, "{passed} of 40");
}

#[test]
fn a_corner_whose_rule_never_holds_is_kept_as_a_stop() {
    let limits = robots::Robot::agilus().limits;
    let b: Joints = [0.1, -1.4, 1.5, 0.0, 1.2, 0.1];
    let a = [0.1, -1.3, 1.4, 0.0, 1.2, 0.1];
    let c = [0.6, -1.4, 1.5, 0.0, 1.2, -0.4];
    let plain = two_sections(a, b, c, &limits);
    let (first, next) = (&plain.sections[0], &plain.sections[1]);
    // nothing but the stop itself, and positions with joint 0 at b's, are accepted
    let mut never = |q: &Joints| q[0] == b[0] && (q[1] - b[1]).abs() < 1e-12;
    assert_eq!(
        corner_overlap(first, next, &limits, 0.002, 1.0, &mut never),
        0.0
    );
    // the same motion back and forth on one joint: the velocities cancel, and the jerks of
    // both ends add up beyond the limit at once
    let back = two_sections(b, c, b, &limits);
    let o = corner_overlap(
        &back.sections[0],
        &back.sections[1],
        &limits,
        0.002,
        1.0,
        &mut |_| true,
    );
    let mut merged = back.clone();
    merged.overlap_sections(1, o);
    assert!(worst_ratio(&merged, &limits) <= 1.0 + 1e-6);
}

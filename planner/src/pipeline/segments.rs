//! The segments a plan is made of (joint motions, lines, dwells), their S-curves and their
//! slow-down for the speed zones.

use kinematics::Joints;
use motion::zone::SpeedZone;
use nalgebra::{Isometry3, Vector3};
use robots::{JointLimits, Robot};

use super::sample::evaluate;

/// The synchronised joint-space S-curve from `q0` to `q1`: one profile of the path parameter
/// in 0 … 1, as fast as the most limiting axis allows (speed, acceleration and jerk).
pub fn joint_s_curve(q0: &Joints, q1: &Joints, limits: &JointLimits) -> SCurve {
    let mut v = f64::INFINITY;
    let mut a = f64::INFINITY;
    let mut j = f64::INFINITY;
    for i in 0..6 {
        let d = (q1[i] - q0[i]).abs();
        if d > 0.0 {
            v = v.min(limits.max_velocity[i] / d);
            a = a.min(limits.max_acceleration[i] / d);
            j = j.min(limits.max_jerk[i] / d);
        }
    }
    if !v.is_finite() {
        return SCurve::new(0.0, 1.0, 1.0, 1.0);
    }
    SCurve::new(1.0, v, a, j)
}

/// Duration \[s\] of the synchronised joint-space trapezoid from `q0` to `q1` (rest to rest) at
/// the velocity and acceleration limits, the jerk unbounded: the classic point-to-point
/// reference.
pub fn joint_trapezoid_duration(q0: &Joints, q1: &Joints, limits: &JointLimits) -> f64 {
    (0..6)
        .map(|i| {
            let d = (q1[i] - q0[i]).abs();
            let (v, a) = (limits.max_velocity[i], limits.max_acceleration[i]);
            if d * a >= v * v {
                d / v + v / a
            } else {
                2.0 * (d / a).sqrt()
            }
        })
        .fold(0.0, f64::max)
}

/// Jerk of the TCP along an approach or retreat line in the stop-everywhere timing when the cell
/// gives no `line_jerk`, per unit
/// of the cell's `line_acceleration` [1/s]: ten, the ratio of the robot's own jerk and
/// acceleration limits.
pub(crate) const LINE_JERK_PER_ACCELERATION: f64 = 10.0;

#[derive(Debug, Clone)]
pub(crate) enum Segment {
    /// A straight joint motion: `profile` of the parameter in 0 … 1, or, when set, `capped`
    /// (its speed capped near a reduced-speed zone; `profile` then is the segment slowed as a
    /// whole, for the KRL speeds).
    Joint {
        q0: Joints,
        q1: Joints,
        profile: SCurve,
        capped: Option<motion::timing::capped::CappedCurve>,
    },
    Line {
        from: Isometry3<f64>,
        direction: Vector3<f64>,
        q0: Joints,
        q1: Joints,
        profile: SCurve,
    },
    Dwell {
        q: Joints,
        duration: f64,
    },
}

impl Segment {
    pub(crate) fn duration(&self) -> f64 {
        match self {
            Segment::Joint {
                capped: Some(c), ..
            } => c.duration,
            Segment::Joint { profile, .. } | Segment::Line { profile, .. } => profile.duration,
            Segment::Dwell { duration, .. } => *duration,
        }
    }

    pub(crate) fn end(&self) -> Joints {
        match self {
            Segment::Joint { q1, .. } | Segment::Line { q1, .. } => *q1,
            Segment::Dwell { q, .. } => *q,
        }
    }
}

/// `seg` as it runs with the zones: a straight joint motion capped near them when that is
/// faster ([`capped_segment`]), its profile (and a line's) slowed as a whole by the factor
/// the zones need ([`zone_factor`], returned too; its KRL speeds and the stop-everywhere
/// timing of a line use it).
pub(crate) fn zoned(robot: &Robot, zones: &[SpeedZone], mut seg: Segment) -> (Segment, f64) {
    let factor = zone_factor(robot, zones, &seg);
    let capped = capped_segment(robot, zones, &seg, factor);
    if let Segment::Joint { profile, .. } | Segment::Line { profile, .. } = &mut seg {
        *profile = profile.stretched(factor);
    }
    if let Segment::Joint { capped: c, .. } = &mut seg {
        *c = capped;
    }
    (seg, factor)
}

/// A capped profile for the straight joint segment `seg` that needs to run `factor` (> 1)
/// times slower as a whole for the zones, when one is faster and keeps the zones
/// (`motion::zone::capped_straight` at the robot's full limits, as [`joint_s_curve`]).
pub(crate) fn capped_segment(
    robot: &Robot,
    zones: &[SpeedZone],
    seg: &Segment,
    factor: f64,
) -> Option<motion::timing::capped::CappedCurve> {
    let Segment::Joint {
        q0, q1, profile, ..
    } = seg
    else {
        return None;
    };
    if factor <= 1.0 {
        return None;
    }
    let dir: Joints = std::array::from_fn(|i| q1[i] - q0[i]);
    let limits = motion::zone::straight_limits(robot, &dir, 1.0);
    let whole = factor * profile.duration;
    let curve = motion::zone::capped_straight(robot, zones, q0, &dir, 1.0, limits, whole)?;
    let candidate = Segment::Joint {
        q0: *q0,
        q1: *q1,
        profile: *profile,
        capped: Some(curve.clone()),
    };
    (zone_factor(robot, zones, &candidate) <= 1.0).then_some(curve)
}

/// How many times slower segment `seg` must run for the TCP to keep the zones' speeds
/// (`motion::zone::slow_down_factor` on its samples; 1 without zones).
pub(crate) fn zone_factor(robot: &Robot, zones: &[SpeedZone], seg: &Segment) -> f64 {
    let q0 = match seg {
        Segment::Joint { q0, .. } => *q0,
        // a line's TCP follows the line at the speed of its profile
        Segment::Line {
            from,
            direction,
            profile,
            ..
        } => {
            return motion::zone::slow_down_factor_tcp(zones, profile.duration, |t| {
                let (s, speed, _, _) = profile.at(t);
                (
                    nalgebra::Point3::from(from.translation.vector + direction * s),
                    speed.abs(),
                )
            })
        }
        Segment::Dwell { .. } => return 1.0,
    };
    let duration = seg.duration();
    let mut near = q0;
    motion::zone::slow_down_factor(robot, zones, duration, |t| {
        let p = evaluate(robot, seg, t, &near);
        near = p.positions;
        (p.positions, p.velocities)
    })
}

pub use motion::timing::SCurve;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_is_the_jerk_free_bound_of_the_s_curve() {
        let limits = Robot::agilus().limits;
        let q0 = [0.0; 6];
        for q1 in [
            [0.01, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.5, -0.7, 0.4, 2.0, 0.3, -1.0],
        ] {
            let t = joint_trapezoid_duration(&q0, &q1, &limits);
            let s = joint_s_curve(&q0, &q1, &limits).duration;
            assert!(t > 0.0 && t < s, "trapezoid {t} s against S-curve {s} s");
            // with a jerk limit so large it no longer matters, the S-curve tends to it
            let mut fast = limits;
            fast.max_jerk = [1e9; 6];
            let s = joint_s_curve(&q0, &q1, &fast).duration;
            assert!((s - t).abs() < 1e-3 * t, "{s} vs {t}");
        }
    }
}

//! Reduced-speed zones: boxes of the cell where the TCP may move no faster than a given speed
//! (an operator's hand-in window, a zone guarded by a light curtain; ISO 10218-1's reduced speed
//! is 0.25 m/s), as a safety controller's Cartesian velocity monitoring enforces them.
//!
//! The timing layer plans at the joint limits; [`slow_down_for_zones`] then slows every
//! stop-to-stop section in which the TCP enters a zone, so that the TCP is already slow when
//! it enters (a monitored zone stops a robot that enters too fast):
//! - a straight section (a direct transfer) runs at full speed up to a few millimetres before
//!   the zone, at a capped speed of its path parameter while the TCP is near or in the zone,
//!   and at full speed again after it ([`crate::timing::capped::CappedCurve`], jerk-limited,
//!   within the same joint limits), when that is faster than slowing all of it;
//! - any other section (a line, a filtered corner) runs slower as a whole: its time is
//!   stretched ([`crate::timing::Section::slow_down`]), the path stays the same, and so every
//!   joint limit the section kept is still kept.
//!
//! Either way the result is checked again by [`slow_down_factor`], and a capped section that
//! does not pass is slowed as a whole instead.
//!
//! ```
//! use motion::zone::SpeedZone;
//! use nalgebra::Point3;
//! let zone = SpeedZone::from_center_size("window", [0.6, 0.0, 0.2], [0.1, 0.2, 0.4], 0.25);
//! assert!(zone.contains(&Point3::new(0.62, 0.05, 0.1)));
//! assert!((zone.distance(&Point3::new(0.7, 0.0, 0.2)) - 0.05).abs() < 1e-12);
//! ```

use nalgebra::{Matrix6xX, Point3, Vector3};
use robots::Robot;

use crate::timing::{Section, Trajectory};
use crate::Joints;

/// An axis-aligned box in the robot's base frame in which the TCP's speed is limited.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedZone {
    /// Its name (errors and summaries use it).
    pub name: String,
    /// The corner with the smallest coordinates \[m\].
    pub min: Point3<f64>,
    /// The corner with the largest coordinates \[m\].
    pub max: Point3<f64>,
    /// The TCP's top speed inside [m/s].
    pub max_speed: f64,
}

impl SpeedZone {
    /// The zone of the box with centre `center` and size `size` (along x, y, z) \[m\].
    pub fn from_center_size(
        name: impl Into<String>,
        center: [f64; 3],
        size: [f64; 3],
        max_speed: f64,
    ) -> Self {
        let half = Vector3::from(size) / 2.0;
        let c = Point3::from(center);
        Self {
            name: name.into(),
            min: c - half,
            max: c + half,
            max_speed,
        }
    }

    /// Distance from `p` to the box \[m\], 0 inside.
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        let mut d2 = 0.0;
        for i in 0..3 {
            let out = (self.min[i] - p[i]).max(p[i] - self.max[i]).max(0.0);
            d2 += out * out;
        }
        d2.sqrt()
    }

    /// Whether `p` lies in the box (its faces included).
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        (0..3).all(|i| self.min[i] <= p[i] && p[i] <= self.max[i])
    }
}

/// The TCP's position \[m\] and linear velocity [m/s] in the base frame at joints `q` moving at
/// `qd`, with `jac` as scratch space for the Jacobian.
pub fn tcp_motion(
    robot: &Robot,
    q: &Joints,
    qd: &Joints,
    jac: &mut Matrix6xX<f64>,
) -> (Point3<f64>, Vector3<f64>) {
    let flange = robot.chain.jacobian_into(q, jac);
    let tcp = flange * robot.tool.tcp;
    let qd = nalgebra::DVector::from_column_slice(qd);
    let twist = &*jac * qd;
    let v = Vector3::new(twist[0], twist[1], twist[2]);
    let w = Vector3::new(twist[3], twist[4], twist[5]);
    let p = Point3::from(tcp.translation.vector);
    let lever = p - Point3::from(flange.translation.vector);
    (p, v + w.cross(&lever))
}

/// Step of the search for the fastest moment in a zone \[s\].
pub const SLOW_DOWN_STEP: f64 = 0.001;

/// Speed kept in reserve below each zone's limit by [`slow_down_factor`] (1 %).
pub const SLOW_DOWN_MARGIN: f64 = 0.01;

/// How many times slower a motion of `duration` \[s\] must run so that the TCP keeps every
/// zone's speed while in it: `state(t)` gives the joints and their velocities at `t`; the motion
/// is sampled every [`SLOW_DOWN_STEP`], a sample counting as in a zone when its TCP lies within
/// `speed · step + 1 mm` of the box (so that a moment in the zone between two samples is not
/// missed). Returns 1 when no sample is too fast, else the largest speed / limit over the
/// samples in zones, plus [`SLOW_DOWN_MARGIN`].
pub fn slow_down_factor(
    robot: &Robot,
    zones: &[SpeedZone],
    duration: f64,
    mut state: impl FnMut(f64) -> (Joints, Joints),
) -> f64 {
    if zones.is_empty() {
        return 1.0;
    }
    let mut jac = Matrix6xX::zeros(robot.chain.dof());
    slow_down_factor_tcp(zones, duration, |t| {
        let (q, qd) = state(t);
        let (p, v) = tcp_motion(robot, &q, &qd, &mut jac);
        (p, v.norm())
    })
}

/// [`slow_down_factor`] for a motion whose TCP position \[m\] and speed [m/s] at `t` are known
/// directly (a Cartesian line).
pub fn slow_down_factor_tcp(
    zones: &[SpeedZone],
    duration: f64,
    mut tcp: impl FnMut(f64) -> (Point3<f64>, f64),
) -> f64 {
    if zones.is_empty() || duration.is_nan() || duration <= 0.0 {
        return 1.0;
    }
    let steps = (duration / SLOW_DOWN_STEP).ceil().max(1.0) as usize;
    let mut worst: f64 = 0.0;
    for k in 0..=steps {
        let t = (k as f64 * SLOW_DOWN_STEP).min(duration);
        let (p, speed) = tcp(t);
        for zone in zones {
            if zone.distance(&p) <= speed * SLOW_DOWN_STEP + 1e-3 {
                worst = worst.max(speed / zone.max_speed);
            }
        }
    }
    if worst > 1.0 / (1.0 + SLOW_DOWN_MARGIN) {
        worst * (1.0 + SLOW_DOWN_MARGIN)
    } else {
        1.0
    }
}

/// How a section was slowed for the zones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Slowed {
    /// Not at all: the TCP keeps every zone's speed as planned.
    No,
    /// Its speed capped near the zones only ([`crate::timing::Section::cap_speed`]).
    Capped,
    /// As a whole, this many times slower.
    Whole(f64),
}

/// How far from a zone the capped interval of a straight section begins and ends, at least
/// \[m\]: more than [`slow_down_factor`]'s allowance at the TCP speeds of these arms, so that the
/// check does not count the fast part before the zone.
const CAP_APPROACH: f64 = 0.005;

/// Samples of a straight section's path searched for where its TCP is near a zone.
const CAP_SAMPLES: usize = 2000;

/// Fraction of each joint limit the capped profile keeps in reserve (the timing layer's
/// default margin).
const CAP_LIMIT_MARGIN: f64 = 0.002;

/// The speed, acceleration and jerk limits of the parameter `s` of the straight joint path
/// `q0 + dir · s`: the most limiting joint's, each joint's limit times `keep` (≤ 1).
pub fn straight_limits(robot: &Robot, dir: &Joints, keep: f64) -> (f64, f64, f64) {
    let l = &robot.limits;
    let (mut v, mut a, mut j) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for (k, d) in dir.iter().enumerate() {
        let d = d.abs();
        if d > 1e-12 {
            v = v.min(keep * l.max_velocity[k] / d);
            a = a.min(keep * l.max_acceleration[k] / d);
            j = j.min(keep * l.max_jerk[k] / d);
        }
    }
    (v, a, j)
}

/// A rest-to-rest profile of the parameter `s` ∈ [0, `length`] of the straight joint path
/// `q0 + dir · s` within the parameter's `limits` (speed, acceleration, jerk; e.g.
/// [`straight_limits`]), at full speed where the TCP is away from the zones and capped where it
/// is within `CAP_APPROACH` (5 mm) of one; `None` when there is no such profile or it is not shorter
/// than `whole` \[s\]. The caller checks the timed result with [`slow_down_factor`].
pub fn capped_straight(
    robot: &Robot,
    zones: &[SpeedZone],
    q0: &Joints,
    dir: &Joints,
    length: f64,
    (v, a, j): (f64, f64, f64),
    whole: f64,
) -> Option<crate::timing::capped::CappedCurve> {
    if zones.is_empty() || length.is_nan() || length <= 0.0 {
        return None;
    }
    // the TCP along the path, per unit speed of the path parameter
    let mut jac = Matrix6xX::zeros(robot.chain.dof());
    let ds = length / CAP_SAMPLES as f64;
    let along: Vec<(f64, Point3<f64>, f64)> = (0..=CAP_SAMPLES)
        .map(|k| {
            let s = k as f64 * ds;
            let q: Joints = std::array::from_fn(|i| q0[i] + dir[i] * s);
            let (p, dp) = tcp_motion(robot, &q, dir, &mut jac);
            (s, p, dp.norm())
        })
        .collect();
    let step = along
        .windows(2)
        .map(|w| (w[1].1 - w[0].1).norm())
        .fold(0.0, f64::max);
    let near = |p: &Point3<f64>| zones.iter().any(|z| z.distance(p) <= CAP_APPROACH + step);
    let first = along.iter().position(|(_, p, _)| near(p))?;
    let last = along.iter().rposition(|(_, p, _)| near(p))?;
    let (from, to) = (along[first].0 - ds, along[last].0 + ds);
    // the slowest zone over the interval, its speed less the check's margin and 1 % more
    let cap = along[first..=last]
        .iter()
        .flat_map(|(_, _, dp)| {
            zones
                .iter()
                .map(move |z| z.max_speed / ((1.0 + 2.0 * SLOW_DOWN_MARGIN) * dp.max(1e-12)))
        })
        .fold(f64::INFINITY, f64::min);
    let curve = crate::timing::capped::CappedCurve::new(length, v, a, j, from, to, cap)?;
    (curve.duration < whole).then_some(curve)
}

/// The straight section `sec` with its speed capped near the zones ([`capped_straight`] with
/// the timing layer's limit margin), if that passes [`slow_down_factor`] and is faster than
/// `whole` (the section slowed as a whole) \[s\].
fn capped_section(
    sec: &Section,
    robot: &Robot,
    zones: &[SpeedZone],
    whole: f64,
) -> Option<Section> {
    if !sec.is_straight() {
        return None;
    }
    let length = sec.path.length();
    let (q0, dir, _) = sec.path.eval(0.0);
    let limits = straight_limits(robot, &dir, 1.0 - CAP_LIMIT_MARGIN);
    let curve = capped_straight(robot, zones, &q0, &dir, length, limits, whole)?;
    let mut out = sec.clone();
    if !out.cap_speed(curve) {
        return None;
    }
    let check = slow_down_factor(robot, zones, out.duration(), |t| {
        let s = out.state(t);
        (s[0], s[1])
    });
    (check <= 1.0).then_some(out)
}

/// Slows down every section of `trajectory` in which the TCP would pass a zone too fast
/// ([`slow_down_factor`] per section): a straight one by capping its speed near the zones when
/// that is faster, any other as a whole. Returns what was done to each section.
pub fn slow_down_for_zones(
    trajectory: &mut Trajectory,
    robot: &Robot,
    zones: &[SpeedZone],
) -> Vec<Slowed> {
    let how: Vec<(Slowed, Option<Section>)> = trajectory
        .sections
        .iter()
        .map(|sec: &Section| {
            let factor = slow_down_factor(robot, zones, sec.duration(), |t| {
                let s = sec.state(t);
                (s[0], s[1])
            });
            if factor <= 1.0 {
                return (Slowed::No, None);
            }
            match capped_section(sec, robot, zones, factor * sec.duration()) {
                Some(capped) => (Slowed::Capped, Some(capped)),
                None => (Slowed::Whole(factor), None),
            }
        })
        .collect();
    if how.iter().any(|(h, _)| *h != Slowed::No) {
        let mut replaced: Vec<Option<Section>> = how.iter().map(|(_, s)| s.clone()).collect();
        trajectory.change_sections(|i, sec| match (&how[i].0, replaced[i].take()) {
            (Slowed::Capped, Some(capped)) => *sec = capped,
            (Slowed::Whole(f), _) => sec.slow_down(*f),
            _ => {}
        });
    }
    how.into_iter().map(|(h, _)| h).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::{retime, JointPath, TimingOptions};

    /// The Agilus with its flange as the tool, moved about A1 at a radius of about 0.5 m.
    fn sweep() -> (Robot, Trajectory) {
        let robot = Robot::agilus();
        let a: Joints = [-0.6, -1.6, 1.6, 0.0, 1.2, 0.0];
        let b: Joints = [0.6, -1.6, 1.6, 0.0, 1.2, 0.0];
        let c: Joints = [0.6, -1.3, 1.6, 0.0, 1.2, 0.0];
        let path = JointPath::with_stops(vec![a, b, c], vec![true, true, true]);
        let timed = retime(&path, &robot.limits, &TimingOptions::default()).unwrap();
        (robot, timed.trajectory)
    }

    #[test]
    fn the_jacobian_speed_is_the_finite_difference_of_the_tcp() {
        let (robot, traj) = sweep();
        let mut jac = Matrix6xX::zeros(6);
        let h = 1e-6;
        for t in [0.1, 0.3, 0.45] {
            let s = traj.sections[0].state(t);
            let (_, v) = tcp_motion(&robot, &s[0], &s[1], &mut jac);
            let p = |t: f64| {
                robot
                    .tcp_pose(&traj.sections[0].state(t)[0])
                    .translation
                    .vector
            };
            let fd = (p(t + h) - p(t - h)) / (2.0 * h);
            assert!((fd - v).norm() < 1e-5 * (1.0 + v.norm()), "{fd} {v}");
        }
    }

    #[test]
    fn only_the_section_through_the_zone_is_slowed_and_keeps_the_limit() {
        let (robot, mut traj) = sweep();
        // The TCP crosses y = 0 in the first section (about A1 = 0) at its fastest.
        let mid = traj.sections[0].state(0.5 * traj.sections[0].duration());
        let p = robot.tcp_pose(&mid[0]).translation.vector;
        let zone = SpeedZone::from_center_size("window", [p.x, 0.0, p.z], [0.2, 0.1, 0.2], 0.25);
        let before: Vec<f64> = traj.sections.iter().map(Section::duration).collect();
        let plain = traj.clone();
        let how = slow_down_for_zones(&mut traj, &robot, std::slice::from_ref(&zone));
        // the straight sweep is capped near the zone only: faster than slowing all of it
        assert_eq!(how[0], Slowed::Capped, "{how:?}");
        assert_eq!(how[1], Slowed::No, "the second section stays outside");
        let whole = slow_down_factor(&robot, std::slice::from_ref(&zone), before[0], |t| {
            let s = plain.sections[0].state(t);
            (s[0], s[1])
        });
        assert!(whole > 2.0);
        assert!(traj.sections[0].duration() < 0.8 * whole * before[0]);
        assert!(traj.sections[0].duration() > before[0]);
        assert_eq!(traj.sections[1].duration(), before[1]);
        assert!((traj.starts[1] - traj.sections[0].duration()).abs() < 1e-12);
        // At 0.1 ms, wherever the TCP is in the zone, it keeps the speed; outside the zone it
        // does not have to, and it does go faster somewhere (the limit is not trivially met).
        use crate::sample::Timed;
        let mut jac = Matrix6xX::zeros(6);
        let (mut inside, mut fastest_inside, mut fastest) = (0, 0.0f64, 0.0f64);
        let end = traj.duration();
        let mut t = 0.0;
        while t <= end {
            let s = traj.sample_at(t);
            let (p, v) = tcp_motion(&robot, &s.positions, &s.velocities, &mut jac);
            fastest = fastest.max(v.norm());
            if zone.contains(&p) {
                inside += 1;
                fastest_inside = fastest_inside.max(v.norm());
            }
            t += 1e-4;
        }
        assert!(inside > 100);
        assert!(fastest_inside <= zone.max_speed, "{fastest_inside}");
        assert!(fastest_inside > 0.9 * zone.max_speed, "{fastest_inside}");
        assert!(fastest > 2.0 * zone.max_speed, "{fastest}");
        // the joint limits hold through the capped section, jerk included
        let l = &robot.limits;
        let sec = &traj.sections[0];
        let n = (sec.duration() / 1e-4) as usize;
        for k in 0..=n {
            let st = sec.state(k as f64 * 1e-4);
            for (j, ((v, a), jerk)) in st[1].iter().zip(&st[2]).zip(&st[3]).enumerate() {
                assert!(v.abs() <= l.max_velocity[j]);
                assert!(a.abs() <= l.max_acceleration[j]);
                assert!(jerk.abs() <= l.max_jerk[j], "jerk {j} {jerk}");
            }
        }
        assert_eq!(
            sec.state(sec.duration())[0],
            plain.sections[0].state(before[0])[0]
        );
    }

    #[test]
    fn a_section_that_starts_in_the_zone_or_a_spline_is_slowed_as_a_whole() {
        let (robot, mut traj) = sweep();
        // a zone around the start of the sweep and all of the second section
        let start = robot
            .tcp_pose(&traj.sections[0].state(0.0)[0])
            .translation
            .vector;
        let zone = SpeedZone::from_center_size(
            "everywhere",
            [start.x, start.y, start.z],
            [3.0, 3.0, 3.0],
            0.25,
        );
        let how = slow_down_for_zones(&mut traj, &robot, std::slice::from_ref(&zone));
        assert!(matches!(how[0], Slowed::Whole(f) if f > 1.0), "{how:?}");
        assert!(matches!(how[1], Slowed::Whole(f) if f > 1.0), "{how:?}");
    }

    #[test]
    fn a_slowed_section_keeps_its_path_and_its_waypoint_times_move() {
        let (_, mut traj) = sweep();
        let plain = traj.clone();
        traj.slow_down(&[3.0, 1.0]);
        use crate::sample::Timed;
        assert!(
            (traj.duration() - (3.0 * plain.sections[0].duration() + plain.sections[1].duration()))
                .abs()
                < 1e-9
        );
        for i in 0..=20 {
            let t = plain.sections[0].duration() * i as f64 / 20.0;
            let (a, b) = (plain.sections[0].state(t), traj.sections[0].state(3.0 * t));
            for j in 0..6 {
                assert!((a[0][j] - b[0][j]).abs() < 1e-12);
                assert!((a[1][j] / 3.0 - b[1][j]).abs() < 1e-12);
                assert!((a[2][j] / 9.0 - b[2][j]).abs() < 1e-12);
                assert!((a[3][j] / 27.0 - b[3][j]).abs() < 1e-9);
            }
        }
        assert_eq!(traj.waypoint_times[0], 0.0);
        assert!((traj.waypoint_times[1] - 3.0 * plain.waypoint_times[1]).abs() < 1e-9);
        let shift = traj.waypoint_times[2] - plain.waypoint_times[2];
        assert!((shift - 2.0 * plain.sections[0].duration()).abs() < 1e-9);
    }
}

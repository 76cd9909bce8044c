//! Reduced-speed zones: boxes of the cell where the TCP may move no faster than a given speed
//! (an operator's hand-in window, a zone guarded by a light curtain; ISO 10218-1's reduced speed
//! is 0.25 m/s), as a safety controller's Cartesian velocity monitoring enforces them.
//!
//! The timing layer plans at the joint limits; [`slow_down_for_zones`] then runs every
//! stop-to-stop section in which the TCP enters a zone slower, as a whole, so that the TCP is
//! already slow when it enters (a monitored zone stops a robot that enters too fast). Slowing a
//! section stretches its time ([`crate::timing::Section::slow_down`]): the path stays the same,
//! and so every joint limit the section kept is still kept.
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
    /// The corner with the smallest coordinates [m].
    pub min: Point3<f64>,
    /// The corner with the largest coordinates [m].
    pub max: Point3<f64>,
    /// The TCP's top speed inside [m/s].
    pub max_speed: f64,
}

impl SpeedZone {
    /// The zone of the box with centre `center` and size `size` (along x, y, z) [m].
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

    /// Distance from `p` to the box [m], 0 inside.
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

/// The TCP's position [m] and linear velocity [m/s] in the base frame at joints `q` moving at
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

/// Step of the search for the fastest moment in a zone [s].
pub const SLOW_DOWN_STEP: f64 = 0.001;

/// Speed kept in reserve below each zone's limit by [`slow_down_factor`] (1 %).
pub const SLOW_DOWN_MARGIN: f64 = 0.01;

/// How many times slower a motion of `duration` [s] must run so that the TCP keeps every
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

/// [`slow_down_factor`] for a motion whose TCP position [m] and speed [m/s] at `t` are known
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

/// Slows down every section of `trajectory` in which the TCP would pass a zone too fast
/// ([`slow_down_factor`] per section), and returns each section's factor (1 = unchanged).
pub fn slow_down_for_zones(
    trajectory: &mut Trajectory,
    robot: &Robot,
    zones: &[SpeedZone],
) -> Vec<f64> {
    let factors: Vec<f64> = trajectory
        .sections
        .iter()
        .map(|sec: &Section| {
            slow_down_factor(robot, zones, sec.duration(), |t| {
                let s = sec.state(t);
                (s[0], s[1])
            })
        })
        .collect();
    if factors.iter().any(|&f| f > 1.0) {
        trajectory.slow_down(&factors);
    }
    factors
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
        let factors = slow_down_for_zones(&mut traj, &robot, std::slice::from_ref(&zone));
        assert!(factors[0] > 2.0, "{factors:?}");
        assert_eq!(factors[1], 1.0, "the second section stays outside");
        assert!((traj.sections[0].duration() - factors[0] * before[0]).abs() < 1e-9);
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

//! The lines stage: the vertical straight lines of approach and retreat, walked by IK, and
//! their waypoints.

use kinematics::Joints;
use motion::cartesian::{walk, LineWalk, WalkError};
use nalgebra::Isometry3;
use robots::Robot;

/// Largest step of any joint between two IK points of a straight line \[rad\]; more is a change
/// of configuration.
pub(crate) const MAX_LINE_JUMP: f64 = 0.1;

/// How far \[rad\] (per joint) the joint-space chord between two waypoints of a line may pass
/// from the IK points of the line between them (about 0.1 mm at the TCP).
pub(crate) const LINE_CHORD_TOLERANCE: f64 = 2e-4;

/// The waypoints of a straight line from its IK points at equal steps (`walked`, the start
/// first): the fewest, greedily, such that every chord between consecutive waypoints passes
/// each IK point it spans within [`LINE_CHORD_TOLERANCE`] at the same fraction of the way.
/// Returns the waypoints after the start; the last is the end of the line. A line that one
/// chord follows is one straight segment, which the timing layer gives a jerk-limited
/// S-curve.
pub(crate) fn line_waypoints(walked: &[Joints]) -> Vec<Joints> {
    let mut out = Vec::new();
    let Some(&end) = walked.last() else {
        return out;
    };
    let mut from = 0;
    let spans = |a: usize, b: usize| {
        (a + 1..b).all(|m| {
            let f = (m - a) as f64 / (b - a) as f64;
            (0..6).all(|j| {
                let chord = walked[a][j] + f * (walked[b][j] - walked[a][j]);
                (walked[m][j] - chord).abs() <= LINE_CHORD_TOLERANCE
            })
        })
    };
    for k in 2..walked.len() {
        if !spans(from, k) {
            from = k - 1;
            out.push(walked[from]);
        }
    }
    if walked.len() > 1 {
        out.push(end);
    }
    out
}

/// How every line of a plan is walked: 2 mm steps of the TCP, at most [`MAX_LINE_JUMP`] per
/// joint and step.
pub(crate) const LINE_WALK: LineWalk = LineWalk {
    step: 0.002,
    max_joint_step: MAX_LINE_JUMP,
};

/// The one line walk of `tamp plan` and motion in the loop: the straight line from `from`
/// (the robot at `start`) to `to` walked by IK ([`motion::cartesian::walk`] with
/// [`LINE_WALK`]), and its waypoints after the start ([`line_waypoints`]); the last is the end
/// of the line.
///
/// # Errors
/// Where the walk stops: a pose without IK, or a change of configuration
/// ([`WalkError::first_jump`] with [`MAX_LINE_JUMP`] names the joint).
pub(crate) fn walk_line(
    robot: &Robot,
    from: &Isometry3<f64>,
    to: &Isometry3<f64>,
    start: Joints,
) -> Result<Vec<Joints>, WalkError> {
    walk(robot, from, to, start, &LINE_WALK).map(|line| line_waypoints(&line.joints))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_joint_line_is_one_waypoint_and_a_bent_one_more() {
        let straight: Vec<Joints> = (0..5).map(|k| [0.01 * k as f64; 6]).collect();
        assert_eq!(line_waypoints(&straight), vec![straight[4]]);
        let mut bent = straight.clone();
        bent[2][0] += 1e-3;
        let kept = line_waypoints(&bent);
        assert_eq!(kept.last(), Some(&bent[4]));
        assert!(kept.len() > 1, "{kept:?}");
        assert!(line_waypoints(&straight[..1]).is_empty());
    }

    #[test]
    fn the_walk_of_a_vertical_line_ends_at_its_end() {
        let robot = Robot::agilus();
        let start = crate::pipeline::HOME;
        let top = robot.tcp_pose(&[0.0, -1.2, 1.6, 0.0, 1.2, 0.0]);
        let q0 = robot.inverse_near(&top, &start).solutions[0].joints;
        let mut bottom = top;
        bottom.translation.vector.z -= 0.04;
        let line = walk_line(&robot, &top, &bottom, q0).unwrap();
        let end = robot.tcp_pose(line.last().unwrap());
        assert!((end.translation.vector - bottom.translation.vector).norm() < 1e-9);
        assert!(line.len() < 20, "{} waypoints for 20 steps", line.len());
    }
}

//! A vertical line the controller's `LIN` cannot run (it changes the configuration: A5
//! through 0, A3 through the stretched arm, the wrist over A1's axis) written as a chain of
//! short `PTP` motions to E6AXIS points on the line, each joint-linear segment proven by
//! forward kinematics to keep the TCP within [`MAX_DEVIATION`] of the vertical.
//!
//! The proof of a segment: the TCP moves at most `Σ |Δq_j| · R_j` along a joint-linear motion,
//! `R_j` the length of the chain from axis `j` to the TCP (a bound on the TCP's distance from
//! that axis). The segment is sampled so that the TCP moves at most [`SAMPLE_BOUND`] between
//! samples; its largest distance from the vertical is at most the samples' largest plus that.

use nalgebra::{Isometry3, Vector3};
use robots::Robot;

use crate::export::Joints;

/// Largest horizontal distance of a segment's TCP from its vertical that the exporter writes
/// \[m\]: 0.1 mm less what the rounding of the written axis values (1e-4°) may add.
pub const MAX_DEVIATION: f64 = 0.09e-3;

/// Most the TCP moves between two samples of a segment \[m\].
pub const SAMPLE_BOUND: f64 = 2e-6;

/// Most segments of one line.
const MAX_SEGMENTS: usize = 256;

/// Most halvings of a segment.
const MAX_DEPTH: usize = 12;

/// A bound on the largest horizontal distance of the TCP from the vertical through `xy` along
/// the joint-linear motion from `a` to `b` (see the module docs), `tcp_of` the TCP's position.
pub fn deviation(
    tcp_of: &dyn Fn(&Joints) -> Vector3<f64>,
    reach: &Joints,
    a: &Joints,
    b: &Joints,
    xy: [f64; 2],
) -> f64 {
    let moved: f64 = (0..6).map(|j| (b[j] - a[j]).abs() * reach[j]).sum();
    let n = ((moved / SAMPLE_BOUND).ceil() as usize).max(1);
    let mut worst: f64 = 0.0;
    for k in 0..=n {
        let f = k as f64 / n as f64;
        let q: Joints = std::array::from_fn(|j| a[j] + f * (b[j] - a[j]));
        let p = tcp_of(&q);
        worst = worst.max((p.x - xy[0]).hypot(p.y - xy[1]));
    }
    worst + moved / n as f64
}

/// The end configurations of the segments of the vertical line from `a` to `b` (the plan's
/// configurations at its ends, `b` last), each segment within [`MAX_DEVIATION`] of the
/// vertical through `b`'s TCP; the points between are IK solutions on the line nearest the
/// joint-space middle of their segment.
///
/// # Errors
/// Why no such chain was found (a point of the line out of reach, a jump of the
/// configuration, too many segments).
pub fn split_line(robot: &Robot, a: &Joints, b: &Joints) -> Result<Vec<Joints>, String> {
    let reach = robot.axis_reach(&robot.tool.tcp);
    let end = robot.tcp_pose(b);
    let xy = [end.translation.x, end.translation.y];
    let mut out = Vec::new();
    halve(robot, &reach, a, b, xy, &end, 0, &mut out)?;
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn halve(
    robot: &Robot,
    reach: &Joints,
    a: &Joints,
    b: &Joints,
    xy: [f64; 2],
    end: &Isometry3<f64>,
    depth: usize,
    out: &mut Vec<Joints>,
) -> Result<(), String> {
    let tcp_of = |q: &Joints| robot.tcp_pose(q).translation.vector;
    if deviation(&tcp_of, reach, a, b, xy) <= MAX_DEVIATION {
        if out.len() == MAX_SEGMENTS {
            return Err(format!(
                "more than {MAX_SEGMENTS} PTP segments to keep the line within 0.1 mm"
            ));
        }
        out.push(*b);
        return Ok(());
    }
    if depth == MAX_DEPTH {
        return Err(format!(
            "a segment of the line halved {MAX_DEPTH} times still leaves it"
        ));
    }
    let (za, zb) = (
        robot.tcp_pose(a).translation.z,
        robot.tcp_pose(b).translation.z,
    );
    let middle = Isometry3::from_parts(
        Vector3::new(xy[0], xy[1], 0.5 * (za + zb)).into(),
        end.rotation,
    );
    let guess: Joints = std::array::from_fn(|j| 0.5 * (a[j] + b[j]));
    let m = robot
        .inverse_near(&middle, &guess)
        .solutions
        .first()
        .map(|s| s.joints)
        .ok_or("a point of the line is out of reach")?;
    let span = (0..6).map(|j| (b[j] - a[j]).abs()).fold(0.0, f64::max);
    if (0..6).any(|j| (m[j] - guess[j]).abs() > span) {
        return Err("the configuration jumps along the line".into());
    }
    halve(robot, reach, a, &m, xy, end, depth + 1, out)?;
    halve(robot, reach, &m, b, xy, end, depth + 1, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reach_bounds_the_tcp_distance_from_each_axis() {
        let r = Robot::agilus();
        let reach = r.axis_reach(&r.tool.tcp);
        let mut f = Vec::new();
        for q in [[0.0; 6], [0.3, -1.2, 1.9, 0.5, 0.7, -2.0]] {
            r.frames(&q, &mut f);
            let tcp = r.tcp_pose(&q).translation.vector;
            for j in 0..6 {
                let frame = f[j + 1];
                let axis = frame.rotation * r.chain.joints()[j].axis;
                let d = tcp - frame.translation.vector;
                let dist = (d - axis * d.dot(&axis)).norm();
                assert!(
                    dist <= reach[j] + 1e-12,
                    "A{}: {dist} > {}",
                    j + 1,
                    reach[j]
                );
            }
        }
        // not far above: the arm is about 0.9 m long
        assert!(reach[0] < 1.3, "{reach:?}");
    }

    #[test]
    fn a_joint_linear_segment_leaves_the_line_and_halving_brings_it_back() {
        let r = Robot::agilus();
        let near = [0.4, -0.6, 1.6, 0.0, 0.6, 0.0];
        let at = r.tcp_pose(&near);
        let ik = |dz: f64| {
            let mut p = at;
            p.translation.z += dz;
            r.inverse_near(&p, &near).solutions[0].joints
        };
        let (a, b) = (ik(-0.1), ik(0.1));
        let reach = r.axis_reach(&r.tool.tcp);
        let tcp_of = |q: &Joints| r.tcp_pose(q).translation.vector;
        let end = r.tcp_pose(&b).translation;
        let whole = deviation(&tcp_of, &reach, &a, &b, [end.x, end.y]);
        assert!(whole > MAX_DEVIATION, "{whole}");
        let chain = split_line(&r, &a, &b).unwrap();
        assert!(chain.len() > 1 && chain.last() == Some(&b));
        let mut from = a;
        for q in &chain {
            assert!(deviation(&tcp_of, &reach, &from, q, [end.x, end.y]) <= MAX_DEVIATION);
            from = *q;
        }
    }
}

//! The Cartesian straight line (approach onto a bar, retreat off it), walked by IK: the TCP
//! moves from one pose to another at constant orientation in equal steps of at most
//! [`LineWalk::step`], each solved by IK nearest the joints of the step before. A step in which
//! any joint moves more than [`LineWalk::max_joint_step`] is a change of configuration (a
//! singularity on the way), and the walk stops there. `tamp plan`, motion in the loop and
//! `tamp reach` all walk their lines with [`walk`].
//!
//! ```
//! use motion::cartesian::{walk, LineWalk};
//! let robot = robots::Robot::agilus();
//! let start = [0.0, -1.2, 1.6, 0.0, 1.2, 0.0];
//! let top = robot.tcp_pose(&start);
//! let mut bottom = top;
//! bottom.translation.vector.z -= 0.05;
//! let line = walk(&robot, &top, &bottom, start, &LineWalk::default()).unwrap();
//! assert_eq!(line.joints.len(), 26); // the start and 25 steps of 2 mm
//! assert!(line.largest_joint_step < 0.1);
//! ```

use nalgebra::{Isometry3, Translation3};
use robots::Robot;

use crate::Joints;

/// How a line is walked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineWalk {
    /// Largest step of the TCP between two IK points \[m\] (default 2 mm).
    pub step: f64,
    /// Largest step of any joint between two IK points \[rad\]; more is a change of
    /// configuration (default 0.1).
    pub max_joint_step: f64,
}

impl Default for LineWalk {
    fn default() -> Self {
        Self {
            step: 0.002,
            max_joint_step: 0.1,
        }
    }
}

/// A walked line: the joints at every step, the start first.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkedLine {
    /// The joints of the start and of every step; the last are the end of the line.
    pub joints: Vec<Joints>,
    /// The largest step of any joint between two consecutive points \[rad\].
    pub largest_joint_step: f64,
}

/// Where and why a walk stopped.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum WalkError {
    /// A pose of the line has no IK solution within the limits.
    #[error("the pose at z = {z:.4} m is out of reach")]
    Unreachable {
        /// The step (1 = the first after the start).
        step: usize,
        /// Height of the TCP there \[m\].
        z: f64,
        /// Why, from the IK (none when it gives no reason).
        why: Option<kinematics::Unreachable>,
        /// The largest joint step before it \[rad\].
        largest_joint_step: f64,
    },
    /// A step moves a joint more than [`LineWalk::max_joint_step`].
    #[error("the step at z = {z:.4} m changes configuration")]
    Jump {
        /// The step (1 = the first after the start).
        step: usize,
        /// Height of the TCP there \[m\].
        z: f64,
        /// How far each joint moves in that step \[rad\].
        jumps: Joints,
        /// The largest joint step up to and including it \[rad\].
        largest_joint_step: f64,
    },
}

impl WalkError {
    /// The first joint (0-based) whose step breaks `max_joint_step`, and its step \[rad\].
    pub fn first_jump(&self, max_joint_step: f64) -> Option<(usize, f64)> {
        match self {
            WalkError::Jump { jumps, .. } => (0..6)
                .find(|&j| jumps[j] > max_joint_step)
                .map(|j| (j, jumps[j])),
            WalkError::Unreachable { .. } => None,
        }
    }

    /// The joint (0-based) with the largest step of the failing step, and that step \[rad\].
    pub fn largest_jump(&self) -> Option<(usize, f64)> {
        match self {
            WalkError::Jump { jumps, .. } => Some(
                (0..6)
                    .map(|i| (i, jumps[i]))
                    .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a }),
            ),
            WalkError::Unreachable { .. } => None,
        }
    }
}

/// Walks the straight line from `from` (the robot at `start`) to `to` at `from`'s orientation
/// (see the module).
///
/// # Errors
/// [`WalkError`]: the first step without an IK solution, or the first that changes
/// configuration.
pub fn walk(
    robot: &Robot,
    from: &Isometry3<f64>,
    to: &Isometry3<f64>,
    start: Joints,
    options: &LineWalk,
) -> Result<WalkedLine, WalkError> {
    let delta = to.translation.vector - from.translation.vector;
    let steps = ((delta.norm() / options.step).ceil() as usize).max(1);
    let mut q = start;
    let mut joints = Vec::with_capacity(steps + 1);
    joints.push(q);
    let mut largest = 0.0f64;
    for k in 1..=steps {
        let p = Isometry3::from_parts(
            Translation3::from(from.translation.vector + delta * (k as f64 / steps as f64)),
            from.rotation,
        );
        let z = p.translation.vector.z;
        let sols = robot.inverse_near(&p, &q);
        let Some(next) = sols.solutions.first().map(|s| s.joints) else {
            return Err(WalkError::Unreachable {
                step: k,
                z,
                why: sols.unreachable,
                largest_joint_step: largest,
            });
        };
        let jumps: Joints = std::array::from_fn(|j| (next[j] - q[j]).abs());
        largest = jumps.iter().fold(largest, |m, &s| m.max(s));
        if jumps.iter().any(|&s| s > options.max_joint_step) {
            return Err(WalkError::Jump {
                step: k,
                z,
                jumps,
                largest_joint_step: largest,
            });
        }
        q = next;
        joints.push(q);
    }
    Ok(WalkedLine {
        joints,
        largest_joint_step: largest,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const START: Joints = [0.0, -1.2, 1.6, 0.0, 1.2, 0.0];

    fn down(by: f64) -> (Robot, Isometry3<f64>, Isometry3<f64>) {
        let robot = Robot::agilus();
        let top = robot.tcp_pose(&START);
        let mut bottom = top;
        bottom.translation.vector.z -= by;
        (robot, top, bottom)
    }

    #[test]
    fn the_walk_keeps_to_the_line_in_equal_steps() {
        let (robot, top, bottom) = down(0.1);
        let line = walk(&robot, &top, &bottom, START, &LineWalk::default()).unwrap();
        assert_eq!(line.joints.len(), 51);
        assert_eq!(line.joints[0], START);
        for (k, q) in line.joints.iter().enumerate() {
            let p = robot.tcp_pose(q);
            let want = top.translation.vector.z - 0.002 * k as f64;
            assert!((p.translation.vector.z - want).abs() < 1e-9, "step {k}");
            assert!((p.translation.vector.xy() - top.translation.vector.xy()).norm() < 1e-9);
        }
        assert!(line.largest_joint_step > 0.0 && line.largest_joint_step < 0.1);
    }

    #[test]
    fn a_line_out_of_reach_stops_at_the_first_pose_without_ik() {
        let (robot, top, _) = down(0.0);
        let mut far = top;
        far.translation.vector.x += 1.5;
        match walk(&robot, &top, &far, START, &LineWalk::default()) {
            Err(WalkError::Unreachable { step, why, .. }) => {
                assert!(step > 1 && step < 750, "{step}");
                assert!(why.is_some());
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_tight_joint_step_is_a_change_of_configuration() {
        let (robot, top, bottom) = down(0.1);
        let tight = LineWalk {
            step: 0.002,
            max_joint_step: 1e-4,
        };
        let e = walk(&robot, &top, &bottom, START, &tight).unwrap_err();
        let (joint, jump) = e.first_jump(1e-4).unwrap();
        assert!(jump > 1e-4 && joint < 6);
        let (_, largest) = e.largest_jump().unwrap();
        assert!(largest >= jump);
        assert!(matches!(e, WalkError::Jump { step: 1, .. }));
    }
}

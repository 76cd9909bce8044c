//! Cartesian straight-line moves (approach onto a bar, retreat off it): the TCP follows a
//! line at constant orientation, with IK continuity and collision checks.
//!
//! Waypoints are placed every `max_step` along the line, each solved by IK choosing the
//! branch closest to the previous joints. Between two waypoints the joints are interpolated
//! linearly; the TCP of that interpolation is evaluated at the quarter points and the segment
//! is halved (a new IK waypoint in the middle) until it stays within `position_tolerance` of
//! the line and `orientation_tolerance` of the start orientation. A segment that still
//! deviates after `max_subdivisions` halvings is a change of IK branch or a singularity, and
//! the move fails there. Each segment is then checked for collisions like
//! [`CollisionWorld::check_motion`].

use nalgebra::{Isometry3, Point3, Vector3};
use thiserror::Error;

use crate::world::{CollisionWorld, Contact, Joints, WorldError};

/// The kinematics a Cartesian move needs.
pub trait TcpKinematics {
    /// The TCP pose at `q` in the robot base frame.
    fn tcp_pose(&self, q: &Joints) -> Isometry3<f64>;
    /// Every IK solution (within the joint limits) for a TCP pose.
    fn inverse(&self, tcp: &Isometry3<f64>) -> Vec<Joints>;
}

/// Options of [`straight_line`].
#[derive(Clone, Debug, PartialEq)]
pub struct LineOptions {
    /// Largest distance of the TCP from the line \[m\] (default 1e-4).
    pub position_tolerance: f64,
    /// Largest rotation of the TCP away from the start orientation \[rad\] (default 1e-3).
    pub orientation_tolerance: f64,
    /// Spacing of the first IK waypoints along the line \[m\] (default 0.01).
    pub max_step: f64,
    /// Halvings of a segment allowed before giving up (default 8).
    pub max_subdivisions: usize,
    /// Largest joint change between consecutive waypoints per metre of line [rad/m]
    /// (default 40: 0.4 rad for 1 cm); more is a change of configuration.
    pub max_joint_rate: f64,
    /// Motion-check resolution \[m\] (default 0.002).
    pub resolution: f64,
}

impl Default for LineOptions {
    fn default() -> Self {
        LineOptions {
            position_tolerance: 1e-4,
            orientation_tolerance: 1e-3,
            max_step: 0.01,
            max_subdivisions: 8,
            max_joint_rate: 40.0,
            resolution: 0.002,
        }
    }
}

/// A solved straight-line move.
#[derive(Clone, Debug, PartialEq)]
pub struct LinePath {
    /// Joint waypoints, the first being the start configuration.
    pub waypoints: Vec<Joints>,
    /// Fraction of the line of each waypoint (0 = start, 1 = end).
    pub fractions: Vec<f64>,
    /// Largest TCP distance from the line seen at the checked points \[m\].
    pub max_deviation: f64,
    /// States checked for collision.
    pub collision_checks: usize,
}

/// Why a straight-line move failed: where along the line and why.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LineError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] WorldError),
    /// No IK solution at this point of the line.
    #[error("no IK solution at {fraction:.3} of the line (TCP at {position:?})")]
    Unreachable {
        /// Fraction of the line.
        fraction: f64,
        /// TCP position there \[m\].
        position: Point3<f64>,
    },
    /// The closest IK branch jumps: a change of configuration or a singularity.
    #[error("configuration change at {fraction:.3} of the line (TCP at {position:?}): joint {joint} jumps by {jump} rad")]
    ConfigurationChange {
        /// Fraction of the line.
        fraction: f64,
        /// TCP position there \[m\].
        position: Point3<f64>,
        /// Joint with the largest jump (0-based).
        joint: usize,
        /// The jump \[rad\].
        jump: f64,
    },
    /// The TCP leaves the line between waypoints even after subdivision.
    #[error("TCP leaves the line by {deviation} m at {fraction:.3} of the line")]
    Deviation {
        /// Fraction of the line.
        fraction: f64,
        /// Distance from the line \[m\] or orientation error \[rad\], whichever exceeded.
        deviation: f64,
    },
    /// A collision along the line.
    #[error("collision at {fraction:.3} of the line (TCP at {position:?}) between `{}` and `{}`", contact.a, contact.b)]
    Collision {
        /// Fraction of the line.
        fraction: f64,
        /// TCP position there \[m\].
        position: Point3<f64>,
        /// The bodies.
        contact: Contact,
    },
}

struct Line {
    from: Point3<f64>,
    to: Point3<f64>,
    rotation: nalgebra::UnitQuaternion<f64>,
}

impl Line {
    fn at(&self, s: f64) -> Isometry3<f64> {
        let p = self.from + (self.to - self.from) * s;
        Isometry3::from_parts(p.coords.into(), self.rotation)
    }

    /// (distance from the segment \[m\], orientation error \[rad\]).
    fn deviation(&self, pose: &Isometry3<f64>) -> (f64, f64) {
        let p = Point3::from(pose.translation.vector);
        let d = self.to - self.from;
        let l2 = d.norm_squared();
        let s = if l2 > 0.0 {
            ((p - self.from).dot(&d) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let dist = (p - (self.from + d * s)).norm();
        (dist, pose.rotation.angle_to(&self.rotation))
    }
}

fn lerp(a: &Joints, b: &Joints, t: f64) -> Joints {
    std::array::from_fn(|j| a[j] + t * (b[j] - a[j]))
}

fn closest(solutions: Vec<Joints>, q: &Joints) -> Option<(Joints, usize, f64)> {
    solutions
        .into_iter()
        .map(|s| {
            let (joint, jump) = (0..6)
                .map(|j| (j, (s[j] - q[j]).abs()))
                .fold((0, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
            let total: f64 = (0..6).map(|j| (s[j] - q[j]).powi(2)).sum();
            (s, joint, jump, total)
        })
        .min_by(|a, b| a.3.total_cmp(&b.3))
        .map(|(s, joint, jump, _)| (s, joint, jump))
}

/// Moves the TCP on a straight line from its pose at `start` by `displacement` (base frame,
/// \[m\]), keeping the start orientation.
///
/// # Errors
/// A [`LineError`] saying where along the line the move fails and why.
pub fn straight_line(
    world: &CollisionWorld,
    kin: &dyn TcpKinematics,
    start: &Joints,
    displacement: &Vector3<f64>,
    options: &LineOptions,
) -> Result<LinePath, LineError> {
    world.check_limits(start)?;
    if !displacement.iter().all(|v| v.is_finite()) {
        return Err(WorldError::InvalidOption {
            option: "displacement",
            value: displacement.norm(),
            expected: "a finite vector [m]",
        }
        .into());
    }
    for (option, value) in [
        ("position_tolerance", options.position_tolerance),
        ("orientation_tolerance", options.orientation_tolerance),
        ("max_step", options.max_step),
        ("resolution", options.resolution),
        ("max_joint_rate", options.max_joint_rate),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(WorldError::InvalidOption {
                option,
                value,
                expected: "finite and > 0",
            }
            .into());
        }
    }
    let pose0 = kin.tcp_pose(start);
    let from = Point3::from(pose0.translation.vector);
    let line = Line {
        from,
        to: from + displacement,
        rotation: pose0.rotation,
    };
    let length = displacement.norm();
    let n = ((length / options.max_step).ceil() as usize).max(1);
    let mut waypoints = vec![*start];
    let mut fractions = vec![0.0];
    let mut max_deviation = 0.0f64;
    let solve = |s: f64, prev: &Joints| -> Result<Joints, LineError> {
        let pose = line.at(s);
        let position = Point3::from(pose.translation.vector);
        let (q, joint, jump) = closest(kin.inverse(&pose), prev).ok_or(LineError::Unreachable {
            fraction: s,
            position,
        })?;
        Ok(if jump > options.max_joint_rate * length.max(1e-3) * 1.0 {
            return Err(LineError::ConfigurationChange {
                fraction: s,
                position,
                joint,
                jump,
            });
        } else {
            q
        })
    };
    // Work stack of (fraction, depth) targets, processed in order along the line.
    let mut targets: Vec<(f64, usize)> = (1..=n).rev().map(|i| (i as f64 / n as f64, 0)).collect();
    while let Some((s, depth)) = targets.pop() {
        let prev = *waypoints.last().expect("start is a waypoint");
        let s_prev = *fractions.last().expect("start is a waypoint");
        let q = solve(s, &prev)?;
        let step_len = (s - s_prev) * length;
        let jump = (0..6).map(|j| (q[j] - prev[j]).abs()).fold(0.0, f64::max);
        let mut worst = (0.0f64, 0.0f64);
        for t in [0.25, 0.5, 0.75] {
            let (d, r) = line.deviation(&kin.tcp_pose(&lerp(&prev, &q, t)));
            worst = (worst.0.max(d), worst.1.max(r));
        }
        let within =
            worst.0 <= options.position_tolerance && worst.1 <= options.orientation_tolerance;
        if !within || jump > options.max_joint_rate * step_len.max(1e-6) {
            if depth >= options.max_subdivisions {
                if jump > options.max_joint_rate * step_len.max(1e-6) {
                    let pose = line.at(s);
                    let joint = (0..6)
                        .max_by(|&a, &b| (q[a] - prev[a]).abs().total_cmp(&(q[b] - prev[b]).abs()))
                        .unwrap_or(0);
                    return Err(LineError::ConfigurationChange {
                        fraction: s,
                        position: Point3::from(pose.translation.vector),
                        joint,
                        jump,
                    });
                }
                return Err(LineError::Deviation {
                    fraction: s,
                    deviation: if worst.0 > options.position_tolerance {
                        worst.0
                    } else {
                        worst.1
                    },
                });
            }
            targets.push((s, depth + 1));
            targets.push((0.5 * (s + s_prev), depth + 1));
            continue;
        }
        max_deviation = max_deviation.max(worst.0);
        waypoints.push(q);
        fractions.push(s);
    }
    let mut checks = 0;
    for (k, w) in waypoints.windows(2).enumerate() {
        let check = world.check_motion(&w[0], &w[1], options.resolution)?;
        checks += check.states_checked;
        if let Some(c) = check.collision {
            let fraction = fractions[k] + c.fraction * (fractions[k + 1] - fractions[k]);
            let pose = kin.tcp_pose(&c.joints);
            return Err(LineError::Collision {
                fraction,
                position: Point3::from(pose.translation.vector),
                contact: c.contact,
            });
        }
    }
    Ok(LinePath {
        waypoints,
        fractions,
        max_deviation,
        collision_checks: checks,
    })
}

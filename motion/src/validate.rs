//! Validation of sampled trajectories, independent of how they were made: every sample against
//! the limits, finite differences against the reported derivatives, rest at both ends, and the
//! clearance through a [`SignedDistance`] callback.

use crate::optimise::{DistanceGradient, SignedDistance};
use crate::sample::Sample;
use crate::timing::JointLimits;

/// The worst value of one quantity over all samples and joints.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Margin {
    /// Smallest `(limit − |value|) / limit` (negative: violated), or for clearance the
    /// smallest signed distance minus the required clearance `[m]`.
    pub margin: f64,
    /// The joint where it happens (for clearance: the index of the distance).
    pub joint: usize,
    /// The time where it happens `[s]`.
    pub time: f64,
}

impl Default for Margin {
    fn default() -> Self {
        Self {
            margin: f64::INFINITY,
            joint: 0,
            time: 0.0,
        }
    }
}

impl Margin {
    fn take(&mut self, margin: f64, joint: usize, time: f64) {
        if margin < self.margin || margin.is_nan() {
            *self = Self {
                margin,
                joint,
                time,
            };
        }
    }
}

/// What [`validate`] found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ValidationReport {
    /// Number of samples checked.
    pub samples: usize,
    /// Position margin to the nearer limit, relative to the range.
    pub position: Margin,
    /// Reported velocities against `max_velocity`.
    pub velocity: Margin,
    /// Reported accelerations against `max_acceleration`.
    pub acceleration: Margin,
    /// Reported jerks against `max_jerk` (`None` when the jerk is not limited).
    pub jerk: Option<Margin>,
    /// Jerk from finite differences of the accelerations, against `max_jerk`.
    pub fd_jerk: Option<Margin>,
    /// Largest `|Δq/Δt (central) − q̇| / max_velocity`.
    pub fd_velocity_error: f64,
    /// Largest `|Δq̇/Δt − mean q̈| / max_acceleration` (forward difference against the mean of
    /// the two samples); part of [`ValidationReport::passes`] only with the jerk checked, since
    /// without a jerk limit the acceleration jumps.
    pub fd_acceleration_error: f64,
    /// Largest speed at the first or last sample, and, when the jerk is checked, largest
    /// acceleration there (without a jerk limit the acceleration may jump at the ends).
    pub end_motion: f64,
    /// Smallest signed distance minus the clearance, if a callback was given.
    pub clearance: Option<Margin>,
}

impl ValidationReport {
    /// True when every limit holds, finite differences agree within `tolerance` (a fraction of
    /// the limit, e.g. 0.01), the ends are at rest and the clearance (if checked) is kept.
    pub fn passes(&self, tolerance: f64) -> bool {
        self.position.margin >= 0.0
            && self.velocity.margin >= 0.0
            && self.acceleration.margin >= 0.0
            && self.jerk.is_none_or(|m| m.margin >= 0.0)
            && self.fd_jerk.is_none_or(|m| m.margin >= -tolerance)
            && self.fd_velocity_error <= tolerance
            && (self.jerk.is_none() || self.fd_acceleration_error <= tolerance)
            && self.end_motion <= 1e-9
            && self.clearance.is_none_or(|m| m.margin >= 0.0)
    }
}

/// Validates `samples` (uniform in time) against `limits`; the jerk is checked when
/// `check_jerk`; clearance (`min distance − clearance` `[m]`) through `world` when given.
pub fn validate(
    samples: &[Sample],
    limits: &JointLimits,
    check_jerk: bool,
    world: Option<(&dyn SignedDistance, f64)>,
) -> ValidationReport {
    let mut report = ValidationReport {
        samples: samples.len(),
        position: Margin::default(),
        velocity: Margin::default(),
        acceleration: Margin::default(),
        jerk: check_jerk.then(Margin::default),
        fd_jerk: check_jerk.then(Margin::default),
        fd_velocity_error: 0.0,
        fd_acceleration_error: 0.0,
        end_motion: 0.0,
        clearance: world.map(|_| Margin::default()),
    };
    let mut distances: Vec<DistanceGradient> = Vec::new();
    for (k, s) in samples.iter().enumerate() {
        for j in 0..6 {
            let (lo, hi) = (limits.lower[j], limits.upper[j]);
            let q = s.positions[j];
            let range = (hi - lo).max(f64::MIN_POSITIVE);
            report
                .position
                .take((q - lo).min(hi - q) / range, j, s.time);
            let v = limits.max_velocity[j];
            report
                .velocity
                .take((v - s.velocities[j].abs()) / v, j, s.time);
            let a = limits.max_acceleration[j];
            report
                .acceleration
                .take((a - s.accelerations[j].abs()) / a, j, s.time);
            if let Some(m) = report.jerk.as_mut() {
                let jm = limits.max_jerk[j];
                m.take((jm - s.jerks[j].abs()) / jm, j, s.time);
            }
            if let Some(next) = samples.get(k + 1) {
                let h = next.time - s.time;
                if h > 0.0 {
                    let fd_a = (next.velocities[j] - s.velocities[j]) / h;
                    let mean_a = 0.5 * (next.accelerations[j] + s.accelerations[j]);
                    report.fd_acceleration_error =
                        report.fd_acceleration_error.max((fd_a - mean_a).abs() / a);
                    if let Some(m) = report.fd_jerk.as_mut() {
                        let jm = limits.max_jerk[j];
                        let fd_j = (next.accelerations[j] - s.accelerations[j]) / h;
                        m.take((jm - fd_j.abs()) / jm, j, s.time);
                    }
                }
                if k > 0 {
                    let prev = &samples[k - 1];
                    let h2 = next.time - prev.time;
                    if h2 > 0.0 {
                        let fd_v = (next.positions[j] - prev.positions[j]) / h2;
                        report.fd_velocity_error = report
                            .fd_velocity_error
                            .max((fd_v - s.velocities[j]).abs() / v);
                    }
                }
            }
            if k == 0 || k + 1 == samples.len() {
                let acc = if check_jerk {
                    s.accelerations[j].abs()
                } else {
                    0.0
                };
                report.end_motion = report.end_motion.max(s.velocities[j].abs()).max(acc);
            }
        }
        if let (Some((w, clearance)), Some(m)) = (world, report.clearance.as_mut()) {
            distances.clear();
            w.signed_distances(&s.positions, &mut distances);
            for (i, d) in distances.iter().enumerate() {
                m.take(d.distance - clearance, i, s.time);
            }
        }
    }
    report
}

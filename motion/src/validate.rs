//! Validation of sampled trajectories, independent of how they were made: every sample against
//! the limits, finite differences against the reported derivatives, rest at both ends, and the
//! clearance through a [`SignedDistance`] callback.
//!
//! The motion as written is judged too: the first, second and third differences of the
//! sampled positions at the sample period (velocity, acceleration and jerk by finite
//! differences). Each is a weighted mean of the true derivative over the samples it spans, so
//! a trajectory that keeps a limit everywhere keeps it in its differences; only rounding is
//! allowed beyond it, [`FD_TOLERANCE`] of the limit. [`breach`] names the first limit broken.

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
    /// Velocity from first differences of the positions, against `max_velocity`.
    pub fd_velocity: Margin,
    /// Acceleration from second differences of the positions, against `max_acceleration`.
    pub fd_acceleration: Margin,
    /// Jerk from third differences of the positions, against `max_jerk` (when checked).
    pub fd_position_jerk: Option<Margin>,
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
        fd_velocity: Margin::default(),
        fd_acceleration: Margin::default(),
        fd_position_jerk: check_jerk.then(Margin::default),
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
        position_differences(samples, k, limits, &mut report);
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

/// Rounding allowed beyond a limit in the finite differences of the positions, as a fraction
/// of the limit.
pub const FD_TOLERANCE: f64 = 1e-6;

/// The first, second and third differences of the positions from sample `k` on (uniform
/// period `h` taken from the first pair), against the limits.
fn position_differences(
    samples: &[Sample],
    k: usize,
    limits: &JointLimits,
    report: &mut ValidationReport,
) {
    let (Some(s0), Some(s1)) = (samples.get(k), samples.get(k + 1)) else {
        return;
    };
    let h = s1.time - s0.time;
    if h <= 0.0 {
        return;
    }
    let (p0, p1) = (&s0.positions, &s1.positions);
    for j in 0..6 {
        let v = limits.max_velocity[j];
        let fd = (p1[j] - p0[j]) / h;
        report
            .fd_velocity
            .take((v - fd.abs()) / v, j, 0.5 * (s0.time + s1.time));
    }
    let Some(s2) = samples.get(k + 2) else {
        return;
    };
    let p2 = &s2.positions;
    for j in 0..6 {
        let a = limits.max_acceleration[j];
        let fd = (p2[j] - 2.0 * p1[j] + p0[j]) / (h * h);
        report.fd_acceleration.take((a - fd.abs()) / a, j, s1.time);
    }
    let (Some(m), Some(s3)) = (report.fd_position_jerk.as_mut(), samples.get(k + 3)) else {
        return;
    };
    let p3 = &s3.positions;
    for j in 0..6 {
        let jm = limits.max_jerk[j];
        let fd = (p3[j] - 3.0 * p2[j] + 3.0 * p1[j] - p0[j]) / (h * h * h);
        m.take((jm - fd.abs()) / jm, j, 0.5 * (s1.time + s2.time));
    }
}

/// A limit [`breach`] judges, in the order it judges them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Limit {
    /// A reported position beyond the joint's range.
    Position,
    /// A reported velocity beyond `max_velocity`.
    Velocity,
    /// A reported acceleration beyond `max_acceleration`.
    Acceleration,
    /// A reported jerk beyond `max_jerk`.
    Jerk,
    /// The first difference of the positions beyond `max_velocity`.
    VelocityByFiniteDifferences,
    /// The second difference of the positions beyond `max_acceleration`.
    AccelerationByFiniteDifferences,
    /// The third difference of the positions beyond `max_jerk`.
    JerkByFiniteDifferences,
    /// The difference of the reported accelerations between samples beyond `max_jerk`.
    JerkBetweenSamples,
    /// The clearance short of the required one.
    Clearance,
    /// An end not at rest.
    RestAtTheEnds,
}

impl Limit {
    /// How many times the position is differentiated to get the quantity limited: 1 for the
    /// velocities, 2 for the accelerations, 3 for the jerks; 0 for the position, the
    /// clearance and the rest at the ends.
    pub fn order(self) -> u8 {
        match self {
            Limit::Velocity | Limit::VelocityByFiniteDifferences => 1,
            Limit::Acceleration | Limit::AccelerationByFiniteDifferences => 2,
            Limit::Jerk | Limit::JerkByFiniteDifferences | Limit::JerkBetweenSamples => 3,
            Limit::Position | Limit::Clearance | Limit::RestAtTheEnds => 0,
        }
    }

    /// The limit in words, e.g. "acceleration by finite differences".
    pub fn name(self) -> &'static str {
        match self {
            Limit::Position => "position",
            Limit::Velocity => "velocity",
            Limit::Acceleration => "acceleration",
            Limit::Jerk => "jerk",
            Limit::VelocityByFiniteDifferences => "velocity by finite differences",
            Limit::AccelerationByFiniteDifferences => "acceleration by finite differences",
            Limit::JerkByFiniteDifferences => "jerk by finite differences",
            Limit::JerkBetweenSamples => "jerk between samples",
            Limit::Clearance => "clearance",
            Limit::RestAtTheEnds => "rest at the ends",
        }
    }
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Written as its [`Limit::name`].
impl serde::Serialize for Limit {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

/// A limit broken by sampled motion: which, where and by how much.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Breach {
    /// The limit.
    pub limit: Limit,
    /// The joint (0-based) or, for clearance, the index of the distance.
    pub joint: usize,
    /// The time `[s]`.
    pub time: f64,
    /// By how much, as a fraction of the limit (for clearance, `[m]`).
    pub excess: f64,
}

/// The first limit `report` finds broken, if any: a reported position, velocity,
/// acceleration or jerk beyond its limit, a finite difference of the positions beyond it by
/// more than [`FD_TOLERANCE`], a jerk between samples (from the reported accelerations) beyond
/// it by more than `between` (a fraction), an end not at rest, or the clearance short. The
/// other finite-difference figures (reported against differenced derivatives) measure how
/// well the samples resolve the motion and are not judged here.
pub fn breach(report: &ValidationReport, between: f64) -> Option<Breach> {
    let checks: [(Limit, Option<Margin>, f64); 10] = [
        (Limit::Position, Some(report.position), 0.0),
        (Limit::Velocity, Some(report.velocity), 0.0),
        (Limit::Acceleration, Some(report.acceleration), 0.0),
        (Limit::Jerk, report.jerk, 0.0),
        (
            Limit::VelocityByFiniteDifferences,
            Some(report.fd_velocity),
            FD_TOLERANCE,
        ),
        (
            Limit::AccelerationByFiniteDifferences,
            Some(report.fd_acceleration),
            FD_TOLERANCE,
        ),
        (
            Limit::JerkByFiniteDifferences,
            report.fd_position_jerk,
            FD_TOLERANCE,
        ),
        (Limit::JerkBetweenSamples, report.fd_jerk, between),
        (Limit::Clearance, report.clearance, 0.0),
        (Limit::RestAtTheEnds, None, 0.0),
    ];
    for (limit, margin, allowed) in checks {
        if let Some(m) = margin {
            if m.margin < -allowed || m.margin.is_nan() {
                return Some(Breach {
                    limit,
                    joint: m.joint,
                    time: m.time,
                    excess: -m.margin,
                });
            }
        }
    }
    (report.end_motion > 1e-9).then_some(Breach {
        limit: Limit::RestAtTheEnds,
        joint: 0,
        time: 0.0,
        excess: report.end_motion,
    })
}

//! Joint limits: position, velocity, acceleration and jerk per axis.

use kinematics::Joints;
use serde::{Deserialize, Serialize};

use crate::RobotError;

/// Largest magnitude of a position limit \[rad\] (two turns either way).
pub const MAX_POSITION_RAD: f64 = 4.0 * std::f64::consts::PI;

/// The physical ranges (lowest, highest, as said in errors) of the speed [rad/s], acceleration
/// [rad/s²] and jerk [rad/s³] of a joint.
pub const RANGES: [(f64, f64, &str); 3] = [
    (1e-2, 50.0, "1e-2 … 50 rad/s"),
    (1e-2, 1e4, "1e-2 … 1e4 rad/s²"),
    (1e-2, 1e6, "1e-2 … 1e6 rad/s³"),
];

/// The limits of the six axes, in joint order A1..A6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lower position limits \[rad\].
    pub lower: Joints,
    /// Upper position limits \[rad\].
    pub upper: Joints,
    /// Maximum speed [rad/s].
    pub max_velocity: Joints,
    /// Maximum acceleration [rad/s²].
    pub max_acceleration: Joints,
    /// Maximum jerk [rad/s³].
    pub max_jerk: Joints,
}

impl JointLimits {
    /// Limits from positions and speeds, with the default rule of shared/agilus.md:
    /// acceleration = `acceleration_per_velocity` × speed, jerk = `jerk_per_acceleration` ×
    /// acceleration (both [1/s]; 2 and 10 for the Agilus).
    pub fn from_velocity(
        lower: Joints,
        upper: Joints,
        max_velocity: Joints,
        acceleration_per_velocity: f64,
        jerk_per_acceleration: f64,
    ) -> JointLimits {
        let max_acceleration = max_velocity.map(|v| v * acceleration_per_velocity);
        let max_jerk = max_acceleration.map(|a| a * jerk_per_acceleration);
        JointLimits {
            lower,
            upper,
            max_velocity,
            max_acceleration,
            max_jerk,
        }
    }

    /// Checks every limit against its physical range (see [`RANGES`]): positions within
    /// ±4π with lower < upper, speeds, accelerations and jerks within their ranges. Joints are
    /// named A1 … A6 in errors; see [`JointLimits::validate_named`].
    ///
    /// # Errors
    /// [`RobotError::InvalidLimit`] naming the joint and the field.
    pub fn validate(&self) -> Result<(), RobotError> {
        let names: Vec<String> = (1..=6).map(|i| format!("A{i}")).collect();
        self.validate_named(&names)
    }

    /// As [`JointLimits::validate`], the joints named by `names` (their URDF names).
    ///
    /// # Errors
    /// [`RobotError::InvalidLimit`] naming the joint and the field.
    pub fn validate_named(&self, names: &[String]) -> Result<(), RobotError> {
        for i in 0..6 {
            let bad = |field, value, expected| RobotError::InvalidLimit {
                joint: i,
                name: names.get(i).cloned().unwrap_or_default(),
                field,
                value,
                expected,
            };
            for (field, v) in [("lower", self.lower[i]), ("upper", self.upper[i])] {
                if !(..=MAX_POSITION_RAD).contains(&v.abs()) {
                    return Err(bad(field, v, "a finite angle within ±4π rad"));
                }
            }
            if self.lower[i] >= self.upper[i] {
                return Err(bad("upper", self.upper[i], "above the lower limit"));
            }
            for (field, v, (lo, hi, expected)) in [
                ("max_velocity", self.max_velocity[i], RANGES[0]),
                ("max_acceleration", self.max_acceleration[i], RANGES[1]),
                ("max_jerk", self.max_jerk[i], RANGES[2]),
            ] {
                if !(lo..=hi).contains(&v) {
                    return Err(bad(field, v, expected));
                }
            }
        }
        Ok(())
    }

    /// Checks that `q` is finite and within the position limits.
    ///
    /// # Errors
    /// [`RobotError::NonFiniteJoint`] or [`RobotError::OutsideLimits`] naming the axis.
    pub fn check(&self, q: &Joints) -> Result<(), RobotError> {
        for (i, &v) in q.iter().enumerate() {
            if !v.is_finite() {
                return Err(RobotError::NonFiniteJoint {
                    axis: i + 1,
                    value: v,
                });
            }
            if v < self.lower[i] || v > self.upper[i] {
                return Err(RobotError::OutsideLimits {
                    axis: i + 1,
                    value_deg: v.to_degrees(),
                    lower_deg: self.lower[i].to_degrees(),
                    upper_deg: self.upper[i].to_degrees(),
                });
            }
        }
        Ok(())
    }

    /// True when `q` is within the position limits.
    pub fn contains(&self, q: &Joints) -> bool {
        (0..6).all(|i| q[i] >= self.lower[i] && q[i] <= self.upper[i])
    }
}

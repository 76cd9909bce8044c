//! Joint limits: position, velocity, acceleration and jerk per axis.

use kinematics::Joints;
use serde::{Deserialize, Serialize};

use crate::RobotError;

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

    /// Checks every limit: positions finite with lower < upper, the rest finite and positive.
    ///
    /// # Errors
    /// [`RobotError::InvalidLimit`] naming the joint and the field.
    pub fn validate(&self) -> Result<(), RobotError> {
        for i in 0..6 {
            let bad = |field, value, expected| RobotError::InvalidLimit {
                joint: i,
                field,
                value,
                expected,
            };
            if !self.lower[i].is_finite() {
                return Err(bad("lower", self.lower[i], "a finite angle [rad]"));
            }
            if !self.upper[i].is_finite() {
                return Err(bad("upper", self.upper[i], "a finite angle [rad]"));
            }
            if self.lower[i] >= self.upper[i] {
                return Err(bad("lower", self.lower[i], "below the upper limit"));
            }
            for (field, v) in [
                ("max_velocity", self.max_velocity[i]),
                ("max_acceleration", self.max_acceleration[i]),
                ("max_jerk", self.max_jerk[i]),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(bad(field, v, "a finite positive number"));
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

//! Joint limits as the timing layer reads them.
//!
//! This mirrors `robots::JointLimits` field for field (lower, upper, max_velocity,
//! max_acceleration, max_jerk, each `[f64; 6]`); once the `robots` crate exports it, this module
//! re-exports that type instead.

use super::TimingError;
use crate::Joints;

/// Per-joint limits: position `[rad]`, velocity `[rad/s]`, acceleration `[rad/s²]`, jerk `[rad/s³]`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointLimits {
    /// Lower position limit of each joint `[rad]`.
    pub lower: Joints,
    /// Upper position limit of each joint `[rad]`.
    pub upper: Joints,
    /// Largest speed of each joint `[rad/s]`.
    pub max_velocity: Joints,
    /// Largest acceleration of each joint `[rad/s²]`.
    pub max_acceleration: Joints,
    /// Largest jerk of each joint `[rad/s³]`.
    pub max_jerk: Joints,
}

impl JointLimits {
    /// The KUKA KR 6 R900 sixx (Agilus) limits: datasheet ranges and speeds, acceleration
    /// = 2 × speed per second, jerk = 10 × acceleration per second.
    pub fn agilus() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        let lower = [-170.0, -190.0, -120.0, -185.0, -120.0, -350.0].map(|d| d * deg);
        let upper = [170.0, 45.0, 156.0, 185.0, 120.0, 350.0].map(|d| d * deg);
        let max_velocity = [360.0, 300.0, 360.0, 381.0, 388.0, 615.0].map(|d| d * deg);
        let max_acceleration = max_velocity.map(|v| 2.0 * v);
        let max_jerk = max_acceleration.map(|a| 10.0 * a);
        Self {
            lower,
            upper,
            max_velocity,
            max_acceleration,
            max_jerk,
        }
    }
}

/// Checks that every limit is finite, the ranges non-empty and the rates positive.
pub(crate) fn check_limits(limits: &JointLimits, with_jerk: bool) -> Result<(), TimingError> {
    for j in 0..6 {
        let (lo, hi) = (limits.lower[j], limits.upper[j]);
        if !lo.is_finite() || !hi.is_finite() || lo > hi {
            return Err(TimingError::InvalidLimit {
                joint: j,
                quantity: "position range",
                value: hi - lo,
            });
        }
        let rates = [
            ("max_velocity", limits.max_velocity[j], true),
            ("max_acceleration", limits.max_acceleration[j], true),
            ("max_jerk", limits.max_jerk[j], with_jerk),
        ];
        for (quantity, value, needed) in rates {
            if needed && !(value.is_finite() && value > 0.0) {
                return Err(TimingError::InvalidLimit {
                    joint: j,
                    quantity,
                    value,
                });
            }
        }
    }
    Ok(())
}

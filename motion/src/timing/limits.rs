//! Joint limits as the timing layer reads them: `robots::JointLimits`, checked here with the
//! jerk limit optional (unused when the jerk is not limited).

pub use robots::JointLimits;

use super::TimingError;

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

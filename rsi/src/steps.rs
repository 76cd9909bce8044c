//! The check of every commanded step against the robot's limits: position, and velocity and
//! acceleration by finite differences between consecutive cycles. The same checker runs over
//! the whole trajectory before streaming and once more over each correction as it is sent.

use serde::Serialize;

use crate::{Axes, Limits, AXIS_NAMES};

/// The resolution of the positions checked \[rad\]: `trajectory.json` rounds to 1e-9 rad, so
/// a finite difference may exceed the true one by up to four such roundings; the checker
/// allows that much (and a relative 1e-9 of each limit), no more.
pub const POSITION_RESOLUTION: f64 = 1e-9;

/// Which limit a step breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    /// Below the lower or above the upper position limit \[rad\].
    Position,
    /// The step over one cycle divided by the cycle \[rad/s\].
    Velocity,
    /// The change of two consecutive steps divided by the cycle squared \[rad/s²\].
    Acceleration,
}

impl Quantity {
    fn unit(self) -> &'static str {
        match self {
            Quantity::Position => "rad",
            Quantity::Velocity => "rad/s",
            Quantity::Acceleration => "rad/s²",
        }
    }
}

/// A step beyond a limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, thiserror::Error)]
#[error(
    "sample {sample}: {axis} {quantity:?} {value:.6} {unit} is beyond its limit {limit:.6} {unit}",
    axis = AXIS_NAMES[*axis],
    unit = quantity.unit()
)]
pub struct LimitViolation {
    /// The sample commanded (0 is the first).
    pub sample: usize,
    /// The axis (0 is A1).
    pub axis: usize,
    /// Which limit.
    pub quantity: Quantity,
    /// The value found (signed).
    pub value: f64,
    /// The limit it breaks (the bound on the side of the value).
    pub limit: f64,
}

/// `a >= b`, false if either is NaN.
fn at_least(a: f64, b: f64) -> bool {
    a >= b
}

/// Follows the commanded positions cycle by cycle and checks each new one.
#[derive(Debug, Clone)]
pub struct StepChecker {
    limits: Limits,
    period: f64,
    previous: Axes,
    previous_step: Axes,
}

impl StepChecker {
    /// Starts at rest at `start` \[rad\] with the cycle `period` \[s\].
    pub fn at_rest(limits: Limits, period: f64, start: Axes) -> Self {
        StepChecker {
            limits,
            period,
            previous: start,
            previous_step: [0.0; 6],
        }
    }

    /// The last position accepted \[rad\].
    pub fn position(&self) -> Axes {
        self.previous
    }

    /// Checks the move to `next` \[rad\] (commanded as sample `sample`) and, if it keeps
    /// every limit, accepts it as the new position.
    pub fn step(&mut self, sample: usize, next: &Axes) -> Result<(), LimitViolation> {
        let dt = self.period;
        let slack_v = 2.0 * POSITION_RESOLUTION / dt;
        let slack_a = 4.0 * POSITION_RESOLUTION / (dt * dt);
        let mut step = [0.0; 6];
        for axis in 0..6 {
            let l = &self.limits;
            let violation = |quantity, value, limit| LimitViolation {
                sample,
                axis,
                quantity,
                value,
                limit,
            };
            let q = next[axis];
            if !at_least(q, l.lower[axis] - POSITION_RESOLUTION) {
                return Err(violation(Quantity::Position, q, l.lower[axis]));
            }
            if !at_least(l.upper[axis] + POSITION_RESOLUTION, q) {
                return Err(violation(Quantity::Position, q, l.upper[axis]));
            }
            step[axis] = q - self.previous[axis];
            let v = step[axis] / dt;
            let v_max = l.max_velocity[axis];
            if !at_least(v_max * (1.0 + 1e-9) + slack_v, v.abs()) {
                return Err(violation(Quantity::Velocity, v, v_max.copysign(v)));
            }
            let a = (step[axis] - self.previous_step[axis]) / (dt * dt);
            let a_max = l.max_acceleration[axis];
            if !at_least(a_max * (1.0 + 1e-9) + slack_a, a.abs()) {
                return Err(violation(Quantity::Acceleration, a, a_max.copysign(a)));
            }
        }
        self.previous = *next;
        self.previous_step = step;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> Limits {
        Limits::symmetric([1.0; 6], [2.0; 6], [100.0; 6])
    }

    #[test]
    fn accepts_steps_within_and_names_the_first_beyond() {
        let dt = 0.004;
        let mut c = StepChecker::at_rest(limits(), dt, [0.0; 6]);
        // 0.5 * a * dt^2 with a = 50 rad/s², then constant acceleration.
        let mut q = [0.0; 6];
        for k in 1..=5 {
            q[2] = 0.5 * 50.0 * (k as f64 * dt).powi(2);
            c.step(k, &q).unwrap();
        }
        // A jump of 0.01 rad in one cycle is 2.5 rad/s > 2 rad/s.
        let before = c.position();
        q[2] += 0.01;
        let e = c.step(6, &q).unwrap_err();
        assert_eq!((e.sample, e.axis, e.quantity), (6, 2, Quantity::Velocity));
        assert!(e.value > 2.0 && e.limit == 2.0);
        assert!(e.to_string().contains("A3 Velocity"), "{e}");
        // The rejected step was not taken.
        assert_eq!(c.position(), before);
    }

    #[test]
    fn position_and_acceleration_limits_and_nan() {
        let dt = 0.004;
        let mut c = StepChecker::at_rest(limits(), dt, [0.0; 6]);
        let e = c.step(0, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.004]).unwrap_err();
        assert_eq!(e.quantity, Quantity::Acceleration);
        let mut c = StepChecker::at_rest(limits(), dt, [0.999_999; 6]);
        let e = c.step(0, &[1.000_001; 6]).unwrap_err();
        assert_eq!((e.quantity, e.limit), (Quantity::Position, 1.0));
        let e = c.step(0, &[f64::NAN; 6]).unwrap_err();
        assert_eq!(e.quantity, Quantity::Position);
    }
}

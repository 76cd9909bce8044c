//! Samples of a trajectory at a fixed controller period.

use crate::Joints;

/// The KUKA RSI cycle `[s]`, the default sampling period.
pub const RSI_PERIOD: f64 = 0.004;
/// The KUKA interpolation (IPO) cycle `[s]`.
pub const IPO_PERIOD: f64 = 0.012;

/// The state of the robot at one instant of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    /// Time from the start of the trajectory `[s]`.
    pub time: f64,
    /// Joint positions `[rad]`.
    pub positions: Joints,
    /// Joint velocities `[rad/s]`.
    pub velocities: Joints,
    /// Joint accelerations `[rad/s²]`.
    pub accelerations: Joints,
    /// Joint jerks `[rad/s³]` (right-hand value where the jerk jumps).
    pub jerks: Joints,
}

/// Anything that can be evaluated at a time: the timed trajectory and the optimised one.
pub trait Timed {
    /// Duration `[s]`.
    fn duration(&self) -> f64;
    /// State at time `t` `[s]`; before 0 and after the end the robot is at rest.
    fn sample_at(&self, t: f64) -> Sample;

    /// Samples at `k · period` for `k = 0 ..= ceil(duration / period)`; the last ones hold the
    /// final state at rest, so the time stamps stay on the controller's grid.
    fn sample(&self, period: f64) -> Vec<Sample> {
        let n = if period > 0.0 && period.is_finite() {
            (self.duration() / period - 1e-9).ceil().max(0.0) as usize
        } else {
            0
        };
        (0..=n)
            .map(|k| {
                let t = k as f64 * period;
                let mut s = self.sample_at(t.min(self.duration()));
                if t > self.duration() {
                    s.velocities = [0.0; 6];
                    s.accelerations = [0.0; 6];
                    s.jerks = [0.0; 6];
                }
                s.time = t;
                s
            })
            .collect()
    }
}

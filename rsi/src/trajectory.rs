//! What the server streams: joint positions sampled at the RSI cycle and the robot's limits,
//! plain data so that this crate does not depend on the planner.

use thiserror::Error;

use crate::steps::{LimitViolation, StepChecker};
use crate::{Axes, Cycle, AXIS_NAMES};

/// The most samples a trajectory may hold: one hour at 4 ms.
pub const MAX_SAMPLES: usize = 900_000;

/// How far a sample time may lie from the cycle grid \[s\] (`trajectory.json` rounds times to
/// 1e-9 s).
const TIME_TOLERANCE: f64 = 1e-6;

/// The robot's joint limits, per axis A1…A6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Lower position limits \[rad\].
    pub lower: Axes,
    /// Upper position limits \[rad\].
    pub upper: Axes,
    /// Speed limits \[rad/s\].
    pub max_velocity: Axes,
    /// Acceleration limits \[rad/s²\].
    pub max_acceleration: Axes,
}

impl Limits {
    /// Position limits ±`position`, with these speed and acceleration limits.
    pub fn symmetric(position: Axes, max_velocity: Axes, max_acceleration: Axes) -> Self {
        Limits {
            lower: position.map(|p| -p),
            upper: position,
            max_velocity,
            max_acceleration,
        }
    }
}

/// Joint positions sampled at the RSI cycle, with the robot's limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample times \[s\], one per cycle.
    pub times: Vec<f64>,
    /// Joint positions A1…A6 \[rad\], one per time.
    pub positions: Vec<Axes>,
    /// The robot's limits.
    pub limits: Limits,
}

impl Trajectory {
    /// `samples` samples standing still at `position` (for tests and examples).
    pub fn at_rest(position: Axes, samples: usize, cycle: Cycle, limits: Limits) -> Self {
        Trajectory {
            times: (0..samples).map(|k| k as f64 * cycle.period()).collect(),
            positions: vec![position; samples],
            limits,
        }
    }

    /// Checks everything before a stream starts: sizes, limits that are physical, one sample
    /// per `cycle` (the last interval may be shorter: a plan ending between two cycles ends at
    /// rest, so its last sample is streamed one cycle after the one before, up to a cycle
    /// later than planned), and every step (from rest at the first sample, through every
    /// sample, to rest at the last, each over one cycle) within the limits.
    pub fn check(&self, cycle: Cycle) -> Result<(), TrajectoryError> {
        let n = self.positions.len();
        if n == 0 {
            return Err(TrajectoryError::Empty);
        }
        if n > MAX_SAMPLES {
            return Err(TrajectoryError::TooLong {
                samples: n,
                limit: MAX_SAMPLES,
            });
        }
        if self.times.len() != n {
            return Err(TrajectoryError::Lengths {
                times: self.times.len(),
                positions: n,
            });
        }
        self.limits.check()?;
        self.check_period(cycle)?;
        let mut steps = StepChecker::at_rest(self.limits, cycle.period(), self.positions[0]);
        for (k, q) in self.positions.iter().enumerate() {
            steps.step(k, q).map_err(TrajectoryError::Limit)?;
        }
        // Holding the last sample after the end must be a step within the limits too.
        steps
            .step(n, &self.positions[n - 1])
            .map_err(TrajectoryError::EndsMoving)?;
        Ok(())
    }

    fn check_period(&self, cycle: Cycle) -> Result<(), TrajectoryError> {
        let period = cycle.period();
        if !self.times[0].is_finite() {
            return Err(TrajectoryError::Time { sample: 0 });
        }
        let last = self.times.len() - 1;
        for (k, pair) in self.times.windows(2).enumerate() {
            let dt = pair[1] - pair[0];
            if !dt.is_finite() {
                return Err(TrajectoryError::Time { sample: k + 1 });
            }
            // A plan's end time need not fall on the grid: its last interval may be shorter.
            // The robot is at rest there (checked below), so one cycle after the previous
            // sample it stands at the last one: streaming that sample one cycle later is the
            // trajectory resampled on the cycle, exactly.
            let short_end = k + 1 == last && dt > 0.0 && dt <= period + TIME_TOLERANCE;
            if !short_end && (dt - period).abs() > TIME_TOLERANCE {
                return Err(TrajectoryError::Period {
                    sample: k + 1,
                    found: dt,
                    cycle: period,
                });
            }
        }
        Ok(())
    }
}

impl Limits {
    /// Checks that every limit is finite and physical: positions within ±4π rad with lower
    /// below upper, speeds in (0, 50] rad/s, accelerations in (0, 2000] rad/s².
    pub fn check(&self) -> Result<(), TrajectoryError> {
        for (axis, name) in AXIS_NAMES.into_iter().enumerate() {
            let bad =
                |what: &'static str, value: f64, range: &'static str| TrajectoryError::BadLimit {
                    axis: name,
                    what,
                    value,
                    range,
                };
            let four_pi = 4.0 * std::f64::consts::PI;
            let (lo, hi) = (self.lower[axis], self.upper[axis]);
            if !(lo.is_finite() && lo.abs() <= four_pi) {
                return Err(bad("lower position limit [rad]", lo, "[-4π, 4π]"));
            }
            if !(hi.is_finite() && hi.abs() <= four_pi && hi > lo) {
                return Err(bad("upper position limit [rad]", hi, "(lower limit, 4π]"));
            }
            let v = self.max_velocity[axis];
            if !(v > 0.0 && v <= 50.0) {
                return Err(bad("speed limit [rad/s]", v, "(0, 50]"));
            }
            let a = self.max_acceleration[axis];
            if !(a > 0.0 && a <= 2000.0) {
                return Err(bad("acceleration limit [rad/s²]", a, "(0, 2000]"));
            }
        }
        Ok(())
    }
}

/// Why a trajectory is not streamed.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrajectoryError {
    /// No sample.
    #[error("the trajectory has no sample")]
    Empty,
    /// More than [`MAX_SAMPLES`].
    #[error("the trajectory has {samples} samples, more than the {limit} (one hour at 4 ms) streamed at most")]
    TooLong {
        /// Samples found.
        samples: usize,
        /// [`MAX_SAMPLES`].
        limit: usize,
    },
    /// Times and positions differ in number.
    #[error("{times} times for {positions} positions")]
    Lengths {
        /// Times.
        times: usize,
        /// Positions.
        positions: usize,
    },
    /// A time is not finite.
    #[error("sample {sample}: its time is not a finite number")]
    Time {
        /// The sample.
        sample: usize,
    },
    /// The samples are not one RSI cycle apart.
    #[error(
        "sample {sample} comes {found_ms:.3} ms after the previous one, but RSI takes one sample \
         per {cycle_ms:.0} ms cycle: plan with motion.sample_period = {cycle} s (or choose the \
         other cycle); the server does not resample",
        found_ms = found * 1e3,
        cycle_ms = cycle * 1e3
    )]
    Period {
        /// The sample.
        sample: usize,
        /// Its distance from the previous \[s\].
        found: f64,
        /// The RSI cycle \[s\].
        cycle: f64,
    },
    /// A limit is not physical.
    #[error("{axis} {what} {value} is outside {range}")]
    BadLimit {
        /// The axis.
        axis: &'static str,
        /// Which limit.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The range accepted.
        range: &'static str,
    },
    /// A step between samples breaks a limit.
    #[error("refused before streaming: {0}")]
    Limit(LimitViolation),
    /// The last samples still move: holding the last breaks a limit.
    #[error("refused before streaming: the trajectory does not end at rest ({0})")]
    EndsMoving(LimitViolation),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Quantity;

    fn limits() -> Limits {
        Limits::symmetric([3.0; 6], [2.0; 6], [20.0; 6])
    }

    #[test]
    fn a_smooth_trajectory_passes_and_a_jump_is_refused_naming_it() {
        let dt = 0.004;
        // A cosine move of 0.2 rad in 1 s: peak speed 0.31 rad/s, acceleration 1 rad/s².
        let positions: Vec<Axes> = (0..=250)
            .map(|k| {
                let s = 0.1 * (1.0 - (std::f64::consts::PI * k as f64 / 250.0).cos());
                [s, 0.0, 0.0, 0.0, 0.0, 0.0]
            })
            .collect();
        let mut t = Trajectory {
            times: (0..positions.len()).map(|k| k as f64 * dt).collect(),
            positions,
            limits: limits(),
        };
        t.check(Cycle::Fast).unwrap();
        t.positions[100][3] = 0.05; // 12.5 rad/s in one cycle
        match t.check(Cycle::Fast) {
            Err(TrajectoryError::Limit(v)) => {
                assert_eq!((v.sample, v.axis, v.quantity), (100, 3, Quantity::Velocity))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn wrong_period_sizes_and_limits_are_refused() {
        let rest = Trajectory::at_rest([0.0; 6], 10, Cycle::Ipo, limits());
        let e = rest.check(Cycle::Fast).unwrap_err();
        assert!(e.to_string().contains("12.000 ms after"), "{e}");
        assert!(rest.check(Cycle::Ipo).is_ok());
        // A shorter last interval is the end of a plan between two cycles; a longer one is not.
        let mut t = rest.clone();
        *t.times.last_mut().unwrap() -= 0.005;
        assert!(t.check(Cycle::Ipo).is_ok());
        *t.times.last_mut().unwrap() += 0.010;
        assert!(matches!(
            t.check(Cycle::Ipo),
            Err(TrajectoryError::Period { sample: 9, .. })
        ));
        let mut t = rest.clone();
        t.times.pop();
        assert!(matches!(
            t.check(Cycle::Ipo),
            Err(TrajectoryError::Lengths { .. })
        ));
        t.positions.clear();
        assert_eq!(t.check(Cycle::Ipo), Err(TrajectoryError::Empty));
        let mut t = rest.clone();
        t.limits.max_velocity[4] = 0.0;
        let e = t.check(Cycle::Ipo).unwrap_err();
        assert!(e.to_string().starts_with("A5 speed limit"), "{e}");
    }

    #[test]
    fn a_trajectory_that_ends_moving_is_refused() {
        let dt = 0.004;
        let positions: Vec<Axes> = (0..50)
            .map(|k| [0.0, 0.0, 0.0, 0.0, 0.0, 0.5 * 5.0 * (k as f64 * dt).powi(2)])
            .collect();
        let t = Trajectory {
            times: (0..50).map(|k| k as f64 * dt).collect(),
            positions,
            limits: limits(),
        };
        assert!(matches!(
            t.check(Cycle::Fast),
            Err(TrajectoryError::EndsMoving(_))
        ));
    }
}

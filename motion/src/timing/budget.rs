//! Physical ranges of the numbers a retiming takes, and the size of its work estimated and
//! bounded before it starts.
//!
//! Ranges (the Agilus' own limits sit well inside them): joint speeds 1e-3 … 100 rad/s,
//! accelerations 1e-3 … 1e4 rad/s², jerks 1e-2 … 1e6 rad/s³, position limits within ±100 rad,
//! the sample period 1e-4 … 1 s, the via tolerance 0 … 0.5 rad.
//!
//! Budgets ([`Budget`]): at most 10⁶ samples (over an hour at the RSI's 4 ms; about 200 B
//! each in memory, 0.6 kB as JSON) and 2·10⁶ grid points of the path parameter, 2·10⁴ with
//! the jerk limited (a few thousand waypoints: each of the sequential convex programs is an
//! interior-point solve over a whole section). The sample
//! count is estimated before any timing from a lower bound of the duration (each joint's
//! travel at its top speed, and the rest-to-rest time of the longest single move at its
//! acceleration), and checked again from the actual duration before sampling.

use super::grid::parameters;
use super::{JointLimits, JointPath, TimingError};

/// Joint speed range `[rad/s]`.
pub const VELOCITY_RANGE: (f64, f64) = (1e-3, 100.0);
/// Joint acceleration range `[rad/s²]`.
pub const ACCELERATION_RANGE: (f64, f64) = (1e-3, 1e4);
/// Joint jerk range `[rad/s³]`.
pub const JERK_RANGE: (f64, f64) = (1e-2, 1e6);
/// Bound on the position limits `[rad]`.
pub const POSITION_BOUND: f64 = 100.0;
/// Sample period range `[s]`.
pub const PERIOD_RANGE: (f64, f64) = (1e-4, 1.0);
/// Via tolerance range `[rad]`.
pub const VIA_TOLERANCE_RANGE: (f64, f64) = (0.0, 0.5);

/// Bounds on the size of one retiming.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Most samples written.
    pub samples: usize,
    /// Most grid points of the path parameter.
    pub grid_points: usize,
    /// Most grid points with the jerk limited (the sequential convex programs grow fastest).
    pub jerk_grid_points: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Self {
            samples: 1_000_000,
            grid_points: 2_000_000,
            jerk_grid_points: 20_000,
        }
    }
}

/// `value` within `[lower, upper]` (and not NaN), else [`TimingError::OutOfRange`].
pub fn in_range(
    quantity: &'static str,
    joint: Option<usize>,
    value: f64,
    (lower, upper): (f64, f64),
    unit: &'static str,
) -> Result<(), TimingError> {
    if value >= lower && value <= upper {
        Ok(())
    } else {
        Err(TimingError::OutOfRange {
            quantity,
            joint,
            value,
            lower,
            upper,
            unit,
        })
    }
}

/// Checks every limit (the jerk when `with_jerk`) and the period against their ranges.
pub fn check_ranges(limits: &JointLimits, with_jerk: bool, period: f64) -> Result<(), TimingError> {
    in_range("sample period", None, period, PERIOD_RANGE, "s")?;
    let bound = (-POSITION_BOUND, POSITION_BOUND);
    for j in 0..6 {
        in_range(
            "lower position limit",
            Some(j),
            limits.lower[j],
            bound,
            "rad",
        )?;
        in_range(
            "upper position limit",
            Some(j),
            limits.upper[j],
            bound,
            "rad",
        )?;
        if limits.lower[j] > limits.upper[j] {
            return Err(TimingError::InvalidLimit {
                joint: j,
                quantity: "position range",
                value: limits.upper[j] - limits.lower[j],
            });
        }
        let v = limits.max_velocity[j];
        in_range("max_velocity", Some(j), v, VELOCITY_RANGE, "rad/s")?;
        let a = limits.max_acceleration[j];
        in_range("max_acceleration", Some(j), a, ACCELERATION_RANGE, "rad/s²")?;
        if with_jerk {
            let jm = limits.max_jerk[j];
            in_range("max_jerk", Some(j), jm, JERK_RANGE, "rad/s³")?;
        }
    }
    Ok(())
}

/// A lower bound of the duration of any timing of `path` within `limits` `[s]`: per joint,
/// its whole travel at its top speed, and for the longest single move the rest-to-rest time
/// at its acceleration and speed.
pub fn duration_lower_bound(path: &JointPath, limits: &JointLimits) -> f64 {
    let mut bound: f64 = 0.0;
    for j in 0..6 {
        let (v, a) = (limits.max_velocity[j], limits.max_acceleration[j]);
        let mut travel = 0.0;
        let mut longest: f64 = 0.0;
        for w in path.waypoints.windows(2) {
            let d = (w[1][j] - w[0][j]).abs();
            travel += d;
            longest = longest.max(d);
        }
        // rest to rest over `longest`: 2√(d/a) when the speed is not reached
        let rest = if longest * a <= v * v {
            2.0 * (longest / a).sqrt()
        } else {
            longest / v + v / a
        };
        bound = bound.max(travel / v).max(rest);
    }
    bound
}

/// Samples `duration / period + 1`, refused beyond the budget.
pub fn check_samples(
    duration: f64,
    period: f64,
    budget: &Budget,
    when: &str,
) -> Result<usize, TimingError> {
    let estimate = (duration / period).ceil() + 1.0;
    if estimate.is_nan() || estimate > budget.samples as f64 {
        return Err(TimingError::TooMuchWork {
            what: "samples",
            estimate,
            budget: budget.samples as f64,
            cause: format!(
                "{when} {duration:.4e} s at a period of {period:.4e} s; \
                 raise the limits or the period"
            ),
        });
    }
    Ok(estimate as usize)
}

/// Grid points of the path parameter for `path` with `step` `[rad]` and `min_per_knot`
/// intervals per waypoint interval (chord lengths bound the spline's parameter exactly),
/// refused beyond the budget.
pub fn check_grid(
    path: &JointPath,
    step: f64,
    min_per_knot: usize,
    budget: &Budget,
    with_jerk: bool,
) -> Result<usize, TimingError> {
    let lengths: Vec<f64> = path
        .waypoints
        .windows(2)
        .map(|w| {
            (0..6)
                .map(|j| (w[1][j] - w[0][j]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    // the turn of the path at each interval: the angle between the chords beside it
    let chord = |k: usize| -> [f64; 6] {
        let (p, q) = (&path.waypoints[k], &path.waypoints[k + 1]);
        std::array::from_fn(|j| (q[j] - p[j]) / lengths[k].max(1e-300))
    };
    let angle = |k: usize| -> f64 {
        let (u, v) = (chord(k), chord(k + 1));
        let cos: f64 = (0..6).map(|j| u[j] * v[j]).sum();
        cos.clamp(-1.0, 1.0).acos()
    };
    let last = lengths.len().saturating_sub(1);
    let turns: Vec<f64> = (0..lengths.len())
        .map(|k| {
            let before = if k > 0 { angle(k - 1) } else { 0.0 };
            let after = if k < last { angle(k) } else { 0.0 };
            before.max(after)
        })
        .collect();
    let points = parameters(&lengths, &turns, step, min_per_knot).0.len();
    let (most, what) = if with_jerk {
        (
            budget.jerk_grid_points,
            "grid points of the jerk-limited programs",
        )
    } else {
        (budget.grid_points, "grid points of the path parameter")
    };
    if points > most {
        return Err(TimingError::TooMuchWork {
            what,
            estimate: points as f64,
            budget: most as f64,
            cause: format!(
                "{} waypoints at a grid step of {step} rad{}",
                path.waypoints.len(),
                if with_jerk {
                    "; without the jerk limit the budget is larger"
                } else {
                    ""
                }
            ),
        });
    }
    Ok(points)
}

//! The size of a plan, estimated before any work and bounded: the samples it writes.
//!
//! Budget: [`MAX_SAMPLES`] samples (at the default 4 ms, 6.7 hours of motion: the default cell
//! with 13 discs fits, 12 discs take 2.7·10⁶). A sample takes 200 B in memory and about
//! 0.6 kB in `trajectory.json` and `trajectory.csv`, so the budget bounds the samples to about
//! 1.2 GB in memory and 3.6 GB of files. Before any work
//! the cycle time is bounded from below by what every plan of the cell must do: at least
//! 2ⁿ − 1 moves for n discs, each with two gripper dwells and four approach or retreat lines
//! of at least `motion.approach_height` at most `motion.line_speed`. After the timing, the
//! actual duration is checked again before anything is sampled.

use motion::timing::TimingError;

use super::PlanError;
use crate::cell::Cell;

/// Most samples one plan writes.
pub const MAX_SAMPLES: usize = 6_000_000;

/// A lower bound of the cycle time of any plan of `cell` \[s\] (see the module docs).
pub fn cycle_time_lower_bound(cell: &Cell) -> f64 {
    let moves = 2f64.powi(cell.discs.count.min(64) as i32) - 1.0;
    let m = &cell.motion;
    let per_move = 2.0 * m.gripper_dwell + 4.0 * m.approach_height / m.line_speed;
    moves * per_move
}

/// Refuses, before any work, a cell whose plans cannot have fewer samples than the budget.
///
/// # Errors
/// [`TimingError::TooMuchWork`] naming the fields the estimate comes from.
pub fn check_before(cell: &Cell) -> Result<(), PlanError> {
    let least = cycle_time_lower_bound(cell);
    let m = &cell.motion;
    check(
        least,
        m.sample_period,
        &format!(
            "at least {:.4e} s of motion for {} discs (2^n - 1 moves, each with two \
             motion.gripper_dwell = {} s and four lines of motion.approach_height = {} m at \
             motion.line_speed = {} m/s) at motion.sample_period = {} s",
            least,
            cell.discs.count,
            kinematics::Readable(m.gripper_dwell),
            kinematics::Readable(m.approach_height),
            kinematics::Readable(m.line_speed),
            kinematics::Readable(m.sample_period)
        ),
    )
    .map(drop)
}

/// Refuses, before sampling, a timed plan of `duration` with more samples than the budget.
///
/// # Errors
/// [`TimingError::TooMuchWork`].
pub fn check_duration(duration: f64, period: f64) -> Result<usize, PlanError> {
    check(
        duration,
        period,
        &format!(
            "a cycle time of {duration:.4e} s at motion.sample_period = {} s; raise the \
             limits, the line speed or the sample period",
            kinematics::Readable(period)
        ),
    )
}

fn check(duration: f64, period: f64, cause: &str) -> Result<usize, PlanError> {
    let estimate = (duration / period).ceil() + 1.0;
    if estimate.is_nan() || estimate > MAX_SAMPLES as f64 {
        return Err(PlanError::Timing(TimingError::TooMuchWork {
            what: "samples of the plan",
            estimate,
            budget: MAX_SAMPLES as f64,
            cause: cause.to_owned(),
        }));
    }
    Ok(estimate as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_cell_is_within_the_budget_and_a_slow_one_is_refused_naming_the_fields() {
        let cell = Cell::default();
        let least = cycle_time_lower_bound(&cell);
        // 7 moves × (0.6 s + 4 × 0.08 s)
        assert!((least - 7.0 * 0.92).abs() < 1e-9, "{least}");
        assert!(check_before(&cell).is_ok());
        let mut slow = Cell::default().with_discs(12);
        slow.motion.line_speed = 1e-3;
        slow.motion.approach_height = 0.5;
        slow.motion.sample_period = 1e-3;
        let e = check_before(&slow).unwrap_err();
        let text = crate::error_chain(&e);
        for field in [
            "motion.line_speed",
            "motion.sample_period",
            "12 discs",
            "budget",
        ] {
            assert!(text.contains(field), "{field} not in {text}");
        }
        assert_eq!(crate::failure::classify(&e).0, crate::failure::Kind::Input);
    }

    #[test]
    fn a_duration_beyond_the_budget_is_refused_before_sampling() {
        assert_eq!(check_duration(1.0, 0.004).unwrap(), 251);
        let e = check_duration(1e9, 0.004).unwrap_err();
        assert!(crate::error_chain(&e).contains("cycle time"));
        assert!(check_duration(f64::NAN, 0.004).is_err());
    }
}

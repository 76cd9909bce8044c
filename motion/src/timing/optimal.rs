//! Time-optimal retiming through the waypoints, checked as written: the entry points of
//! `tamp retime` and of a caller that times a joint path optimally.
//!
//! - [`time_exact`]: a C² spline exactly through the waypoints, stopping at the stops, timed
//!   time-optimally on a grid ([`super::exact`]: the reachability analysis without a jerk
//!   limit, the sequential convex programs with one). A spline piece that would leave the position limits
//!   gets stops at both its ends (so it becomes a straight segment, which cannot).
//! - [`retime_checked`]: the ranges and budgets checked first ([`super::budget`]), then the
//!   timing — blended within [`OptimalOptions::via_tolerance`] by [`super::retime`] when the
//!   tolerance is positive, else [`time_exact`] — sampled at the period and validated, finite
//!   differences of the written positions included ([`crate::validate::breach`]). A blended
//!   timing that does not validate falls back to the exact one; a section that still breaks a
//!   limit as sampled is slowed down (every limit then holds with more room) up to eight
//!   times; what still fails is refused, naming the limit, axis and time. Nothing invalid is
//!   returned.

use super::budget::{self, Budget};
use super::exact::{ExactSection, ExactTrajectory, SectionOptions, SectionProblem, TimingMethod};
use super::{retime, JointLimits, JointPath, TimingError, TimingOptions, Trajectory};
use crate::sample::{Sample, Timed};
use crate::validate::{breach, validate, Breach, Limit, ValidationReport};

/// Options of [`time_exact`] and [`retime_checked`].
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalOptions {
    /// Keep the jerk within `max_jerk` (else velocity and acceleration only).
    pub limit_jerk: bool,
    /// How far `[rad]` a waypoint that is not a stop may be passed: 0 = exactly, along the
    /// spline; more = the blended timing where it validates.
    pub via_tolerance: f64,
    /// Largest grid step of the path parameter `[rad]` without a jerk limit.
    pub path_step: f64,
    /// Largest grid step of the path parameter `[rad]` with a jerk limit (the sequential
    /// convex programs' cost grows with the grid).
    pub jerk_step: f64,
    /// Fewest grid intervals between consecutive waypoints.
    pub min_per_waypoint: usize,
    /// Fraction of the velocity and acceleration limits held in reserve.
    pub limit_margin: f64,
    /// Fraction of the jerk limits held in reserve (the jerk is constrained at the grid's nodes
    /// and varies more between them).
    pub jerk_margin: f64,
    /// Sample period `[s]` the trajectory is checked (and written) at.
    pub period: f64,
    /// Size bounds.
    pub budget: Budget,
    /// The method without a jerk limit.
    pub method: TimingMethod,
}

impl OptimalOptions {
    /// The grid step in use: [`Self::jerk_step`] with a jerk limit, else [`Self::path_step`].
    pub fn step(&self) -> f64 {
        if self.limit_jerk {
            self.jerk_step
        } else {
            self.path_step
        }
    }
}

impl Default for OptimalOptions {
    fn default() -> Self {
        Self {
            limit_jerk: true,
            via_tolerance: 0.0,
            path_step: 0.05,
            jerk_step: 0.05,
            min_per_waypoint: 3,
            limit_margin: 0.002,
            jerk_margin: 0.02,
            period: crate::sample::RSI_PERIOD,
            budget: Budget::default(),
            method: TimingMethod::default(),
        }
    }
}

/// Which timing a [`Retimed`] holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Timing {
    /// Exactly through the waypoints along splines.
    Exact(ExactTrajectory),
    /// Blended within the via tolerance.
    Blended(Trajectory),
}

impl Timed for Timing {
    fn duration(&self) -> f64 {
        match self {
            Timing::Exact(t) => t.duration(),
            Timing::Blended(t) => t.duration(),
        }
    }
    fn sample_at(&self, t: f64) -> Sample {
        match self {
            Timing::Exact(x) => x.sample_at(t),
            Timing::Blended(x) => x.sample_at(t),
        }
    }
}

/// Figures of a retiming (no wall-clock time: the same input gives the same figures).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct OptimalStats {
    /// "exact" (splines through the waypoints) or "blended".
    pub mode: &'static str,
    /// Stop-to-stop sections.
    pub sections: usize,
    /// Grid points, all sections together.
    pub grid_points: usize,
    /// Convex programs solved.
    pub programs: usize,
    /// Interior-point iterations, all programs together.
    pub iterations: u64,
    /// Sections timed by the S-curve fallback (the jerk-limited programs found no solution).
    pub fallbacks: usize,
    /// Waypoints made stops to keep the spline within the position limits.
    pub stops_added: usize,
    /// Largest slow-down of a section to pass the check as sampled (1 = none).
    pub slow_down: f64,
    /// Why the blended timing was not used, if it was tried.
    pub blended_refused: Option<String>,
}

/// A validated retiming: the trajectory, its samples at the period and their validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Retimed {
    /// The trajectory.
    pub trajectory: Timing,
    /// The samples at the period (what is written).
    pub samples: Vec<Sample>,
    /// Their validation (passes: [`breach`] finds nothing).
    pub validation: ValidationReport,
    /// Figures.
    pub stats: OptimalStats,
}

/// Times `path` exactly through its waypoints within `limits` (see the module docs), without
/// sampling: for a caller that checks the result itself.
///
/// # Errors
/// [`TimingError`] for an invalid path or limits, or when no solution is found.
pub fn time_exact(
    path: &JointPath,
    limits: &JointLimits,
    options: &OptimalOptions,
) -> Result<(ExactTrajectory, OptimalStats), TimingError> {
    super::check_limits(limits, options.limit_jerk)?;
    path.check(limits)?;
    let step = options.step();
    let name = if options.limit_jerk {
        "jerk_step"
    } else {
        "path_step"
    };
    budget::in_range(name, None, step, (1e-4, 1.0), "rad")?;
    let section_options = SectionOptions {
        step,
        min_per_knot: options.min_per_waypoint.max(1),
        margin: options.limit_margin,
        jerk_margin: options.limit_jerk.then_some(options.jerk_margin),
        method: options.method,
    };
    let n = path.waypoints.len();
    let mut stops: Vec<bool> = (0..n)
        .map(|i| i == 0 || i + 1 == n || path.stops[i])
        .collect();
    let mut stats = OptimalStats {
        mode: "exact",
        slow_down: 1.0,
        ..OptimalStats::default()
    };
    let mut sections = Vec::new();
    let mut begin = 0;
    let mut end = 1;
    while end < n {
        if !stops[end] {
            end += 1;
            continue;
        }
        match ExactSection::new(&path.waypoints[begin..=end], limits, &section_options) {
            Ok((section, figures)) => {
                stats.grid_points += figures.grid_points;
                stats.programs += figures.programs;
                stats.iterations += u64::from(figures.iterations);
                stats.fallbacks += figures.fallbacks;
                sections.push(section);
                begin = end;
                end += 1;
            }
            Err(SectionProblem::LeavesLimits(k)) => {
                // stops at both ends of the piece: a straight segment stays in the box
                for i in [begin + k, begin + k + 1] {
                    if !stops[i] {
                        stops[i] = true;
                        stats.stops_added += 1;
                    }
                }
                end = begin + 1;
            }
            Err(SectionProblem::Unsolved) => {
                return Err(TimingError::NoSolution {
                    first: begin,
                    last: end,
                })
            }
        }
    }
    stats.sections = sections.len();
    Ok((ExactTrajectory::new(sections), stats))
}

/// Samples `timing` at `period` after checking the sample count against the budget.
fn sampled(timing: &Timing, period: f64, budget: &Budget) -> Result<Vec<Sample>, TimingError> {
    budget::check_samples(timing.duration(), period, budget, "the duration")?;
    Ok(timing.sample(period))
}

/// The blended timing with its samples, or why it is not used.
fn blended(
    path: &JointPath,
    limits: &JointLimits,
    options: &OptimalOptions,
) -> Result<(Timing, Vec<Sample>, ValidationReport), String> {
    let timing = TimingOptions {
        via_tolerance: options.via_tolerance,
        limit_jerk: options.limit_jerk,
        ..TimingOptions::default()
    };
    let timed = retime(path, limits, &timing).map_err(|e| e.to_string())?;
    let trajectory = Timing::Blended(timed.trajectory);
    let samples =
        sampled(&trajectory, options.period, &options.budget).map_err(|e| e.to_string())?;
    let report = validate(&samples, limits, options.limit_jerk, None);
    match breach(&report, JERK_BETWEEN_SAMPLES) {
        None => Ok((trajectory, samples, report)),
        Some(b) => Err(describe(&b)),
    }
}

/// Jerk between samples (from the reported accelerations) allowed beyond the limit.
const JERK_BETWEEN_SAMPLES: f64 = 0.01;

/// Most waypoints the blended timing is tried for (its cost grows faster than linearly).
const BLENDED_MAX_WAYPOINTS: usize = 2000;

/// "acceleration by finite differences of A2 at t = 1.234 s, 3.1 % beyond".
fn describe(b: &Breach) -> String {
    format!(
        "{} of A{} at t = {:.4} s is {:.3} % beyond its limit",
        b.limit,
        b.joint + 1,
        b.time,
        100.0 * b.excess
    )
}

/// Retimes `path` within `limits` and checks it as sampled at `options.period` (see the module
/// docs).
///
/// # Errors
/// [`TimingError::OutOfRange`] for a limit, the period or the via tolerance outside its
/// physical range ([`super::budget`]); [`TimingError::TooMuchWork`] for more samples or grid
/// points than the budget (estimated before the work); [`TimingError::LimitBroken`] when the
/// trajectory as sampled breaks a limit even after slowing down; the errors of [`time_exact`].
pub fn retime_checked(
    path: &JointPath,
    limits: &JointLimits,
    options: &OptimalOptions,
) -> Result<Retimed, TimingError> {
    super::check_limits(limits, options.limit_jerk)?;
    budget::check_ranges(limits, options.limit_jerk, options.period)?;
    budget::in_range(
        "via tolerance",
        None,
        options.via_tolerance,
        budget::VIA_TOLERANCE_RANGE,
        "rad",
    )?;
    path.check(limits)?;
    budget::check_grid(
        path,
        options.step(),
        options.min_per_waypoint,
        &options.budget,
        options.limit_jerk,
    )?;
    let least = budget::duration_lower_bound(path, limits);
    budget::check_samples(
        least,
        options.period,
        &options.budget,
        "the shortest possible duration",
    )?;
    let mut refused = None;
    if options.via_tolerance > 0.0 {
        if path.waypoints.len() > BLENDED_MAX_WAYPOINTS {
            refused = Some(format!("more than {BLENDED_MAX_WAYPOINTS} waypoints"));
        } else {
            match blended(path, limits, options) {
                Ok((trajectory, samples, validation)) => {
                    let stats = OptimalStats {
                        mode: "blended",
                        sections: match &trajectory {
                            Timing::Blended(t) => t.sections.len(),
                            Timing::Exact(t) => t.sections.len(),
                        },
                        slow_down: 1.0,
                        ..OptimalStats::default()
                    };
                    return Ok(Retimed {
                        trajectory,
                        samples,
                        validation,
                        stats,
                    });
                }
                Err(why) => refused = Some(why),
            }
        }
    }
    let (mut exact, mut stats) = time_exact(path, limits, options)?;
    stats.blended_refused = refused;
    for _ in 0..=SLOW_DOWNS {
        budget::check_samples(
            exact.duration(),
            options.period,
            &options.budget,
            "the duration",
        )?;
        let samples = exact.sample(options.period);
        let validation = validate(&samples, limits, options.limit_jerk, None);
        let Some(b) = breach(&validation, JERK_BETWEEN_SAMPLES) else {
            return Ok(Retimed {
                trajectory: Timing::Exact(exact),
                samples,
                validation,
                stats,
            });
        };
        if matches!(b.limit, Limit::Position | Limit::RestAtTheEnds) || stats.slow_down > 4.0 {
            return Err(broken(&b));
        }
        let k = exact.locate(b.time);
        exact.sections[k].slow_down(slow_down_factor(&b, slow_down_extra(options.limit_jerk)));
        stats.slow_down = stats.slow_down.max(exact.sections[k].time_scale());
        exact.update();
    }
    let samples = exact.sample(options.period);
    let validation = validate(&samples, limits, options.limit_jerk, None);
    Err(breach(&validation, JERK_BETWEEN_SAMPLES)
        .map(|b| broken(&b))
        .unwrap_or(TimingError::NoSolution {
            first: 0,
            last: path.waypoints.len() - 1,
        }))
}

/// Most slow-downs tried.
const SLOW_DOWNS: usize = 8;

fn broken(b: &Breach) -> TimingError {
    TimingError::LimitBroken {
        limit: b.limit,
        joint: b.joint,
        time: b.time,
        excess: b.excess,
    }
}

/// How much slower a section must run to clear `b`: the excess ratio, its square or cube root
/// for an acceleration or a jerk, and `extra` more.
fn slow_down_factor(b: &Breach, extra: f64) -> f64 {
    let ratio = 1.0 + b.excess.max(0.0);
    let root = match b.limit.order() {
        1 => ratio,
        2 => ratio.sqrt(),
        _ => ratio.cbrt(),
    };
    root * extra
}

/// [`slow_down_factor`]'s `extra`: 0.5 %, or 0.1 % with a jerk limit (the tangent jerk rows
/// of [`super::jerk`] reach the limits at the nodes, so the breaches between them are small:
/// on tests/cells/detours_post.toml an acceleration 4e-4 over, and 0.5 % more time cost the
/// smooth detour its fastest candidate; a slow-down that does not clear is followed by
/// another).
const fn slow_down_extra(limit_jerk: bool) -> f64 {
    if limit_jerk {
        1.001
    } else {
        1.005
    }
}

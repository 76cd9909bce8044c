//! A trajectory exactly through its waypoints: per stop-to-stop section, a natural cubic
//! spline through the section's points ([`JointSpline`], C²) followed in time by a
//! [`Timeline`] of its parameter from the convex time-optimal program ([`super::convex`],
//! with [`super::jerk`] for jerk limits; where the jerk-limited programs find no solution, the
//! fastest S-curve of the parameter that keeps the limits, [`spline_scurve`]).

use super::convex::{self, Bounds};
use super::grid::Grid;
use super::spline::JointSpline;
use super::timeline::Timeline;
use super::{JointLimits, SCurve};
use crate::Joints;

/// Most grid points of a section timed by the convex program without a jerk limit; larger
/// sections are timed by the reachability analysis of the same discrete problem
/// ([`super::topp::topp_grid`]), linear in their size.
pub const CONVEX_MAX_NODES: usize = 4000;

/// One section from a stop to the next.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSection {
    /// The spline through the section's points (`None`: the points are all one).
    pub spline: Option<JointSpline>,
    /// The spline's parameter against time.
    pub timing: ParameterTiming,
    /// For each point given, the time `[s]` (before any slow-down) the section passes it.
    pub passages: Vec<f64>,
    start: Joints,
    end: Joints,
    stretch: f64,
}

/// How the spline's parameter runs in time.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterTiming {
    /// The convex program's solution.
    Optimal(Timeline),
    /// The fallback where the jerk-limited program finds no solution: the fastest S-curve of
    /// the parameter whose joint rates keep the limits on a fine grid ([`spline_scurve`]).
    SCurve(SCurve),
}

impl ParameterTiming {
    /// Duration `[s]`.
    pub fn duration(&self) -> f64 {
        match self {
            ParameterTiming::Optimal(t) => t.duration(),
            ParameterTiming::SCurve(c) => c.duration,
        }
    }

    /// `(s, ṡ, s̈, s⃛)` at `t`.
    pub fn at(&self, t: f64) -> (f64, f64, f64, f64) {
        match self {
            ParameterTiming::Optimal(x) => x.at(t),
            ParameterTiming::SCurve(c) => c.at(t),
        }
    }

    /// The time the parameter reaches `s` (bisection: `s` grows monotonically).
    fn time_at(&self, s: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, self.duration());
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.at(mid).0 < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }
}

/// The fastest S-curve of the parameter of `spline` (speed, acceleration and jerk of the
/// parameter scaled by one factor, found by bisection) whose joint velocities, accelerations
/// and jerks keep `vmax`, `amax`, `jmax` on a grid of at least 200 points and 1 ms.
pub fn spline_scurve(spline: &JointSpline, vmax: &Joints, amax: &Joints, jmax: &Joints) -> SCurve {
    let search = ScurveSearch {
        bound_samples: 256,
        min_checks: 200,
        max_checks: 200_000,
        bisections: 14,
    };
    fastest_scurve(spline, [vmax, amax, jmax], &search)
}

/// How [`fastest_scurve`] searches: the samples of the parameter's derivative that bound the
/// first try, the check grid's size (one point per ms, within these bounds) and the number of
/// bisection steps.
pub(crate) struct ScurveSearch {
    pub bound_samples: usize,
    pub min_checks: usize,
    pub max_checks: usize,
    pub bisections: usize,
}

/// The fastest S-curve of the parameter of `spline` keeping the joint limits `[vmax, amax,
/// jmax]` on the check grid of `search`: the first try bounded by the largest joint
/// derivative, then a bisection of one factor on speed, acceleration and jerk together.
pub(crate) fn fastest_scurve(
    spline: &JointSpline,
    [vmax, amax, jmax]: [&Joints; 3],
    search: &ScurveSearch,
) -> SCurve {
    let (mut d1, mut v0, mut a0, mut j0) =
        ([0.0f64; 6], f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let m = search.bound_samples;
    for k in 0..=m {
        let der = spline.eval(spline.length() * k as f64 / m as f64)[1];
        for j in 0..6 {
            d1[j] = d1[j].max(der[j].abs());
        }
    }
    for j in 0..6 {
        if d1[j] > 1e-12 {
            v0 = v0.min(vmax[j] / d1[j]);
            a0 = a0.min(amax[j] / d1[j]);
            j0 = j0.min(jmax[j] / d1[j]);
        }
    }
    let make = |c: f64| SCurve::new(spline.length(), c * v0, c * a0, c * j0);
    let keeps = |curve: &SCurve, k: usize, n: usize| {
        let (s, sd, sdd, sddd) = curve.at(curve.duration * k as f64 / n as f64);
        let [_, q1, q2, q3] = spline.eval(s);
        (0..6).all(|j| {
            (q1[j] * sd).abs() <= vmax[j]
                && (q1[j] * sdd + q2[j] * sd * sd).abs() <= amax[j]
                && (q1[j] * sddd + 3.0 * q2[j] * sd * sdd + q3[j] * sd * sd * sd).abs() <= jmax[j]
        })
    };
    // where (a share of the duration) the last check failed: its grid point nearest to it is
    // tried first, which makes most failing checks of the bisection short
    let mut hint: Option<f64> = None;
    let mut fits = |curve: &SCurve| {
        let n =
            ((curve.duration / 1e-3).ceil() as usize).clamp(search.min_checks, search.max_checks);
        if let Some(h) = hint {
            if !keeps(curve, ((h * n as f64).round() as usize).min(n), n) {
                return false;
            }
        }
        match (0..=n).find(|&k| !keeps(curve, k, n)) {
            Some(k) => {
                hint = Some(k as f64 / n as f64);
                false
            }
            None => true,
        }
    };
    let full = make(1.0);
    if fits(&full) {
        return full;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..search.bisections {
        let mid = 0.5 * (lo + hi);
        if fits(&make(mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    make(lo.max(1e-6))
}

/// Figures of building one section.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SectionFigures {
    /// Grid points.
    pub grid_points: usize,
    /// Convex programs solved.
    pub programs: usize,
    /// Interior-point iterations, all programs together.
    pub iterations: u32,
    /// Jerk-limited programs without a solution, timed by the S-curve fallback instead.
    pub fallbacks: usize,
}

/// Why a section could not be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SectionProblem {
    /// The spline leaves the position limits between points `k` and `k + 1` (of those given).
    LeavesLimits(usize),
    /// The solver found no solution.
    Unsolved,
}

/// How the path parameter is timed without a jerk limit (both solve the same discrete
/// problem: the joint limits at both ends of each grid interval, `s̈` constant on it; on
/// `compare_toppra_spline`'s 20 paths the reachability analysis' durations are within 2.4e-4
/// of the convex program's optimum, 0.2 ms against 34–67 ms).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum TimingMethod {
    /// The second-order cone program ([`super::convex`]) with Clarabel, its rows chosen by
    /// the reachability analysis (beyond [`CONVEX_MAX_NODES`] grid points the latter alone).
    Convex,
    /// The reachability analysis alone ([`super::topp::topp_grid`]): linear in the grid and
    /// a hundred times faster.
    #[default]
    Reachability,
}

/// How a section is timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionOptions {
    /// Largest grid step `[rad]`.
    pub step: f64,
    /// Fewest grid intervals between consecutive points.
    pub min_per_knot: usize,
    /// Velocity and acceleration limits kept, reduced by this fraction.
    pub margin: f64,
    /// Jerk limits kept, reduced by this fraction (`None`: no jerk limit).
    pub jerk_margin: Option<f64>,
    /// The method without a jerk limit.
    pub method: TimingMethod,
}

/// The distinct consecutive points of `points` and, for each point given, the index of its
/// kept one.
fn distinct(points: &[Joints]) -> (Vec<Joints>, Vec<usize>) {
    let mut kept: Vec<Joints> = Vec::with_capacity(points.len());
    let mut which = Vec::with_capacity(points.len());
    for p in points {
        let same = kept
            .last()
            .is_some_and(|l: &Joints| (0..6).map(|j| (p[j] - l[j]).powi(2)).sum::<f64>() < 1e-24);
        if !same {
            kept.push(*p);
        }
        which.push(kept.len() - 1);
    }
    (kept, which)
}

/// The solution without a jerk limit on `grid` by `method` (with a jerk limit: the
/// reachability analysis, the first program's reference speed), and whether a program was
/// solved for it.
fn unlimited(
    grid: &Grid,
    bounds: &Bounds,
    options: &SectionOptions,
) -> Result<(convex::GridSolution, bool), SectionProblem> {
    // The reachability analysis of the same discrete problem: linear in the grid, it
    // chooses the rows of the convex program (and times grids too large for it).
    let reach = super::topp::topp_grid(grid, &bounds.velocity, &bounds.acceleration);
    if grid.s.len() > CONVEX_MAX_NODES
        || options.jerk_margin.is_some()
        || options.method == TimingMethod::Reachability
    {
        let solution = convex::GridSolution {
            time: reach.duration(),
            b: reach.x,
            a: reach.u,
            iterations: 0,
        };
        return Ok((solution, false));
    }
    let guess = convex::Guess {
        b: &reach.x,
        a: &reach.u,
    };
    let solution =
        convex::solve_from(grid, bounds, None, Some(guess)).ok_or(SectionProblem::Unsolved)?;
    Ok((solution, true))
}

/// The parameter's timing on `grid` of `spline`: the unlimited solution `plain`, or with a
/// jerk limit reduced by `margin` the sequential convex programs from it (the S-curve where
/// they find no solution); `figures` counts the programs.
fn timed(
    spline: &JointSpline,
    grid: &Grid,
    (bounds, jerk): (&Bounds, &Joints),
    plain: convex::GridSolution,
    margin: Option<f64>,
    figures: &mut SectionFigures,
) -> ParameterTiming {
    let Some(m) = margin else {
        return ParameterTiming::Optimal(Timeline::new(&grid.s, &plain, false));
    };
    let jerk = jerk.map(|x| x * (1.0 - m));
    match super::jerk::solve_with_jerk(grid, bounds, &jerk, &plain) {
        Some((sol, programs)) => {
            figures.programs += programs;
            figures.iterations += sol.iterations;
            ParameterTiming::Optimal(Timeline::new(&grid.s, &sol, true))
        }
        None => {
            figures.programs += 1;
            figures.fallbacks += 1;
            ParameterTiming::SCurve(spline_scurve(
                spline,
                &bounds.velocity,
                &bounds.acceleration,
                &jerk,
            ))
        }
    }
}

/// The time `timing` passes each point given (`which`: its kept point, a knot of `spline`).
fn passages(
    timing: &ParameterTiming,
    spline: &JointSpline,
    grid: &Grid,
    which: &[usize],
) -> Vec<f64> {
    let last = spline.knots.len() - 1;
    match timing {
        ParameterTiming::Optimal(t) => which
            .iter()
            .map(|&w| match grid.knots[w] {
                Some(node) => t.t[node],
                None => timing.time_at(spline.knots[w]),
            })
            .collect(),
        ParameterTiming::SCurve(c) => which
            .iter()
            .map(|&w| {
                if w == last {
                    c.duration
                } else {
                    timing.time_at(spline.knots[w])
                }
            })
            .collect(),
    }
}

impl ExactSection {
    /// Times the section through `points` (from rest to rest) within `limits`.
    ///
    /// # Errors
    /// [`SectionProblem`] when the spline leaves the position limits or no solution is found.
    pub fn new(
        points: &[Joints],
        limits: &JointLimits,
        options: &SectionOptions,
    ) -> Result<(Self, SectionFigures), SectionProblem> {
        let (kept, which) = distinct(points);
        let (start, end) = (points[0], points[points.len() - 1]);
        if kept.len() < 2 {
            let section = Self {
                spline: None,
                timing: ParameterTiming::Optimal(Timeline::new(
                    &[0.0],
                    &convex::GridSolution::rest(),
                    false,
                )),
                passages: vec![0.0; points.len()],
                start,
                end,
                stretch: 1.0,
            };
            return Ok((section, SectionFigures::default()));
        }
        let spline = JointSpline::new(&kept).ok_or(SectionProblem::Unsolved)?;
        for i in 0..spline.intervals() {
            for j in 0..6 {
                let (lo, hi) = spline.interval_range(i, j);
                if lo < limits.lower[j] || hi > limits.upper[j] {
                    let k = which.iter().rposition(|&w| w == i).unwrap_or(0);
                    return Err(SectionProblem::LeavesLimits(k));
                }
            }
        }
        let grid = Grid::new(&spline, options.step, options.min_per_knot);
        let keep = 1.0 - options.margin;
        let bounds = Bounds {
            velocity: limits.max_velocity.map(|v| v * keep),
            acceleration: limits.max_acceleration.map(|a| a * keep),
        };
        let (plain, solved) = unlimited(&grid, &bounds, options)?;
        let mut figures = SectionFigures {
            grid_points: grid.s.len(),
            programs: usize::from(solved),
            iterations: plain.iterations,
            fallbacks: 0,
        };
        let jerk = (&bounds, &limits.max_jerk);
        let timing = timed(
            &spline,
            &grid,
            jerk,
            plain,
            options.jerk_margin,
            &mut figures,
        );
        let passages = passages(&timing, &spline, &grid, &which);
        let section = Self {
            spline: Some(spline),
            timing,
            passages,
            start,
            end,
            stretch: 1.0,
        };
        Ok((section, figures))
    }

    /// Runs the section `factor` (> 1) times slower: velocities shrink by the factor,
    /// accelerations by its square, jerks by its cube.
    pub fn slow_down(&mut self, factor: f64) {
        if factor.is_finite() && factor > 1.0 {
            self.stretch *= factor;
        }
    }

    /// How many times slower than its program the section runs.
    pub fn time_scale(&self) -> f64 {
        self.stretch
    }

    /// Duration `[s]`.
    pub fn duration(&self) -> f64 {
        self.stretch * self.timing.duration()
    }

    /// Position, velocity, acceleration and jerk at local time `t`.
    pub fn state(&self, t: f64) -> [Joints; 4] {
        let Some(spline) = &self.spline else {
            return [self.start, [0.0; 6], [0.0; 6], [0.0; 6]];
        };
        if t >= self.duration() {
            return [self.end, [0.0; 6], [0.0; 6], [0.0; 6]];
        }
        let k = self.stretch;
        let (s, sd, sdd, sddd) = self.timing.at(t / k);
        let (sd, sdd, sddd) = (sd / k, sdd / (k * k), sddd / (k * k * k));
        let [q, d1, d2, d3] = spline.eval(s);
        let mut out = [q, [0.0; 6], [0.0; 6], [0.0; 6]];
        for j in 0..6 {
            out[1][j] = d1[j] * sd;
            out[2][j] = d1[j] * sdd + d2[j] * sd * sd;
            out[3][j] = d1[j] * sddd + 3.0 * d2[j] * sd * sdd + d3[j] * sd * sd * sd;
        }
        out
    }
}

/// Sections one after the other, each from rest to rest.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactTrajectory {
    /// The sections.
    pub sections: Vec<ExactSection>,
    /// Start time of each section `[s]`.
    pub starts: Vec<f64>,
    /// The time `[s]` each waypoint is passed.
    pub waypoint_times: Vec<f64>,
}

impl ExactTrajectory {
    /// The trajectory of `sections` in order; each section's first point is the last of the
    /// one before (its passage is not repeated in the waypoint times).
    pub fn new(sections: Vec<ExactSection>) -> Self {
        let mut out = Self {
            sections,
            starts: Vec::new(),
            waypoint_times: Vec::new(),
        };
        out.update();
        out
    }

    /// Start times and waypoint times after a section changed.
    pub fn update(&mut self) {
        self.starts.clear();
        self.waypoint_times.clear();
        let mut acc = 0.0;
        for (i, sec) in self.sections.iter().enumerate() {
            self.starts.push(acc);
            let skip = usize::from(i > 0);
            self.waypoint_times.extend(
                sec.passages[skip..]
                    .iter()
                    .map(|p| acc + p * sec.time_scale()),
            );
            acc += sec.duration();
        }
    }

    /// Index of the section running at `t`.
    pub fn locate(&self, t: f64) -> usize {
        self.starts
            .partition_point(|&s| s <= t)
            .saturating_sub(1)
            .min(self.sections.len().saturating_sub(1))
    }
}

super::sections::timed_by_sections!(ExactTrajectory);

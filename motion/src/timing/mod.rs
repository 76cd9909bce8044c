//! Time parameterisation of a joint path.
//!
//! A [`JointPath`] (waypoints with stop flags) becomes a [`Trajectory`] that keeps every joint
//! within its position, velocity, acceleration and (optionally) jerk limits, starts and ends at
//! rest, stops exactly at every stop and passes every other waypoint within
//! [`TimingOptions::via_tolerance`].
//!
//! How: between stops the geometric path is straight joint-space segments with circular blends
//! ([`path::BlendedPath`]); the time-optimal profile along it under velocity and acceleration
//! limits comes from a grid reachability analysis ([`topp`], the TOPP-RA scheme). With jerk
//! limits, a section from one stop to the next is timed the best of three ways:
//! - one straight segment: the synchronised seven-segment S-curve ([`SCurve`]), time-optimal;
//! - points that turn gently (under 0.2 rad between chords, e.g. the IK points of a straight
//!   Cartesian line): a natural cubic spline through them ([`spline::JointSpline`], continuous
//!   curvature) with an S-curve of its parameter, the fastest whose joint velocities,
//!   accelerations and jerks stay within the limits on a fine grid; it passes every point;
//! - otherwise the time-optimal profile passed through a moving-average filter whose window
//!   bounds the jerk (adding the window to the duration), optionally at reduced accelerations
//!   ([`TimingOptions::filter_acceleration_scales`]). A via point that the filter would cut by
//!   more than the tolerance gets a tighter blend, and at last becomes a stop.
//!
//! A stop between two sections can afterwards be passed in motion: [`corner_overlap`] finds
//! how early the second may begin (its motion added to the end of the first) within the
//! limits and a caller's rule on the positions, and [`Trajectory::overlap_sections`] makes the
//! two one section ([`Section::overlapped`]).
//!
//! Exactly through the waypoints, time-optimally ([`optimal`], what `tamp retime` uses): a
//! natural C² spline through each stop-to-stop run ([`spline`]) on a grid ([`grid`]), timed
//! in `b = ṡ²`, `a = s̈` by the reachability analysis of the discrete problem ([`topp`], by
//! default) or a second-order cone program with Clarabel ([`convex`], [`TimingMethod`]), jerk
//! limits by sequential convex programming ([`jerk`]), `s(t)` by quintics between the grid's
//! nodes ([`timeline`]), the sections in [`exact`]; ranges and budgets in [`budget`].
//! [`retime_checked`] samples and validates what it returns (finite differences of the
//! positions included) and falls back (blended → exact, stops where a spline would leave the
//! position limits, slow-down) rather than return anything that breaks a limit; a caller
//! that checks for itself (the planner's timing stage) can use [`time_exact`] and sample the
//! [`exact::ExactTrajectory`] it returns (a [`Timed`]).
//!
//! ```
//! use motion::timing::{retime, JointLimits, JointPath, TimingOptions};
//! use motion::sample::Timed;
//! let path = JointPath::new(vec![[0.0; 6], [1.0, -0.5, 0.3, 0.0, 0.2, 0.0], [0.5; 6]]);
//! let timed = retime(&path, &robots::Robot::agilus().limits, &TimingOptions::default()).unwrap();
//! let samples = timed.trajectory.sample(0.004);
//! assert!(timed.trajectory.duration() > 0.5);
//! assert_eq!(samples.last().unwrap().velocities, [0.0; 6]);
//! ```

pub mod budget;
pub mod capped;
pub mod convex;
mod error;
pub mod exact;
pub mod grid;
mod ipm;
pub mod jerk;
mod limits;
pub mod optimal;
pub mod path;
mod scurve;
mod sections;
pub mod spline;
pub mod timeline;
pub mod topp;
mod trajectory;

pub use error::TimingError;
pub use exact::TimingMethod;
pub(crate) use limits::check_limits;
pub use limits::JointLimits;
pub use optimal::{retime_checked, time_exact, OptimalOptions, Retimed};
pub use scurve::SCurve;
pub use trajectory::{Section, Trajectory};

use crate::sample::Timed;
use crate::Joints;
use path::{BlendedPath, Piece};
use spline::JointSpline;

/// A geometric joint path: waypoints `[rad]` and which of them are stops.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointPath {
    /// The waypoints `[rad]`.
    pub waypoints: Vec<Joints>,
    /// For each waypoint, whether the robot stops there (first and last always do).
    pub stops: Vec<bool>,
}

impl JointPath {
    /// A path that stops only at its ends.
    pub fn new(waypoints: Vec<Joints>) -> Self {
        let n = waypoints.len();
        let stops = (0..n).map(|i| i == 0 || i + 1 == n).collect();
        Self { waypoints, stops }
    }

    /// A path with explicit stop flags (the first and last waypoints stop regardless).
    pub fn with_stops(waypoints: Vec<Joints>, stops: Vec<bool>) -> Self {
        Self { waypoints, stops }
    }

    /// Checks the path against `limits`: at least two waypoints, as many stop flags, finite
    /// values within the position limits.
    pub fn check(&self, limits: &JointLimits) -> Result<(), TimingError> {
        let n = self.waypoints.len();
        if n < 2 {
            return Err(TimingError::TooFewWaypoints { count: n });
        }
        if self.stops.len() != n {
            return Err(TimingError::StopCountMismatch {
                waypoints: n,
                stops: self.stops.len(),
            });
        }
        for (i, w) in self.waypoints.iter().enumerate() {
            for (j, &value) in w.iter().enumerate() {
                if !value.is_finite() {
                    return Err(TimingError::NonFiniteWaypoint {
                        waypoint: i,
                        joint: j,
                        value,
                    });
                }
                let (lower, upper) = (limits.lower[j], limits.upper[j]);
                if value < lower || value > upper {
                    return Err(TimingError::WaypointOutOfLimits {
                        waypoint: i,
                        joint: j,
                        value,
                        lower,
                        upper,
                        excess: if value < lower {
                            lower - value
                        } else {
                            value - upper
                        },
                    });
                }
            }
        }
        Ok(())
    }
}

/// Options of [`retime`].
#[derive(Debug, Clone, PartialEq)]
pub struct TimingOptions {
    /// How far `[rad]` (per joint) the trajectory may pass from a waypoint that is not a stop.
    pub via_tolerance: f64,
    /// Whether to keep the jerk within `max_jerk` (otherwise only velocity and acceleration).
    pub limit_jerk: bool,
    /// Largest grid step of the path parameter `[rad]` for the time-optimal profile.
    pub path_step: f64,
    /// Fraction of each velocity and acceleration limit held in reserve (0.002 = 0.2 %).
    pub limit_margin: f64,
    /// With the jerk limited: fractions (in (0, 1)) of the acceleration limits also tried for
    /// each section's time-optimal profile before the filter; the shortest filtered section
    /// wins. Empty (the default): the full limits only.
    pub filter_acceleration_scales: Vec<f64>,
    /// With the jerk limited: time a straight segment with an S-curve and gently turning
    /// points along a spline with an S-curve, where shorter (default); `false`: the filter
    /// everywhere.
    pub s_curves: bool,
}

impl Default for TimingOptions {
    fn default() -> Self {
        Self {
            via_tolerance: 0.01,
            limit_jerk: true,
            path_step: 0.02,
            limit_margin: 0.002,
            filter_acceleration_scales: Vec::new(),
            s_curves: true,
        }
    }
}

/// Figures of one [`retime`] call.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TimingStats {
    /// Number of stop-to-stop sections.
    pub sections: usize,
    /// Grid points of the time-optimal profiles, all sections together.
    pub grid_points: usize,
    /// Via points that had to become stops to keep the tolerance.
    pub vias_made_stops: usize,
    /// Section profiles computed (more than `sections` when via points needed compensation).
    pub builds: usize,
    /// Time-optimal duration without jerk limits `[s]` (the sum of the profiles).
    pub unfiltered_duration: f64,
    /// Wall-clock time spent `[s]`.
    pub solve_time: f64,
}

/// The result of [`retime`]: the trajectory and its figures.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPath {
    /// The timed trajectory.
    pub trajectory: Trajectory,
    /// Figures.
    pub stats: TimingStats,
}

struct Ctx<'a> {
    limits: &'a JointLimits,
    options: &'a TimingOptions,
    vmax: Joints,
    amax: Joints,
    made_stops: usize,
    builds: usize,
}

/// Largest turn between consecutive chords of a section for it to be tried along a spline
/// through its points `[rad]`: the spline then stays close to the polyline.
const SPLINE_MAX_TURN: f64 = 0.2;

/// Whether every turn between consecutive chords of `points` is below [`SPLINE_MAX_TURN`].
fn gently_turning(points: &[Joints]) -> bool {
    points.windows(3).all(|w| {
        let a: Joints = std::array::from_fn(|j| w[1][j] - w[0][j]);
        let b: Joints = std::array::from_fn(|j| w[2][j] - w[1][j]);
        let dot: f64 = (0..6).map(|j| a[j] * b[j]).sum();
        let na = a.iter().map(|v| v * v).sum::<f64>().sqrt();
        let nb = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        na > 1e-12 && nb > 1e-12 && (dot / (na * nb)).clamp(-1.0, 1.0).acos() < SPLINE_MAX_TURN
    })
}

/// Per-joint deviation `max_j |a_j − b_j|`.
fn deviation(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max)
}

/// Jerk-limiting window for a base section: the smallest tried window `τ` with
/// `max |q̈(t) − q̈(t−τ)| / τ ≤ J` on a 2 ms grid (plus 1 %).
fn filter_window(sec: &Section, jmax: &Joints) -> f64 {
    let tb = sec.profile.duration();
    let dt = 2e-3;
    let n = (tb / dt).ceil() as usize + 1;
    let acc: Vec<Joints> = (0..n).map(|k| sec.base(k as f64 * dt)[2]).collect();
    let need = |tau: f64| -> f64 {
        let m = (tau / dt).round() as usize;
        let mut worst: f64 = 0.0;
        for k in 0..n + m {
            let a = acc.get(k).copied().unwrap_or([0.0; 6]);
            let b = if k >= m {
                acc.get(k - m).copied().unwrap_or([0.0; 6])
            } else {
                [0.0; 6]
            };
            for j in 0..6 {
                worst = worst.max((a[j] - b[j]).abs() / jmax[j]);
            }
        }
        worst * 1.01
    };
    let mut range: f64 = 0.0;
    let mut tau: f64 = 0.0;
    for j in 0..6 {
        let lo = acc.iter().map(|a| a[j]).fold(0.0, f64::min);
        let hi = acc.iter().map(|a| a[j]).fold(0.0, f64::max);
        range = range.max((hi - lo) / jmax[j]);
        tau = tau.max(lo.abs().max(hi.abs()) / jmax[j]);
    }
    let safe = range * 1.01 + dt;
    if tau <= 0.0 {
        return 0.0;
    }
    for _ in 0..6 {
        let w = need(tau);
        if w <= tau {
            return tau;
        }
        tau = w.min(safe);
    }
    safe
}

impl Ctx<'_> {
    fn build(&mut self, points: &[Joints], devs: &[f64]) -> Section {
        self.builds += 1;
        let path = BlendedPath::new(points, devs);
        let step = self.options.path_step;
        let profile = topp::topp(&path, &self.vmax, &self.amax, step, 4);
        let smooth_ok = self.options.limit_jerk && self.options.s_curves;
        if let (
            true,
            [Piece::Line {
                direction, length, ..
            }],
        ) = (smooth_ok, path.pieces.as_slice())
        {
            // One straight segment: the synchronised S-curve is the time-optimal jerk-limited
            // motion, shorter than the filtered profile.
            let curve = self.straight(direction, *length);
            return Section::straight(path, profile, curve);
        }
        let smooth = if smooth_ok && points.len() >= 3 && gently_turning(points) {
            JointSpline::new(points).map(|sp| {
                let curve = self.spline_curve(&sp);
                (sp, curve)
            })
        } else {
            None
        };
        let base = Section::new(path, profile, 0.0);
        if !self.options.limit_jerk {
            return base;
        }
        let mut w = filter_window(&base, &self.limits.max_jerk);
        let mut best = base;
        // The window grows with the accelerations it smooths: a lower acceleration in the base
        // profile can give a shorter section (slower base, shorter window).
        // (Not needed where the spline is tried: it is the shorter there.)
        let scales: &[f64] = if smooth.is_some() {
            &[]
        } else {
            &self.options.filter_acceleration_scales
        };
        for &scale in scales {
            let amax = self.amax.map(|a| a * scale);
            let profile = topp::topp(&best.path, &self.vmax, &amax, step, 4);
            if profile.duration() >= best.profile.duration() + w {
                continue;
            }
            let candidate = Section::new(best.path.clone(), profile, 0.0);
            let cw = filter_window(&candidate, &self.limits.max_jerk);
            if candidate.profile.duration() + cw < best.profile.duration() + w {
                best = candidate;
                w = cw;
            }
        }
        match smooth {
            Some((sp, curve)) if curve.duration < best.profile.duration() + w => {
                Section::along_spline(best.path, best.profile, sp, curve)
            }
            _ => Section::new(best.path, best.profile, w),
        }
    }

    /// The fastest S-curve of the parameter of `spline` (speed, acceleration and jerk limits
    /// of the parameter all scaled by one factor, found by bisection) whose joint velocities,
    /// accelerations and jerks stay within the limits less the margin, checked on a grid of
    /// at least 150 points and 1 ms, with a further 2 % kept from the jerk limit between the
    /// checks.
    fn spline_curve(&self, spline: &JointSpline) -> SCurve {
        let keep_jerk = (1.0 - self.options.limit_margin) * 0.98;
        let jmax = self.limits.max_jerk.map(|j| j * keep_jerk);
        let search = exact::ScurveSearch {
            bound_samples: 64,
            min_checks: 150,
            max_checks: usize::MAX,
            bisections: 10,
        };
        exact::fastest_scurve(spline, [&self.vmax, &self.amax, &jmax], &search)
    }

    /// The jerk-limited profile over `length` `[rad]` along the unit `direction`, as fast as
    /// the most limiting joint allows (each limit less the margin).
    fn straight(&self, direction: &Joints, length: f64) -> SCurve {
        let keep = 1.0 - self.options.limit_margin;
        let (mut v, mut a, mut j) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
        for (k, d) in direction.iter().enumerate() {
            let d = d.abs();
            if d > 1e-12 {
                v = v.min(self.vmax[k] / d);
                a = a.min(self.amax[k] / d);
                j = j.min(keep * self.limits.max_jerk[k] / d);
            }
        }
        SCurve::new(length, v, a, j)
    }

    /// Closest approach of a section to each of its points: time, deviation and position.
    fn approach(&self, sec: &Section, points: &[Joints]) -> Vec<(f64, f64, Joints)> {
        let last = points.len() - 1;
        if sec.window <= 0.0 {
            // Without the filter the blend passes each point within its deviation (≤ the
            // tolerance): closest at the middle of the blend.
            return points
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let t = if i == last {
                        sec.duration()
                    } else {
                        sec.time_at_s(sec.mark(i))
                    };
                    (t, 0.0, *p)
                })
                .collect();
        }
        points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if i == 0 {
                    return (0.0, 0.0, *p);
                }
                if i == last {
                    return (sec.duration(), 0.0, *p);
                }
                let tb = sec.profile.time_at_s(sec.path.marks[i]);
                let w = sec.window;
                let probe = |t: f64| {
                    let q = sec.position(t);
                    (t, deviation(&q, p), q)
                };
                let mut best = probe(tb);
                // Coarse search over where the filter puts the passage, then a fine one.
                let scan = |best: &mut (f64, f64, Joints), t0: f64, t1: f64, step: f64| {
                    let steps = ((t1 - t0) / step).ceil().max(1.0) as usize;
                    for k in 0..=steps {
                        let c = probe(t0 + (t1 - t0) * k as f64 / steps as f64);
                        if c.1 < best.1 {
                            *best = c;
                        }
                    }
                };
                scan(&mut best, tb - 0.5 * w, tb + 1.5 * w, 4e-3);
                let t = best.0;
                scan(&mut best, t - 4e-3, t + 4e-3, 2e-4);
                best
            })
            .collect()
    }

    /// Times the run of points from one stop to the next; returns sections and, for each point,
    /// its passage time relative to the run's start.
    ///
    /// With the jerk filter, a via point the filtered trajectory misses is first compensated
    /// (the corner of the base path moved by the miss, a few rounds), then blended tighter,
    /// and at last made a stop.
    fn run(&mut self, points: &[Joints], devs: &mut [f64]) -> (Vec<Section>, Vec<f64>) {
        let tol = self.options.via_tolerance;
        let mut base = points.to_vec();
        let mut rounds = 0;
        loop {
            let sec = self.build(&base, devs);
            let approach = self.approach(&sec, points);
            let bad: Vec<usize> = (1..points.len().saturating_sub(1))
                .filter(|&i| approach[i].1 > tol)
                .collect();
            if bad.is_empty() {
                return (vec![sec], approach.into_iter().map(|a| a.0).collect());
            }
            if rounds < 6 {
                rounds += 1;
                for i in 1..points.len() - 1 {
                    if approach[i].1 > 0.5 * tol {
                        for j in 0..6 {
                            let shifted = base[i][j] + points[i][j] - approach[i].2[j];
                            base[i][j] = shifted.clamp(self.limits.lower[j], self.limits.upper[j]);
                        }
                    }
                }
                continue;
            }
            let mut split = None;
            for &k in &bad {
                if devs[k] > tol / 8.0 {
                    devs[k] *= 0.5;
                } else {
                    split = Some(k);
                    break;
                }
            }
            if let Some(k) = split {
                self.made_stops += 1;
                devs[k] = 0.0;
                let (mut a, mut ta) = self.run(&points[..=k], &mut devs[..=k]);
                let (b, tb) = self.run(&points[k..], &mut devs[k..]);
                let offset: f64 = a.iter().map(Section::duration).sum();
                a.extend(b);
                ta.extend(tb[1..].iter().map(|t| t + offset));
                return (a, ta);
            }
        }
    }
}

/// Whether `first` with `next` begun `overlap` `[s]` before it ends keeps `limits` (position,
/// and velocity, acceleration and jerk less `margin`, a fraction) and `accept` holds for the
/// positions, on a grid of `step` `[s]` over the overlap (elsewhere each section is as it was
/// timed). `hint`: where (the time since `next` began) the last check failed, tried first (a
/// failing check sets it), which makes most failing checks short.
#[allow(clippy::too_many_arguments)]
fn overlap_fits(
    first: &Section,
    next: &Section,
    limits: &JointLimits,
    margin: f64,
    overlap: f64,
    step: f64,
    accept: &mut dyn FnMut(&Joints) -> bool,
    hint: &mut Option<f64>,
) -> bool {
    // the sections themselves run at the limits less the margin: equal is within
    let keep = (1.0 - margin) * (1.0 + 1e-9);
    let end = first.duration();
    let begin = end - overlap;
    let origin = next.position(0.0);
    let n = ((overlap / step).ceil() as usize).max(1);
    let most = [
        limits.max_velocity,
        limits.max_acceleration,
        limits.max_jerk,
    ]
    .map(|m| m.map(|v| keep * v));
    let mut ok = |t: f64| {
        let a = first.state(t);
        let b = next.state(t - begin);
        let q: Joints = std::array::from_fn(|j| a[0][j] + b[0][j] - origin[j]);
        (0..6).all(|j| {
            q[j] >= limits.lower[j]
                && q[j] <= limits.upper[j]
                && (a[1][j] + b[1][j]).abs() <= most[0][j]
                && (a[2][j] + b[2][j]).abs() <= most[1][j]
                && (a[3][j] + b[3][j]).abs() <= most[2][j]
        }) && accept(&q)
    };
    if let Some(h) = *hint {
        if h <= overlap && !ok(begin + h) {
            return false;
        }
    }
    match (0..=n)
        .map(|k| overlap * k as f64 / n as f64)
        .find(|&since| !ok(begin + since))
    {
        Some(since) => {
            *hint = Some(since);
            false
        }
        None => true,
    }
}

/// Step `[s]` of the scan for the largest overlap in [`rough_corner_overlap`].
const OVERLAP_SCAN: f64 = 1e-2;

/// The largest overlap `[s]` (at most `max_overlap` and the shorter section's duration) with
/// which `next` (starting at rest where `first` ends at rest) may begin before `first` ends,
/// so that the two run as one section through a smooth corner ([`Section::overlapped`]): the
/// summed motion keeps the position limits and the velocity, acceleration and jerk limits less
/// `margin` (a fraction, as [`TimingOptions::limit_margin`]), and `accept` (e.g. a clearance
/// rule) holds for every position of the overlap. 0 when no overlap fits. Deterministic.
/// [`rough_corner_overlap`] and then [`confirm_corner_overlap`].
pub fn corner_overlap(
    first: &Section,
    next: &Section,
    limits: &JointLimits,
    margin: f64,
    max_overlap: f64,
    accept: &mut dyn FnMut(&Joints) -> bool,
) -> f64 {
    let rough = rough_corner_overlap(first, next, limits, margin, max_overlap, accept);
    confirm_corner_overlap(first, next, limits, margin, rough, accept)
}

/// [`corner_overlap`] checked on a 1 ms grid only: to compare candidates before confirming
/// the one chosen with [`confirm_corner_overlap`].
///
/// The overlaps that fit need not form one interval: a short overlap adds the jerk ramps at
/// the end of `first` and at the start of `next`, a longer one lets the ramp of `next` end
/// before that of `first` begins. So the overlaps are scanned downwards from the largest in
/// 10 ms steps, and the first that fits is refined by bisection towards the next step.
pub fn rough_corner_overlap(
    first: &Section,
    next: &Section,
    limits: &JointLimits,
    margin: f64,
    max_overlap: f64,
    accept: &mut dyn FnMut(&Joints) -> bool,
) -> f64 {
    let most = max_overlap.min(first.duration()).min(next.duration());
    if most.is_nan() || most <= 0.0 {
        return 0.0;
    }
    let mut hint = None;
    let mut fits = |o: f64, accept: &mut dyn FnMut(&Joints) -> bool| {
        overlap_fits(first, next, limits, margin, o, 1e-3, accept, &mut hint)
    };
    let steps = (most / OVERLAP_SCAN).ceil() as usize;
    let Some(k) = (0..steps).find(|&k| fits(most - k as f64 * OVERLAP_SCAN, accept)) else {
        return 0.0;
    };
    let mut lo = most - k as f64 * OVERLAP_SCAN;
    if k > 0 {
        let mut hi = lo + OVERLAP_SCAN;
        for _ in 0..6 {
            let mid = 0.5 * (lo + hi);
            if fits(mid, accept) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }
    lo
}

/// `overlap` (from [`rough_corner_overlap`]) checked again on a 0.25 ms grid as
/// [`corner_overlap`] asks, 1 ms less at a time where that check fails (at most 8 times): the
/// overlap that passes, or 0.
pub fn confirm_corner_overlap(
    first: &Section,
    next: &Section,
    limits: &JointLimits,
    margin: f64,
    overlap: f64,
    accept: &mut dyn FnMut(&Joints) -> bool,
) -> f64 {
    let mut hint = None;
    let mut lo = overlap.min(first.duration()).min(next.duration());
    for _ in 0..8 {
        if lo.is_nan() || lo <= 1e-4 {
            break;
        }
        if overlap_fits(first, next, limits, margin, lo, 2.5e-4, accept, &mut hint) {
            return lo;
        }
        lo -= 1e-3;
    }
    0.0
}

/// Times `path` within `limits`.
///
/// # Errors
/// [`TimingError`] for a path with fewer than two waypoints, mismatched stop flags, non-finite
/// values or waypoints outside the position limits, for invalid limits and for invalid options.
pub fn retime(
    path: &JointPath,
    limits: &JointLimits,
    options: &TimingOptions,
) -> Result<TimedPath, TimingError> {
    let clock = std::time::Instant::now();
    check_limits(limits, options.limit_jerk)?;
    path.check(limits)?;
    if !(options.via_tolerance >= 0.0 && options.via_tolerance.is_finite()) {
        return Err(TimingError::InvalidOption {
            name: "via_tolerance",
            value: options.via_tolerance,
            expected: "finite, ≥ 0 rad",
        });
    }
    if !(options.path_step > 0.0 && options.path_step.is_finite()) {
        return Err(TimingError::InvalidOption {
            name: "path_step",
            value: options.path_step,
            expected: "finite, > 0 rad",
        });
    }
    if !(0.0..0.5).contains(&options.limit_margin) {
        return Err(TimingError::InvalidOption {
            name: "limit_margin",
            value: options.limit_margin,
            expected: "in [0, 0.5)",
        });
    }
    if let Some(&scale) = options
        .filter_acceleration_scales
        .iter()
        .find(|s| !(**s > 0.0 && **s < 1.0))
    {
        return Err(TimingError::InvalidOption {
            name: "filter_acceleration_scales",
            value: scale,
            expected: "each in (0, 1)",
        });
    }
    let keep = 1.0 - options.limit_margin;
    let mut ctx = Ctx {
        limits,
        options,
        vmax: limits.max_velocity.map(|v| v * keep),
        amax: limits.max_acceleration.map(|a| a * keep),
        made_stops: 0,
        builds: 0,
    };
    let n = path.waypoints.len();
    let first_dev = if options.limit_jerk { 0.5 } else { 1.0 } * options.via_tolerance;
    let mut sections = Vec::new();
    let mut times = vec![0.0];
    let mut begin = 0;
    let mut offset = 0.0;
    for end in 1..n {
        if !(path.stops[end] || end + 1 == n) {
            continue;
        }
        let points = &path.waypoints[begin..=end];
        let mut devs: Vec<f64> = (0..points.len())
            .map(|i| {
                if i == 0 || i + 1 == points.len() {
                    0.0
                } else {
                    first_dev
                }
            })
            .collect();
        let (secs, t) = ctx.run(points, &mut devs);
        times.extend(t[1..].iter().map(|x| x + offset));
        offset += secs.iter().map(Section::duration).sum::<f64>();
        sections.extend(secs);
        begin = end;
    }
    let mut starts = Vec::with_capacity(sections.len());
    let mut acc = 0.0;
    for s in &sections {
        starts.push(acc);
        acc += s.duration();
    }
    let stats = TimingStats {
        sections: sections.len(),
        grid_points: sections.iter().map(|s| s.profile.s.len()).sum(),
        vias_made_stops: ctx.made_stops,
        builds: ctx.builds,
        unfiltered_duration: sections.iter().map(|s| s.profile.duration()).sum(),
        solve_time: 0.0,
    };
    let trajectory = Trajectory {
        sections,
        starts,
        waypoint_times: times,
    };
    let mut out = TimedPath { trajectory, stats };
    out.stats.solve_time = clock.elapsed().as_secs_f64();
    debug_assert!(out.trajectory.duration() >= 0.0);
    Ok(out)
}

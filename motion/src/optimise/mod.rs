//! QP trajectory optimisation with Clarabel.
//!
//! The variables are the control points of a uniform cubic B-spline in time
//! ([`SplineTrajectory`]). The objective is smoothness (squared acceleration and jerk, scaled by
//! the limits); hard constraints are rest at start and end, rest exactly at every stop, every
//! other waypoint within the tolerance at the time the timing layer passes it, and position,
//! velocity, acceleration and jerk limits as linear inequalities on the control points (exact
//! by the convex-hull property). The duration is searched for by bisection between the
//! time-optimal duration without jerk limits and the jerk-limited timing's, to within
//! [`OptimiseOptions::duration_tolerance`]. Collision avoidance: linearised signed-distance
//! constraints from a [`SignedDistance`] callback at every check time where the clearance is
//! short, in a sequential convex loop with a trust region, until the trajectory keeps the
//! clearance at the checking resolution.

// Joint-indexed loops mirror the formulas (q_j, c_{k,j}) and stay.
#![allow(clippy::needless_range_loop)]

mod spline;
mod world_distance;

pub use spline::{basis, SplineTrajectory};
pub use world_distance::WorldDistance;

use crate::sample::Timed;
use crate::timing::{retime, JointLimits, JointPath, TimingError, TimingOptions};
use crate::Joints;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// A signed distance with its gradient in joint space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceGradient {
    /// Signed distance `[m]` (negative: penetration).
    pub distance: f64,
    /// `∂distance/∂q` `[m/rad]`.
    pub gradient: Joints,
}

/// What the optimiser and the validation need from a collision world: for a configuration,
/// the signed distances that matter (e.g. one per body pair within some range) with their
/// joint-space gradients.
pub trait SignedDistance {
    /// Appends to `out` the signed distances at `q` with their gradients.
    fn signed_distances(&self, q: &Joints, out: &mut Vec<DistanceGradient>);
}

/// A ball in joint space, `|q − centre| − radius` (in rad, standing in for metres): the
/// simplest analytic [`SignedDistance`], for tests, benches and examples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSpaceBall {
    /// Centre `[rad]`.
    pub centre: Joints,
    /// Radius `[rad]`.
    pub radius: f64,
}

impl SignedDistance for JointSpaceBall {
    fn signed_distances(&self, q: &Joints, out: &mut Vec<DistanceGradient>) {
        let d: Joints = std::array::from_fn(|j| q[j] - self.centre[j]);
        let n = d.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
        out.push(DistanceGradient {
            distance: n - self.radius,
            gradient: d.map(|x| x / n),
        });
    }
}

/// Options of [`optimise`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimiseOptions {
    /// Spline intervals per second of the first timing `[1/s]` (their number stays fixed during
    /// the duration search).
    pub intervals_per_second: f64,
    /// Fewest spline intervals.
    pub min_intervals: usize,
    /// How far `[rad]` (per joint) the trajectory may pass from a waypoint that is not a stop.
    pub via_tolerance: f64,
    /// Weight of the squared jerk relative to the squared acceleration `[s²]`.
    pub jerk_weight: f64,
    /// Signed distance to keep `[m]`.
    pub clearance: f64,
    /// Distances below `clearance + activation` `[m]` get a linearised constraint.
    pub activation: f64,
    /// Largest number of sequential convex iterations.
    pub max_iterations: usize,
    /// Initial trust region: largest change of a control point per iteration `[rad]`.
    pub trust_region: f64,
    /// Relative accuracy of the duration search (0.01 = 1 %).
    pub duration_tolerance: f64,
    /// Collision checks per spline interval.
    pub checks_per_interval: usize,
    /// Weight `[1/m]` of the ℓ1 penalty on the slack of each linearised clearance constraint
    /// (against a smoothness objective of the order of the duration): the linearisations of
    /// a seed through a thin obstacle contradict each other, the slacks keep the program
    /// feasible and the penalty drives them to 0 where the constraints agree.
    pub clearance_penalty: f64,
}

impl Default for OptimiseOptions {
    fn default() -> Self {
        Self {
            intervals_per_second: 8.0,
            min_intervals: 8,
            via_tolerance: 0.01,
            jerk_weight: 1e-3,
            clearance: 0.01,
            activation: 0.05,
            max_iterations: 10,
            trust_region: 0.5,
            duration_tolerance: 0.01,
            checks_per_interval: 4,
            clearance_penalty: 1e4,
        }
    }
}

/// How an optimisation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[non_exhaustive]
pub enum OptimiseStatus {
    /// Within every limit and (if a callback was given) the clearance at every check.
    Converged,
    /// Within every limit, but the clearance is not kept after the last iteration.
    CollisionRemains,
    /// No duration tried gave a feasible problem.
    Infeasible,
}

/// Why [`optimise`] could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptimiseError {
    /// The path or limits are invalid.
    #[error("invalid path or limits")]
    Timing(#[from] TimingError),
    /// The solver could not be set up.
    #[error("solver setup failed: {reason}")]
    Solver {
        /// The solver's message.
        reason: String,
    },
}

/// The result of [`optimise`].
#[derive(Debug, Clone, PartialEq)]
pub struct Optimised {
    /// The optimised trajectory.
    pub trajectory: SplineTrajectory,
    /// How it ended.
    pub status: OptimiseStatus,
    /// Duration of the jerk-limited timing that seeded the search `[s]`.
    pub seed_duration: f64,
    /// Number of QP solves.
    pub solves: usize,
    /// Sequential convex iterations with collision constraints.
    pub iterations: usize,
    /// Programs of those iterations the solver found infeasible.
    pub infeasible: usize,
    /// Smallest signed distance at the checks `[m]` (if a callback was given).
    pub min_distance: Option<f64>,
    /// Wall-clock time `[s]`.
    pub solve_time: f64,
}

/// Sparse rows `A x ≤ b` (or `= b`) in triplet form.
#[derive(Default)]
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    fn push(&mut self, coefs: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        for &(c, v) in coefs {
            self.i.push(r);
            self.j.push(c);
            self.v.push(v);
        }
        self.b.push(rhs);
    }
    /// `lo ≤ a·x ≤ hi` as two rows.
    fn range(&mut self, coefs: &[(usize, f64)], lo: f64, hi: f64) {
        self.push(coefs, hi);
        let neg: Vec<(usize, f64)> = coefs.iter().map(|&(c, v)| (c, -v)).collect();
        self.push(&neg, -lo);
    }
}

/// A linearised clearance constraint at one time: `d + g·(p(t) − p0) ≥ clearance`.
struct Linearised {
    time: f64,
    distance: f64,
    gradient: Joints,
    at: Joints,
}

struct Problem<'a> {
    path: &'a JointPath,
    limits: &'a JointLimits,
    /// Waypoint passage times as fractions of the duration.
    fractions: Vec<f64>,
    intervals: usize,
    options: &'a OptimiseOptions,
}

const DIFF: [&[f64]; 3] = [&[-1.0, 1.0], &[1.0, -2.0, 1.0], &[-1.0, 3.0, -3.0, 1.0]];

impl Problem<'_> {
    fn var(k: usize, j: usize) -> usize {
        6 * k + j
    }

    /// Number of control points.
    fn points(&self) -> usize {
        self.intervals + 3
    }

    /// The objective `Σ h (a/A)² + w Σ h (j/A)²` as `½ xᵀPx` (P upper triangular) over `n`
    /// variables, and the linear term: the ℓ1 penalty on the slacks after the control points.
    fn objective(&self, h: f64, n: usize) -> (CscMatrix<f64>, Vec<f64>) {
        let m = self.points();
        let l = self.limits;
        let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..6 {
            let terms = [
                (DIFF[1], (h.sqrt() / (h * h * l.max_acceleration[j]))),
                (
                    DIFF[2],
                    (self.options.jerk_weight * h).sqrt() / (h * h * h * l.max_acceleration[j]),
                ),
            ];
            for (d, scale) in terms {
                for k in 0..=(m - d.len()) {
                    for (a, wa) in d.iter().enumerate() {
                        for (b, wb) in d.iter().enumerate().skip(a) {
                            let f = 2.0;
                            pi.push(Self::var(k + a, j));
                            pj.push(Self::var(k + b, j));
                            pv.push(f * wa * wb * scale * scale);
                        }
                    }
                }
            }
        }
        let p = CscMatrix::new_from_triplets(n, n, pi, pj, pv);
        let mut q = vec![0.0; n];
        for slack in q.iter_mut().skip(6 * m) {
            *slack = self.options.clearance_penalty;
        }
        (p, q)
    }

    /// Rest at the ends and at stops (three equal control points at the waypoint, equalities),
    /// every other waypoint within the via tolerance at its passage time.
    fn waypoint_rows(&self, duration: f64, h: f64, eq: &mut Rows, ineq: &mut Rows) {
        let k_int = self.intervals;
        let m = self.points();
        let nw = self.path.waypoints.len();
        for (w, wp) in self.path.waypoints.iter().enumerate() {
            let stop = w == 0 || w + 1 == nw || self.path.stops[w];
            let t = self.fractions[w] * duration;
            if stop {
                let knot = if w == 0 {
                    0
                } else if w + 1 == nw {
                    k_int
                } else {
                    ((t / h).round() as usize).clamp(1, k_int - 1)
                };
                for c in knot..knot + 3 {
                    for j in 0..6 {
                        eq.push(&[(Self::var(c, j), 1.0)], wp[j]);
                    }
                }
            } else {
                let traj = SplineTrajectory {
                    control: vec![[0.0; 6]; m],
                    spacing: h,
                };
                let (i, u) = traj.locate(t);
                let b = basis(u)[0];
                let tol = self.options.via_tolerance;
                for j in 0..6 {
                    let coefs: Vec<(usize, f64)> =
                        (0..4).map(|r| (Self::var(i + r, j), b[r])).collect();
                    ineq.range(&coefs, wp[j] - tol, wp[j] + tol);
                }
            }
        }
    }

    /// The limits on the control points and their differences (position, velocity,
    /// acceleration, jerk), kept a hair inside so that the solver's tolerance never shows.
    fn limit_rows(&self, h: f64, ineq: &mut Rows) {
        let m = self.points();
        let l = self.limits;
        let keep = 1.0 - 1e-4;
        for j in 0..6 {
            for k in 0..m {
                ineq.range(&[(Self::var(k, j), 1.0)], l.lower[j], l.upper[j]);
            }
            let bounds = [
                (keep * l.max_velocity[j], h),
                (keep * l.max_acceleration[j], h * h),
                (keep * l.max_jerk[j], h * h * h),
            ];
            for (d, (bound, hp)) in DIFF.iter().zip(bounds) {
                for k in 0..=(m - d.len()) {
                    // Scaled to |·| ≤ 1 so that the rows are of one size for the solver.
                    let coefs: Vec<(usize, f64)> = d
                        .iter()
                        .enumerate()
                        .map(|(r, w)| (Self::var(k + r, j), *w / (bound * hp)))
                        .collect();
                    ineq.range(&coefs, -1.0, 1.0);
                }
            }
        }
    }

    /// The linearised clearance rows `d + g·(p − p0) + σ ≥ clearance`, `σ ≥ 0` (never
    /// contradictory; `σ > 0` costs), and the trust region around `trust`'s control points.
    fn clearance_rows(
        &self,
        h: f64,
        collisions: &[Linearised],
        trust: Option<(&[Joints], f64)>,
        ineq: &mut Rows,
    ) {
        let m = self.points();
        let probe = SplineTrajectory {
            control: vec![[0.0; 6]; m],
            spacing: h,
        };
        for (ci, c) in collisions.iter().enumerate() {
            let (i, u) = probe.locate(c.time);
            let b = basis(u)[0];
            let mut coefs = Vec::with_capacity(24);
            for r in 0..4 {
                for j in 0..6 {
                    coefs.push((Self::var(i + r, j), -c.gradient[j] * b[r]));
                }
            }
            let gp: f64 = (0..6).map(|j| c.gradient[j] * c.at[j]).sum();
            let slack = 6 * m + ci;
            coefs.push((slack, -1.0));
            ineq.push(&coefs, c.distance - gp - self.options.clearance);
            ineq.push(&[(slack, -1.0)], 0.0);
        }
        if let Some((prev, radius)) = trust {
            for (k, cp) in prev.iter().enumerate() {
                for j in 0..6 {
                    ineq.range(&[(Self::var(k, j), 1.0)], cp[j] - radius, cp[j] + radius);
                }
            }
        }
    }

    /// Solves at `duration`; `None` when infeasible.
    fn solve(
        &self,
        duration: f64,
        collisions: &[Linearised],
        trust: Option<(&[Joints], f64)>,
    ) -> Result<Option<SplineTrajectory>, OptimiseError> {
        let m = self.points();
        // the control points, then one slack per linearised clearance row (the ℓ1 penalty)
        let n = 6 * m + collisions.len();
        let h = duration / self.intervals as f64;
        let (p, q) = self.objective(h, n);
        let mut eq = Rows::default();
        let mut ineq = Rows::default();
        self.waypoint_rows(duration, h, &mut eq, &mut ineq);
        self.limit_rows(h, &mut ineq);
        self.clearance_rows(h, collisions, trust, &mut ineq);
        let Some(x) = solve_qp(&p, &q, eq, ineq, n)? else {
            return Ok(None);
        };
        let control = (0..m)
            .map(|k| std::array::from_fn(|j| x[Self::var(k, j)]))
            .collect();
        Ok(Some(SplineTrajectory {
            control,
            spacing: h,
        }))
    }
}

/// Solves `min ½ xᵀPx + qᵀx` subject to the equalities `eq` and the inequalities `ineq` over
/// `n` variables: the solution, or `None` when the solver finds none.
fn solve_qp(
    p: &CscMatrix<f64>,
    q: &[f64],
    eq: Rows,
    ineq: Rows,
    n: usize,
) -> Result<Option<Vec<f64>>, OptimiseError> {
    let (n_eq, n_in) = (eq.b.len(), ineq.b.len());
    let mut ai = eq.i;
    ai.extend(ineq.i.iter().map(|r| r + n_eq));
    let mut aj = eq.j;
    aj.extend(ineq.j);
    let mut av = eq.v;
    av.extend(ineq.v);
    let mut b = eq.b;
    b.extend(ineq.b);
    let a = CscMatrix::new_from_triplets(n_eq + n_in, n, ai, aj, av);
    let cones = [
        SupportedConeT::ZeroConeT(n_eq),
        SupportedConeT::NonnegativeConeT(n_in),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        // Feasibility tight (the limits), optimality loose: a smoothness objective
        // within 0.01 % of its optimum is as smooth.
        .tol_gap_abs(1e-4)
        .tol_gap_rel(1e-4)
        .tol_feas(1e-6)
        .build()
        .map_err(|e| OptimiseError::Solver {
            reason: format!("{e:?}"),
        })?;
    let mut solver =
        DefaultSolver::new(p, q, &a, &b, &cones, settings).map_err(|e| OptimiseError::Solver {
            reason: format!("{e:?}"),
        })?;
    solver.solve();
    Ok(match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x.clone()),
        _ => None,
    })
}

/// Optimises `path` within `limits`, keeping the clearance through `world` if given.
///
/// # Errors
/// [`OptimiseError::Timing`] for an invalid path or limits (see [`retime`]);
/// [`OptimiseError::Solver`] if the solver rejects the problem data.
pub fn optimise(
    path: &JointPath,
    limits: &JointLimits,
    world: Option<&dyn SignedDistance>,
    options: &OptimiseOptions,
) -> Result<Optimised, OptimiseError> {
    let clock = std::time::Instant::now();
    // The seed is the filtered timing (one profile shape throughout, like the B-spline's).
    let timing = TimingOptions {
        via_tolerance: options.via_tolerance,
        s_curves: false,
        ..TimingOptions::default()
    };
    let timed = retime(path, limits, &timing)?;
    let seed = timed.trajectory.duration();
    let fractions: Vec<f64> = timed
        .trajectory
        .waypoint_times
        .iter()
        .map(|t| (t / seed).clamp(0.0, 1.0))
        .collect();
    let intervals =
        ((seed * options.intervals_per_second).ceil() as usize).max(options.min_intervals);
    let problem = Problem {
        path,
        limits,
        fractions,
        intervals,
        options,
    };
    let mut solves = 0;
    let floor = timed.stats.unfiltered_duration;
    let Some((duration, best)) = shortest_duration(&problem, seed, floor, &mut solves)? else {
        return Ok(Optimised {
            trajectory: SplineTrajectory {
                control: Vec::new(),
                spacing: 0.0,
            },
            status: OptimiseStatus::Infeasible,
            seed_duration: seed,
            solves,
            iterations: 0,
            infeasible: 0,
            min_distance: None,
            solve_time: clock.elapsed().as_secs_f64(),
        });
    };
    let mut result = Optimised {
        trajectory: best,
        status: OptimiseStatus::Converged,
        seed_duration: seed,
        solves,
        iterations: 0,
        infeasible: 0,
        min_distance: None,
        solve_time: 0.0,
    };
    if let Some(world) = world {
        keep_clearance(&problem, world, duration, &mut result)?;
    }
    result.solve_time = clock.elapsed().as_secs_f64();
    Ok(result)
}

/// The duration search without collision constraints: the seed's duration is usually
/// feasible (grown by 10 % up to eight times if not), then bisected down towards the
/// unfiltered timing's `floor` to within the duration tolerance. The duration and its
/// trajectory, or `None` when no duration tried is feasible; `solves` counts the programs.
fn shortest_duration(
    problem: &Problem,
    seed: f64,
    floor: f64,
    solves: &mut usize,
) -> Result<Option<(f64, SplineTrajectory)>, OptimiseError> {
    let mut hi = seed;
    let mut best = None;
    for _ in 0..8 {
        *solves += 1;
        if let Some(t) = problem.solve(hi, &[], None)? {
            best = Some(t);
            break;
        }
        hi *= 1.1;
    }
    let Some(mut best) = best else {
        return Ok(None);
    };
    let mut lo = floor.min(hi) * 0.97;
    while hi - lo > problem.options.duration_tolerance * hi {
        let mid = 0.5 * (lo + hi);
        *solves += 1;
        match problem.solve(mid, &[], None)? {
            Some(t) => {
                hi = mid;
                best = t;
            }
            None => lo = mid,
        }
    }
    Ok(Some((hi, best)))
}

/// The signed distances at `q` below the clearance plus the activation range.
fn near_distances(
    world: &dyn SignedDistance,
    options: &OptimiseOptions,
    q: &Joints,
    distances: &mut Vec<DistanceGradient>,
) -> Vec<DistanceGradient> {
    distances.clear();
    world.signed_distances(q, distances);
    distances
        .iter()
        .filter(|d| d.distance < options.clearance + options.activation)
        .copied()
        .collect()
}

/// The check of a trajectory: the smallest distance, and at each check time with short
/// distances the configuration and those distances.
type Checked = (f64, Vec<(f64, Joints, Vec<DistanceGradient>)>);

/// Checks `trajectory` of `duration` at `checks + 1` equally spaced times ([`Checked`]).
fn check_clearance(
    world: &dyn SignedDistance,
    options: &OptimiseOptions,
    trajectory: &SplineTrajectory,
    duration: f64,
    checks: usize,
) -> Checked {
    let mut distances = Vec::new();
    let mut worst = f64::INFINITY;
    let mut short = Vec::new();
    for c in 0..=checks {
        let t = duration * c as f64 / checks as f64;
        let q = trajectory.sample_at(t).positions;
        let near = near_distances(world, options, &q, &mut distances);
        worst = distances.iter().fold(worst, |w, d| w.min(d.distance));
        if !near.is_empty() {
            short.push((t, q, near));
        }
    }
    (worst, short)
}

/// The linearised clearance constraints at every active time (short now, or at an earlier
/// iteration: evaluated again on `trajectory`).
fn linearise(
    world: &dyn SignedDistance,
    options: &OptimiseOptions,
    trajectory: &SplineTrajectory,
    active_times: &[f64],
    short: &[(f64, Joints, Vec<DistanceGradient>)],
) -> Vec<Linearised> {
    let mut distances = Vec::new();
    let mut lin = Vec::new();
    for &t in active_times {
        let (q, near) = match short.iter().find(|(s, _, _)| (s - t).abs() < 1e-12) {
            Some((_, q, near)) => (*q, near.clone()),
            None => {
                let q = trajectory.sample_at(t).positions;
                (q, near_distances(world, options, &q, &mut distances))
            }
        };
        for d in near {
            lin.push(Linearised {
                time: t,
                distance: d.distance,
                gradient: d.gradient,
                at: q,
            });
        }
    }
    lin
}

/// The sequential convex loop for the clearance, from `result`'s trajectory at `duration`:
/// check, linearise the short distances, solve within the trust region (grown after a
/// solution, halved after an infeasible program; below 1 mrad the move gets 5 % more time and
/// the trust region starts over), until the clearance is kept or the iterations run out.
fn keep_clearance(
    problem: &Problem,
    world: &dyn SignedDistance,
    mut duration: f64,
    result: &mut Optimised,
) -> Result<(), OptimiseError> {
    let options = problem.options;
    let intervals = problem.intervals;
    let mut radius = options.trust_region;
    let checks = options.checks_per_interval.max(1) * intervals;
    result.status = OptimiseStatus::CollisionRemains;
    let mut active_times: Vec<f64> = Vec::new();
    loop {
        let (worst, short) = check_clearance(world, options, &result.trajectory, duration, checks);
        result.min_distance = Some(worst);
        if worst >= options.clearance {
            result.status = OptimiseStatus::Converged;
            return Ok(());
        }
        if result.iterations >= options.max_iterations {
            return Ok(());
        }
        result.iterations += 1;
        for (t, _, _) in &short {
            if !active_times.iter().any(|a| (a - t).abs() < 1e-12) {
                active_times.push(*t);
            }
        }
        let lin = linearise(world, options, &result.trajectory, &active_times, &short);
        result.solves += 1;
        match problem.solve(duration, &lin, Some((&result.trajectory.control, radius)))? {
            Some(t) => {
                result.trajectory = t;
                radius = (radius * 1.5).min(options.trust_region * 4.0);
            }
            None => {
                result.infeasible += 1;
                radius *= 0.5;
                if radius < 1e-3 {
                    // Give the move more time and start over from the trust region.
                    duration *= 1.05;
                    radius = options.trust_region;
                    result.trajectory = SplineTrajectory {
                        control: result.trajectory.control.clone(),
                        spacing: duration / intervals as f64,
                    };
                }
            }
        }
    }
}

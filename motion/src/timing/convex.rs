//! Time-optimal parameterisation along a [`Grid`] as a second-order cone program, solved with
//! Clarabel (Verscheure et al. 2009, "Time-optimal path tracking for robots: a convex
//! optimization approach").
//!
//! Variables on the grid `s_0 … s_N`: `b_i = ṡ²` at each node, the path acceleration `a = s̈`
//! and, for the travel time, `c_i ≤ √b_i` and `d_i ≥ 1 / (c_i + c_{i+1})` (two rotated cones
//! each, written as standard ones); the objective `Σ 2 Δs_i d_i` is the time. With the joint
//! velocity `q' ṡ` and acceleration `q' s̈ + q'' ṡ²` both limits are linear in `(a, b)`:
//! `b_i ≤ (v_j / q'_j)²` and `|q'_j a + q''_j b| ≤ A_j`. Without a jerk limit `a` is constant
//! on each interval (`b_{i+1} − b_i = 2 Δs a_i`, the bang-bang optimum) and the acceleration is
//! bounded at both ends of each interval. With a jerk limit `a` is a node value, linear in `s`
//! between nodes (`b_{i+1} − b_i = Δs (a_i + a_{i+1})`, so `s̈` is continuous), zero at both
//! ends, and the joint jerk `ṡ (q' a' + 3 q'' a + q''' b)` (`a' = da/ds`) keeps its limit `J`
//! where `|q' a' + 3 q'' a + q''' b| ≤ J / √b`, made linear (and conservative, `J / √b` being
//! convex) by the tangent of `J / √b` at a reference `ṡ̄` (the caller's, see [`super::jerk`]).

// Joint-indexed loops mirror the formulas (q'_j, A_j) and stay.
#![allow(clippy::needless_range_loop)]

use super::grid::Grid;
use super::ipm::{self, RowSet};
use crate::Joints;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// The limits the program keeps (already reduced by any margin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Joint speeds `[rad/s]`.
    pub velocity: Joints,
    /// Joint accelerations `[rad/s²]`.
    pub acceleration: Joints,
}

/// A jerk limit with the path speed its rows are linearised at: `jerk` `[rad/s³]` per joint
/// and, per node, the reference `ṡ̄` (the tangent of `J / √b` at `b = ṡ̄²`).
#[derive(Debug, Clone, Copy)]
pub struct JerkBound<'a> {
    /// Joint jerks `[rad/s³]`.
    pub jerk: Joints,
    /// Reference path speed at each node `[rad/s]`.
    pub speed: &'a [f64],
}

/// The solution on the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSolution {
    /// `ṡ²` at each node.
    pub b: Vec<f64>,
    /// `s̈` per interval (without jerk limit) or per node (with one).
    pub a: Vec<f64>,
    /// The program's travel time `[s]`.
    pub time: f64,
    /// Interior-point iterations.
    pub iterations: u32,
}

impl GridSolution {
    /// The solution on a grid of one node: at rest.
    pub fn rest() -> Self {
        Self {
            b: vec![0.0],
            a: Vec::new(),
            time: 0.0,
            iterations: 0,
        }
    }
}

/// Sparse rows in triplet form, grouped by cone.
#[derive(Default)]
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    /// Room for `rows` rows of about `width` entries.
    fn with_capacity(rows: usize, width: usize) -> Self {
        Self {
            i: Vec::with_capacity(rows * width),
            j: Vec::with_capacity(rows * width),
            v: Vec::with_capacity(rows * width),
            b: Vec::with_capacity(rows),
        }
    }

    /// The row `Σ coef·x + s = rhs`.
    fn push(&mut self, coefs: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        let first = self.v.len();
        for &(c, v) in coefs {
            // one entry per column (the jerk rows name a node's `a` twice)
            match (first..self.v.len()).find(|&k| self.j[k] == c) {
                Some(k) => self.v[k] += v,
                None if v != 0.0 => {
                    self.i.push(r);
                    self.j.push(c);
                    self.v.push(v);
                }
                None => {}
            }
        }
        self.b.push(rhs);
    }

    /// `|Σ coef·x| ≤ bound` as two rows (the second, the first's entries negated).
    fn abs_le(&mut self, coefs: &[(usize, f64)], bound: f64) {
        let first = self.v.len();
        self.push(coefs, bound);
        let r = self.b.len();
        for k in first..self.v.len() {
            self.i.push(r);
            self.j.push(self.j[k]);
            self.v.push(-self.v[k]);
        }
        self.b.push(bound);
    }
}

/// Column layout: `b` (N+1), `a` (N or N+1), `c` (N+1), `d` (N).
struct Layout {
    n: usize,
    node_a: bool,
}

impl Layout {
    fn b(&self, i: usize) -> usize {
        i
    }
    fn a(&self, i: usize) -> usize {
        self.n + 1 + i
    }
    fn c(&self, i: usize) -> usize {
        self.n + 1 + self.n + usize::from(self.node_a) + i
    }
    fn d(&self, i: usize) -> usize {
        self.c(self.n + 1) + i
    }
    fn columns(&self) -> usize {
        self.d(self.n)
    }
}

/// Largest `b` at a node from the velocity limits (∞ where the path does not move).
fn speed_cap(d1: &Joints, velocity: &Joints) -> f64 {
    (0..6)
        .filter(|&j| d1[j].abs() > 1e-12)
        .map(|j| (velocity[j] / d1[j]).powi(2))
        .fold(f64::INFINITY, f64::min)
}

/// Whether interval `i` of `n` is a rest interval of the jerk-limited program.
fn rest_interval(jerk: bool, n: usize, i: usize) -> bool {
    jerk && n >= 2 && (i == 0 || i + 1 == n)
}

/// The equality rows: rest at both ends, `b` against `a` on each interval.
fn equalities(lay: &Layout, ds: &[f64], jerk: bool) -> Rows {
    let n = lay.n;
    let mut eq = Rows::default();
    eq.push(&[(lay.b(0), 1.0)], 0.0);
    eq.push(&[(lay.b(n), 1.0)], 0.0);
    for (i, &h) in ds.iter().enumerate() {
        let (b0, b1) = (lay.b(i), lay.b(i + 1));
        if rest_interval(jerk, n, i) {
            // from or to rest with s̈ = 0: the cubic s = j t³ / 6, so ṡ² = 3/2 Δs s̈ at the
            // other node (the timeline's rest intervals)
            let far = if i == 0 { lay.a(1) } else { lay.a(n - 1) };
            eq.push(&[(b1, 1.0), (b0, -1.0), (far, -1.5 * h)], 0.0);
        } else if jerk {
            eq.push(
                &[(b1, 1.0), (b0, -1.0), (lay.a(i), -h), (lay.a(i + 1), -h)],
                0.0,
            );
        } else {
            eq.push(&[(b1, 1.0), (b0, -1.0), (lay.a(i), -2.0 * h)], 0.0);
        }
    }
    if jerk {
        eq.push(&[(lay.a(0), 1.0)], 0.0);
        eq.push(&[(lay.a(n), 1.0)], 0.0);
    }
    eq
}

/// The velocity and acceleration rows.
fn limit_rows(lay: &Layout, grid: &Grid, ds: &[f64], bounds: &Bounds, jerk: bool) -> Rows {
    let n = lay.n;
    // velocity, acceleration at the nodes and between them, jerk: about 50 rows per node
    let mut le = Rows::with_capacity(50 * (n + 1), 3);
    // (b ≥ 0 needs no row: the cone `c² ≤ b` implies it)
    for (i, node) in grid.nodes.iter().enumerate() {
        let cap = speed_cap(&node[1], &bounds.velocity);
        if cap.is_finite() {
            // scaled towards one (not beyond 1e6: a tiny cap would swamp the row)
            let scale = 1.0 / cap.max(1e-6);
            le.push(&[(lay.b(i), scale)], cap * scale);
        }
    }
    // Joint accelerations: at both ends of each interval (constant a) or at each node.
    let mut acc = |node: &[Joints; 3], ai: usize, bi: usize| {
        for j in 0..6 {
            let k = 1.0 / bounds.acceleration[j];
            le.abs_le(&[(ai, node[1][j] * k), (bi, node[2][j] * k)], 1.0);
        }
    };
    if jerk {
        for (i, node) in grid.nodes.iter().enumerate() {
            acc(node, lay.a(i), lay.b(i));
        }
        // and between the nodes, where `a` is the mean and `b = b_i + Δs (3 a_i + a_{i+1}) / 4`
        for (i, mid) in grid.mids.iter().enumerate() {
            if rest_interval(true, n, i) {
                continue;
            }
            let h = ds[i];
            for j in 0..6 {
                let k = 1.0 / bounds.acceleration[j];
                let (p, r) = (mid[0][j] * k, mid[1][j] * k);
                le.abs_le(
                    &[
                        (lay.a(i), 0.5 * p + r * 0.75 * h),
                        (lay.a(i + 1), 0.5 * p + r * 0.25 * h),
                        (lay.b(i), r),
                    ],
                    1.0,
                );
            }
        }
    } else {
        for i in 0..n {
            acc(&grid.nodes[i], lay.a(i), lay.b(i));
            acc(&grid.nodes[i + 1], lay.a(i), lay.b(i + 1));
        }
    }
    le
}

/// The jerk rows: `|L| ≤ J / √b` with `J / √b` replaced by its tangent at the reference
/// `ṡ̄²`, `|L| ≤ (J / ṡ̄) (3/2 − b / (2 ṡ̄²))`, as `±(2 ṡ̄ / 3J) L + b / (3 ṡ̄²) ≤ 1`.
/// A row's terms merged by column as [`Rows::push`] would (summed in order, a column of zero
/// terms left out), written out rather than searched for ([`super::jerk`]).
fn jerk_rows(lay: &Layout, grid: &Grid, ds: &[f64], jb: &JerkBound, le: &mut Rows) {
    let n = lay.n;
    for (i, &h) in ds.iter().enumerate() {
        let rest = rest_interval(true, n, i);
        for e in [i, i + 1] {
            let node = &grid.nodes[e];
            // on a rest interval s⃛ = s̈_far ṡ_far / (3 Δs) throughout: the far node's speed
            let far = if i == 0 { 1 } else { n - 1 };
            let at = if rest { far } else { e };
            let sd = jb.speed[at];
            let tangent = 1.0 / (3.0 * sd * sd);
            // the tangent's term in `b_e`'s entry, or in an entry of its own after it
            let merged = if at == e { tangent } else { 0.0 };
            let own = tangent - merged;
            for j in 0..6 {
                let k = 2.0 * sd / (3.0 * jb.jerk[j]);
                let slope = node[1][j] / if rest { 3.0 * h } else { h };
                let (d, c, t) = (k * slope, 3.0 * k * node[2][j], k * grid.third[i][j]);
                // `3 k q''` joins `a_e`'s entry
                let (c1, c0) = if e == i { (0.0, c) } else { (c, 0.0) };
                // the other sign: `L` negated, the tangent's term kept
                for sign in [1.0, -1.0] {
                    let terms = [
                        (lay.a(i + 1), sign * d + sign * c1, d != 0.0 || c1 != 0.0),
                        (lay.a(i), -sign * d + sign * c0, d != 0.0 || c0 != 0.0),
                        (lay.b(e), sign * t + merged, t != 0.0 || merged != 0.0),
                        (lay.b(at), own, own != 0.0),
                    ];
                    let r = le.b.len();
                    for (col, v, present) in terms {
                        if present {
                            le.i.push(r);
                            le.j.push(col);
                            le.v.push(v);
                        }
                    }
                    le.b.push(1.0);
                }
            }
        }
    }
}

/// The cones of the travel time: `c_i² ≤ b_i` as `‖(2c, b − 1)‖ ≤ b + 1`;
/// `d (c_i + c_{i+1}) ≥ 1` as `‖(2, d − c_i − c_{i+1})‖ ≤ d + c_i + c_{i+1}`.
fn cone_rows(lay: &Layout) -> Rows {
    let n = lay.n;
    let mut soc = Rows::default();
    for i in 0..=n {
        soc.push(&[(lay.b(i), -1.0)], 1.0);
        soc.push(&[(lay.c(i), -2.0)], 0.0);
        soc.push(&[(lay.b(i), -1.0)], -1.0);
    }
    for i in 0..n {
        let (c0, c1, d) = (lay.c(i), lay.c(i + 1), lay.d(i));
        soc.push(&[(d, -1.0), (c0, -1.0), (c1, -1.0)], 0.0);
        soc.push(&[], 2.0);
        soc.push(&[(d, -1.0), (c0, 1.0), (c1, 1.0)], 0.0);
    }
    soc
}

/// A point to choose the limit rows by: `b` per node and `a` per interval or node (as in
/// [`GridSolution`]).
#[derive(Debug, Clone, Copy)]
pub struct Guess<'a> {
    /// `ṡ²` at each node.
    pub b: &'a [f64],
    /// `s̈` per interval (without jerk limit) or per node (with one).
    pub a: &'a [f64],
}

/// Limit rows with more slack than this at the guess (every row's bound is scaled to one)
/// are left out of the first program.
const SLACK_KEPT: f64 = 0.3;

/// [`SLACK_KEPT`] of the jerk-limited programs, whose generation chooses the rows afresh at
/// each solution (the band method's programs are cheap and warm-started; on the bench's paths
/// 0.15 took the fewest row-iterations, 0.07 crept along the path, 0.3 and 0.5 solved more
/// rows for the same rounds).
const SLACK_KEPT_JERK: f64 = 0.15;

/// A left-out row broken by more than this at a solution joins the next program.
const ROW_TOLERANCE: f64 = 1e-7;

/// The jerk rows of one end of an interval (6 joints, both signs; [`jerk_rows`] pushes the
/// first end's, then the second's).
const JERK_ROWS_PER_END: usize = 12;

/// A round of the generation stops early ([`ipm::Program::early`]) where its iterate breaks a
/// left-out row by more than this (the rows' bounds are scaled to one).
const EARLY_BREACH: f64 = 1e-3;

/// The complementarity, as a fraction of the time, at which a round checks for
/// [`EARLY_BREACH`] (on the bench's ten waypoints 2e-4 took the fewest iterations, 127
/// against 158 without; 1e-3 and more chose rows at points too far from the optimum, the
/// generation crept).
const EARLY_GAP: f64 = 2e-4;

/// Most programs of one constraint generation before every row is taken.
const ROUNDS: usize = 12;

/// Solves the program on `grid` from rest to rest with every limit row; `None` when the
/// solver finds no solution.
pub fn solve(grid: &Grid, bounds: &Bounds, jerk: Option<JerkBound>) -> Option<GridSolution> {
    solve_from(grid, bounds, jerk, None)
}

/// Solves the program on `grid` from rest to rest by constraint generation: the limit rows
/// (velocity, acceleration, jerk) with little slack at `guess` first, then each row that the
/// solution breaks added and the program solved again, until the solution keeps every row
/// (then it is the optimum of the whole program: a relaxation's optimum that is feasible).
/// A round whose iterate breaks a left-out row by [`EARLY_BREACH`] at a complementarity of
/// [`EARLY_GAP`] stops there (it is not the last; the rows near their bounds at the iterate
/// are the next round's). Without a guess every row is taken at once. `None` when the
/// solver finds no solution.
pub fn solve_from(
    grid: &Grid,
    bounds: &Bounds,
    jerk: Option<JerkBound>,
    guess: Option<Guess>,
) -> Option<GridSolution> {
    solve_by(grid, bounds, jerk, guess, true, Solver::Banded)
}

/// [`solve_from`] by `solver` (with a jerk limit; Clarabel without one). With `screen` false
/// (a guess far from the solution, such as the unlimited one) the first program takes, besides
/// the rows near their bounds at the guess, both signs of one jerk row at the first node of
/// each interval: that of the joint fastest along the path against its jerk limit (largest
/// `|q'_j| / J_j`: the `q' a'` term, which the unlimited solution's bang-bang `s̈` makes the
/// largest, bounds `a'` on every interval); the generation then adds what is broken, so the
/// optimum is the whole program's either way.
pub fn solve_by(
    grid: &Grid,
    bounds: &Bounds,
    jerk: Option<JerkBound>,
    guess: Option<Guess>,
    screen: bool,
    solver: Solver,
) -> Option<GridSolution> {
    let generation = Generation { screen, solver };
    generate(grid, bounds, jerk, guess, generation, None, &mut None).map(|(sol, _)| sol)
}

/// How [`generate`] chooses and solves the rows.
#[derive(Debug, Clone, Copy)]
pub(super) struct Generation {
    /// Choose the first rows at the guess alone (see [`solve_by`]).
    pub screen: bool,
    /// The interior-point method.
    pub solver: Solver,
}

/// [`solve_by`] by `generation`, the first round taking besides the rows marked in `carry`
/// (by index: the same grid's rows); the solution (the whole program's optimum) and the rows
/// of the last round. `fixed`: the rows no jerk reference changes, built on the first call
/// (from `None`) and kept for the next ones, which must be on the same grid, bounds and kind
/// of program (with or without a jerk limit).
pub(super) fn generate(
    grid: &Grid,
    bounds: &Bounds,
    jerk: Option<JerkBound>,
    guess: Option<Guess>,
    generation: Generation,
    carry: Option<&[bool]>,
    fixed: &mut Option<FixedRows>,
) -> Option<(GridSolution, Vec<bool>)> {
    let Generation { screen, solver } = generation;
    let n = grid.intervals();
    if n == 0 {
        return Some((GridSolution::rest(), Vec::new()));
    }
    let lay = Layout {
        n,
        node_a: jerk.is_some(),
    };
    let ds: Vec<f64> = grid.s.windows(2).map(|w| w[1] - w[0]).collect();
    let rows = fixed.get_or_insert_with(|| FixedRows::new(&lay, grid, &ds, bounds, jerk.is_some()));
    let limit_count = rows.limits;
    rows.truncate();
    if let Some(jb) = &jerk {
        jerk_rows(&lay, grid, &ds, jb, &mut rows.le);
        rows.le.extend_offsets(&mut rows.offsets[1]);
    }
    let FixedRows {
        eq, le, offsets, ..
    } = &*rows;
    let mut q = vec![0.0; lay.columns()];
    for (i, &h) in ds.iter().enumerate() {
        let rest = rest_interval(jerk.is_some(), n, i);
        q[lay.d(i)] = if rest { 3.0 } else { 2.0 } * h;
    }
    let program = Program {
        eq,
        le,
        offsets,
        lay: &lay,
        q: &q,
        columns: lay.columns(),
        n,
        weights: (0..n).map(|i| q[lay.d(i)]).collect(),
        solver: if jerk.is_some() {
            solver
        } else {
            Solver::Clarabel
        },
    };
    let mut start = guess.map(|g| lay.point(g));
    let kept = if jerk.is_some() {
        SLACK_KEPT_JERK
    } else {
        SLACK_KEPT
    };
    let first = match (&jerk, screen) {
        (Some(jb), false) => first_jerk_rows(grid, jb, limit_count, le.b.len()),
        _ => Vec::new(),
    };
    let mut keep: Vec<bool> = match &start {
        Some(x) => le
            .slacks(x)
            .iter()
            .enumerate()
            .map(|(r, &slack)| {
                first.get(r) == Some(&true)
                    || slack < kept
                    || carry.is_some_and(|c| c.get(r) == Some(&true))
            })
            .collect(),
        _ => vec![true; le.b.len()],
    };
    let mut iterations = 0;
    for round in 0.. {
        if round + 1 >= ROUNDS {
            keep.iter_mut().for_each(|k| *k = true);
        }
        // a round that breaks a left-out row is not the last: it may stop early
        let breaks = |x: &[f64]| le.breaks(&offsets[1], &keep, x, EARLY_BREACH);
        let early = Some(ipm::Early {
            gap: EARLY_GAP,
            check: &breaks,
        });
        let (x, time, its) = program.solve(&keep, start.as_deref(), early)?;
        iterations += its;
        let slack = le.slacks(&x);
        let added = slack
            .iter()
            .zip(&keep)
            .any(|(&s, &k)| !k && s < -ROW_TOLERANCE);
        if added {
            // a broken row joins, and with it every row near its bound (likely the next to
            // break); with a jerk limit the rows far from their bounds at this solution leave
            for (k, s) in keep.iter_mut().zip(&slack) {
                *k = if jerk.is_some() {
                    *s < SLACK_KEPT_JERK
                } else {
                    *k || *s < SLACK_KEPT
                };
            }
        }
        if added {
            start = Some(x);
        } else {
            let b: Vec<f64> = (0..=n).map(|i| x[lay.b(i)].max(0.0)).collect();
            let na = if jerk.is_some() { n + 1 } else { n };
            let a = (0..na).map(|i| x[lay.a(i)]).collect();
            let solution = GridSolution {
                b,
                a,
                time,
                iterations,
            };
            return Some((solution, keep));
        }
    }
    None
}

/// The rows of a grid's programs that no jerk bound changes — the equalities, the velocity
/// and acceleration rows, and where their rows begin — built once for a sequence of programs
/// on one grid ([`super::jerk`]: each program adds only its jerk rows, after the limit rows).
pub(super) struct FixedRows {
    eq: Rows,
    le: Rows,
    /// Where the rows of `eq` and `le` begin ([`Rows::row_offsets`]).
    offsets: [Vec<usize>; 2],
    /// The limit rows at the head of `le`.
    limits: usize,
}

impl FixedRows {
    fn new(lay: &Layout, grid: &Grid, ds: &[f64], bounds: &Bounds, jerk: bool) -> Self {
        let eq = equalities(lay, ds, jerk);
        let le = limit_rows(lay, grid, ds, bounds, jerk);
        let offsets = [eq.row_offsets(), le.row_offsets()];
        let limits = le.b.len();
        Self {
            eq,
            le,
            offsets,
            limits,
        }
    }

    /// Back to the limit rows alone (the last program's jerk rows dropped).
    fn truncate(&mut self) {
        let (le, offsets) = (&mut self.le, &mut self.offsets[1]);
        let entries = offsets[self.limits];
        le.i.truncate(entries);
        le.j.truncate(entries);
        le.v.truncate(entries);
        le.b.truncate(self.limits);
        offsets.truncate(self.limits + 1);
    }
}

/// Which rows the unscreened first round takes besides those near their bounds (see
/// [`solve_by`]): both signs of the jerk row at each interval's first node of the joint whose
/// speed along the path is the largest against its jerk limit (`|q'_j| / J_j`); `rows` in
/// all, the jerk rows from `limits` on ([`jerk_rows`]'s order).
fn first_jerk_rows(grid: &Grid, jb: &JerkBound, limits: usize, rows: usize) -> Vec<bool> {
    let fastest: Vec<usize> = grid
        .nodes
        .iter()
        .map(|node| {
            let ratio = |j: usize| node[1][j].abs() / jb.jerk[j];
            (0..6).fold(0, |best, j| if ratio(j) > ratio(best) { j } else { best })
        })
        .collect();
    (0..rows)
        .map(|r| {
            r >= limits && {
                let k = r - limits;
                let end = k / JERK_ROWS_PER_END;
                // (an end's rows: joint by joint, both signs; the first node's ends are even)
                end.is_multiple_of(2) && fastest[end / 2] == (k % JERK_ROWS_PER_END) / 2
            }
        })
        .collect()
}

impl Layout {
    /// The columns `b` and `a` of `guess` (the others, absent from the limit rows, zero).
    fn point(&self, guess: Guess) -> Vec<f64> {
        let mut x = vec![0.0; self.columns()];
        for (i, &b) in guess.b.iter().enumerate().take(self.n + 1) {
            x[self.b(i)] = b;
        }
        let na = if self.node_a { self.n + 1 } else { self.n };
        for (i, &a) in guess.a.iter().enumerate().take(na) {
            x[self.a(i)] = a;
        }
        x
    }
}

impl Rows {
    /// Where each row's entries begin (the rows are pushed in order), and one past the last.
    fn row_offsets(&self) -> Vec<usize> {
        let mut offsets = vec![0; self.b.len() + 1];
        for &r in &self.i {
            offsets[r + 1] += 1;
        }
        for r in 0..self.b.len() {
            offsets[r + 1] += offsets[r];
        }
        offsets
    }

    /// `offsets` ([`Rows::row_offsets`] of the rows before) extended over the rows pushed
    /// since.
    fn extend_offsets(&self, offsets: &mut Vec<usize>) {
        let from = offsets.len() - 1;
        let start = offsets[from];
        offsets.resize(self.b.len() + 1, 0);
        for &r in &self.i[start..] {
            offsets[r + 1] += 1;
        }
        for r in from..self.b.len() {
            offsets[r + 1] += offsets[r];
        }
    }

    /// Whether `x` breaks a row not marked in `keep` by more than `by` (`offsets`: the rows'
    /// [`Rows::row_offsets`]), the last rows first (the jerk rows, the likeliest to break).
    fn breaks(&self, offsets: &[usize], keep: &[bool], x: &[f64], by: f64) -> bool {
        let rows = keep.iter().zip(offsets.windows(2)).zip(&self.b).rev();
        rows.filter(|((&k, _), _)| !k).any(|((_, w), &b)| {
            let dot: f64 = self.j[w[0]..w[1]]
                .iter()
                .zip(&self.v[w[0]..w[1]])
                .map(|(&c, &v)| v * x[c])
                .sum();
            b - dot < -by
        })
    }

    /// `rhs − Σ coef·x` of every row (one pass over the entries, in the rows' order).
    fn slacks(&self, x: &[f64]) -> Vec<f64> {
        let mut dot = vec![0.0; self.b.len()];
        for ((&r, &c), &v) in self.i.iter().zip(&self.j).zip(&self.v) {
            dot[r] += v * x[c];
        }
        self.b.iter().zip(&dot).map(|(b, d)| b - d).collect()
    }
}

/// The whole program: its rows by cone and the objective.
struct Program<'a> {
    eq: &'a Rows,
    le: &'a Rows,
    /// Where the rows of `eq` and `le` begin ([`Rows::row_offsets`]).
    offsets: &'a [Vec<usize>; 2],
    /// The columns (the cones' rows, [`cone_rows`], are built where Clarabel solves).
    lay: &'a Layout,
    q: &'a [f64],
    columns: usize,
    /// Grid intervals.
    n: usize,
    /// The time's weight per interval (`q` at the `d` columns).
    weights: Vec<f64>,
    solver: Solver,
}

/// Which interior-point method solves a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// Clarabel on the cone form.
    Clarabel,
    /// The band interior-point method ([`super::ipm`]), Clarabel where it fails.
    Banded,
}

impl Rows {
    /// The rows marked in `keep` (all with `None`) in compressed form.
    fn compressed(&self, offsets: &[usize], keep: Option<&[bool]>) -> RowSet {
        let taken: Vec<usize> = match keep {
            Some(keep) => (0..self.b.len()).filter(|&r| keep[r]).collect(),
            None => (0..self.b.len()).collect(),
        };
        let entries = taken.iter().map(|&r| offsets[r + 1] - offsets[r]).sum();
        let mut out = RowSet::with_capacity(taken.len(), entries);
        for &r in &taken {
            let entries = offsets[r]..offsets[r + 1];
            out.cols.extend_from_slice(&self.j[entries.clone()]);
            out.vals.extend_from_slice(&self.v[entries]);
            out.offsets.push(out.cols.len());
            out.rhs.push(self.b[r]);
        }
        out
    }
}

impl Program<'_> {
    /// Solves with the limit rows marked in `keep`: the solution, its objective and the
    /// interior-point iterations, or `None`.
    fn solve(
        &self,
        keep: &[bool],
        start: Option<&[f64]>,
        early: Option<ipm::Early>,
    ) -> Option<(Vec<f64>, f64, u32)> {
        if self.solver == Solver::Banded {
            let [eq_offsets, le_offsets] = self.offsets;
            let eq = self.eq.compressed(eq_offsets, None);
            let le = self.le.compressed(le_offsets, Some(keep));
            let program = ipm::Program {
                n: self.n,
                eq: &eq,
                le: &le,
                w: &self.weights,
                early,
            };
            if let Some(sol) = ipm::solve(&program, start) {
                let mut x = sol.x;
                x.resize(self.columns, 0.0);
                return Some((x, sol.time, sol.iterations));
            }
        }
        let (mut ti, mut tj, mut tv, mut rhs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut add = |rows: &Rows, take: &dyn Fn(usize) -> bool| {
            let mut map = vec![usize::MAX; rows.b.len()];
            for (r, slot) in map.iter_mut().enumerate() {
                if take(r) {
                    *slot = rhs.len();
                    rhs.push(rows.b[r]);
                }
            }
            for k in 0..rows.v.len() {
                let r = map[rows.i[k]];
                if r != usize::MAX {
                    ti.push(r);
                    tj.push(rows.j[k]);
                    tv.push(rows.v[k]);
                }
            }
        };
        add(self.eq, &|_| true);
        let n_eq = self.eq.b.len();
        add(self.le, &|r| keep[r]);
        let n_le = keep.iter().filter(|&&k| k).count();
        let soc = cone_rows(self.lay);
        add(&soc, &|_| true);
        let mut cones = vec![
            SupportedConeT::ZeroConeT(n_eq),
            SupportedConeT::NonnegativeConeT(n_le),
        ];
        cones.extend((0..soc.b.len() / 3).map(|_| SupportedConeT::SecondOrderConeT(3)));
        let cols = self.columns;
        let a = CscMatrix::new_from_triplets(rhs.len(), cols, ti, tj, tv);
        let p = CscMatrix::zeros((cols, cols));
        // without iterative refinement first (a third of the work); with it where that stalls
        [false, true]
            .into_iter()
            .find_map(|refine| solve_once(&p, self.q, &a, &rhs, &cones, refine))
    }
}

/// One interior-point solve: the solution, its objective and the iterations, or `None`.
fn solve_once(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    rhs: &[f64],
    cones: &[SupportedConeT<f64>],
    refine: bool,
) -> Option<(Vec<f64>, f64, u32)> {
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(1e-6)
        .tol_gap_rel(1e-5)
        .tol_feas(1e-8)
        .iterative_refinement_enable(refine)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(p, q, a, rhs, cones, settings).ok()?;
    solver.solve();
    // Stalled near the optimum is as good: the caller validates what it writes.
    let usable = match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => true,
        SolverStatus::InsufficientProgress | SolverStatus::MaxIterations => {
            solver.solution.r_prim < 1e-4 && solver.solution.obj_val.is_finite()
        }
        _ => false,
    };
    usable.then(|| {
        (
            solver.solution.x.clone(),
            solver.solution.obj_val,
            solver.solution.iterations,
        )
    })
}

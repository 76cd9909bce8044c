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
//! ends, and the joint jerk `ṡ (q' a' + 3 q'' a + q''' b)` (`a' = da/ds`) is linear once `ṡ` is
//! frozen at a reference `ṡ̄ ≥ √b` (the caller's, see [`super::jerk`]), with `b ≤ ṡ̄²` so that
//! the frozen constraint is conservative.

// Joint-indexed loops mirror the formulas (q'_j, A_j) and stay.
#![allow(clippy::needless_range_loop)]

use super::grid::Grid;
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

/// A jerk limit with the frozen path speed: `jerk` `[rad/s³]` per joint and, per node, the
/// reference `ṡ̄` (`b_i ≤ ṡ̄_i²` is imposed).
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

    /// `|Σ coef·x| ≤ bound` as two rows.
    fn abs_le(&mut self, coefs: &[(usize, f64)], bound: f64) {
        self.push(coefs, bound);
        let neg: Vec<(usize, f64)> = coefs.iter().map(|&(c, v)| (c, -v)).collect();
        self.push(&neg, bound);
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
fn limit_rows(
    lay: &Layout,
    grid: &Grid,
    ds: &[f64],
    bounds: &Bounds,
    jerk: Option<&JerkBound>,
) -> Rows {
    let n = lay.n;
    let mut le = Rows::default();
    // (b ≥ 0 needs no row: the cone `c² ≤ b` implies it)
    for (i, node) in grid.nodes.iter().enumerate() {
        let mut cap = speed_cap(&node[1], &bounds.velocity);
        if let Some(jb) = jerk {
            cap = cap.min(jb.speed[i] * jb.speed[i]);
        }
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
    if jerk.is_some() {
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

/// The jerk rows, `ṡ` frozen at the reference.
fn jerk_rows(lay: &Layout, grid: &Grid, ds: &[f64], jb: &JerkBound, le: &mut Rows) {
    let n = lay.n;
    {
        for (i, &h) in ds.iter().enumerate() {
            let rest = rest_interval(true, n, i);
            for e in [i, i + 1] {
                let node = &grid.nodes[e];
                // on a rest interval s⃛ = s̈_far ṡ_far / (3 Δs) throughout: the far node's speed
                let far = if i == 0 { 1 } else { n - 1 };
                let sd = if rest { jb.speed[far] } else { jb.speed[e] };
                for j in 0..6 {
                    let k = sd / jb.jerk[j];
                    let slope = node[1][j] / if rest { 3.0 * h } else { h };
                    le.abs_le(
                        &[
                            (lay.a(i + 1), k * slope),
                            (lay.a(i), -k * slope),
                            (lay.a(e), 3.0 * k * node[2][j]),
                            (lay.b(e), k * grid.third[i][j]),
                        ],
                        1.0,
                    );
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

/// A left-out row broken by more than this at a solution joins the next program.
const ROW_TOLERANCE: f64 = 1e-7;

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
/// Without a guess every row is taken at once. `None` when the solver finds no solution.
pub fn solve_from(
    grid: &Grid,
    bounds: &Bounds,
    jerk: Option<JerkBound>,
    guess: Option<Guess>,
) -> Option<GridSolution> {
    let n = grid.intervals();
    if n == 0 {
        return Some(GridSolution::rest());
    }
    let lay = Layout {
        n,
        node_a: jerk.is_some(),
    };
    let ds: Vec<f64> = grid.s.windows(2).map(|w| w[1] - w[0]).collect();
    let eq = equalities(&lay, &ds, jerk.is_some());
    let mut le = limit_rows(&lay, grid, &ds, bounds, jerk.as_ref());
    if let Some(jb) = &jerk {
        jerk_rows(&lay, grid, &ds, jb, &mut le);
    }
    let soc = cone_rows(&lay);
    let mut q = vec![0.0; lay.columns()];
    for (i, &h) in ds.iter().enumerate() {
        let rest = rest_interval(jerk.is_some(), n, i);
        q[lay.d(i)] = if rest { 3.0 } else { 2.0 } * h;
    }
    let program = Program {
        eq: &eq,
        le: &le,
        soc: &soc,
        q: &q,
        columns: lay.columns(),
    };
    let offsets = le.row_offsets();
    let mut keep: Vec<bool> = match guess {
        Some(g) => {
            let x = lay.point(g);
            (0..le.b.len())
                .map(|r| le.slack(&offsets, r, &x) < SLACK_KEPT)
                .collect()
        }
        None => vec![true; le.b.len()],
    };
    let mut iterations = 0;
    for round in 0.. {
        if round + 1 >= ROUNDS {
            keep.iter_mut().for_each(|k| *k = true);
        }
        let (x, time, its) = program.solve(&keep)?;
        iterations += its;
        // a broken row joins, and with it every left-out row near its bound (likely the next
        // to break)
        let slack: Vec<f64> = (0..le.b.len())
            .map(|r| {
                if keep[r] {
                    1.0
                } else {
                    le.slack(&offsets, r, &x)
                }
            })
            .collect();
        let added = slack.iter().any(|&s| s < -ROW_TOLERANCE);
        if added {
            for (k, s) in keep.iter_mut().zip(&slack) {
                *k |= *s < SLACK_KEPT;
            }
        }
        if !added {
            let b: Vec<f64> = (0..=n).map(|i| x[lay.b(i)].max(0.0)).collect();
            let na = if jerk.is_some() { n + 1 } else { n };
            let a = (0..na).map(|i| x[lay.a(i)]).collect();
            return Some(GridSolution {
                b,
                a,
                time,
                iterations,
            });
        }
    }
    None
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

    /// `rhs − Σ coef·x` of row `r`.
    fn slack(&self, offsets: &[usize], r: usize, x: &[f64]) -> f64 {
        let dot: f64 = (offsets[r]..offsets[r + 1])
            .map(|k| self.v[k] * x[self.j[k]])
            .sum();
        self.b[r] - dot
    }
}

/// The whole program: its rows by cone and the objective.
struct Program<'a> {
    eq: &'a Rows,
    le: &'a Rows,
    soc: &'a Rows,
    q: &'a [f64],
    columns: usize,
}

impl Program<'_> {
    /// Solves with the limit rows marked in `keep`: the solution, its objective and the
    /// interior-point iterations, or `None`.
    fn solve(&self, keep: &[bool]) -> Option<(Vec<f64>, f64, u32)> {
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
        add(self.soc, &|_| true);
        let mut cones = vec![
            SupportedConeT::ZeroConeT(n_eq),
            SupportedConeT::NonnegativeConeT(n_le),
        ];
        cones.extend((0..self.soc.b.len() / 3).map(|_| SupportedConeT::SecondOrderConeT(3)));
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

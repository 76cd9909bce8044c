//! A primal–dual interior-point method for the grid programs of [`super::convex`], written
//! for their structure: the travel time `Σ w_i / (√b_i + √b_{i+1})` directly (no cones),
//! linear rows that each touch two neighbouring nodes, and a Newton system ordered node by
//! node, `(b_i, a_i, ν_i)`, so that it is a band matrix of half-width 4 factored in time
//! linear in the grid (Mehrotra's predictor–corrector; the band `LDLᵀ` without pivoting of a
//! quasi-definite matrix, regularised). The start is the caller's point (the last solution)
//! scaled towards rest until every row has room (the equalities are homogeneous, so it keeps
//! them), or a slow uniform one; it stops at a complementarity of 1e-7 of the time, or
//! earlier where the caller's check ([`Early`]) says the iterate already breaks rows it left
//! out (that round of the constraint generation is not the last).
//!
//! Not kept (the bench, 158 iterations before the early stop): the last round's multipliers
//! as well as its point, 147–175 iterations; the last point unscaled (an infeasible start),
//! 148–209. A warm interior point is no better a start than a scaled one. Nor (session 12) the
//! start at 0.95 or 0.98 of the room, `μ₀` at 0.03–0.3 of its share: 48–58 iterations against 50.
//!
//! It solves the same program as Clarabel on the cone form (the tests compare the optima);
//! a program it does not solve to its tolerances returns `None` and the caller asks Clarabel.
//! Why: Clarabel's interior-point iteration on the 10-waypoint bench's 498 nodes cost ~25 M
//! instructions (a KKT system of every row and cone), this one's ~1–3 M; the jerk-limited
//! `retime_checked` of the bench went from 4.3e9 to 4.4e8 instructions, durations within
//! 1.3e-6 of Clarabel's on `compare_toppra_spline`'s 20 paths; the early stop of rounds
//! that break left-out rows and the rows in lanes by their entries took it from 3.41e8 to
//! 2.82e8 (158 → 127 iterations; its duration 5.712820 s either way).
//!
//! Session 12, the same operations in the same order (durations bit-identical on the bench and
//! `compare_toppra_spline`'s 20 paths), `profile_retime ten jerk 1`: the band's `LDLᵀ` and
//! solves unrolled past the first rows (14.9M → 5.5M and 11.3M → 6.9M instructions), the time's
//! Hessian written over the band and the work vectors cleared as they are used up (no clearing
//! passes), the per-row and per-column loops without bounds checks or index arithmetic: 1.296e8
//! → 1.077e8 before the generation's smaller first round ([`super::jerk`]), 8.39e7 with it and
//! the rest. Not kept: one pass per iteration fusing the step's update of `s`, `z` with `s·z`,
//! `Gᵀz` and `Gᵀ(z/s)G`, and `t` with `Gᵀt` (1.089e8 → 1.099e8: the loads remain, the loop
//! overhead was not the cost); each lane's rows in groups on the same columns (a jerk row's two
//! signs `±u + v`, an interval end's 12 rows), `Σ w g gᵀ` and `Gᵀz` summed per group in
//! registers (1.296e8 → 1.416e8): both signs of a row are rarely kept together (their slacks
//! sum to `2 − 2b / (3b̄)`, near 4/3), so past the first round a group held 1.4 rows.

// Index loops mirror the band and row formulas and stay.
#![allow(clippy::needless_range_loop)]

mod band;
use band::{Band, BAND};

/// Sparse rows in compressed form: row `r` has `cols[offsets[r]..offsets[r + 1]]` with
/// `vals`, and the right-hand side `rhs[r]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RowSet {
    pub offsets: Vec<usize>,
    pub cols: Vec<usize>,
    pub vals: Vec<f64>,
    pub rhs: Vec<f64>,
}

impl RowSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::with_capacity(0, 0)
    }

    /// An empty set with room for `rows` rows of `entries` entries in all.
    pub fn with_capacity(rows: usize, entries: usize) -> Self {
        let mut offsets = Vec::with_capacity(rows + 1);
        offsets.push(0);
        Self {
            offsets,
            cols: Vec::with_capacity(entries),
            vals: Vec::with_capacity(entries),
            rhs: Vec::with_capacity(rows),
        }
    }

    /// Room for `rows` more rows of `entries` more entries in all.
    fn reserve(&mut self, rows: usize, entries: usize) {
        self.offsets.reserve(rows);
        self.rhs.reserve(rows);
        self.cols.reserve(entries);
        self.vals.reserve(entries);
    }

    /// Appends a row.
    pub fn push(&mut self, entries: impl Iterator<Item = (usize, f64)>, rhs: f64) {
        for (c, v) in entries {
            self.cols.push(c);
            self.vals.push(v);
        }
        self.offsets.push(self.cols.len());
        self.rhs.push(rhs);
    }

    pub fn len(&self) -> usize {
        self.rhs.len()
    }

    fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        (self.offsets[r]..self.offsets[r + 1]).map(|k| (self.cols[k], self.vals[k]))
    }
}

/// The program: `n + 1` nodes with the columns `b_i = i` and `a_i = n + 1 + i` (as in
/// [`super::convex`]), the equality rows `eq` (right-hand side zero; a row of one entry fixes
/// its column at zero), the rows `le` (`g·x ≤ rhs`) and the weights `w` of the time.
pub(super) struct Program<'a> {
    pub n: usize,
    pub eq: &'a RowSet,
    pub le: &'a RowSet,
    pub w: &'a [f64],
    /// An early stop, if any.
    pub early: Option<Early<'a>>,
}

/// An early stop: `check` is asked once, at a complementarity of `gap` of the time, with the
/// iterate (the columns `b` and `a`); `true` stops there, the iterate returned as the
/// solution (a caller that adds the rows the iterate breaks needs no relaxation's optimum).
#[derive(Clone, Copy)]
pub(super) struct Early<'a> {
    pub gap: f64,
    pub check: &'a dyn Fn(&[f64]) -> bool,
}

/// The solution: the columns `b` and `a` (in the layout above), the time, the iterations.
pub(super) struct Solution {
    pub x: Vec<f64>,
    pub time: f64,
    pub iterations: u32,
}

/// Most iterations.
const MAX_ITER: u32 = 80;

/// Stop when the complementarity is below this fraction of the time and the residuals are
/// this small (relative to their scales).
const GAP: f64 = 1e-7;
const RESIDUAL: f64 = 1e-9;
/// The dual residual's (relative to the time's gradient: its rounding floor lies near 1e-9).
const DUAL_RESIDUAL: f64 = 1e-7;

/// Rows of at most `W` entries in the Newton system's order, columns ascending (unused
/// entries: the last column again, with a zero).
struct Narrow<const W: usize> {
    cols: Vec<[usize; W]>,
    vals: Vec<[f64; W]>,
    rhs: Vec<f64>,
}

impl<const W: usize> Narrow<W> {
    fn dot(&self, r: usize, x: &[f64]) -> f64 {
        let (c, v) = (&self.cols[r], &self.vals[r]);
        (0..W).map(|k| v[k] * x[c[k]]).sum()
    }

    /// `y −= Σ_r row_r · z_r`.
    fn sub_transposed(&self, z: &[f64], y: &mut [f64]) {
        for ((c, v), &zr) in self.cols.iter().zip(&self.vals).zip(z) {
            for k in 0..W {
                y[c[k]] -= v[k] * zr;
            }
        }
    }

    /// `y += Σ_r row_r · z_r`.
    fn add_transposed(&self, z: &[f64], y: &mut [f64]) {
        for ((c, v), &zr) in self.cols.iter().zip(&self.vals).zip(z) {
            for k in 0..W {
                y[c[k]] += v[k] * zr;
            }
        }
    }

    /// `g·x` of every row into `out`.
    fn products(&self, x: &[f64], out: &mut [f64]) {
        for ((o, c), v) in out.iter_mut().zip(&self.cols).zip(&self.vals) {
            *o = (0..W).map(|k| v[k] * x[c[k]]).sum();
        }
    }
}

/// Where each column sits in the system: `b_i` at `3i`, `a_i` at `3i + 1`, `ν_i` at `3i + 2`.
fn position(n: usize, col: usize) -> usize {
    if col <= n {
        3 * col
    } else {
        3 * (col - n - 1) + 1
    }
}

/// `rows` in the system's order, fixed columns left out; `None` for a row of more than `W`
/// entries or one that leaves the band.
fn narrow<const W: usize>(rows: &RowSet, n: usize, fixed: &[bool]) -> Option<Narrow<W>> {
    let mut out = Narrow {
        cols: Vec::with_capacity(rows.len()),
        vals: Vec::with_capacity(rows.len()),
        rhs: rows.rhs.clone(),
    };
    for r in 0..rows.len() {
        let mut entries = [(0usize, 0.0f64); W];
        let mut k = 0;
        for (col, val) in rows.row(r) {
            let p = position(n, col);
            if fixed[p] || val == 0.0 {
                continue;
            }
            match entries[..k].iter_mut().find(|e| e.0 == p) {
                Some(e) => e.1 += val,
                None if k < W => {
                    entries[k] = (p, val);
                    k += 1;
                }
                None => return None,
            }
        }
        let entries = &mut entries[..k];
        // (by insertion: a call to the slice sort costs more than sorting up to W entries)
        for p in 1..k {
            let mut q = p;
            while q > 0 && entries[q - 1].0 > entries[q].0 {
                entries.swap(q - 1, q);
                q -= 1;
            }
        }
        let (mut c, mut v) = ([0; W], [0.0; W]);
        if let (Some(first), Some(last)) = (entries.first(), entries.last()) {
            if last.0 - first.0 > BAND {
                return None;
            }
            for k in 0..W {
                let (col, val) = entries.get(k).copied().unwrap_or((last.0, 0.0));
                c[k] = col;
                v[k] = val;
            }
        }
        out.cols.push(c);
        out.vals.push(v);
    }
    Some(out)
}

/// The travel time with its gradient and (tridiagonal, in `b`) Hessian at `x` (system order),
/// written over `grad`'s `b` entries (the others stay zero) and over all of `hess` (each
/// node's three rows: the `b` diagonal and the entry of the `b` before it, zeros besides; no
/// pass to clear them first).
fn time(n: usize, w: &[f64], x: &[f64], grad: &mut [f64], hess: &mut Band) -> f64 {
    let mut total = 0.0;
    // interval i − 1's part of node i's gradient and diagonal, and the off-diagonal entry
    let (mut g_in, mut h_in, mut off) = (0.0, 0.0, 0.0);
    let (nodes, _) = hess.v.as_chunks_mut::<{ 3 * (BAND + 1) }>();
    for (i, node) in nodes.iter_mut().enumerate().take(n + 1) {
        let (mut g, mut h) = (g_in, h_in);
        let (mut g_out, mut h_out, mut off_out) = (0.0, 0.0, 0.0);
        if i < n {
            let (p, q) = (3 * i, 3 * i + 3);
            let (u0, u1) = (x[p].max(0.0).sqrt(), x[q].max(0.0).sqrt());
            let s = u0 + u1;
            total += w[i] / s;
            let s2 = s * s;
            let s3 = s2 * s;
            if u0 > 0.0 {
                g -= w[i] / (2.0 * u0 * s2);
                h += 0.5 * w[i] * (1.0 / (2.0 * u0 * u0 * u0 * s2) + 1.0 / (u0 * u0 * s3));
            }
            if u1 > 0.0 {
                g_out -= w[i] / (2.0 * u1 * s2);
                h_out += 0.5 * w[i] * (1.0 / (2.0 * u1 * u1 * u1 * s2) + 1.0 / (u1 * u1 * s3));
            }
            if u0 > 0.0 && u1 > 0.0 {
                off_out += w[i] / (2.0 * u0 * u1 * s3);
            }
        }
        grad[3 * i] = g;
        let mut rows = [0.0; 3 * (BAND + 1)];
        rows[0] = h;
        rows[3] = off;
        *node = rows;
        (g_in, h_in, off) = (g_out, h_out, off_out);
    }
    total
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The program in the system's order.
struct System {
    n: usize,
    dim: usize,
    fixed: Vec<bool>,
    eq: Narrow<4>,
    /// The ν slot of each equality row.
    slots: Vec<usize>,
    le: Lanes,
    /// Per row of `le`, the entries of `g gᵀ` (lower part: 1, 3 or 6 by the row's lane):
    /// where they sit in the band and their values.
    outer: Vec<(usize, f64)>,
}

/// The lower part of `g gᵀ` for a row `(c, v)` with ascending columns, placed in the band,
/// appended to `out`.
fn outer<const W: usize>(c: &[usize; W], v: &[f64; W], out: &mut Vec<(usize, f64)>) {
    let w = BAND + 1;
    for p in 0..W {
        for q in 0..=p {
            out.push((c[p] * w + c[p] - c[q], v[p] * v[q]));
        }
    }
}

/// The rows `g·x ≤ rhs` by their number of entries — one (the bounds of `b`), two, three —
/// in that order (the padding of a narrow row is work for nothing: of the bench's rows
/// about 40 % have one entry, 20 % two).
struct Lanes {
    one: Narrow<1>,
    two: Narrow<2>,
    three: Narrow<3>,
    /// The right-hand sides in the lanes' order.
    rhs: Vec<f64>,
}

impl Lanes {
    /// `rows` split by their entries (the unused ones carry a zero).
    fn split(rows: &Narrow<3>) -> Self {
        // (room for every row in each lane: growing them cost more than the memory)
        fn lane<const W: usize>(rows: usize) -> Narrow<W> {
            Narrow {
                cols: Vec::with_capacity(rows),
                vals: Vec::with_capacity(rows),
                rhs: Vec::with_capacity(rows),
            }
        }
        fn take<const W: usize>(to: &mut Narrow<W>, c: &[usize; 3], v: &[f64; 3], rhs: f64) {
            to.cols.push(std::array::from_fn(|k| c[k]));
            to.vals.push(std::array::from_fn(|k| v[k]));
            to.rhs.push(rhs);
        }
        let m = rows.rhs.len();
        let (mut one, mut two, mut three) = (lane::<1>(m), lane::<2>(m), lane::<3>(m));
        for ((c, v), &rhs) in rows.cols.iter().zip(&rows.vals).zip(&rows.rhs) {
            // the entries in use come first (see [`narrow`])
            match v.iter().rposition(|&x| x != 0.0).map_or(1, |k| k + 1) {
                1 => take(&mut one, c, v, rhs),
                2 => take(&mut two, c, v, rhs),
                _ => take(&mut three, c, v, rhs),
            }
        }
        let rhs = [&one.rhs[..], &two.rhs[..], &three.rhs[..]].concat();
        Self {
            one,
            two,
            three,
            rhs,
        }
    }

    /// Where the second and third lanes begin.
    fn ends(&self) -> (usize, usize) {
        let a = self.one.rhs.len();
        (a, a + self.two.rhs.len())
    }

    fn dot(&self, r: usize, x: &[f64]) -> f64 {
        let (a, b) = self.ends();
        if r < a {
            self.one.dot(r, x)
        } else if r < b {
            self.two.dot(r - a, x)
        } else {
            self.three.dot(r - b, x)
        }
    }

    /// `y −= Σ_r row_r · z_r`.
    fn sub_transposed(&self, z: &[f64], y: &mut [f64]) {
        let (a, b) = self.ends();
        self.one.sub_transposed(&z[..a], y);
        self.two.sub_transposed(&z[a..b], y);
        self.three.sub_transposed(&z[b..], y);
    }

    /// `y += Σ_r row_r · z_r`.
    fn add_transposed(&self, z: &[f64], y: &mut [f64]) {
        let (a, b) = self.ends();
        self.one.add_transposed(&z[..a], y);
        self.two.add_transposed(&z[a..b], y);
        self.three.add_transposed(&z[b..], y);
    }

    /// `g·x` of every row into `out`.
    fn products(&self, x: &[f64], out: &mut [f64]) {
        let (a, b) = self.ends();
        let (first, rest) = out.split_at_mut(a);
        let (second, third) = rest.split_at_mut(b - a);
        self.one.products(x, first);
        self.two.products(x, second);
        self.three.products(x, third);
    }

    /// The lower parts of `g gᵀ`, row by row ([`System::outer`]).
    fn outer(&self) -> Vec<(usize, f64)> {
        let mut out = Vec::with_capacity(
            self.one.rhs.len() + 3 * self.two.rhs.len() + 6 * self.three.rhs.len(),
        );
        for (c, v) in self.one.cols.iter().zip(&self.one.vals) {
            outer(c, v, &mut out);
        }
        for (c, v) in self.two.cols.iter().zip(&self.two.vals) {
            outer(c, v, &mut out);
        }
        for (c, v) in self.three.cols.iter().zip(&self.three.vals) {
            outer(c, v, &mut out);
        }
        out
    }
}

impl System {
    fn new(program: &Program) -> Option<Self> {
        let n = program.n;
        let dim = 3 * (n + 1);
        let mut fixed = vec![false; dim];
        let mut used = vec![false; dim];
        for rows in [program.eq, program.le] {
            for &c in &rows.cols {
                used[position(n, c)] = true;
            }
        }
        let mut moving = RowSet::new();
        let mut slots = Vec::new();
        for r in 0..program.eq.len() {
            let cols: Vec<usize> = program.eq.row(r).map(|(c, _)| position(n, c)).collect();
            match cols.len() {
                0 => {}
                1 => fixed[cols[0]] = true,
                _ => {
                    let slot = 3 * (cols.iter().min()? / 3) + 2;
                    if cols.iter().any(|&c| c.abs_diff(slot) > BAND) || used[slot] {
                        return None;
                    }
                    used[slot] = true;
                    slots.push(slot);
                    moving.push(program.eq.row(r), 0.0);
                }
            }
        }
        // an `a` column or a ν slot that no row names is held at zero
        for i in 0..=n {
            fixed[3 * i + 1] |= !used[3 * i + 1];
            fixed[3 * i + 2] = !used[3 * i + 2];
        }
        let eq = narrow::<4>(&moving, n, &fixed)?;
        let mut le_rows = program.le.clone();
        le_rows.reserve(n + 1, n + 1);
        // b ≥ 0 at every free node
        for i in 0..=n {
            if !fixed[3 * i] {
                le_rows.push(std::iter::once((i, -1.0)), 0.0);
            }
        }
        let le = Lanes::split(&narrow::<3>(&le_rows, n, &fixed)?);
        let outer = le.outer();
        Some(Self {
            n,
            dim,
            fixed,
            eq,
            slots,
            le,
            outer,
        })
    }

    /// A strictly feasible start: `start` (layout columns) scaled down until every row has
    /// room (the equalities are homogeneous, so the scaled point keeps them), or without one
    /// the same small `b` at every free node and `a = 0`.
    fn start(&self, start: Option<&[f64]>) -> Option<Vec<f64>> {
        let n = self.n;
        let mut x = vec![0.0; self.dim];
        for i in 0..=n {
            match start {
                Some(s) if s.len() >= 2 * (n + 1) => {
                    x[3 * i] = s[i].max(0.0);
                    x[3 * i + 1] = s[n + 1 + i];
                }
                _ => x[3 * i] = 1.0,
            }
        }
        for c in 0..self.dim {
            if self.fixed[c] {
                x[c] = 0.0;
            }
        }
        let mut worst = 0.0f64;
        for r in 0..self.le.rhs.len() {
            let g = self.le.dot(r, &x);
            if g > 0.0 {
                if self.le.rhs[r] <= 0.0 {
                    return None;
                }
                worst = worst.max(g / self.le.rhs[r]);
            }
        }
        let room = if start.is_some() { 0.9 } else { 0.5 };
        let scale = room / worst.max(room);
        if scale.is_nan() || scale <= 0.0 || !scale.is_finite() {
            return None;
        }
        x.iter_mut().for_each(|v| *v *= scale);
        Some(x)
    }
}

/// Solves `program` from `start` (layout columns: `b` then `a`, any point that keeps the
/// equalities; else a slow uniform start); `None` when it does not converge (or the rows do
/// not fit the band).
pub(super) fn solve(program: &Program, start: Option<&[f64]>) -> Option<Solution> {
    let n = program.n;
    if n < 2 {
        return None;
    }
    let sys = System::new(program)?;
    let mut x = sys.start(start).or_else(|| sys.start(None))?;
    if (0..=n).any(|i| !sys.fixed[3 * i] && x[3 * i] <= 0.0) {
        x = sys.start(None)?;
    }
    iterate(&sys, program.w, program.early, x)
}

/// The Newton matrix `H + Gᵀ W G` with the equalities (fixed columns as identity), `W =
/// z / s`, added to `kkt` (which holds `H`), regularised; and its regularisation.
fn assemble(sys: &System, s: &[f64], z: &[f64], kkt: &mut Band) -> f64 {
    let eq = &sys.eq;
    let w = BAND + 1;
    let (a, b) = sys.le.ends();
    let (first, rest) = sys.outer.split_at(a);
    let (second, third) = rest.split_at(3 * (b - a));
    for (stride, outer, range) in [(1, first, 0..a), (3, second, a..b), (6, third, b..s.len())] {
        for ((o, &sr), &zr) in outer
            .chunks_exact(stride)
            .zip(&s[range.clone()])
            .zip(&z[range])
        {
            let wr = zr / sr;
            for &(at, g) in o {
                kkt.v[at] += wr * g;
            }
        }
    }
    for (k, &slot) in sys.slots.iter().enumerate() {
        let (c, v) = (&eq.cols[k], &eq.vals[k]);
        for e in 0..4 {
            kkt.add(slot, c[e], v[e]);
        }
    }
    // (node by node: `b`, `a`, then the ν slot)
    let nodes = || kkt.v.chunks_exact(3 * w).zip(sys.fixed.chunks_exact(3));
    let mut diag_scale = 0.0f64;
    for (v, fixed) in nodes() {
        for k in 0..2 {
            if !fixed[k] {
                diag_scale = diag_scale.max(v[k * w].abs());
            }
        }
    }
    let reg = 1e-13 * diag_scale.max(1.0);
    let nodes = kkt.v.chunks_exact_mut(3 * w).zip(sys.fixed.chunks_exact(3));
    for (v, fixed) in nodes {
        for k in 0..3 {
            let sign = if k == 2 { -1.0 } else { 1.0 };
            v[k * w] = if fixed[k] { 1.0 } else { v[k * w] + sign * reg };
        }
    }
    reg
}

/// The iterate and the work vectors of [`iterate`].
struct State {
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
    nu: Vec<f64>,
    /// Dual and equality residuals.
    rd: Vec<f64>,
    req: Vec<f64>,
    /// `Gᵀ z` (the rows' part of the dual residual).
    gz: Vec<f64>,
    /// The right-hand side of the predictor's Newton system: `−(∇f + Aᵀν)` at the free
    /// columns (that is `−rd − Gᵀ(−z)`), `−req` at the ν slots.
    base: Vec<f64>,
    /// The corrector's complementarity target over `s`: `(σμ − ds∘dz) / s`.
    t: Vec<f64>,
}

/// The rows' part of a Newton direction from `dx`: `gd = g·dx` (`ds = −gd`) and `dz = (−s∘z
/// + s∘t − z∘ds) / s` (`t` only with `CORRECTOR`), in one pass over the rows of `lane`
/// (whose `s`, `z`, `t`, `gd`, `dz` are the slices given); returns the largest step in
/// `(0, 1]` that keeps their `s` and `z` nonnegative.
fn lane_steps<const W: usize, const CORRECTOR: bool>(
    lane: &Narrow<W>,
    dx: &[f64],
    (s, z, t): (&[f64], &[f64], &[f64]),
    gd: &mut [f64],
    dz: &mut [f64],
) -> f64 {
    let mut alpha = 1.0f64;
    let m = lane.cols.len();
    let (vals, s, z, t) = (&lane.vals[..m], &s[..m], &z[..m], &t[..m]);
    let (gd, dz) = (&mut gd[..m], &mut dz[..m]);
    for r in 0..m {
        let (c, v) = (&lane.cols[r], &vals[r]);
        let g: f64 = (0..W).map(|k| v[k] * dx[c[k]]).sum();
        gd[r] = g;
        let (sr, zr) = (s[r], z[r]);
        let e = if CORRECTOR { t[r] } else { 0.0 };
        let d = e - zr * (sr - g) / sr;
        dz[r] = d;
        // (`<` as `f64::min`: a NaN ratio leaves the step)
        if g > 0.0 && sr / g < alpha {
            alpha = sr / g;
        }
        if d < 0.0 && -zr / d < alpha {
            alpha = -zr / d;
        }
    }
    alpha
}

impl Lanes {
    /// [`lane_steps`] of every lane: `gd`, `dz` and the largest step over all rows.
    fn steps<const CORRECTOR: bool>(
        &self,
        dx: &[f64],
        (s, z, t): (&[f64], &[f64], &[f64]),
        gd: &mut [f64],
        dz: &mut [f64],
    ) -> f64 {
        let (a, b) = self.ends();
        let part = |lo: usize, hi: usize| (&s[lo..hi], &z[lo..hi], &t[lo..hi]);
        let (gd1, rest) = gd.split_at_mut(a);
        let (gd2, gd3) = rest.split_at_mut(b - a);
        let (dz1, rest) = dz.split_at_mut(a);
        let (dz2, dz3) = rest.split_at_mut(b - a);
        let m = s.len();
        lane_steps::<1, CORRECTOR>(&self.one, dx, part(0, a), gd1, dz1)
            .min(lane_steps::<2, CORRECTOR>(
                &self.two,
                dx,
                part(a, b),
                gd2,
                dz2,
            ))
            .min(lane_steps::<3, CORRECTOR>(
                &self.three,
                dx,
                part(b, m),
                gd3,
                dz3,
            ))
    }
}

impl State {
    /// The Newton direction for the complementarity target `−s∘z` (the predictor) or, with
    /// `corrector`, `−s∘z + s∘t`: `dx` (with `dν` at the ν slots) into `d`, then `g·dx` (the
    /// slacks' step is its negative, `ds = −g·dx`: kept unnegated, a pass over the rows less)
    /// and `dz`; returns the largest step in `(0, 1]` that keeps `s` and `z` nonnegative.
    fn direction(
        &self,
        sys: &System,
        factor: &Band,
        corrector: bool,
        dirs: [&mut [f64]; 3],
    ) -> f64 {
        let [d, gd, dz] = dirs;
        if corrector {
            d.copy_from_slice(&self.base);
            // (the rows name free columns only, never a ν slot)
            sys.le.sub_transposed(&self.t, d);
            factor.solve(d);
        } else {
            factor.solve_from(Some(&self.base), d);
        }
        let rows = (&self.s[..], &self.z[..], &self.t[..]);
        if corrector {
            sys.le.steps::<true>(d, rows, gd, dz)
        } else {
            sys.le.steps::<false>(d, rows, gd, dz)
        }
    }

    /// The residuals and the predictor's right-hand side at the iterate, `grad` the time's
    /// gradient there.
    fn residuals(&mut self, sys: &System, grad: &[f64]) {
        // (`gz` and `base` are zero here: from the start, then cleared as they are used up)
        sys.le.add_transposed(&self.z, &mut self.gz);
        // Aᵀν first into `base`
        sys.eq.add_transposed(&self.nu, &mut self.base);
        for c in 0..sys.dim {
            if sys.fixed[c] {
                self.rd[c] = 0.0;
                self.base[c] = 0.0;
            } else {
                let g = grad[c] + self.base[c];
                self.rd[c] = g + self.gz[c];
                self.base[c] = -g;
            }
            self.gz[c] = 0.0;
        }
        sys.eq.products(&self.x, &mut self.req);
        for (k, &slot) in sys.slots.iter().enumerate() {
            self.base[slot] = -self.req[k];
        }
    }
}

/// Mehrotra's predictor–corrector from the strictly feasible `x`.
fn iterate(sys: &System, w: &[f64], early: Option<Early>, x: Vec<f64>) -> Option<Solution> {
    let (n, dim, m) = (sys.n, sys.dim, sys.le.rhs.len());
    let mut s = vec![0.0; m];
    sys.le.products(&x, &mut s);
    for (s, rhs) in s.iter_mut().zip(&sys.le.rhs) {
        *s = rhs - *s;
    }
    let mut grad = vec![0.0; dim];
    let mut hess = Band::new(dim);
    let mu0 = (time(n, w, &x, &mut grad, &mut hess) / m as f64).max(1e-12);
    let mut st = State {
        z: s.iter().map(|&v| mu0 / v.max(1e-12)).collect(),
        x,
        s,
        nu: vec![0.0; sys.slots.len()],
        rd: vec![0.0; dim],
        req: vec![0.0; sys.slots.len()],
        gz: vec![0.0; dim],
        base: vec![0.0; dim],
        t: vec![0.0; m],
    };
    let mut d = vec![0.0; dim];
    let (mut gd, mut dz) = (vec![0.0; m], vec![0.0; m]);
    let mut asked = false;
    for iteration in 0..MAX_ITER {
        let f = time(n, w, &st.x, &mut grad, &mut hess);
        if !f.is_finite() {
            return None;
        }
        st.residuals(sys, &grad);
        let gap: f64 = st.s.iter().zip(&st.z).map(|(a, b)| a * b).sum();
        let mu = gap / m as f64;
        let layout = |x: &[f64]| {
            let mut out = vec![0.0; 2 * (n + 1)];
            for i in 0..=n {
                out[i] = x[3 * i];
                out[n + 1 + i] = x[3 * i + 1];
            }
            out
        };
        let stop = gap <= GAP * f
            && inf_norm(&st.rd) <= DUAL_RESIDUAL * (1.0 + inf_norm(&grad))
            && inf_norm(&st.req) <= RESIDUAL * (1.0 + inf_norm(&st.x));
        let ask = early.filter(|e| !asked && !stop && gap <= e.gap * f);
        asked |= ask.is_some();
        if stop || ask.is_some_and(|e| (e.check)(&layout(&st.x))) {
            return Some(Solution {
                x: layout(&st.x),
                time: f,
                iterations: iteration,
            });
        }
        assemble(sys, &st.s, &st.z, &mut hess);
        let factor = hess.factor()?;
        // (`gd`: `g·dx`, the slacks' step negated)
        let alpha = st.direction(sys, &factor, false, [&mut d, &mut gd, &mut dz]);
        let mut mu_a = 0.0;
        for ((&s, &z), (&gd, &dz)) in st.s.iter().zip(&st.z).zip(gd.iter().zip(&dz)) {
            mu_a += (s - alpha * gd) * (z + alpha * dz);
        }
        let sigma = (mu_a / m as f64 / mu).powi(3).clamp(0.0, 1.0);
        for ((t, &s), (&gd, &dz)) in st.t.iter_mut().zip(&st.s).zip(gd.iter().zip(&dz)) {
            *t = (sigma * mu + gd * dz) / s;
        }
        let alpha = 0.99 * st.direction(sys, &factor, true, [&mut d, &mut gd, &mut dz]);
        for (k, &slot) in sys.slots.iter().enumerate() {
            st.nu[k] += alpha * d[slot];
        }
        // (and `base` cleared for the next residuals)
        let node = st.x.chunks_exact_mut(3).zip(st.base.chunks_exact_mut(3));
        for ((x, base), d) in node.zip(d.chunks_exact(3)) {
            x[0] += alpha * d[0];
            x[1] += alpha * d[1];
            base.fill(0.0);
        }
        for ((s, z), (&gd, &dz)) in st.s.iter_mut().zip(&mut st.z).zip(gd.iter().zip(&dz)) {
            *s -= alpha * gd;
            *z += alpha * dz;
        }
        hess = factor;
    }
    None
}

#[cfg(test)]
pub(super) mod tests {
    use super::super::convex::{solve_by, Bounds, Guess, JerkBound, Solver};
    use super::super::grid::Grid;
    use super::super::spline::JointSpline;
    use super::super::topp::topp_grid;
    use rand::{Rng, SeedableRng};

    /// Random 6-joint paths of 5–12 waypoints in the middle half of the Agilus' range, with
    /// the first jerk-limited program's reference speed (the reachability profile's).
    pub(in super::super) fn cases() -> Vec<(Grid, Bounds, crate::Joints, Vec<f64>)> {
        let limits = robots::Robot::agilus().limits;
        (0..6u64)
            .map(|seed| {
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(77 + seed);
                let n = rng.gen_range(5..=12);
                let points: Vec<crate::Joints> = (0..n)
                    .map(|_| {
                        std::array::from_fn(|j| {
                            let (lo, hi) = (limits.lower[j], limits.upper[j]);
                            0.5 * (lo + hi) + 0.5 * (hi - lo) * (rng.gen::<f64>() - 0.5)
                        })
                    })
                    .collect();
                let spline = JointSpline::new(&points).unwrap();
                let grid = Grid::new(&spline, 0.05, 3);
                let bounds = Bounds {
                    velocity: limits.max_velocity,
                    acceleration: limits.max_acceleration,
                };
                let reach = topp_grid(&grid, &bounds.velocity, &bounds.acceleration);
                let top = reach.x.iter().fold(0.0f64, |m, &b| m.max(b)).sqrt();
                let speed = reach.x.iter().map(|b| b.sqrt().max(0.05 * top)).collect();
                (grid, bounds, limits.max_jerk, speed)
            })
            .collect()
    }

    #[test]
    fn the_band_method_finds_clarabels_optimum() {
        for (k, (grid, bounds, jerk, speed)) in cases().into_iter().enumerate() {
            let jb = JerkBound {
                jerk,
                speed: &speed,
            };
            let ours = solve_by(&grid, &bounds, Some(jb), None, true, Solver::Banded).unwrap();
            let theirs = solve_by(&grid, &bounds, Some(jb), None, true, Solver::Clarabel).unwrap();
            let rel = (ours.time - theirs.time).abs() / theirs.time;
            eprintln!(
                "case {k}: {} nodes, band {:.7} s ({} its), clarabel {:.7} s ({} its), {rel:.1e}",
                grid.s.len(),
                ours.time,
                ours.iterations,
                theirs.time,
                theirs.iterations
            );
            // Clarabel stops at a relative gap of 1e-5 (with the tangent jerk rows up to 2.9e-5
            // below ours; at its gap of 1e-9, 4e-6–1e-5 below)
            assert!(rel < 4e-5, "case {k}: {rel:.2e}");
            // constraint generation from the solution's rows gives the same optimum
            let guess = Guess {
                b: &ours.b,
                a: &ours.a,
            };
            let again =
                solve_by(&grid, &bounds, Some(jb), Some(guess), true, Solver::Banded).unwrap();
            let rel = (again.time - ours.time).abs() / ours.time;
            assert!(rel < 1e-6, "case {k}: screened {rel:.2e}");
            // and from a guess far from it (the reference speed, at rest at the ends), one
            // joint's jerk rows at each interval's first node first
            let b: Vec<f64> = speed.iter().map(|v| v * v).collect();
            let far = Guess {
                b: &b,
                a: &vec![0.0; b.len()],
            };
            let first = solve_by(&grid, &bounds, Some(jb), Some(far), false, Solver::Banded);
            let rel = (first.unwrap().time - ours.time).abs() / ours.time;
            assert!(rel < 1e-6, "case {k}: first-program rows {rel:.2e}");
        }
    }
}

//! Time-optimal path parameterisation under velocity and acceleration limits on a grid of the
//! path parameter, by reachability analysis (the scheme of TOPP-RA, Pham & Pham 2018):
//! a backward pass computes the largest controllable `ṡ²` at each grid point, a forward pass
//! takes the largest admissible `s̈` at each. Each step is a two-variable LP in (`ṡ²`, `s̈`),
//! solved exactly by a monotone Newton iteration on a concave piecewise-linear function.

use super::path::{BlendedPath, Piece};
use crate::Joints;

/// The optimal profile on the grid: `s̈ = u[i]` is constant on `[s[i], s[i+1]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Grid of arc lengths `[rad]`.
    pub s: Vec<f64>,
    /// `ṡ²` at each grid point `[rad²/s²]`.
    pub x: Vec<f64>,
    /// `s̈` on each interval `[rad/s²]`.
    pub u: Vec<f64>,
    /// Time at each grid point `[s]`.
    pub t: Vec<f64>,
    /// Piece index of each interval.
    pub piece: Vec<usize>,
}

impl Profile {
    /// Duration of the profile `[s]`.
    pub fn duration(&self) -> f64 {
        *self.t.last().unwrap_or(&0.0)
    }

    /// Time `[s]` at which the profile reaches arc length `s`.
    pub fn time_at_s(&self, s: f64) -> f64 {
        let n = self.u.len();
        if n == 0 {
            return 0.0;
        }
        let i = self.s[1..n].partition_point(|&si| si <= s);
        let ds = (s - self.s[i]).max(0.0);
        let (v0, u) = (self.x[i].max(0.0).sqrt(), self.u[i]);
        // ṡ at s from ṡ² = x + 2 u ds; then dt = 2 ds / (ṡ0 + ṡ).
        let v1 = (self.x[i] + 2.0 * u * ds).max(0.0).sqrt();
        let dt = if v0 + v1 > 0.0 {
            2.0 * ds / (v0 + v1)
        } else {
            0.0
        };
        (self.t[i] + dt).min(self.t[i + 1])
    }

    /// Arc length, `ṡ`, `s̈` and interval index at time `t` (clamped).
    pub fn at(&self, t: f64) -> (f64, f64, f64, usize) {
        let n = self.u.len();
        if n == 0 {
            return (0.0, 0.0, 0.0, 0);
        }
        let t = t.clamp(0.0, self.duration());
        let i = self.t[1..n].partition_point(|&ti| ti <= t);
        let dt = t - self.t[i];
        let v0 = self.x[i].max(0.0).sqrt();
        let u = self.u[i];
        let s = (self.s[i] + v0 * dt + 0.5 * u * dt * dt).min(self.s[i + 1]);
        ((s), (v0 + u * dt).max(0.0), u, i)
    }
}

/// Bounds on `u` of the form `a·u + b·x ∈ [−A, A]`: for each joint at the start of the interval
/// and, with `x_{i+1} = x + 2Δu` substituted, at its end.
struct Row {
    a: [f64; 12],
    b: [f64; 12],
    lim: [f64; 12],
    /// Largest `x` from velocity limits and from rows with `a ≈ 0`.
    x_max: f64,
}

fn row(path: &BlendedPath, piece: usize, s0: f64, s1: f64, vmax: &Joints, amax: &Joints) -> Row {
    let (_, d1, d2) = path.eval_in(piece, s0);
    let (_, e1, e2) = path.eval_in(piece, s1);
    row_from([d1, d2], [e1, e2], s0, s1, vmax, amax)
}

/// The row of an interval `[s0, s1]` from `q'`, `q''` at its start (`d`) and end (`e`).
fn row_from(
    [d1, d2]: [Joints; 2],
    [e1, e2]: [Joints; 2],
    s0: f64,
    s1: f64,
    vmax: &Joints,
    amax: &Joints,
) -> Row {
    let d2s = 2.0 * (s1 - s0);
    let mut x_max = f64::INFINITY;
    let mut r = Row {
        a: [0.0; 12],
        b: [0.0; 12],
        lim: [0.0; 12],
        x_max,
    };
    for j in 0..6 {
        if d1[j].abs() > 1e-12 {
            x_max = x_max.min((vmax[j] / d1[j]).powi(2));
        }
        r.a[j] = d1[j];
        r.b[j] = d2[j];
        r.lim[j] = amax[j];
        r.a[6 + j] = e1[j] + d2s * e2[j];
        r.b[6 + j] = e2[j];
        r.lim[6 + j] = amax[j];
    }
    for k in 0..12 {
        if r.a[k].abs() <= 1e-12 && r.b[k].abs() > 1e-12 {
            x_max = x_max.min(r.lim[k] / r.b[k].abs());
        }
    }
    r.x_max = x_max;
    r
}

/// Lower and upper bound on `u` at `x` with their slopes in `x`.
fn u_bounds(r: &Row, x: f64) -> ((f64, f64), (f64, f64)) {
    let (mut lo, mut lo_slope) = (f64::NEG_INFINITY, 0.0);
    let (mut hi, mut hi_slope) = (f64::INFINITY, 0.0);
    for k in 0..12 {
        let a = r.a[k];
        if a.abs() <= 1e-12 {
            continue;
        }
        // (−A − b x)/a and (A − b x)/a, swapped when a < 0.
        let slope = -r.b[k] / a;
        let p = (-r.lim[k] - r.b[k] * x) / a;
        let q = (r.lim[k] - r.b[k] * x) / a;
        let (l, h) = if a > 0.0 { (p, q) } else { (q, p) };
        if l > lo || (l == lo && slope > lo_slope) {
            lo = l;
            lo_slope = slope;
        }
        if h < hi || (h == hi && slope < hi_slope) {
            hi = h;
            hi_slope = slope;
        }
    }
    ((lo, lo_slope), (hi, hi_slope))
}

/// Time-optimal profile along `path` from rest to rest. `step` is the largest grid spacing
/// `[rad]`; every piece gets at least `min_intervals` intervals.
pub fn topp(
    path: &BlendedPath,
    vmax: &Joints,
    amax: &Joints,
    step: f64,
    min_intervals: usize,
) -> Profile {
    let mut s = Vec::new();
    let mut piece = Vec::new();
    for (k, p) in path.pieces.iter().enumerate() {
        // On an arc, also at most 0.05 rad of turning per interval: the acceleration
        // is checked at both ends of each interval, and the turn bounds what lies between.
        let turn = match *p {
            Piece::Arc { angle, .. } => (angle / 0.05).ceil() as usize,
            Piece::Line { .. } => 0,
        };
        let n = ((p.length() / step).ceil() as usize)
            .max(min_intervals)
            .max(turn);
        for i in 0..n {
            s.push(path.offsets[k] + p.length() * i as f64 / n as f64);
            piece.push(k);
        }
    }
    s.push(path.length());
    let n = piece.len();
    if n == 0 {
        return Profile {
            s,
            x: vec![0.0],
            u: vec![],
            t: vec![0.0],
            piece,
        };
    }
    // Constraint rows at the start of each interval, evaluated on that interval's piece.
    let rows: Vec<Row> = (0..n)
        .map(|i| row(path, piece[i], s[i], s[i + 1], vmax, amax))
        .collect();
    passes(s, piece, &rows)
}

/// The time-optimal profile on the grid `grid` of a spline from rest to rest (the same
/// reachability analysis as [`topp`], constraints at both ends of each interval): linear in
/// the grid's size, for grids too large for the convex program.
pub fn topp_grid(grid: &super::grid::Grid, vmax: &Joints, amax: &Joints) -> Profile {
    let s = grid.s.clone();
    let n = grid.intervals();
    let piece = vec![0; n];
    if n == 0 {
        return Profile {
            s,
            x: vec![0.0],
            u: vec![],
            t: vec![0.0],
            piece,
        };
    }
    let rows: Vec<Row> = (0..n)
        .map(|i| {
            let (d, e) = (&grid.nodes[i], &grid.nodes[i + 1]);
            row_from([d[1], d[2]], [e[1], e[2]], s[i], s[i + 1], vmax, amax)
        })
        .collect();
    passes(s, piece, &rows)
}

/// The backward and forward passes over `rows` on the grid `s` (at least one interval).
fn passes(s: Vec<f64>, piece: Vec<usize>, rows: &[Row]) -> Profile {
    let n = piece.len();
    // Backward pass: largest controllable x at each grid point.
    let mut xc: Vec<f64> = vec![0.0; n + 1];
    for i in (0..n).rev() {
        let d2 = 2.0 * (s[i + 1] - s[i]);
        let next = xc[i + 1].min(if i + 1 == n { 0.0 } else { rows[i + 1].x_max });
        let r = &rows[i];
        // g(x) = H(x) − L(x), concave; H includes (next − x)/d2, L includes −x/d2.
        let g = |x: f64| {
            let ((lo, ls), (hi, hs)) = u_bounds(r, x);
            let (mut hi, mut hs) = (hi, hs);
            let reach = (next - x) / d2;
            if reach < hi || (reach == hi && -1.0 / d2 < hs) {
                hi = reach;
                hs = -1.0 / d2;
            }
            let (mut lo, mut ls) = (lo, ls);
            let floor = -x / d2;
            if floor > lo || (floor == lo && -1.0 / d2 > ls) {
                lo = floor;
                ls = -1.0 / d2;
            }
            (hi - lo, hs - ls)
        };
        let mut x = r.x_max.min(1e12);
        for _ in 0..60 {
            let (gv, gs) = g(x);
            if gv >= -1e-12 {
                break;
            }
            if gs >= 0.0 {
                x = 0.0;
                break;
            }
            let nx = x - gv / gs;
            if nx <= 0.0 {
                x = 0.0;
                break;
            }
            x = nx.min(x);
        }
        xc[i] = x.max(0.0);
    }
    // Forward pass: greatest admissible acceleration.
    let mut x = vec![0.0; n + 1];
    let mut u = vec![0.0; n];
    for i in 0..n {
        let d2 = 2.0 * (s[i + 1] - s[i]);
        let ((lo, _), (hi, _)) = u_bounds(&rows[i], x[i]);
        let mut ui = hi.min((xc[i + 1] - x[i]) / d2);
        if ui < lo {
            // Only by rounding: the backward pass made x[i] controllable.
            ui = lo.min(hi);
        }
        ui = ui.max(-x[i] / d2);
        let xn = (x[i] + d2 * ui).max(0.0);
        u[i] = (xn - x[i]) / d2;
        x[i + 1] = xn;
    }
    x[n] = 0.0;
    u[n - 1] = (x[n] - x[n - 1]) / (2.0 * (s[n] - s[n - 1]));
    let mut t = vec![0.0; n + 1];
    for i in 0..n {
        let v = x[i].sqrt() + x[i + 1].sqrt();
        let dt = if v > 0.0 {
            2.0 * (s[i + 1] - s[i]) / v
        } else {
            0.0
        };
        t[i + 1] = t[i] + dt;
    }
    Profile { s, x, u, t, piece }
}

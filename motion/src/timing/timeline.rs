//! The path parameter against time from a solution on a grid ([`super::convex`]): on each
//! interval the quintic in time that matches `s`, `ṡ` and `s̈` at both ends (exactly the
//! constant-acceleration parabola when the solution's `s̈` is constant on the interval), so
//! `s`, `ṡ`, `s̈` are continuous wherever the solution's `s̈` is and the jerk is bounded.

use super::convex::GridSolution;

/// `s(t)`: node times and, per interval, the quintic's coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// Time at each node `[s]`.
    pub t: Vec<f64>,
    /// Path parameter at each node `[rad]`.
    pub s: Vec<f64>,
    /// Per interval, `[c0 … c5]` of `s(t_i + τ) = Σ c_k τ^k`.
    coefficients: Vec<[f64; 6]>,
}

/// The quintic `Σ c_k τ^k` on `[0, T]` with `(s, ṡ, s̈)` = `start` at 0 and `end` at `T`.
pub fn quintic(start: [f64; 3], end: [f64; 3], duration: f64) -> [f64; 6] {
    let [s0, v0, a0] = start;
    let [s1, v1, a1] = end;
    let t = duration;
    if t <= 0.0 {
        return [s0, 0.0, 0.0, 0.0, 0.0, 0.0];
    }
    let d = s1 - s0 - v0 * t - 0.5 * a0 * t * t;
    let dv = v1 - v0 - a0 * t;
    let da = a1 - a0;
    let (t2, t3) = (t * t, t * t * t);
    [
        s0,
        v0,
        0.5 * a0,
        (20.0 * d - 8.0 * dv * t + da * t2) / (2.0 * t3),
        (-30.0 * d + 14.0 * dv * t - 2.0 * da * t2) / (2.0 * t3 * t),
        (12.0 * d - 6.0 * dv * t + da * t2) / (2.0 * t3 * t2),
    ]
}

/// Gauss–Legendre nodes and weights on [0, 1], 8 points.
const GL8: [(f64, f64); 8] = [
    (0.019_855_071_751_231_856, 0.050_614_268_145_188_13),
    (0.101_666_761_293_186_63, 0.111_190_517_226_687_24),
    (0.237_233_795_041_835_5, 0.156_853_322_938_943_64),
    (0.408_282_678_752_175_1, 0.181_341_891_689_180_98),
    (1.0 - 0.408_282_678_752_175_1, 0.181_341_891_689_180_98),
    (1.0 - 0.237_233_795_041_835_5, 0.156_853_322_938_943_64),
    (1.0 - 0.101_666_761_293_186_63, 0.111_190_517_226_687_24),
    (1.0 - 0.019_855_071_751_231_856, 0.050_614_268_145_188_13),
];

/// `∫₀^Δs dσ / √b(σ)` for `b(σ) = b0 + 2 a0 σ + (a1 − a0) σ² / Δs` (so `b(Δs) = b1`), with
/// `σ = Δs u²` from the slower end, which keeps the integrand smooth where `b` is small.
pub fn linear_time(b0: f64, b1: f64, a0: f64, h: f64) -> f64 {
    let k = (b1 - b0 - 2.0 * a0 * h) / (h * h);
    let b = |sigma: f64| (b0 + 2.0 * a0 * sigma + k * sigma * sigma).max(0.0);
    let from_start = b0 <= b1;
    let mut total = 0.0;
    for (u, w) in GL8 {
        let sigma = h * u * u;
        let at = if from_start { sigma } else { h - sigma };
        let v = b(at).sqrt();
        if v > 0.0 {
            total += w * 2.0 * h * u / v;
        }
    }
    total
}

impl Timeline {
    /// The timeline of `solution` on the grid `s`; `node_a`: the solution's `s̈` is per node
    /// (jerk-limited), else per interval.
    ///
    /// Interval durations: `2 Δs / (ṡ_i + ṡ_{i+1})` (exact for constant `s̈`), `∫ ds / ṡ`
    /// for `s̈` linear in `s` ([`linear_time`]), and
    /// `3 Δs / ṡ` for an interval that starts or ends at rest with zero `s̈` (the cubic start
    /// of a jerk-limited motion).
    pub fn new(s: &[f64], solution: &GridSolution, node_a: bool) -> Self {
        let n = s.len().saturating_sub(1);
        // at rest at both ends exactly (the solver's b there is 0 only to its tolerance)
        let mut b: Vec<f64> = solution.b.iter().map(|b| b.max(0.0)).collect();
        if let (Some(first), true) = (b.first_mut(), n > 0) {
            *first = 0.0;
        }
        if let (Some(last), true) = (b.last_mut(), n > 0) {
            *last = 0.0;
        }
        let v: Vec<f64> = b.iter().map(|x| x.sqrt()).collect();
        let mut t = Vec::with_capacity(n + 1);
        t.push(0.0);
        let mut coefficients = Vec::with_capacity(n);
        for i in 0..n {
            let h = s[i + 1] - s[i];
            let (a0, a1) = if node_a {
                (solution.a[i], solution.a[i + 1])
            } else {
                // consistent with b exactly: the parabola reaches ṡ_{i+1} at s_{i+1}
                let a = (b[i + 1] - b[i]) / (2.0 * h);
                (a, a)
            };
            let (w0, w1) = (v[i], v[i + 1]);
            // the program's first and last intervals start and end at rest with s̈ = 0
            let rest_start = node_a && n >= 2 && i == 0;
            let rest_end = node_a && n >= 2 && i + 1 == n;
            let (w0, w1, a0, a1) = match (rest_start, rest_end) {
                (true, _) => (0.0, w1, 0.0, a1),
                (_, true) => (w0, 0.0, a0, 0.0),
                _ => (w0, w1, a0, a1),
            };
            let dt = if h <= 0.0 {
                0.0
            } else if rest_start && w1 > 0.0 {
                3.0 * h / w1
            } else if rest_end && w0 > 0.0 {
                3.0 * h / w0
            } else if node_a && w0 + w1 > 0.0 {
                linear_time(b[i], b[i + 1], a0, h)
            } else if w0 + w1 > 0.0 {
                2.0 * h / (w0 + w1)
            } else {
                0.0
            };
            coefficients.push(quintic([s[i], w0, a0], [s[i + 1], w1, a1], dt));
            t.push(t[i] + dt);
        }
        Self {
            t,
            s: s.to_vec(),
            coefficients,
        }
    }

    /// Duration `[s]`.
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// `(s, ṡ, s̈, s⃛)` at time `t` (clamped to the timeline; at rest outside).
    pub fn at(&self, t: f64) -> (f64, f64, f64, f64) {
        let n = self.coefficients.len();
        if n == 0 || t <= 0.0 {
            return (self.s.first().copied().unwrap_or(0.0), 0.0, 0.0, 0.0);
        }
        if t >= self.duration() {
            return (self.s[n], 0.0, 0.0, 0.0);
        }
        let i = self.t[1..n].partition_point(|&ti| ti <= t);
        let x = t - self.t[i];
        let c = &self.coefficients[i];
        let s = c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
        let sd = c[1] + x * (2.0 * c[2] + x * (3.0 * c[3] + x * (4.0 * c[4] + x * 5.0 * c[5])));
        let sdd = 2.0 * c[2] + x * (6.0 * c[3] + x * (12.0 * c[4] + x * 20.0 * c[5]));
        let sddd = 6.0 * c[3] + x * (24.0 * c[4] + x * 60.0 * c[5]);
        (s.clamp(self.s[0], self.s[n]), sd, sdd, sddd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quintic_meets_both_ends_and_a_parabola_stays_one() {
        let c = quintic([0.5, 1.0, -2.0], [1.2, 0.3, 4.0], 0.7);
        let eval = |x: f64| {
            let s: f64 = (0..6).map(|k| c[k] * x.powi(k as i32)).sum();
            let v: f64 = (1..6).map(|k| k as f64 * c[k] * x.powi(k as i32 - 1)).sum();
            let a: f64 = (2..6)
                .map(|k| (k * (k - 1)) as f64 * c[k] * x.powi(k as i32 - 2))
                .sum();
            [s, v, a]
        };
        let end = eval(0.7);
        for (got, want) in end.iter().zip([1.2, 0.3, 4.0]) {
            assert!((got - want).abs() < 1e-12, "{end:?}");
        }
        // a parabola: s = 0.1 + 0.2 τ + 1.5 τ²
        let p = quintic(
            [0.1, 0.2, 3.0],
            [0.1 + 0.2 * 0.4 + 1.5 * 0.16, 0.2 + 1.2, 3.0],
            0.4,
        );
        assert!(p[3..].iter().all(|c| c.abs() < 1e-9), "{p:?}");
    }
}

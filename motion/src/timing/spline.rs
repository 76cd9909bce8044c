//! A natural cubic spline through joint-space points, parameterised by chord length `u`
//! `[rad]`: continuous in position, tangent and curvature (so a profile along it keeps the
//! joint accelerations continuous and the jerk bounded). Used for sections whose points lie
//! nearly on a smooth curve (the IK points of a straight Cartesian line).

use crate::Joints;

/// The spline: knots `u_i` and, per interval and joint, the cubic's coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpline {
    /// Chord-length parameter of each point `[rad]` (0 first).
    pub knots: Vec<f64>,
    /// Per interval and joint, `(a, b, c, d)` of `a + b t + c t² + d t³`, `t = u − u_i`.
    coefficients: Vec<[[f64; 4]; 6]>,
}

impl JointSpline {
    /// The natural cubic spline (zero second derivative at both ends) through `points`, or
    /// `None` for fewer than two points or two consecutive equal points.
    pub fn new(points: &[Joints]) -> Option<Self> {
        let n = points.len();
        if n < 2 {
            return None;
        }
        let mut knots = vec![0.0];
        for w in points.windows(2) {
            let d = (0..6)
                .map(|j| (w[1][j] - w[0][j]).powi(2))
                .sum::<f64>()
                .sqrt();
            if d < 1e-12 {
                return None;
            }
            knots.push(knots.last().copied().unwrap_or(0.0) + d);
        }
        let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
        let mut coefficients = vec![[[0.0; 4]; 6]; n - 1];
        for j in 0..6 {
            // Second derivatives m_i: tridiagonal system (Thomas algorithm), m_0 = m_{n-1} = 0.
            let mut m = vec![0.0; n];
            if n > 2 {
                let k = n - 2;
                let mut diag = vec![0.0; k];
                let mut rhs = vec![0.0; k];
                for i in 0..k {
                    diag[i] = 2.0 * (h[i] + h[i + 1]);
                    rhs[i] = 6.0
                        * ((points[i + 2][j] - points[i + 1][j]) / h[i + 1]
                            - (points[i + 1][j] - points[i][j]) / h[i]);
                }
                for i in 1..k {
                    let w = h[i] / diag[i - 1];
                    diag[i] -= w * h[i];
                    rhs[i] -= w * rhs[i - 1];
                }
                for i in (0..k).rev() {
                    let next = if i + 1 < k { m[i + 2] } else { 0.0 };
                    m[i + 1] = (rhs[i] - h[i + 1] * next) / diag[i];
                }
            }
            for i in 0..n - 1 {
                let (y0, y1, hi) = (points[i][j], points[i + 1][j], h[i]);
                coefficients[i][j] = [
                    y0,
                    (y1 - y0) / hi - hi * (2.0 * m[i] + m[i + 1]) / 6.0,
                    0.5 * m[i],
                    (m[i + 1] - m[i]) / (6.0 * hi),
                ];
            }
        }
        Some(Self {
            knots,
            coefficients,
        })
    }

    /// Total parameter length `[rad]`.
    pub fn length(&self) -> f64 {
        self.knots.last().copied().unwrap_or(0.0)
    }

    /// The smallest and largest value of joint `j` on the spline's interval `i` (between
    /// knots `i` and `i + 1`), exactly: at the ends or where the cubic's derivative vanishes.
    pub fn interval_range(&self, i: usize, j: usize) -> (f64, f64) {
        let [a, b, c, d] = self.coefficients[i][j];
        let h = self.knots[i + 1] - self.knots[i];
        let at = |t: f64| a + t * (b + t * (c + t * d));
        let mut lo = at(0.0).min(at(h));
        let mut hi = at(0.0).max(at(h));
        // b + 2c t + 3d t² = 0
        let mut roots = [f64::NAN; 2];
        if d.abs() > 1e-300 {
            let disc = 4.0 * c * c - 12.0 * d * b;
            if disc >= 0.0 {
                let r = disc.sqrt();
                roots = [(-2.0 * c + r) / (6.0 * d), (-2.0 * c - r) / (6.0 * d)];
            }
        } else if c.abs() > 1e-300 {
            roots[0] = -b / (2.0 * c);
        }
        for t in roots {
            if t > 0.0 && t < h {
                lo = lo.min(at(t));
                hi = hi.max(at(t));
            }
        }
        (lo, hi)
    }

    /// Number of intervals between knots.
    pub fn intervals(&self) -> usize {
        self.coefficients.len()
    }

    /// Position and the first three derivatives in `u` at `u` (clamped).
    pub fn eval(&self, u: f64) -> [Joints; 4] {
        let last = self.coefficients.len() - 1;
        let u = u.clamp(0.0, self.length());
        let i = self.knots[1..=last].partition_point(|&k| k <= u);
        let t = u - self.knots[i];
        let mut out = [[0.0; 6]; 4];
        for (j, &[a, b, c, d]) in self.coefficients[i].iter().enumerate() {
            out[0][j] = a + t * (b + t * (c + t * d));
            out[1][j] = b + t * (2.0 * c + 3.0 * t * d);
            out[2][j] = 2.0 * c + 6.0 * t * d;
            out[3][j] = 6.0 * d;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_every_point_with_continuous_curvature() {
        let pts: Vec<Joints> = (0..6)
            .map(|i| {
                let x = i as f64 * 0.1;
                [x, x * x, (3.0 * x).sin(), 0.2, -x, 0.5 * x]
            })
            .collect();
        let s = JointSpline::new(&pts).unwrap();
        for (i, p) in pts.iter().enumerate() {
            let q = s.eval(s.knots[i])[0];
            assert!((0..6).all(|j| (q[j] - p[j]).abs() < 1e-12), "point {i}");
        }
        for &k in &s.knots[1..s.knots.len() - 1] {
            let (a, b) = (s.eval(k - 1e-9), s.eval(k + 1e-9));
            for j in 0..6 {
                assert!((a[1][j] - b[1][j]).abs() < 1e-6, "tangent at {k}");
                assert!((a[2][j] - b[2][j]).abs() < 1e-6, "curvature at {k}");
            }
        }
        // natural ends
        assert!(s.eval(0.0)[2].iter().all(|v| v.abs() < 1e-12));
        assert!(s.eval(s.length())[2].iter().all(|v| v.abs() < 1e-9));
        assert!(JointSpline::new(&[[0.0; 6], [0.0; 6]]).is_none());
    }
}

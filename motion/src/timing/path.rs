//! The geometric path between two stops: straight joint-space segments joined by circular
//! blends (Kunz & Stilman, 2012) that pass each via point within a set distance.
//!
//! The path is parameterised by its arc length `s` `[rad]` (Euclidean in joint space), so that
//! `|q'(s)| = 1`; it is what the time parameterisation and the TOPP-RA comparison both follow.

use crate::Joints;

/// One piece of a [`BlendedPath`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    /// A straight segment `q(s) = start + s·direction`, `s ∈ [0, length]`.
    Line {
        /// Start of the segment `[rad]`.
        start: Joints,
        /// Unit direction.
        direction: Joints,
        /// Length `[rad]`.
        length: f64,
    },
    /// A circular arc `q(θ) = centre + radius·(x cos θ + y sin θ)`, `θ = s / radius ∈ [0, angle]`.
    Arc {
        /// Centre of the circle `[rad]`.
        centre: Joints,
        /// Unit vector from the centre to the start of the arc.
        x: Joints,
        /// Unit tangent at the start of the arc.
        y: Joints,
        /// Radius `[rad]`.
        radius: f64,
        /// Swept angle `[rad]`.
        angle: f64,
    },
}

impl Piece {
    /// Arc length of the piece `[rad]`.
    pub fn length(&self) -> f64 {
        match *self {
            Piece::Line { length, .. } => length,
            Piece::Arc { radius, angle, .. } => radius * angle,
        }
    }

    /// Position, first and second derivative with respect to arc length at local `s`.
    pub fn eval(&self, s: f64) -> (Joints, Joints, Joints) {
        match *self {
            Piece::Line {
                start, direction, ..
            } => {
                let mut q = [0.0; 6];
                for j in 0..6 {
                    q[j] = start[j] + s * direction[j];
                }
                (q, direction, [0.0; 6])
            }
            Piece::Arc {
                centre,
                x,
                y,
                radius,
                ..
            } => {
                let (sn, cs) = (s / radius).sin_cos();
                let (mut q, mut d1, mut d2) = ([0.0; 6], [0.0; 6], [0.0; 6]);
                for j in 0..6 {
                    let r = x[j] * cs + y[j] * sn;
                    q[j] = centre[j] + radius * r;
                    d1[j] = -x[j] * sn + y[j] * cs;
                    d2[j] = -r / radius;
                }
                (q, d1, d2)
            }
        }
    }
}

/// Straight segments with circular blends from one stop to the next.
#[derive(Debug, Clone, PartialEq)]
pub struct BlendedPath {
    /// The pieces in order.
    pub pieces: Vec<Piece>,
    /// Arc length at the start of each piece, plus the total length at the end.
    pub offsets: Vec<f64>,
    /// For each point given to [`BlendedPath::new`], the arc length where the path passes
    /// closest to it (the middle of its blend).
    pub marks: Vec<f64>,
}

fn sub(a: &Joints, b: &Joints) -> Joints {
    std::array::from_fn(|j| a[j] - b[j])
}
fn dot(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| a[j] * b[j]).sum()
}
fn norm(a: &Joints) -> f64 {
    dot(a, a).sqrt()
}
fn scale(a: &Joints, k: f64) -> Joints {
    a.map(|v| v * k)
}
fn axpy(a: &Joints, k: f64, b: &Joints) -> Joints {
    std::array::from_fn(|j| a[j] + k * b[j])
}

impl BlendedPath {
    /// Builds the path through `points` (first and last are stops), blending each interior point
    /// so that the path passes it within `deviation[i]` `[rad]` (Euclidean; so also per joint).
    /// Consecutive duplicates are skipped. A blend never takes more than half of either segment.
    pub fn new(points: &[Joints], deviation: &[f64]) -> Self {
        let mut pts: Vec<Joints> = Vec::with_capacity(points.len());
        let mut dev: Vec<f64> = Vec::with_capacity(points.len());
        // Which deduplicated point each given point is.
        let mut which = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            if pts.last().is_some_and(|l| norm(&sub(p, l)) < 1e-12) {
                which.push(pts.len() - 1);
                continue;
            }
            which.push(pts.len());
            pts.push(*p);
            dev.push(deviation.get(i).copied().unwrap_or(0.0));
        }
        let mut pieces = Vec::new();
        let mut mark = vec![0.0; pts.len()];
        let mut total = 0.0;
        if pts.len() >= 2 {
            let mut cursor = pts[0];
            for i in 1..pts.len() {
                let end_of_line;
                let mut blend = None;
                if i + 1 < pts.len() {
                    let d1 = sub(&pts[i], &pts[i - 1]);
                    let d2 = sub(&pts[i + 1], &pts[i]);
                    let (l1, l2) = (norm(&d1), norm(&d2));
                    let (y1, y2) = (scale(&d1, 1.0 / l1), scale(&d2, 1.0 / l2));
                    let alpha = dot(&y1, &y2).clamp(-1.0, 1.0).acos();
                    if alpha > 1e-9 && dev[i] > 0.0 && alpha < std::f64::consts::PI - 1e-6 {
                        let half = alpha / 2.0;
                        let l = (0.5 * l1)
                            .min(0.5 * l2)
                            .min(dev[i] * half.sin() / (1.0 - half.cos()));
                        let radius = l / half.tan();
                        let bis = sub(&y2, &y1);
                        let centre = axpy(&pts[i], radius / half.cos() / norm(&bis), &bis);
                        let start = axpy(&pts[i], -l, &y1);
                        let x = scale(&sub(&start, &centre), 1.0 / radius);
                        end_of_line = start;
                        blend = Some((
                            Piece::Arc {
                                centre,
                                x,
                                y: y1,
                                radius,
                                angle: alpha,
                            },
                            axpy(&pts[i], l, &y2),
                        ));
                    } else {
                        end_of_line = pts[i];
                    }
                } else {
                    end_of_line = pts[i];
                }
                let d = sub(&end_of_line, &cursor);
                let length = norm(&d);
                if length > 1e-12 {
                    pieces.push(Piece::Line {
                        start: cursor,
                        direction: scale(&d, 1.0 / length),
                        length,
                    });
                    total += length;
                }
                mark[i] = total;
                cursor = end_of_line;
                if let Some((arc, next)) = blend {
                    mark[i] = total + 0.5 * arc.length();
                    total += arc.length();
                    pieces.push(arc);
                    cursor = next;
                }
            }
        }
        let mut offsets = Vec::with_capacity(pieces.len() + 1);
        let mut acc = 0.0;
        for p in &pieces {
            offsets.push(acc);
            acc += p.length();
        }
        offsets.push(acc);
        let marks = which.iter().map(|&k| mark[k]).collect();
        Self {
            pieces,
            offsets,
            marks,
        }
    }

    /// Total arc length `[rad]`.
    pub fn length(&self) -> f64 {
        *self.offsets.last().unwrap_or(&0.0)
    }

    /// Index of the piece that holds arc length `s` (the later one at a boundary).
    pub fn piece_at(&self, s: f64) -> usize {
        let n = self.pieces.len();
        if n == 0 {
            return 0;
        }
        let k = self.offsets[..n].partition_point(|&o| o <= s);
        k.saturating_sub(1).min(n - 1)
    }

    /// Position, `dq/ds` and `d²q/ds²` at arc length `s` (clamped to the path).
    pub fn eval(&self, s: f64) -> (Joints, Joints, Joints) {
        let k = self.piece_at(s);
        self.eval_in(k, s)
    }

    /// Like [`BlendedPath::eval`], evaluated on piece `k` (for one-sided derivatives at a boundary).
    pub fn eval_in(&self, k: usize, s: f64) -> (Joints, Joints, Joints) {
        match self.pieces.get(k) {
            Some(p) => p.eval((s - self.offsets[k]).clamp(0.0, p.length())),
            None => ([0.0; 6], [0.0; 6], [0.0; 6]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blend_passes_within_deviation_and_is_tangent_continuous() {
        let pts = [
            [0.0; 6],
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.5, 0.0, 0.0, 0.0],
        ];
        let path = BlendedPath::new(&pts, &[0.0, 0.05, 0.0]);
        assert_eq!(path.pieces.len(), 3);
        // Closest approach to the via point.
        let n = 20000;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let s = path.length() * i as f64 / n as f64;
            let (q, _, _) = path.eval(s);
            best = best.min(norm(&sub(&q, &pts[1])));
        }
        assert!(best <= 0.05 + 1e-6 && best > 0.04, "closest {best}");
        // Tangent continuity at each boundary.
        for k in 1..path.pieces.len() {
            let s = path.offsets[k];
            let (qa, da, _) = path.eval_in(k - 1, s);
            let (qb, db, _) = path.eval_in(k, s);
            assert!(norm(&sub(&qa, &qb)) < 1e-12);
            assert!(norm(&sub(&da, &db)) < 1e-9);
        }
        let (q_end, _, _) = path.eval(path.length());
        assert!(norm(&sub(&q_end, &pts[2])) < 1e-12);
    }
}

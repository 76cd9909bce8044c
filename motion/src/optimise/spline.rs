//! Uniform cubic B-splines in time: the trajectory the QP optimiser returns.
//!
//! The derivatives of a B-spline are B-splines whose control points are scaled differences of
//! the original ones, and a B-spline lies in the convex hull of its control points: bounds on
//! the control points and their differences bound position, velocity, acceleration and jerk
//! everywhere, so the limits are linear inequalities.

// Joint-indexed loops mirror the formulas (q_j, c_{k,j}) and stay.
#![allow(clippy::needless_range_loop)]

use crate::sample::{Sample, Timed};
use crate::Joints;

/// A uniform cubic B-spline trajectory: `control.len() − 3` intervals of `spacing` seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct SplineTrajectory {
    /// Control points `[rad]`.
    pub control: Vec<Joints>,
    /// Knot spacing `[s]`.
    pub spacing: f64,
}

/// Basis weights of the four control points of an interval and of their derivatives at local
/// parameter `u ∈ [0, 1]` (derivatives per unit `u`).
pub fn basis(u: f64) -> [[f64; 4]; 4] {
    let (u2, u3) = (u * u, u * u * u);
    let w = 1.0 - u;
    [
        [
            w * w * w / 6.0,
            (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0,
            (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0,
            u3 / 6.0,
        ],
        [
            -w * w / 2.0,
            (3.0 * u2 - 4.0 * u) / 2.0,
            (-3.0 * u2 + 2.0 * u + 1.0) / 2.0,
            u2 / 2.0,
        ],
        [w, 3.0 * u - 2.0, -3.0 * u + 1.0, u],
        [-1.0, 3.0, -3.0, 1.0],
    ]
}

impl SplineTrajectory {
    /// Number of intervals.
    pub fn intervals(&self) -> usize {
        self.control.len().saturating_sub(3)
    }

    /// Interval index and local parameter at time `t` (clamped).
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let k = self.intervals();
        if k == 0 {
            return (0, 0.0);
        }
        let x = (t / self.spacing).clamp(0.0, k as f64);
        let i = (x.floor() as usize).min(k - 1);
        (i, x - i as f64)
    }
}

impl Timed for SplineTrajectory {
    fn duration(&self) -> f64 {
        self.intervals() as f64 * self.spacing
    }

    fn sample_at(&self, t: f64) -> Sample {
        let (i, u) = self.locate(t);
        let b = basis(u);
        let h = self.spacing;
        let scale = [1.0, 1.0 / h, 1.0 / (h * h), 1.0 / (h * h * h)];
        let mut out = [[0.0; 6]; 4];
        if self.control.len() >= 4 {
            for (d, row) in b.iter().enumerate() {
                for (k, w) in row.iter().enumerate() {
                    for j in 0..6 {
                        out[d][j] += w * scale[d] * self.control[i + k][j];
                    }
                }
            }
        }
        Sample {
            time: t,
            positions: out[0],
            velocities: out[1],
            accelerations: out[2],
            jerks: out[3],
        }
    }
}

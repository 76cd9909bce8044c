//! A grid of the path parameter of a [`JointSpline`] with the path's derivatives at each node:
//! what the convex time-optimal parameterisation ([`super::convex`]) constrains.

use super::spline::JointSpline;
use crate::Joints;

/// Nodes `s_0 < … < s_N` of the spline's parameter with `q`, `q'`, `q''` at each node and `q'''`
/// on each interval (constant there: the spline is cubic between its knots, and every grid
/// interval lies between two knots).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Parameter at each node `[rad]`.
    pub s: Vec<f64>,
    /// `q`, `q'` and `q''` at each node.
    pub nodes: Vec<[Joints; 3]>,
    /// `q'''` on each interval.
    pub third: Vec<Joints>,
    /// `q'` and `q''` at the middle of each interval.
    pub mids: Vec<[Joints; 2]>,
    /// Node index of each knot of the spline (the waypoints it passes).
    pub knots: Vec<usize>,
}

/// How many grid intervals a spline interval of length `h` `[rad]` gets: `ceil(h / step)`, at
/// least `min_per_knot`.
pub fn intervals_for(h: f64, step: f64, min_per_knot: usize) -> usize {
    ((h / step).ceil() as usize).max(min_per_knot).max(1)
}

impl Grid {
    /// The grid on `spline` with at most `step` `[rad]` between nodes and at least
    /// `min_per_knot` intervals between consecutive knots.
    pub fn new(spline: &JointSpline, step: f64, min_per_knot: usize) -> Self {
        let k = &spline.knots;
        let total: usize = k
            .windows(2)
            .map(|w| intervals_for(w[1] - w[0], step, min_per_knot))
            .sum();
        let mut s = Vec::with_capacity(total + 1);
        let mut third = Vec::with_capacity(total);
        let mut knots = Vec::with_capacity(k.len());
        for w in k.windows(2) {
            knots.push(s.len());
            let n = intervals_for(w[1] - w[0], step, min_per_knot);
            let mid = spline.eval(0.5 * (w[0] + w[1]))[3];
            for i in 0..n {
                s.push(w[0] + (w[1] - w[0]) * i as f64 / n as f64);
                third.push(mid);
            }
        }
        knots.push(s.len());
        s.push(spline.length());
        let nodes = s
            .iter()
            .map(|&u| {
                let [q, d1, d2, _] = spline.eval(u);
                [q, d1, d2]
            })
            .collect();
        let mids = s
            .windows(2)
            .map(|w| {
                let [_, d1, d2, _] = spline.eval(0.5 * (w[0] + w[1]));
                [d1, d2]
            })
            .collect();
        Self {
            s,
            nodes,
            third,
            mids,
            knots,
        }
    }

    /// Number of intervals.
    pub fn intervals(&self) -> usize {
        self.s.len().saturating_sub(1)
    }
}

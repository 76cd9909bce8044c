//! A grid of the path parameter of a [`JointSpline`] with the path's derivatives at each node:
//! what the convex time-optimal parameterisation ([`super::convex`]) constrains.
//!
//! The grid follows the spline's knots where they lie far apart (each knot a node, each knot
//! interval cut into at least `min_per_knot` grid intervals of at most `step`) and runs over
//! them where they lie close (a dense path, such as the IK points of a line 1 mrad apart): a
//! run of knot intervals each shorter than `step / min_per_knot` keeps a knot as a node only
//! every `step` (and at most an eighth of the section's length), so the grid's size follows
//! the path's length, not its number of points. The path itself is the spline through every
//! point either way.

use super::spline::JointSpline;
use crate::Joints;

/// Nodes `s_0 < … < s_N` of the spline's parameter with `q`, `q'`, `q''` at each node and the
/// mean `q'''` on each interval (exact where the interval lies between two knots: the spline
/// is cubic there).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Parameter at each node `[rad]`.
    pub s: Vec<f64>,
    /// `q`, `q'` and `q''` at each node.
    pub nodes: Vec<[Joints; 3]>,
    /// The mean `q'''` on each interval.
    pub third: Vec<Joints>,
    /// `q'` and `q''` at the middle of each interval.
    pub mids: Vec<[Joints; 2]>,
    /// Node index of each knot of the spline (the waypoints it passes), `None` for a knot the
    /// grid runs over.
    pub knots: Vec<Option<usize>>,
}

/// How many grid intervals a spline interval of length `h` `[rad]` gets: `ceil(h / step)`, at
/// least `min_per_knot`.
pub fn intervals_for(h: f64, step: f64, min_per_knot: usize) -> usize {
    ((h / step).ceil() as usize).max(min_per_knot).max(1)
}

/// Most turning of the path's tangent `[rad]` over one grid interval in a run of close
/// knots (`|q''| Δs`, the tangent being of unit length).
pub const TURN: f64 = 0.05;

/// The grid's parameter values on the knot intervals `lengths` `[rad]` whose tangent turns by
/// `turns` `[rad]` (see the module docs) and, per knot, its node index or `None`.
pub fn parameters(
    lengths: &[f64],
    turns: &[f64],
    step: f64,
    min_per_knot: usize,
) -> (Vec<f64>, Vec<Option<usize>>) {
    let min_per_knot = min_per_knot.max(1);
    let short = |h: f64| h * (min_per_knot as f64) < step;
    let total: f64 = lengths.iter().sum();
    let dense_step = step.min(total / 8.0);
    let mut s = Vec::new();
    let mut knots = Vec::with_capacity(lengths.len() + 1);
    let (mut at, mut turned) = (0.0, 0.0);
    for (i, &h) in lengths.iter().enumerate() {
        let turn = turns.get(i).copied().unwrap_or(0.0);
        let before_short = i == 0 || short(lengths[i - 1]);
        let far = s.last().is_none_or(|&last| at - last >= dense_step);
        if i == 0 || !short(h) || !before_short || far || turned + turn > TURN {
            knots.push(Some(s.len()));
            turned = 0.0;
            let n = if short(h) {
                ((turn / TURN).ceil() as usize).clamp(1, min_per_knot)
            } else {
                intervals_for(h, step, min_per_knot)
            };
            for k in 0..n {
                s.push(at + h * k as f64 / n as f64);
            }
        } else {
            knots.push(None);
        }
        turned += turn;
        at += h;
    }
    knots.push(Some(s.len()));
    s.push(at);
    (s, knots)
}

impl Grid {
    /// The grid on `spline` with at most `step` `[rad]` between nodes and at least
    /// `min_per_knot` intervals between consecutive knots that lie `step / min_per_knot` or
    /// more apart (see the module docs).
    pub fn new(spline: &JointSpline, step: f64, min_per_knot: usize) -> Self {
        let lengths: Vec<f64> = spline.knots.windows(2).map(|w| w[1] - w[0]).collect();
        // q'' is linear on each knot interval: its largest size at one of the ends
        let bend: Vec<f64> = spline
            .knots
            .iter()
            .map(|&u| spline.eval(u)[2].iter().fold(0.0f64, |m, x| m.max(x.abs())))
            .collect();
        let turns: Vec<f64> = (0..lengths.len())
            .map(|i| lengths[i] * bend[i].max(bend[i + 1]))
            .collect();
        let (mut s, knots) = parameters(&lengths, &turns, step, min_per_knot);
        if let Some(last) = s.last_mut() {
            *last = spline.length();
        }
        let nodes: Vec<[Joints; 3]> = s
            .iter()
            .map(|&u| {
                let [q, d1, d2, _] = spline.eval(u);
                [q, d1, d2]
            })
            .collect();
        let third = s
            .windows(2)
            .zip(nodes.windows(2))
            .map(|(w, n)| std::array::from_fn(|j| (n[1][2][j] - n[0][2][j]) / (w[1] - w[0])))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_knots_are_nodes_and_close_ones_are_run_over() {
        // two long intervals, then 100 of 1 mrad, then a long one
        let mut lengths = vec![0.1, 0.03];
        lengths.extend(std::iter::repeat_n(1e-3, 100));
        lengths.push(0.2);
        let mut turns = vec![0.0; lengths.len()];
        let (s, knots) = parameters(&lengths, &turns, 0.05, 3);
        assert_eq!(knots.len(), lengths.len() + 1);
        // 0.1 → 3 intervals, 0.03 → 3, the 1 mrad run: a node every 50 mrad and at its end
        assert_eq!(knots[..3], [Some(0), Some(3), Some(6)]);
        assert_eq!(knots[3], None);
        let nodes_in_run = knots[2..103].iter().filter(|k| k.is_some()).count();
        assert!((2..=4).contains(&nodes_in_run), "{nodes_in_run}");
        assert!(
            knots[102].is_some(),
            "the knot before a long interval is a node"
        );
        assert!(s
            .windows(2)
            .all(|w| w[1] > w[0] && w[1] - w[0] <= 0.05 + 1e-12));
        let total: f64 = lengths.iter().sum();
        assert!((s[s.len() - 1] - total).abs() < 1e-12);
        for (k, node) in knots.iter().enumerate() {
            if let Some(i) = node {
                let at: f64 = lengths[..k].iter().sum();
                assert!((s[*i] - at).abs() < 1e-12, "knot {k}");
            }
        }
        // a sharp turn in the run: its knots become nodes, cut into up to three
        turns[40] = 0.12;
        let (bent, knots) = parameters(&lengths, &turns, 0.05, 3);
        assert!(knots[40].is_some() && knots[41].is_some());
        assert_eq!(knots[41].unwrap() - knots[40].unwrap(), 3);
        assert!(bent.len() > s.len());
    }
}

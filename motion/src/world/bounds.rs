//! Motion bounds: how far any point of the robot moves along a joint-space segment, per
//! joint and per pair, the certified free step, and the chain analysis behind them.

use nalgebra::Isometry3;

use super::{sphere_gap, ArmModel, CollisionWorld, Joints, Pair, WorldError};

impl CollisionWorld {
    /// Per joint, a bound on the distance of any point of the robot or the carried object
    /// from that joint's axis \[m\] (configuration independent: the sum of the chain's link
    /// lengths out to the body plus the body's reach).
    pub fn joint_reach(&self) -> Joints {
        self.joint_reach
    }

    /// Bound on how far any point of the robot or the carried object can move along the
    /// straight joint-space segment from `q0` to `q1`: `Σ |Δq_j| · reach_j` \[m\].
    pub fn displacement_bound(&self, q0: &Joints, q1: &Joints) -> f64 {
        (0..6)
            .map(|j| (q1[j] - q0[j]).abs() * self.joint_reach[j])
            .sum()
    }

    /// Per tested pair, how fast its bodies can approach each other along the segment
    /// `q0 → q1` [m per unit of the segment parameter]: for an obstacle pair, the
    /// displacement bound of the robot body; for a robot–robot pair, that of the outer body
    /// relative to the inner one (only the joints between their frames count).
    pub(crate) fn pair_rates(&self, q0: &Joints, q1: &Joints) -> (Vec<f64>, Vec<f64>) {
        let dq: Joints = std::array::from_fn(|j| (q1[j] - q0[j]).abs());
        let static_rates = self
            .static_pairs
            .iter()
            .map(|p| self.pair_rate(p, false, &dq))
            .collect();
        let self_rates = self
            .self_pairs
            .iter()
            .map(|p| self.pair_rate(p, true, &dq))
            .collect();
        (static_rates, self_rates)
    }

    /// How far the two bodies of pair `p` (a robot–robot pair when `is_self`) can approach
    /// each other when each joint `j` moves by at most `dq[j]` \[m\] (see
    /// [`pair_rates`](Self::pair_rates)).
    pub(super) fn pair_rate(&self, p: &Pair, is_self: bool, dq: &Joints) -> f64 {
        let rate = |m: usize, after: usize| -> f64 {
            (0..6)
                .filter(|&j| self.child_frame[j] > after || after == usize::MAX)
                .map(|j| dq[j] * self.body_reach[m][j])
                .sum()
        };
        if !is_self {
            return rate(p.a, usize::MAX);
        }
        let (fa, fb) = (
            self.moving[p.a].frame.unwrap_or(0),
            self.moving[p.b].frame.unwrap_or(0),
        );
        if fa <= fb {
            rate(p.b, fa)
        } else {
            rate(p.a, fb)
        }
    }

    /// Per joint `j`, how fast the two bodies of pair `p` can approach each other per radian
    /// of joint `j` alone: [`pair_rate`](Self::pair_rate) with `dq` the unit vector of `j`, in
    /// one pass over the joints instead of six.
    pub(super) fn pair_weight(&self, p: &Pair, is_self: bool) -> Joints {
        let (m, after) = match is_self {
            false => (p.a, usize::MAX),
            true => {
                let (fa, fb) = (
                    self.moving[p.a].frame.unwrap_or(0),
                    self.moving[p.b].frame.unwrap_or(0),
                );
                if fa <= fb {
                    (p.b, fa)
                } else {
                    (p.a, fb)
                }
            }
        };
        std::array::from_fn(
            |j| match self.child_frame[j] > after || after == usize::MAX {
                true => self.body_reach[m][j],
                false => 0.0,
            },
        )
    }

    /// How far (in the segment parameter, at most `dt_cap`) the motion can go on from this
    /// state with every pair keeping its clearance, given each pair's approach rate; `Err`
    /// with the pair when the state itself is in collision. The pairs `p` that are `known(p)`
    /// (static pairs, then self pairs) are left out.
    pub(crate) fn free_step(
        &self,
        frames: &[Isometry3<f64>],
        (static_rates, self_rates): (&[f64], &[f64]),
        dt_cap: f64,
        skip: impl Fn(usize) -> bool,
    ) -> Result<f64, (usize, usize, bool)> {
        let mut best = dt_cap;
        let ns = self.static_pairs.len();
        for (i, (p, &rate)) in self.static_pairs.iter().zip(static_rates).enumerate() {
            if skip(i) {
                continue;
            }
            let a = &self.moving[p.a];
            let b = &self.obstacles[p.b];
            let fa = &frames[a.frame.unwrap_or(0)];
            let need = p.clearance + rate * best;
            if b.aabb.sphere_gap(&(fa * a.center), a.radius) >= need {
                continue;
            }
            for pa in &a.parts {
                let ca = fa * pa.center;
                let need = p.clearance + rate * best;
                if b.aabb.sphere_gap(&ca, pa.radius) >= need {
                    continue;
                }
                let pose_a = fa * pa.local;
                for (pb, bb) in b.parts.iter().zip(&b.part_aabbs) {
                    let need = p.clearance + rate * best;
                    if bb.sphere_gap(&ca, pa.radius) >= need {
                        continue;
                    }
                    // A boolean GJK proves most pairs clear of the whole look-ahead cheaply.
                    if !pa.within(&pose_a, pb, &pb.local, need) {
                        continue;
                    }
                    match pa.signed_distance(&pose_a, pb, &pb.local, need) {
                        Some((d, _, _)) if d < p.clearance => return Err((p.a, p.b, false)),
                        Some((d, _, _)) if rate > 0.0 => best = best.min((d - p.clearance) / rate),
                        _ => {}
                    }
                }
            }
        }
        for (i, (p, &rate)) in self.self_pairs.iter().zip(self_rates).enumerate() {
            if skip(ns + i) {
                continue;
            }
            let a = &self.moving[p.a];
            let b = &self.moving[p.b];
            let fa = &frames[a.frame.unwrap_or(0)];
            let fb = &frames[b.frame.unwrap_or(0)];
            let need = p.clearance + rate * best;
            if sphere_gap(&(fa * a.center), a.radius, &(fb * b.center), b.radius) >= need {
                continue;
            }
            for pa in &a.parts {
                let ca = fa * pa.center;
                for pb in &b.parts {
                    let need = p.clearance + rate * best;
                    if sphere_gap(&ca, pa.radius, &(fb * pb.center), pb.radius) >= need {
                        continue;
                    }
                    let (pose_a, pose_b) = (fa * pa.local, fb * pb.local);
                    if !pa.within(&pose_a, pb, &pose_b, need) {
                        continue;
                    }
                    match pa.signed_distance(&pose_a, pb, &pose_b, need) {
                        Some((d, _, _)) if d < p.clearance => return Err((p.a, p.b, true)),
                        Some((d, _, _)) if rate > 0.0 => best = best.min((d - p.clearance) / rate),
                        _ => {}
                    }
                }
            }
        }
        Ok(best.max(0.0))
    }
}

/// Finds the frame on each joint's axis and the (constant) distances between frame origins.
#[allow(clippy::type_complexity)]
pub(super) fn analyse_chain(
    model: &dyn ArmModel,
) -> Result<([usize; 6], [nalgebra::Vector3<f64>; 6], Vec<f64>), WorldError> {
    let n = model.frame_count();
    let lower = model.lower_limits();
    let upper = model.upper_limits();
    let mid: Joints = std::array::from_fn(|j| 0.5 * (lower[j] + upper[j]));
    let mut base = Vec::new();
    model.frames(&mid, &mut base);
    let mut child = [0usize; 6];
    let mut axes = [nalgebra::Vector3::z(); 6];
    let mut moved = Vec::new();
    for (j, c) in child.iter_mut().enumerate() {
        let mut q = mid;
        q[j] += 0.3;
        model.frames(&q, &mut moved);
        let first = (0..n).find(|&f| {
            let d = base[f].inv_mul(&moved[f]);
            d.rotation.angle() > 1e-9 || d.translation.vector.norm() > 1e-9
        });
        *c = first.unwrap_or(n - 1);
        // The rotation of the child frame, seen in itself, is about the joint axis.
        let rel = base[*c].rotation.inverse() * moved[*c].rotation;
        axes[j] = rel
            .axis()
            .map(|a| a.into_inner() * rel.angle().signum())
            .unwrap_or_else(nalgebra::Vector3::z);
    }
    // Distances between consecutive origins, checked constant over a few configurations.
    let lengths = |frames: &[Isometry3<f64>]| -> Vec<f64> {
        (0..n.saturating_sub(1))
            .map(|k| (frames[k + 1].translation.vector - frames[k].translation.vector).norm())
            .collect()
    };
    let reference = lengths(&base);
    let mut min = reference.clone();
    let mut max = reference.clone();
    for s in 1..6 {
        let q: Joints = std::array::from_fn(|j| {
            let t = ((s * 7 + j * 3) % 11) as f64 / 10.0;
            lower[j] + t * (upper[j] - lower[j])
        });
        model.frames(&q, &mut moved);
        for (k, l) in lengths(&moved).into_iter().enumerate() {
            min[k] = min[k].min(l);
            max[k] = max[k].max(l);
        }
    }
    for k in 0..reference.len() {
        if max[k] - min[k] > 1e-9 {
            return Err(WorldError::UnsupportedChain {
                frame: k + 1,
                min: min[k],
                max: max[k],
            });
        }
    }
    Ok((child, axes, max))
}

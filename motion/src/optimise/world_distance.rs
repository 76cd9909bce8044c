//! [`SignedDistance`] for the real collision world.

use super::{DistanceGradient, SignedDistance};
use crate::world::{CollisionWorld, DistanceReport};
use crate::Joints;

/// The [`CollisionWorld`] seen by the optimiser and the validation: one signed distance per
/// body pair closer than `clearance + range` (its closest parts), reported as the pair's
/// signed distance minus its clearance, so that `≥ 0` means the clearance is kept; the
/// gradient is `nᵀ (J_b(p_b) − J_a(p_a))` from the witness points, with
/// `n = (p_b − p_a) / distance` (the outward normal of body a, also under penetration) and
/// `J_b = 0` for an obstacle.
///
/// The optimiser checks the clearance only at [`OptimiseOptions::checks_per_interval`]
/// times per spline interval, so give [`OptimiseOptions::clearance`] a few millimetres of margin
/// for what moves between checks (5 mm keeps a transfer free by
/// [`CollisionWorld::check_motion`] between 4 ms samples in `tests/optimise_world.rs`; 0 does
/// not). The linearisation is local: a thin obstacle crossed by the straight move gives
/// normals along the motion, which the trust-region loop cannot resolve; start from a
/// collision-free path (the planner's) and let the optimiser smooth it.
///
/// [`OptimiseOptions::checks_per_interval`]: super::OptimiseOptions::checks_per_interval
/// [`OptimiseOptions::clearance`]: super::OptimiseOptions::clearance
#[derive(Clone, Copy)]
pub struct WorldDistance<'a> {
    world: &'a CollisionWorld,
    range: f64,
    /// The largest clearance of any pair `[m]`.
    max_clearance: f64,
}

impl std::fmt::Debug for WorldDistance<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorldDistance")
            .field("range", &self.range)
            .field("max_clearance", &self.max_clearance)
            .finish_non_exhaustive()
    }
}

impl<'a> WorldDistance<'a> {
    /// The world, with pairs up to `range` `[m]` beyond their clearance.
    pub fn new(world: &'a CollisionWorld, range: f64) -> Self {
        let names = world.body_names();
        let mut max_clearance = world.options().default_clearance;
        for (i, a) in names.iter().enumerate() {
            for b in &names[i + 1..] {
                max_clearance = max_clearance.max(world.clearance(a, b));
            }
        }
        Self {
            world,
            range,
            max_clearance,
        }
    }

    /// The world.
    pub fn world(&self) -> &'a CollisionWorld {
        self.world
    }

    /// The pairs below `clearance + range` at `q`; empty for non-finite joints.
    fn pairs(&self, q: &Joints) -> Vec<DistanceReport> {
        // Clearances differ per pair: ask up to the largest, filter each by its own.
        let mut pairs = self
            .world
            .closest_pairs(q, self.max_clearance + self.range)
            .unwrap_or_default();
        pairs.retain(|r| r.distance < r.clearance + self.range);
        pairs
    }

    /// Gradient of one pair's distance from its witness points.
    fn gradient(&self, q: &Joints, r: &DistanceReport) -> Joints {
        let delta = r.point_b - r.point_a;
        if r.distance.abs() > 1e-9 && delta.norm() > 1e-9 {
            let n = delta / r.distance;
            let mut jac = -self.world.point_jacobian(q, r.frame_a, &r.point_a);
            if let Some(fb) = r.frame_b {
                jac += self.world.point_jacobian(q, fb, &r.point_b);
            }
            let g = jac.transpose() * n;
            return std::array::from_fn(|j| g[j]);
        }
        // Touching: no direction from the witness points, so a central difference of this
        // pair's distance.
        let h = 1e-6;
        std::array::from_fn(|j| {
            let at = |s: f64| {
                let mut p = *q;
                p[j] += s * h;
                self.world
                    .closest_pairs(&p, f64::INFINITY)
                    .unwrap_or_default()
                    .into_iter()
                    .find(|x| x.body_a == r.body_a && x.body_b == r.body_b)
                    .map_or(r.distance, |x| x.distance)
            };
            (at(1.0) - at(-1.0)) / (2.0 * h)
        })
    }
}

impl SignedDistance for WorldDistance<'_> {
    fn signed_distances(&self, q: &Joints, out: &mut Vec<DistanceGradient>) {
        for r in self.pairs(q) {
            out.push(DistanceGradient {
                distance: r.distance - r.clearance,
                gradient: self.gradient(q, &r),
            });
        }
    }
}

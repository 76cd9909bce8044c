//! QP trajectory optimisation with Clarabel.

use crate::Joints;

/// A signed distance with its gradient in joint space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceGradient {
    /// Signed distance `[m]` (negative: penetration).
    pub distance: f64,
    /// `∂distance/∂q` `[m/rad]`.
    pub gradient: Joints,
}

/// What the optimiser and the validation need from a collision world: for a configuration,
/// the signed distances that matter (e.g. one per body pair within some range) with their
/// joint-space gradients.
pub trait SignedDistance {
    /// Appends to `out` the signed distances at `q` with their gradients.
    fn signed_distances(&self, q: &Joints, out: &mut Vec<DistanceGradient>);
}

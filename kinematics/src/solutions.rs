//! What an inverse-kinematics call gives: the solutions, each with KUKA's Status and Turn,
//! its branch, errors and singularities, or why there is none.

use serde::{Deserialize, Serialize};

use crate::Joints;

/// Which singular configurations a solution is at or near.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Singularities {
    /// A5 near 0 (A4 and A6 aligned; only A4 + A6 is determined: A4 is set to 0 or the hint).
    pub wrist: bool,
    /// The wrist centre near the A1 axis (A1 is undetermined).
    pub shoulder: bool,
    /// The arm stretched or folded (elbow up and down coincide).
    pub elbow: bool,
}

impl Singularities {
    /// True if any singularity holds.
    pub fn any(&self) -> bool {
        self.wrist || self.shoulder || self.elbow
    }
}

/// How near a singularity must be to be reported: |sin A5|, distance of the wrist centre from the
/// A1 axis \[m\], and 1 − |cos| of the elbow triangle.
pub const SINGULARITY_TOLERANCE: f64 = 1e-3;

/// One inverse-kinematics solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IkSolution {
    /// Joint values \[rad\].
    pub joints: Joints,
    /// KUKA Status: bit 0 overhead area (wrist centre behind A1), bit 1 A3 ≥ φ (φ: the value of A3
    /// with the arm stretched), bit 2 A5 ≤ 0.
    pub status: u8,
    /// KUKA Turn: bit i set when axis A(i+1) < 0.
    pub turn: u8,
    /// Position error of the forward kinematics of `joints` against the asked pose \[m\].
    pub error_m: f64,
    /// Rotation error of the forward kinematics of `joints` against the asked pose \[rad\].
    pub error_rad: f64,
    /// The OPW branch, 0..8: bit 2 back (overhead), bit 1 elbow, bit 0 wrist flip.
    pub branch: u8,
    /// Singular configurations this solution is at or near.
    pub singularities: Singularities,
}

/// Why a pose has no solution within the limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Unreachable {
    /// The wrist centre is out of the arm's reach by `by_m` \[m\].
    OutOfReach {
        /// Distance by which the wrist centre misses the reachable shell \[m\].
        by_m: f64,
    },
    /// Solutions exist but each violates a joint limit; this is the smallest violation.
    JointLimits {
        /// Joint index 0..6 (A1 = 0).
        joint: usize,
        /// The joint value \[rad\].
        value: f64,
        /// Its lower limit \[rad\].
        lower: f64,
        /// Its upper limit \[rad\].
        upper: f64,
    },
}

impl std::fmt::Display for Unreachable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Unreachable::OutOfReach { by_m } => {
                write!(f, "out of reach by {:.1} mm", by_m * 1000.0)
            }
            Unreachable::JointLimits {
                joint,
                value,
                lower,
                upper,
            } => write!(
                f,
                "every solution violates a joint limit; the nearest: A{} = {:.2}° outside [{:.2}°, {:.2}°]",
                joint + 1,
                value.to_degrees(),
                lower.to_degrees(),
                upper.to_degrees()
            ),
        }
    }
}

/// All the solutions of an inverse-kinematics call.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct IkSolutions {
    /// The solutions within the limits, each FK-checked.
    pub solutions: Vec<IkSolution>,
    /// When `solutions` is empty: why.
    pub unreachable: Option<Unreachable>,
}

impl IkSolutions {
    /// True when there is no solution.
    pub fn is_empty(&self) -> bool {
        self.solutions.is_empty()
    }

    /// The number of solutions.
    pub fn len(&self) -> usize {
        self.solutions.len()
    }

    /// Sorts the solutions by Euclidean joint distance to `q`, nearest first (ties keep order).
    pub fn sort_closest_to(&mut self, q: &Joints) {
        self.solutions
            .sort_by(|a, b| joint_distance(&a.joints, q).total_cmp(&joint_distance(&b.joints, q)));
    }

    /// Sorted by distance to `q` (see [`IkSolutions::sort_closest_to`]).
    #[must_use]
    pub fn closest_to(mut self, q: &Joints) -> IkSolutions {
        self.sort_closest_to(q);
        self
    }

    /// The solution nearest to `q`, if any.
    pub fn nearest(&self, q: &Joints) -> Option<&IkSolution> {
        self.solutions
            .iter()
            .min_by(|a, b| joint_distance(&a.joints, q).total_cmp(&joint_distance(&b.joints, q)))
    }
}

/// Euclidean distance between two joint vectors \[rad\].
pub fn joint_distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

//! Proofs over a box of configurations: every `q'` with `|q'_j − q_j| ≤ spread_j` for each
//! joint is free when, at `q`, each tested pair is further apart than its clearance plus the
//! bound on how far its two bodies can approach within the box. A point of a body beyond
//! joint `j` is at most its reach from that joint's axis, so moving the joints by at most
//! `spread` moves it by at most `Σ_j spread_j · reach_j`; for a robot–robot pair only the
//! joints between the two bodies count (the pair rates of the motion check).

use nalgebra::Isometry3;

use super::{finite_joints, CollisionWorld, Joints, WorldError};

impl CollisionWorld {
    /// Whether every configuration within `spread` of `q` (each joint `j` within `spread[j]`
    /// \[rad\]) is proven free with the world's clearances, by the bound of the module docs.
    /// `false` means "not proven" (the box may still be free); with a zero spread it is the
    /// same as [`is_free`](Self::is_free).
    ///
    /// # Errors
    /// Non-finite joints, or a spread that is not finite and ≥ 0.
    pub fn box_free(&self, q: &Joints, spread: &Joints) -> Result<bool, WorldError> {
        self.box_free_known(q, spread, |_| false)
    }

    /// [`box_free`](Self::box_free) of the pairs `p` not `known(p)` (static pairs, then self
    /// pairs).
    pub(super) fn box_free_known(
        &self,
        q: &Joints,
        spread: &Joints,
        known: impl Fn(usize) -> bool,
    ) -> Result<bool, WorldError> {
        Ok(self.box_unproven(q, spread, known)?.is_none())
    }

    /// The first pair (its number: static pairs, then self pairs) of those not `known` that
    /// the box of [`box_free`](Self::box_free) does not prove, or `None`: every pair before
    /// it that is not `known` is proven on the box.
    pub(super) fn box_unproven(
        &self,
        q: &Joints,
        spread: &Joints,
        known: impl Fn(usize) -> bool,
    ) -> Result<Option<usize>, WorldError> {
        finite_joints(q)?;
        joint_spread("spread", spread)?;
        let mut frames: Vec<Isometry3<f64>> = Vec::with_capacity(16);
        self.model.frames(q, &mut frames);
        let contact = self.first_contact_with(
            &frames,
            |p| self.pair_rate(p, false, spread),
            |p| self.pair_rate(p, true, spread),
            known,
        );
        Ok(contact.map(|(p, _)| p))
    }
}

/// Checks a spread of joint values (`option` names it): finite and ≥ 0 in every joint.
pub(super) fn joint_spread(option: &'static str, spread: &Joints) -> Result<(), WorldError> {
    finite_joints(spread)?;
    match spread.iter().find(|s| **s < 0.0) {
        Some(&value) => Err(WorldError::InvalidOption {
            option,
            value,
            expected: "finite and ≥ 0 [rad]",
        }),
        None => Ok(()),
    }
}

/// The world of the proofs' tests: the robot at `Q` and a wall 0.1 m beyond its TCP in x.
#[cfg(test)]
pub(super) fn wall_world() -> CollisionWorld {
    let robot = robots::Robot::agilus();
    let tcp = robot.tcp_pose(&Q).translation.vector;
    let mut w = CollisionWorld::new(&robot, 0.1, super::WorldOptions::default()).unwrap();
    w.add_obstacle(super::Obstacle::cuboid(
        "wall",
        Isometry3::translation(tcp.x + 0.12, tcp.y, tcp.z),
        nalgebra::Vector3::new(0.02, 0.3, 0.3),
    ))
    .unwrap();
    w
}

/// The configuration of [`wall_world`].
#[cfg(test)]
pub(super) const Q: Joints = [0.0, -1.6, 1.6, 0.0, 0.2, 0.0];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_proven_box_is_free_at_its_corners_and_one_that_reaches_a_wall_is_not_proven() {
        let w = wall_world();
        let q = Q;
        assert!(w.is_free(&q), "{:?}", w.in_collision(&q));
        assert!(w.box_free(&q, &[0.0; 6]).unwrap());
        let corners = |s: &Joints| -> Vec<Joints> {
            (0..64u32)
                .map(|k| std::array::from_fn(|j| q[j] + if k >> j & 1 == 1 { s[j] } else { -s[j] }))
                .collect()
        };
        // a small box: proven, and every corner of it free
        let small = [0.01; 6];
        assert!(w.box_free(&q, &small).unwrap());
        assert!(corners(&small).iter().all(|c| w.is_free(c)));
        // a box with a corner in the wall is not proven
        let big = [0.3; 6];
        assert!(corners(&big).iter().any(|c| !w.is_free(c)));
        assert!(!w.box_free(&q, &big).unwrap());
        assert!(w.box_free(&q, &[-0.1; 6]).is_err());
    }
}

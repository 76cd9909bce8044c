//! Validity of a straight joint-space motion, with a guarantee.
//!
//! Along the segment `q(t) = q0 + t (q1 − q0)`, a point of a body beyond joint `j` is at most
//! `reach_j` from that joint's axis, so it moves at most `D = Σ_j |Δq_j| · reach_j` over the
//! whole segment ([`CollisionWorld::displacement_bound`]). States are checked so that between
//! two consecutive checked states no point of the robot or the carried object moves more than
//! the resolution. Where the world is far away the step grows: a state whose exact distances
//! leave a margin `m` above every clearance proves the next `m` of displacement free
//! (robot–robot pairs count the displacement twice), so the next state is checked at
//! `max(resolution, m)` further. Every state between two checked ones is then within half a
//! resolution of a checked one, so with a clearance larger than half the resolution (5 mm
//! against 2 mm by default) the whole motion keeps `clearance − resolution/2` free.

use nalgebra::Isometry3;

use super::{finite_joints, CollisionWorld, Contact, Joints, WorldError};

/// Where a motion first collides.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionCollision {
    /// Fraction of the segment, 0 at `q0`, 1 at `q1`.
    pub fraction: f64,
    /// The configuration in collision [rad].
    pub joints: Joints,
    /// The bodies in contact.
    pub contact: Contact,
}

/// The result of [`CollisionWorld::check_motion`].
#[derive(Clone, Debug, PartialEq)]
pub struct MotionCheck {
    /// `None` when the whole motion is free.
    pub collision: Option<MotionCollision>,
    /// Number of states checked.
    pub states_checked: usize,
    /// Bound on the displacement of any point over the whole segment [m].
    pub displacement_bound: f64,
}

impl MotionCheck {
    /// Whether the motion is free.
    pub fn is_free(&self) -> bool {
        self.collision.is_none()
    }
}

impl CollisionWorld {
    /// Checks the straight joint-space motion from `q0` to `q1` (both ends included) with the
    /// guarantee of the [module docs](super::motion_check): no point of the robot or the carried
    /// object moves more than `resolution` [m] between checked states.
    ///
    /// # Errors
    /// Non-finite joints, or a resolution that is not finite and positive.
    pub fn check_motion(
        &self,
        q0: &Joints,
        q1: &Joints,
        resolution: f64,
    ) -> Result<MotionCheck, WorldError> {
        finite_joints(q0)?;
        finite_joints(q1)?;
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(WorldError::InvalidOption {
                option: "resolution",
                value: resolution,
                expected: "finite and > 0 [m]",
            });
        }
        let mut checks = 0;
        let collision = self.motion_collision(q0, q1, resolution, true, &mut checks);
        Ok(MotionCheck {
            collision: collision.map(|(t, q, c)| MotionCollision {
                fraction: t,
                joints: q,
                contact: self.contact_names(c),
            }),
            states_checked: checks,
            displacement_bound: self.displacement_bound(q0, q1),
        })
    }

    /// Whether the motion is free, for planners (inputs already validated). `check_start`
    /// says whether `q0` itself must be checked.
    pub(crate) fn motion_free(
        &self,
        q0: &Joints,
        q1: &Joints,
        resolution: f64,
        check_start: bool,
        checks: &mut usize,
    ) -> bool {
        self.motion_collision(q0, q1, resolution, check_start, checks)
            .is_none()
    }

    #[allow(clippy::type_complexity)]
    fn motion_collision(
        &self,
        q0: &Joints,
        q1: &Joints,
        resolution: f64,
        check_start: bool,
        checks: &mut usize,
    ) -> Option<(f64, Joints, (usize, usize, bool))> {
        let total = self.displacement_bound(q0, q1);
        let mut frames: Vec<Isometry3<f64>> = Vec::with_capacity(16);
        let at = |t: f64| -> Joints { std::array::from_fn(|j| q0[j] + t * (q1[j] - q0[j])) };
        // Margins beyond a few resolutions buy little and cost exact distances.
        let cap = (50.0 * resolution).max(resolution);
        if !check_start && total <= 0.0 {
            return None;
        }
        // Displacement travelled so far [m].
        let mut s = if check_start {
            0.0
        } else {
            resolution.min(total)
        };
        loop {
            let t = if total > 0.0 {
                (s / total).min(1.0)
            } else {
                1.0
            };
            let q = at(t);
            self.model.frames(&q, &mut frames);
            *checks += 1;
            match self.free_margin(&frames, cap) {
                Err(c) => return Some((t, q, c)),
                Ok(margin) => {
                    if t >= 1.0 {
                        return None;
                    }
                    s = (s + margin.max(resolution)).min(total);
                }
            }
        }
    }
}

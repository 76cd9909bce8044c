//! How far a robot body can have moved along a path since a sample, by the travel of its
//! frame: the certificates' second bound ([`PairCertificates::by_travel`]).
//!
//! The joint variation since a margin was measured (`Σ_j reach_j · |Δq_j|`) bounds every
//! point of a body, whatever the joints do; where they move together, so that the body moves
//! far less than each joint's turn alone would move it (a Cartesian line: A2, A3 and A5 turn
//! while the tool only translates), the frame's own motion bounds it much closer: forward
//! kinematics at the samples, and the chord deviation (`swept::chord_deviation`) between them.

use nalgebra::Isometry3;

use super::motion_check::PairCertificates;
use super::{CollisionWorld, Joints};

impl CollisionWorld {
    /// How far any point of static pair `p`'s robot body can be, at a state of the segment
    /// from sample `i` to `i + 1` of `path`, from where it is at sample `k` (whose frames are
    /// `at_k`) \[m\]: the frame's origin moves by `Δo` and the frame turns by `θ` from sample
    /// `k` to a sample, so no point of the body (none further than `r` from that origin)
    /// moves more than `|Δo| + 2 r sin(θ / 2)` there; every state of the segment is within the chord
    /// deviation (`swept::chord_deviation`) of the chord between the segment's two ends, and
    /// the chord's points are no further from the point at `k` than its ends. Where the joints
    /// move together, so that the body moves less than each joint's turn alone would move it
    /// (a vertical line: A2, A3 and A5 turn while the tool only translates), this is far
    /// less than the joint variation since `k` (`Σ_j reach_j · |Δq_j|`).
    pub(super) fn travel(
        &self,
        c: &mut PairCertificates,
        path: &[Joints],
        at_k: &[Isometry3<f64>],
        p: usize,
        i: usize,
    ) -> f64 {
        let nf = self.model.frame_count();
        if c.travelled.len() != path.len() {
            c.travelled.clear();
            c.travelled.resize(path.len(), false);
            c.sample_frames
                .resize(path.len() * nf, Isometry3::identity());
        }
        let m = self.static_pairs[p].a;
        let f = self.moving[m].frame.unwrap_or(0);
        let (r, anchor) = (c.radius[p], at_k[f]);
        let mut moved = 0.0f64;
        for s in [i, i + 1] {
            if !c.travelled[s] {
                self.model.frames(&path[s], &mut c.sample_scratch);
                c.sample_frames[s * nf..][..nf].copy_from_slice(&c.sample_scratch);
                c.travelled[s] = true;
            }
            let at = &c.sample_frames[s * nf + f];
            // a turn by `θ` moves a point `r` from the axis by `2 r sin(θ / 2)`, and
            // `sin(θ / 2)` is the length of the vector part of the turn's quaternion
            let turn = (anchor.rotation.inverse() * at.rotation).imag().norm();
            moved = moved
                .max((at.translation.vector - anchor.translation.vector).norm() + 2.0 * turn * r);
        }
        let delta: Joints = std::array::from_fn(|j| path[i + 1][j] - path[i][j]);
        let chord = super::swept::chord_deviation(&delta, &self.body_reach[m], &[true; 6]);
        // with room for the rounding of the norm and the angle
        moved * (1.0 + 1e-12) + 1e-12 + chord
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Obstacle, WorldOptions};
    use nalgebra::{Point3, Vector3};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_travel_bounds_every_body_point_under_dense_sampling() {
        let robot = robots::Robot::agilus();
        let mut w = CollisionWorld::new(&robot, 0.05, WorldOptions::default()).unwrap();
        w.add_obstacle(Obstacle::cuboid(
            "box",
            Isometry3::translation(0.0, 0.0, -0.5),
            Vector3::new(0.1, 0.1, 0.1),
        ))
        .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(33);
        let (lo, hi) = (w.lower_limits(), w.upper_limits());
        let (mut frames, mut at_k) = (Vec::new(), Vec::new());
        let (mut worst, mut tighter) = (0.0f64, 0);
        for _ in 0..60 {
            // a Cartesian line of the tool through the IK at 6 points (joints moving together)
            // or a random polyline
            let q0: Joints = std::array::from_fn(|j| rng.gen_range(lo[j]..hi[j]) * 0.8);
            let path: Vec<Joints> = if rng.gen_bool(0.5) {
                let start = robot.tool0_pose(&q0) * robot.tool.tcp;
                let dir = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)).normalize() * 0.2;
                let mut q = q0;
                let mut path = vec![q0];
                for i in 1..=6 {
                    let mut pose = start;
                    pose.translation.vector += dir * (i as f64 / 6.0);
                    match robot.inverse_near(&pose, &q).solutions.first() {
                        Some(s) if (0..6).all(|j| (s.joints[j] - q[j]).abs() < 0.5) => {
                            q = s.joints;
                            path.push(q);
                        }
                        _ => break,
                    }
                }
                path
            } else {
                (0..6)
                    .scan(q0, |q, _| {
                        let out = *q;
                        *q = std::array::from_fn(|j| q[j] + rng.gen_range(-0.1..0.1));
                        Some(out)
                    })
                    .collect()
            };
            if path.len() < 3 {
                continue;
            }
            let mut c = PairCertificates::by_travel();
            // the certificates' per-path data (variation, weights, radii)
            w.certify_path(&mut c, &path, 0).unwrap();
            let p = rng.gen_range(0..w.static_pairs.len());
            let body = &w.moving[w.static_pairs[p].a];
            let f = body.frame.unwrap_or(0);
            let k = rng.gen_range(0..path.len() - 1);
            let i = rng.gen_range(k..path.len() - 1);
            w.model.frames(&path[k], &mut at_k);
            let bound = w.travel(&mut c, &path, &at_k, p, i);
            let variation: f64 = (0..6)
                .map(|j| c.weight[p][j] * (c.variation[i + 1][j] - c.variation[k][j]))
                .sum();
            tighter += usize::from(bound < 0.5 * variation);
            // points of the body: within its radius of the frame's origin
            let points: Vec<Point3<f64>> = (0..20)
                .map(|_| {
                    let d = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)).normalize();
                    Point3::from(d * body.reach() * rng.gen_range(0.0..=1.0))
                })
                .collect();
            for s in 0..=40 {
                let t = s as f64 / 40.0;
                let q: Joints =
                    std::array::from_fn(|j| path[i][j] + t * (path[i + 1][j] - path[i][j]));
                w.model.frames(&q, &mut frames);
                for x in &points {
                    let moved = (frames[f] * x - at_k[f] * x).norm();
                    worst = worst.max(moved / bound.max(1e-12));
                    assert!(moved <= bound, "moved {moved} > bound {bound}");
                }
            }
        }
        // the bound is close to what is seen (0.97 of it here) and often far below the
        // variation's
        assert!(worst > 0.8, "worst ratio {worst}");
        assert!(
            tighter > 10,
            "{tighter} of 60 below half the variation bound"
        );
    }
}

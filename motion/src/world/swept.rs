//! Continuous proofs over a run of samples: the convex hull of a part's poses, grown by a bound
//! on how far the true motion strays from straight chords between them.
//!
//! Along the straight joint-space segment `q(t) = q0 + t Δ`, `t ∈ [0, 1]`, a point `p` of a body
//! deviates from the chord between its two end positions by at most `max |p''| / 8`
//! ([`chord_deviation`]). A chord between two points of a convex part lies in the convex hull of
//! the part at both ends; so, over a polyline of samples, every intermediate state of the part
//! lies in the hull of its poses at the samples grown by the largest deviation. A GJK
//! separation of that grown hull from another part (self-verified: the separating direction
//! GJK returns is checked again) proves the pair free over every state of the polyline.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::gjk::{self, CSOPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::SupportMap;

use super::shape::Part;
use super::Joints;

/// The convex hull of one convex core at several poses (in a common frame).
pub(crate) struct Swept<'a> {
    /// The core, in its own local frame.
    pub core: &'a dyn SupportMap,
    /// Its poses in the common frame.
    pub poses: &'a [Isometry3<f64>],
}

impl SupportMap for Swept<'_> {
    fn local_support_point(&self, dir: &Vector3<f64>) -> Point3<f64> {
        let mut best = Point3::origin();
        let mut best_dot = f64::NEG_INFINITY;
        for pose in self.poses {
            let p = pose
                * self
                    .core
                    .local_support_point(&pose.inverse_transform_vector(dir));
            let d = p.coords.dot(dir);
            if d > best_dot {
                best_dot = d;
                best = p;
            }
        }
        best
    }
}

/// Whether the two convex shapes (shape 2 posed by `pos12` in the frame of shape 1) are proven
/// further apart than `max_dist`: GJK finds a separating direction and that direction is checked
/// again (a GJK that runs out of iterations proves nothing).
pub(crate) fn separated(
    pos12: &Isometry3<f64>,
    g1: &dyn SupportMap,
    g2: &dyn SupportMap,
    max_dist: f64,
) -> bool {
    let mut simplex = VoronoiSimplex::new();
    let dir = if pos12.translation.vector.norm_squared() > 1e-24 {
        pos12.translation.vector
    } else {
        Vector3::x()
    };
    simplex.reset(CSOPoint::from_shapes(pos12, g1, g2, &dir));
    match gjk::closest_points(pos12, g1, g2, max_dist, false, &mut simplex) {
        GJKResult::NoIntersection(dir) => {
            // Every point x of the difference g1 − g2 has −dir · x ≥ this bound, so |x| ≥ it.
            let p = CSOPoint::from_shapes(pos12, g1, g2, &dir);
            -dir.dot(&p.point.coords) > max_dist
        }
        _ => false,
    }
}

/// A lower bound on the distance between part `pb` (at `pose_b`) and the hull of part `pa` at
/// `poses` grown by `grow` \[m\]: the largest gap between their projections onto a few axes (the
/// line between the centres, the face normals of boxes, the axes of cylinders, of `pb` and of
/// `pa` at its first pose), stopping at the first axis that shows `enough`. Along any unit
/// axis the grown hull projects into the span of the projections of the poses, widened by
/// `grow`.
pub(crate) fn swept_projected_gap(
    pa: &Part,
    poses: &[Isometry3<f64>],
    grow: f64,
    pb: &Part,
    pose_b: &Isometry3<f64>,
    enough: f64,
) -> f64 {
    let cb = pose_b * pb.core_centre();
    let gap = |n: &Vector3<f64>| -> f64 {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for pose in poses {
            let c = n.dot(&(pose * pa.core_centre()).coords);
            let h = pa.half_width(&pose.inverse_transform_vector(n));
            lo = lo.min(c - h);
            hi = hi.max(c + h);
        }
        let c = n.dot(&cb.coords);
        let h = pb.half_width(&pose_b.inverse_transform_vector(n));
        (c - h - hi).max(lo - c - h) - grow
    };
    // The other part's axes first (a table's or a disc's normal, a bar's axis), and no more
    // axes once one shows `enough`.
    let mut best = f64::NEG_INFINITY;
    for (part, pose) in [(pb, pose_b), (pa, &poses[0])] {
        for axis in part.axes() {
            best = best.max(gap(&(pose.rotation * axis)));
            if best >= enough {
                return best;
            }
        }
    }
    if let Some(n) = (cb - poses[0] * pa.core_centre()).try_normalize(1e-12) {
        best = best.max(gap(&n));
    }
    best
}

/// Bound on how far any point of a body strays from the straight chord between its positions
/// at the two ends of the joint-space segment with increments `delta` \[rad\]: `max |p''| / 8`,
/// where `|p''| ≤ Σ_j |Δ_j| (2 L_j S_j + Σ_{i ≥ j} |Δ_i| L_i)`, `L_j` the body's `reach` from
/// joint `j`'s origin \[m\] and `S_j = Σ_{i < j} |Δ_i|`. Only the joints in `moving` count (the
/// joints between the two bodies of a pair: the relative motion is a chain of those alone).
pub(crate) fn chord_deviation(delta: &Joints, reach: &Joints, moving: &[bool; 6]) -> f64 {
    let d: Joints = std::array::from_fn(|j| if moving[j] { delta[j].abs() } else { 0.0 });
    let mut second = 0.0;
    let mut before = 0.0;
    for j in 0..6 {
        let after: f64 = (j..6).map(|i| d[i] * reach[i]).sum();
        second += d[j] * (2.0 * reach[j] * before + after);
        before += d[j];
    }
    second / 8.0
}

/// Picks key poses among `poses` (consecutive samples of one body, in a common frame) so that
/// every pose's body stays within a small distance of the straight chords between neighbouring
/// key poses: returns the stride (key poses at `0, s, 2s, …` and the last) and `δ`, a bound on
/// how far any point of the body (inside the sphere `centre`, `radius` of its frame) at a
/// skipped pose lies from the chord between the matching points at the two key poses around it
/// \[m\]. The largest stride whose `δ` is at most `tolerance` is chosen (stride 1 has `δ = 0`).
///
/// For a skipped pose `P_i` between key poses `P_a`, `P_b` and any `t`, the point `P_i p` is
/// `|(P_i − (1−t) P_a − t P_b) p|` from `(1−t) P_a p + t P_b p`, a point of the chord; with
/// `A = R_i − (1−t) R_a − t R_b` and `d = T_i − (1−t) T_a − t T_b` that is at most
/// `|A c + d| + ‖A‖_F r` over the sphere. `t` projects the centre onto its chord.
pub(crate) fn chord_stride(
    poses: &[Isometry3<f64>],
    centre: &Point3<f64>,
    radius: f64,
    tolerance: f64,
) -> (usize, f64) {
    let n = poses.len();
    if n <= 2 {
        return (1, 0.0);
    }
    let rotations: Vec<nalgebra::Matrix3<f64>> = poses
        .iter()
        .map(|p| *p.rotation.to_rotation_matrix().matrix())
        .collect();
    let centres: Vec<Point3<f64>> = poses.iter().map(|p| p * centre).collect();
    let mut stride = (n - 1).next_power_of_two();
    while stride > 1 {
        let mut delta: f64 = 0.0;
        let mut a = 0;
        while a + 1 < n && delta <= tolerance {
            let b = (a + stride).min(n - 1);
            let chord = centres[b] - centres[a];
            let length2 = chord.norm_squared();
            for i in a + 1..b {
                let t = if length2 > 1e-18 {
                    ((centres[i] - centres[a]).dot(&chord) / length2).clamp(0.0, 1.0)
                } else {
                    (i - a) as f64 / (b - a) as f64
                };
                let m = rotations[i] - rotations[a] * (1.0 - t) - rotations[b] * t;
                let d = poses[i].translation.vector
                    - poses[a].translation.vector * (1.0 - t)
                    - poses[b].translation.vector * t;
                delta = delta.max((m * centre.coords + d).norm() + m.norm() * radius);
            }
            a = b;
        }
        if delta <= tolerance {
            return (stride, delta);
        }
        stride /= 2;
    }
    (1, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{CollisionWorld, WorldOptions};
    use parry3d_f64::shape::{Cuboid, Cylinder, Segment};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_pose(rng: &mut ChaCha8Rng, spread: f64) -> Isometry3<f64> {
        Isometry3::new(
            Vector3::from_fn(|_, _| rng.gen_range(-spread..spread)),
            Vector3::from_fn(|_, _| rng.gen_range(-3.0..3.0)),
        )
    }

    #[test]
    fn chord_deviation_bounds_every_body_point_under_dense_sampling() {
        let robot = robots::Robot::agilus();
        let world = CollisionWorld::new(&robot, 0.05, WorldOptions::default()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let (lo, hi) = (world.lower_limits(), world.upper_limits());
        let mut frames = Vec::new();
        let mut worst: f64 = 0.0;
        for _ in 0..300 {
            let q0: Joints = std::array::from_fn(|j| rng.gen_range(lo[j]..hi[j]));
            let size = [0.003, 0.03, 0.3][rng.gen_range(0..3)];
            let delta: Joints = std::array::from_fn(|_| rng.gen_range(-size..size));
            // One body, the points of its parts' bounding spheres; relative to an inner body
            // for a self pair (only the joints after its frame count).
            let m = rng.gen_range(0..world.moving.len());
            let body = &world.moving[m];
            let fa = body.frame.unwrap();
            let inner = rng.gen_range(0..fa.max(1));
            let moving: [bool; 6] = std::array::from_fn(|j| world.child_frame[j] > inner);
            let eps = chord_deviation(&delta, &world.body_reach[m], &moving);
            let q_at = |t: f64| -> Joints {
                std::array::from_fn(|j| q0[j] + if moving[j] { t * delta[j] } else { 0.0 })
            };
            let mut position = |t: f64, p: &Point3<f64>| {
                robot.frames(&q_at(t), &mut frames);
                frames[inner].inv_mul(&frames[fa]) * p
            };
            for part in &body.parts {
                let dir = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)).normalize();
                let p = part.center + dir * part.radius * rng.gen_range(0.0..1.0);
                let (p0, p1) = (position(0.0, &p), position(1.0, &p));
                for i in 1..20 {
                    let t = i as f64 / 20.0;
                    let off = (position(t, &p) - (p0 + (p1 - p0) * t)).norm();
                    assert!(off <= eps + 1e-12, "{off} > {eps}");
                    worst = worst.max(off / eps.max(1e-300));
                }
            }
        }
        // The bound is not vacuous: somewhere it is within a factor of 20 of the truth.
        assert!(worst > 0.05, "worst ratio {worst}");
    }

    #[test]
    fn chord_stride_bounds_skipped_poses_under_dense_sampling() {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let mut strides = [0usize; 6];
        for _ in 0..400 {
            // A smooth run of poses: a screw motion with a wobble, of random speed.
            let speed = [1e-4, 1e-3, 1e-2, 1e-1][rng.gen_range(0..4)];
            let v = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)) * speed;
            let w = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)) * speed;
            let wobble = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)) * speed * 0.1;
            let base = random_pose(&mut rng, 0.5);
            let n = rng.gen_range(2..34);
            let poses: Vec<Isometry3<f64>> = (0..n)
                .map(|i| {
                    let s = i as f64 * (1.0 + 0.3 * (i as f64 * 0.2).sin());
                    base * Isometry3::new(v * s + wobble * (s * 0.5).sin(), w * s)
                })
                .collect();
            let centre = Point3::from(Vector3::from_fn(|_, _| rng.gen_range(-0.1..0.1)));
            let radius = rng.gen_range(0.0..0.1);
            let tolerance = [1e-5, 1e-4, 1e-3][rng.gen_range(0..3)];
            let (stride, delta) = chord_stride(&poses, &centre, radius, tolerance);
            assert!(delta <= tolerance);
            strides[stride.trailing_zeros() as usize] += 1;
            let mut a = 0;
            while a + 1 < n {
                let b = (a + stride).min(n - 1);
                for i in a + 1..b {
                    for _ in 0..10 {
                        let dir = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0)).normalize();
                        let p = centre + dir * radius * rng.gen_range(0.0..1.0);
                        let (pa, pb, pi) = (poses[a] * p, poses[b] * p, poses[i] * p);
                        let seg = Segment::new(pa, pb);
                        let d = parry3d_f64::query::PointQuery::distance_to_local_point(
                            &seg, &pi, true,
                        );
                        assert!(d <= delta + 1e-12, "{d} > {delta} (stride {stride})");
                    }
                }
                a = b;
            }
        }
        // Long strides and short ones were both chosen.
        assert!(
            strides[0] > 20 && strides[3..].iter().sum::<usize>() > 20,
            "{strides:?}"
        );
    }

    #[test]
    fn swept_projected_gap_is_below_every_poses_exact_distance() {
        let mut rng = ChaCha8Rng::seed_from_u64(24);
        let mut positive = 0;
        for _ in 0..2000 {
            let part = |rng: &mut ChaCha8Rng| {
                let primitive = match rng.gen_range(0..3) {
                    0 => robots::Primitive::Cuboid {
                        half_extents: Vector3::from_fn(|_, _| rng.gen_range(0.002..0.05)),
                    },
                    1 => robots::Primitive::Cylinder {
                        half_height: rng.gen_range(0.002..0.05),
                        radius: rng.gen_range(0.002..0.05),
                    },
                    _ => robots::Primitive::Capsule {
                        a: Point3::from(Vector3::from_fn(|_, _| rng.gen_range(-0.03..0.03))),
                        b: Point3::from(Vector3::from_fn(|_, _| rng.gen_range(-0.03..0.03))),
                        radius: rng.gen_range(0.002..0.03),
                    },
                };
                let pose = random_pose(rng, 0.05);
                Part::from_shape("part", &robots::Shape { pose, primitive }).unwrap()
            };
            let (pa, pb) = (part(&mut rng), part(&mut rng));
            let start = random_pose(&mut rng, 0.15);
            let step = Isometry3::new(
                Vector3::from_fn(|_, _| rng.gen_range(-0.01..0.01)),
                Vector3::from_fn(|_, _| rng.gen_range(-0.05..0.05)),
            );
            let frames: Vec<Isometry3<f64>> = (0..rng.gen_range(1..5))
                .scan(start, |p, _| {
                    let now = *p;
                    *p = step * *p;
                    Some(now)
                })
                .collect();
            let poses: Vec<Isometry3<f64>> = frames.iter().map(|f| f * pa.local).collect();
            let grow = rng.gen_range(0.0..0.005);
            let gap = swept_projected_gap(&pa, &poses, grow, &pb, &pb.local, f64::INFINITY);
            for pose in &poses {
                if let Some((d, _, _)) = pa.signed_distance(pose, &pb, &pb.local, 10.0) {
                    assert!(gap <= d - grow + 1e-9, "{gap} > {d} - {grow}");
                }
            }
            positive += usize::from(gap > 0.0);
        }
        assert!(positive > 200, "{positive}");
    }

    #[test]
    fn swept_hull_separation_agrees_with_exact_distances() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        let (mut proven, mut refused) = (0, 0);
        for _ in 0..600 {
            let cuboid = Cuboid::new(Vector3::from_fn(|_, _| rng.gen_range(0.005..0.05)));
            let cylinder = Cylinder::new(rng.gen_range(0.01..0.2), rng.gen_range(0.005..0.05));
            let cuboid_moves = rng.gen_bool(0.5);
            let (moving, fixed): (&dyn SupportMap, &dyn SupportMap) = if cuboid_moves {
                (&cuboid, &cylinder)
            } else {
                (&cylinder, &cuboid)
            };
            let start = random_pose(&mut rng, 0.15);
            let step = random_pose(&mut rng, 0.01);
            let step = Isometry3::from_parts(
                step.translation,
                nalgebra::UnitQuaternion::identity().slerp(&step.rotation, 0.02),
            );
            let poses: Vec<Isometry3<f64>> = (0..rng.gen_range(1..6))
                .scan(start, |p, _| {
                    let now = *p;
                    *p = step * *p;
                    Some(now)
                })
                .collect();
            let max_dist = rng.gen_range(0.0..0.02);
            let hull = Swept {
                core: moving,
                poses: &poses,
            };
            // The exact distance of the fixed shape to the moving one at each pose (the hull
            // contains them all), and to the hull itself through parry's GJK distance.
            let exact = |pose: &Isometry3<f64>| {
                let (a, b): (
                    &dyn parry3d_f64::shape::Shape,
                    &dyn parry3d_f64::shape::Shape,
                ) = if cuboid_moves {
                    (&cylinder, &cuboid)
                } else {
                    (&cuboid, &cylinder)
                };
                parry3d_f64::query::distance(&Isometry3::identity(), a, pose, b).unwrap()
            };
            let nearest = poses.iter().map(exact).fold(f64::INFINITY, f64::min);
            let is_separated = separated(&Isometry3::identity(), fixed, &hull, max_dist);
            if is_separated {
                proven += 1;
                assert!(nearest > max_dist, "{nearest} ≤ {max_dist}");
            } else {
                refused += 1;
            }
            if cuboid_moves {
                // The hull of a moving box is a polyhedron: parry's exact distance to it.
                let corners: Vec<Point3<f64>> = poses
                    .iter()
                    .flat_map(|p| {
                        (0..8).map(move |k| {
                            let h = cuboid.half_extents;
                            let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                            p * Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
                        })
                    })
                    .collect();
                let polyhedron =
                    parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(&corners).unwrap();
                let d = parry3d_f64::query::distance(
                    &Isometry3::identity(),
                    &cylinder,
                    &Isometry3::identity(),
                    &polyhedron,
                )
                .unwrap();
                if (d - max_dist).abs() > 1e-6 {
                    assert_eq!(is_separated, d > max_dist, "hull at {d}, asked {max_dist}");
                }
            }
        }
        assert!(
            proven > 100 && refused > 100,
            "{proven} proven, {refused} refused"
        );
    }
}

//! Collision shapes: the robot description's primitives converted to parry shapes, with the
//! bounding spheres the broad phase uses.
//!
//! Every rounded primitive (sphere, capsule) is split into a *core* (a point or a segment) and a
//! *margin* (its radius). The narrow phase runs GJK on the cores and subtracts the margins, which
//! is both faster and more exact than running GJK on curved support maps.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::contact::contact_support_map_support_map;
use parry3d_f64::query::gjk::{self, CSOPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{Cuboid, Cylinder, Segment, SupportMap};

use super::error::WorldError;
pub use super::robot_types::{Primitive, Shape};

/// The convex core of a part (the shape without its rounding margin).
#[derive(Clone, Debug)]
pub(crate) enum Core {
    /// A segment (capsule axis; a sphere's centre is a segment of zero length).
    Segment(Segment),
    /// A box.
    Cuboid(Cuboid),
    /// A cylinder along its local z axis.
    Cylinder(Cylinder),
}

impl Core {
    pub(crate) fn support(&self) -> &dyn SupportMap {
        match self {
            Core::Segment(s) => s,
            Core::Cuboid(c) => c,
            Core::Cylinder(c) => c,
        }
    }
}

/// One convex piece of a body, in the frame that owns the body.
#[derive(Clone, Debug)]
pub(crate) struct Part {
    /// Pose of the piece in the owning frame (robot frame, tool0, or the base for obstacles).
    pub local: Isometry3<f64>,
    /// The convex core.
    pub core: Core,
    /// Rounding radius around the core \[m\].
    pub margin: f64,
    /// Centre of a sphere enclosing the piece, in the owning frame.
    pub center: Point3<f64>,
    /// Radius of that sphere \[m\].
    pub radius: f64,
}

fn finite_pose(pose: &Isometry3<f64>) -> bool {
    pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite())
        && (pose.rotation.coords.norm() - 1.0).abs() < 1e-6
}

fn positive(body: &str, what: &'static str, value: f64) -> Result<(), WorldError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(WorldError::InvalidSize {
            body: body.to_string(),
            what,
            value,
        })
    }
}

fn finite_point(body: &str, what: &'static str, p: &Point3<f64>) -> Result<(), WorldError> {
    for v in p.iter() {
        if !v.is_finite() {
            return Err(WorldError::InvalidSize {
                body: body.to_string(),
                what,
                value: *v,
            });
        }
    }
    Ok(())
}

impl Part {
    /// Converts one robot-description shape, validating sizes and pose.
    pub(crate) fn from_shape(body: &str, shape: &Shape) -> Result<Part, WorldError> {
        if !finite_pose(&shape.pose) {
            return Err(WorldError::NonFinitePose {
                body: body.to_string(),
            });
        }
        let (core, margin, local_center, local_radius) = match &shape.primitive {
            Primitive::Sphere { radius } => {
                positive(body, "sphere radius", *radius)?;
                let o = Point3::origin();
                (Core::Segment(Segment::new(o, o)), *radius, o, *radius)
            }
            Primitive::Capsule { a, b, radius } => {
                positive(body, "capsule radius", *radius)?;
                finite_point(body, "capsule end a", a)?;
                finite_point(body, "capsule end b", b)?;
                let c = nalgebra::center(a, b);
                let r = (b - a).norm() / 2.0 + radius;
                (Core::Segment(Segment::new(*a, *b)), *radius, c, r)
            }
            Primitive::Cuboid { half_extents } => {
                positive(body, "cuboid half extent x", half_extents.x)?;
                positive(body, "cuboid half extent y", half_extents.y)?;
                positive(body, "cuboid half extent z", half_extents.z)?;
                (
                    Core::Cuboid(Cuboid::new(*half_extents)),
                    0.0,
                    Point3::origin(),
                    half_extents.norm(),
                )
            }
            Primitive::Cylinder {
                half_height,
                radius,
            } => {
                positive(body, "cylinder half height", *half_height)?;
                positive(body, "cylinder radius", *radius)?;
                // parry's cylinders are along y; the description's are along z.
                let to_y = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
                let local = shape.pose * to_y;
                let radius_b = (half_height * half_height + radius * radius).sqrt();
                return Ok(Part {
                    local,
                    core: Core::Cylinder(Cylinder::new(*half_height, *radius)),
                    margin: 0.0,
                    center: shape.pose * Point3::origin(),
                    radius: radius_b,
                });
            }
        };
        Ok(Part {
            local: shape.pose,
            core,
            margin,
            center: shape.pose * local_center,
            radius: local_radius,
        })
    }

    /// Whether the two parts are closer than `clearance` (or intersect), given their poses in
    /// the base frame.
    pub(crate) fn within(
        &self,
        pos1: &Isometry3<f64>,
        other: &Part,
        pos2: &Isometry3<f64>,
        clearance: f64,
    ) -> bool {
        let pos12 = pos1.inv_mul(pos2);
        let max_dist = clearance + self.margin + other.margin;
        !super::swept::separated(&pos12, self.core.support(), other.core.support(), max_dist)
    }

    /// Signed distance between the two parts (negative = penetration depth) with the witness
    /// points in the base frame, or `None` when it is larger than `cap`.
    pub(crate) fn signed_distance(
        &self,
        pos1: &Isometry3<f64>,
        other: &Part,
        pos2: &Isometry3<f64>,
        cap: f64,
    ) -> Option<(f64, Point3<f64>, Point3<f64>)> {
        let pos12 = pos1.inv_mul(pos2);
        let g1 = self.core.support();
        let g2 = other.core.support();
        let margins = self.margin + other.margin;
        match contact_support_map_support_map(&pos12, g1, g2, cap + margins) {
            Some(c) => {
                let pa = c.point1 + c.normal1.into_inner() * self.margin;
                let pb = c.point2 + c.normal2.into_inner() * other.margin;
                Some((c.dist - margins, pos1 * pa, pos2 * pb))
            }
            None => {
                // GJK/EPA gives up on degenerate (flat) Minkowski differences such as two
                // crossing segments; when the cores intersect, report the full overlap.
                let mut s = VoronoiSimplex::new();
                s.reset(CSOPoint::from_shapes(&pos12, g1, g2, &Vector3::x()));
                if matches!(
                    gjk::closest_points(&pos12, g1, g2, 0.0, false, &mut s),
                    GJKResult::Intersection
                ) {
                    let pa = pos1 * self.center_in_part();
                    let pb = pos2 * other.center_in_part();
                    Some((-margins.max(1e-9), pa, pb))
                } else {
                    None
                }
            }
        }
    }

    fn center_in_part(&self) -> Point3<f64> {
        self.local.inverse_transform_point(&self.center)
    }
}

impl Part {
    /// Centre of the core in the part's frame (a segment's midpoint, a box's or cylinder's
    /// origin).
    pub(crate) fn core_centre(&self) -> Point3<f64> {
        match &self.core {
            Core::Segment(s) => nalgebra::center(&s.a, &s.b),
            Core::Cuboid(_) | Core::Cylinder(_) => Point3::origin(),
        }
    }

    /// Half the width of the part (margin included) along the unit direction `n`, given in the
    /// part's frame, about [`core_centre`](Self::core_centre).
    pub(crate) fn half_width(&self, n: &Vector3<f64>) -> f64 {
        self.margin
            + match &self.core {
                Core::Segment(s) => n.dot(&(s.b - s.a)).abs() / 2.0,
                Core::Cuboid(c) => n.abs().dot(&c.half_extents),
                Core::Cylinder(c) => {
                    n.y.abs() * c.half_height + c.radius * (1.0 - n.y * n.y).max(0.0).sqrt()
                }
            }
    }

    /// Face normals of a box, the axis of a cylinder (in the part's frame).
    pub(crate) fn axes(&self) -> &'static [Vector3<f64>] {
        const XYZ: [Vector3<f64>; 3] = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ];
        match &self.core {
            Core::Segment(_) => &[],
            Core::Cuboid(_) => &XYZ,
            Core::Cylinder(_) => &XYZ[1..2],
        }
    }
}

/// A lower bound on the distance between two parts posed in a common frame: the largest gap
/// between their projections onto a few axes (the line between their centres, the face normals
/// of boxes, the axes of cylinders), stopping once one shows `enough`; ≤ 0 when those
/// projections overlap.
pub(crate) fn projected_gap(
    pa: &Part,
    pose_a: &Isometry3<f64>,
    pb: &Part,
    pose_b: &Isometry3<f64>,
    enough: f64,
) -> f64 {
    let d = pose_b * pb.core_centre() - pose_a * pa.core_centre();
    let gap = |n: &Vector3<f64>| -> f64 {
        n.dot(&d).abs()
            - pa.half_width(&pose_a.inverse_transform_vector(n))
            - pb.half_width(&pose_b.inverse_transform_vector(n))
    };
    let mut best = match d.try_normalize(1e-12) {
        Some(n) => gap(&n),
        None => f64::NEG_INFINITY,
    };
    for (part, pose) in [(pb, pose_b), (pa, pose_a)] {
        for axis in part.axes() {
            if best >= enough {
                return best;
            }
            best = best.max(gap(&(pose.rotation * axis)));
        }
    }
    best
}

/// Lower bound on the distance between two spheres.
#[inline]
pub(crate) fn sphere_gap(c1: &Point3<f64>, r1: f64, c2: &Point3<f64>, r2: f64) -> f64 {
    (c1 - c2).norm() - r1 - r2
}

/// Axis-aligned box in the base frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Aabb {
    pub mins: Point3<f64>,
    pub maxs: Point3<f64>,
}

impl Aabb {
    pub(crate) fn of_part(part: &Part) -> Aabb {
        // A sphere bound is loose for long boxes; use the exact box of the convex core
        // (inflated by the margin).
        let pose = part.local;
        let (mins, maxs) = match &part.core {
            Core::Segment(s) => {
                let a = pose * s.a;
                let b = pose * s.b;
                (a.inf(&b), a.sup(&b))
            }
            Core::Cuboid(c) => {
                let rot = pose.rotation.to_rotation_matrix();
                let m = rot.matrix().abs();
                let e = m * c.half_extents;
                let t = Point3::from(pose.translation.vector);
                (t - e, t + e)
            }
            Core::Cylinder(c) => {
                // Axis along local y.
                let axis = pose.rotation * Vector3::y();
                let t = Point3::from(pose.translation.vector);
                let e = Vector3::from_fn(|i, _| {
                    axis[i].abs() * c.half_height
                        + c.radius * (1.0 - axis[i] * axis[i]).max(0.0).sqrt()
                });
                (t - e, t + e)
            }
        };
        let m = Vector3::repeat(part.margin);
        Aabb {
            mins: mins - m,
            maxs: maxs + m,
        }
    }

    pub(crate) fn merged(&self, other: &Aabb) -> Aabb {
        Aabb {
            mins: self.mins.inf(&other.mins),
            maxs: self.maxs.sup(&other.maxs),
        }
    }

    /// Lower bound on the distance from a sphere to this box (≤ 0 when they may touch).
    #[inline]
    pub(crate) fn sphere_gap(&self, c: &Point3<f64>, r: f64) -> f64 {
        let mut d2 = 0.0;
        for i in 0..3 {
            let v = c[i];
            let e = if v < self.mins[i] {
                self.mins[i] - v
            } else if v > self.maxs[i] {
                v - self.maxs[i]
            } else {
                0.0
            };
            d2 += e * e;
        }
        d2.sqrt() - r
    }
}

/// The shapes of a ring (a disc with a hole), approximated by `segments` boxes around the axis
/// (local z), each enclosing one annular sector, so the union contains the ring: the outer
/// surface grows to at most `outer / cos(π/segments)` and the hole shrinks to
/// `inner · cos(π/segments)` (1.9 % for 16 segments). With `inner == 0` it is one cylinder.
pub fn ring_shapes(
    pose: &Isometry3<f64>,
    half_height: f64,
    inner_radius: f64,
    outer_radius: f64,
    segments: usize,
) -> Vec<Shape> {
    if inner_radius <= 0.0 {
        return vec![Shape {
            pose: *pose,
            primitive: Primitive::Cylinder {
                half_height,
                radius: outer_radius,
            },
        }];
    }
    let n = segments.max(3);
    let half = std::f64::consts::PI / n as f64;
    let r_in = inner_radius * half.cos();
    let half_tangential = outer_radius * half.tan();
    let half_radial = (outer_radius - r_in) / 2.0;
    let mid = (outer_radius + r_in) / 2.0;
    (0..n)
        .map(|k| {
            let angle = 2.0 * half * k as f64;
            let local = Isometry3::new(
                Vector3::new(mid * angle.cos(), mid * angle.sin(), 0.0),
                Vector3::z() * angle,
            );
            Shape {
                pose: pose * local,
                primitive: Primitive::Cuboid {
                    half_extents: Vector3::new(half_radial, half_tangential, half_height),
                },
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn projected_gap_is_a_lower_bound_of_parry_distances_on_random_poses() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let len = |rng: &mut ChaCha8Rng| rng.gen_range(0.002..0.08);
        let mut tight = 0;
        for _ in 0..3000 {
            let shape = |rng: &mut ChaCha8Rng| {
                let primitive = match rng.gen_range(0..4) {
                    0 => Primitive::Sphere { radius: len(rng) },
                    1 => Primitive::Capsule {
                        a: Point3::from(Vector3::from_fn(|_, _| rng.gen_range(-0.05..0.05))),
                        b: Point3::from(Vector3::from_fn(|_, _| rng.gen_range(-0.05..0.05))),
                        radius: len(rng),
                    },
                    2 => Primitive::Cuboid {
                        half_extents: Vector3::from_fn(|_, _| len(rng)),
                    },
                    _ => Primitive::Cylinder {
                        half_height: len(rng),
                        radius: len(rng),
                    },
                };
                let pose = Isometry3::new(
                    Vector3::from_fn(|_, _| rng.gen_range(-0.1..0.1)),
                    Vector3::from_fn(|_, _| rng.gen_range(-3.0..3.0)),
                );
                Part::from_shape("part", &Shape { pose, primitive }).unwrap()
            };
            let (a, b) = (shape(&mut rng), shape(&mut rng));
            let frame = Isometry3::new(
                Vector3::from_fn(|_, _| rng.gen_range(-0.2..0.2)),
                Vector3::from_fn(|_, _| rng.gen_range(-3.0..3.0)),
            );
            let (pose_a, pose_b) = (frame * a.local, b.local);
            let gap = projected_gap(&a, &pose_a, &b, &pose_b, f64::INFINITY);
            let Some((exact, _, _)) = a.signed_distance(&pose_a, &b, &pose_b, 10.0) else {
                continue;
            };
            assert!(gap <= exact + 1e-9, "{gap} > {exact}: {a:?} {b:?}");
            if exact > 0.0 && gap > 0.9 * exact {
                tight += 1;
            }
        }
        // Often within 10 % of the distance (boxes face to face, spheres).
        assert!(tight > 300, "{tight}");
    }
}

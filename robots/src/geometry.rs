//! Collision geometry as plain data: convex primitives placed in a frame. This crate knows nothing
//! of any collision library; `motion` converts these shapes.

use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};

/// A convex primitive, in its own frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Primitive {
    /// The points within `radius` of the segment `a`–`b` \[m\].
    Capsule {
        /// One end of the segment \[m\].
        a: Point3<f64>,
        /// The other end \[m\].
        b: Point3<f64>,
        /// Radius \[m\].
        radius: f64,
    },
    /// A box centred on the origin \[m\].
    Cuboid {
        /// Half the size along x, y, z \[m\].
        half_extents: Vector3<f64>,
    },
    /// A cylinder about the z axis, centred on the origin \[m\].
    Cylinder {
        /// Half the length along z \[m\].
        half_height: f64,
        /// Radius \[m\].
        radius: f64,
    },
    /// A ball centred on the origin \[m\].
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
}

/// A primitive placed in an owning frame (a link frame, tool0, or the robot base).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    /// The pose of the primitive in the owning frame.
    pub pose: Isometry3<f64>,
    /// The primitive.
    pub primitive: Primitive,
}

impl Shape {
    /// A primitive at the origin of the owning frame.
    pub fn new(primitive: Primitive) -> Shape {
        Shape {
            pose: Isometry3::identity(),
            primitive,
        }
    }

    /// How deep `p` (in the owning frame) lies inside the shape \[m\]: positive inside, negative
    /// outside (then minus the distance to the surface for balls, capsules and cylinder sides;
    /// a lower bound of it otherwise).
    pub fn depth(&self, p: &Point3<f64>) -> f64 {
        let l = self.pose.inverse_transform_point(p);
        match self.primitive {
            Primitive::Sphere { radius } => radius - l.coords.norm(),
            Primitive::Capsule { a, b, radius } => {
                let ab = b - a;
                let len2 = ab.norm_squared();
                let t = if len2 > 0.0 {
                    ((l - a).dot(&ab) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                radius - (l - (a + ab * t)).norm()
            }
            Primitive::Cuboid { half_extents } => {
                let d = l.coords.abs() - half_extents;
                let outside = d.map(|v| v.max(0.0)).norm();
                if outside > 0.0 {
                    -outside
                } else {
                    -d.max()
                }
            }
            Primitive::Cylinder {
                half_height,
                radius,
            } => {
                let dr = (l.x * l.x + l.y * l.y).sqrt() - radius;
                let dz = l.z.abs() - half_height;
                if dr > 0.0 || dz > 0.0 {
                    -(dr.max(0.0).hypot(dz.max(0.0)))
                } else {
                    -dr.max(dz)
                }
            }
        }
    }

    /// The axis-aligned bounding box (min, max corners) of the shape when its owning frame is at
    /// `frame` \[m\].
    pub fn aabb(&self, frame: &Isometry3<f64>) -> (Point3<f64>, Point3<f64>) {
        let world = frame * self.pose;
        let r = world.rotation.to_rotation_matrix();
        let m = r.matrix();
        let c = world.translation.vector;
        let (centre, half) = match self.primitive {
            Primitive::Sphere { radius } => (c, Vector3::repeat(radius)),
            Primitive::Capsule { a, b, radius } => {
                let (wa, wb) = (world * a, world * b);
                let lo = wa.coords.inf(&wb.coords).add_scalar(-radius);
                let hi = wa.coords.sup(&wb.coords).add_scalar(radius);
                return (Point3::from(lo), Point3::from(hi));
            }
            Primitive::Cuboid { half_extents } => (c, m.abs() * half_extents),
            Primitive::Cylinder {
                half_height,
                radius,
            } => {
                let axis = m.column(2);
                let half = Vector3::from_fn(|i, _| {
                    axis[i].abs() * half_height + radius * (1.0 - axis[i] * axis[i]).max(0.0).sqrt()
                });
                (c, half)
            }
        };
        (Point3::from(centre - half), Point3::from(centre + half))
    }

    /// The volume of the primitive \[m³\].
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        match self.primitive {
            Primitive::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
            Primitive::Capsule { a, b, radius } => {
                PI * radius * radius * (b - a).norm() + 4.0 / 3.0 * PI * radius.powi(3)
            }
            Primitive::Cuboid { half_extents } => {
                8.0 * half_extents.x * half_extents.y * half_extents.z
            }
            Primitive::Cylinder {
                half_height,
                radius,
            } => PI * radius * radius * 2.0 * half_height,
        }
    }

    /// Checks the sizes: finite, radii and half extents positive.
    pub(crate) fn validate(&self, what: &str) -> Result<(), crate::RobotError> {
        let bad = |field: &str, value: f64| crate::RobotError::InvalidField {
            field: format!("{what}.{field}"),
            value,
            expected: "a length of 1e-4 … 10 m",
        };
        let pos = |field: &str, v: f64| {
            if (1e-4..=10.0).contains(&v) {
                Ok(())
            } else {
                Err(bad(field, v))
            }
        };
        let fin = |field: &str, v: f64| {
            if v.abs() <= 10.0 {
                Ok(())
            } else {
                Err(bad(field, v))
            }
        };
        for v in self.pose.translation.vector.iter() {
            fin("xyz", *v)?;
        }
        match self.primitive {
            Primitive::Sphere { radius } => pos("radius", radius),
            Primitive::Capsule { a, b, radius } => {
                for v in a.coords.iter().chain(b.coords.iter()) {
                    fin("a/b", *v)?;
                }
                pos("radius", radius)
            }
            Primitive::Cuboid { half_extents } => {
                for v in half_extents.iter() {
                    pos("half_extents", *v)?;
                }
                Ok(())
            }
            Primitive::Cylinder {
                half_height,
                radius,
            } => {
                pos("half_height", half_height)?;
                pos("radius", radius)
            }
        }
    }
}

/// The collision geometry of one link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkGeometry {
    /// The link name.
    pub link: String,
    /// Index of the link's frame in `Chain::frames` (and `Chain::frame_names`).
    pub frame: usize,
    /// The shapes, each placed in the link frame.
    pub shapes: Vec<Shape>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_positive_inside_and_negative_outside() {
        let shapes = [
            Primitive::Sphere { radius: 0.1 },
            Primitive::Capsule {
                a: Point3::new(0.0, 0.0, -0.05),
                b: Point3::new(0.0, 0.0, 0.05),
                radius: 0.1,
            },
            Primitive::Cuboid {
                half_extents: Vector3::new(0.1, 0.1, 0.1),
            },
            Primitive::Cylinder {
                half_height: 0.1,
                radius: 0.1,
            },
        ];
        for p in shapes {
            let s = Shape {
                pose: Isometry3::translation(1.0, 0.0, 0.0),
                primitive: p,
            };
            assert!(
                (s.depth(&Point3::new(1.0, 0.0, 0.0)) - 0.1).abs() < 0.051,
                "{p:?}"
            );
            assert!(
                (s.depth(&Point3::new(1.15, 0.0, 0.0)) + 0.05).abs() < 1e-12,
                "{p:?}"
            );
            assert!(s.depth(&Point3::new(0.0, 0.0, 0.0)) < -0.8, "{p:?}");
        }
    }
}

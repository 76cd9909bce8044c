//! A static obstacle of the cell and its constructors (boxes, cylinders, rings).

use nalgebra::Isometry3;

use super::{ring_shapes, Primitive, Shape, WorldError};

/// A static obstacle: one or more shapes posed in the robot base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Obstacle name (e.g. `table`, `bar 2`, `disc 3`).
    pub name: String,
    /// Its shapes, posed in the robot base frame.
    pub shapes: Vec<Shape>,
}

impl Obstacle {
    /// An obstacle made of one shape.
    pub fn new(name: impl Into<String>, shape: Shape) -> Obstacle {
        Obstacle {
            name: name.into(),
            shapes: vec![shape],
        }
    }

    /// A box of the given half extents \[m\].
    pub fn cuboid(
        name: impl Into<String>,
        pose: Isometry3<f64>,
        half_extents: nalgebra::Vector3<f64>,
    ) -> Obstacle {
        Obstacle::new(
            name,
            Shape {
                pose,
                primitive: Primitive::Cuboid { half_extents },
            },
        )
    }

    /// A cylinder along the pose's z axis \[m\].
    pub fn cylinder(
        name: impl Into<String>,
        pose: Isometry3<f64>,
        half_height: f64,
        radius: f64,
    ) -> Obstacle {
        Obstacle::new(
            name,
            Shape {
                pose,
                primitive: Primitive::Cylinder {
                    half_height,
                    radius,
                },
            },
        )
    }

    /// A ring (disc with a hole) along the pose's z axis, as [`ring_shapes`] with 16 segments.
    ///
    /// # Errors
    /// [`WorldError::InvalidRing`] when the hole is not smaller than the outside, and
    /// [`WorldError::InvalidSize`] for a non-finite or non-positive size.
    pub fn ring(
        name: impl Into<String>,
        pose: Isometry3<f64>,
        half_height: f64,
        inner_radius: f64,
        outer_radius: f64,
    ) -> Result<Obstacle, WorldError> {
        let name = name.into();
        for (what, v) in [
            ("ring half height", half_height),
            ("ring outer radius", outer_radius),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(WorldError::InvalidSize {
                    body: name,
                    what,
                    value: v,
                });
            }
        }
        if !(inner_radius.is_finite() && inner_radius >= 0.0) {
            return Err(WorldError::InvalidSize {
                body: name,
                what: "ring hole radius",
                value: inner_radius,
            });
        }
        if inner_radius >= outer_radius {
            return Err(WorldError::InvalidRing {
                body: name,
                inner: inner_radius,
                outer: outer_radius,
            });
        }
        Ok(Obstacle {
            shapes: ring_shapes(&pose, half_height, inner_radius, outer_radius, 16),
            name,
        })
    }
}

//! The cell's bodies: what stands in the cell (table, bars, fixtures) and the discs, each with
//! its name, shape and pose in the base frame. The collision world (`pipeline::world`) and the
//! exported scene (`pipeline::scene`) are both built from these, so they cannot disagree.

use nalgebra::Isometry3;

use super::{Cell, DiscShape};

/// The shape of one body, in full sizes [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BodyShape {
    /// A box of full size x, y, z, centred on its pose.
    Box {
        /// Full size along x, y, z [m].
        size: [f64; 3],
    },
    /// A vertical cylinder centred on its pose.
    Cylinder {
        /// Radius [m].
        radius: f64,
        /// Height [m].
        height: f64,
    },
    /// A ring: a vertical cylinder with a coaxial hole, centred on its pose.
    Ring {
        /// Radius of the hole [m].
        inner_radius: f64,
        /// Outer radius [m].
        radius: f64,
        /// Height [m].
        height: f64,
    },
}

/// One named body of the cell, in the robot's base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// `table`, `bar_1` … `bar_3`, a fixture's own name, or `disc_1` …
    pub name: String,
    /// Its shape.
    pub shape: BodyShape,
    /// Pose of the shape's centre.
    pub pose: Isometry3<f64>,
}

impl Cell {
    /// The fixed bodies of the cell, in this order: the table, a stacking cell's places
    /// ([`Cell::place_bodies`]) or else the bars (`bar_1` …), the fixtures (`obstacles`, by
    /// their names). No discs: see [`Cell::disc_body`].
    pub fn bodies(&self) -> Vec<Body> {
        let t = &self.table;
        let mut out = vec![Body {
            name: "table".into(),
            shape: BodyShape::Box { size: t.size },
            pose: Isometry3::translation(t.center[0], t.center[1], t.top - t.size[2] / 2.0),
        }];
        // a stacking cell's places replace the bars
        out.extend(self.place_bodies());
        let bars = if self.is_stacking() {
            &[][..]
        } else {
            &self.bars[..]
        };
        for (i, b) in bars.iter().enumerate() {
            out.push(Body {
                name: format!("bar_{}", i + 1),
                shape: BodyShape::Cylinder {
                    radius: b.radius,
                    height: b.height,
                },
                pose: Isometry3::translation(
                    b.position[0],
                    b.position[1],
                    b.position[2] + b.height / 2.0,
                ),
            });
        }
        for f in &self.obstacles {
            out.push(Body {
                name: f.name.clone(),
                shape: BodyShape::Box { size: f.size },
                pose: Isometry3::translation(f.center[0], f.center[1], f.center[2]),
            });
        }
        out
    }

    /// The shape of disc `disc` (1-based): a ring or a cube, a disc's thickness high.
    pub fn disc_shape(&self, disc: usize) -> BodyShape {
        let d = self.disc_diameters()[disc - 1];
        let t = self.discs.thickness;
        match self.discs.shape {
            DiscShape::Ring => BodyShape::Ring {
                inner_radius: self.hole_diameter() / 2.0,
                radius: d / 2.0,
                height: t,
            },
            DiscShape::Cube => BodyShape::Box { size: [d, d, t] },
        }
    }

    /// Disc `disc` (1-based, named `disc_N`) resting on `bar` (1-based) at `level` (0 = on the
    /// base).
    pub fn disc_body(&self, disc: usize, bar: usize, level: usize) -> Body {
        let c = self.disc_center(bar, level);
        Body {
            name: format!("disc_{disc}"),
            shape: self.disc_shape(disc),
            pose: Isometry3::translation(c.x, c.y, c.z),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_cell_has_a_table_three_bars_and_ring_discs() {
        let cell = Cell::default();
        let bodies = cell.bodies();
        let names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
        assert_eq!(&names[..4], ["table", "bar_1", "bar_2", "bar_3"]);
        assert_eq!(bodies.len(), 4 + cell.obstacles.len());
        // the table's top is at `table.top`, a bar's foot at its position
        let t = &bodies[0];
        let BodyShape::Box { size } = t.shape else {
            panic!("table is {:?}", t.shape)
        };
        assert!((t.pose.translation.z + size[2] / 2.0 - cell.table.top).abs() < 1e-12);
        let b = &bodies[1];
        let BodyShape::Cylinder { height, .. } = b.shape else {
            panic!("bar is {:?}", b.shape)
        };
        assert!((b.pose.translation.z - height / 2.0 - cell.bars[0].position[2]).abs() < 1e-12);
        let d = cell.disc_body(1, 2, 0);
        assert_eq!(d.name, "disc_1");
        assert!(
            matches!(d.shape, BodyShape::Ring { inner_radius, radius, .. }
            if inner_radius < radius && (2.0 * radius - cell.disc_diameters()[0]).abs() < 1e-12)
        );
        assert_eq!(d.pose.translation.vector, cell.disc_center(2, 0).coords);
    }

    #[test]
    fn cube_discs_are_boxes() {
        let mut cell = Cell::default();
        cell.discs.shape = DiscShape::Cube;
        let d = cell.disc_diameters()[2];
        assert_eq!(
            cell.disc_shape(3),
            BodyShape::Box {
                size: [d, d, cell.discs.thickness]
            }
        );
    }
}

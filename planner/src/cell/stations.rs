//! Poses and sizes at the places, for both kinds of cell: a Hanoi cell's bars and discs (the
//! functions of `geometry.rs`, unchanged) or a stacking cell's places and parts. Places and parts
//! are numbered from 1 as bars and discs are; a part's height on a place depends on the parts
//! below it (`below`, bottom first), which the caller tracks.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::{Body, BodyShape, Cell, PlaceShape};

/// How much lower a fixture block is than the surface it carries, so that the parts resting on
/// it do not touch it in the collision model [m].
const BLOCK_GAP: f64 = 1e-4;

impl Cell {
    /// A stacking cell's places as fixed bodies, by their names: a peg's cylinder, and the block
    /// under a flat place or slot that stands above the table (from the table top to just under
    /// its surface). None for a Hanoi cell.
    pub fn place_bodies(&self) -> Vec<Body> {
        if !self.is_stacking() {
            return Vec::new();
        }
        self.places
            .iter()
            .filter_map(|p| {
                let [x, y, z] = p.position;
                match p.kind {
                    PlaceShape::Peg => Some(Body {
                        name: p.name.clone(),
                        shape: BodyShape::Cylinder {
                            radius: p.peg_radius(),
                            height: p.peg_height(),
                        },
                        pose: Isometry3::translation(x, y, z + p.peg_height() / 2.0),
                    }),
                    PlaceShape::Flat | PlaceShape::Slot => {
                        let height = z - self.table.top;
                        (height > 1e-3).then(|| {
                            let [sx, sy] = p.footprint();
                            Body {
                                name: p.name.clone(),
                                shape: BodyShape::Box {
                                    size: [sx, sy, height - BLOCK_GAP],
                                },
                                pose: Isometry3::from_parts(
                                    Translation3::new(x, y, self.table.top + height / 2.0),
                                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), p.yaw),
                                ),
                            }
                        })
                    }
                }
            })
            .collect()
    }

    /// Each place's stack at the start, bottom first (1-based parts; index 0 is place 1): a
    /// Hanoi cell has every disc on bar 1, the largest at the bottom.
    pub fn initial_stacks(&self) -> Vec<Vec<usize>> {
        let mut stacks = vec![Vec::new(); self.place_count()];
        match (&self.task, self.is_stacking()) {
            (Some(task), true) => {
                for (i, place) in self.places.iter().enumerate() {
                    for name in task.initial.get(&place.name).into_iter().flatten() {
                        if let Some(k) = self.parts.iter().position(|p| &p.name == name) {
                            stacks[i].push(k + 1);
                        }
                    }
                }
            }
            _ => {
                if let Some(first) = stacks.first_mut() {
                    first.extend((1..=self.discs.count).rev());
                }
            }
        }
        stacks
    }

    /// Height of a part's bottom at level 0 of `place` (1-based): a peg's foot, a flat place's or
    /// slot's surface.
    pub fn place_base(&self, place: usize) -> f64 {
        self.places[place - 1].position[2]
    }

    /// Centre of part `part` resting on `place` on top of the parts `below` (1-based) [m]. A
    /// Hanoi cell: [`Cell::disc_center`] at level `below.len()`.
    pub fn part_center(&self, place: usize, below: &[usize], part: usize) -> Point3<f64> {
        if !self.is_stacking() {
            return self.disc_center(place, below.len());
        }
        let p = &self.places[place - 1];
        let under: f64 = below.iter().map(|&b| self.parts[b - 1].height()).sum();
        let z = p.position[2] + under + 0.5 * self.parts[part - 1].height();
        Point3::new(p.position[0], p.position[1], z)
    }

    /// Orientation of the TCP at `place`: tool z pointing down, turned by the place's yaw and
    /// the tool's `grasp_yaw`. A Hanoi cell: [`Cell::grasp_rotation`].
    pub fn place_rotation(&self, place: usize) -> UnitQuaternion<f64> {
        if !self.is_stacking() {
            return self.grasp_rotation();
        }
        let yaw = self.places[place - 1].yaw + self.tool.grasp_yaw;
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
    }

    /// The orientation of a part resting on `place` (its x along the gripper's opening).
    pub fn part_rotation(&self, place: usize) -> UnitQuaternion<f64> {
        if !self.is_stacking() {
            return UnitQuaternion::identity();
        }
        let yaw = self.places[place - 1].yaw + self.tool.grasp_yaw;
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
    }

    /// The top-down grasp of `part` on `place` on top of `below`: the TCP at the part's centre.
    pub fn part_grasp(&self, place: usize, below: &[usize], part: usize) -> Isometry3<f64> {
        if !self.is_stacking() {
            return self.grasp_pose(place, below.len());
        }
        Isometry3::from_parts(
            self.part_center(place, below, part).into(),
            self.place_rotation(place),
        )
    }

    /// The TCP pose above `place` at the transfer height, where every approach begins and every
    /// retreat ends. A Hanoi cell: [`Cell::approach_pose`].
    pub fn place_approach(&self, place: usize) -> Isometry3<f64> {
        if !self.is_stacking() {
            return self.approach_pose(place);
        }
        let p = &self.places[place - 1];
        Isometry3::from_parts(
            Translation3::new(
                p.position[0],
                p.position[1],
                self.stacking_transfer_height(),
            ),
            self.place_rotation(place),
        )
    }

    /// The tallest stack `place` (1-based) can hold while the robot carries a part [m] (from its
    /// surface): a supply its initial stack, any other place its capacity of the tallest parts
    /// but one.
    pub fn tallest_stack(&self, place: usize) -> f64 {
        let p = &self.places[place - 1];
        if p.supply {
            let stacks = self.initial_stacks();
            return stacks[place - 1]
                .iter()
                .map(|&k| self.parts[k - 1].height())
                .sum();
        }
        let mut heights: Vec<f64> = self.parts.iter().map(|q| q.height()).collect();
        heights.sort_by(|a, b| b.total_cmp(a));
        let n = self.parts.len();
        let capacity = p.capacity.unwrap_or(n).min(n.saturating_sub(1));
        heights.iter().take(capacity).sum()
    }

    /// The TCP height at the top of every line of a stacking cell [m]: the bottom of the
    /// tallest carried part clears every peg top and every stack a place can hold by the
    /// cell's `approach_height`.
    pub fn stacking_transfer_height(&self) -> f64 {
        let highest = (1..=self.places.len())
            .map(|i| {
                let p = &self.places[i - 1];
                let stack = p.position[2] + self.tallest_stack(i);
                match p.kind {
                    PlaceShape::Peg => stack.max(p.position[2] + p.peg_height()),
                    _ => stack,
                }
            })
            .fold(f64::NEG_INFINITY, f64::max);
        let tallest = self.parts.iter().map(|p| p.height()).fold(0.0, f64::max);
        highest + self.motion.approach_height + 0.5 * tallest
    }

    /// The gripper's opening while it holds `part` (1-based) [m].
    pub fn part_grip(&self, part: usize) -> f64 {
        if !self.is_stacking() {
            return self.grip_opening(part);
        }
        self.parts[part - 1].grip_width()
    }

    /// The gripper's opening before a pick and after a place of `part` [m].
    pub fn part_open(&self, part: usize) -> f64 {
        if !self.is_stacking() {
            return self.open_opening(part);
        }
        (self.part_grip(part) + self.tool.gripper.opening_margin).min(self.tool.gripper.max_opening)
    }

    /// The opening of the gripper in the collision world: open for the widest part (a Hanoi
    /// cell: the largest disc).
    pub fn widest_open(&self) -> f64 {
        if !self.is_stacking() {
            return self.open_opening(self.discs.count.max(1));
        }
        (1..=self.parts.len())
            .map(|k| self.part_open(k))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::super::*;
    use nalgebra::Vector3;
    use std::path::Path;

    fn example(name: &str) -> Cell {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../cells")
            .join(format!("{name}.toml"));
        Cell::load(&path).unwrap()
    }

    #[test]
    fn a_part_stands_on_the_parts_below_it_and_the_grasp_turns_with_the_place() {
        let cell = example("assembly");
        // fixture (place 5) at z 0.03: the base (0.02), a pin (0.03) on it, the cap (0.015) on top
        let on_base = cell.part_center(5, &[1], 2);
        assert!(
            (on_base.z - (0.03 + 0.02 + 0.015)).abs() < 1e-12,
            "{on_base}"
        );
        let cap = cell.part_center(5, &[1, 2, 3], 4);
        assert!((cap.z - (0.03 + 0.08 + 0.0075)).abs() < 1e-12, "{cap}");
        let grasp = cell.part_grasp(5, &[1], 2);
        assert!(
            (grasp.rotation * Vector3::z() + Vector3::z()).norm() < 1e-12,
            "points down"
        );
        // the fingers open along the place's x axis, turned by its yaw 0.5
        let x = grasp.rotation * Vector3::x();
        assert!((x.y.atan2(x.x) - 0.5).abs() < 1e-12, "{x}");
        // every approach is at one height, above the tallest stack any place can hold
        let top = cell.place_approach(1).translation.vector.z;
        assert_eq!(top, cell.place_approach(5).translation.vector.z);
        assert!(top >= 0.03 + 0.095 + cell.motion.approach_height, "{top}");
        assert_eq!(cell.initial_stacks()[4], Vec::<usize>::new());
        assert_eq!(cell.initial_stacks()[3], vec![4]);
    }

    #[test]
    fn a_hanoi_cell_keeps_its_bar_and_disc_poses() {
        let cell = Cell::default();
        assert_eq!(cell.initial_stacks(), vec![vec![3, 2, 1], vec![], vec![]]);
        assert_eq!(cell.part_grasp(2, &[3], 1), cell.grasp_pose(2, 1));
        assert_eq!(cell.place_approach(3), cell.approach_pose(3));
        assert_eq!(cell.widest_open(), cell.open_opening(3));
        assert_eq!(
            (cell.part_name(2), cell.place_name(1)),
            ("disc_2".into(), "bar_1".into())
        );
    }

    #[test]
    fn a_supply_holds_only_its_initial_stack() {
        let cell = example("palletising");
        assert!((cell.tallest_stack(1) - 8.0 * 0.03).abs() < 1e-12);
        assert!((cell.tallest_stack(2) - 2.0 * 0.03).abs() < 1e-12);
    }
}

//! What a layout implies: disc sizes, stack heights, grasp and approach poses, gripper
//! openings.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::{Cell, DiscShape};

impl Cell {
    /// The same cell with `count` discs (sizes follow `smallest` … `largest`; explicit
    /// `diameters` are dropped when their number differs).
    pub fn with_discs(mut self, count: usize) -> Cell {
        if self.discs.count != count {
            if self
                .discs
                .diameters
                .as_ref()
                .is_some_and(|d| d.len() != count)
            {
                self.discs.diameters = None;
            }
            self.discs.count = count;
        }
        self
    }

    /// The cell with every derived value written out: explicit disc diameters and hole.
    /// This is the cell written into `trajectory.json`.
    pub fn resolved(&self) -> Cell {
        let mut cell = self.clone();
        cell.discs.diameters = Some(self.disc_diameters());
        if self.discs.shape == DiscShape::Ring {
            cell.discs.hole_diameter = Some(self.hole_diameter());
        }
        cell
    }

    /// Disc diameters (cube: edges) from disc 1 (the smallest) up [m].
    pub fn disc_diameters(&self) -> Vec<f64> {
        if let Some(d) = &self.discs.diameters {
            return d.clone();
        }
        let n = self.discs.count;
        (0..n)
            .map(|i| {
                if n == 1 {
                    self.discs.largest
                } else {
                    let f = i as f64 / (n - 1) as f64;
                    self.discs.smallest + f * (self.discs.largest - self.discs.smallest)
                }
            })
            .collect()
    }

    /// Diameter of the rings' hole [m].
    pub fn hole_diameter(&self) -> f64 {
        self.discs.hole_diameter.unwrap_or_else(|| {
            let widest = self.bars.iter().map(|b| b.radius).fold(0.0, f64::max);
            2.0 * (widest + self.discs.hole_clearance)
        })
    }

    /// Height of level 0 on a bar (1-based): the bar's foot for rings, its top for cubes [m].
    pub fn stack_base(&self, bar: usize) -> f64 {
        let b = &self.bars[bar - 1];
        match self.discs.shape {
            DiscShape::Ring => b.position[2],
            DiscShape::Cube => b.top(),
        }
    }

    /// Centre of a disc resting on `bar` (1-based) at `level` (0 = on the base) [m].
    pub fn disc_center(&self, bar: usize, level: usize) -> Point3<f64> {
        let b = &self.bars[bar - 1];
        let z = self.stack_base(bar) + self.discs.thickness * (level as f64 + 0.5);
        Point3::new(b.position[0], b.position[1], z)
    }

    /// Orientation of the TCP at every grasp: tool z pointing down, rotated by `grasp_yaw`.
    pub fn grasp_rotation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.tool.grasp_yaw)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI)
    }

    /// TCP pose that grasps the disc at `level` on `bar` (1-based), in the base frame.
    pub fn grasp_pose(&self, bar: usize, level: usize) -> Isometry3<f64> {
        Isometry3::from_parts(self.disc_center(bar, level).into(), self.grasp_rotation())
    }

    /// Height of the TCP at the top of every approach and retreat [m]: the bottom of a carried
    /// disc clears the highest bar top or stack top by `approach_height`.
    pub fn transfer_height(&self) -> f64 {
        let t = self.discs.thickness;
        let others = self.discs.count.saturating_sub(1) as f64 * t;
        let highest = (1..=self.bars.len())
            .map(|i| {
                let top = self.bars[i - 1].top();
                top.max(self.stack_base(i) + others)
            })
            .fold(f64::NEG_INFINITY, f64::max);
        highest + self.motion.approach_height + 0.5 * t
    }

    /// TCP pose above `bar` at [`Cell::transfer_height`].
    pub fn approach_pose(&self, bar: usize) -> Isometry3<f64> {
        let b = &self.bars[bar - 1];
        Isometry3::from_parts(
            Translation3::new(b.position[0], b.position[1], self.transfer_height()),
            self.grasp_rotation(),
        )
    }

    /// Gripper opening while holding disc `disc` (1-based) [m].
    pub fn grip_opening(&self, disc: usize) -> f64 {
        self.disc_diameters()[disc - 1]
    }

    /// Gripper opening before a pick and after a place of disc `disc` [m].
    pub fn open_opening(&self, disc: usize) -> f64 {
        (self.grip_opening(disc) + self.tool.gripper.opening_margin)
            .min(self.tool.gripper.max_opening)
    }
}

#[cfg(test)]
mod tests {
    use super::super::*;
    use nalgebra::Vector3;

    #[test]
    fn default_cell_is_valid_and_within_sensible_reach() {
        let cell = Cell::default();
        cell.validate().unwrap();
        for b in &cell.bars {
            let r = (b.position[0].powi(2) + b.position[1].powi(2)).sqrt();
            assert!((0.45..=0.6).contains(&r), "bar at {r} m");
        }
        let d = cell.disc_diameters();
        assert_eq!(d.len(), 3);
        for (got, want) in d.iter().zip([0.04, 0.065, 0.09]) {
            assert!((got - want).abs() < 1e-12, "{d:?}");
        }
        assert!((cell.hole_diameter() - 0.022).abs() < 1e-12);
    }

    #[test]
    fn default_cell_accepts_one_to_six_discs() {
        for n in 1..=6 {
            Cell::default().with_discs(n).validate().unwrap();
        }
    }

    #[test]
    fn grasp_pose_points_down_at_the_disc() {
        let cell = Cell::default();
        let p = cell.grasp_pose(2, 1);
        let z = p.rotation * Vector3::z();
        assert!((z - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12);
        assert!((p.translation.z - 0.018).abs() < 1e-12);
        assert!(cell.transfer_height() > cell.bars[0].top() + 0.02);
    }
}

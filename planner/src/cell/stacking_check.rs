//! The checks of a stacking cell's places, parts and task: every number in its range, names
//! unique, places on the table and apart, every part fits wherever the rules let it go (a slot
//! or flat place its footprint, a peg only rings and not taller than the peg), the gripper
//! opens wide enough; then the task layer's own checks (names in the stacks and rules, a goal
//! the rules can reach).

use std::f64::consts::PI;

use super::validate::{coordinates, within};
use super::{Cell, CellError, PartShape, PlaceShape, PlaceSpec};

fn bad(subject: impl Into<String>, message: impl Into<String>) -> CellError {
    CellError::Stacking {
        subject: subject.into(),
        message: message.into(),
    }
}

/// The footprint of a place as an oriented rectangle: centre, yaw, half sizes.
struct Rect {
    c: [f64; 2],
    yaw: f64,
    half: [f64; 2],
}

impl Rect {
    fn corners(&self) -> [[f64; 2]; 4] {
        let (s, c) = self.yaw.sin_cos();
        let [hx, hy] = self.half;
        [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)].map(|(a, b)| {
            let (x, y) = (a * hx, b * hy);
            [self.c[0] + c * x - s * y, self.c[1] + s * x + c * y]
        })
    }

    /// Whether the interiors of two rectangles meet (separating axes).
    fn overlaps(&self, other: &Rect) -> bool {
        let (ca, cb) = (self.corners(), other.corners());
        let axes = [
            self.yaw,
            self.yaw + PI / 2.0,
            other.yaw,
            other.yaw + PI / 2.0,
        ];
        axes.iter().all(|&a| {
            let (s, c) = a.sin_cos();
            let project = |p: &[f64; 2]| c * p[0] + s * p[1];
            let span = |cs: &[[f64; 2]; 4]| {
                cs.iter()
                    .map(project)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    })
            };
            let ((a0, a1), (b0, b1)) = (span(&ca), span(&cb));
            a0.min(a1).max(b0) < a1.min(b1) - 1e-9
        })
    }
}

impl Cell {
    /// Whether the rules let part `part` (0-based) go to place `place` (0-based): not a place it
    /// must never visit, not larger than the place's `max_size`, not onto a supply it does not
    /// start on.
    fn may_visit(&self, part: usize, place: usize) -> bool {
        let (q, p) = (&self.parts[part], &self.places[place]);
        let Some(task) = &self.task else { return false };
        let never = task
            .rules
            .never
            .iter()
            .any(|n| n.part == q.name && n.place == p.name);
        let starts_here = task
            .initial
            .get(&p.name)
            .is_some_and(|s| s.contains(&q.name));
        let too_large = p.max_size.is_some_and(|m| q.rank() > m);
        starts_here || !(never || too_large || p.supply)
    }

    /// The footprint a place needs: a flat place's or slot's size; a peg's diameter or the
    /// widest ring that may go on it.
    fn footprint_rect(&self, place: usize) -> Rect {
        let p = &self.places[place];
        let [sx, sy] = match p.kind {
            PlaceShape::Peg => {
                let widest = (0..self.parts.len())
                    .filter(|&k| self.may_visit(k, place))
                    .map(|k| self.parts[k].dimensions[0])
                    .fold(2.0 * p.peg_radius(), f64::max);
                [widest, widest]
            }
            _ => p.footprint(),
        };
        Rect {
            c: [p.position[0], p.position[1]],
            yaw: p.yaw,
            half: [sx / 2.0, sy / 2.0],
        }
    }

    /// A ring's hole diameter: given, or the widest peg's diameter plus twice
    /// `discs.hole_clearance`.
    pub fn ring_hole(&self, part: usize) -> f64 {
        self.parts[part - 1].hole.unwrap_or_else(|| {
            let widest = self
                .places
                .iter()
                .filter(|p| p.kind == PlaceShape::Peg)
                .map(PlaceSpec::peg_radius)
                .fold(0.0, f64::max);
            2.0 * (widest + self.discs.hole_clearance)
        })
    }

    /// Every check of a stacking cell (nothing for a Hanoi cell without `parts` or `[task]`).
    pub(super) fn validate_stacking(&self) -> Result<(), CellError> {
        if !self.is_stacking() {
            if !self.parts.is_empty() || self.task.is_some() {
                return Err(bad(
                    "parts",
                    "[[parts]] and [task] describe a stacking cell and need [[places]] (a Hanoi cell uses [discs] and [[bars]])",
                ));
            }
            return Ok(());
        }
        if self.task.is_none() {
            return Err(bad(
                "task",
                "a cell with [[places]] needs [task]: its initial stacks and goal",
            ));
        }
        if self.parts.is_empty() {
            return Err(bad("parts", "a cell with [[places]] needs [[parts]]"));
        }
        self.validate_names()?;
        for i in 0..self.places.len() {
            self.validate_place(i)?;
        }
        for k in 0..self.parts.len() {
            self.validate_part(k)?;
        }
        for a in 0..self.places.len() {
            for b in a + 1..self.places.len() {
                if self.footprint_rect(a).overlaps(&self.footprint_rect(b)) {
                    return Err(bad(
                        format!("places {} and {}", self.places[a].name, self.places[b].name),
                        "their footprints overlap (a flat place's or slot's size, a peg's widest ring); move them apart",
                    ));
                }
            }
        }
        for k in 0..self.parts.len() {
            for i in 0..self.places.len() {
                if self.may_visit(k, i) {
                    self.validate_fit(k, i)?;
                }
            }
        }
        for (i, p) in self.places.iter().enumerate() {
            if p.kind == PlaceShape::Peg {
                let stack = self.peg_stack(i);
                if stack > p.peg_height() + 1e-9 {
                    return Err(bad(
                        format!("place {}", p.name),
                        format!(
                            "a stack of the rings that may go on it is {stack:.4} m tall, more than the peg's height {:.4} m: the top ring would not be on the peg (lower its capacity or raise its height)",
                            p.peg_height()
                        ),
                    ));
                }
            }
        }
        let spec = self.stacking_task().ok_or_else(|| bad("task", "missing"))?;
        task::stacking::Stacking::new(&spec).map_err(CellError::Task)?;
        Ok(())
    }

    /// The tallest stack of rings peg `place` (0-based) may hold [m].
    fn peg_stack(&self, place: usize) -> f64 {
        let mut heights: Vec<f64> = (0..self.parts.len())
            .filter(|&k| self.may_visit(k, place))
            .map(|k| self.parts[k].height())
            .collect();
        heights.sort_by(|a, b| b.total_cmp(a));
        let capacity = self.places[place].capacity.unwrap_or(heights.len());
        heights.iter().take(capacity).sum()
    }

    fn validate_names(&self) -> Result<(), CellError> {
        let mut seen: Vec<(&str, &str)> = vec![("table", "the table")];
        seen.extend(
            self.obstacles
                .iter()
                .map(|o| (o.name.as_str(), "an obstacle")),
        );
        let named = self
            .places
            .iter()
            .map(|p| (p.name.as_str(), "place", "another place"))
            .chain(
                self.parts
                    .iter()
                    .map(|p| (p.name.as_str(), "part", "another part or a place")),
            );
        // each name with what it is and, for a later clash, what took it
        for (name, what, taken_by) in named {
            let ok = !name.is_empty()
                && name.len() <= 64
                && name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if !ok {
                return Err(bad(
                    format!("{what} {name:?}"),
                    "expected a name of 1 to 64 letters, digits, '_' or '-'",
                ));
            }
            if let Some((_, other)) = seen.iter().find(|(n, _)| *n == name) {
                return Err(bad(
                    format!("{what} {name}"),
                    format!("is listed twice: the name is taken by {other}"),
                ));
            }
            seen.push((name, taken_by));
        }
        Ok(())
    }

    fn validate_place(&self, i: usize) -> Result<(), CellError> {
        let p = &self.places[i];
        let field = |f: &str| format!("places[{i}].{f}");
        coordinates(&field("position"), &p.position)?;
        within(&field("yaw"), p.yaw, -PI, PI, " rad")?;
        if let Some(r) = p.radius {
            within(&field("radius"), r, 1e-3, 0.2, " m")?;
        }
        if let Some(h) = p.height {
            within(&field("height"), h, 1e-2, 1.0, " m")?;
        }
        if let Some(size) = p.size {
            for (k, v) in size.iter().enumerate() {
                within(&field(&format!("size[{k}]")), *v, 5e-3, 2.0, " m")?;
            }
        }
        let subject = format!("place {}", p.name);
        match p.kind {
            PlaceShape::Peg if p.size.is_some() => {
                return Err(bad(subject, "a peg has radius and height, not size"))
            }
            PlaceShape::Flat | PlaceShape::Slot if p.radius.is_some() || p.height.is_some() => {
                return Err(bad(
                    subject,
                    "a flat place or slot has size, not radius or height (those are a peg's)",
                ))
            }
            _ => {}
        }
        let t = &self.table;
        let (x0, x1) = (t.center[0] - t.size[0] / 2.0, t.center[0] + t.size[0] / 2.0);
        let (y0, y1) = (t.center[1] - t.size[1] / 2.0, t.center[1] + t.size[1] / 2.0);
        let (x, y, z) = (p.position[0], p.position[1], p.position[2]);
        if x < x0 || x > x1 || y < y0 || y > y1 {
            return Err(bad(
                subject,
                format!("at ({x:.3}, {y:.3}) m stands off the table (x {x0:.3} … {x1:.3}, y {y0:.3} … {y1:.3})"),
            ));
        }
        let on_table = (z - t.top).abs() <= 1e-6;
        if p.kind == PlaceShape::Peg && !on_table {
            return Err(bad(
                subject,
                format!(
                    "position[2] = {z} m: a peg stands on the table, table.top = {} m",
                    t.top
                ),
            ));
        }
        if z < t.top - 1e-6 || z > t.top + 1.0 {
            return Err(bad(
                subject,
                format!(
                    "position[2] = {z} m: expected the table top ({} m) up to 1 m above it",
                    t.top
                ),
            ));
        }
        Ok(())
    }

    fn validate_part(&self, k: usize) -> Result<(), CellError> {
        let q = &self.parts[k];
        let field = |f: &str| format!("parts[{k}].{f}");
        for (i, v) in q.dimensions.iter().enumerate() {
            within(&field(&format!("dimensions[{i}]")), *v, 2e-3, 0.5, " m")?;
        }
        if let Some(m) = q.mass {
            within(&field("mass"), m, 0.0, 6.0, " kg")?;
        }
        if let Some(s) = q.size {
            within(
                &field("size"),
                f64::from(s),
                1.0,
                f64::from(task::stacking::MAX_SIZE),
                "",
            )?;
        }
        let subject = format!("part {}", q.name);
        let [dx, dy, dz] = q.dimensions;
        match q.shape {
            PartShape::Cube if dx != dy || dy != dz => {
                return Err(bad(
                    subject,
                    format!("a cube's three dimensions are equal, not {dx} × {dy} × {dz} m"),
                ))
            }
            PartShape::Ring | PartShape::Cylinder if dx != dy => {
                return Err(bad(
                    subject,
                    format!(
                        "a ring's or cylinder's dimensions[0] and [1] are its diameter, equal, not {dx} and {dy} m"
                    ),
                ))
            }
            _ => {}
        }
        match (q.shape, q.hole) {
            (PartShape::Ring, _) => {
                let hole = self.ring_hole(k + 1);
                if q.hole.is_some() {
                    within(&field("hole"), hole, 1e-3, 0.5, " m")?;
                }
                if hole >= dx {
                    return Err(bad(
                        subject,
                        format!(
                            "hole diameter {hole:.4} m is not smaller than its diameter {dx:.4} m"
                        ),
                    ));
                }
            }
            (_, Some(_)) => return Err(bad(subject, "only a ring has a hole")),
            _ => {}
        }
        let g = &self.tool.gripper;
        let needed = q.grip_width() + g.opening_margin;
        if needed > g.max_opening + 1e-9 {
            return Err(bad(
                subject,
                format!(
                    "needs the gripper to open {needed:.4} m (dimensions[0] plus opening_margin), more than tool.gripper.max_opening = {:.4} m",
                    g.max_opening
                ),
            ));
        }
        Ok(())
    }

    /// Part `k` fits place `i` (both 0-based) where the rules let it go.
    fn validate_fit(&self, k: usize, i: usize) -> Result<(), CellError> {
        let (q, p) = (&self.parts[k], &self.places[i]);
        let subject = format!("part {} at place {}", q.name, p.name);
        match p.kind {
            PlaceShape::Peg => {
                if q.shape != PartShape::Ring {
                    return Err(bad(
                        subject,
                        format!(
                            "the part is a {}, and only rings are threaded on a peg; add rules.never = [{{ part = \"{}\", place = \"{}\" }}] or make the place flat",
                            q.shape.name(), q.name, p.name
                        ),
                    ));
                }
                let hole = self.ring_hole(k + 1);
                if hole <= 2.0 * p.peg_radius() {
                    return Err(bad(
                        subject,
                        format!(
                            "the ring's hole ({hole:.4} m) is not wider than the peg ({:.4} m): it would not go on the peg",
                            2.0 * p.peg_radius()
                        ),
                    ));
                }
            }
            PlaceShape::Flat | PlaceShape::Slot => {
                // the part turns with the grasp: tool.grasp_yaw relative to the place
                let (s, c) = self.tool.grasp_yaw.sin_cos();
                let [dx, dy, _] = q.dimensions;
                let round = matches!(q.shape, PartShape::Ring | PartShape::Cylinder);
                let (ex, ey) = if round {
                    (dx, dy)
                } else {
                    (
                        (c * dx).abs() + (s * dy).abs(),
                        (s * dx).abs() + (c * dy).abs(),
                    )
                };
                let [sx, sy] = p.footprint();
                if ex > sx + 1e-9 || ey > sy + 1e-9 {
                    let what = if p.kind == PlaceShape::Slot {
                        "slot"
                    } else {
                        "flat place"
                    };
                    return Err(bad(
                        subject,
                        format!(
                            "the part ({ex:.4} × {ey:.4} m) is larger than its {what} ({sx:.4} × {sy:.4} m); enlarge the {what}'s size, or keep the part away with max_size or rules.never"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: f64, y: f64, yaw: f64, sx: f64, sy: f64) -> Rect {
        Rect {
            c: [x, y],
            yaw,
            half: [sx / 2.0, sy / 2.0],
        }
    }

    #[test]
    fn footprints_overlap_by_their_turned_rectangles() {
        // side by side, touching: no overlap; a little closer: overlap
        assert!(!rect(0.0, 0.0, 0.0, 0.1, 0.1).overlaps(&rect(0.1, 0.0, 0.0, 0.1, 0.1)));
        assert!(rect(0.0, 0.0, 0.0, 0.1, 0.1).overlaps(&rect(0.099, 0.0, 0.0, 0.1, 0.1)));
        // a long thin place turned by 45° reaches a square off its unturned line...
        let thin = rect(0.0, 0.0, PI / 4.0, 0.3, 0.01);
        assert!(thin.overlaps(&rect(0.1, 0.1, 0.0, 0.02, 0.02)));
        // ...misses the mirrored one, and unturned it meets a square on its line
        assert!(!thin.overlaps(&rect(0.1, -0.1, 0.0, 0.02, 0.02)));
        assert!(rect(0.0, 0.0, 0.0, 0.3, 0.01).overlaps(&rect(0.1, 0.0, 0.0, 0.02, 0.02)));
    }
}

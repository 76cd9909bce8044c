//! Every check of a layout, in one place: each field against its range, then the geometry
//! (bars apart and on the table, discs fit, hole wider than the bars, stack shorter than the
//! bars, gripper wide enough). Errors name the field, the value and what is allowed.

use std::f64::consts::PI;

use super::{Cell, CellError, DiscShape, BAR_COUNT, BUILT_IN_ROBOTS, MAX_DISCS};

fn finite(field: &str, value: f64) -> Result<(), CellError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(CellError::NotFinite {
            field: field.to_owned(),
            value,
        })
    }
}

/// Checks `lo < value ≤ hi` (`open_low`) or `lo ≤ value ≤ hi`.
fn range(field: &str, value: f64, lo: f64, hi: f64, open_low: bool) -> Result<(), CellError> {
    finite(field, value)?;
    let low_ok = if open_low { value > lo } else { value >= lo };
    if low_ok && value <= hi {
        Ok(())
    } else {
        let bracket = if open_low { "(" } else { "[" };
        Err(CellError::OutOfRange {
            field: field.to_owned(),
            value,
            expected: format!(
                "a value in {bracket}{}, {}]",
                kinematics::Readable(lo),
                kinematics::Readable(hi)
            ),
        })
    }
}

/// Largest coordinate of a position in the cell \[m\].
pub const MAX_COORDINATE_M: f64 = 100.0;

/// Checks `lo ≤ value ≤ hi`, said as `lo … hi unit`.
pub(super) fn within(
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<(), CellError> {
    finite(field, value)?;
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(CellError::OutOfRange {
            field: field.to_owned(),
            value,
            expected: format!(
                "{} … {}{unit}",
                kinematics::Readable(lo),
                kinematics::Readable(hi)
            ),
        })
    }
}

/// Each coordinate finite and within ±[`MAX_COORDINATE_M`].
pub(super) fn coordinates(field: &str, values: &[f64]) -> Result<(), CellError> {
    for (i, v) in values.iter().enumerate() {
        within(
            &format!("{field}[{i}]"),
            *v,
            -MAX_COORDINATE_M,
            MAX_COORDINATE_M,
            " m",
        )?;
    }
    Ok(())
}

fn all_within(field: &str, values: &[f64], lo: f64, hi: f64, unit: &str) -> Result<(), CellError> {
    for (i, v) in values.iter().enumerate() {
        within(&format!("{field}[{i}]"), *v, lo, hi, unit)?;
    }
    Ok(())
}

impl Cell {
    /// Checks every field and the geometry (bars apart, discs fit, hole wider than the bars,
    /// stack shorter than the bars, gripper wide enough). Errors name the field, the value and
    /// what is allowed.
    pub fn validate(&self) -> Result<(), CellError> {
        self.validate_robot()?;
        self.validate_tool()?;
        self.validate_table_and_bars()?;
        self.validate_discs()?;
        self.validate_motion()?;
        self.validate_stacking()?;
        self.krl.validate(self)?;
        Ok(())
    }

    fn validate_robot(&self) -> Result<(), CellError> {
        let r = &self.robot;
        match (&r.model, &r.urdf) {
            (Some(model), Some(urdf)) => {
                return Err(CellError::RobotConflict {
                    model: model.clone(),
                    urdf: urdf.clone(),
                })
            }
            (Some(name), None) if !BUILT_IN_ROBOTS.contains(&name.as_str()) => {
                return Err(CellError::UnknownModel { name: name.clone() })
            }
            _ => {}
        }
        if r.urdf.is_some() != r.sidecar.is_some() {
            return Err(CellError::SidecarMismatch);
        }
        coordinates("robot.base_pose.xyz", &r.base_pose.xyz)?;
        all_within(
            "robot.base_pose.rpy",
            &r.base_pose.rpy,
            -2.0 * PI,
            2.0 * PI,
            " rad",
        )
    }

    fn validate_tool(&self) -> Result<(), CellError> {
        let t = &self.tool;
        all_within("tool.tcp.rpy", &t.tcp.rpy, -2.0 * PI, 2.0 * PI, " rad")?;
        for (i, v) in t.tcp.xyz.iter().enumerate() {
            range(&format!("tool.tcp.xyz[{i}]"), *v, -1.0, 1.0, false)?;
        }
        range("tool.grasp_yaw", t.grasp_yaw, -PI, PI, false)?;
        let g = &t.gripper;
        for (i, v) in g.body.iter().enumerate() {
            within(&format!("tool.gripper.body[{i}]"), *v, 1e-4, 1.0, " m")?;
        }
        within(
            "tool.gripper.finger_length",
            g.finger_length,
            1e-3,
            1.0,
            " m",
        )?;
        within("tool.gripper.finger_width", g.finger_width, 1e-3, 0.5, " m")?;
        within(
            "tool.gripper.finger_thickness",
            g.finger_thickness,
            1e-3,
            0.5,
            " m",
        )?;
        within("tool.gripper.max_opening", g.max_opening, 1e-3, 1.0, " m")?;
        range(
            "tool.gripper.opening_margin",
            g.opening_margin,
            0.0,
            0.5,
            false,
        )
    }

    fn validate_table_and_bars(&self) -> Result<(), CellError> {
        let t = &self.table;
        coordinates("table.center", &t.center)?;
        range("table.top", t.top, -2.0, 2.0, false)?;
        for (i, v) in t.size.iter().enumerate() {
            within(&format!("table.size[{i}]"), *v, 1e-2, 10.0, " m")?;
        }
        if self.bars.len() != BAR_COUNT {
            return Err(CellError::Count {
                field: "bars".into(),
                count: self.bars.len(),
                expected: format!("exactly {BAR_COUNT}"),
            });
        }
        if self.is_stacking() {
            // the places replace the bars (checked in validate_stacking)
            return Ok(());
        }
        for (i, b) in self.bars.iter().enumerate() {
            coordinates(&format!("bars[{i}].position"), &b.position)?;
            if (b.position[2] - t.top).abs() > 1e-6 {
                return Err(CellError::OutOfRange {
                    field: format!("bars[{i}].position[2]"),
                    value: b.position[2],
                    expected: format!(
                        "the height of the table top, table.top = {} m: a bar stands on the table",
                        kinematics::Readable(t.top)
                    ),
                });
            }
            within(&format!("bars[{i}].radius"), b.radius, 1e-3, 0.2, " m")?;
            within(&format!("bars[{i}].height"), b.height, 1e-2, 1.0, " m")?;
            let (x0, x1) = (t.center[0] - t.size[0] / 2.0, t.center[0] + t.size[0] / 2.0);
            let (y0, y1) = (t.center[1] - t.size[1] / 2.0, t.center[1] + t.size[1] / 2.0);
            let (x, y) = (b.position[0], b.position[1]);
            if x < x0 || x > x1 || y < y0 || y > y1 {
                return Err(CellError::BarOffTable {
                    bar: i + 1,
                    x,
                    y,
                    x0,
                    x1,
                    y0,
                    y1,
                });
            }
        }
        for (a, b, distance) in self.bar_pairs() {
            let min = self.bars[a - 1].radius + self.bars[b - 1].radius;
            if distance <= min {
                return Err(CellError::BarsOverlap {
                    a,
                    b,
                    distance,
                    min,
                });
            }
        }
        Ok(())
    }

    /// Every pair of bars (1-based) with the distance between their axes [m].
    fn bar_pairs(&self) -> Vec<(usize, usize, f64)> {
        let mut pairs = Vec::new();
        for a in 0..self.bars.len() {
            for b in a + 1..self.bars.len() {
                let (pa, pb) = (self.bars[a].position, self.bars[b].position);
                let d = ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2)).sqrt();
                pairs.push((a + 1, b + 1, d));
            }
        }
        pairs
    }

    fn validate_discs(&self) -> Result<(), CellError> {
        if self.is_stacking() {
            return Ok(());
        }
        let d = &self.discs;
        if d.count == 0 || d.count > MAX_DISCS {
            return Err(CellError::OutOfRange {
                field: "discs.count".into(),
                value: d.count as f64,
                expected: format!("an integer in [1, {MAX_DISCS}]"),
            });
        }
        within("discs.thickness", d.thickness, 1e-3, 0.5, " m")?;
        range("discs.hole_clearance", d.hole_clearance, 0.0, 0.1, false)?;
        match &d.diameters {
            Some(list) => {
                if list.len() != d.count {
                    return Err(CellError::Count {
                        field: "discs.diameters".into(),
                        count: list.len(),
                        expected: format!("discs.count = {}", d.count),
                    });
                }
                for (i, v) in list.iter().enumerate() {
                    within(&format!("discs.diameters[{i}]"), *v, 1e-3, 1.0, " m")?;
                }
            }
            None => {
                within("discs.smallest", d.smallest, 1e-3, 1.0, " m")?;
                within("discs.largest", d.largest, 1e-3, 1.0, " m")?;
                if d.count > 1 && d.largest <= d.smallest {
                    return Err(CellError::OutOfRange {
                        field: "discs.largest".into(),
                        value: d.largest,
                        expected: format!("more than discs.smallest = {}", d.smallest),
                    });
                }
            }
        }
        let sizes = self.disc_diameters();
        for i in 1..sizes.len() {
            if sizes[i] <= sizes[i - 1] {
                return Err(CellError::NotIncreasing {
                    disc: i + 1,
                    diameter: sizes[i],
                    smaller: i,
                    smaller_diameter: sizes[i - 1],
                });
            }
        }
        let (largest, widest) = (sizes.len(), sizes[sizes.len() - 1]);
        for (a, b, distance) in self.bar_pairs() {
            if widest >= distance {
                return Err(CellError::DiscTooWide {
                    disc: largest,
                    diameter: widest,
                    a,
                    b,
                    distance,
                });
            }
        }
        if d.shape == DiscShape::Ring {
            let hole = self.hole_diameter();
            if let Some(h) = d.hole_diameter {
                within("discs.hole_diameter", h, 1e-3, 1.0, " m")?;
            }
            for (i, b) in self.bars.iter().enumerate() {
                if hole <= 2.0 * b.radius {
                    return Err(CellError::HoleTooSmall {
                        hole,
                        bar: i + 1,
                        bar_diameter: 2.0 * b.radius,
                    });
                }
                let stack = d.count as f64 * d.thickness;
                if stack > b.height + 1e-9 {
                    return Err(CellError::StackTooTall {
                        count: d.count,
                        stack,
                        bar: i + 1,
                        height: b.height,
                    });
                }
            }
            if hole >= sizes[0] {
                return Err(CellError::HoleTooLarge {
                    disc: 1,
                    hole,
                    diameter: sizes[0],
                });
            }
        }
        let g = &self.tool.gripper;
        let needed = widest + g.opening_margin;
        if needed > g.max_opening + 1e-9 {
            return Err(CellError::GripperTooSmall {
                max_opening: g.max_opening,
                disc: largest,
                needed,
            });
        }
        Ok(())
    }

    fn validate_motion(&self) -> Result<(), CellError> {
        let m = &self.motion;
        within("motion.approach_height", m.approach_height, 1e-3, 0.5, " m")?;
        within("motion.line_speed", m.line_speed, 1e-3, 2.0, " m/s")?;
        within(
            "motion.line_acceleration",
            m.line_acceleration,
            1e-2,
            20.0,
            " m/s²",
        )?;
        if let Some(j) = m.line_jerk {
            within("motion.line_jerk", j, 0.1, 2000.0, " m/s³")?;
        }
        within("motion.sample_period", m.sample_period, 1e-3, 0.1, " s")?;
        range("motion.gripper_dwell", m.gripper_dwell, 0.0, 10.0, false)?;
        range(
            "motion.check_resolution",
            m.check_resolution,
            1e-4,
            0.05,
            false,
        )?;
        for (i, f) in self.obstacles.iter().enumerate() {
            coordinates(&format!("obstacles[{i}].center"), &f.center)?;
            for (k, &v) in f.size.iter().enumerate() {
                within(&format!("obstacles[{i}].size[{k}]"), v, 1e-3, 10.0, " m")?;
            }
        }
        for (i, z) in self.speed_zones.iter().enumerate() {
            coordinates(&format!("speed_zones[{i}].center"), &z.center)?;
            for (k, &v) in z.size.iter().enumerate() {
                within(&format!("speed_zones[{i}].size[{k}]"), v, 1e-3, 10.0, " m")?;
            }
            // below 1 cm/s a motion through the zone would take hours of samples
            range(
                &format!("speed_zones[{i}].max_speed"),
                z.max_speed,
                0.01,
                10.0,
                false,
            )?;
            if z.name.trim().is_empty() || self.speed_zones[..i].iter().any(|o| o.name == z.name) {
                return Err(CellError::ZoneName {
                    index: i,
                    name: z.name.clone(),
                });
            }
        }
        let c = &self.clearances;
        range("clearances.robot", c.robot, 0.0, 0.1, false)?;
        range("clearances.carried", c.carried, 0.0, 0.1, false)?;
        range(
            "clearances.self_collision",
            c.self_collision,
            0.0,
            0.1,
            false,
        )?;
        let l = &self.limits;
        within("limits.velocity_scale", l.velocity_scale, 1e-3, 1.0, "")?;
        within(
            "limits.acceleration_scale",
            l.acceleration_scale,
            1e-3,
            1.0,
            "",
        )?;
        within("limits.jerk_scale", l.jerk_scale, 1e-3, 1.0, "")?;
        for (name, v) in [("lower", l.lower), ("upper", l.upper)] {
            if let Some(v) = v {
                all_within(
                    &format!("limits.{name}"),
                    &v,
                    -robots::limits::MAX_POSITION_RAD,
                    robots::limits::MAX_POSITION_RAD,
                    " rad",
                )?;
            }
        }
        if let (Some(lo), Some(hi)) = (l.lower, l.upper) {
            for i in 0..6 {
                if lo[i] >= hi[i] {
                    return Err(CellError::OutOfRange {
                        field: format!("limits.upper[{i}]"),
                        value: hi[i],
                        expected: format!("more than limits.lower[{i}] = {}", lo[i]),
                    });
                }
            }
        }
        let [speed, acceleration, jerk] = robots::limits::RANGES;
        for (name, v, (lo, hi, _)) in [
            ("max_velocity", l.max_velocity, speed),
            ("max_acceleration", l.max_acceleration, acceleration),
            ("max_jerk", l.max_jerk, jerk),
        ] {
            if let Some(v) = v {
                let unit = match name {
                    "max_velocity" => " rad/s",
                    "max_acceleration" => " rad/s²",
                    _ => " rad/s³",
                };
                all_within(&format!("limits.{name}"), &v, lo, hi, unit)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::*;

    fn err(cell: &Cell) -> String {
        cell.validate().unwrap_err().to_string()
    }

    #[test]
    fn the_disc_count_goes_up_to_what_the_task_layer_can_learn() {
        let mut cell = Cell::default().with_discs(MAX_DISCS + 1);
        let e = err(&cell);
        assert!(e.contains("discs.count") && e.contains("[1, 13]"), "{e}");
        // the most discs: thin enough to fit the bars, they pass
        cell = Cell::default().with_discs(MAX_DISCS);
        cell.discs.thickness = 0.005;
        cell.validate().unwrap();
        assert!(task::HanoiSpec {
            discs: MAX_DISCS,
            ..task::HanoiSpec::default()
        }
        .validate()
        .is_ok());
    }

    #[test]
    fn overlapping_bars_are_rejected() {
        let mut cell = Cell::default();
        cell.bars[1].position = [0.5, -0.195, 0.0];
        assert!(
            err(&cell).contains("bars 1 and 2 overlap"),
            "{}",
            err(&cell)
        );
    }

    #[test]
    fn disc_wider_than_the_gap_is_rejected() {
        let mut cell = Cell::default();
        cell.discs.largest = 0.25;
        cell.tool.gripper.max_opening = 0.3;
        let e = err(&cell);
        assert!(e.contains("disc 3") && e.contains("does not fit"), "{e}");
    }

    #[test]
    fn hole_smaller_than_bar_is_rejected() {
        let mut cell = Cell::default();
        cell.discs.hole_diameter = Some(0.01);
        let e = err(&cell);
        assert!(e.contains("not wider than bar 1"), "{e}");
    }

    #[test]
    fn negative_and_nan_sizes_are_rejected_with_field_and_value() {
        let mut cell = Cell::default();
        cell.bars[2].radius = -0.01;
        let e = err(&cell);
        assert!(
            e.contains("bars[2].radius = -0.01") && e.contains("0.001 … 0.2 m"),
            "{e}"
        );
        let mut cell = Cell::default();
        cell.discs.thickness = f64::NAN;
        assert!(err(&cell).contains("discs.thickness = NaN"));
        let mut cell = Cell::default();
        cell.motion.sample_period = 0.0;
        assert!(err(&cell).contains("motion.sample_period"));
    }

    #[test]
    fn too_tall_stack_and_small_gripper_are_rejected() {
        let cell = Cell::default().with_discs(7);
        assert!(err(&cell).contains("taller than bar 1"), "{}", err(&cell));
        let mut cell = Cell::default();
        cell.tool.gripper.max_opening = 0.08;
        assert!(err(&cell).contains("max_opening"));
    }

    #[test]
    fn speed_zones_are_checked_field_by_field() {
        let zone = |name: &str, size: f64, max_speed: f64| SpeedZoneSpec {
            name: name.into(),
            center: [0.6, 0.0, 0.2],
            size: [0.1, size, 0.1],
            max_speed,
        };
        let mut cell = Cell {
            speed_zones: vec![zone("a", 0.1, 0.25), zone("b", 0.1, 0.25)],
            ..Cell::default()
        };
        cell.validate().unwrap();
        for (zones, field) in [
            (vec![zone("a", 0.0, 0.25)], "speed_zones[0].size[1]"),
            (vec![zone("a", 0.1, -1.0)], "speed_zones[0].max_speed"),
            (vec![zone("a", 0.1, 0.005)], "speed_zones[0].max_speed"),
            (
                vec![zone("a", 0.1, 0.25), zone("b", 0.1, f64::NAN)],
                "speed_zones[1].max_speed",
            ),
            (
                vec![zone("a", 0.1, 0.25), zone("a", 0.1, 0.25)],
                "speed_zones[1].name",
            ),
            (vec![zone(" ", 0.1, 0.25)], "speed_zones[0].name"),
        ] {
            cell.speed_zones = zones;
            let e = cell.validate().unwrap_err().to_string();
            assert!(e.starts_with(field), "{field}: {e}");
        }
        let parsed = Cell::from_toml_str(
            "[[speed_zones]]\nname = \"w\"\ncenter = [0.6, 0, 0.2]\nsize = [0.1, 0.1, 0.1]\nmax_speed = 0.1\n",
        )
        .unwrap();
        assert_eq!(parsed.speed_zones[0].to_zone().max_speed, 0.1);
        assert!(Cell::from_toml_str("[[speed_zones]]\nname = \"w\"\nspeed = 1\n").is_err());
    }
}

//! The built-in cell: what a layout file that says nothing holds (`cells/default.toml` is a
//! commented copy).

use super::*;

impl Default for RobotSpec {
    fn default() -> Self {
        Self {
            model: Some("agilus".to_owned()),
            urdf: None,
            sidecar: None,
            base_pose: PoseSpec::default(),
        }
    }
}

impl Default for ToolSpec {
    fn default() -> Self {
        Self {
            tcp: PoseSpec {
                xyz: [0.0, 0.0, 0.12],
                rpy: [0.0, 0.0, 0.0],
            },
            grasp_yaw: 0.0,
            gripper: GripperSpec::default(),
        }
    }
}

impl Default for GripperSpec {
    fn default() -> Self {
        Self {
            body: [0.13, 0.05, 0.03],
            finger_length: 0.091,
            finger_width: 0.02,
            finger_thickness: 0.01,
            max_opening: 0.11,
            opening_margin: 0.01,
        }
    }
}

impl Default for Table {
    fn default() -> Self {
        Self {
            center: [0.55, 0.0],
            top: 0.0,
            size: [0.5, 0.8, 0.04],
        }
    }
}

impl Default for Bar {
    fn default() -> Self {
        Self {
            position: [0.5, 0.0, 0.0],
            radius: 0.008,
            height: 0.08,
        }
    }
}

impl Default for Discs {
    fn default() -> Self {
        Self {
            count: 3,
            shape: DiscShape::Ring,
            smallest: 0.04,
            largest: 0.09,
            diameters: None,
            thickness: 0.012,
            hole_diameter: None,
            hole_clearance: 0.003,
        }
    }
}

impl Default for MotionSpec {
    fn default() -> Self {
        Self {
            approach_height: 0.02,
            line_speed: 0.25,
            line_acceleration: 2.0,
            line_jerk: None,
            sample_period: 0.004,
            gripper_dwell: 0.3,
            check_resolution: 0.001,
            seed: 7,
            carry_detours: true,
        }
    }
}

impl Default for Clearances {
    fn default() -> Self {
        Self {
            robot: 0.004,
            carried: 0.002,
            self_collision: 0.0,
        }
    }
}

impl Default for LimitOverrides {
    fn default() -> Self {
        Self {
            velocity_scale: 1.0,
            acceleration_scale: 1.0,
            jerk_scale: 1.0,
            lower: None,
            upper: None,
            max_velocity: None,
            max_acceleration: None,
            max_jerk: None,
        }
    }
}

impl Default for Cell {
    fn default() -> Self {
        let bar = |y: f64| Bar {
            position: [0.5, y, 0.0],
            ..Bar::default()
        };
        Self {
            robot: RobotSpec::default(),
            tool: ToolSpec::default(),
            table: Table::default(),
            bars: vec![bar(-0.2), bar(0.0), bar(0.2)],
            discs: Discs::default(),
            motion: MotionSpec::default(),
            clearances: Clearances::default(),
            limits: LimitOverrides::default(),
            obstacles: Vec::new(),
            speed_zones: Vec::new(),
            places: Vec::new(),
            parts: Vec::new(),
            task: None,
            krl: Default::default(),
        }
    }
}

//! The tool: a TCP offset from the flange and a simple parallel gripper.

use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

use crate::geometry::{Primitive, Shape};

/// A simple parallel gripper in the tool0 frame: a flat box on the flange and two box fingers
/// below it that close along tool0 x. All lengths \[m\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    /// Length of the body along tool0 z, from the flange \[m\].
    pub body_length: f64,
    /// Half size of the body along x (the closing direction) \[m\].
    pub body_half_x: f64,
    /// Half size of the body along y \[m\].
    pub body_half_y: f64,
    /// Length of each finger along z, from the body \[m\].
    pub finger_length: f64,
    /// Thickness of a finger along x \[m\].
    pub finger_thickness: f64,
    /// Width of a finger along y \[m\].
    pub finger_width: f64,
    /// The largest opening (distance between the inner faces of the fingers) \[m\].
    pub max_opening: f64,
}

impl Default for Gripper {
    /// The default gripper: a 20 mm body, fingers 105 mm long (tips 125 mm from the flange),
    /// opening up to 100 mm.
    fn default() -> Gripper {
        Gripper {
            body_length: 0.020,
            body_half_x: 0.060,
            body_half_y: 0.030,
            finger_length: 0.105,
            finger_thickness: 0.010,
            finger_width: 0.020,
            max_opening: 0.100,
        }
    }
}

/// Names of the parts [`Gripper::shapes`] returns, in order.
pub const GRIPPER_PARTS: [&str; 3] = ["gripper_body", "finger_pos_x", "finger_neg_x"];

impl Gripper {
    /// The body and the two fingers (in that order, see [`GRIPPER_PARTS`]) in the tool0 frame for
    /// an opening \[m\] (clamped to 0..=`max_opening`).
    pub fn shapes(&self, opening: f64) -> Vec<Shape> {
        let opening = if opening.is_finite() {
            opening.clamp(0.0, self.max_opening)
        } else {
            self.max_opening
        };
        let body = Shape {
            pose: Isometry3::translation(0.0, 0.0, self.body_length / 2.0),
            primitive: Primitive::Cuboid {
                half_extents: Vector3::new(
                    self.body_half_x,
                    self.body_half_y,
                    self.body_length / 2.0,
                ),
            },
        };
        let finger_z = self.body_length + self.finger_length / 2.0;
        let finger_x = opening / 2.0 + self.finger_thickness / 2.0;
        let finger = |x: f64| Shape {
            pose: Isometry3::translation(x, 0.0, finger_z),
            primitive: Primitive::Cuboid {
                half_extents: Vector3::new(
                    self.finger_thickness / 2.0,
                    self.finger_width / 2.0,
                    self.finger_length / 2.0,
                ),
            },
        };
        vec![body, finger(finger_x), finger(-finger_x)]
    }

    /// Distance from the flange to the finger tips along tool0 z \[m\].
    pub fn length(&self) -> f64 {
        self.body_length + self.finger_length
    }

    pub(crate) fn validate(&self) -> Result<(), crate::RobotError> {
        let fields = [
            ("tool.gripper.body_length", self.body_length),
            ("tool.gripper.body_half_x", self.body_half_x),
            ("tool.gripper.body_half_y", self.body_half_y),
            ("tool.gripper.finger_length", self.finger_length),
            ("tool.gripper.finger_thickness", self.finger_thickness),
            ("tool.gripper.finger_width", self.finger_width),
            ("tool.gripper.max_opening", self.max_opening),
        ];
        for (f, v) in fields {
            if !(1e-4..=2.0).contains(&v) {
                return Err(crate::RobotError::InvalidField {
                    field: f.to_string(),
                    value: v,
                    expected: "a length of 1e-4 … 2 m",
                });
            }
        }
        Ok(())
    }
}

/// A tool: its TCP in the tool0 frame and its gripper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tool {
    /// The TCP in the tool0 frame.
    pub tcp: Isometry3<f64>,
    /// The gripper.
    pub gripper: Gripper,
}

/// The default distance of the TCP from the flange along tool0 z \[m\].
pub const DEFAULT_TCP_Z: f64 = 0.11;

impl Default for Tool {
    /// The default tool: the TCP 0.11 m out of the flange (between the finger tips of the default
    /// gripper, 15 mm above them), not rotated.
    fn default() -> Tool {
        Tool {
            tcp: Isometry3::translation(0.0, 0.0, DEFAULT_TCP_Z),
            gripper: Gripper::default(),
        }
    }
}

impl Tool {
    /// No tool: the TCP is tool0 itself, with the default gripper geometry.
    pub fn flange() -> Tool {
        Tool {
            tcp: Isometry3::identity(),
            gripper: Gripper::default(),
        }
    }
}

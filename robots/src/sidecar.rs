//! The sidecar file (TOML) of a robot description: what URDF cannot hold.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::geometry::{Primitive, Shape};
use crate::tool::{Gripper, Tool};
use crate::RobotError;

/// The sidecar as written in TOML (see `robots/src/agilus/agilus.toml` for a commented example).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SidecarFile {
    /// A display name; the URDF robot name when absent.
    pub name: Option<String>,
    /// The base link of the chain.
    pub base_link: String,
    /// The tip link of the chain: the flange output frame tool0.
    pub tip_link: String,
    /// Limits beyond the URDF's.
    #[serde(default)]
    pub limits: LimitsSpec,
    /// Analytic IK parameters, if the robot is an OPW arm.
    pub opw: Option<kinematics::Opw>,
    /// The tool (TCP and gripper); the default tool when absent.
    pub tool: Option<ToolSpec>,
    /// The map between joint values and KUKA axis values (identity when absent).
    pub kuka_axes: Option<crate::KukaAxisMap>,
    /// Collision geometry per link.
    #[serde(default)]
    pub links: Vec<LinkSpec>,
}

/// Limits in the sidecar: every field optional.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Lower position limits \[rad\], overriding the URDF's.
    pub lower: Option<[f64; 6]>,
    /// Upper position limits \[rad\], overriding the URDF's.
    pub upper: Option<[f64; 6]>,
    /// Speeds [rad/s], overriding the URDF's.
    pub max_velocity: Option<[f64; 6]>,
    /// Accelerations [rad/s²]; else `acceleration_per_velocity` × speed.
    pub max_acceleration: Option<[f64; 6]>,
    /// Jerks [rad/s³]; else `jerk_per_acceleration` × acceleration.
    pub max_jerk: Option<[f64; 6]>,
    /// Default acceleration per speed [1/s] (2).
    pub acceleration_per_velocity: Option<f64>,
    /// Default jerk per acceleration [1/s] (10).
    pub jerk_per_acceleration: Option<f64>,
}

/// The tool in the sidecar: TCP in the tool0 frame and the gripper.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToolSpec {
    /// TCP position in tool0 \[m\].
    #[serde(default)]
    pub xyz: [f64; 3],
    /// TCP roll, pitch, yaw in tool0 (URDF convention) \[rad\].
    #[serde(default)]
    pub rpy: [f64; 3],
    /// The gripper; the default one when absent.
    pub gripper: Option<Gripper>,
}

/// The shapes of one link.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// The link name (a frame of the chain).
    pub link: String,
    /// Its shapes.
    pub shapes: Vec<ShapeSpec>,
}

/// One shape as written: `type` and the fields that type needs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct ShapeSpec {
    /// `capsule`, `cuboid`, `cylinder` or `sphere`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Position in the link frame \[m\].
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw in the link frame \[rad\].
    #[serde(default)]
    pub rpy: [f64; 3],
    pub a: Option<[f64; 3]>,
    pub b: Option<[f64; 3]>,
    pub radius: Option<f64>,
    pub half_extents: Option<[f64; 3]>,
    pub half_height: Option<f64>,
}

/// Largest offset of a shape in its link frame, or of the TCP in tool0 \[m\].
pub const MAX_OFFSET_M: f64 = 10.0;

/// Each of `v` finite with |v| ≤ `max`; the field is `name[i]` in errors.
fn in_range(name: &str, v: &[f64; 3], max: f64, expected: &'static str) -> Result<(), RobotError> {
    match v.iter().position(|x| !(..=max).contains(&x.abs())) {
        Some(i) => Err(RobotError::InvalidField {
            field: format!("{name}[{i}]"),
            value: v[i],
            expected,
        }),
        None => Ok(()),
    }
}

/// A pose from URDF-style xyz and roll-pitch-yaw.
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(xyz)),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

impl ShapeSpec {
    /// The shape, validated; `what` names it in errors (e.g. `links[2].shapes[0]`).
    pub fn to_shape(&self, what: &str) -> Result<Shape, RobotError> {
        let missing = |field: &str| RobotError::MissingField {
            field: format!("{what}.{field}"),
            why: "this shape type needs it",
        };
        in_range(
            &format!("{what}.xyz"),
            &self.xyz,
            MAX_OFFSET_M,
            "|x| ≤ 10 m",
        )?;
        in_range(
            &format!("{what}.rpy"),
            &self.rpy,
            100.0,
            "|angle| ≤ 100 rad",
        )?;
        let primitive = match self.kind.as_str() {
            "capsule" => Primitive::Capsule {
                a: Point3::from(self.a.ok_or_else(|| missing("a"))?),
                b: Point3::from(self.b.ok_or_else(|| missing("b"))?),
                radius: self.radius.ok_or_else(|| missing("radius"))?,
            },
            "cuboid" => Primitive::Cuboid {
                half_extents: Vector3::from(
                    self.half_extents.ok_or_else(|| missing("half_extents"))?,
                ),
            },
            "cylinder" => Primitive::Cylinder {
                half_height: self.half_height.ok_or_else(|| missing("half_height"))?,
                radius: self.radius.ok_or_else(|| missing("radius"))?,
            },
            "sphere" => Primitive::Sphere {
                radius: self.radius.ok_or_else(|| missing("radius"))?,
            },
            _ => {
                return Err(RobotError::InvalidText {
                    field: format!("{what}.type"),
                    found: self.kind.chars().take(40).collect(),
                    expected: "one of capsule, cuboid, cylinder, sphere (meshes are not supported: enclose them in these)",
                })
            }
        };
        let shape = Shape {
            pose: pose_from_xyz_rpy(self.xyz, self.rpy),
            primitive,
        };
        shape.validate(what)?;
        Ok(shape)
    }
}

impl ToolSpec {
    /// The tool, validated.
    pub fn to_tool(&self) -> Result<Tool, RobotError> {
        in_range("tool.xyz", &self.xyz, MAX_OFFSET_M, "|x| ≤ 10 m")?;
        in_range("tool.rpy", &self.rpy, 100.0, "|angle| ≤ 100 rad")?;
        let gripper = self.gripper.unwrap_or_default();
        gripper.validate()?;
        Ok(Tool {
            tcp: pose_from_xyz_rpy(self.xyz, self.rpy),
            gripper,
        })
    }
}

//! The layout file's types: one serde struct tree, every table with `deny_unknown_fields`
//! and defaults (the built-in values are in `defaults.rs`).

use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A Hanoi cell: robot, tool, table, three bars, discs, and the motion settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Cell {
    /// The robot: a built-in model or a URDF with its sidecar, and where it stands.
    pub robot: RobotSpec,
    /// The tool on the flange: TCP and gripper.
    pub tool: ToolSpec,
    /// The table the bars stand on.
    pub table: Table,
    /// Exactly three bars, numbered 1, 2, 3 in this order; the discs start on bar 1.
    #[schemars(length(min = 3, max = 3))]
    pub bars: Vec<Bar>,
    /// The discs (or cubes).
    pub discs: Discs,
    /// Approach, timing and sampling settings.
    pub motion: MotionSpec,
    /// Least distances kept during planning.
    pub clearances: Clearances,
    /// Overrides of the robot's joint limits.
    pub limits: LimitOverrides,
    /// Fixed obstacles in the cell besides the table and the bars (boxes); none by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<Fixture>,
    /// Reduced-speed zones: boxes where the TCP moves no faster than their `max_speed`; none
    /// by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub speed_zones: Vec<SpeedZoneSpec>,
    /// A stacking cell's places (pegs, flat fixtures or bins, slots), each with its pose; when
    /// given, `bars` and `discs` are not used and `parts` and `task` are needed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub places: Vec<super::PlaceSpec>,
    /// A stacking cell's parts (rings, cubes, boxes, cylinders).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<super::PartSpec>,
    /// A stacking cell's task: `initial` (each place's stack, bottom first), `goal` (`stacks`:
    /// exact stacks; `at`: parts at places in any order) and `rules` (`rest`: `any`,
    /// `smaller_on_larger`, `not_larger_on_smaller` or `{ table = [{ part, on }] }`; `before`:
    /// `[{ first, then }]`; `never`: `[{ part, place }]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<serde_json::Value>")]
    pub task: Option<task::stacking::TaskSection>,
    /// The KRL program: name, HOME, gripper I/O, modules, approximation, payload.
    #[serde(default)]
    pub krl: crate::export::krl::settings::KrlSettings,
}

/// A reduced-speed zone (an operator's hand-in window, a light-curtain-guarded area): an
/// axis-aligned box in the base frame in which the TCP moves at most `max_speed`. A direct
/// transfer that passes it slows down a few millimetres before it and speeds up after it;
/// any other stop-to-stop motion whose TCP enters it runs slower as a whole (see
/// `motion::zone`). It is not an obstacle, and the planner does not route around it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpeedZoneSpec {
    /// Its name (errors and the summary use it).
    pub name: String,
    /// Centre of the box [m].
    #[serde(deserialize_with = "super::exact::array")]
    pub center: [f64; 3],
    /// Size along x, y, z [m].
    #[serde(deserialize_with = "super::exact::array")]
    pub size: [f64; 3],
    /// Top speed of the TCP inside [m/s], 0.01 … 10 (ISO 10218-1's reduced speed is 0.25).
    pub max_speed: f64,
}

impl SpeedZoneSpec {
    /// The zone as the motion layer takes it.
    pub fn to_zone(&self) -> motion::zone::SpeedZone {
        motion::zone::SpeedZone::from_center_size(
            self.name.clone(),
            self.center,
            self.size,
            self.max_speed,
        )
    }
}

/// A fixed box-shaped obstacle (a fixture, a guard, a wall), axis-aligned in the base frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Fixture {
    /// Its name (collision reports and the scene use it).
    pub name: String,
    /// Centre of the box [m].
    #[serde(deserialize_with = "super::exact::array")]
    pub center: [f64; 3],
    /// Size along x, y, z [m].
    #[serde(deserialize_with = "super::exact::array")]
    pub size: [f64; 3],
}

/// A pose: a translation and roll-pitch-yaw angles (URDF convention: about fixed x, then y,
/// then z).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation [m].
    #[serde(deserialize_with = "super::exact::array")]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw [rad].
    #[serde(deserialize_with = "super::exact::array")]
    pub rpy: [f64; 3],
}

impl PoseSpec {
    /// The pose as an isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.xyz[0], self.xyz[1], self.xyz[2]),
            UnitQuaternion::from_euler_angles(self.rpy[0], self.rpy[1], self.rpy[2]),
        )
    }
}

/// Which robot, and where it stands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// A built-in robot model (`"agilus"`: KUKA KR 6 R900 sixx). Leave out when `urdf` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// A URDF file (base_link → tool0), relative to the cell file; needs `sidecar`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<PathBuf>,
    /// The sidecar TOML of the URDF (limits, collision geometry, OPW parameters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sidecar: Option<PathBuf>,
    /// Pose of the robot's base frame in the world (cell) frame; the bars, table and outputs are
    /// in the base frame, this only places the whole cell for viewers.
    #[serde(default)]
    pub base_pose: PoseSpec,
}

/// The tool: TCP and a parallel two-finger gripper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ToolSpec {
    /// The TCP in the tool0 frame (z out of the flange): the grasp point between the fingers.
    pub tcp: PoseSpec,
    /// Rotation of the gripper about the vertical at every grasp [rad]; 0 = fingers open along
    /// the base x axis.
    pub grasp_yaw: f64,
    /// Gripper sizes.
    pub gripper: GripperSpec,
}

/// A parallel gripper: a box body on the flange and two fingers hanging from it, opening along
/// tool0's x axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GripperSpec {
    /// Body size along tool0 x, y, z [m]; the body spans z = 0 … size z from the flange.
    #[serde(deserialize_with = "super::exact::array")]
    pub body: [f64; 3],
    /// Finger length below the body [m].
    pub finger_length: f64,
    /// Finger width, across the opening direction [m].
    pub finger_width: f64,
    /// Finger thickness, along the opening direction [m].
    pub finger_thickness: f64,
    /// Widest opening between the fingers [m].
    pub max_opening: f64,
    /// How much wider than the disc the fingers open before a pick and after a place [m].
    pub opening_margin: f64,
}

/// The table: a box whose top face is at `top`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Table {
    /// Centre of the table top in x, y [m].
    #[serde(deserialize_with = "super::exact::array")]
    pub center: [f64; 2],
    /// Height of the table top [m].
    pub top: f64,
    /// Size along x, y and thickness [m].
    #[serde(deserialize_with = "super::exact::array")]
    pub size: [f64; 3],
}

/// A bar: a vertical cylinder standing on its foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Bar {
    /// Centre of the bar's foot [m].
    #[serde(deserialize_with = "super::exact::array")]
    pub position: [f64; 3],
    /// Radius [m].
    pub radius: f64,
    /// Height [m].
    pub height: f64,
}

impl Bar {
    /// Height of the bar's top [m].
    pub fn top(&self) -> f64 {
        self.position[2] + self.height
    }
}

/// What the pieces are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum DiscShape {
    /// A ring threaded on the bar (the hole is wider than the bar); stacks start at the bar's foot.
    Ring,
    /// A box (size × size × thickness, a cube when both agree) stacked on top of the bar, which
    /// is then a pedestal.
    Cube,
}

/// The discs, numbered 1 … count from the smallest; all start on bar 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Discs {
    /// How many (1 … 13, the most the task layer can learn).
    pub count: usize,
    /// Rings or cubes.
    pub shape: DiscShape,
    /// Diameter (cube: edge) of disc 1, the smallest [m]; sizes go linearly to `largest`.
    pub smallest: f64,
    /// Diameter (cube: edge) of the largest disc [m].
    pub largest: f64,
    /// Explicit diameters from disc 1 up, instead of `smallest` … `largest` [m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameters: Option<Vec<f64>>,
    /// Thickness of every disc [m].
    pub thickness: f64,
    /// Diameter of the hole of a ring [m]; by default the widest bar's diameter plus twice
    /// `hole_clearance`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hole_diameter: Option<f64>,
    /// Radial gap between bar and hole when `hole_diameter` is not given [m].
    pub hole_clearance: f64,
}

/// Approach, timing and sampling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct MotionSpec {
    /// Gap between the highest bar top (or stack top) and the bottom of a carried disc at the
    /// end of a retreat and the start of an approach [m]; approach and retreat are vertical
    /// straight lines.
    pub approach_height: f64,
    /// Peak TCP speed along an approach or retreat line [m/s].
    pub line_speed: f64,
    /// TCP acceleration along an approach or retreat line [m/s²].
    pub line_acceleration: f64,
    /// TCP jerk along an approach or retreat line in `--timing stops` [m/s³]; by default ten
    /// times `line_acceleration` (per second), the ratio of the robot's own jerk and
    /// acceleration limits. (The default blended timing times the lines at the joint limits.)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line_jerk: Option<f64>,
    /// Period of the output samples [s] (4 ms = the KR C4's RSI cycle).
    pub sample_period: f64,
    /// Time the robot stands still while the gripper closes or opens [s].
    pub gripper_dwell: f64,
    /// Resolution of the collision check of the final trajectory: largest motion of any point
    /// of the robot between two checks [m].
    pub check_resolution: f64,
    /// Seed of every random choice (learning, sampling planner).
    pub seed: u64,
    /// Whether a transfer carrying a disc may leave the direct joint motion for a planned detour
    /// (RRT-Connect); `false`: a carried disc moves only directly, and a transfer whose direct
    /// motion collides is impossible (empty transfers may always detour).
    pub carry_detours: bool,
}

/// Least distances kept while planning [m] (the final check counts any contact).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Clearances {
    /// Robot links and gripper against the table, the bars and the resting discs [m].
    pub robot: f64,
    /// The carried disc against the table, the bars and the other discs [m].
    pub carried: f64,
    /// Robot links against each other [m].
    pub self_collision: f64,
}

/// Overrides of the robot's joint limits: explicit values replace the robot's, then the scales
/// apply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct LimitOverrides {
    /// Fraction of the maximum joint speed used (0 < s ≤ 1).
    pub velocity_scale: f64,
    /// Fraction of the maximum joint acceleration used (0 < s ≤ 1).
    pub acceleration_scale: f64,
    /// Fraction of the maximum joint jerk used (0 < s ≤ 1).
    pub jerk_scale: f64,
    /// Lower position limits A1 … A6 [rad].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "super::exact::option_array")]
    pub lower: Option<[f64; 6]>,
    /// Upper position limits A1 … A6 [rad].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "super::exact::option_array")]
    pub upper: Option<[f64; 6]>,
    /// Maximum joint speeds [rad/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "super::exact::option_array")]
    pub max_velocity: Option<[f64; 6]>,
    /// Maximum joint accelerations [rad/s²].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "super::exact::option_array")]
    pub max_acceleration: Option<[f64; 6]>,
    /// Maximum joint jerks [rad/s³].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "super::exact::option_array")]
    pub max_jerk: Option<[f64; 6]>,
}

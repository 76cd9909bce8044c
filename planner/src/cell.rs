//! The cell: the layout file (TOML, JSON accepted), its built-in default, and its validation.
//!
//! One serde struct tree, every table with `deny_unknown_fields` and defaults, so that a layout
//! file only needs to say what differs from [`Cell::default`]. Everything is in SI units (m, rad,
//! s) and, unless said otherwise, in the robot's base frame (`base_link`): x forward, z up.
//!
//! ```
//! let cell = planner::cell::Cell::default();
//! cell.validate().unwrap();
//! assert_eq!(cell.bars.len(), 3);
//! assert_eq!(cell.disc_diameters().len(), 3);
//! ```
//!
//! `cells/default.toml` is a fully commented copy of the default and `cells/cell.schema.json` the
//! JSON Schema of the file (both tested against this module).

// The doc comments here are also the JSON Schema's descriptions (schemars), read by people
// editing a layout file: they keep units plain, `[m]`, which rustdoc would take for links.
#![allow(rustdoc::broken_intra_doc_links)]

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How many bars a Hanoi cell has.
pub const BAR_COUNT: usize = 3;
/// The most discs a cell may hold.
pub const MAX_DISCS: usize = 12;
/// The built-in robot models, by the name `robot.model` takes.
pub const BUILT_IN_ROBOTS: &[&str] = &["agilus"];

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
    pub center: [f64; 3],
    /// Size along x, y, z [m].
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
    pub center: [f64; 3],
    /// Size along x, y, z [m].
    pub size: [f64; 3],
}

/// A pose: a translation and roll-pitch-yaw angles (URDF convention: about fixed x, then y,
/// then z).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation [m].
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw [rad].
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

/// A parallel gripper: a box body on the flange and two fingers hanging from it, opening along
/// tool0's x axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GripperSpec {
    /// Body size along tool0 x, y, z [m]; the body spans z = 0 … size z from the flange.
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

/// The table: a box whose top face is at `top`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Table {
    /// Centre of the table top in x, y [m].
    pub center: [f64; 2],
    /// Height of the table top [m].
    pub top: f64,
    /// Size along x, y and thickness [m].
    pub size: [f64; 3],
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

/// A bar: a vertical cylinder standing on its foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Bar {
    /// Centre of the bar's foot [m].
    pub position: [f64; 3],
    /// Radius [m].
    pub radius: f64,
    /// Height [m].
    pub height: f64,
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
    /// How many (1 … 12).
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

impl Default for Clearances {
    fn default() -> Self {
        Self {
            robot: 0.004,
            carried: 0.002,
            self_collision: 0.0,
        }
    }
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
    pub lower: Option<[f64; 6]>,
    /// Upper position limits A1 … A6 [rad].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<[f64; 6]>,
    /// Maximum joint speeds [rad/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_velocity: Option<[f64; 6]>,
    /// Maximum joint accelerations [rad/s²].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_acceleration: Option<[f64; 6]>,
    /// Maximum joint jerks [rad/s³].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_jerk: Option<[f64; 6]>,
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
            krl: Default::default(),
        }
    }
}

/// Why a cell file could not be read or is impossible.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CellError {
    /// A KRL setting, or a name that would reach the KRL program, is not allowed.
    #[error(transparent)]
    Krl(#[from] crate::export::krl::settings::KrlSettingsError),
    /// The file could not be read.
    #[error("cannot read cell file {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a valid layout (syntax, unknown field, wrong type).
    #[error("cannot parse cell file {}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (line, column, field).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A number is not finite.
    #[error("{field} = {value}: expected a finite number")]
    NotFinite {
        /// The field, as a path in the file (`bars[0].radius` is bar 1's radius).
        field: String,
        /// The value given.
        value: f64,
    },
    /// A number is out of its allowed range.
    #[error("{field} = {value}: expected {expected}")]
    OutOfRange {
        /// The field, as a path in the file.
        field: String,
        /// The value given.
        value: f64,
        /// The allowed range.
        expected: String,
    },
    /// A speed zone's name is empty or taken by an earlier zone.
    #[error(
        "speed_zones[{index}].name = {name:?}: expected a name no other speed zone has, not empty"
    )]
    ZoneName {
        /// The zone (0-based, as in the file's list).
        index: usize,
        /// The name given.
        name: String,
    },
    /// A list has the wrong length.
    #[error("{field}: {count} given, expected {expected}")]
    Count {
        /// The field.
        field: String,
        /// How many were given.
        count: usize,
        /// How many are expected.
        expected: String,
    },
    /// Two bars overlap.
    #[error(
        "bars {a} and {b} overlap: their axes are {distance:.4} m apart, less than the sum of their radii ({min:.4} m)"
    )]
    BarsOverlap {
        /// First bar (1-based).
        a: usize,
        /// Second bar (1-based).
        b: usize,
        /// Distance between the axes [m].
        distance: f64,
        /// Sum of the radii [m].
        min: f64,
    },
    /// The largest disc does not fit between two bars.
    #[error(
        "disc {disc} (diameter {diameter:.4} m) does not fit: bars {a} and {b} are {distance:.4} m apart, so it would touch a disc of its size on the other bar; discs must be narrower than {distance:.4} m"
    )]
    DiscTooWide {
        /// The disc (1 = smallest).
        disc: usize,
        /// Its diameter [m].
        diameter: f64,
        /// First bar.
        a: usize,
        /// Second bar.
        b: usize,
        /// Distance between their axes [m].
        distance: f64,
    },
    /// A ring's hole is not wider than a bar.
    #[error(
        "disc hole diameter {hole:.4} m is not wider than bar {bar} (diameter {bar_diameter:.4} m): the rings would not go on the bar"
    )]
    HoleTooSmall {
        /// The hole diameter [m].
        hole: f64,
        /// The bar (1-based).
        bar: usize,
        /// Its diameter [m].
        bar_diameter: f64,
    },
    /// A ring's hole is as wide as the ring.
    #[error(
        "disc {disc}: hole diameter {hole:.4} m is not smaller than its diameter {diameter:.4} m"
    )]
    HoleTooLarge {
        /// The disc.
        disc: usize,
        /// The hole diameter [m].
        hole: f64,
        /// The disc's diameter [m].
        diameter: f64,
    },
    /// Disc sizes do not grow from disc 1 up.
    #[error(
        "discs.diameters: disc {disc} ({diameter:.4} m) must be wider than disc {smaller} ({smaller_diameter:.4} m)"
    )]
    NotIncreasing {
        /// The disc that is too small.
        disc: usize,
        /// Its diameter [m].
        diameter: f64,
        /// The disc below it in the numbering.
        smaller: usize,
        /// That disc's diameter [m].
        smaller_diameter: f64,
    },
    /// A full stack of rings is taller than a bar.
    #[error(
        "a stack of {count} rings ({stack:.4} m) is taller than bar {bar} ({height:.4} m): the top ring would not be on the bar"
    )]
    StackTooTall {
        /// How many discs.
        count: usize,
        /// Their total thickness [m].
        stack: f64,
        /// The bar.
        bar: usize,
        /// Its height [m].
        height: f64,
    },
    /// The gripper does not open wide enough for a disc.
    #[error(
        "tool.gripper.max_opening = {max_opening:.4} m: disc {disc} needs {needed:.4} m (diameter plus opening_margin)"
    )]
    GripperTooSmall {
        /// The widest opening [m].
        max_opening: f64,
        /// The disc.
        disc: usize,
        /// The opening it needs [m].
        needed: f64,
    },
    /// A bar stands off the table.
    #[error("bar {bar} at ({x:.3}, {y:.3}) m stands off the table (x {x0:.3} … {x1:.3}, y {y0:.3} … {y1:.3})")]
    BarOffTable {
        /// The bar.
        bar: usize,
        /// Its x [m].
        x: f64,
        /// Its y [m].
        y: f64,
        /// Table x from [m].
        x0: f64,
        /// Table x to [m].
        x1: f64,
        /// Table y from [m].
        y0: f64,
        /// Table y to [m].
        y1: f64,
    },
    /// Both a built-in model and a URDF were given.
    #[error("robot: give either robot.model ({model:?}) or robot.urdf ({}), not both", urdf.display())]
    RobotConflict {
        /// The model given.
        model: String,
        /// The URDF given.
        urdf: PathBuf,
    },
    /// An unknown built-in robot name.
    #[error("robot.model = {name:?}: expected one of {BUILT_IN_ROBOTS:?} (or give robot.urdf)")]
    UnknownModel {
        /// The name given.
        name: String,
    },
    /// A URDF without its sidecar, or a sidecar without a URDF.
    #[error("robot.urdf and robot.sidecar go together: give both or neither")]
    SidecarMismatch,
}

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
            expected: format!("a value in {bracket}{lo}, {hi}]"),
        })
    }
}

fn positive(field: &str, value: f64, hi: f64) -> Result<(), CellError> {
    range(field, value, 0.0, hi, true)
}

fn all_finite(field: &str, values: &[f64]) -> Result<(), CellError> {
    for (i, v) in values.iter().enumerate() {
        finite(&format!("{field}[{i}]"), *v)?;
    }
    Ok(())
}

impl Cell {
    /// Parses a layout from TOML text (unknown fields are errors) without validating it.
    pub fn from_toml_str(text: &str) -> Result<Cell, CellError> {
        toml::from_str(text).map_err(|e| CellError::Parse {
            path: PathBuf::from("<toml>"),
            source: Box::new(e),
        })
    }

    /// Parses a layout from JSON text without validating it.
    pub fn from_json_str(text: &str) -> Result<Cell, CellError> {
        serde_json::from_str(text).map_err(|e| CellError::Parse {
            path: PathBuf::from("<json>"),
            source: Box::new(e),
        })
    }

    /// Reads a layout file (`.json` as JSON, anything else as TOML), makes its robot paths
    /// relative to the file's folder, and validates it.
    pub fn load(path: &Path) -> Result<Cell, CellError> {
        let text = std::fs::read_to_string(path).map_err(|source| CellError::Read {
            path: path.to_owned(),
            source,
        })?;
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let parsed = if is_json {
            serde_json::from_str(&text).map_err(|e| Box::new(e) as Box<_>)
        } else {
            toml::from_str(&text).map_err(|e| Box::new(e) as Box<_>)
        };
        let mut cell: Cell = parsed.map_err(|source| CellError::Parse {
            path: path.to_owned(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        for p in [&mut cell.robot.urdf, &mut cell.robot.sidecar]
            .into_iter()
            .flatten()
        {
            if p.is_relative() {
                *p = dir.join(&*p);
            }
        }
        cell.validate()?;
        Ok(cell)
    }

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

    /// Checks every field and the geometry (bars apart, discs fit, hole wider than the bars,
    /// stack shorter than the bars, gripper wide enough). Errors name the field, the value and
    /// what is allowed.
    pub fn validate(&self) -> Result<(), CellError> {
        self.validate_robot()?;
        self.validate_tool()?;
        self.validate_table_and_bars()?;
        self.validate_discs()?;
        self.validate_motion()?;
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
        all_finite("robot.base_pose.xyz", &r.base_pose.xyz)?;
        all_finite("robot.base_pose.rpy", &r.base_pose.rpy)
    }

    fn validate_tool(&self) -> Result<(), CellError> {
        let t = &self.tool;
        all_finite("tool.tcp.xyz", &t.tcp.xyz)?;
        all_finite("tool.tcp.rpy", &t.tcp.rpy)?;
        for (i, v) in t.tcp.xyz.iter().enumerate() {
            range(&format!("tool.tcp.xyz[{i}]"), *v, -1.0, 1.0, false)?;
        }
        range("tool.grasp_yaw", t.grasp_yaw, -PI, PI, false)?;
        let g = &t.gripper;
        for (i, v) in g.body.iter().enumerate() {
            positive(&format!("tool.gripper.body[{i}]"), *v, 1.0)?;
        }
        positive("tool.gripper.finger_length", g.finger_length, 1.0)?;
        positive("tool.gripper.finger_width", g.finger_width, 0.5)?;
        positive("tool.gripper.finger_thickness", g.finger_thickness, 0.5)?;
        positive("tool.gripper.max_opening", g.max_opening, 1.0)?;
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
        all_finite("table.center", &t.center)?;
        range("table.top", t.top, -2.0, 2.0, false)?;
        for (i, v) in t.size.iter().enumerate() {
            positive(&format!("table.size[{i}]"), *v, 10.0)?;
        }
        if self.bars.len() != BAR_COUNT {
            return Err(CellError::Count {
                field: "bars".into(),
                count: self.bars.len(),
                expected: format!("exactly {BAR_COUNT}"),
            });
        }
        for (i, b) in self.bars.iter().enumerate() {
            all_finite(&format!("bars[{i}].position"), &b.position)?;
            positive(&format!("bars[{i}].radius"), b.radius, 0.2)?;
            positive(&format!("bars[{i}].height"), b.height, 1.0)?;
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
        let d = &self.discs;
        if d.count == 0 || d.count > MAX_DISCS {
            return Err(CellError::OutOfRange {
                field: "discs.count".into(),
                value: d.count as f64,
                expected: format!("an integer in [1, {MAX_DISCS}]"),
            });
        }
        positive("discs.thickness", d.thickness, 0.5)?;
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
                    positive(&format!("discs.diameters[{i}]"), *v, 1.0)?;
                }
            }
            None => {
                positive("discs.smallest", d.smallest, 1.0)?;
                positive("discs.largest", d.largest, 1.0)?;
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
                positive("discs.hole_diameter", h, 1.0)?;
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
        positive("motion.approach_height", m.approach_height, 0.5)?;
        positive("motion.line_speed", m.line_speed, 2.0)?;
        positive("motion.line_acceleration", m.line_acceleration, 20.0)?;
        if let Some(j) = m.line_jerk {
            positive("motion.line_jerk", j, 2000.0)?;
        }
        positive("motion.sample_period", m.sample_period, 0.1)?;
        range("motion.gripper_dwell", m.gripper_dwell, 0.0, 10.0, false)?;
        range(
            "motion.check_resolution",
            m.check_resolution,
            1e-4,
            0.05,
            false,
        )?;
        for (i, f) in self.obstacles.iter().enumerate() {
            all_finite(&format!("obstacles[{i}].center"), &f.center)?;
            for (k, &v) in f.size.iter().enumerate() {
                positive(&format!("obstacles[{i}].size[{k}]"), v, 10.0)?;
            }
        }
        for (i, z) in self.speed_zones.iter().enumerate() {
            all_finite(&format!("speed_zones[{i}].center"), &z.center)?;
            for (k, &v) in z.size.iter().enumerate() {
                positive(&format!("speed_zones[{i}].size[{k}]"), v, 10.0)?;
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
        positive("limits.velocity_scale", l.velocity_scale, 1.0)?;
        positive("limits.acceleration_scale", l.acceleration_scale, 1.0)?;
        positive("limits.jerk_scale", l.jerk_scale, 1.0)?;
        for (name, v) in [("lower", l.lower), ("upper", l.upper)] {
            if let Some(v) = v {
                all_finite(&format!("limits.{name}"), &v)?;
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
        for (name, v) in [
            ("max_velocity", l.max_velocity),
            ("max_acceleration", l.max_acceleration),
            ("max_jerk", l.max_jerk),
        ] {
            if let Some(v) = v {
                for (i, x) in v.iter().enumerate() {
                    positive(&format!("limits.{name}[{i}]"), *x, 1e6)?;
                }
            }
        }
        Ok(())
    }

    /// The JSON Schema of the layout file (what `cells/cell.schema.json` holds).
    pub fn json_schema() -> String {
        let schema = schemars::schema_for!(Cell);
        let mut text = serde_json::to_string_pretty(&schema).unwrap_or_default();
        text.push('\n');
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(cell: &Cell) -> String {
        cell.validate().unwrap_err().to_string()
    }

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
            e.contains("bars[2].radius = -0.01") && e.contains("(0, 0.2]"),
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
    fn unknown_fields_and_robot_conflicts_are_rejected() {
        let e = Cell::from_toml_str("[bars]\nfoo = 1\n").unwrap_err();
        assert!(format!("{e:#}").contains("parse"));
        let e = Cell::from_toml_str("[discs]\ncuont = 3\n").unwrap_err();
        let chain = format!("{}", std::error::Error::source(&e).unwrap());
        assert!(chain.contains("cuont"), "{chain}");
        let cell = Cell::from_toml_str("[robot]\nmodel = \"ur5\"\n").unwrap();
        assert!(err(&cell).contains("ur5"));
        let cell = Cell::from_toml_str(
            "[robot]\nmodel = \"agilus\"\nurdf = \"a.urdf\"\nsidecar = \"a.toml\"\n",
        )
        .unwrap();
        assert!(err(&cell).contains("not both"));
    }

    #[test]
    fn json_round_trip_keeps_the_cell() {
        let cell = Cell::default().resolved();
        let text = serde_json::to_string(&cell).unwrap();
        assert_eq!(Cell::from_json_str(&text).unwrap(), cell);
    }

    fn repo_file(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(name)
    }

    #[test]
    fn cells_default_toml_equals_the_built_in_default() {
        let path = repo_file("cells/default.toml");
        let cell = Cell::load(&path).unwrap();
        assert_eq!(cell, Cell::default());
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

    #[test]
    fn committed_schema_is_the_generated_one() {
        let path = repo_file("cells/cell.schema.json");
        let generated = Cell::json_schema();
        if std::env::var_os("TAMP_UPDATE_SCHEMA").is_some() {
            std::fs::write(&path, &generated).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            committed, generated,
            "cells/cell.schema.json is stale: rerun with TAMP_UPDATE_SCHEMA=1"
        );
        let schema: serde_json::Value = serde_json::from_str(&committed).unwrap();
        assert_eq!(schema["additionalProperties"], serde_json::json!(false));
        for key in [
            "robot",
            "tool",
            "table",
            "bars",
            "discs",
            "motion",
            "clearances",
            "limits",
        ] {
            assert!(schema["properties"].get(key).is_some(), "{key} missing");
        }
    }

    #[test]
    fn json_layout_is_accepted_by_load() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cell.json");
        let mut cell = Cell::default();
        cell.discs.count = 4;
        std::fs::write(&path, serde_json::to_string_pretty(&cell).unwrap()).unwrap();
        assert_eq!(Cell::load(&path).unwrap(), cell);
    }
}

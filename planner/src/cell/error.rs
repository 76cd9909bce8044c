//! Why a cell cannot be read or is impossible.

use std::path::PathBuf;

use super::BUILT_IN_ROBOTS;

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
    #[error("{field} = {}: expected a finite number", kinematics::Readable(*value))]
    NotFinite {
        /// The field, as a path in the file (`bars[0].radius` is bar 1's radius).
        field: String,
        /// The value given.
        value: f64,
    },
    /// A number is out of its allowed range.
    #[error("{field} = {}: expected {expected}", kinematics::Readable(*value))]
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
    #[error("robot: give either robot.model ({:?}) or robot.urdf ({}), not both", crate::failure::cut(model, 80), urdf.display())]
    RobotConflict {
        /// The model given.
        model: String,
        /// The URDF given.
        urdf: PathBuf,
    },
    /// An unknown built-in robot name.
    #[error(
        "robot.model = {:?}: expected one of {BUILT_IN_ROBOTS:?} (or give robot.urdf)",
        crate::failure::cut(name, 80)
    )]
    UnknownModel {
        /// The name given.
        name: String,
    },
    /// A stacking cell's place, part or task is impossible.
    #[error("{subject}: {message}")]
    Stacking {
        /// What it is about: `place bin_a`, `part cap at place slot_1`, `places a and b`.
        subject: String,
        /// What is wrong and what is expected.
        message: String,
    },
    /// The task layer refuses the stacking task (names, stacks, rules, an unreachable goal).
    #[error("[task]")]
    Task(#[source] task::stacking::StackingError),
    /// A URDF without its sidecar, or a sidecar without a URDF.
    #[error("robot.urdf and robot.sidecar go together: give both or neither")]
    SidecarMismatch,
}

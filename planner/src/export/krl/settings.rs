//! The cell's KRL settings (`[krl]` in a layout file) and the checks of every name that reaches
//! a KRL program.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::cell::Cell;

/// Longest KRL name (program, module, data list) \[characters\].
pub const MAX_NAME: usize = 24;

/// Longest user-given name written into a KRL comment \[characters\].
pub const MAX_COMMENT_NAME: usize = 40;

/// What the KRL program does on the controller: its name, where it starts, the gripper's I/O,
/// how it is split into modules, how far it may approximate, and the payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct KrlSettings {
    /// Name of the main program (`NAME.src`, `NAME.dat`): a letter, then letters, digits or
    /// `_`, at most 24 characters (`tamp plan --krl-name` overrides it).
    pub name: String,
    /// HOME position A1 … A6 [rad], reached by the program's first PTP (from wherever the
    /// robot stands, `$AXIS_ACT`); none: the plan's first configuration.
    pub home: Option<[f64; 6]>,
    /// The digital output that closes the gripper (TRUE closes, FALSE opens), 1 … 4096.
    pub gripper_output: u32,
    /// A digital input that is TRUE once the gripper is closed, 1 … 4096; none: the program
    /// waits the cell's `motion.gripper_dwell` instead.
    pub closed_input: Option<u32>,
    /// A digital input that is TRUE once the gripper is open, 1 … 4096; none: the dwell.
    pub open_input: Option<u32>,
    /// How long the program waits for a feedback input before it halts [s], 0.1 … 60.
    pub input_timeout: f64,
    /// The `$TIMER` used for that timeout, 1 … 64.
    pub timer: u32,
    /// Most motion instructions per module; longer programs are split into modules called
    /// from the main program, 10 … 100000 (1,400 as RoboDK's KUKA post-processor).
    pub max_motion_lines: usize,
    /// `$APO.CPTP` [%] of a PTP corner the plan passes without stopping, 1 … 100: the
    /// exporter checks each such corner and writes less (or an exact stop) where it fails.
    pub cptp: f64,
    /// `$APO.CDIS` [m] at the top of a line that the plan passes without stopping,
    /// 0.0005 … 0.1, checked the same way.
    pub cdis: f64,
    /// The payload on the flange (`$LOAD`); none: the gripper's mass plus the heaviest disc.
    pub payload: Option<Payload>,
    /// Mass of the gripper [kg] for the default payload, 0 … 6 (an assumption: the cell
    /// does not know it; weigh yours).
    pub gripper_mass: f64,
    /// Density of the discs [kg/m³] for the default payload, 100 … 20000 (2700:
    /// aluminium).
    pub disc_density: f64,
}

impl Default for KrlSettings {
    fn default() -> Self {
        Self {
            name: "HANOI".into(),
            home: None,
            gripper_output: 1,
            closed_input: None,
            open_input: None,
            input_timeout: 2.0,
            timer: 1,
            max_motion_lines: 1400,
            cptp: 50.0,
            cdis: 0.005,
            payload: None,
            gripper_mass: 0.8,
            disc_density: 2700.0,
        }
    }
}

/// A payload as `$LOAD` takes it, in the flange frame (tool0: z out of the flange).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// Mass [kg], 0 … 6 (the KR 6's maximum).
    pub mass: f64,
    /// Centre of mass in tool0 [m].
    pub center_of_mass: [f64; 3],
    /// Principal moments of inertia about the centre of mass, along tool0's axes [kg m²].
    pub inertia: [f64; 3],
}

/// A KRL setting or a name that would reach a KRL program is not allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KrlSettingsError {
    /// A name that is not a KRL name.
    #[error(
        "{field} = {:?}: expected a KRL name (a letter, then letters, digits or _, at most {MAX_NAME} characters, not a KRL keyword)",
        crate::failure::cut(value, 80)
    )]
    Name {
        /// The field.
        field: String,
        /// The value given.
        value: String,
    },
    /// A name written into a KRL comment that a comment cannot hold.
    #[error(
        "{field} = {:?}: expected one line of printable ASCII, at most {MAX_COMMENT_NAME} characters (it is written into a KRL comment)",
        crate::failure::cut(value, 80)
    )]
    Comment {
        /// The field.
        field: String,
        /// The value given.
        value: String,
    },
    /// A number out of its range.
    #[error("{field} = {value}: expected {expected}")]
    OutOfRange {
        /// The field.
        field: String,
        /// The value.
        value: f64,
        /// The range.
        expected: String,
    },
}

/// KRL words that cannot name a program.
const KEYWORDS: &[&str] = &[
    "DEF",
    "DEFDAT",
    "DEFFCT",
    "END",
    "ENDDAT",
    "ENDFCT",
    "PTP",
    "LIN",
    "CIRC",
    "SPTP",
    "SLIN",
    "SCIRC",
    "IF",
    "THEN",
    "ELSE",
    "ENDIF",
    "FOR",
    "TO",
    "ENDFOR",
    "LOOP",
    "ENDLOOP",
    "WHILE",
    "ENDWHILE",
    "REPEAT",
    "UNTIL",
    "WAIT",
    "SEC",
    "HALT",
    "DECL",
    "GLOBAL",
    "PUBLIC",
    "SWITCH",
    "CASE",
    "DEFAULT",
    "ENDSWITCH",
    "EXIT",
    "GOTO",
    "RETURN",
    "INTERRUPT",
    "TRIGGER",
    "BRAKE",
    "RESUME",
    "CONTINUE",
    "STRUC",
    "ENUM",
    "SIGNAL",
    "CONST",
    "MAIN",
    "AND",
    "OR",
    "NOT",
    "EXOR",
    "B_AND",
    "B_OR",
    "B_NOT",
    "B_EXOR",
    "TRUE",
    "FALSE",
    "INT",
    "REAL",
    "BOOL",
    "CHAR",
    "FRAME",
    "POS",
    "E6POS",
    "AXIS",
    "E6AXIS",
    "BAS",
    "C_PTP",
    "C_DIS",
    "C_VEL",
    "C_ORI",
];

/// Whether `s` is a KRL name of at most `max` characters.
pub fn is_krl_name(s: &str, max: usize) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && s.len() <= max
        && !KEYWORDS.contains(&s.to_ascii_uppercase().as_str())
}

/// Whether `s` may be written into a KRL comment: one line of printable ASCII, not empty, at
/// most [`MAX_COMMENT_NAME`] characters.
pub fn is_comment_safe(s: &str) -> bool {
    !s.is_empty() && s.len() <= MAX_COMMENT_NAME && s.bytes().all(|b| (0x20..0x7f).contains(&b))
}

fn range(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), KrlSettingsError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(KrlSettingsError::OutOfRange {
            field: field.into(),
            value,
            expected: format!("{lo} … {hi}"),
        })
    }
}

impl KrlSettings {
    /// Checks the settings and every name of `cell` that reaches the program (speed zones,
    /// obstacles): errors name the field and the value.
    ///
    /// # Errors
    /// [`KrlSettingsError`].
    pub fn validate(&self, cell: &Cell) -> Result<(), KrlSettingsError> {
        if !is_krl_name(&self.name, MAX_NAME) {
            return Err(KrlSettingsError::Name {
                field: "krl.name".into(),
                value: self.name.clone(),
            });
        }
        let names = cell
            .speed_zones
            .iter()
            .enumerate()
            .map(|(i, z)| (format!("speed_zones[{i}].name"), &z.name))
            .chain(
                cell.obstacles
                    .iter()
                    .enumerate()
                    .map(|(i, o)| (format!("obstacles[{i}].name"), &o.name)),
            );
        for (field, value) in names {
            if !is_comment_safe(value) {
                return Err(KrlSettingsError::Comment {
                    field,
                    value: value.clone(),
                });
            }
        }
        if let Some(home) = &self.home {
            for (i, v) in home.iter().enumerate() {
                range(
                    &format!("krl.home[{i}]"),
                    *v,
                    -2.0 * std::f64::consts::TAU,
                    2.0 * std::f64::consts::TAU,
                )?;
            }
        }
        let io = |field: &str, v: u32| range(field, f64::from(v), 1.0, 4096.0);
        io("krl.gripper_output", self.gripper_output)?;
        if let Some(i) = self.closed_input {
            io("krl.closed_input", i)?;
        }
        if let Some(i) = self.open_input {
            io("krl.open_input", i)?;
        }
        range("krl.input_timeout", self.input_timeout, 0.1, 60.0)?;
        range("krl.timer", f64::from(self.timer), 1.0, 64.0)?;
        range(
            "krl.max_motion_lines",
            self.max_motion_lines as f64,
            10.0,
            100_000.0,
        )?;
        range("krl.cptp", self.cptp, 1.0, 100.0)?;
        range("krl.cdis", self.cdis, 0.0005, 0.1)?;
        range("krl.gripper_mass", self.gripper_mass, 0.0, 6.0)?;
        range("krl.disc_density", self.disc_density, 100.0, 20_000.0)?;
        if let Some(p) = &self.payload {
            range("krl.payload.mass", p.mass, 0.0, 6.0)?;
            for (i, v) in p.center_of_mass.iter().enumerate() {
                range(&format!("krl.payload.center_of_mass[{i}]"), *v, -1.0, 1.0)?;
            }
            for (i, v) in p.inertia.iter().enumerate() {
                range(&format!("krl.payload.inertia[{i}]"), *v, 0.0, 1.0)?;
            }
        }
        Ok(())
    }

    /// The payload: the cell's, or the gripper (a point mass halfway to the TCP, an
    /// assumption) plus the heaviest disc at the TCP (a solid ring or cube of
    /// `disc_density`).
    pub fn payload(&self, cell: &Cell, tcp_z: f64) -> Payload {
        if let Some(p) = self.payload {
            return p;
        }
        let d = cell.disc_diameters().iter().copied().fold(0.0, f64::max);
        let t = cell.discs.thickness;
        let (disc, jz, jx) = match cell.discs.shape {
            crate::cell::DiscShape::Ring => {
                let (r, h) = (d / 2.0, cell.hole_diameter() / 2.0);
                let m = self.disc_density * std::f64::consts::PI * (r * r - h * h) * t;
                let jz = 0.5 * m * (r * r + h * h);
                (m, jz, 0.25 * m * (r * r + h * h) + m * t * t / 12.0)
            }
            crate::cell::DiscShape::Cube => {
                let m = self.disc_density * d * d * t;
                (m, m * d * d / 6.0, m * (d * d + t * t) / 12.0)
            }
        };
        let g = self.gripper_mass;
        let mass = g + disc;
        let z = if mass > 0.0 {
            (g * 0.5 * tcp_z + disc * tcp_z) / mass
        } else {
            0.0
        };
        // the two point masses' parallel-axis terms about the common centre
        let spread = g * (0.5 * tcp_z - z).powi(2) + disc * (tcp_z - z).powi(2);
        Payload {
            mass,
            center_of_mass: [0.0, 0.0, z],
            inertia: [jx + spread, jx + spread, jz],
        }
    }
}

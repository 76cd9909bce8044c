//! The errors of the robots crate.

use thiserror::Error;

/// What can go wrong when loading or using a robot description.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The kinematics refused the URDF or the input.
    #[error(transparent)]
    Kinematics(#[from] kinematics::KinematicsError),
    /// A file could not be read.
    #[error("cannot read `{path}`: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The sidecar TOML does not parse or has unknown fields.
    #[error("sidecar `{path}`: {message}")]
    Sidecar {
        /// The file (or `<built-in>`).
        path: String,
        /// What the parser said.
        message: String,
    },
    /// The chain does not have six moving joints.
    #[error(
        "the chain from `{base}` to `{tip}` has {dof} moving joints; a six-axis arm is needed"
    )]
    NotSixAxes {
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
        /// The number of moving joints found.
        dof: usize,
    },
    /// A limit is invalid.
    #[error("joint A{} (`{name}`): {field} = {} is invalid: expected {expected}", joint + 1, kinematics::Readable(*value))]
    InvalidLimit {
        /// Joint index (0 = A1).
        joint: usize,
        /// The joint's URDF name.
        name: String,
        /// Which limit.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// A value of the sidecar is out of range.
    #[error("sidecar field `{field}` = {} is invalid: expected {expected}", kinematics::Readable(*value))]
    InvalidField {
        /// The field, with its path (e.g. `links[2].shapes[0].radius`).
        field: String,
        /// The value given.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// A field of the sidecar that must be given for this case is missing.
    #[error("sidecar field `{field}` is missing: {why}")]
    MissingField {
        /// The field, with its path.
        field: String,
        /// Why it is needed.
        why: &'static str,
    },
    /// A text field of the sidecar has a value that is not one of those allowed.
    #[error("sidecar field `{field}` = \"{found}\" is invalid: expected {expected}")]
    InvalidText {
        /// The field, with its path.
        field: String,
        /// The value found (cut to 40 characters).
        found: String,
        /// What is allowed.
        expected: &'static str,
    },
    /// The OPW parameters of the sidecar and the URDF chain disagree.
    #[error("the sidecar's [opw] parameters disagree with the URDF chain: at joints {joints_deg} (degrees) the OPW model puts tool0 {} mm and {}° away from the chain's; check a1 … c4, offsets and sign_corrections (or drop [opw] to use numeric IK)", kinematics::Readable((by_m * 1e4).round() / 10.0), kinematics::Readable((by_rad.to_degrees() * 1e4).round() / 1e4))]
    OpwMismatch {
        /// The joint vector where they differ most, formatted.
        joints_deg: String,
        /// Position difference \[m\].
        by_m: f64,
        /// Rotation difference \[rad\].
        by_rad: f64,
    },
    /// The sidecar gives geometry for a link that is not on the chain.
    #[error("sidecar gives collision geometry for link `{link}`, which is not on the chain (frames: {known})")]
    UnknownLink {
        /// The link named.
        link: String,
        /// The frames of the chain.
        known: String,
    },
    /// KUKA's Status of a configuration cannot be derived from the robot's geometry.
    #[error("robot `{robot}`: KUKA's Status and Turn need {missing}")]
    NoKukaStatus {
        /// The robot's name.
        robot: String,
        /// What its geometry lacks.
        missing: String,
    },
    /// A joint value is NaN or infinite.
    #[error("A{axis} is {value} (expected a finite number)")]
    NonFiniteJoint {
        /// Axis number 1..=6.
        axis: usize,
        /// The value.
        value: f64,
    },
    /// A joint value is outside its limits.
    #[error("A{axis} = {value_deg:.3}° is outside its limits [{lower_deg:.3}°, {upper_deg:.3}°]")]
    OutsideLimits {
        /// Axis number 1..=6.
        axis: usize,
        /// The value \[deg\].
        value_deg: f64,
        /// Lower limit \[deg\].
        lower_deg: f64,
        /// Upper limit \[deg\].
        upper_deg: f64,
    },
}

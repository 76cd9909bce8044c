//! The errors of the kinematics crate.

use thiserror::Error;

/// What can go wrong when loading a chain or calling the kinematics with bad input.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// The URDF text could not be parsed.
    #[error("malformed URDF{}: {message}", source_name.as_ref().map(|s| format!(" `{s}`")).unwrap_or_default())]
    MalformedUrdf {
        /// The file the text came from, if any.
        source_name: Option<String>,
        /// What the parser said.
        message: String,
    },
    /// A link named as base or tip does not exist in the URDF.
    #[error("unknown link `{link}` (the URDF has: {known})")]
    UnknownLink {
        /// The link asked for.
        link: String,
        /// The links the URDF has, comma separated.
        known: String,
    },
    /// A link is the child of more than one joint (a kinematic loop or a non-tree graph).
    #[error("link `{link}` is the child of {parents} joints (`{joints}`): loops and non-tree graphs are not supported")]
    Loop {
        /// The link with several parents.
        link: String,
        /// How many joints name it as their child.
        parents: usize,
        /// The joints, comma separated.
        joints: String,
    },
    /// A joint names a parent or child link that the URDF does not define.
    #[error("joint `{joint}` refers to unknown link `{link}`")]
    DanglingJoint {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// The tip link cannot be reached from the base link by going from parent to child.
    #[error("no serial chain from `{base}` to `{tip}`: `{tip}` is not a descendant of `{base}`")]
    NotSerial {
        /// The base link asked for.
        base: String,
        /// The tip link asked for.
        tip: String,
    },
    /// A joint of the chain is a mimic joint.
    #[error("joint `{joint}` mimics `{mimicked}`: mimic joints are not supported in a chain")]
    MimicJoint {
        /// The mimic joint.
        joint: String,
        /// The joint it follows.
        mimicked: String,
    },
    /// A joint of the chain has a type that a serial chain cannot hold.
    #[error("joint `{joint}` has type `{kind}`: only revolute, continuous, prismatic and fixed joints are supported")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A joint axis has zero or non-finite length.
    #[error("joint `{joint}` has an invalid axis {axis:?} (expected a finite non-zero vector)")]
    InvalidAxis {
        /// The joint.
        joint: String,
        /// The axis as given.
        axis: [f64; 3],
    },
    /// A number of the URDF (origin, limit) is NaN or infinite where a finite one is needed.
    #[error("joint `{joint}`: {field} is {} (expected a finite number)", crate::Readable(*value))]
    NonFiniteUrdfValue {
        /// The joint.
        joint: String,
        /// Which field.
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// A number of the URDF is finite but outside its physical range.
    #[error("joint `{joint}`: {field} = {} is out of range: expected {expected}", crate::Readable(*value))]
    OutOfRange {
        /// The joint.
        joint: String,
        /// Which field.
        field: &'static str,
        /// The value found.
        value: f64,
        /// The range allowed.
        expected: &'static str,
    },
    /// A moving joint of the chain has no `<limit>` tag.
    #[error("joint `{joint}` has no `<limit>` tag: a revolute or prismatic joint needs lower, upper and velocity")]
    MissingLimit {
        /// The joint.
        joint: String,
    },
    /// Two joints or two links have the same name.
    #[error("the URDF has {count} {kind}s named `{name}`: names must be unique")]
    DuplicateName {
        /// `joint` or `link`.
        kind: &'static str,
        /// The name.
        name: String,
        /// How often it appears.
        count: usize,
    },
    /// Going from child to parent comes back to a link: the joints do not form a tree.
    #[error(
        "the URDF's joints form a cycle through link `{link}` (joint `{joint}`): a tree is needed"
    )]
    Cycle {
        /// A link on the cycle.
        link: String,
        /// The joint that closes it.
        joint: String,
    },
    /// A joint has a lower limit above its upper limit.
    #[error("joint `{joint}`: lower limit {} is not below upper limit {}", crate::Readable(*lower), crate::Readable(*upper))]
    InvertedLimits {
        /// The joint.
        joint: String,
        /// Lower limit [rad or m].
        lower: f64,
        /// Upper limit [rad or m].
        upper: f64,
    },
    /// A joint vector has the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    WrongDof {
        /// The number of joints of the chain.
        expected: usize,
        /// The number given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {index} (`{joint}`) is {value} (expected a finite number)")]
    NonFiniteJoint {
        /// Index of the joint in the chain.
        index: usize,
        /// The joint's name.
        joint: String,
        /// The value given.
        value: f64,
    },
    /// A joint value is outside its limits.
    #[error(
        "joint {index} (`{joint}`) is {value:.6}, outside its limits [{lower:.6}, {upper:.6}]"
    )]
    OutsideLimits {
        /// Index of the joint in the chain.
        index: usize,
        /// The joint's name.
        joint: String,
        /// The value given [rad or m].
        value: f64,
        /// Lower limit [rad or m].
        lower: f64,
        /// Upper limit [rad or m].
        upper: f64,
    },
    /// A pose has a NaN or infinite component.
    #[error("pose component `{component}` is {value} (expected a finite number)")]
    NonFinitePose {
        /// Which component (`x`, `y`, `z`, `A`, `B`, `C`, `qx`, …).
        component: &'static str,
        /// The value given.
        value: f64,
    },
    /// The chain has a different number of joints than an operation needs.
    #[error("this operation needs a chain of {expected} joints, the chain has {got}")]
    ChainDof {
        /// The number needed.
        expected: usize,
        /// The number the chain has.
        got: usize,
    },
    /// Options of a solver are out of range.
    #[error("invalid option `{field}` = {value}: {expected}")]
    InvalidOption {
        /// The option's name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
}

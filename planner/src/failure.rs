//! What kind of failure an error is, for the exit code and the machine-readable failure of the
//! `tamp` binary: 1 when the task is infeasible (a layout or a move the robot cannot do, a pose
//! out of reach), 2 for bad input or usage, or an output that cannot be written.
//!
//! Each error type of the planner (and of the layers below it, which do not know about exit
//! codes) says its [`Kind`] through [`Classify`]; [`classify`] finds the outermost classified
//! error of a chain, so that a wrapper (`cannot plan the cell: …`) keeps its cause's kind.

use serde_json::{json, Map, Value};

use crate::cell::CellError;
use crate::export::file::FileError;
use crate::export::folder::FolderError;
use crate::export::krl::check::CheckError;
use crate::export::krl::KrlError;
use crate::export::ExportError;
use crate::feasibility::PredictError;
use crate::pipeline::PlanError;
use crate::reach::ReachError;
use crate::report::ReportError;

/// The kind of a failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The request is valid but the robot cannot do it: exit code 1.
    Infeasible,
    /// Bad input: a malformed or impossible file, a value out of range: exit code 2.
    Input,
    /// Bad usage of the command line (unknown flag, missing argument): exit code 2.
    Usage,
    /// An output cannot be written (a full disk, a closed standard output): exit code 2.
    Output,
}

impl Kind {
    /// The process exit code.
    pub fn exit_code(self) -> u8 {
        match self {
            Kind::Infeasible => 1,
            Kind::Input | Kind::Usage | Kind::Output => 2,
        }
    }

    /// The name in JSON failures: `infeasible`, `input`, `usage`, `output`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Infeasible => "infeasible",
            Kind::Input => "input",
            Kind::Usage => "usage",
            Kind::Output => "output",
        }
    }
}

/// An error that knows its kind and its structured fields.
pub trait Classify {
    /// The kind of this failure.
    fn kind(&self) -> Kind;
    /// The structured fields of this failure (what, where, which value), for JSON.
    fn fields(&self) -> Map<String, Value> {
        Map::new()
    }
}

/// A failure raised by the binary itself, with its kind.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Failure {
    /// Its kind.
    pub kind: Kind,
    /// What happened.
    pub message: String,
}

impl Classify for Failure {
    fn kind(&self) -> Kind {
        self.kind
    }
}

/// The kind and fields of the outermost classified error in the chain of `err` (bad input when
/// none is classified: the binary's own checks of its arguments).
pub fn classify(err: &(dyn std::error::Error + 'static)) -> (Kind, Map<String, Value>) {
    let mut next = Some(err);
    while let Some(e) = next {
        if let Some(c) = as_classified(e) {
            return (c.kind(), c.fields());
        }
        if let Some(io) = e.downcast_ref::<std::io::Error>() {
            let kind = match io.kind() {
                std::io::ErrorKind::NotFound | std::io::ErrorKind::PermissionDenied => Kind::Input,
                _ => Kind::Output,
            };
            return (kind, Map::new());
        }
        next = e.source();
    }
    (Kind::Input, Map::new())
}

fn as_classified<'a>(e: &'a (dyn std::error::Error + 'static)) -> Option<&'a dyn Classify> {
    macro_rules! try_types {
        ($($t:ty),*) => {
            $(if let Some(c) = e.downcast_ref::<$t>() { return Some(c); })*
        };
    }
    try_types!(
        Failure,
        PlanError,
        CellError,
        ReachError,
        PredictError,
        ExportError,
        KrlError,
        FolderError,
        FileError,
        ReportError,
        motion::timing::TimingError,
        motion::world::WorldError,
        task::TaskError,
        robots::RobotError
    );
    None
}

/// An output failure when the file system failed, else bad input (the path given).
fn output_or_input(is_io: bool) -> Kind {
    if is_io {
        Kind::Output
    } else {
        Kind::Input
    }
}

/// The JSON object `value` as a map (empty for anything else).
fn obj(value: Value) -> Map<String, Value> {
    match value {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

impl Classify for PlanError {
    fn kind(&self) -> Kind {
        match self {
            PlanError::Cell(e) => e.kind(),
            PlanError::Robot(e) => e.kind(),
            PlanError::Task(e) => e.kind(),
            PlanError::Timing(e) => e.kind(),
            PlanError::World(e) => e.kind(),
            _ => Kind::Infeasible,
        }
    }

    fn fields(&self) -> Map<String, Value> {
        let mut fields = self.numbered_fields();
        if let PlanError::Unreachable { names: Some(n), .. }
        | PlanError::ConfigurationJump { names: Some(n), .. }
        | PlanError::NoTransfer { names: Some(n), .. }
        | PlanError::CarriedDetourForbidden { names: Some(n), .. }
        | PlanError::TransferEnds { names: Some(n), .. } = self
        {
            fields.insert("part".into(), json!(n.part));
            fields.insert("place".into(), json!(n.place));
        }
        fields
    }
}

impl PlanError {
    /// The fields of [`Classify::fields`] but a stacking cell's names.
    fn numbered_fields(&self) -> Map<String, Value> {
        match self {
            PlanError::Cell(e) => e.fields(),
            PlanError::Unreachable {
                pose,
                disc,
                bar,
                level,
                why,
                ..
            } => obj(json!({
                "pose": pose.to_string(),
                "disc": disc,
                "bar": bar,
                "level": level,
                "reason": why.as_ref().map(|w| w.to_string()),
            })),
            PlanError::ConfigurationJump {
                line,
                disc,
                bar,
                joint,
                jump,
                ..
            } => obj(json!({
                "line": line.to_string(),
                "disc": disc,
                "bar": bar,
                "joint": joint,
                "jump": jump,
            })),
            PlanError::NoTransfer {
                load,
                disc,
                bar,
                iterations,
                ..
            } => obj(json!({
                "carrying": *load == crate::pipeline::Load::Carrying,
                "disc": disc,
                "bar": bar,
                "iterations": iterations,
            })),
            PlanError::CarriedDetourForbidden { disc, bar, .. } => {
                obj(json!({"disc": disc, "bar": bar}))
            }
            PlanError::TransferEnds {
                load, disc, bar, ..
            } => obj(
                json!({"carrying": *load == crate::pipeline::Load::Carrying, "disc": disc, "bar": bar}),
            ),
            PlanError::Collision { a, b, time } => {
                obj(json!({"body_a": a, "body_b": b, "time": time}))
            }
            PlanError::LimitExceeded {
                quantity,
                joint,
                time,
                value,
                limit,
            } => obj(
                json!({"quantity": quantity.to_string(), "joint": joint, "time": time, "value": value, "limit": limit}),
            ),
            PlanError::ZoneSpeedExceeded {
                zone,
                time,
                speed,
                limit,
            } => obj(json!({"zone": zone, "time": time, "speed": speed, "limit": limit})),
            PlanError::GoalBlocked { avoided, .. } => obj(json!({"avoided": avoided})),
            _ => Map::new(),
        }
    }
}

impl Classify for CellError {
    fn kind(&self) -> Kind {
        Kind::Input
    }

    fn fields(&self) -> Map<String, Value> {
        match self {
            CellError::Read { path, .. } | CellError::Parse { path, .. } => {
                obj(json!({ "path": path }))
            }
            CellError::NotFinite { field, .. } => obj(json!({ "field": field })),
            CellError::OutOfRange {
                field,
                value,
                expected,
            } => obj(json!({"field": field, "value": value, "expected": expected})),
            CellError::Count {
                field,
                count,
                expected,
            } => obj(json!({"field": field, "count": count, "expected": expected})),
            CellError::ObstacleName { index, name, why } => obj(json!({
                "field": format!("obstacles[{index}].name"), "value": name, "expected": why})),
            _ => Map::new(),
        }
    }
}

impl Classify for ReachError {
    fn kind(&self) -> Kind {
        match self {
            ReachError::Robot(e) => e.kind(),
            ReachError::Cell(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for PredictError {
    fn kind(&self) -> Kind {
        match self {
            PredictError::Plan(e) => e.kind(),
            _ => Kind::Infeasible,
        }
    }

    fn fields(&self) -> Map<String, Value> {
        match self {
            PredictError::Plan(e) => e.fields(),
            PredictError::ImpossibleMove { avoided } => obj(json!({ "avoided": avoided })),
        }
    }
}

impl Classify for ExportError {
    fn kind(&self) -> Kind {
        match self {
            ExportError::Folder(e) => e.kind(),
            ExportError::File(e) => e.kind(),
            ExportError::Krl(e) => e.kind(),
        }
    }

    fn fields(&self) -> Map<String, Value> {
        match self {
            ExportError::Folder(e) => e.fields(),
            ExportError::File(e) => e.fields(),
            ExportError::Krl(e) => e.fields(),
        }
    }
}

/// A program whose motion fails its check is infeasible (the plan validated, but the robot
/// cannot run it safely as KRL); a setting, a name or the robot refused is bad input.
impl Classify for KrlError {
    fn kind(&self) -> Kind {
        match self {
            KrlError::Plan(e) => e.kind(),
            KrlError::Robot(e) => e.kind(),
            KrlError::Check(CheckError::Robot(e)) => e.kind(),
            KrlError::Check(CheckError::World(e)) => e.kind(),
            KrlError::Check(_) => Kind::Infeasible,
            _ => Kind::Input,
        }
    }

    fn fields(&self) -> Map<String, Value> {
        match self {
            KrlError::Plan(e) => e.fields(),
            KrlError::Check(CheckError::Collision {
                module,
                point,
                kind,
                a,
                b,
            }) => obj(json!({"module": module, "point": point, "motion": kind, "bodies": [a, b]})),
            KrlError::Check(
                CheckError::Line {
                    module,
                    point,
                    reason,
                }
                | CheckError::Kinematics {
                    module,
                    point,
                    reason,
                },
            ) => obj(json!({"module": module, "point": point, "reason": reason})),
            _ => Map::new(),
        }
    }
}

impl Classify for FolderError {
    fn kind(&self) -> Kind {
        output_or_input(self.is_io())
    }

    fn fields(&self) -> Map<String, Value> {
        match self {
            FolderError::HoldsInput { path, input } => obj(json!({"path": path, "input": input})),
            FolderError::NoParent { path, parent }
            | FolderError::ParentNotWritable { path, parent, .. } => {
                obj(json!({"path": path, "parent": parent}))
            }
            FolderError::NotTampOutput { path, reason } => {
                obj(json!({"path": path, "reason": reason.to_string()}))
            }
            FolderError::WorkingDirectory { path }
            | FolderError::NotAFolder { path, .. }
            | FolderError::BadName { path }
            | FolderError::Io { path, .. } => obj(json!({ "path": path })),
        }
    }
}

impl Classify for FileError {
    fn kind(&self) -> Kind {
        output_or_input(self.is_io())
    }

    fn fields(&self) -> Map<String, Value> {
        match self {
            FileError::IsInput { path, input } => obj(json!({"path": path, "input": input})),
            FileError::SameOutput { path, other } => obj(json!({"path": path, "other": other})),
            FileError::NoParent { path, parent } => obj(json!({"path": path, "parent": parent})),
            FileError::NotAFile { path } | FileError::Io { path, .. } => {
                obj(json!({ "path": path }))
            }
        }
    }
}

impl Classify for ReportError {
    fn kind(&self) -> Kind {
        match self {
            ReportError::Write { source, .. } => source.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for motion::timing::TimingError {
    fn kind(&self) -> Kind {
        use motion::timing::TimingError as T;
        match self {
            // valid input the limits cannot time, or a timing that breaks a limit as sampled
            T::NoSolution { .. } | T::LimitBroken { .. } => Kind::Infeasible,
            _ => Kind::Input,
        }
    }
}

impl Classify for motion::world::WorldError {
    fn kind(&self) -> Kind {
        use motion::world::WorldError as W;
        match self {
            W::StartInCollision { .. } | W::GoalInCollision { .. } => Kind::Infeasible,
            _ => Kind::Input,
        }
    }
}

impl Classify for task::TaskError {
    fn kind(&self) -> Kind {
        match self {
            // every way to the goal is forbidden; a learning budget too small is bad input
            task::TaskError::GoalNotReached { .. } => Kind::Infeasible,
            _ => Kind::Input,
        }
    }
}

impl Classify for robots::RobotError {
    fn kind(&self) -> Kind {
        Kind::Input
    }
}

/// `text` cut to at most `max` characters (`… (N more characters)` appended), for the user
/// strings echoed in messages.
pub fn cut(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        None => text.to_owned(),
        Some((at, _)) => format!(
            "{}… ({} more characters)",
            &text[..at],
            text[at..].chars().count()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `e` behind a context, as the binary reports it ("cannot write the KRL program: …").
    #[derive(Debug, thiserror::Error)]
    #[error("cannot write the KRL program")]
    struct Context(#[source] KrlError);

    fn anyhow_like(e: KrlError) -> Context {
        Context(e)
    }

    #[test]
    fn the_outermost_classified_error_gives_the_kind() {
        let unreachable = PlanError::Unreachable {
            pose: crate::pipeline::PoseKind::ApproachAbove,
            disc: 1,
            bar: 3,
            level: 0,
            why: None,
            names: None,
        };
        let (kind, fields) = classify(&unreachable);
        assert_eq!((kind, kind.exit_code()), (Kind::Infeasible, 1));
        assert_eq!(fields["bar"], 3);
        let bad = PlanError::Cell(CellError::OutOfRange {
            field: "discs.count".into(),
            value: 0.0,
            expected: "1 … 13".into(),
        });
        let (kind, fields) = classify(&bad);
        assert_eq!((kind, kind.exit_code()), (Kind::Input, 2));
        assert_eq!(fields["field"], "discs.count");
        // a KRL program whose motion fails its check: infeasible (exit 1), the bodies named;
        // its settings refused: bad input
        let unsafe_krl = anyhow_like(KrlError::Check(CheckError::Collision {
            module: "HANOI_M01".into(),
            point: 7,
            kind: "PTP",
            a: "disc_1".into(),
            b: "wall".into(),
        }));
        let (kind, fields) = classify(&unsafe_krl);
        assert_eq!((kind, kind.exit_code()), (Kind::Infeasible, 1));
        assert_eq!(
            (&fields["point"], &fields["bodies"][1]),
            (&json!(7), &json!("wall"))
        );
        let name = KrlError::Steps("a line with no start".into());
        assert_eq!(classify(&name).0, Kind::Input);
        let full = std::io::Error::from_raw_os_error(28);
        assert_eq!(classify(&full).0, Kind::Output);
        let plain = std::fmt::Error;
        assert_eq!(classify(&plain).0, Kind::Input);
    }

    #[test]
    fn long_strings_are_cut() {
        assert_eq!(cut("abc", 3), "abc");
        assert_eq!(cut("abcdé", 2), "ab… (3 more characters)");
        assert!(cut(&"x".repeat(100_000_000), 200).len() < 250);
    }
}

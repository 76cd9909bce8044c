//! The Python exceptions: `TampError` and one subclass per kind of failure, each carrying the
//! structured fields of the Rust error as attributes (`CellError.field`, `.value`,
//! `.expected`, …), `kind` (the error's variant, snake_case), `details` (every field as a
//! dict) and `message` (the whole chain of causes, as `tamp` prints it).

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{json, Value};

use crate::api::{CellError, PlanError, ReachError};
use crate::convert::to_py;

pyo3::create_exception!(_tamp, TampError, PyException, "Every error of tamp.");
pyo3::create_exception!(
    _tamp,
    CellError_,
    TampError,
    "An invalid cell: `field` (path in the file), `value`, `expected`."
);
pyo3::create_exception!(
    _tamp,
    PlanError_,
    TampError,
    "No plan: `kind` and the fields of the failure (disc, bar, level, joint, time, …)."
);
pyo3::create_exception!(
    _tamp,
    ReachError_,
    TampError,
    "A reach check or sweep could not start."
);
pyo3::create_exception!(_tamp, TimingError, TampError, "A path could not be timed.");
pyo3::create_exception!(
    _tamp,
    KinematicsError,
    TampError,
    "Joint values or a pose are invalid."
);
pyo3::create_exception!(_tamp, ExportError, TampError, "Files could not be written.");

/// Registers the exception classes in the module (as `CellError`, `PlanError`, …).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TampError", py.get_type::<TampError>())?;
    m.add("CellError", py.get_type::<CellError_>())?;
    m.add("PlanError", py.get_type::<PlanError_>())?;
    m.add("ReachError", py.get_type::<ReachError_>())?;
    m.add("TimingError", py.get_type::<TimingError>())?;
    m.add("KinematicsError", py.get_type::<KinematicsError>())?;
    m.add("ExportError", py.get_type::<ExportError>())?;
    Ok(())
}

/// The variant name of an error, snake_case, from its `Debug` form (`OutOfRange { … }` →
/// `out_of_range`).
fn kind_of(e: &dyn std::fmt::Debug) -> String {
    let debug = format!("{e:?}");
    let name: String = debug
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// An exception of type `T` with `message`, `kind` and every field of `details` as attributes.
fn raise<T: pyo3::PyTypeInfo>(
    py: Python<'_>,
    message: String,
    kind: String,
    details: Value,
) -> PyErr {
    let err = PyErr::new::<T, _>(message.clone());
    let value = err.value(py);
    let _ = value.setattr("message", message);
    let _ = value.setattr("kind", kind);
    let dict = PyDict::new(py);
    if let Value::Object(map) = &details {
        for (k, v) in map {
            if let Ok(v) = to_py(py, v) {
                let _ = value.setattr(k.as_str(), &v);
                let _ = dict.set_item(k, v);
            }
        }
    }
    let _ = value.setattr("details", dict);
    err
}

/// The fields of a cell error; every one has `field`, `value` and `expected` (None where they
/// do not apply).
fn cell_fields(e: &CellError) -> Value {
    let mut v = match e {
        CellError::Read { path, .. } => json!({"field": null, "path": path}),
        CellError::Parse { path, source } => {
            json!({"field": null, "path": path, "expected": source.to_string()})
        }
        CellError::NotFinite { field, value } => {
            json!({"field": field, "value": value, "expected": "a finite number"})
        }
        CellError::OutOfRange {
            field,
            value,
            expected,
        } => {
            json!({"field": field, "value": value, "expected": expected})
        }
        CellError::ZoneName { index, name } => json!({
            "field": format!("speed_zones[{index}].name"), "value": name,
            "expected": "a name no other speed zone has, not empty"}),
        CellError::Count {
            field,
            count,
            expected,
        } => {
            json!({"field": field, "value": count, "expected": expected})
        }
        CellError::ObstacleName { index, name, why } => json!({
            "field": format!("obstacles[{index}].name"), "value": name, "expected": why}),
        CellError::BarsOverlap {
            a,
            b,
            distance,
            min,
        } => json!({
            "field": "bars", "value": distance, "expected": format!("bars {a} and {b} at least {min} m apart"),
            "a": a, "b": b, "distance": distance, "min": min}),
        CellError::DiscTooWide {
            disc,
            diameter,
            a,
            b,
            distance,
        } => json!({
            "field": "discs.diameters", "value": diameter,
            "expected": format!("discs narrower than {distance} m"),
            "disc": disc, "a": a, "b": b, "distance": distance}),
        CellError::HoleTooSmall {
            hole,
            bar,
            bar_diameter,
        } => json!({
            "field": "discs.hole_diameter", "value": hole,
            "expected": format!("wider than bar {bar} ({bar_diameter} m)"), "bar": bar}),
        CellError::HoleTooLarge {
            disc,
            hole,
            diameter,
        } => json!({
            "field": "discs.hole_diameter", "value": hole,
            "expected": format!("smaller than disc {disc}'s diameter {diameter} m"), "disc": disc}),
        CellError::NotIncreasing {
            disc,
            diameter,
            smaller,
            smaller_diameter,
        } => json!({
            "field": "discs.diameters", "value": diameter,
            "expected": format!("wider than disc {smaller} ({smaller_diameter} m)"), "disc": disc}),
        CellError::StackTooTall {
            count,
            stack,
            bar,
            height,
        } => json!({
            "field": format!("bars[{}].height", bar.saturating_sub(1)), "value": height,
            "expected": format!("at least the stack of {count} rings ({stack} m)"), "bar": bar}),
        CellError::GripperTooSmall {
            max_opening,
            disc,
            needed,
        } => json!({
            "field": "tool.gripper.max_opening", "value": max_opening,
            "expected": format!("at least {needed} m for disc {disc}"), "disc": disc}),
        CellError::BarOffTable {
            bar,
            x,
            y,
            x0,
            x1,
            y0,
            y1,
        } => json!({
            "field": format!("bars[{}].position", bar.saturating_sub(1)), "value": [x, y],
            "expected": format!("on the table: x {x0} … {x1}, y {y0} … {y1}"), "bar": bar}),
        CellError::RobotConflict { model, urdf } => json!({
            "field": "robot", "value": [model, urdf], "expected": "robot.model or robot.urdf, not both"}),
        CellError::UnknownModel { name } => {
            json!({"field": "robot.model", "value": name, "expected": "a built-in model"})
        }
        CellError::SidecarMismatch => json!({
            "field": "robot.sidecar", "expected": "robot.urdf and robot.sidecar together"}),
        _ => json!({}),
    };
    if let Value::Object(map) = &mut v {
        for k in ["field", "value", "expected"] {
            map.entry(k).or_insert(Value::Null);
        }
    }
    v
}

/// A `CellError` exception.
pub fn cell_error(py: Python<'_>, e: &CellError) -> PyErr {
    raise::<CellError_>(py, planner::error_chain(e), kind_of(e), cell_fields(e))
}

/// A `PlanError` exception (a `CellError` for an invalid cell).
pub fn plan_error(py: Python<'_>, e: &PlanError) -> PyErr {
    let details = match e {
        PlanError::Cell(c) => return cell_error(py, c),
        // the same structured fields as `tamp plan --json` prints
        _ => Value::Object(planner::failure::classify(e).1),
    };
    raise::<PlanError_>(py, planner::error_chain(e), kind_of(e), details)
}

/// A `ReachError` exception (a `CellError` for an invalid cell).
pub fn reach_error(py: Python<'_>, e: &ReachError) -> PyErr {
    let details = match e {
        ReachError::Cell(c) => return cell_error(py, c),
        ReachError::Robot(p) => return plan_error(py, p),
        ReachError::EmptyGrid { axis, min, max } => json!({"axis": axis, "min": min, "max": max}),
        ReachError::BadStep { axis, step } => json!({"axis": axis, "step": step}),
        ReachError::BadGrid { text, expected } => json!({"text": text, "expected": expected}),
        ReachError::TooManyPoints { count, max } => json!({"count": count, "max": max}),
        ReachError::BarOutOfRange { bar } => json!({"bar": bar}),
        _ => json!({}),
    };
    raise::<ReachError_>(py, planner::error_chain(e), kind_of(e), details)
}

/// A `TimingError` exception with a message.
pub fn timing_error(py: Python<'_>, message: String) -> PyErr {
    raise::<TimingError>(py, message, "timing".into(), json!({}))
}

/// A `KinematicsError` exception with a message.
pub fn kinematics_error(py: Python<'_>, message: String, details: Value) -> PyErr {
    raise::<KinematicsError>(py, message, "kinematics".into(), details)
}

/// An `ExportError` exception with a message.
pub fn export_error(py: Python<'_>, message: String) -> PyErr {
    raise::<ExportError>(py, message, "export".into(), json!({}))
}

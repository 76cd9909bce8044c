//! `tamp.Cell`: a cell layout (table, bars, discs, robot, tool, motion settings).

use std::path::PathBuf;

use pyo3::prelude::*;

use crate::api;
use crate::convert::{to_json_text, to_py};
use crate::errors::cell_error;

/// A cell layout: the table, the bars, the discs, the robot and its tool, the motion settings.
///
/// `Cell()` is the built-in default cell (`cells/default.toml` is a commented copy);
/// `Cell.load(path)` reads a TOML or JSON layout file, `Cell.from_dict(d)` a dict shaped like
/// the JSON file (`cells/cell.schema.json`). Each validates the layout and raises `CellError`
/// (with `field`, `value`, `expected`) when it is invalid.
#[pyclass(module = "tamp", name = "Cell", frozen)]
#[derive(Clone)]
pub struct PyCell {
    /// The layout.
    pub cell: api::Cell,
}

fn validated(py: Python<'_>, cell: api::Cell) -> PyResult<PyCell> {
    cell.validate().map_err(|e| cell_error(py, &e))?;
    Ok(PyCell { cell })
}

#[pymethods]
impl PyCell {
    /// The built-in default cell.
    #[new]
    fn new() -> Self {
        PyCell {
            cell: api::Cell::default(),
        }
    }

    /// Reads and validates a layout file (`.json` as JSON, anything else as TOML); robot paths
    /// in it are relative to the file's folder.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let cell = api::Cell::load(&path).map_err(|e| cell_error(py, &e))?;
        Ok(PyCell { cell })
    }

    /// A layout from a dict shaped like the JSON layout file (missing keys take their
    /// defaults, unknown keys are errors), validated.
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text = to_json_text(d)?;
        Self::from_json(py, &text)
    }

    /// A layout from JSON text, validated.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        let cell = api::Cell::from_json_str(text).map_err(|e| cell_error(py, &e))?;
        validated(py, cell)
    }

    /// A layout from TOML text, validated.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        let cell = api::Cell::from_toml_str(text).map_err(|e| cell_error(py, &e))?;
        validated(py, cell)
    }

    /// The layout as a dict shaped like the JSON layout file (`from_dict(to_dict())` is the
    /// same cell).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &serde_json::to_value(&self.cell).map_err(json_error)?)
    }

    /// The layout as JSON text.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.cell).map_err(json_error)
    }

    /// The same cell with `n` discs.
    fn with_discs(&self, py: Python<'_>, n: usize) -> PyResult<Self> {
        validated(py, self.cell.clone().with_discs(n))
    }

    /// Number of discs.
    #[getter]
    fn discs(&self) -> usize {
        self.cell.discs.count
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.cell == other.cell
    }

    fn __repr__(&self) -> String {
        format!(
            "Cell(discs={}, bars={})",
            self.cell.discs.count,
            self.cell.bars.len()
        )
    }
}

fn json_error(e: serde_json::Error) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(e.to_string())
}

/// The cell of an optional `cell` argument: a `Cell`, a path to a layout file, a dict, or
/// `None` for the built-in default cell.
pub fn cell_arg(py: Python<'_>, cell: Option<&Bound<'_, PyAny>>) -> PyResult<api::Cell> {
    let Some(obj) = cell else {
        return Ok(api::Cell::default());
    };
    if let Ok(c) = obj.downcast::<PyCell>() {
        return Ok(c.get().cell.clone());
    }
    if obj.is_instance_of::<pyo3::types::PyDict>() {
        return Ok(PyCell::from_dict(py, obj)?.cell);
    }
    if let Ok(path) = obj.extract::<PathBuf>() {
        return Ok(PyCell::load(py, path)?.cell);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "cell: expected a tamp.Cell, a dict, a path to a layout file, or None",
    ))
}

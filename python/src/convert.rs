//! Conversions between Rust values and Python objects: JSON values through Python's `json`
//! module (dicts, lists, floats, None), joint tables as numpy arrays.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

/// A JSON value as the Python object `json.loads` makes of it.
pub fn to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// A Python object (dict, list, numbers, strings) as JSON text, through `json.dumps`.
pub fn to_json_text(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    obj.py()
        .import("json")?
        .call_method1("dumps", (obj,))?
        .extract()
}

/// Rows of six values as an `n × 6` array, each value through `f`.
pub fn table<'py>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = [f64; 6]>,
    f: impl Fn(f64) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.flat_map(|r| r.map(&f)).collect();
    Array2::from_shape_vec((n, 6), flat)
        .expect("n rows of 6 values")
        .into_pyarray(py)
}

/// A vector as a 1-D array.
pub fn vector<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

//! `tamp.plan()` and `tamp.Plan`: a planned, validated trajectory.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::api;
use crate::cell::{cell_arg, PyCell};
use crate::convert::{table, to_py, vector};
use crate::errors::{export_error, plan_error};

/// A planned trajectory, validated by tamp against the robot's limits and the cell's collision
/// model: its samples as numpy arrays (the values `trajectory.json` and `trajectory.csv` hold,
/// rounded to 1e-9, bit for bit), the gripper events, the summary, and the files.
#[pyclass(module = "tamp", name = "Plan", frozen)]
pub struct PyPlan {
    planned: api::Planned,
}

type Column = fn(&planner::export::Sample) -> [f64; 6];

impl PyPlan {
    fn column<'py>(&self, py: Python<'py>, f: Column) -> Bound<'py, PyArray2<f64>> {
        let points = &self.planned.output.points;
        table(py, points.iter().map(f), api::round9)
    }
}

#[pymethods]
impl PyPlan {
    /// Sample times from the start \[s\], shape (n,).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let points = &self.planned.output.points;
        vector(py, points.iter().map(|p| api::round9(p.time)).collect())
    }

    /// Joint positions \[rad\], shape (n, 6).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.column(py, |p| p.positions)
    }

    /// Joint velocities \[rad/s\], shape (n, 6).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.column(py, |p| p.velocities)
    }

    /// Joint accelerations \[rad/s²\], shape (n, 6).
    #[getter]
    fn accelerations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.column(py, |p| p.accelerations)
    }

    /// Joint jerks \[rad/s³\], shape (n, 6).
    #[getter]
    fn jerks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.column(py, |p| p.jerks)
    }

    /// The joint names (the robot's URDF), in column order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.planned.output.joint_names.clone()
    }

    /// The gripper events in time order: dicts with `time` \[s\], `kind` (`pick`, `place`),
    /// `disc` (1 = smallest), `bar` (1 … 3).
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for e in &self.planned.output.events {
            let d = PyDict::new(py);
            d.set_item("time", api::round9(e.time))?;
            let kind = match e.kind {
                planner::export::EventKind::Pick => "pick",
                planner::export::EventKind::Place => "place",
            };
            d.set_item("kind", kind)?;
            d.set_item("disc", e.disc)?;
            d.set_item("bar", e.bar)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The summary as `trajectory.json` holds it (discs, moves, cycle_time \[s\], the
    /// point-to-point references, worst limit margin, least clearance, line tops, speed zones),
    /// and the wall-clock figures the file leaves out: `planning_time` \[s\] and `stages`
    /// (per stage, `stage` and `seconds`).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.planned.output.summary;
        let mut v = serde_json::to_value(s).unwrap_or_default();
        // the wall-clock figures trajectory.json leaves out (they change from run to run)
        if let Some(o) = v.as_object_mut() {
            o.insert("planning_time".into(), serde_json::json!(s.planning_time));
            o.insert(
                "stages".into(),
                serde_json::to_value(&s.stages).unwrap_or_default(),
            );
        }
        to_py(py, &v)
    }

    /// What motion in the loop did (None for rules-only feasibility and fewest moves).
    #[getter]
    fn in_the_loop<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.planned
            .in_the_loop
            .as_ref()
            .map(|v| to_py(py, v))
            .transpose()
    }

    /// The resolved cell the plan was made for.
    #[getter]
    fn cell(&self) -> PyCell {
        PyCell {
            cell: self.planned.output.cell.clone(),
        }
    }

    /// Writes every file `tamp plan` writes into `dir` (replaced whole, nothing written on
    /// error): trajectory.json, trajectory.csv, HANOI.src, HANOI.dat, and report.html when
    /// `report` is true.
    #[pyo3(signature = (dir, report = false))]
    fn write(&self, py: Python<'_>, dir: PathBuf, report: bool) -> PyResult<()> {
        let output = &self.planned.output;
        py.allow_threads(|| api::write(&dir, output, report))
            .map_err(|m| export_error(py, m))
    }

    /// The `format_version` of the `trajectory.json` this plan writes
    /// (`tamp.TRAJECTORY_FORMAT_VERSION`).
    #[getter]
    fn format_version(&self) -> u32 {
        api::TRAJECTORY_FORMAT_VERSION
    }

    /// The text of `trajectory.json`.
    fn to_json(&self) -> String {
        api::trajectory_json(&self.planned.output)
    }

    /// The trajectory as a ROS 2 `control_msgs/action/FollowJointTrajectory` goal in YAML
    /// (what `tamp plan --ros2 FILE` writes; `ros2 action send_goal` reads it). Joint names
    /// `joint_a1` … for the built-in Agilus (its ROS-Industrial description), else the URDF's;
    /// `joint_names` overrides them. With `frame_id`, a header. With `path`, also written
    /// there (whole or not at all).
    #[pyo3(signature = (path = None, frame_id = None, joint_names = None))]
    fn to_ros2(
        &self,
        py: Python<'_>,
        path: Option<PathBuf>,
        frame_id: Option<String>,
        joint_names: Option<Vec<String>>,
    ) -> PyResult<String> {
        if let Some(names) = &joint_names {
            if names.len() != 6 {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "joint_names: {} given, expected 6",
                    names.len()
                )));
            }
        }
        let output = &self.planned.output;
        if let Some(p) = &path {
            api::write_ros2(p, output, frame_id.clone(), joint_names.clone())
                .map_err(|e| export_error(py, planner::error_chain(&e)))?;
        }
        Ok(api::ros2(output, frame_id, joint_names))
    }

    /// Number of samples.
    fn __len__(&self) -> usize {
        self.planned.output.points.len()
    }

    fn __repr__(&self) -> String {
        let s = &self.planned.output.summary;
        format!(
            "Plan(discs={}, moves={}, cycle_time={:.3}, samples={})",
            s.discs, s.moves, s.cycle_time, s.samples
        )
    }
}

/// Plans the cell as `tamp plan` does: learns the task, plans, times and validates the
/// motion. `cell`: a `Cell`, a dict, a layout file's path, or None (the built-in default
/// cell); `discs` overrides its disc count; `timing` `"optimised"` (the default, as `tamp
/// plan`), `"blended"` or `"stops"`;
/// `feasibility` `"rules"` or `"motion"`; `task_costs` `"moves"` or `"time"`. The GIL is
/// released while planning. Raises `CellError` for an invalid cell, `PlanError` when no plan
/// can be made, `ValueError` for an unknown option.
#[pyfunction]
#[pyo3(signature = (cell = None, discs = None, timing = "optimised", feasibility = "rules", task_costs = "moves"))]
pub fn plan(
    py: Python<'_>,
    cell: Option<&Bound<'_, PyAny>>,
    discs: Option<usize>,
    timing: &str,
    feasibility: &str,
    task_costs: &str,
) -> PyResult<PyPlan> {
    let cell = cell_arg(py, cell)?;
    let options = api::plan_options(discs, timing, feasibility, task_costs)
        .map_err(pyo3::exceptions::PyValueError::new_err)?;
    let planned = py
        .allow_threads(|| api::plan(&cell, &options))
        .map_err(|e| plan_error(py, &e))?;
    Ok(PyPlan { planned })
}

//! The Python package `tamp` (native part `tamp._tamp`): the planner library from Python.
//! `plan()` → `Plan` (numpy arrays, events, summary, files, ROS 2 goal), `reach()`,
//! `sweep()`, `retime()`, `fk()`, `ik()`, `Cell`, and exceptions with structured fields. Every
//! call into the library goes through [`api`].
#![warn(missing_docs)]

mod api;
mod cell;
mod convert;
mod errors;
mod plan;

use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::json;

use crate::cell::cell_arg;
use crate::convert::{table, to_py, vector};
use crate::errors::{kinematics_error, reach_error, timing_error};

/// Checks that the robot reaches every pose of the task in the layout and follows the task
/// without a collision, as `tamp reach CELL --json` reports it: a dict with `workable`,
/// `reason_text`, per bar `bars`, every pose `poses`, `descents`, `task`, `warnings`. With
/// `cycle_time` (`"moves"` or `"time"`), also the predicted cycle time of that plan.
#[pyfunction]
#[pyo3(signature = (cell = None, cycle_time = None))]
fn reach<'py>(
    py: Python<'py>,
    cell: Option<&Bound<'py, PyAny>>,
    cycle_time: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let cell = cell_arg(py, cell)?;
    cell.validate().map_err(|e| errors::cell_error(py, &e))?;
    let v = py
        .allow_threads(|| api::reach(&cell, cycle_time))
        .map_err(pyo3::exceptions::PyValueError::new_err)?;
    to_py(py, &v)
}

/// Maps where the bars may stand, as `tamp reach --sweep` does, on the Rust thread pool (the
/// GIL released): `x` and `y` are `(min, max, step)` \[m\] in the base frame; `bar` moves one
/// bar (1 … 3), None the whole row with the table. Returns a dict: `x` (nx,), `y` (ny,),
/// `workable` (ny, nx) bool, `worst_limit_margin` (ny, nx) \[rad\], `cycle_time` (ny, nx) \[s\]
/// (NaN where none), `moves` (ny, nx, -1 where none), `reason` (list of ny lists of str or
/// None), `csv` and `svg` (the files' text), `cycle_time_svg`, `seconds`, `threads`.
///
/// With `shard=(k, n)` (1 ≤ k ≤ n), only the k-th of n interleaved parts of the grid is
/// checked (as `tamp reach --shard k/n`): the dict then holds `shard` (k, n), `index` (grid
/// indices, row by row), `workable`, `worst_limit_margin`, `cycle_time`, `moves` (one value per
/// layout of the shard), `part_csv` (the part file's text, for `merge_sweep` or `tamp reach
/// --merge`), `seconds`, `threads`.
#[pyfunction]
#[pyo3(signature = (cell = None, *, x, y, bar = None, cycle_time = None, shard = None))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    cell: Option<&Bound<'py, PyAny>>,
    x: (f64, f64, f64),
    y: (f64, f64, f64),
    bar: Option<i64>,
    cycle_time: Option<&str>,
    shard: Option<(i64, i64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let cell = cell_arg(py, cell)?;
    cell.validate().map_err(|e| errors::cell_error(py, &e))?;
    let bar = match bar {
        None => None,
        Some(b @ 1..=3) => Some(b as u8),
        Some(b) => return Err(reach_error(py, &api::ReachError::BarOutOfRange { bar: b })),
    };
    let shard = match shard {
        None => None,
        Some((k, n)) if k >= 1 && n >= k => Some((k as u64, n as u64)),
        Some((k, n)) => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "shard = ({k}, {n}): expected (k, n) with 1 ≤ k ≤ n, the k-th of n parts"
            )))
        }
    };
    let swept = py
        .allow_threads(|| api::sweep(&cell, x, y, bar, cycle_time, shard))
        .map_err(|f| match f {
            api::SweepFailure::Option(m) => pyo3::exceptions::PyValueError::new_err(m),
            api::SweepFailure::Reach(e) => reach_error(py, &e),
        })?;
    match swept {
        api::Sweep::Whole(s) => sweep_dict(py, &s),
        api::Sweep::Part(p) => part_dict(py, &p),
    }
}

/// Joins the part files of every shard of one sweep (their texts, in any order, e.g. the
/// `part_csv` of `sweep(..., shard=(k, n))` for k = 1 … n) into the whole sweep's dict, as
/// `sweep()` without a shard returns it: its `csv` and `svg` byte for byte the whole sweep's.
#[pyfunction]
fn merge_sweep<'py>(py: Python<'py>, parts: Vec<String>) -> PyResult<Bound<'py, PyDict>> {
    let named: Vec<(String, String)> = parts
        .into_iter()
        .enumerate()
        .map(|(i, t)| (format!("part {}", i + 1), t))
        .collect();
    let swept = py
        .allow_threads(|| api::merge_sweep(&named))
        .map_err(pyo3::exceptions::PyValueError::new_err)?;
    sweep_dict(py, &swept)
}

/// The `format_version` of the `trajectory.json` at `path` (ValueError naming the file when
/// it has none or is not JSON); this package writes `TRAJECTORY_FORMAT_VERSION`.
#[pyfunction]
fn trajectory_format_version(path: PathBuf) -> PyResult<u64> {
    let text = std::fs::read_to_string(&path).map_err(|e| {
        pyo3::exceptions::PyOSError::new_err(format!("cannot read {}: {e}", path.display()))
    })?;
    api::trajectory_format_version(&path.display().to_string(), &text)
        .map_err(pyo3::exceptions::PyValueError::new_err)
}

/// One shard's figures, one value per layout of the shard.
fn part_dict<'py>(
    py: Python<'py>,
    part: &planner::reach::SweepPart,
) -> PyResult<Bound<'py, PyDict>> {
    use numpy::IntoPyArray;
    let out = PyDict::new(py);
    let column = |f: &dyn Fn(&planner::reach::SweepPoint) -> f64| -> Vec<f64> {
        part.points.iter().map(|(_, p)| f(p)).collect()
    };
    let nan = f64::NAN;
    out.set_item("shard", (part.shard.index, part.shard.count))?;
    let index: Vec<i64> = part.points.iter().map(|(k, _)| *k as i64).collect();
    out.set_item("index", index.into_pyarray(py))?;
    let workable: Vec<bool> = part.points.iter().map(|(_, p)| p.workable).collect();
    out.set_item("workable", workable.into_pyarray(py))?;
    let margin = column(&|p| p.worst_limit_margin.unwrap_or(nan));
    out.set_item("worst_limit_margin", vector(py, margin))?;
    out.set_item(
        "cycle_time",
        vector(py, column(&|p| p.cycle_time.unwrap_or(nan))),
    )?;
    let moves: Vec<i64> = part
        .points
        .iter()
        .map(|(_, p)| p.moves.map_or(-1, |m| m as i64))
        .collect();
    out.set_item("moves", moves.into_pyarray(py))?;
    out.set_item("part_csv", part.to_csv())?;
    out.set_item("seconds", part.seconds)?;
    out.set_item("threads", rayon::current_num_threads())?;
    Ok(out)
}

/// A whole sweep's dict (see `sweep`).
fn sweep_dict<'py>(py: Python<'py>, swept: &api::Swept) -> PyResult<Bound<'py, PyDict>> {
    let (nx, ny) = (swept.xs.len(), swept.ys.len());
    let grid = |f: &dyn Fn(&planner::reach::SweepPoint) -> f64| {
        let v: Vec<f64> = swept.points.iter().map(f).collect();
        numpy::ndarray::Array2::from_shape_vec((ny, nx), v).expect("ny × nx points")
    };
    let out = PyDict::new(py);
    use numpy::IntoPyArray;
    out.set_item("x", vector(py, swept.xs.clone()))?;
    out.set_item("y", vector(py, swept.ys.clone()))?;
    let workable = grid(&|p| if p.workable { 1.0 } else { 0.0 }).mapv(|v| v > 0.5);
    out.set_item("workable", workable.into_pyarray(py))?;
    let nan = f64::NAN;
    let margin = grid(&|p| p.worst_limit_margin.unwrap_or(nan));
    out.set_item("worst_limit_margin", margin.into_pyarray(py))?;
    let cycle = grid(&|p| p.cycle_time.unwrap_or(nan));
    out.set_item("cycle_time", cycle.into_pyarray(py))?;
    let moves = grid(&|p| p.moves.map_or(-1.0, |m| m as f64)).mapv(|v| v as i64);
    out.set_item("moves", moves.into_pyarray(py))?;
    let reasons: Vec<Vec<Option<String>>> = swept
        .points
        .chunks(nx.max(1))
        .map(|row| {
            row.iter()
                .map(|p| p.reason.as_ref().map(|r| r.text().to_owned()))
                .collect()
        })
        .collect();
    out.set_item("reason", reasons)?;
    out.set_item("csv", &swept.csv)?;
    out.set_item("svg", &swept.svg)?;
    out.set_item("cycle_time_svg", &swept.cycle_time_svg)?;
    out.set_item("seconds", swept.seconds)?;
    out.set_item("threads", swept.threads)?;
    Ok(out)
}

/// Six values from one number or a sequence of six; `what` names them in errors.
fn six(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 6]> {
    if let Ok(v) = obj.extract::<f64>() {
        return Ok([v; 6]);
    }
    let v: Vec<f64> = obj.extract()?;
    <[f64; 6]>::try_from(v.as_slice()).map_err(|_| {
        kinematics_error(
            py,
            format!(
                "{what}: {} values given, expected 6 (one per joint)",
                v.len()
            ),
            json!({"field": what, "value": v.len(), "expected": "6 values"}),
        )
    })
}

/// Times joint waypoints within the robot's limits, as `tamp retime` does, samples every
/// `period` \[s\] and validates the samples. `waypoints`: (n, 6) \[rad\]; `limits`: a dict
/// with any of `max_velocity`, `max_acceleration`, `max_jerk` (one value or six; the built-in
/// Agilus's otherwise); `stops`: per waypoint whether the robot stops there. Returns a dict:
/// `time`, `positions`, `velocities`, `accelerations`, `jerks`, `duration`, `joint_names`,
/// `validation`. Raises `TimingError`.
#[pyfunction]
#[pyo3(signature = (waypoints, limits = None, *, stops = None, period = 0.004, limit_jerk = true, via_tolerance = 0.01))]
fn retime<'py>(
    py: Python<'py>,
    waypoints: Vec<Vec<f64>>,
    limits: Option<&Bound<'py, PyDict>>,
    stops: Option<Vec<bool>>,
    period: f64,
    limit_jerk: bool,
    via_tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let mut path = Vec::with_capacity(waypoints.len());
    for (i, w) in waypoints.iter().enumerate() {
        path.push(<[f64; 6]>::try_from(w.as_slice()).map_err(|_| {
            timing_error(
                py,
                format!("waypoint {i} has {} joint values, the robot has 6", w.len()),
            )
        })?);
    }
    let mut l = api::RetimeLimits::default();
    if let Some(d) = limits {
        for (key, value) in d.iter() {
            let key: String = key.extract()?;
            let v = Some(six(py, &value, &key)?);
            match key.as_str() {
                "max_velocity" => l.max_velocity = v,
                "max_acceleration" => l.max_acceleration = v,
                "max_jerk" => l.max_jerk = v,
                _ => {
                    return Err(timing_error(py, format!(
                        "limits: unknown key {key:?}, expected max_velocity, max_acceleration or max_jerk"
                    )))
                }
            }
        }
    }
    let r = py
        .allow_threads(|| api::retime(path, stops, &l, period, limit_jerk, via_tolerance))
        .map_err(|m| timing_error(py, m))?;
    let out = PyDict::new(py);
    let s = &r.samples;
    out.set_item("time", vector(py, s.iter().map(|p| p.time).collect()))?;
    out.set_item("positions", table(py, s.iter().map(|p| p.positions), |v| v))?;
    out.set_item(
        "velocities",
        table(py, s.iter().map(|p| p.velocities), |v| v),
    )?;
    out.set_item(
        "accelerations",
        table(py, s.iter().map(|p| p.accelerations), |v| v),
    )?;
    out.set_item("jerks", table(py, s.iter().map(|p| p.jerks), |v| v))?;
    out.set_item("duration", r.duration)?;
    out.set_item("joint_names", r.joint_names)?;
    out.set_item("validation", to_py(py, &r.validation)?)?;
    Ok(out)
}

fn robot_of(py: Python<'_>, cell: Option<&Bound<'_, PyAny>>) -> PyResult<robots::Robot> {
    let cell = match cell {
        Some(c) => Some(cell_arg(py, Some(c))?),
        None => None,
    };
    api::robot(cell.as_ref()).map_err(|e| errors::plan_error(py, &e))
}

/// Forward kinematics: the TCP pose of joint values `q` \[rad\] (six). The built-in Agilus
/// with tool0 as the TCP, or the robot and tool of `cell`. Returns a dict: `position` \[m\],
/// `quaternion_xyzw`, `matrix` (4 × 4), `kuka_xyzabc` \[mm, deg\]. Raises `KinematicsError`
/// for values outside the joint limits.
#[pyfunction]
#[pyo3(signature = (q, cell = None))]
fn fk<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    cell: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let q = six(py, q, "q")?;
    let robot = robot_of(py, cell)?;
    let (tcp, xyzabc) = api::fk(&robot, &q).map_err(|m| {
        kinematics_error(
            py,
            m,
            json!({"field": "q", "value": q.to_vec(), "expected": "within the joint limits"}),
        )
    })?;
    let out = PyDict::new(py);
    let t = tcp.translation.vector;
    let r = tcp.rotation.coords;
    out.set_item("position", vector(py, vec![t.x, t.y, t.z]))?;
    out.set_item("quaternion_xyzw", vector(py, vec![r.x, r.y, r.z, r.w]))?;
    let m = tcp.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|i| (0..4).map(|j| m[(i, j)]).collect())
        .collect();
    out.set_item("matrix", numpy::PyArray2::from_vec2(py, &rows)?)?;
    out.set_item("kuka_xyzabc", vector(py, xyzabc.to_vec()))?;
    Ok(out)
}

/// A pose from a 4 × 4 homogeneous matrix, or 7 values `[x, y, z, qx, qy, qz, qw]`.
fn pose_arg(py: Python<'_>, pose: &Bound<'_, PyAny>) -> PyResult<Isometry3<f64>> {
    let bad = |m: &str| {
        kinematics_error(
            py,
            m.to_owned(),
            json!({"field": "pose", "expected": "a 4 × 4 matrix or [x, y, z, qx, qy, qz, qw]"}),
        )
    };
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if let Ok(a) = pose.extract::<Vec<f64>>() {
        if a.len() != 7 || !finite(&a) {
            return Err(bad("pose: expected 7 finite values or a 4 × 4 matrix"));
        }
        let q = nalgebra::Quaternion::new(a[6], a[3], a[4], a[5]);
        if q.norm() < 1e-9 {
            return Err(bad("pose: the quaternion is zero"));
        }
        return Ok(Isometry3::from_parts(
            Translation3::new(a[0], a[1], a[2]),
            UnitQuaternion::from_quaternion(q),
        ));
    }
    let m: Vec<Vec<f64>> = pose.extract().map_err(|_| bad("pose: expected numbers"))?;
    if m.len() != 4 || m.iter().any(|r| r.len() != 4 || !finite(r)) {
        return Err(bad("pose: expected a 4 × 4 matrix of finite values"));
    }
    let r = Matrix3::from_fn(|i, j| m[i][j]);
    let orth = (r.transpose() * r - Matrix3::identity()).norm();
    if orth > 1e-6 || (r.determinant() - 1.0).abs() > 1e-6 {
        return Err(bad("pose: the 3 × 3 part is not a rotation"));
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(m[0][3], m[1][3], m[2][3]),
        rot,
    ))
}

/// Inverse kinematics: every joint solution \[rad\] of a TCP pose (a 4 × 4 matrix or
/// `[x, y, z, qx, qy, qz, qw]`, metres) within the joint limits, shape (k, 6), nearest `near`
/// first when given. The built-in Agilus with tool0 as the TCP, or the robot and tool of
/// `cell`. Raises `KinematicsError` with `reason` when the pose is out of reach.
#[pyfunction]
#[pyo3(signature = (pose, near = None, cell = None))]
fn ik<'py>(
    py: Python<'py>,
    pose: &Bound<'py, PyAny>,
    near: Option<&Bound<'py, PyAny>>,
    cell: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let tcp = pose_arg(py, pose)?;
    let near = near.map(|n| six(py, n, "near")).transpose()?;
    let robot = robot_of(py, cell)?;
    let all = api::ik(&robot, &tcp, near.as_ref());
    if all.solutions.is_empty() {
        let why = all
            .unreachable
            .map(|u| serde_json::to_value(u).unwrap_or_default())
            .unwrap_or_default();
        return Err(kinematics_error(
            py,
            format!("the pose is out of reach: {why}"),
            json!({"field": "pose", "reason": why, "expected": "a pose within the robot's reach and joint limits"}),
        ));
    }
    Ok(table(py, all.solutions.iter().map(|s| s.joints), |v| v))
}

/// The native module `tamp._tamp` (re-exported by the package `tamp`).
#[pymodule]
fn _tamp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<cell::PyCell>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(reach, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(merge_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory_format_version, m)?)?;
    m.add("TRAJECTORY_FORMAT_VERSION", api::TRAJECTORY_FORMAT_VERSION)?;
    m.add_function(wrap_pyfunction!(retime, m)?)?;
    m.add_function(wrap_pyfunction!(fk, m)?)?;
    m.add_function(wrap_pyfunction!(ik, m)?)?;
    errors::register(m)?;
    Ok(())
}

//! The plan report: one self-contained `report.html` (no network; script, style and data inline)
//! with the summary, the task sequence, SVG plots of every joint's position, velocity,
//! acceleration and jerk against time with the limits drawn, a table of each joint's peaks
//! against its limits, and a 3D view that replays the trajectory (play, pause, time slider; the
//! discs ride with the gripper).
//!
//! Plots are thinned to at most [`ReportOptions::max_plot_points`] points each, keeping in every
//! bucket of samples its first, last, lowest and highest: the drawn peaks are the samples' peaks.
//!
//! The page needs no kinematics: the pose of every robot frame is computed here, in Rust, at a
//! subsampled rate ([`ReportOptions::frame_period`]), and the page only multiplies matrices and
//! draws flat-shaded polygons on a 2D canvas (no WebGL, so it works headless without a GPU).
//!
//! ```
//! use planner::report::{ReportInput, ReportOptions};
//! let robot = robots::Robot::agilus();
//! let q0 = [0.0, -1.5, 1.5, 0.0, 1.0, 0.0];
//! let samples: Vec<_> = (0..=50)
//!     .map(|i| planner::report::Sample {
//!         time: 0.02 * i as f64,
//!         positions: [0.02 * i as f64, -1.5, 1.5, 0.0, 1.0, 0.0],
//!         velocities: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
//!         accelerations: [0.0; 6],
//!         jerks: [0.0; 6],
//!     })
//!     .collect();
//! let input = ReportInput::new("demo", &robot, samples, &ReportOptions::default());
//! let html = planner::report::render(&input);
//! assert!(html.starts_with("<!DOCTYPE html>"));
//! assert!(!html.contains("http://") && !html.contains("https://"));
//! # let _ = q0;
//! ```
//! Loaded with the hash `#selftest`, the page checks itself (no script errors, the slider moves
//! the robot, the canvas is not blank) and writes its verdict into the element `#selftest`.

mod from_plan;
mod peaks;
mod plots;
mod summary;
mod timings;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3};
use robots::{JointLimits, Primitive, Robot};
use serde::Serialize;

pub use from_plan::{from_plan, from_trajectory_json, TrajectoryFile};
pub use timings::{StageMs, Timings, TimingsError, TIMINGS_FORMAT, TIMINGS_VERSION};

pub use kinematics::Joints;
/// A trajectory sample: the one type of [`motion::sample`].
pub use motion::sample::Sample;

const SCRIPT: &str = include_str!("report.js");
const STYLE: &str = include_str!("report.css");

/// Options of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// Period at which robot frame poses are computed for the 3D view \[s\].
    pub frame_period: f64,
    /// Most points drawn per plot line (samples are thinned to this many, keeping each
    /// bucket's extremes; at least 8).
    pub max_plot_points: usize,
    /// Most replay poses: a longer trajectory is replayed at a longer period than
    /// `frame_period` (its duration over `max_frames − 1`), so that the page stays small
    /// enough to open quickly (each pose is about 0.6 kB of the page; at least 2).
    pub max_frames: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            frame_period: 0.025,
            max_plot_points: 1200,
            max_frames: 8000,
        }
    }
}

impl ReportOptions {
    /// The period the replay poses are computed at for a trajectory of `duration` seconds:
    /// `frame_period`, or longer so that there are at most `max_frames` of them.
    pub fn period_for(&self, duration: f64) -> f64 {
        let period = if self.frame_period.is_finite() && self.frame_period > 0.0 {
            self.frame_period
        } else {
            ReportOptions::default().frame_period
        };
        let most = self.max_frames.max(2) - 1;
        if duration.is_finite() && duration / period > most as f64 {
            duration / most as f64
        } else {
            period
        }
    }
}

/// Where the plotted jerks come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JerkSource {
    /// The jerks the trajectory reports with its samples.
    #[default]
    Reported,
    /// The trajectory reports none: the finite differences of its accelerations between
    /// consecutive samples (the first sample takes the first difference).
    Differenced,
}

/// A moment worth marking on the plots (a pick, a place).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportEvent {
    /// When \[s\].
    pub time: f64,
    /// What, e.g. `pick disc 1 at bar 1`.
    pub label: String,
}

/// A shape the 3D view can draw, centred on its pose (cylinder axis along z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ReportShape {
    /// A box \[m\].
    Box {
        /// Half sizes along x, y, z \[m\].
        half: [f64; 3],
    },
    /// A cylinder, or a ring when `inner_radius` is given \[m\].
    Cylinder {
        /// Outer radius \[m\].
        radius: f64,
        /// Half the height \[m\].
        half_height: f64,
        /// Radius of the hole \[m\].
        #[serde(skip_serializing_if = "Option::is_none")]
        inner_radius: Option<f64>,
    },
    /// A capsule around the segment a–b \[m\].
    Capsule {
        /// One end \[m\].
        a: [f64; 3],
        /// The other end \[m\].
        b: [f64; 3],
        /// Radius \[m\].
        radius: f64,
    },
    /// A ball \[m\].
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
}

impl From<Primitive> for ReportShape {
    fn from(p: Primitive) -> Self {
        let pt = |p: Point3<f64>| [p.x, p.y, p.z];
        match p {
            Primitive::Capsule { a, b, radius } => ReportShape::Capsule {
                a: pt(a),
                b: pt(b),
                radius,
            },
            Primitive::Cuboid { half_extents: h } => ReportShape::Box {
                half: [h.x, h.y, h.z],
            },
            Primitive::Cylinder {
                half_height,
                radius,
            } => ReportShape::Cylinder {
                radius,
                half_height,
                inner_radius: None,
            },
            Primitive::Sphere { radius } => ReportShape::Sphere { radius },
        }
    }
}

/// A shape placed in its owner's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedShape {
    /// Pose in the owner's frame.
    pub pose: Isometry3<f64>,
    /// The shape.
    pub shape: ReportShape,
}

/// A body of the robot: shapes fixed in one chain frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotBody {
    /// Name (`link_3`, `gripper_body`, …).
    pub name: String,
    /// Index of its frame in [`ReportInput::frame_names`].
    pub frame: usize,
    /// Its shapes.
    pub shapes: Vec<PlacedShape>,
}

/// A fixed object of the cell (table, bar).
#[derive(Debug, Clone, PartialEq)]
pub struct StaticBody {
    /// Name.
    pub name: String,
    /// Shape and pose in the robot base frame.
    pub shape: PlacedShape,
}

/// Where a disc is during one interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscSpan {
    /// Start \[s\].
    pub from: f64,
    /// End \[s\].
    pub to: f64,
    /// True while carried: `pose` is then in the tool0 frame.
    pub carried: bool,
    /// Pose in the base frame, or in tool0 while carried.
    pub pose: Isometry3<f64>,
}

/// A disc and its poses over time.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscTrack {
    /// Name (`disc_1` …).
    pub name: String,
    /// Its number (1 = smallest).
    pub disc: usize,
    /// Its shape.
    pub shape: ReportShape,
    /// Its poses, in time order.
    pub spans: Vec<DiscSpan>,
}

/// A reduced-speed zone of the cell, drawn as a wire box in the 3D view.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneBox {
    /// Its name.
    pub name: String,
    /// The corner with the smallest coordinates, base frame \[m\].
    pub min: [f64; 3],
    /// The corner with the largest coordinates, base frame \[m\].
    pub max: [f64; 3],
    /// The TCP's top speed inside [m/s].
    pub max_speed: f64,
}

/// The robot's frame poses at one moment.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSet {
    /// When \[s\].
    pub time: f64,
    /// The pose of every frame of [`ReportInput::frame_names`] in the base frame.
    pub poses: Vec<Isometry3<f64>>,
}

/// Everything the report shows. Build it with [`ReportInput::new`] (robot and samples), then
/// fill in what you have; or from a plan with [`from_plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReportInput {
    /// Title of the page.
    pub title: String,
    /// Summary figures as (name, value) rows, in order.
    pub summary: Vec<(String, String)>,
    /// The task sequence, one line per move.
    pub task_sequence: Vec<String>,
    /// Joint names, in order.
    pub joint_names: Vec<String>,
    /// The trajectory samples, in time order.
    pub samples: Vec<Sample>,
    /// Where [`Sample::jerks`] come from (said on the jerk plots).
    pub jerk_source: JerkSource,
    /// The joint limits drawn on the plots.
    pub limits: JointLimits,
    /// Most points drawn per plot line ([`ReportOptions::max_plot_points`]).
    pub max_plot_points: usize,
    /// Gripper events.
    pub events: Vec<ReportEvent>,
    /// Names of the robot's frames (chain order).
    pub frame_names: Vec<String>,
    /// Index of tool0 in `frame_names` (discs ride on it).
    pub tool_frame: usize,
    /// Robot links and the gripper.
    pub bodies: Vec<RobotBody>,
    /// Frame poses over time, at [`ReportOptions::frame_period`].
    pub frames: Vec<FrameSet>,
    /// The fixed objects.
    pub statics: Vec<StaticBody>,
    /// The discs.
    pub discs: Vec<DiscTrack>,
    /// Reduced-speed zones.
    pub zones: Vec<ZoneBox>,
    /// Per sample, the TCP's position \[m\] and speed [m/s] (from the Jacobian and the joint
    /// velocities).
    pub tcp: Vec<([f64; 3], f64)>,
    /// Labels drawn above places in the 3D view (text, base-frame point \[m\]): a stacking
    /// cell's places by name. Empty: the bars (`bar_N` statics) are numbered.
    pub place_labels: Vec<(String, [f64; 3])>,
    /// The planning time per stage, when it was recorded (`tamp plan --timings`); the page
    /// says how to record it otherwise.
    pub timings: Option<Timings>,
}

impl ReportInput {
    /// A report of `samples` for `robot`: its links and its gripper (open at its widest), its
    /// frame poses computed at `options.frame_period`; no scene, summary or events yet.
    pub fn new(
        title: &str,
        robot: &Robot,
        samples: Vec<Sample>,
        options: &ReportOptions,
    ) -> ReportInput {
        let frame_names = robot.chain.frame_names().to_vec();
        let tool_frame = frame_names.len().saturating_sub(1);
        let mut bodies: Vec<RobotBody> = robot
            .links
            .iter()
            .map(|l| RobotBody {
                name: l.link.clone(),
                frame: l.frame,
                shapes: l
                    .shapes
                    .iter()
                    .map(|s| PlacedShape {
                        pose: s.pose,
                        shape: s.primitive.into(),
                    })
                    .collect(),
            })
            .collect();
        let gripper = robot.tool.gripper;
        for (name, s) in robots::GRIPPER_PARTS
            .iter()
            .zip(gripper.shapes(gripper.max_opening))
        {
            bodies.push(RobotBody {
                name: (*name).to_owned(),
                frame: tool_frame,
                shapes: vec![PlacedShape {
                    pose: s.pose,
                    shape: s.primitive.into(),
                }],
            });
        }
        let duration = samples.last().map_or(0.0, |s| s.time);
        let frames = frames_at(robot, &samples, options.period_for(duration));
        let mut jac = nalgebra::Matrix6xX::zeros(robot.chain.dof());
        let tcp = samples
            .iter()
            .map(|s| {
                let (p, v) = motion::zone::tcp_motion(robot, &s.positions, &s.velocities, &mut jac);
                ([p.x, p.y, p.z], v.norm())
            })
            .collect();
        ReportInput {
            title: title.to_owned(),
            summary: Vec::new(),
            task_sequence: Vec::new(),
            joint_names: robot.chain.joint_names().to_vec(),
            samples,
            jerk_source: JerkSource::Reported,
            limits: robot.limits,
            max_plot_points: options.max_plot_points,
            events: Vec::new(),
            frame_names,
            tool_frame,
            bodies,
            frames,
            statics: Vec::new(),
            discs: Vec::new(),
            zones: Vec::new(),
            tcp,
            place_labels: Vec::new(),
            timings: None,
        }
    }

    /// The name of joint `joint` (0-based), `A1` … when the input names none.
    pub fn joint_name(&self, joint: usize) -> String {
        self.joint_names
            .get(joint)
            .cloned()
            .unwrap_or_else(|| format!("A{}", joint + 1))
    }

    /// Duration of the trajectory \[s\] (time of the last sample).
    pub fn duration(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.time)
    }
}

/// The robot's frame poses every `period` seconds along `samples` (the sample at or just before
/// each moment; the last sample always included).
pub fn frames_at(robot: &Robot, samples: &[Sample], period: f64) -> Vec<FrameSet> {
    let mut out = Vec::new();
    let Some(last) = samples.last() else {
        return out;
    };
    let period = if period.is_finite() && period > 0.0 {
        period
    } else {
        ReportOptions::default().frame_period
    };
    let mut k = 0usize;
    let mut buf = Vec::new();
    let mut i = 0usize;
    loop {
        let t = (k as f64 * period).min(last.time);
        while i + 1 < samples.len() && samples[i + 1].time <= t + 1e-12 {
            i += 1;
        }
        robot.frames(&samples[i].positions, &mut buf);
        out.push(FrameSet {
            time: t,
            poses: buf.clone(),
        });
        if t >= last.time {
            break;
        }
        k += 1;
    }
    out
}

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The file could not be written.
    #[error("cannot write report {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: crate::export::file::FileError,
    },
    /// The trajectory has no sample.
    #[error("the trajectory has no sample: nothing to report")]
    Empty,
}

/// Renders the report and writes it to `path`.
///
/// # Errors
/// [`ReportError::Empty`] without samples, [`ReportError::Write`] when the file cannot be written
/// (it is written whole or not at all: [`crate::export::file::write`]).
pub fn write(path: &Path, input: &ReportInput) -> Result<(), ReportError> {
    if input.samples.is_empty() {
        return Err(ReportError::Empty);
    }
    crate::export::file::write(path, render(input).as_bytes()).map_err(|source| {
        ReportError::Write {
            path: path.to_owned(),
            source,
        }
    })
}

/// Rounds to 1e-6 for the embedded data (µm, µrad).
fn r6(x: f64) -> f64 {
    let r = (x * 1e6).round() / 1e6;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// A pose as 12 numbers: the 3 × 4 upper part of its matrix, row-major (rounded to 1e-6).
fn m34(p: &Isometry3<f64>) -> [f64; 12] {
    let m = p.to_homogeneous();
    let mut out = [0.0; 12];
    for r in 0..3 {
        for c in 0..4 {
            out[4 * r + c] = r6(m[(r, c)]);
        }
    }
    out
}

/// Rounds to 1 / `per_unit`, without a negative zero.
fn round_to(x: f64, per_unit: f64) -> f64 {
    let r = (x * per_unit).round() / per_unit;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// A replay pose as [`m34`] but coarser, for the page's size: the rotation to 1e-4, the
/// position to 10 µm (below a pixel of the view at any zoom it allows).
fn m34_replay(p: &Isometry3<f64>) -> [f64; 12] {
    let mut out = m34(p);
    for (i, x) in out.iter_mut().enumerate() {
        *x = if i % 4 == 3 {
            round_to(*x, 1e5)
        } else {
            round_to(*x, 1e4)
        };
    }
    out
}

fn shape_json(s: &ReportShape) -> serde_json::Value {
    let mut v = serde_json::to_value(s).unwrap_or_default();
    if let Some(obj) = v.as_object_mut() {
        for (_, x) in obj.iter_mut() {
            if let Some(f) = x.as_f64() {
                *x = serde_json::json!(r6(f));
            }
        }
    }
    v
}

fn placed_json(p: &PlacedShape) -> serde_json::Value {
    let mut v = shape_json(&p.shape);
    v["pose"] = serde_json::json!(m34(&p.pose));
    v
}

/// The TCP's position at every replay frame (the sample at or before it) \[m\].
fn tcp_at_frames(input: &ReportInput) -> Vec<[f64; 3]> {
    let mut i = 0usize;
    input
        .frames
        .iter()
        .filter_map(|f| {
            while i + 1 < input.samples.len() && input.samples[i + 1].time <= f.time + 1e-12 {
                i += 1;
            }
            input.tcp.get(i).map(|(p, _)| p.map(r6))
        })
        .collect()
}

/// The labels above the places: [`ReportInput::place_labels`], or else the number of each bar
/// (`bar_N`), placed 3 cm above its top, base frame \[m\].
fn bar_labels(input: &ReportInput) -> Vec<serde_json::Value> {
    if !input.place_labels.is_empty() {
        return input
            .place_labels
            .iter()
            .map(|(label, p)| serde_json::json!({"label": label, "at": p.map(r6)}))
            .collect();
    }
    input
        .statics
        .iter()
        .filter_map(|s| {
            let n = s.name.strip_prefix("bar_")?;
            let up = match s.shape.shape {
                ReportShape::Cylinder { half_height, .. } => half_height,
                ReportShape::Box { half } => half[2],
                _ => 0.0,
            };
            let p = s.shape.pose * Point3::new(0.0, 0.0, up + 0.03);
            Some(serde_json::json!({"label": n, "at": [r6(p.x), r6(p.y), r6(p.z)]}))
        })
        .collect()
}

/// The data the page's script reads, as JSON.
fn scene_json(input: &ReportInput) -> String {
    use serde_json::json;
    let bodies: Vec<_> = input
        .bodies
        .iter()
        .map(|b| {
            json!({
                "name": b.name,
                "frame": b.frame,
                "shapes": b.shapes.iter().map(placed_json).collect::<Vec<_>>(),
            })
        })
        .collect();
    let statics: Vec<_> = input
        .statics
        .iter()
        .map(|s| json!({"name": s.name, "shape": placed_json(&s.shape)}))
        .collect();
    let discs: Vec<_> = input
        .discs
        .iter()
        .map(|d| {
            json!({
                "name": d.name,
                "disc": d.disc,
                "shape": shape_json(&d.shape),
                "spans": d.spans.iter().map(|s| json!({
                    "from": r6(s.from), "to": r6(s.to), "carried": s.carried, "pose": m34(&s.pose)
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let times: Vec<f64> = input.frames.iter().map(|f| r6(f.time)).collect();
    // the poses of the frames something is drawn in (the others null, to keep the page small)
    let drawn: Vec<bool> = (0..input.frame_names.len())
        .map(|k| k == input.tool_frame || input.bodies.iter().any(|b| b.frame == k))
        .collect();
    let poses: Vec<Vec<Option<[f64; 12]>>> = input
        .frames
        .iter()
        .map(|f| {
            f.poses
                .iter()
                .enumerate()
                .map(|(k, p)| drawn.get(k).copied().unwrap_or(true).then(|| m34_replay(p)))
                .collect()
        })
        .collect();
    let v = json!({
        "duration": r6(input.duration()),
        "frame_names": input.frame_names,
        "tool_frame": input.tool_frame,
        "bodies": bodies,
        "statics": statics,
        "discs": discs,
        "zones": input.zones.iter().map(|z| json!({
            "name": z.name, "min": z.min, "max": z.max, "max_speed": z.max_speed
        })).collect::<Vec<_>>(),
        "times": times,
        "poses": poses,
        "tcp": tcp_at_frames(input),
        "bar_labels": bar_labels(input),
        "events": input.events.iter().map(|e| json!({"time": r6(e.time), "label": e.label})).collect::<Vec<_>>(),
    });
    // Never let the data close the script element.
    serde_json::to_string(&v)
        .unwrap_or_default()
        .replace("</", "<\\/")
}

/// Escapes text for HTML.
pub(crate) fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The whole page.
pub fn render(input: &ReportInput) -> String {
    let mut h = String::with_capacity(200_000 + 150 * input.frames.len() * 9);
    let title = esc(&input.title);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>\n{STYLE}</style>\n\
         <script>\nwindow.__errors = [];\n\
         window.addEventListener('error', function (e) {{ window.__errors.push(String(e.message || e)); }});\n\
         (function () {{ var ce = console.error; console.error = function () {{ window.__errors.push(Array.prototype.join.call(arguments, ' ')); ce.apply(console, arguments); }}; }})();\n\
         </script>\n</head>\n<body>\n<header><h1>{title}</h1></header>\n<main>\n"
    );
    // The 3D view first, so that a screenshot of the page's top shows the robot.
    h.push_str(
        "<section id=\"view\">\n<h2>Replay</h2>\n\
         <canvas id=\"scene\" width=\"900\" height=\"560\" aria-label=\"3D view of the cell\"></canvas>\n\
         <div class=\"controls\">\n<button id=\"play\" type=\"button\">Play</button>\n\
         <button id=\"pause\" type=\"button\">Pause</button>\n\
         <input id=\"slider\" type=\"range\" min=\"0\" max=\"0\" step=\"1\" value=\"0\" aria-label=\"time\">\n\
         <span id=\"clock\">0.000 s</span>\n</div>\n\
         <p>Now: <span id=\"event\">start</span></p>\n\
         <p class=\"hint\">Drag to orbit, wheel to zoom. Blue: the TCP's path (strong: done so far); ",
    );
    h.push_str(if input.place_labels.is_empty() {
        "the bars are numbered 1 … 3"
    } else {
        "the places are named"
    });
    h.push_str(
        "; the robot is drawn from the capsules and boxes the planner checks for \
         collisions.</p>\n</section>\n",
    );
    h.push_str("<section id=\"summary\">\n<h2>Summary</h2>\n<table>\n");
    for (k, v) in &input.summary {
        let _ = writeln!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
    }
    h.push_str("</table>\n</section>\n");
    h.push_str(&timings::render(input.timings.as_ref()));
    h.push_str("<section id=\"sequence\">\n<h2>Task sequence</h2>\n<ol>\n");
    for s in &input.task_sequence {
        let _ = writeln!(h, "<li>{}</li>", esc(s));
    }
    h.push_str(
        "</ol>\n</section>\n<section id=\"peaks\">\n<h2>Limit usage</h2>\n\
         <p class=\"hint\">In degrees; <em>show rad</em> above the plots switches this table and \
         the plots to rad.</p>\n",
    );
    h.push_str(&peaks::render(input));
    h.push_str(
        "</section>\n<section id=\"plots\">\n<h2>Joints against time</h2>\n\
         <div class=\"plot-controls\"><label><input type=\"checkbox\" id=\"units-rad\"> show rad \
         (degrees by default)</label><button id=\"zoom-reset\" type=\"button\">Whole time range</button>\
         <span id=\"range\"></span><span class=\"hint\">Wheel over a plot to zoom the time, drag to pan, \
         double-click to reset: every plot follows.</span></div>\n",
    );
    h.push_str(&plots::render(input));
    h.push_str("</section>\n</main>\n<pre id=\"selftest\"></pre>\n");
    let _ = write!(
        h,
        "<script id=\"data\" type=\"application/json\">{}</script>\n<script>\n{SCRIPT}</script>\n</body>\n</html>\n",
        scene_json(input)
    );
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn demo() -> ReportInput {
        let robot = Robot::agilus();
        let samples: Vec<_> = (0..=100)
            .map(|i| {
                let t = 0.01 * i as f64;
                Sample {
                    time: t,
                    positions: [t, -1.5, 1.5, 0.0, 1.0, 0.0],
                    velocities: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    accelerations: [0.0; 6],
                    jerks: [0.0; 6],
                }
            })
            .collect();
        ReportInput::new("demo <&>", &robot, samples, &ReportOptions::default())
    }

    #[test]
    fn frames_cover_the_whole_trajectory_at_the_period() {
        let input = demo();
        assert_eq!(input.frames.len(), 41); // 0, 0.025, …, 1.0
        assert_eq!(input.frames.last().unwrap().time, 1.0);
        let robot = Robot::agilus();
        let f = &input.frames[20];
        assert!((f.time - 0.5).abs() < 1e-12);
        let tool0 = robot.tool0_pose(&[0.5, -1.5, 1.5, 0.0, 1.0, 0.0]);
        let got = f.poses[input.tool_frame];
        assert!((got.translation.vector - tool0.translation.vector).norm() < 1e-9);
    }

    #[test]
    fn the_page_is_self_contained_and_escaped() {
        let html = render(&demo());
        assert!(html.contains("<title>demo &lt;&amp;&gt;</title>"));
        for banned in ["http://", "https://", "<link", "src=\""] {
            assert!(!html.contains(banned), "{banned}");
        }
        // One </script> per script element: the data cannot close its element early.
        assert_eq!(html.matches("</script>").count(), 3);
        assert!(html.contains("id=\"slider\""));
        assert_eq!(
            html.matches("<svg").count(),
            25,
            "6 joints × 4 quantities, and the TCP speed"
        );
        assert_eq!(html.matches("data-quantity=\"tcp-speed\"").count(), 1);
        for q in ["position", "velocity", "acceleration", "jerk"] {
            let svgs = html
                .matches(&format!("data-quantity=\"{q}\" data-y-min"))
                .count();
            assert_eq!(svgs, 6, "{q} plots");
            let cells = html
                .matches(&format!("<td data-joint=\"5\" data-quantity=\"{q}\""))
                .count();
            assert_eq!(cells, 1, "{q} in the limit table");
        }
        assert!(html.contains("a6 jerk [rad/s³]</tspan>"));
    }

    #[test]
    fn a_long_trajectory_is_replayed_at_most_max_frames_poses() {
        let o = ReportOptions::default();
        assert_eq!(o.period_for(18.6), 0.025);
        assert_eq!(o.period_for(0.0), 0.025);
        let p = o.period_for(664.0);
        assert!((p - 664.0 / 7999.0).abs() < 1e-12, "{p}");
        let robot = Robot::agilus();
        let samples: Vec<_> = (0..=4000)
            .map(|i| Sample {
                time: 0.1 * i as f64,
                positions: [0.0, -1.5, 1.5, 0.0, 1.0, 0.0],
                velocities: [0.0; 6],
                accelerations: [0.0; 6],
                jerks: [0.0; 6],
            })
            .collect();
        let options = ReportOptions {
            max_frames: 100,
            ..ReportOptions::default()
        };
        let input = ReportInput::new("long", &robot, samples, &options);
        assert_eq!(input.frames.len(), 100);
        assert_eq!(input.frames.last().unwrap().time, 400.0);
    }

    #[test]
    fn same_input_same_bytes() {
        assert_eq!(render(&demo()), render(&demo()));
    }

    #[test]
    fn the_data_parses_and_names_every_frame() {
        let input = demo();
        let json = scene_json(&input);
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(v["poses"].as_array().unwrap().len(), input.frames.len());
        assert_eq!(v["poses"][0].as_array().unwrap().len(), 9);
        // the flange carries nothing drawn: null; tool0 (the gripper, the discs) a pose
        let flange = input
            .frame_names
            .iter()
            .position(|n| n == "flange")
            .unwrap();
        assert!(v["poses"][3][flange].is_null());
        assert_eq!(
            v["poses"][3][input.tool_frame].as_array().unwrap().len(),
            12
        );
        // rounded to 1e-4 (rotation) and 10 µm (position), within that of the exact pose
        let exact = m34(&input.frames[3].poses[input.tool_frame]);
        for (i, x) in v["poses"][3][input.tool_frame]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            let tol = if i % 4 == 3 { 5.1e-6 } else { 5.1e-5 };
            assert!((x.as_f64().unwrap() - exact[i]).abs() <= tol, "{i}");
        }
        assert_eq!(v["bodies"].as_array().unwrap().len(), input.bodies.len());
        assert!(input.bodies.iter().any(|b| b.name == "gripper_body"));
    }
}

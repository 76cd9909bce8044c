//! Building a [`ReportInput`] from a plan: from the exporters' [`PlanOutput`] or from a
//! `trajectory.json` file (one path: the plan goes through the same JSON the file holds).

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion};
use robots::Robot;
use serde::Deserialize;

use super::{
    DiscSpan, DiscTrack, JerkSource, PlacedShape, ReportEvent, ReportInput, ReportOptions,
    ReportShape, RobotBody, Sample, StaticBody,
};
use crate::cell::Cell;
use crate::export::json::ReadSamples;
use crate::export::PlanOutput;

/// A gripper event as `trajectory.json` stores it.
#[derive(Debug, Clone, Deserialize)]
pub struct FileEvent {
    /// When \[s\].
    pub time: f64,
    /// `pick` or `place`.
    pub kind: String,
    /// The disc.
    pub disc: usize,
    /// The bar.
    pub bar: u8,
}

/// A shape as `trajectory.json` stores it.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum FileGeometry {
    /// A box of full size \[m\].
    Box {
        /// Full size \[m\].
        size: [f64; 3],
    },
    /// A cylinder or ring \[m\].
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Height \[m\].
        height: f64,
        /// Hole radius \[m\].
        #[serde(default)]
        inner_radius: Option<f64>,
    },
}

impl From<FileGeometry> for ReportShape {
    fn from(g: FileGeometry) -> Self {
        match g {
            FileGeometry::Box { size } => ReportShape::Box {
                half: size.map(|s| s / 2.0),
            },
            FileGeometry::Cylinder {
                radius,
                height,
                inner_radius,
            } => ReportShape::Cylinder {
                radius,
                half_height: height / 2.0,
                inner_radius,
            },
        }
    }
}

/// A named object with a pose (row-major 4 × 4).
#[derive(Debug, Clone, Deserialize)]
pub struct FileObject {
    /// Name.
    pub name: String,
    /// Shape.
    #[serde(flatten)]
    pub geometry: FileGeometry,
    /// Pose.
    pub pose: [[f64; 4]; 4],
}

/// A disc's pose over one interval.
#[derive(Debug, Clone, Deserialize)]
pub struct FileDiscPose {
    /// Start \[s\].
    pub from: f64,
    /// End \[s\].
    pub to: f64,
    /// `tool0` while carried.
    #[serde(default)]
    pub attached_to: Option<String>,
    /// Pose (base frame, or tool0 while carried).
    pub pose: [[f64; 4]; 4],
}

/// A disc of the scene.
#[derive(Debug, Clone, Deserialize)]
pub struct FileDisc {
    /// Name.
    pub name: String,
    /// Its number.
    pub disc: usize,
    /// Shape.
    #[serde(flatten)]
    pub geometry: FileGeometry,
    /// Poses over time.
    pub poses: Vec<FileDiscPose>,
}

/// The scene of `trajectory.json`.
#[derive(Debug, Clone, Deserialize)]
pub struct FileScene {
    /// Fixed objects.
    #[serde(rename = "static")]
    pub static_objects: Vec<FileObject>,
    /// Discs.
    pub discs: Vec<FileDisc>,
    /// The gripper's shapes in tool0.
    #[serde(default)]
    pub tool: Vec<FileObject>,
}

/// The parts of `trajectory.json` the report reads.
#[derive(Debug, Clone, Deserialize)]
pub struct TrajectoryFile {
    /// The format version (absent from files written before it was given; see
    /// [`crate::export::json::FORMAT_VERSION`]).
    #[serde(default)]
    pub format_version: Option<u32>,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Samples (jerks may be absent from old files).
    pub points: ReadSamples,
    /// Gripper events.
    #[serde(default)]
    pub events: Vec<FileEvent>,
    /// The resolved cell.
    pub cell: Cell,
    /// The summary, shown as it is.
    #[serde(default)]
    pub summary: serde_json::Value,
    /// The scene.
    pub scene: FileScene,
}

fn iso(m: &[[f64; 4]; 4]) -> Isometry3<f64> {
    let r = Matrix3::new(
        m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
    );
    Isometry3::from_parts(
        Translation3::new(m[0][3], m[1][3], m[2][3]),
        UnitQuaternion::from_matrix(&r),
    )
}

/// A JSON value as a short text.
pub(super) fn text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() => format!("{}", (f * 1e6).round() / 1e6),
            _ => n.to_string(),
        },
        serde_json::Value::Array(a) => a.iter().map(text).collect::<Vec<_>>().join("; "),
        serde_json::Value::Object(o) => o
            .iter()
            .map(|(k, v)| format!("{k} {}", text(v)))
            .collect::<Vec<_>>()
            .join(", "),
        other => other.to_string(),
    }
}

/// The samples of `points` with their jerks: as they report them when every point does;
/// otherwise the finite differences of their accelerations between consecutive points, the
/// first point taking the first difference (zero where two points share a time, and for a lone
/// point).
fn with_jerks(points: &ReadSamples) -> (Vec<Sample>, JerkSource) {
    let mut samples = points.samples.clone();
    if points.jerks_reported {
        return (samples, JerkSource::Reported);
    }
    let difference = |a: &Sample, b: &Sample| {
        let dt = b.time - a.time;
        let mut j = [0.0; 6];
        if dt > 0.0 {
            for (k, j) in j.iter_mut().enumerate() {
                *j = (b.accelerations[k] - a.accelerations[k]) / dt;
            }
        }
        j
    };
    let p = &points.samples;
    for (i, s) in samples.iter_mut().enumerate() {
        s.jerks = match (i.checked_sub(1), p.get(1)) {
            (Some(prev), _) => difference(&p[prev], &p[i]),
            (None, Some(next)) => difference(&p[i], next),
            (None, None) => [0.0; 6],
        };
    }
    (samples, JerkSource::Differenced)
}

/// Builds the report from a parsed `trajectory.json`, for `robot` (see
/// [`crate::reach::robot_for_cell`]). Points without `jerks` get the finite differences of
/// their accelerations, said on the page ([`JerkSource::Differenced`]).
pub fn from_trajectory_json(
    file: &TrajectoryFile,
    robot: &Robot,
    options: &ReportOptions,
) -> ReportInput {
    let (samples, jerk_source) = with_jerks(&file.points);
    let c = &file.cell;
    let title = if c.is_stacking() {
        format!(
            "tamp plan: {} parts on {} places on the {}",
            c.parts.len(),
            c.places.len(),
            robot.name
        )
    } else {
        format!("tamp plan: {} discs on the {}", c.discs.count, robot.name)
    };
    let mut input = ReportInput::new(&title, robot, samples, options);
    input.jerk_source = jerk_source;
    if !file.joint_names.is_empty() {
        input.joint_names.clone_from(&file.joint_names);
    }
    input.summary = super::summary::rows(&file.summary);
    // the margins per quantity after the tightest limit (or after the cycle time and task)
    let at = input
        .summary
        .iter()
        .position(|r| r.0 == "Tightest joint limit")
        .map_or(input.summary.len().min(2), |i| i + 1);
    let margins = super::summary::margin_rows(&input);
    input.summary.splice(at..at, margins);
    (input.events, input.task_sequence) = events(file);
    add_scene(&mut input, file);
    input
}

/// The events labelled with parts and places (a stacking cell's by name, a Hanoi cell's discs
/// and bars by number), and the task sequence: each pick with the place that follows it.
fn events(file: &TrajectoryFile) -> (Vec<ReportEvent>, Vec<String>) {
    let c = &file.cell;
    let part = |d: usize| match c.is_stacking() {
        true => c.part_name(d),
        false => format!("disc {d}"),
    };
    let place = |b: u8| match c.is_stacking() {
        true => c.place_name(usize::from(b)),
        false => format!("bar {b}"),
    };
    let labels = file
        .events
        .iter()
        .map(|e| ReportEvent {
            time: e.time,
            label: format!("{} {} at {}", e.kind, part(e.disc), place(e.bar)),
        })
        .collect();
    // The task sequence: each pick with the place that follows it.
    let mut sequence = Vec::new();
    let mut pending: Option<&FileEvent> = None;
    for e in &file.events {
        match (e.kind.as_str(), pending) {
            ("pick", _) => pending = Some(e),
            ("place", Some(p)) if p.disc == e.disc => {
                sequence.push(format!(
                    "{} from {} to {} ({:.2} s – {:.2} s)",
                    part(e.disc),
                    place(p.bar),
                    place(e.bar),
                    p.time,
                    e.time
                ));
                pending = None;
            }
            _ => {}
        }
    }
    (labels, sequence)
}

/// The scene of the 3D view: the tool's bodies, a stacking cell's place labels, the speed
/// zones, the static objects and the discs' tracks.
fn add_scene(input: &mut ReportInput, file: &TrajectoryFile) {
    if !file.scene.tool.is_empty() {
        input
            .bodies
            .retain(|b| !robots::GRIPPER_PARTS.contains(&b.name.as_str()));
        for t in &file.scene.tool {
            input.bodies.push(RobotBody {
                name: t.name.clone(),
                frame: input.tool_frame,
                shapes: vec![PlacedShape {
                    pose: iso(&t.pose),
                    shape: t.geometry.into(),
                }],
            });
        }
    }
    let c = &file.cell;
    if c.is_stacking() {
        // each place named 3 cm above its peg's top, or above the place itself
        input.place_labels = c
            .places
            .iter()
            .map(|p| {
                let up = match p.kind {
                    crate::cell::PlaceShape::Peg => p.peg_height(),
                    _ => 0.0,
                };
                let [x, y, z] = p.position;
                (p.name.clone(), [x, y, z + up + 0.03])
            })
            .collect();
    }
    input.zones = file
        .cell
        .speed_zones
        .iter()
        .map(|z| {
            let zone = z.to_zone();
            super::ZoneBox {
                name: zone.name,
                min: zone.min.coords.into(),
                max: zone.max.coords.into(),
                max_speed: zone.max_speed,
            }
        })
        .collect();
    input.statics = file
        .scene
        .static_objects
        .iter()
        .map(|o| StaticBody {
            name: o.name.clone(),
            shape: PlacedShape {
                pose: iso(&o.pose),
                shape: o.geometry.into(),
            },
        })
        .collect();
    input.discs = file
        .scene
        .discs
        .iter()
        .map(|d| DiscTrack {
            name: d.name.clone(),
            disc: d.disc,
            shape: d.geometry.into(),
            spans: d
                .poses
                .iter()
                .map(|p| DiscSpan {
                    from: p.from,
                    to: p.to,
                    carried: p.attached_to.is_some(),
                    pose: iso(&p.pose),
                })
                .collect(),
        })
        .collect();
}

/// Builds the report of a plan, for `robot`.
///
/// # Errors
/// When the plan's own JSON cannot be read back (a bug of the exporter).
pub fn from_plan(
    plan: &PlanOutput,
    robot: &Robot,
    options: &ReportOptions,
) -> Result<ReportInput, serde_json::Error> {
    let file: TrajectoryFile = serde_json::from_str(&crate::export::json::render(plan))?;
    Ok(from_trajectory_json(&file, robot, options))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::tests::sample_plan;

    #[test]
    fn a_plan_becomes_a_report_with_its_sequence_scene_and_carried_disc() {
        let plan = sample_plan();
        let robot = crate::pipeline::robot_for(&plan.cell).unwrap();
        let input = from_plan(&plan, &robot, &ReportOptions::default()).unwrap();
        assert_eq!(input.samples.len(), plan.points.len());
        assert_eq!(
            input.task_sequence,
            ["disc 1 from bar 1 to bar 3 (0.20 s – 0.80 s)"]
        );
        assert_eq!(input.statics.len(), 1);
        assert_eq!(input.discs[0].spans.len(), 3);
        assert!(input.discs[0].spans[1].carried && !input.discs[0].spans[0].carried);
        assert!(input
            .summary
            .iter()
            .any(|(k, v)| k == "Cycle time" && v == "1.000 s"));
        let html = crate::report::render(&input);
        assert!(html.contains("disc 1 from bar 1 to bar 3"));
        assert!(input.zones.is_empty() && html.contains("\"zones\":[]"));
    }

    #[test]
    fn the_cells_speed_zones_are_in_the_scene() {
        let mut plan = sample_plan();
        plan.cell.speed_zones.push(crate::cell::SpeedZoneSpec {
            name: "window".into(),
            center: [0.6, 0.0, 0.2],
            size: [0.2, 0.1, 0.4],
            max_speed: 0.25,
        });
        let robot = crate::pipeline::robot_for(&plan.cell).unwrap();
        let input = from_plan(&plan, &robot, &ReportOptions::default()).unwrap();
        assert_eq!(input.zones.len(), 1);
        let z = &input.zones[0];
        assert_eq!((z.name.as_str(), z.max_speed), ("window", 0.25));
        for (i, (lo, hi)) in [(0.5, 0.7), (-0.05, 0.05), (0.0, 0.4)]
            .into_iter()
            .enumerate()
        {
            assert!(
                (z.min[i] - lo).abs() < 1e-12 && (z.max[i] - hi).abs() < 1e-12,
                "{z:?}"
            );
        }
        let html = crate::report::render(&input);
        assert!(
            html.contains("\"zones\":[{\"max\":[0.7"),
            "zones missing from the scene data"
        );
    }

    /// `sample_plan`'s JSON with accelerations a1 = t² (so Δa/Δt between samples is known), and
    /// its points' jerks replaced by `jerks(i)`, or removed.
    fn file_with(jerks: Option<fn(usize) -> f64>) -> TrajectoryFile {
        let plan = sample_plan();
        let mut v: serde_json::Value =
            serde_json::from_str(&crate::export::json::render(&plan)).unwrap();
        for (i, p) in v["points"].as_array_mut().unwrap().iter_mut().enumerate() {
            let t = p["time_from_start"].as_f64().unwrap();
            p["accelerations"][0] = serde_json::json!(t * t);
            let p = p.as_object_mut().unwrap();
            match jerks {
                Some(f) => {
                    p.insert("jerks".into(), serde_json::json!([f(i), 0, 0, 0, 0, -f(i)]));
                }
                None => {
                    p.remove("jerks");
                }
            }
        }
        serde_json::from_value(v).unwrap()
    }

    #[test]
    fn reported_jerks_are_plotted_as_they_are() {
        let file = file_with(Some(|i| 7.0 * i as f64));
        let robot = crate::pipeline::robot_for(&file.cell).unwrap();
        let input = from_trajectory_json(&file, &robot, &ReportOptions::default());
        assert_eq!(input.jerk_source, JerkSource::Reported);
        for (i, s) in input.samples.iter().enumerate() {
            assert_eq!(
                s.jerks,
                [7.0 * i as f64, 0.0, 0.0, 0.0, 0.0, -7.0 * i as f64]
            );
        }
        assert!(!crate::report::render(&input).contains("Δa/Δt"));
    }

    #[test]
    fn without_reported_jerks_the_accelerations_are_differenced_and_the_page_says_so() {
        let file = file_with(None);
        let robot = crate::pipeline::robot_for(&file.cell).unwrap();
        let input = from_trajectory_json(&file, &robot, &ReportOptions::default());
        assert_eq!(input.jerk_source, JerkSource::Differenced);
        let s = &input.samples;
        // a = t², samples 0.1 s apart: (t_i² − t_{i−1}²) / 0.1 = t_i + t_{i−1}.
        for i in 1..s.len() {
            let expected = s[i].time + s[i - 1].time;
            assert!(
                (s[i].jerks[0] - expected).abs() < 1e-6,
                "{i}: {:?}",
                s[i].jerks
            );
            assert_eq!(s[i].jerks[1..], [0.0; 5]);
        }
        assert!(
            (s[0].jerks[0] - s[1].jerks[0]).abs() < 1e-12,
            "the first takes the first"
        );
        let html = crate::report::render(&input);
        assert!(html.contains("jerk [rad/s³] (Δa/Δt)</tspan>"));
    }
}

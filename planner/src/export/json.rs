//! `trajectory.json`: its format version, joint names, points, events, the resolved cell, the
//! summary and the collision scene. One point per line; URDF joint values in rad. Every key is
//! documented in its JSON Schema, `schemas/trajectory.schema.json` ([`json_schema`]).

use serde::Serialize;

use super::{round9, Event, Joints, PlanOutput, Scene, Summary};
use crate::cell::Cell;

/// The version of the format of `trajectory.json`: raised whenever a key changes meaning or
/// goes away (a new key does not raise it).
pub const FORMAT_VERSION: u32 = 1;

/// One sample of the trajectory, in joint space (URDF joint values).
#[derive(Serialize, schemars::JsonSchema)]
struct JsonPoint {
    /// Joint positions, in `joint_names` order [rad].
    positions: Joints,
    /// Joint velocities [rad/s].
    velocities: Joints,
    /// Joint accelerations [rad/s²].
    accelerations: Joints,
    /// Joint jerks [rad/s³].
    jerks: Joints,
    /// Time from the start of the trajectory [s].
    time_from_start: f64,
}

/// `trajectory.json`, written by `tamp plan`: a timed joint trajectory (every sample checked
/// against the robot's limits and the cell's collision model), its gripper events, the cell
/// it was planned for, its figures and its collision scene. Floats are rounded to 1e-9.
#[derive(schemars::JsonSchema)]
#[schemars(title = "trajectory.json", deny_unknown_fields)]
#[allow(dead_code)] // describes the file that `render` writes by hand
struct TrajectoryFile {
    /// The version of this format (1): raised whenever a key changes meaning or goes away.
    #[schemars(extend("const" = FORMAT_VERSION))]
    format_version: u32,
    /// The joint names of the robot's URDF, in the order of every joint list.
    joint_names: Vec<String>,
    /// The samples, every `summary.sample_period` seconds, in time order.
    points: Vec<JsonPoint>,
    /// The gripper events, in time order.
    events: Vec<Event>,
    /// The resolved cell (every default filled in), as in a JSON layout file.
    cell: Cell,
    /// The figures of the plan.
    summary: Summary,
    /// The collision scene, for any other tool to rebuild the cell.
    scene: Scene,
}

/// The JSON Schema of `trajectory.json` (what `schemas/trajectory.schema.json` holds).
pub fn json_schema() -> String {
    let schema = schemars::schema_for!(TrajectoryFile);
    let mut text = serde_json::to_string_pretty(&schema).unwrap_or_default();
    // the doc comments escape brackets for rustdoc (`\[s\]`); the schema shows them plain
    text = text.replace("\\\\[", "[").replace("\\\\]", "]");
    text.push('\n');
    text
}

fn rounded(q: &Joints) -> Joints {
    q.map(round9)
}

fn compact<T: Serialize>(value: &T) -> String {
    // Serialising plain data (numbers, strings, lists) cannot fail.
    serde_json::to_string(value).unwrap_or_default()
}

fn pretty<T: Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value)
        .unwrap_or_default()
        .replace('\n', "\n  ")
}

/// The text of `trajectory.json`.
pub fn render(plan: &PlanOutput) -> String {
    let mut out = String::with_capacity(200 * plan.points.len() + 10_000);
    out.push_str("{\n  \"format_version\": ");
    out.push_str(&FORMAT_VERSION.to_string());
    out.push_str(",\n  \"joint_names\": ");
    out.push_str(&compact(&plan.joint_names));
    out.push_str(",\n  \"points\": [");
    for (i, p) in plan.points.iter().enumerate() {
        out.push_str(if i == 0 { "\n    " } else { ",\n    " });
        out.push_str(&compact(&JsonPoint {
            positions: rounded(&p.positions),
            velocities: rounded(&p.velocities),
            accelerations: rounded(&p.accelerations),
            jerks: rounded(&p.jerks),
            time_from_start: round9(p.time),
        }));
    }
    out.push_str("\n  ],\n  \"events\": [");
    for (i, e) in plan.events.iter().enumerate() {
        out.push_str(if i == 0 { "\n    " } else { ",\n    " });
        let mut e = *e;
        e.time = round9(e.time);
        out.push_str(&compact(&e));
    }
    out.push_str("\n  ],\n  \"cell\": ");
    out.push_str(&pretty(&plan.cell));
    out.push_str(",\n  \"summary\": ");
    out.push_str(&pretty(&plan.summary));
    out.push_str(",\n  \"scene\": ");
    out.push_str(&pretty(&plan.scene));
    out.push_str("\n}\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::tests::sample_plan;

    #[test]
    fn json_has_the_issue_shape() {
        let plan = sample_plan();
        let v: serde_json::Value = serde_json::from_str(&render(&plan)).unwrap();
        assert_eq!(v["format_version"], FORMAT_VERSION);
        assert_eq!(v["joint_names"].as_array().unwrap().len(), 6);
        let points = v["points"].as_array().unwrap();
        assert_eq!(points.len(), plan.points.len());
        assert_eq!(points[10]["time_from_start"], serde_json::json!(1.0));
        assert_eq!(points[0]["positions"][1], serde_json::json!(-1.5));
        assert_eq!(v["events"][0]["kind"], "pick");
        assert_eq!(v["events"][1]["bar"], 3);
        assert_eq!(v["summary"]["moves"], 1);
        // wall-clock figures stay out of the file: same plan, same bytes
        assert!(v["summary"].get("planning_time").is_none());
        assert!(v["summary"].get("stages").is_none());
        assert_eq!(v["scene"]["static"][0]["type"], "box");
        assert_eq!(v["scene"]["discs"][0]["inner_radius"], 0.011);
        assert_eq!(v["scene"]["discs"][0]["poses"][1]["attached_to"], "tool0");
        assert!(v["scene"]["discs"][0]["poses"][0]
            .get("attached_to")
            .is_none());
        let cell: crate::cell::Cell = serde_json::from_value(v["cell"].clone()).unwrap();
        assert_eq!(cell, plan.cell);
    }

    fn keys(v: &serde_json::Value) -> Vec<String> {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    }

    /// Every key the file has at the top, in a point, an event and the summary is documented
    /// in the committed schema, and the committed schema is the generated one.
    #[test]
    fn committed_schema_is_the_generated_one_and_documents_every_key() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../schemas/trajectory.schema.json");
        let generated = json_schema();
        if std::env::var_os("TAMP_UPDATE_SCHEMA").is_some() {
            std::fs::write(&path, &generated).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            committed, generated,
            "schemas/trajectory.schema.json is stale: rerun with TAMP_UPDATE_SCHEMA=1"
        );
        assert!(!committed.contains("\\\\["), "brackets are shown plain");
        let schema: serde_json::Value = serde_json::from_str(&committed).unwrap();
        let file: serde_json::Value = serde_json::from_str(&render(&sample_plan())).unwrap();
        let defs = &schema["$defs"];
        let documented = |def: &serde_json::Value, value: &serde_json::Value, what: &str| {
            let props = &def["properties"];
            let in_schema = keys(props);
            for k in keys(value) {
                assert!(in_schema.contains(&k), "{what}.{k} is in the schema");
            }
            for k in def["required"].as_array().unwrap() {
                assert!(
                    value.get(k.as_str().unwrap()).is_some(),
                    "{what}.{k} is written"
                );
            }
            for (k, p) in props.as_object().unwrap() {
                let has_doc = p.get("description").is_some()
                    || p.get("$ref").is_some()
                    || p.get("anyOf").is_some();
                assert!(has_doc, "{what}.{k} is documented");
            }
        };
        documented(&schema, &file, "top");
        documented(&defs["JsonPoint"], &file["points"][0], "point");
        documented(&defs["Event"], &file["events"][0], "event");
        documented(&defs["Summary"], &file["summary"], "summary");
        for def in [
            "Summary",
            "Scene",
            "LimitMargin",
            "LeastClearance",
            "ZoneSpeed",
            "SceneDisc",
            "DiscPose",
        ] {
            for (k, p) in defs[def]["properties"].as_object().unwrap() {
                assert!(
                    p.get("description").is_some(),
                    "{def}.{k} has a description"
                );
            }
        }
    }
}

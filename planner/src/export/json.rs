//! `trajectory.json`: its format version, joint names, points, events, the resolved cell, the
//! summary and the collision scene. One point per line; URDF joint values in rad. Every key is
//! documented in its JSON Schema, `schemas/trajectory.schema.json` ([`json_schema`]).

use serde::Serialize;

use super::{round9, Event, Joints, PlanOutput, Sample, Scene, Summary};
use crate::cell::Cell;

/// The version of the format of `trajectory.json`: raised whenever a key changes meaning or
/// goes away (a new key does not raise it).
pub const FORMAT_VERSION: u32 = 1;

/// A [`Sample`] as `trajectory.json` and `tamp retime` write it, shaped like a ROS
/// `JointTrajectoryPoint`: `positions`, `velocities`, `accelerations`, `jerks` [rad, /s, /s², /s³]
/// and `time_from_start` [s], the time last. A borrowed view: the sample type stays [`Sample`].
#[derive(Debug, Clone, Copy)]
pub struct JsonSample<'a> {
    sample: &'a Sample,
    rounded: bool,
}

impl<'a> JsonSample<'a> {
    /// The sample's values as computed (`tamp retime`).
    pub fn exact(sample: &'a Sample) -> Self {
        Self {
            sample,
            rounded: false,
        }
    }

    /// Every value rounded with [`round9`] (`trajectory.json`).
    pub fn rounded(sample: &'a Sample) -> Self {
        Self {
            sample,
            rounded: true,
        }
    }
}

impl Serialize for JsonSample<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let value = |x: f64| if self.rounded { round9(x) } else { x };
        let joints = |q: &Joints| q.map(value);
        let s = self.sample;
        let mut out = serializer.serialize_struct("JsonSample", 5)?;
        out.serialize_field("positions", &joints(&s.positions))?;
        out.serialize_field("velocities", &joints(&s.velocities))?;
        out.serialize_field("accelerations", &joints(&s.accelerations))?;
        out.serialize_field("jerks", &joints(&s.jerks))?;
        out.serialize_field("time_from_start", &value(s.time))?;
        out.end()
    }
}

impl schemars::JsonSchema for JsonSample<'_> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "JsonPoint".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let described = |description: &str, schema: schemars::Schema| {
            let mut map = serde_json::Map::new();
            map.insert("description".into(), description.into());
            if let serde_json::Value::Object(rest) = schema.to_value() {
                map.extend(rest);
            }
            serde_json::Value::Object(map)
        };
        let joints = generator.subschema_for::<Joints>();
        let time = generator.subschema_for::<f64>();
        schemars::json_schema!({
            "description": "One sample of the trajectory, in joint space (URDF joint values).",
            "type": "object",
            "properties": {
                "accelerations": described("Joint accelerations [rad/s²].", joints.clone()),
                "jerks": described("Joint jerks [rad/s³].", joints.clone()),
                "positions": described("Joint positions, in `joint_names` order [rad].", joints.clone()),
                "time_from_start": described("Time from the start of the trajectory [s].", time),
                "velocities": described("Joint velocities [rad/s].", joints),
            },
            "required": ["positions", "velocities", "accelerations", "jerks", "time_from_start"],
        })
    }
}

/// The `points` of a `trajectory.json` read back ([`JsonSample`]'s keys; other keys are
/// ignored): the samples, and whether every point gave its jerks. Files written before
/// `tamp plan` limited the jerk have none; their samples' jerks are then 0.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadSamples {
    /// The samples, in the file's order.
    pub samples: Vec<Sample>,
    /// Every point of the file has `jerks` (true when there are no points).
    pub jerks_reported: bool,
}

impl<'de> serde::Deserialize<'de> for ReadSamples {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let points = Vec::<ReadSample>::deserialize(deserializer)?;
        Ok(Self {
            jerks_reported: points.iter().all(|p| p.1),
            samples: points.into_iter().map(|p| p.0).collect(),
        })
    }
}

/// One point read back: the sample and whether it gave its jerks.
struct ReadSample(Sample, bool);

impl<'de> serde::Deserialize<'de> for ReadSample {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        const KEYS: [&str; 5] = [
            "positions",
            "velocities",
            "accelerations",
            "jerks",
            "time_from_start",
        ];
        struct Keys;
        impl<'de> serde::de::Visitor<'de> for Keys {
            type Value = ReadSample;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a trajectory point (positions, velocities, accelerations, jerks, time_from_start)")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<ReadSample, A::Error> {
                use serde::de::Error;
                let mut joints: [Option<Joints>; 4] = [None; 4];
                let mut time = None;
                while let Some(key) = map.next_key::<String>()? {
                    match KEYS.iter().position(|k| *k == key) {
                        Some(4) if time.is_some() => {
                            return Err(A::Error::duplicate_field(KEYS[4]))
                        }
                        Some(4) => time = Some(map.next_value::<f64>()?),
                        Some(i) if joints[i].is_some() => {
                            return Err(A::Error::duplicate_field(KEYS[i]))
                        }
                        Some(i) => joints[i] = Some(map.next_value()?),
                        None => {
                            map.next_value::<serde::de::IgnoredAny>()?;
                        }
                    }
                }
                let required = |i: usize| joints[i].ok_or_else(|| A::Error::missing_field(KEYS[i]));
                let (positions, velocities, accelerations) =
                    (required(0)?, required(1)?, required(2)?);
                let sample = Sample {
                    time: time.ok_or_else(|| A::Error::missing_field(KEYS[4]))?,
                    positions,
                    velocities,
                    accelerations,
                    jerks: joints[3].unwrap_or([0.0; 6]),
                };
                Ok(ReadSample(sample, joints[3].is_some()))
            }
        }
        deserializer.deserialize_struct("JsonSample", &KEYS, Keys)
    }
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
    points: Vec<JsonSample<'static>>,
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
        out.push_str(&compact(&JsonSample::rounded(p)));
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

    fn sample() -> Sample {
        Sample {
            time: 0.1 + 0.2,
            positions: [1.0 / 3.0, -0.5, 0.0, 0.0, 0.0, 2.0],
            velocities: [0.25; 6],
            accelerations: [-1.0; 6],
            jerks: [1e-12; 6],
        }
    }

    /// The view writes ROS's keys, the time last, rounded or as computed; reading it back gives
    /// the sample.
    #[test]
    fn a_sample_is_written_through_its_view_and_reads_back() {
        let s = sample();
        let exact = serde_json::to_string(&JsonSample::exact(&s)).unwrap();
        assert!(
            exact.starts_with("{\"positions\":[0.3333333333333333,"),
            "{exact}"
        );
        assert!(
            exact.ends_with(",\"time_from_start\":0.30000000000000004}"),
            "{exact}"
        );
        let rounded = serde_json::to_string(&JsonSample::rounded(&s)).unwrap();
        assert!(
            rounded.starts_with("{\"positions\":[0.333333333,"),
            "{rounded}"
        );
        assert!(rounded.contains("\"jerks\":[0.0,"), "{rounded}");
        assert!(rounded.ends_with(",\"time_from_start\":0.3}"), "{rounded}");
        let read: ReadSamples = serde_json::from_str(&format!("[{exact}]")).unwrap();
        assert!(read.jerks_reported);
        assert_eq!(read.samples, vec![s]);
    }

    /// Points without jerks (older files) read with jerks 0 and say so; a missing key, a
    /// repeated one or a wrong length is refused, naming the key; other keys are ignored.
    #[test]
    fn reading_points_names_what_is_missing() {
        let old = r#"[{"positions":[0,0,0,0,0,1],"velocities":[0,0,0,0,0,0],
            "accelerations":[1,1,1,1,1,1],"time_from_start":0.5,"effort":[]}]"#;
        let read: ReadSamples = serde_json::from_str(old).unwrap();
        assert!(!read.jerks_reported);
        assert_eq!(read.samples[0].jerks, [0.0; 6]);
        assert_eq!(read.samples[0].time, 0.5);
        assert_eq!(read.samples[0].accelerations, [1.0; 6]);
        let none: ReadSamples = serde_json::from_str("[]").unwrap();
        assert!(none.jerks_reported && none.samples.is_empty());
        for (text, says) in [
            (
                r#"[{"velocities":[0,0,0,0,0,0]}]"#,
                "missing field `positions`",
            ),
            (
                r#"[{"positions":[0,0,0,0,0,0],"velocities":[0,0,0,0,0,0],"accelerations":[0,0,0,0,0,0]}]"#,
                "missing field `time_from_start`",
            ),
            (
                r#"[{"time_from_start":1,"time_from_start":2}]"#,
                "duplicate field `time_from_start`",
            ),
            (r#"[{"positions":[0,0]}]"#, "expected an array of length 6"),
        ] {
            let e = serde_json::from_str::<ReadSamples>(text).unwrap_err();
            assert!(e.to_string().contains(says), "{text}: {e}");
        }
    }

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

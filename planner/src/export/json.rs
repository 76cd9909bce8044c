//! `trajectory.json`: joint names, points, events, the resolved cell, the summary and the
//! collision scene. One point per line; URDF joint values in rad.

use serde::Serialize;

use super::{round9, Joints, PlanOutput};

#[derive(Serialize)]
struct JsonPoint {
    positions: Joints,
    velocities: Joints,
    accelerations: Joints,
    jerks: Joints,
    time_from_start: f64,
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
    out.push_str("{\n  \"joint_names\": ");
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
        assert_eq!(v["joint_names"].as_array().unwrap().len(), 6);
        let points = v["points"].as_array().unwrap();
        assert_eq!(points.len(), plan.points.len());
        assert_eq!(points[10]["time_from_start"], serde_json::json!(1.0));
        assert_eq!(points[0]["positions"][1], serde_json::json!(-1.5));
        assert_eq!(v["events"][0]["kind"], "pick");
        assert_eq!(v["events"][1]["bar"], 3);
        assert_eq!(v["summary"]["moves"], 1);
        assert!(v["summary"]["planning_time"].is_number());
        assert_eq!(v["scene"]["static"][0]["type"], "box");
        assert_eq!(v["scene"]["discs"][0]["inner_radius"], 0.011);
        assert_eq!(v["scene"]["discs"][0]["poses"][1]["attached_to"], "tool0");
        assert!(v["scene"]["discs"][0]["poses"][0]
            .get("attached_to")
            .is_none());
        let cell: crate::cell::Cell = serde_json::from_value(v["cell"].clone()).unwrap();
        assert_eq!(cell, plan.cell);
    }
}

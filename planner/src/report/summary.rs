//! The report's summary: the figures of `trajectory.json`'s `summary` as labelled values with
//! their units (s, ms, mm, %), in the order a reader asks for them; a key this version does
//! not know is shown as it is, after the others.
//!
//! The planning time per stage is not among them: it is a wall-clock figure that changes from
//! run to run, so `trajectory.json` (and with it this page, which `tamp report` rebuilds from
//! the file byte for byte) does not hold it; `tamp plan` prints it.

use serde_json::Value;

/// The summary rows (label, value with unit) of a `summary` object.
pub(super) fn rows(summary: &Value) -> Vec<(String, String)> {
    let Some(o) = summary.as_object() else {
        return Vec::new();
    };
    let num = |k: &str| o.get(k).and_then(Value::as_f64);
    let int = |k: &str| o.get(k).and_then(Value::as_u64);
    let mut rows: Vec<(String, String)> = Vec::new();
    let mut push = |label: &str, value: String| rows.push((label.to_owned(), value));
    let mut known = vec![];
    if let Some(t) = num("cycle_time") {
        push("Cycle time", format!("{t:.3} s"));
        known.push("cycle_time");
    }
    if let (Some(d), Some(m)) = (int("discs"), int("moves")) {
        push("Task", format!("{d} discs, {m} moves"));
        known.extend(["discs", "moves"]);
    }
    if let Some(p) = num("point_to_point_cycle_time") {
        let ratio = num("cycle_time_ratio")
            .map(|r| format!(" (this plan takes {:.1} % of it)", 100.0 * r))
            .unwrap_or_default();
        push(
            "Point to point, stopping at every waypoint (jerk-limited)",
            format!("{p:.3} s{ratio}"),
        );
        known.extend(["point_to_point_cycle_time", "cycle_time_ratio"]);
    }
    if let Some(p) = num("trapezoid_cycle_time") {
        let ratio = num("trapezoid_ratio")
            .map(|r| format!(" (this plan takes {:.1} % of it)", 100.0 * r))
            .unwrap_or_default();
        push(
            "Point to point, trapezoidal (jerk unbounded)",
            format!("{p:.3} s{ratio}"),
        );
        known.extend(["trapezoid_cycle_time", "trapezoid_ratio"]);
    }
    if let Some(m) = o.get("worst_limit_margin").and_then(Value::as_object) {
        let text = |k: &str| m.get(k).and_then(Value::as_str).unwrap_or("?");
        let margin = m.get("margin").and_then(Value::as_f64).unwrap_or(f64::NAN);
        let time = m.get("time").and_then(Value::as_f64).unwrap_or(f64::NAN);
        push(
            "Tightest joint limit",
            format!(
                "{} of {}: {:.1} % of the limit left, at {time:.3} s",
                text("quantity"),
                text("joint"),
                100.0 * margin
            ),
        );
        known.push("worst_limit_margin");
    }
    match o.get("least_clearance") {
        Some(Value::Object(c)) => {
            let text = |k: &str| c.get(k).and_then(Value::as_str).unwrap_or("?");
            let d = c
                .get("distance")
                .and_then(Value::as_f64)
                .unwrap_or(f64::NAN);
            let time = c.get("time").and_then(Value::as_f64).unwrap_or(f64::NAN);
            push(
                "Least clearance",
                format!(
                    "{:.1} mm between {} and {}, at {time:.3} s",
                    1e3 * d,
                    text("body_a"),
                    text("body_b")
                ),
            );
            known.push("least_clearance");
        }
        Some(Value::Null) => {
            push("Least clearance", "not checked (no collision world)".into());
            known.push("least_clearance");
        }
        _ => {}
    }
    if let (Some(n), Some(p)) = (int("samples"), num("sample_period")) {
        push("Samples", format!("{n} at {:.1} ms", 1e3 * p));
        known.extend(["samples", "sample_period"]);
    }
    if let Some(w) = int("waypoints") {
        push("Joint waypoints (KRL points)", w.to_string());
        known.push("waypoints");
    }
    if let Some(c) = int("collision_checks") {
        push("Collision checks of the validation", c.to_string());
        known.push("collision_checks");
    }
    if let (Some(tops), Some(passed)) = (int("line_tops"), int("line_tops_passed")) {
        let fallback = match o.get("line_tops_fallback").and_then(Value::as_bool) {
            Some(true) => {
                " (timed again stopping at every top: the passed corners failed the validation)"
            }
            _ => "",
        };
        push(
            "Line tops passed without stopping",
            format!("{passed} of {tops}{fallback}"),
        );
        known.extend(["line_tops", "line_tops_passed", "line_tops_fallback"]);
    }
    if let Some(zones) = o.get("speed_zones").and_then(Value::as_array) {
        for z in zones {
            let f = |k: &str| z.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN);
            push(
                &format!(
                    "Speed zone {}",
                    z.get("zone").and_then(Value::as_str).unwrap_or("?")
                ),
                format!(
                    "TCP at most {:.3} m/s of {:.3} m/s allowed, {:.3} s inside",
                    f("peak_speed"),
                    f("max_speed"),
                    f("time_inside")
                ),
            );
        }
        known.push("speed_zones");
    }
    for (k, v) in o {
        if !known.contains(&k.as_str()) {
            push(&k.replace('_', " "), super::from_plan::text(v));
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_figure_has_its_label_and_unit() {
        let s = serde_json::json!({
            "discs": 3, "moves": 7, "cycle_time": 18.625335,
            "point_to_point_cycle_time": 24.0, "cycle_time_ratio": 0.776,
            "trapezoid_cycle_time": 15.5, "trapezoid_ratio": 1.2017,
            "samples": 4657, "sample_period": 0.004, "waypoints": 40,
            "worst_limit_margin": {"quantity": "jerk", "joint": "joint_a3", "margin": 0.0421, "time": 5.12},
            "least_clearance": {"distance": 0.01234, "body_a": "link_5", "body_b": "bar_2", "time": 3.2101},
            "collision_checks": 9000, "line_tops": 12, "line_tops_passed": 5, "line_tops_fallback": false,
            "speed_zones": [{"zone": "window", "max_speed": 0.25, "peak_speed": 0.2104, "time_inside": 1.2}],
            "future_key": 1.5
        });
        let rows = rows(&s);
        let get = |label: &str| {
            rows.iter()
                .find(|r| r.0 == label)
                .map(|r| r.1.as_str())
                .unwrap_or_else(|| panic!("{label}: {rows:?}"))
        };
        assert_eq!(rows[0], ("Cycle time".into(), "18.625 s".into()));
        assert_eq!(get("Task"), "3 discs, 7 moves");
        assert_eq!(
            get("Point to point, stopping at every waypoint (jerk-limited)"),
            "24.000 s (this plan takes 77.6 % of it)"
        );
        assert_eq!(
            get("Tightest joint limit"),
            "jerk of joint_a3: 4.2 % of the limit left, at 5.120 s"
        );
        assert_eq!(
            get("Least clearance"),
            "12.3 mm between link_5 and bar_2, at 3.210 s"
        );
        assert_eq!(get("Samples"), "4657 at 4.0 ms");
        assert_eq!(get("Line tops passed without stopping"), "5 of 12");
        assert_eq!(
            get("Speed zone window"),
            "TCP at most 0.210 m/s of 0.250 m/s allowed, 1.200 s inside"
        );
        assert_eq!(get("future key"), "1.5");
        assert_eq!(rows.len(), 12);
    }
}

//! The report's summary: the figures of `trajectory.json`'s `summary` as labelled values with
//! their units (s, ms, mm, %), in the order a reader asks for them; a key this version does
//! not know is shown as it is, after the others.
//!
//! The limit margins per quantity ([`margin_rows`]: how close the plan comes to the position,
//! velocity, acceleration and jerk limits) are computed from the samples and the limits.
//!
//! The planning time per stage is not among them: it is a wall-clock figure that changes from
//! run to run, so `trajectory.json` (and with it this page, which `tamp report` rebuilds from
//! the file byte for byte) does not hold it; it has a section of its own, filled from a
//! timings file when one is given ([`super::timings`]).

use serde_json::Value;

use super::plots::Quantity;
use super::{JerkSource, ReportInput};

/// Per quantity, the least margin to its limits over every joint and sample: a row
/// `Limit margin, velocity` = `12.3 % of the limit left at the closest (a2, at 3.210 s)`. The
/// margin is `1 − |value| / limit` for velocity, acceleration and jerk, and the distance to the
/// nearer position limit over the joint's range for the position (as the validation counts
/// it). A quantity without a finite, positive limit is left out.
pub(super) fn margin_rows(input: &ReportInput) -> Vec<(String, String)> {
    let mut rows = Vec::new();
    for q in Quantity::ALL {
        // (margin, joint, sample)
        let mut least: Option<(f64, usize, usize)> = None;
        for j in 0..6 {
            let [lower, upper] = q.limits(&input.limits, j);
            let range = upper - lower;
            if !(range.is_finite() && range > 0.0 && upper.is_finite()) {
                continue;
            }
            for (i, s) in input.samples.iter().enumerate() {
                let v = q.value(s, j);
                if !v.is_finite() {
                    continue;
                }
                let margin = match q {
                    Quantity::Position => (v - lower).min(upper - v) / range,
                    _ => 1.0 - v.abs() / upper,
                };
                if least.is_none_or(|(m, _, _)| margin < m) {
                    least = Some((margin, j, i));
                }
            }
        }
        let Some((margin, j, i)) = least else {
            continue;
        };
        let of = match q {
            Quantity::Position => "of the range left to the nearer limit",
            _ => "of the limit left",
        };
        let note = match (q, input.jerk_source) {
            (Quantity::Jerk, JerkSource::Differenced) => ", jerk as Δa/Δt",
            _ => "",
        };
        rows.push((
            format!("Limit margin, {}", q.name()),
            format!(
                "{:.1} % {of} at the closest ({}, at {:.3} s{note})",
                100.0 * margin,
                input.joint_name(j),
                input.samples[i].time
            ),
        ));
    }
    rows
}

/// Rows being built, and the keys of the summary they show.
#[derive(Default)]
struct Rows {
    rows: Vec<(String, String)>,
    known: Vec<&'static str>,
}

impl Rows {
    fn push(&mut self, label: &str, value: String) {
        self.rows.push((label.to_owned(), value));
    }
}

type Object = serde_json::Map<String, Value>;

/// The summary rows (label, value with unit) of a `summary` object.
pub(super) fn rows(summary: &Value) -> Vec<(String, String)> {
    let Some(o) = summary.as_object() else {
        return Vec::new();
    };
    let mut r = Rows::default();
    cycle_rows(o, &mut r);
    margin_and_clearance_rows(o, &mut r);
    sampling_rows(o, &mut r);
    krl_rows(o, &mut r);
    for (k, v) in o {
        if !r.known.contains(&k.as_str()) {
            r.push(&k.replace('_', " "), super::from_plan::text(v));
        }
    }
    r.rows
}

/// The cycle time, the task, and the point-to-point references.
fn cycle_rows(o: &Object, r: &mut Rows) {
    let num = |k: &str| o.get(k).and_then(Value::as_f64);
    let int = |k: &str| o.get(k).and_then(Value::as_u64);
    if let Some(t) = num("cycle_time") {
        r.push("Cycle time", format!("{t:.3} s"));
        r.known.push("cycle_time");
    }
    if let (Some(d), Some(m)) = (int("discs"), int("moves")) {
        r.push("Task", format!("{d} discs, {m} moves"));
        r.known.extend(["discs", "moves"]);
    }
    if let Some(p) = num("point_to_point_cycle_time") {
        let ratio = num("cycle_time_ratio")
            .map(|r| format!(" (this plan takes {:.1} % of it)", 100.0 * r))
            .unwrap_or_default();
        r.push(
            "Point to point, stopping at every waypoint (jerk-limited)",
            format!("{p:.3} s{ratio}"),
        );
        r.known
            .extend(["point_to_point_cycle_time", "cycle_time_ratio"]);
    }
    if let Some(p) = num("trapezoid_cycle_time") {
        let ratio = num("trapezoid_ratio")
            .map(|r| format!(" (this plan takes {:.1} % of it)", 100.0 * r))
            .unwrap_or_default();
        r.push(
            "Point to point, trapezoidal (jerk unbounded)",
            format!("{p:.3} s{ratio}"),
        );
        r.known.extend(["trapezoid_cycle_time", "trapezoid_ratio"]);
    }
}

/// The tightest joint limit and the least clearance.
fn margin_and_clearance_rows(o: &Object, r: &mut Rows) {
    if let Some(m) = o.get("worst_limit_margin").and_then(Value::as_object) {
        let text = |k: &str| m.get(k).and_then(Value::as_str).unwrap_or("?");
        let margin = m.get("margin").and_then(Value::as_f64).unwrap_or(f64::NAN);
        let time = m.get("time").and_then(Value::as_f64).unwrap_or(f64::NAN);
        r.push(
            "Tightest joint limit",
            format!(
                "{} of {}: {:.1} % of the limit left, at {time:.3} s",
                text("quantity"),
                text("joint"),
                100.0 * margin
            ),
        );
        r.known.push("worst_limit_margin");
    }
    match o.get("least_clearance") {
        Some(Value::Object(c)) => {
            let text = |k: &str| c.get(k).and_then(Value::as_str).unwrap_or("?");
            let d = c
                .get("distance")
                .and_then(Value::as_f64)
                .unwrap_or(f64::NAN);
            let time = c.get("time").and_then(Value::as_f64).unwrap_or(f64::NAN);
            r.push(
                "Least clearance",
                format!(
                    "{:.1} mm between {} and {}, at {time:.3} s",
                    1e3 * d,
                    text("body_a"),
                    text("body_b")
                ),
            );
            r.known.push("least_clearance");
        }
        Some(Value::Null) => {
            r.push("Least clearance", "not checked (no collision world)".into());
            r.known.push("least_clearance");
        }
        _ => {}
    }
}

/// The samples, waypoints, checks, line tops and speed zones.
fn sampling_rows(o: &Object, r: &mut Rows) {
    let num = |k: &str| o.get(k).and_then(Value::as_f64);
    let int = |k: &str| o.get(k).and_then(Value::as_u64);
    if let (Some(n), Some(p)) = (int("samples"), num("sample_period")) {
        r.push("Samples", format!("{n} at {:.1} ms", 1e3 * p));
        r.known.extend(["samples", "sample_period"]);
    }
    if let Some(w) = int("waypoints") {
        r.push("Joint waypoints (KRL points)", w.to_string());
        r.known.push("waypoints");
    }
    if let Some(c) = int("collision_checks") {
        r.push("Collision checks of the validation", c.to_string());
        r.known.push("collision_checks");
    }
    if let (Some(tops), Some(passed)) = (int("line_tops"), int("line_tops_passed")) {
        let fallback = match o.get("line_tops_fallback").and_then(Value::as_bool) {
            Some(true) => {
                " (timed again stopping at every top: the passed corners failed the validation)"
            }
            _ => "",
        };
        r.push(
            "Line tops passed without stopping",
            format!("{passed} of {tops}{fallback}"),
        );
        r.known
            .extend(["line_tops", "line_tops_passed", "line_tops_fallback"]);
    }
    if let Some(zones) = o.get("speed_zones").and_then(Value::as_array) {
        for z in zones {
            let f = |k: &str| z.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN);
            r.push(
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
        r.known.push("speed_zones");
    }
}

/// The KRL program and its own least clearance.
fn krl_rows(o: &Object, r: &mut Rows) {
    if let Some(k) = o.get("krl").and_then(Value::as_object) {
        let n = |key: &str| k.get(key).and_then(Value::as_u64).unwrap_or(0);
        let f = |key: &str| k.get(key).and_then(Value::as_f64).unwrap_or(f64::NAN);
        let bodies: Vec<&str> = k
            .get("least_clearance_bodies")
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(Value::as_str).collect())
            .unwrap_or_default();
        r.push(
            "KRL program",
            format!(
                "{}: {} motions in {} module{}, {} corners approximated ({} reduced), {} lines \
                 as PTP, line deviation at most {:.2} mm",
                k.get("name").and_then(Value::as_str).unwrap_or("?"),
                n("motions"),
                n("modules"),
                if n("modules") == 1 { "" } else { "s" },
                n("corners_approximated"),
                n("corners_reduced"),
                n("lines_as_ptp"),
                1e3 * f("max_line_deviation")
            ),
        );
        r.push(
            "KRL program's least clearance",
            format!(
                "{:.1} mm between {}",
                1e3 * f("least_clearance"),
                bodies.join(" and ")
            ),
        );
        r.known.push("krl");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_quantitys_least_margin_names_its_joint_and_time() {
        let input = crate::report::plots::tests::long_input();
        let rows = margin_rows(&input);
        let names: Vec<&str> = rows.iter().map(|r| r.0.as_str()).collect();
        assert_eq!(
            names,
            [
                "Limit margin, position",
                "Limit margin, velocity",
                "Limit margin, acceleration",
                "Limit margin, jerk"
            ]
        );
        // the same figures by brute force
        let l = &input.limits;
        let mut least = (f64::INFINITY, 0, 0);
        for j in 0..6 {
            for (i, s) in input.samples.iter().enumerate() {
                let m = 1.0 - s.velocities[j].abs() / l.max_velocity[j];
                if m < least.0 {
                    least = (m, j, i);
                }
            }
        }
        let expected = format!(
            "{:.1} % of the limit left at the closest ({}, at {:.3} s)",
            100.0 * least.0,
            input.joint_name(least.1),
            input.samples[least.2].time
        );
        assert_eq!(rows[1].1, expected);
        // long_input's jerk spike is 150 % of the limit on joint 2 (index 1): −50 % left
        assert!(
            rows[3].1.starts_with("-50.0 % of the limit left"),
            "{}",
            rows[3].1
        );
        assert!(rows[0].1.contains("of the range left to the nearer limit"));
    }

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
            "krl": {"name": "HANOI", "modules": 1, "motions": 43, "corners_approximated": 13,
                "corners_reduced": 2, "least_clearance": 0.005, "least_clearance_bodies": ["finger_pos_x", "table"],
                "max_line_deviation": 0.00012, "lines_as_ptp": 0},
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
        assert_eq!(
            get("KRL program"),
            "HANOI: 43 motions in 1 module, 13 corners approximated (2 reduced), 0 lines as PTP, \
             line deviation at most 0.12 mm"
        );
        assert_eq!(
            get("KRL program's least clearance"),
            "5.0 mm between finger_pos_x and table"
        );
        assert_eq!(get("future key"), "1.5");
        assert_eq!(rows.len(), 14);
    }
}

//! End to end: command-line limit overrides (`--position-limit`, `--max-velocity`,
//! `--max-acceleration`, `--max-jerk`, `--velocity-scale` …) shared by fk, ik, plan, retime
//! and reach: they change the result, and bad values exit 2 naming the axis and the value.

mod kin_support;

use kin_support::{nums, tamp};

const POSE: &str = "500,-100,300,30,170,-10";

fn ik_solutions(extra: &[&str]) -> (i32, serde_json::Value, String) {
    let mut args = vec!["ik", "--pose", POSE, "--json"];
    args.extend_from_slice(extra);
    let (code, out, err) = tamp(&args);
    let v = serde_json::from_str(&out).unwrap_or(serde_json::Value::Null);
    (code, v, err)
}

#[test]
fn a_narrowed_position_limit_drops_ik_solutions_and_says_which() {
    let (code, all, err) = ik_solutions(&[]);
    assert_eq!(code, 0, "{err}");
    let all = all["solutions"].as_array().unwrap().clone();
    // A4 within ±90°: the solutions with A4 beyond it go, the others stay.
    let (code, some, err) = ik_solutions(&["--position-limit", "A4=-90deg:90deg"]);
    assert_eq!(code, 0, "{err}");
    let some = some["solutions"].as_array().unwrap();
    let inside = |s: &serde_json::Value| nums(&s["joints"])[3].abs() <= 90f64.to_radians();
    let expected = all.iter().filter(|s| inside(s)).count();
    assert!(
        expected < all.len() && expected > 0,
        "{} solutions",
        all.len()
    );
    assert_eq!(some.len(), expected);
    assert!(some.iter().all(inside));
    // The same range in radians gives the same solutions.
    let r = format!("A4={}:{}", -90f64.to_radians(), 90f64.to_radians());
    let (_, rad, _) = ik_solutions(&["--position-limit", &r]);
    assert_eq!(rad["solutions"].as_array().unwrap().len(), expected);
    // A1 in a range no solution reaches: none, and the reason names A1.
    let (code, none, err) = ik_solutions(&["--position-limit", "A1=60deg:120deg"]);
    assert_eq!(code, 1, "{err}");
    assert!(none["solutions"].as_array().unwrap().is_empty());
    let reason = none["reason"].as_str().unwrap();
    assert!(
        reason.contains("A1") && reason.contains("60.00"),
        "{reason}"
    );
}

#[test]
fn fk_refuses_joints_outside_an_overridden_range() {
    let (code, _, err) = tamp(&["fk", "--joints", "0,-90,90,0,45,0", "--deg"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = tamp(&[
        "fk",
        "--joints",
        "0,-90,90,0,45,0",
        "--deg",
        "--position-limit",
        "A5=-30deg:30deg",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("A5") && err.contains("45.000"), "{err}");
}

fn retime_duration(dir: &tempfile::TempDir, extra: &[&str]) -> f64 {
    let input = dir.path().join("in.json");
    std::fs::write(
        &input,
        r#"{"waypoints": [[0,-1.57,1.57,0,0,0],[1.0,-1.2,1.3,0.2,0.4,0.1],[1.2,-1.3,1.4,-0.2,0.2,0]]}"#,
    )
    .unwrap();
    let mut args = vec!["retime", input.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, out, err) = tamp(&args);
    assert_eq!(code, 0, "{extra:?}: {err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    v["duration"].as_f64().unwrap()
}

#[test]
fn lower_rates_make_retime_slower() {
    let dir = tempfile::tempdir().unwrap();
    let base = retime_duration(&dir, &[]);
    let named = retime_duration(&dir, &["--max-velocity", "A1=0.5"]);
    let degrees = retime_duration(&dir, &["--max-velocity", "A1=28.6478897565deg/s"]);
    let scaled = retime_duration(&dir, &["--velocity-scale", "0.2"]);
    let accel = retime_duration(&dir, &["--max-acceleration", "A1=1,A2=1"]);
    let jerk = retime_duration(&dir, &["--max-jerk", "5"]);
    for (what, d) in [
        ("A1 0.5 rad/s", named),
        ("velocity scale", scaled),
        ("acceleration", accel),
        ("jerk", jerk),
    ] {
        assert!(d > base * 1.05, "{what}: {d} s vs {base} s");
    }
    // 0.5 rad/s = 28.6478897565°/s.
    assert!(
        (named - degrees).abs() < 1e-6 * named,
        "{named} vs {degrees}"
    );
}

fn plan_cycle(extra: &[&str]) -> f64 {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("o");
    let mut args = vec![
        "plan",
        "--json",
        "--discs",
        "2",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, stdout, err) = tamp(&args);
    assert_eq!(code, 0, "{extra:?}: {err}");
    let s: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    s["cycle_time"].as_f64().unwrap()
}

#[test]
fn the_command_line_overrides_the_cell_in_plan() {
    let base = plan_cycle(&[]);
    let slow_speed = plan_cycle(&["--max-velocity", "0.5"]);
    assert!(slow_speed > base * 1.1, "{slow_speed} s vs {base} s");
    // The short moves of the plan are limited by acceleration more than by speed.
    let slow = plan_cycle(&["--acceleration-scale", "0.5"]);
    assert!(slow > base * 1.1, "{slow} s vs {base} s");
    // A cell that halves the acceleration, then the command line gives it back.
    let dir = tempfile::tempdir().unwrap();
    let cell = dir.path().join("slow.toml");
    std::fs::write(&cell, "[limits]\nacceleration_scale = 0.5\n").unwrap();
    let cell = cell.to_str().unwrap();
    let from_cell = plan_cycle(&["--cell", cell]);
    let back = plan_cycle(&["--cell", cell, "--acceleration-scale", "1"]);
    assert!((from_cell - slow).abs() < 1e-9, "{from_cell} vs {slow}");
    assert!((back - base).abs() < 1e-9, "{back} vs {base}");
}

#[test]
fn reach_honours_a_narrowed_range() {
    let (code, _, err) = tamp(&["reach", "--json"]);
    assert_eq!(code, 0, "{err}");
    // The default cell's middle bar stands at A1 ≈ 0: out of [30°, 90°].
    let (code, out, err) = tamp(&["reach", "--json", "--position-limit", "A1=30deg:90deg"]);
    assert_eq!(code, 1, "{err}");
    assert!(out.contains("A1"), "{out}");
}

#[test]
fn bad_limit_values_exit_2_naming_the_axis_and_the_value() {
    let cases: [(&[&str], &[&str]); 10] = [
        (&["--max-velocity", "A2=-1"], &["A2", "-1"]),
        (&["--max-velocity", "A7=1"], &["A7"]),
        (
            &["--max-acceleration", "A3=0"],
            &["A3", "max_acceleration 0"],
        ),
        (&["--max-jerk", "A6=nan"], &["A6", "nan"]),
        (&["--max-jerk", "A6=inf"], &["A6", "inf"]),
        (&["--position-limit", "A3=2:1"], &["A3", "2:1", "MIN < MAX"]),
        (&["--position-limit", "A3=abc:1"], &["A3", "abc"]),
        (&["--position-limit", "B1=0:1"], &["B1"]),
        (&["--max-velocity", "1,2,3"], &["1 or 6 values"]),
        (&["--velocity-scale", "0"], &["--velocity-scale", "0"]),
    ];
    for (flags, expect) in cases {
        for command in [
            &["ik", "--pose", POSE][..],
            &["plan", "--discs", "2", "-q", "-o", "/nonexistent/never"][..],
            &["reach"][..],
        ] {
            let mut args = command.to_vec();
            args.extend_from_slice(flags);
            let (code, _, err) = tamp(&args);
            assert_eq!(code, 2, "{args:?}: {err}");
            for e in expect {
                assert!(err.contains(e), "{args:?}: expected {e:?} in {err}");
            }
        }
    }
    // retime too, on a valid input.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.json");
    std::fs::write(&input, r#"{"waypoints": [[0,0,0,0,0,0],[0.1,0,0,0,0,0]]}"#).unwrap();
    let (code, _, err) = tamp(&[
        "retime",
        input.to_str().unwrap(),
        "--max-velocity",
        "A4=-2deg/s",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("A4") && err.contains("-0.0349"), "{err}");
}

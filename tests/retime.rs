//! End to end: `tamp retime` on good and bad input.

use std::process::Command;

fn tamp(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .output()
        .expect("run tamp")
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn retime_writes_a_joint_trajectory_within_limits() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        &dir,
        "in.json",
        r#"{"waypoints": [[0,-1.57,1.57,0,0,0],[0.5,-1.2,1.3,0.2,0.4,0.1],[1.0,-1.0,1.0,0,0.5,0.3],[1.2,-1.3,1.4,-0.2,0.2,0]]}"#,
    );
    let out = dir.path().join("out.json");
    let r = tamp(&["retime", &input, "-o", out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["joint_names"].as_array().unwrap().len(), 6);
    let points = v["points"].as_array().unwrap();
    let duration = v["duration"].as_f64().unwrap();
    assert!(duration > 0.3 && duration < 10.0, "duration {duration}");
    // 4 ms grid, from rest to rest, first and last at the given waypoints.
    let t1 = points[1]["time_from_start"].as_f64().unwrap();
    assert!((t1 - 0.004).abs() < 1e-12);
    assert!(points.len() as f64 >= duration / 0.004);
    let last = points.last().unwrap();
    let q: Vec<f64> = last["positions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((q[0] - 1.2).abs() < 1e-9 && (q[2] - 1.4).abs() < 1e-9);
    assert!(last["velocities"]
        .as_array()
        .unwrap()
        .iter()
        .all(|x| x.as_f64().unwrap().abs() < 1e-9));
    // Velocity limit of A1 is 360°/s.
    let vmax = points
        .iter()
        .map(|p| p["velocities"][0].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    assert!(vmax <= 360f64.to_radians() * (1.0 + 1e-9));
    assert!(v["validation"]["velocity"]["margin"].as_f64().unwrap() >= 0.0);
    // The points carry the jerks, within A3's limit (the tightest here), and not all zero.
    let jmax = points
        .iter()
        .map(|p| p["jerks"][2].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    let limit = robots::Robot::agilus().limits.max_jerk[2];
    assert!(
        jmax <= limit * (1.0 + 1e-9) && jmax > 0.5 * limit,
        "{jmax} {limit}"
    );
    assert!(v["stats"]["sections"].as_u64().unwrap() >= 1);

    // A slower velocity limit gives a longer trajectory; 12 ms sampling gives fewer points.
    let slow = dir.path().join("slow.json");
    let r = tamp(&[
        "retime",
        &input,
        "-o",
        slow.to_str().unwrap(),
        "--max-velocity",
        "0.5",
        "--period",
        "0.012",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&slow).unwrap()).unwrap();
    assert!(s["duration"].as_f64().unwrap() > duration);
    let t1 = s["points"][1]["time_from_start"].as_f64().unwrap();
    assert!((t1 - 0.012).abs() < 1e-12);

    // Without the jerk limit the same path is quicker; the output goes to stdout.
    let r = tamp(&["retime", &input, "--no-jerk-limit"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let f: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(f["duration"].as_f64().unwrap() < duration);
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            r#"{"waypoints": [[0,0,0,0,0,0]]}"#,
            vec![],
            "at least two waypoints",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[0,1.0,0,0,0,0]]}"#,
            vec![],
            "waypoint 1, joint A2: 1 rad is outside",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[0,0,0,0,0]]}"#,
            vec![],
            "waypoint 1 has 5 joint values",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[0.1,0,0,0,0,0]], "max_velocity": [1,1,0,1,1,1]}"#,
            vec![],
            "joint 2: max_velocity 0",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[0.1,0,0,0,0,0]]}"#,
            vec!["--max-acceleration", "-3"],
            "max_acceleration -3",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[NaN,0,0,0,0,0]]}"#,
            vec![],
            "parsing",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[0.1,0,0,0,0,0]], "max_jerk": [1,2]}"#,
            vec![],
            "expected 1 or 6 values",
        ),
        // issue 19: tiny limits and periods panicked, aborted or hung
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[1.0,0,0,0,0,0]]}"#,
            vec!["--max-velocity", "1e-100"],
            "max_velocity = 1e-100 is invalid",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[1.0,0,0,0,0,0]]}"#,
            vec!["--period", "1e-9"],
            "--period 1e-9: expected 0.0001 … 1 s",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[1.0,0,0,0,0,0]]}"#,
            vec!["--max-jerk", "1e-100"],
            "max_jerk = 1e-100 is invalid",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[1.0,0,0,0,0,0]], "max_acceleration": [1e-12]}"#,
            vec![],
            "max_acceleration of A1 = 1.0000e-12 rad/s² is outside its range",
        ),
        (
            r#"{"waypoints": [[0,0,0,0,0,0],[2.0,-1.0,1.0,1.0,1.0,1.0]]}"#,
            vec!["--max-velocity", "1e-2", "--period", "1e-4"],
            "samples: the estimate",
        ),
    ];
    for (i, (text, extra, expect)) in cases.iter().enumerate() {
        let input = write(&dir, &format!("bad{i}.json"), text);
        let mut args = vec!["retime", input.as_str()];
        args.extend(extra.iter());
        let r = tamp(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "case {i}: {err}");
        assert!(
            err.contains(expect),
            "case {i}: expected {expect:?} in {err}"
        );
    }
}

#[test]
fn waypoints_passed_exactly_without_a_jerk_limit_stay_within_the_acceleration_limit() {
    // issue 15: `--via-tolerance 0 --no-jerk-limit` wrote 100× the acceleration limit, exit 0
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        &dir,
        "corners.json",
        r#"{"waypoints": [[0,0,0,0,0,0],[1,0,0,0,0,0],[1,-0.8,0.5,0,0,0],[0,-0.8,0.5,1,0,0]]}"#,
    );
    let out = dir.path().join("out.json");
    let r = tamp(&[
        "retime",
        input.as_str(),
        "--via-tolerance",
        "0",
        "--no-jerk-limit",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let fd = v["validation"]["fd_acceleration"]["margin"]
        .as_f64()
        .unwrap();
    assert!(fd >= -1e-6, "second differences {fd} beyond the limit");
    // and the written positions agree: the largest second difference against the limit
    let points = v["points"].as_array().unwrap();
    let a2 = robots::Robot::agilus().limits.max_acceleration;
    let h = v["period"].as_f64().unwrap();
    for w in points.windows(3) {
        for j in 0..6 {
            let q = |k: usize| w[k]["positions"][j].as_f64().unwrap();
            let acc = (q(2) - 2.0 * q(1) + q(0)) / (h * h);
            assert!(acc.abs() <= a2[j] * (1.0 + 1e-6), "A{}: {acc}", j + 1);
        }
    }
}

//! End-to-end: `tamp plan` on the default cell, and on impossible cells.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn tamp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .output()
        .expect("run tamp")
}

/// Fewer collision checks than this could not cover a trajectory of several seconds at 1 mm.
fn points_len_hint() -> u64 {
    1000
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn plan_on_the_default_cell_writes_every_file_complete_and_consistent() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let run = tamp(&["plan", "--quiet", "-o", out.to_str().unwrap()]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(run.stdout.is_empty(), "--quiet printed something");

    // trajectory.json
    let json: Value = serde_json::from_str(&read(&out, "trajectory.json")).unwrap();
    let names: Vec<&str> = json["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 6);
    let summary = &json["summary"];
    assert_eq!(summary["moves"], 7);
    let cycle = summary["cycle_time"].as_f64().unwrap();
    let period = summary["sample_period"].as_f64().unwrap();
    // wall-clock figures are printed, never written: same inputs, same bytes
    assert!(summary.get("planning_time").is_none());
    assert!(summary.get("stages").is_none());
    assert!(summary["point_to_point_cycle_time"].as_f64().unwrap() > 0.0);
    // validated: collision-free at 1 mm, within the limits
    assert!(summary["least_clearance"]["distance"].as_f64().unwrap() >= 0.0);
    assert!(summary["collision_checks"].as_u64().unwrap() > points_len_hint());
    assert!(summary["worst_limit_margin"]["margin"].as_f64().unwrap() >= 0.0);
    let points = json["points"].as_array().unwrap();
    assert_eq!(points.len() as u64, summary["samples"].as_u64().unwrap());
    assert_eq!(points[0]["time_from_start"], 0.0);
    let last = points.last().unwrap()["time_from_start"].as_f64().unwrap();
    assert!((last - cycle).abs() < 1e-6, "{last} vs {cycle}");
    let mut t_prev = -period;
    for p in points {
        let t = p["time_from_start"].as_f64().unwrap();
        assert!(t > t_prev && t - t_prev <= period + 1e-8, "{t_prev} {t}");
        t_prev = t;
        for key in ["positions", "velocities", "accelerations", "jerks"] {
            assert_eq!(p[key].as_array().unwrap().len(), 6, "{key}");
        }
    }
    // jerk-limited: the reported jerks, and the accelerations' finite differences at the
    // written sample period, within the robot's jerk limits (and the limit is used)
    let max_jerk = planner::pipeline::robot_for(&planner::cell::Cell::default())
        .unwrap()
        .limits
        .max_jerk;
    let values = |p: &Value, key: &str| -> Vec<f64> {
        p[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let (mut reported, mut between) = (0.0f64, 0.0f64);
    for w in points.windows(2) {
        let dt =
            w[1]["time_from_start"].as_f64().unwrap() - w[0]["time_from_start"].as_f64().unwrap();
        let (a0, a1, j0) = (
            values(&w[0], "accelerations"),
            values(&w[1], "accelerations"),
            values(&w[0], "jerks"),
        );
        for i in 0..6 {
            reported = reported.max(j0[i].abs() / max_jerk[i]);
            between = between.max((a1[i] - a0[i]).abs() / dt / max_jerk[i]);
        }
    }
    assert!(
        reported <= 1.0 + 1e-6,
        "reported jerk {reported} × the limit"
    );
    assert!(
        between <= 1.0 + 1e-5,
        "jerk between samples {between} × the limit"
    );
    assert!(reported > 0.5 && between > 0.5, "{reported} {between}");
    // start and end at rest
    for p in [&points[0], points.last().unwrap()] {
        for v in p["velocities"].as_array().unwrap() {
            assert!(v.as_f64().unwrap().abs() < 1e-6);
        }
    }
    let events = json["events"].as_array().unwrap();
    assert_eq!(events.len(), 14);
    for (i, e) in events.iter().enumerate() {
        assert_eq!(e["kind"], if i % 2 == 0 { "pick" } else { "place" });
        let disc = e["disc"].as_u64().unwrap();
        assert!((1..=3).contains(&disc));
        assert!((1..=3).contains(&e["bar"].as_u64().unwrap()));
    }
    assert_eq!(events[0]["disc"], 1);
    assert_eq!(events[13]["bar"], 3);
    let cell = planner::cell::Cell::default().resolved();
    let written: planner::cell::Cell = serde_json::from_value(json["cell"].clone()).unwrap();
    assert_eq!(written, cell);
    let scene = &json["scene"];
    let statics = scene["static"].as_array().unwrap();
    assert_eq!(statics.len(), 4);
    assert_eq!(statics[0]["type"], "box");
    assert_eq!(statics[1]["name"], "bar_1");
    assert_eq!(statics[1]["pose"][2][3], 0.04);
    let discs = scene["discs"].as_array().unwrap();
    assert_eq!(discs.len(), 3);
    for d in discs {
        assert!(d["inner_radius"].as_f64().unwrap() > statics[1]["radius"].as_f64().unwrap());
        let poses = d["poses"].as_array().unwrap();
        assert_eq!(poses[0]["from"], 0.0);
        assert!((poses.last().unwrap()["to"].as_f64().unwrap() - cycle).abs() < 1e-6);
        for w in poses.windows(2) {
            assert_eq!(w[0]["to"], w[1]["from"]);
        }
        let carried = poses.iter().filter(|p| p["attached_to"] == "tool0").count();
        assert_eq!(2 * carried + 1, poses.len());
    }
    assert_eq!(scene["tool"].as_array().unwrap().len(), 3);

    // trajectory.csv
    let csv = read(&out, "trajectory.csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), points.len() + 1);
    assert_eq!(lines[0].split(',').count(), 26);
    assert!(lines[0].starts_with(&format!("time,pos_{}", names[0])));
    // the CSV's jerks are the JSON's
    let row: Vec<f64> = lines[lines.len() / 2]
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let mid = &points[lines.len() / 2 - 1];
    assert!((row[0] - mid["time_from_start"].as_f64().unwrap()).abs() < 1e-6);
    for (i, j) in mid["jerks"].as_array().unwrap().iter().enumerate() {
        assert!((row[19 + i] - j.as_f64().unwrap()).abs() < 1e-6, "jerk {i}");
    }
    let closed = lines[1..].iter().filter(|l| l.ends_with(",1")).count();
    assert!(closed > 0 && closed < points.len());

    // KRL: the main program calls one module; lines are LIN to E6POS, transfers PTP
    let src = read(&out, "HANOI.src");
    let dat = read(&out, "HANOI.dat");
    let module = read(&out, "HANOI_M01.src");
    let module_dat = read(&out, "HANOI_M01.dat");
    let waypoints = summary["waypoints"].as_u64().unwrap() as usize;
    let points_written =
        module_dat.matches("DECL E6AXIS XP").count() + module_dat.matches("DECL E6POS XP").count();
    assert_eq!(points_written, waypoints);
    assert_eq!(module_dat.matches("DECL E6POS XP").count(), 28);
    assert_eq!(module.matches("\nLIN XP").count(), 28);
    assert_eq!(
        module.matches("\nPTP XP").count() + module.matches("\nLIN XP").count(),
        waypoints
    );
    assert_eq!(module.matches("$OUT[1] = TRUE").count(), 7);
    assert_eq!(module.matches("$OUT[1] = FALSE").count(), 7);
    assert_eq!(module.matches("\nWAIT SEC ").count(), 14);
    assert!(src.contains("DEF HANOI( )") && src.trim_end().ends_with("END"));
    assert!(src.contains("\nHANOI_M01( )\n") && src.contains("\nPTP XHOME\n"));
    assert!(dat.contains("DEFDAT HANOI PUBLIC") && dat.trim_end().ends_with("ENDDAT"));
    let krl = &summary["krl"];
    assert_eq!(krl["modules"], 1);
    assert!(krl["max_line_deviation"].as_f64().unwrap() <= 1e-4);
    assert!(krl["least_clearance"].as_f64().unwrap() > 0.0);
    // the first KRL point (HOME and XP1) is the first sample, in degrees
    let q0: Vec<f64> = points[0]["positions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap().to_degrees())
        .collect();
    assert!(module_dat.contains(&format!("XP1={{A1 {:.4},A2 {:.4},", q0[0], q0[1])));
    assert!(dat.contains(&format!("XHOME={{A1 {:.4},A2 {:.4},", q0[0], q0[1])));
    // nothing else in the folder (the six files and tamp's manifest), nothing left beside it
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 7);
    assert!(out.join(".tamp-manifest").is_file());
    assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);

    // same inputs, same bytes, every file
    let again = root.path().join("again");
    assert!(tamp(&["plan", "-q", "-o", again.to_str().unwrap()])
        .status
        .success());
    for f in [
        "trajectory.json",
        "trajectory.csv",
        "HANOI.src",
        "HANOI.dat",
        "HANOI_M01.src",
        "HANOI_M01.dat",
        ".tamp-manifest",
    ] {
        assert_eq!(read(&out, f), read(&again, f), "{f} differs");
    }
}

#[test]
fn json_summary_and_disc_count() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("o");
    let run = tamp(&[
        "plan",
        "--json",
        "--discs",
        "2",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let s: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(s["moves"], 3);
    assert_eq!(s["discs"], 2);
    assert!(s["cycle_time_ratio"].as_f64().unwrap() > 0.0);
    // the references: jerk-free trapezoids are faster than jerk-limited S-curves, and neither
    // beats the planned trajectory by more than the jerk limit costs
    let (cycle, s_curves, trapezoids) = (
        s["cycle_time"].as_f64().unwrap(),
        s["point_to_point_cycle_time"].as_f64().unwrap(),
        s["trapezoid_cycle_time"].as_f64().unwrap(),
    );
    assert!(
        trapezoids > 0.0 && trapezoids < s_curves,
        "{trapezoids} vs {s_curves}"
    );
    assert!(cycle > trapezoids, "{cycle} vs {trapezoids}");
    let ratio = s["trapezoid_ratio"].as_f64().unwrap();
    assert!((ratio - cycle / trapezoids).abs() < 1e-12);
}

#[test]
fn impossible_cells_exit_2_or_1_when_infeasible_and_write_nothing() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let cases = [
        (
            "overlap.toml",
            "[[bars]]\nposition = [0.5, -0.2, 0.0]\n[[bars]]\nposition = [0.5, -0.195, 0.0]\n[[bars]]\nposition = [0.5, 0.2, 0.0]\n",
            "bars 1 and 2 overlap",
        ),
        ("wide.toml", "[discs]\nlargest = 0.3\n", "does not fit"),
        ("nan.toml", "[discs]\nthickness = nan\n", "discs.thickness = NaN"),
        ("typo.toml", "[discs]\ncuont = 3\n", "cuont"),
        // infeasible, not bad input: exit code 1 (as `tamp reach` says of it)
        (
            "far.toml",
            "[table]\ncenter = [0.9, 0.0]\nsize = [1.2, 1.2, 0.04]\n[[bars]]\nposition = [0.5, -0.2, 0.0]\n[[bars]]\nposition = [0.5, 0.0, 0.0]\n[[bars]]\nposition = [1.4, 0.2, 0.0]\n",
            "bar 3 at level 0 is out of reach",
        ),
        (
            "zone.toml",
            "[[speed_zones]]\nname = \"window\"\ncenter = [0.6, 0.0, 0.2]\nsize = [0.1, 0.1, 0.1]\nmax_speed = 0.0\n",
            "speed_zones[0].max_speed = 0: expected a value in [0.01, 10]",
        ),
    ];
    for (name, text, expect) in cases {
        let path = root.path().join(name);
        std::fs::write(&path, text).unwrap();
        let run = tamp(&[
            "plan",
            "--cell",
            path.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&run.stderr);
        let code = if name == "far.toml" { 1 } else { 2 };
        assert_eq!(run.status.code(), Some(code), "{name}: {err}");
        assert!(err.contains(expect), "{name}: {err}");
        assert!(!out.exists(), "{name}: wrote output");
    }
    // only the cell files are in the folder: no temporary folder left
    assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), cases.len());
}

#[test]
fn a_closed_pipe_on_stdout_ends_quietly_without_a_panic() {
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(["plan", "--discs", "2", "--json", "-o"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before the program prints anything (as `| head -c 0` would).
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!output.status.success() || stderr.is_empty(), "{stderr}");
}

#[test]
fn a_robot_of_ones_own_from_urdf_and_sidecar_plans_like_the_built_in_one() {
    // The Agilus given as files (a copy of the built-in description, relative to the cell
    // file) gives the same trajectory, byte for byte, as the built-in model.
    let root = tempfile::tempdir().unwrap();
    let agilus = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/src/agilus");
    for f in ["agilus.urdf", "agilus.toml"] {
        std::fs::copy(agilus.join(f), root.path().join(f)).unwrap();
    }
    let cell = root.path().join("own.toml");
    std::fs::write(
        &cell,
        "[robot]\nurdf = \"agilus.urdf\"\nsidecar = \"agilus.toml\"\n[discs]\ncount = 2\n",
    )
    .unwrap();
    let (own, built_in) = (root.path().join("own"), root.path().join("built_in"));
    let plan_own = || {
        tamp(&[
            "plan",
            "--cell",
            cell.to_str().unwrap(),
            "-q",
            "-o",
            own.to_str().unwrap(),
        ])
    };
    let r = plan_own();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = tamp(&[
        "plan",
        "--discs",
        "2",
        "-q",
        "-o",
        built_in.to_str().unwrap(),
    ]);
    assert!(r.status.success());
    assert_eq!(
        read(&own, "trajectory.csv"),
        read(&built_in, "trajectory.csv")
    );
    // A sidecar that is not there is named.
    std::fs::remove_file(root.path().join("agilus.toml")).unwrap();
    let r = plan_own();
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("agilus.toml"), "{err}");
}

#[test]
fn krl_names_are_checked_and_a_bad_one_writes_nothing() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("o");
    let o = out.to_str().unwrap();
    for name in ["bad-name", "A_NAME_OF_TWENTY_FIVE_CHR", "9LIVES"] {
        let run = tamp(&["plan", "-q", "--discs", "1", "--krl-name", name, "-o", o]);
        assert_eq!(run.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains("krl.name") && err.contains(name), "{err}");
    }
    // a speed zone's name with a newline would have injected a program line
    let cell = root.path().join("cell.toml");
    std::fs::write(
        &cell,
        "[[speed_zones]]\nname = \"window\\nPTP {A1 90}\"\ncenter = [0.6, 0.0, 0.2]\nsize = [0.1, 0.1, 0.1]\nmax_speed = 0.1\n",
    )
    .unwrap();
    let run = tamp(&["plan", "-q", "--cell", cell.to_str().unwrap(), "-o", o]);
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("speed_zones[0].name"), "{err}");
    assert!(!out.exists());
    // a good name names the files
    let run = tamp(&[
        "plan",
        "-q",
        "--discs",
        "1",
        "--krl-name",
        "TOWER_1",
        "-o",
        o,
    ]);
    assert!(run.status.success());
    for f in [
        "TOWER_1.src",
        "TOWER_1.dat",
        "TOWER_1_M01.src",
        "TOWER_1_M01.dat",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(read(&out, "TOWER_1.src").contains("DEF TOWER_1( )"));
}

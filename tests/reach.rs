//! End-to-end tests of `tamp reach`: verdicts, exit codes, JSON, the sweep's files, bad input.

use std::path::Path;
use std::process::{Command, Output};

fn tamp(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run tamp")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A valid layout whose row of bars stands 1.3 m from the robot: beyond the Agilus' reach.
const FAR_CELL: &str = r#"
[table]
center = [1.3, 0.0]
size = [0.5, 0.8, 0.04]

[[bars]]
position = [1.3, -0.2, 0.0]

[[bars]]
position = [1.3, 0.0, 0.0]

[[bars]]
position = [1.3, 0.2, 0.0]
"#;

#[test]
fn the_default_layout_is_workable_and_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let out = tamp(&["reach"], dir.path());
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("verdict: workable"), "{stdout}");
    for bar in 1..=3 {
        assert!(stdout.contains(&format!("bar {bar} at x")), "{stdout}");
    }
}

#[test]
fn json_gives_every_pose_and_the_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let out = tamp(&["reach", "--json"], dir.path());
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["workable"], true);
    assert_eq!(v["bars"].as_array().unwrap().len(), 3);
    let poses = v["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 12);
    for p in poses {
        assert!(p["solutions"].as_u64().unwrap() >= 1);
        assert_eq!(p["chosen"].as_array().unwrap().len(), 6);
        assert_eq!(p["limit_margins"].as_array().unwrap().len(), 6);
        assert!(p["condition"].as_f64().unwrap() >= 1.0);
    }
}

#[test]
fn an_out_of_reach_layout_exits_1_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("far.toml"), FAR_CELL).unwrap();
    let out = tamp(&["reach", "far.toml"], dir.path());
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("verdict: NOT workable: bar 1"), "{stdout}");
    assert!(stdout.contains("out of reach by"), "{stdout}");
    let out = tamp(&["reach", "far.toml", "--json"], dir.path());
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["workable"], false);
    assert_eq!(v["reason"]["kind"], "unreachable");
    assert_eq!(v["reason"]["bar"], 1);
}

#[test]
fn the_sweep_writes_a_heat_map_and_a_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = tamp(
        &[
            "reach",
            "--sweep",
            "x=0.3:1.2:0.3,y=-0.4:0.4:0.4",
            "--bar",
            "3",
        ],
        dir.path(),
    );
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("checked 12 layouts (4 × 3)"), "{stdout}");
    let csv = std::fs::read_to_string(dir.path().join("reach-sweep.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "x_m,y_m,workable,worst_limit_margin_rad,reason");
    assert_eq!(rows.len(), 13);
    // Bar 3 at x = 1.2 m is out of reach; somewhere nearer it is workable.
    assert!(rows
        .iter()
        .any(|r| r.starts_with("1.200000,") && r.contains(",0,")));
    assert!(rows.iter().any(|r| r.contains(",1,")), "{csv}");
    let svg = std::fs::read_to_string(dir.path().join("reach-sweep.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    assert_eq!(svg.matches("<rect").count(), 12);
}

#[test]
fn bad_input_gets_a_clear_error_and_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["reach", "--sweep", "x=0.3:0.6:0,y=0:0:1"], "step 0"),
        (&["reach", "--sweep", "x=0.6:0.3:0.1,y=0:0:1"], "is empty"),
        (
            &["reach", "--sweep", "x=0.3:0.6:0.1,y=0:0:1", "--bar", "4"],
            "bar 4 does not exist",
        ),
        (
            &["reach", "--sweep", "x=0.3:0.6:0.1,y=0:0:1", "--bar", "0"],
            "bar 0 does not exist",
        ),
        (
            &["reach", "--sweep", "x=0.3:0.6"],
            "expected x=MIN:MAX:STEP",
        ),
    ];
    for (args, want) in cases {
        let out = tamp(args, dir.path());
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
    }
    let out = tamp(&["reach", "no-such-cell.toml"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("no-such-cell.toml"));
}

#[test]
fn reach_and_plan_agree_on_a_workable_and_an_unworkable_layout() {
    let dir = tempfile::tempdir().unwrap();
    // Workable: it plans, and --report writes the report beside the other files.
    assert_eq!(tamp(&["reach"], dir.path()).status.code(), Some(0));
    let out = tamp(&["plan", "-q", "--report", "-o", "out"], dir.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let html = std::fs::read_to_string(dir.path().join("out/report.html")).unwrap();
    assert!(html.contains("Task sequence"));
    // Unworkable: plan fails, for the same reason.
    std::fs::write(dir.path().join("far.toml"), FAR_CELL).unwrap();
    let reach = text(&tamp(&["reach", "far.toml"], dir.path()).stdout);
    let verdict = reach
        .lines()
        .find(|l| l.starts_with("verdict:"))
        .unwrap()
        .to_owned();
    let why = &verdict[verdict.find("out of reach by").expect(&verdict)..];
    let out = tamp(
        &["plan", "--cell", "far.toml", "-q", "-o", "out2"],
        dir.path(),
    );
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(why), "reach: {verdict}\nplan: {stderr}");
    assert!(stderr.contains("bar 1"), "{stderr}");
}

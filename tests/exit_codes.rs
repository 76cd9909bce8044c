//! End to end: one exit code table for every command (0 done, 1 infeasible, 2 bad input or
//! usage), and with `--json` one JSON object on standard output for a failure.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn tamp_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run tamp")
}

/// A layout whose third bar is out of reach (`tamp reach` calls it not workable).
const FAR_CELL: &str = "[table]\ncenter = [0.9, 0.0]\nsize = [1.2, 1.2, 0.04]\n[[bars]]\nposition = [0.5, -0.2, 0.0]\n[[bars]]\nposition = [0.5, 0.0, 0.0]\n[[bars]]\nposition = [1.4, 0.2, 0.0]\n";

fn setup() -> tempfile::TempDir {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    std::fs::write(r.join("far.toml"), FAR_CELL).unwrap();
    std::fs::write(r.join("bad.toml"), "[discs]\ncount = 0\n").unwrap();
    std::fs::write(
        r.join("in.json"),
        r#"{"waypoints": [[0,-1.57,1.57,0,0,0],[0.5,-1.2,1.3,0.2,0.4,0.1]]}"#,
    )
    .unwrap();
    std::fs::write(r.join("bad.json"), r#"{"waypoints": [[0,0,0,0,0,0]]}"#).unwrap();
    root
}

#[test]
fn every_command_exits_0_done_1_infeasible_2_bad_input() {
    let root = setup();
    let r = root.path();
    let plan = tamp_in(r, &["plan", "--discs", "1", "-q", "-o", "out"]);
    assert!(plan.status.success());
    let cases: &[(&[&str], i32)] = &[
        (&["learn", "--discs", "2"], 0),
        (&["learn", "--discs", "0"], 2),
        (&["learn", "--discs", "2", "--gamma", "1.5"], 2),
        (&["fk", "--joints", "0,-1.57,1.57,0,0,0"], 0),
        (&["fk", "--joints", "0,0,0"], 2),
        (&["ik", "--pose", "500,0,500,0,90,0"], 0),
        (&["ik", "--pose", "5000,0,500,0,90,0"], 1),
        (&["ik", "--pose", "x,0,500,0,90,0"], 2),
        (&["plan", "--discs", "1", "-q", "-o", "out"], 0),
        (&["plan", "--cell", "far.toml", "-q", "-o", "o1"], 1),
        (&["plan", "--cell", "bad.toml", "-q", "-o", "o2"], 2),
        (&["plan", "--timing", "fast"], 2),
        (&["retime", "in.json"], 0),
        (&["retime", "bad.json"], 2),
        (&["retime", "in.json", "--period", "0"], 2),
        (&["reach"], 0),
        (&["reach", "far.toml"], 1),
        (&["reach", "bad.toml"], 2),
        (&["reach", "--sweep", "x=1:0:1,y=0:0:1"], 2),
        (&["report", "out/trajectory.json", "-o", "r.html"], 0),
        (&["report", "in.json", "-o", "r2.html"], 2),
        (&["nonsense"], 2),
    ];
    for (args, code) in cases {
        let o = tamp_in(r, args);
        assert_eq!(
            o.status.code(),
            Some(*code),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        if *code == 2 {
            assert!(!o.stderr.is_empty(), "{args:?}: no message");
        }
    }
    assert!(!r.join("o1").exists() && !r.join("o2").exists());
}

fn json_failure(o: &Output) -> Value {
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.lines().count(), 1, "one JSON line: {stdout}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let error = v["error"].as_str().unwrap();
    assert!(stderr.contains(error), "stderr {stderr} vs {error}");
    v
}

#[test]
fn with_json_a_failure_is_one_json_object_with_its_kind_and_fields() {
    let root = setup();
    let r = root.path();
    let o = tamp_in(r, &["plan", "--cell", "far.toml", "--json", "-o", "o"]);
    assert_eq!(o.status.code(), Some(1));
    let v = json_failure(&o);
    assert_eq!(v["kind"], "infeasible");
    assert_eq!(v["bar"], 3);
    assert_eq!(v["level"], 0);
    assert!(v["reason"].as_str().unwrap().contains("out of reach"));
    let o = tamp_in(r, &["plan", "--cell", "bad.toml", "--json", "-o", "o"]);
    assert_eq!(o.status.code(), Some(2));
    let v = json_failure(&o);
    assert_eq!(v["kind"], "input");
    assert_eq!(v["field"], "discs.count");
    std::fs::create_dir(r.join("mine")).unwrap();
    std::fs::write(r.join("mine/notes.txt"), "x").unwrap();
    let o = tamp_in(r, &["plan", "--json", "-o", "mine"]);
    let v = json_failure(&o);
    assert_eq!(
        (v["kind"].as_str(), o.status.code()),
        (Some("input"), Some(2))
    );
    assert_eq!(v["path"], "mine");
    for args in [
        &["fk", "--json", "--joints", "1,2"][..],
        &["learn", "--json", "--discs", "0"],
        &["retime", "--json", "bad.json"],
        &["reach", "--json", "--sweep", "x=1:0:1,y=0:0:1"],
        &["ik", "--json", "--pose", "1,2"],
    ] {
        let o = tamp_in(r, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert_eq!(json_failure(&o)["kind"], "input", "{args:?}");
    }
    let o = tamp_in(r, &["plan", "--json", "--no-such-flag"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(json_failure(&o)["kind"], "usage");
}

#[test]
fn retime_prints_a_one_line_summary_or_json() {
    let root = setup();
    let r = root.path();
    let o = tamp_in(r, &["retime", "in.json", "-o", "t.json"]);
    assert!(o.status.success());
    let line = String::from_utf8_lossy(&o.stdout);
    assert_eq!(line.lines().count(), 1, "{line}");
    assert!(
        line.starts_with("retimed 2 waypoints: ") && line.contains("wrote t.json"),
        "{line}"
    );
    let o = tamp_in(r, &["retime", "in.json", "-o", "t.json", "--json"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["waypoints"], 2);
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(r.join("t.json")).unwrap()).unwrap();
    assert_eq!(v["duration"], written["duration"]);
    assert_eq!(
        v["samples"].as_u64().unwrap() as usize,
        written["points"].as_array().unwrap().len()
    );
    assert!(
        written["stats"].get("solve_time").is_none(),
        "wall clock in the file"
    );
    // without -o the trajectory is standard output, the summary goes to stderr
    let o = tamp_in(r, &["retime", "in.json"]);
    let _: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).starts_with("retimed 2 waypoints"));
}

#[test]
fn a_huge_user_string_is_cut_in_the_message() {
    let root = setup();
    let r = root.path();
    let name = "x".repeat(10_000_000);
    std::fs::write(
        r.join("huge.toml"),
        format!("[robot]\nmodel = \"{name}\"\n"),
    )
    .unwrap();
    for args in [
        &["reach", "huge.toml"][..],
        &["plan", "--cell", "huge.toml", "--json", "-o", "o"],
    ] {
        let o = tamp_in(r, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(o.stderr.len() < 2_000, "{args:?}: {} bytes", o.stderr.len());
        assert!(String::from_utf8_lossy(&o.stderr).contains("more characters"));
        assert!(o.stdout.len() < 4_000, "{args:?}: {} bytes", o.stdout.len());
    }
}

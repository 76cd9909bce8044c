//! End-to-end: `tamp plan` on cells whose direct transfers between bars 1 and 3 are blocked
//! (tests/cells/detours_*.toml, carried detours allowed). Each detour piece is timed as one
//! smooth path, certified collision-free, and takes at most its cell's ratio ([`RATIOS`]) of the
//! same piece's motion time in the same cell without the obstacle
//! (tests/cells/detours_free.toml) under the same timing, the default (optimised: the detour
//! pieces with raised lines, as the direct pieces) and the blended; every plan validates
//! (exit 0: limits, and collisions at the cell's 1 mm resolution).

use std::path::Path;
use std::process::Command;

use serde_json::Value;

/// Per cell, the stated ratios: a piece's motion time over the same piece's without the
/// obstacle, at most, with the blended timing and with the default (optimised) one. Issue
/// 15's bar is 1.15. Measured on s10-detour (debug build, motion times from the events), worst
/// detour piece, blended / optimised: the post of blocked_1_3.toml 1.134 / 1.000 (before the
/// raised and lifted detours 1.142 / 1.262; stopping at each detour waypoint 1.59 blended);
/// the tall post 1.142 / 1.031 (1.224 / 1.355; stops 1.81); the box 1.072 / 1.000 (1.575 /
/// 1.743, its empty transfers back to bar 1 not certified smooth and keeping their stops
/// before the blended timing passing the detour's waypoints). The ratios are those with a
/// margin for the retiming's changes.
const RATIOS: [(&str, f64, f64); 3] = [
    ("detours_post.toml", 1.16, 1.05),
    ("detours_tall_post.toml", 1.17, 1.08),
    ("detours_box.toml", 1.1, 1.05),
];

/// The plan of `cell` (a file of tests/cells) with `--timing timing`: its trajectory.json.
fn plan_timed(cell: &str, out: &Path, timing: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/cells")
        .join(cell);
    let run = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(["plan", "--quiet", "--timing", timing, "--cell"])
        .arg(&path)
        .arg("-o")
        .arg(out)
        .output()
        .expect("run tamp");
    assert!(
        run.status.success(),
        "{cell}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(out.join("trajectory.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The plan of `cell` with the blended timing.
fn plan(cell: &str, out: &Path) -> Value {
    plan_timed(cell, out, "blended")
}

/// Per gripper-to-gripper piece: its motion time \[s\] (between the gripper events, less the
/// dwell).
fn motion_times(json: &Value) -> Vec<f64> {
    let dwell = json["cell"]["motion"]["gripper_dwell"].as_f64().unwrap();
    let cycle = json["summary"]["cycle_time"].as_f64().unwrap();
    let ends: Vec<f64> = json["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["time"].as_f64().unwrap())
        .chain([cycle])
        .collect();
    let mut start = 0.0;
    ends.iter()
        .map(|&end| {
            let d = end - start;
            start = end + dwell;
            d
        })
        .collect()
}

/// The summary's timing of every piece that moves.
fn timings(json: &Value) -> Vec<String> {
    json["summary"]["pieces"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|p| p["timing"].as_str().unwrap().to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// Asserts that every piece of `cell`'s plan with `--timing timing` takes at most `bound`
/// times the same piece of detours_free.toml's plan with that timing, that some piece is timed
/// as `detour` names it, and that the plan validated as timed first.
fn assert_ratios(root: &Path, timing: &str, cells: &[(&str, f64)], detour: &str) {
    let free = plan_timed("detours_free.toml", &root.join(timing), timing);
    let reference = motion_times(&free);
    assert!(
        !timings(&free).iter().any(|t| t.contains("detour")),
        "no detour without an obstacle"
    );
    for &(cell, bound) in cells {
        let json = plan_timed(cell, &root.join(format!("{timing}_{cell}")), timing);
        let times = motion_times(&json);
        assert_eq!(
            times.len(),
            reference.len(),
            "{cell}: the same task program"
        );
        let detours = timings(&json).iter().filter(|t| *t == detour).count();
        assert!(detours > 0, "{cell}: no piece timed as a {detour}");
        // no fallback: the plan as timed first validated
        assert_eq!(
            json["summary"]["line_tops_fallback"],
            Value::Bool(false),
            "{cell}"
        );
        assert_ne!(
            json["summary"]["stops_fallback"],
            Value::Bool(true),
            "{cell}"
        );
        let clearance = json["summary"]["least_clearance"]["distance"]
            .as_f64()
            .unwrap();
        assert!(clearance > 0.0, "{cell}: least clearance {clearance}");
        let mut worst: f64 = 0.0;
        for (i, (t, r)) in times.iter().zip(&reference).enumerate() {
            let ratio = t / r;
            worst = worst.max(ratio);
            assert!(
                ratio <= bound,
                "{cell} ({timing}): piece {i} takes {t:.4} s, {ratio:.3}× the {r:.4} s without \
                 the obstacle"
            );
        }
        println!("{cell} ({timing}): {detours} pieces timed as a {detour}, worst ratio {worst:.3}");
    }
}

#[test]
fn detour_pieces_take_at_most_the_ratio_of_the_same_pieces_without_the_obstacle() {
    let root = tempfile::tempdir().unwrap();
    let blended: Vec<(&str, f64)> = RATIOS.iter().map(|&(c, b, _)| (c, b)).collect();
    assert_ratios(root.path(), "blended", &blended, "smooth detour");
}

#[test]
fn with_the_default_timing_detour_pieces_take_at_most_the_ratio_and_raise_their_lines() {
    let root = tempfile::tempdir().unwrap();
    let optimised: Vec<(&str, f64)> = RATIOS.iter().map(|&(c, _, o)| (c, o)).collect();
    assert_ratios(root.path(), "optimised", &optimised, "detour, lines raised");
}

#[test]
fn the_default_timing_raises_the_detours_and_the_direct_pieces() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("post");
    let json = plan_timed("detours_post.toml", &out, "optimised");
    let named = timings(&json);
    let count = |name: &str| named.iter().filter(|t| *t == name).count();
    assert!(count("detour, lines raised") > 0, "{named:?}");
    assert!(count("blended, lines raised") > 0, "{named:?}");
    let blended = plan("detours_post.toml", &root.path().join("blended"));
    let cycle = |j: &Value| j["summary"]["cycle_time"].as_f64().unwrap();
    assert!(
        cycle(&json) < cycle(&blended),
        "{} {}",
        cycle(&json),
        cycle(&blended)
    );
    // the KRL program is written and checked (it keeps the detour's stops)
    let krl = &json["summary"]["krl"];
    assert!(krl["least_clearance"].as_f64().unwrap() > 0.0, "{krl}");
    assert!(out.join("HANOI.src").is_file());
}

/// The planner keeps `clearances.carried` between the carried disc and everything fixed on
/// its detours, as the KRL check of the program's PTP motions requires. Over a thin wall the
/// detour passed within that clearance (no contact, so the trajectory validated) and the KRL
/// program was refused: "HANOI_M01 XP7: the PTP motion's path brings disc_1 within its
/// clearance of wall", exit 2.
#[test]
fn a_detour_over_a_thin_wall_keeps_the_carried_clearance_and_its_krl_is_written() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("wall");
    let json = plan("detours_thin_wall.toml", &out);
    let detours = timings(&json)
        .iter()
        .filter(|t| t.contains("detour"))
        .count();
    assert!(detours > 0, "no detour over the wall: {:?}", timings(&json));
    let krl = &json["summary"]["krl"];
    assert!(krl["least_clearance"].as_f64().unwrap() > 0.0, "{krl}");
    let src = std::fs::read_to_string(out.join("HANOI.src")).unwrap();
    assert!(
        src.contains("HANOI_M01"),
        "the main program calls its module"
    );
    assert!(out.join("HANOI_M01.src").is_file());
}

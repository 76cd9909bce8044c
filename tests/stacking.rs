//! End-to-end: the stacking cells of `cells/` (places, parts, a task) learnt and planned by the
//! binary — each plan validated by tamp itself (limits at every sample, collisions at the cell's
//! 1 mm), its files written, its moves as few as a breadth-first search of the arrangement graph
//! finds; `tamp learn --cell`; and bad stacking cells refused with exit 2, naming the part, the
//! place or the rule.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use planner::cell::Cell;
use serde_json::Value;
use task::stacking::{breadth_first, Search, Stacking};

fn tamp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .output()
        .expect("run tamp")
}

fn cell_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("cells")
        .join(format!("{name}.toml"))
}

/// The fewest moves of the cell's task, by breadth-first search.
fn fewest_moves(name: &str) -> usize {
    let cell = Cell::load(&cell_path(name)).unwrap();
    let mut env = Stacking::new(&cell.stacking_task().unwrap()).unwrap();
    match breadth_first(&mut env, 1 << 22) {
        Search::Found { actions, .. } => actions.len(),
        other => panic!("{name}: {other:?}"),
    }
}

/// Plans `cells/<name>.toml` with `extra` options into `out`; the summary printed with --json.
fn plan_into(name: &str, out: &Path, extra: &[&str]) -> Value {
    let cell = cell_path(name);
    let mut args = vec![
        "plan",
        "--cell",
        cell.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    let run = tamp(&args);
    assert!(
        run.status.success(),
        "{name} {extra:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(out.join("trajectory.json").is_file());
    serde_json::from_slice(&run.stdout).unwrap()
}

/// Plans `cells/<name>.toml` and checks the plan; returns the summary printed with --json.
fn plans_end_to_end(name: &str) -> Value {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let cell = cell_path(name);
    let summary = plan_into(name, &out, &[]);
    let moves = summary["moves"].as_u64().unwrap() as usize;
    assert_eq!(moves, fewest_moves(name), "{name}: not the fewest moves");
    assert_eq!(summary["part_moves"].as_array().unwrap().len(), moves);
    // tamp validated every sample against the limits and checked the collisions
    assert!(summary["worst_limit_margin"]["margin"].as_f64().unwrap() >= 0.0);
    assert!(
        summary["collision_checks"].as_u64().unwrap() > 1000,
        "{name}"
    );
    let loaded = Cell::load(&cell).unwrap();
    assert_eq!(
        summary["discs"].as_u64().unwrap() as usize,
        loaded.parts.len()
    );
    // the KRL program too (tamp checked its own motion before writing it)
    for file in [
        "trajectory.json",
        "trajectory.csv",
        "HANOI.src",
        "HANOI.dat",
    ] {
        assert!(out.join(file).is_file(), "{name}: no {file}");
    }
    let trajectory: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trajectory.json")).unwrap())
            .unwrap();
    assert_eq!(trajectory["events"].as_array().unwrap().len(), 2 * moves);
    // the scene names the parts and the cell in the file keeps the places
    let scene: Vec<&str> = trajectory["scene"]["discs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["name"].as_str().unwrap())
        .collect();
    let parts: Vec<&str> = loaded.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(scene, parts);
    assert_eq!(
        trajectory["cell"]["places"].as_array().unwrap().len(),
        loaded.places.len()
    );
    // every part ends where the goal wants it: the last pose of each part's scene entry is
    // at one of its goal places' x, y
    let goal = loaded.task.as_ref().unwrap().goal.clone();
    for (place, names) in goal.stacks.iter().chain(goal.at.iter()) {
        let p = loaded.places.iter().find(|p| &p.name == place).unwrap();
        for n in names {
            let disc = trajectory["scene"]["discs"]
                .as_array()
                .unwrap()
                .iter()
                .find(|d| d["name"] == n.as_str())
                .unwrap();
            let last = disc["poses"].as_array().unwrap().last().unwrap();
            assert!(last.get("attached_to").is_none());
            let m = &last["pose"];
            let (x, y) = (m[0][3].as_f64().unwrap(), m[1][3].as_f64().unwrap());
            assert!(
                (x - p.position[0]).abs() < 1e-9 && (y - p.position[1]).abs() < 1e-9,
                "{name}: {n} ends at ({x}, {y}), not on {place}"
            );
        }
    }
    summary
}

#[test]
fn unstacking_with_one_buffer_plans() {
    let s = plans_end_to_end("unstacking");
    assert_eq!(s["moves"], 7);
    assert_eq!(s["part_moves"][0], "part_4 input -> buffer");
}

#[test]
fn sorting_into_bins_plans() {
    assert_eq!(plans_end_to_end("sorting")["moves"], 6);
}

#[test]
fn palletising_two_by_two_by_two_plans() {
    assert_eq!(plans_end_to_end("palletising")["moves"], 8);
}

#[test]
fn assembly_puts_the_cap_after_both_pins() {
    let s = plans_end_to_end("assembly");
    let moves: Vec<&str> = s["part_moves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    assert_eq!(moves.len(), 4);
    assert!(moves[3].starts_with("cap "), "{moves:?}");
    assert!(moves[0].starts_with("base "), "{moves:?}");
}

#[test]
fn hanoi_on_four_pegs_plans() {
    // Frame–Stewart: 8 rings on 4 pegs in 33 moves
    assert_eq!(plans_end_to_end("hanoi_4_pegs")["moves"], 33);
}

#[test]
fn hanoi_on_five_pegs_plans() {
    assert_eq!(plans_end_to_end("hanoi_5_pegs")["moves"], 15);
}

#[test]
fn learn_cell_prints_the_plan_by_name_and_the_fewest_moves() {
    let cell = cell_path("unstacking");
    let run = tamp(&["learn", "--cell", cell.to_str().unwrap(), "--json"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["optimal_moves"], 7);
    assert_eq!(report["optimised_moves"].as_array().unwrap().len(), 7);
    assert_eq!(report["optimised_moves"][3]["part"], "part_1");
    assert_eq!(report["optimised_moves"][3]["to"], "output");
    assert_eq!(report["places"][1], "buffer");
    // the same inputs give the same bytes
    let again = tamp(&["learn", "--cell", cell.to_str().unwrap(), "--json"]);
    assert_eq!(run.stdout, again.stdout);
    // a Hanoi cell is learnt with --discs
    let hanoi = Path::new(env!("CARGO_MANIFEST_DIR")).join("cells/default.toml");
    let run = tamp(&["learn", "--cell", hanoi.to_str().unwrap()]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("--discs"));
}

/// Writes `text` as a cell and plans it: the exit code and the error message.
fn plan_text(text: &str) -> (Option<i32>, String) {
    let root = tempfile::tempdir().unwrap();
    let path = root.path().join("cell.toml");
    std::fs::write(&path, text).unwrap();
    let out = root.path().join("out");
    let run = tamp(&[
        "plan",
        "--cell",
        path.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!out.exists(), "a refused plan wrote {}", out.display());
    (
        run.status.code(),
        String::from_utf8_lossy(&run.stderr).into_owned(),
    )
}

/// Two parts on an input, an output that holds one: part_2 on top can only go to the output,
/// which part_1 then never reaches.
const TWO_PLACES: &str = r#"
[[places]]
name = "input"
kind = "flat"
position = [0.5, -0.2, 0.0]
capacity = 2
[[places]]
name = "output"
kind = "flat"
position = [0.5, 0.2, 0.0]
capacity = 1
[[parts]]
name = "part_1"
shape = "cube"
dimensions = [0.04, 0.04, 0.04]
[[parts]]
name = "part_2"
shape = "cube"
dimensions = [0.04, 0.04, 0.04]
[task]
initial = { input = ["part_1", "part_2"] }
goal.at = { output = ["part_1"] }
"#;

fn example(name: &str) -> String {
    std::fs::read_to_string(cell_path(name)).unwrap()
}

#[test]
fn bad_stacking_cells_are_refused_with_exit_2_naming_part_place_and_rule() {
    let unstacking = example("unstacking");
    let assembly = example("assembly");
    let far = unstacking
        .replace("position = [0.5, 0.2, 0.0]", "position = [0.95, 0.2, 0.0]")
        .replace(
            "\n[task]\n",
            "\n[table]\ncenter = [0.7, 0.0]\nsize = [1.0, 0.8, 0.04]\n\n[task]\n",
        );
    let twice = unstacking.replace(
        "\n[task]\n",
        "\n[[parts]]\nname = \"part_2\"\nshape = \"cube\"\ndimensions = [0.04, 0.04, 0.04]\n\n[task]\n",
    );
    let cases: Vec<(String, &[&str])> = vec![
        // a part larger than its slot: without max_size the base may go to a pin's slot
        (
            assembly.replace("max_size = 16\n", ""),
            &["part base at place tray_pin_1", "larger than its slot"],
        ),
        (
            unstacking.replace("position = [0.5, 0.0, 0.0]", "position = [0.5, -0.15, 0.0]"),
            &["places input and buffer", "footprints overlap"],
        ),
        (twice, &["part part_2", "listed twice"]),
        (far, &["place output", "out of reach"]),
        // the cap placed before pin_1 but resting only on pins, pin_1 only on the base or
        // pin_2: no stack of the four at the fixture keeps the rules
        (
            assembly.replace(
                "before = [{ first = \"pin_1\", then = \"cap\" }, { first = \"pin_2\", then = \"cap\" }]",
                "before = [{ first = \"cap\", then = \"pin_1\" }, { first = \"pin_2\", then = \"cap\" }]",
            ),
            &[
                "[task]",
                "goal is unreachable: parts base, pin_1, pin_2, cap must all stand at place \"fixture\"",
                "keeps rule rest = table and rule before (cap before pin_1, pin_2 before cap)",
                "the longest that does holds",
            ],
        ),
        // the same as an exact goal stack: the cap above pin_1, but pin_1 after the cap
        (
            assembly
                .replace("goal.at = { fixture = [", "goal.stacks = { fixture = [")
                .replace(
                    "before = [{ first = \"pin_1\", then = \"cap\" }, { first = \"pin_2\", then = \"cap\" }]",
                    "before = [{ first = \"cap\", then = \"pin_1\" }]",
                ),
            &["part \"cap\" must rest on \"pin_1\"", "\"pin_1\" must be placed after \"cap\""],
        ),
        // a cycle of precedences
        (
            assembly.replace(
                "{ first = \"pin_2\", then = \"cap\" }",
                "{ first = \"cap\", then = \"pin_1\" }",
            ),
            &["precedences form a cycle", "pin_1 before cap before pin_1"],
        ),
        // a goal stack the rest rule forbids
        (
            unstacking.replace("rules.rest = \"any\"", "rules.rest = \"smaller_on_larger\""),
            &["has part \"part_2\" resting on \"part_1\"", "smaller_on_larger"],
        ),
        // more parts in the goal than the place holds
        (
            unstacking.replace(
                "position = [0.5, 0.2, 0.0]\nsize = [0.1, 0.1]\ncapacity = 4",
                "position = [0.5, 0.2, 0.0]\nsize = [0.1, 0.1]\ncapacity = 3",
            ),
            &["the goal puts 4 parts on place \"output\", whose capacity is 3"],
        ),
        // the top part must make way, but every other place is forbidden to it
        (
            unstacking
                .replace(
                    "goal.stacks = { output = [\"part_1\", \"part_2\", \"part_3\", \"part_4\"] }",
                    "goal.stacks = { output = [\"part_1\", \"part_2\", \"part_3\"] }",
                )
                .replace(
                    "rules.rest = \"any\"",
                    "rules.rest = \"any\"\nrules.never = [{ part = \"part_4\", place = \"buffer\" }, { part = \"part_4\", place = \"output\" }]",
                ),
            &[
                "part \"part_4\" must leave place \"input\", but no other place takes it",
                "buffer is forbidden to it (rule never); output is forbidden to it (rule never)",
            ],
        ),
        // the part on top fills the only other place: the one below never gets out
        (
            TWO_PLACES.to_owned(),
            &["in none of the 2 arrangements reachable", "part \"part_1\" at place \"output\""],
        ),
        (
            unstacking.replacen("shape = \"cube\"", "shape = \"ring\"\nhole = 0.05", 1),
            &["part part_1", "hole diameter 0.0500 m is not smaller"],
        ),
        (
            example("hanoi_4_pegs").replacen("shape = \"ring\"", "shape = \"cylinder\"", 1),
            &["part disc_1 at place peg_1", "only rings are threaded on a peg"],
        ),
        (
            unstacking.replace("initial = { input", "initial = { nowhere"),
            &["nowhere"],
        ),
    ];
    for (text, words) in cases {
        let (code, message) = plan_text(&text);
        assert_eq!(code, Some(2), "{words:?}: {message}");
        for w in words {
            assert!(message.contains(w), "{w:?} not in: {message}");
        }
        assert!(!message.contains("panicked"), "{message}");
    }
}

#[test]
fn reach_checks_every_place_of_a_stacking_cell() {
    let cell = cell_path("palletising");
    let run = tamp(&["reach", cell.to_str().unwrap(), "--json"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["workable"], true);
    let places = report["places"].as_array().unwrap();
    assert_eq!(places.len(), 5);
    assert_eq!(places[1]["place"], "column_1");
    assert_eq!(places[0]["poses"].as_array().unwrap().len(), 3);
    // a place too far is not workable (exit 1), and named
    let root = tempfile::tempdir().unwrap();
    let far = root.path().join("far.toml");
    let text = example("palletising")
        .replace(
            "position = [0.6, 0.18, 0.02]",
            "position = [1.0, 0.18, 0.02]",
        )
        .replace(
            "\n[task]\n",
            "\n[table]\ncenter = [0.7, 0.0]\nsize = [1.0, 0.8, 0.04]\n\n[task]\n",
        );
    std::fs::write(&far, text).unwrap();
    let run = tamp(&["reach", far.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        text.contains("place column_4 at x 1.000 m") && text.contains("NOT workable"),
        "{text}"
    );
    // bars are a Hanoi cell's; a cycle time without a sweep is tamp plan's
    for extra in [
        &["--bar", "1", "--sweep", "x=0.4:0.5:0.1,y=0:0:1"][..],
        &["--cycle-time"][..],
    ] {
        let mut args = vec!["reach", cell.to_str().unwrap()];
        args.extend_from_slice(extra);
        let run = tamp(&args);
        assert_eq!(run.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains("stacking cell"), "{extra:?}: {err}");
    }
}

/// Plans `cells/<name>.toml` with extra options; the summary printed with --json.
fn plan_json(name: &str, extra: &[&str]) -> Value {
    let root = tempfile::tempdir().unwrap();
    plan_into(name, &root.path().join("out"), extra)
}

#[test]
fn motion_in_the_loop_plans_a_stacking_cell_in_the_fewest_moves_the_robot_can_make() {
    for name in ["unstacking", "assembly"] {
        let summary = plan_json(name, &["--feasibility", "motion"]);
        let moves = summary["moves"].as_u64().unwrap() as usize;
        // every move is possible in these cells, so the fewest the robot can make are the
        // fewest the rules allow
        assert_eq!(moves, fewest_moves(name), "{name}");
        assert!(summary["worst_limit_margin"]["margin"].as_f64().unwrap() >= 0.0);
        assert!(
            summary["collision_checks"].as_u64().unwrap() > 1000,
            "{name}"
        );
        let l = &summary["in_the_loop"];
        assert_eq!(l["feasibility"], "motion", "{name}");
        assert_eq!(l["moves"].as_u64().unwrap() as usize, moves);
        assert!(l["calls"]["lines"].as_u64().unwrap() > 0, "{name}: {l}");
        assert!(l["calls"]["transfers"].as_u64().unwrap() > 0, "{name}: {l}");
        assert_eq!(l["avoided"].as_array().unwrap().len(), 0, "{name}: {l}");
    }
}

#[test]
fn a_post_between_input_and_output_makes_motion_in_the_loop_go_through_the_buffer() {
    // the carried direct transfer input <-> output hits the post, and detours with a part are
    // forbidden: the rules-only plan fails naming the place and the part, motion in the loop
    // finds the plan through the buffer
    let text = example("unstacking")
        + "\n[motion]\ncarry_detours = false\n\n[[obstacles]]\nname = \"post\"\ncenter = [0.5875, 0.0, 0.09]\nsize = [0.025, 0.02, 0.18]\n";
    let (code, message) = plan_text(&text);
    assert_eq!(code, Some(1), "{message}");
    assert!(
        message.contains("the direct transfer to place output carrying part part_1 collides"),
        "{message}"
    );
    let root = tempfile::tempdir().unwrap();
    let cell = root.path().join("blocked.toml");
    std::fs::write(&cell, &text).unwrap();
    let out = root.path().join("out");
    let run = tamp(&[
        "plan",
        "--cell",
        cell.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
        "--feasibility",
        "motion",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: Value = serde_json::from_slice(&run.stdout).unwrap();
    let moves: Vec<&str> = summary["part_moves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    // one move more than the fewest the rules allow: every part goes through the buffer
    assert_eq!(moves.len(), fewest_moves("unstacking") + 1, "{moves:?}");
    assert!(
        moves
            .iter()
            .all(|m| !m.contains("input -> output") && !m.contains("output -> input")),
        "{moves:?}"
    );
    assert!(summary["worst_limit_margin"]["margin"].as_f64().unwrap() >= 0.0);
    let avoided = summary["in_the_loop"]["avoided"].as_array().unwrap();
    assert!(!avoided.is_empty());
    for a in avoided {
        // places 1 (input) and 3 (output)
        assert_eq!(
            a["from"][0]
                .as_u64()
                .unwrap()
                .abs_diff(a["to"][0].as_u64().unwrap()),
            2,
            "{a}"
        );
        // named by the cell: the part, the places, and a message in their names
        assert!(a["part"].as_str().unwrap().starts_with("part_"), "{a}");
        let places = [
            a["places"][0].as_str().unwrap(),
            a["places"][1].as_str().unwrap(),
        ];
        assert!(
            places == ["input", "output"] || places == ["output", "input"],
            "{a}"
        );
        let reason = a["reason"].as_str().unwrap();
        assert!(
            reason.contains("place input") && reason.contains("place output"),
            "{reason}"
        );
        assert!(
            reason.contains("of part part_") && reason.contains("with a part"),
            "{reason}"
        );
        assert!(
            !reason.contains("bar ") && !reason.contains("disc"),
            "{reason}"
        );
    }
    // and so are the summary's lines
    let out = root.path().join("out_text");
    let run = tamp(&[
        "plan",
        "--cell",
        cell.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--feasibility",
        "motion",
    ]);
    assert!(run.status.success());
    let text = String::from_utf8_lossy(&run.stdout);
    let lines: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("avoided moves ("))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .collect();
    assert_eq!(lines.len(), avoided.len(), "{text}");
    for line in lines {
        assert!(
            line.contains("e.g. part part_") && line.contains(" place input level "),
            "{line}"
        );
        assert!(!line.contains("bar ") && !line.contains("disc"), "{line}");
    }
}

#[test]
fn time_costs_on_a_stacking_cell_predict_the_cycle_time_tamp_plan_then_validates() {
    let summary = plan_json("unstacking", &["--task-costs", "time"]);
    let moves = summary["moves"].as_u64().unwrap() as usize;
    assert!(moves >= fewest_moves("unstacking"));
    let l = &summary["in_the_loop"];
    assert_eq!(l["task_costs"], "time");
    let predicted = l["predicted_cycle_time"].as_f64().unwrap();
    let cycle = summary["cycle_time"].as_f64().unwrap();
    // the model times the pieces as the blended timing does: the prediction is the plan's
    // cycle time up to the line tops the validation may have made stop
    assert!(
        (predicted - cycle).abs() <= 0.05 * cycle,
        "predicted {predicted} s, planned {cycle} s"
    );
    let fewest = &l["fewest_moves"];
    assert_eq!(
        fewest["moves"].as_u64().unwrap() as usize,
        fewest_moves("unstacking")
    );
    // the time-cost plan is never predicted slower than the fewest-moves plan
    assert!(predicted <= fewest["predicted_cycle_time"].as_f64().unwrap() + 1e-9);
    assert!(summary["worst_limit_margin"]["margin"].as_f64().unwrap() >= 0.0);
}

/// Runs a reach sweep of `cells/<name>.toml` with `extra`; exit code, CSV text, SVG text.
fn sweep(name: &str, extra: &[&str]) -> (Option<i32>, String, String, String) {
    let root = tempfile::tempdir().unwrap();
    let (csv, svg) = (root.path().join("s.csv"), root.path().join("s.svg"));
    let cell = cell_path(name);
    let mut args = vec![
        "reach",
        cell.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let run = tamp(&args);
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default();
    (
        run.status.code(),
        read(&csv),
        read(&svg),
        String::from_utf8_lossy(&run.stderr).into_owned(),
    )
}

#[test]
fn a_sweep_moves_one_place_or_the_whole_layout_of_a_stacking_cell() {
    // the output place along x: near the robot workable, 1.5 m away out of reach
    let (code, csv, svg, err) = sweep(
        "unstacking",
        &["--sweep", "x=0.4:1.6:0.6,y=0.2:0.2:1", "--place", "output"],
    );
    assert_eq!(code, Some(0), "{err}");
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(
        csv.lines().next().unwrap(),
        "x_m,y_m,workable,worst_limit_margin_rad,reason"
    );
    let xs: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(xs, ["0.400000", "1.000000", "1.600000"], "{csv}");
    assert!(rows.iter().all(|r| r[1] == "0.200000"), "{csv}");
    assert_eq!(rows[0][2], "1", "{csv}");
    assert!(rows[0][3].parse::<f64>().unwrap() > 0.0, "{csv}");
    // x = 1.6 m is off the table (invalid) or out of reach, and the reason names the place
    assert_eq!(rows[2][2], "0", "{csv}");
    assert!(rows[2][4..].join(",").contains("output"), "{csv}");
    assert!(svg.contains("Where place output may stand: "), "{svg}");
    assert!(
        svg.contains("place-as-given"),
        "the places as given are drawn"
    );
    // the whole layout with the table: its centre at x 0.5 m workable, at 1.4 m out of reach
    let (code, csv, svg, err) = sweep("unstacking", &["--sweep", "x=0.5:1.4:0.9,y=0:0:1"]);
    assert_eq!(code, Some(0), "{err}");
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2, "{csv}");
    assert_eq!((rows[0][0], rows[0][2]), ("0.500000", "1"), "{csv}");
    assert_eq!((rows[1][0], rows[1][2]), ("1.400000", "0"), "{csv}");
    let reason = rows[1][4..].join(",");
    assert!(
        reason.contains("place input") && !reason.contains("invalid layout"),
        "unreachable, not invalid: {reason}"
    );
    assert!(
        svg.contains("Where the layout of places may stand: 1 of 2"),
        "{svg}"
    );
    // an unknown place is refused, naming the places there are
    let (code, _, _, err) = sweep(
        "unstacking",
        &["--sweep", "x=0.4:0.5:0.1,y=0:0:1", "--place", "nowhere"],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("nowhere") && err.contains("input, buffer, output"),
        "{err}"
    );
}

#[test]
fn a_plan_that_fails_on_a_stacking_cell_names_its_places_and_parts() {
    // pegs taller than the gripper clears over the lowest ring: the gripper body hits a peg
    let text = example("hanoi_4_pegs").replace("height = 0.085", "height = 0.1");
    let (code, message) = plan_text(&text);
    assert_eq!(code, Some(1), "{message}");
    assert!(
        message.contains("gripper_body") && message.contains("peg_"),
        "{message}"
    );
    assert!(
        message.contains("bar numbers are its places: 1 peg_1, 2 peg_2")
            && message.contains("disc numbers its parts: 1 disc_1"),
        "{message}"
    );
}

#[test]
fn a_stacking_sweep_predicts_the_cycle_time_of_every_workable_layout() {
    // the buffer along x: three workable layouts, each timed with the fewest moves; the cell
    // as given is timed as tamp plan times it
    let root = tempfile::tempdir().unwrap();
    let file = |n: &str| root.path().join(n).to_str().unwrap().to_owned();
    let cell = cell_path("unstacking");
    let run = |grid: &str, extra: &[&str]| {
        let (csv, svg, cycle_svg) = (file("s.csv"), file("s.svg"), file("c.svg"));
        let mut args = vec![
            "reach",
            cell.to_str().unwrap(),
            "--sweep",
            grid,
            "--place",
            "buffer",
            "--cycle-time",
            "--csv",
            &csv,
            "--svg",
            &svg,
            "--cycle-svg",
            &cycle_svg,
            "--json",
        ];
        args.extend_from_slice(extra);
        let run = tamp(&args);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        assert!(std::fs::read_to_string(&cycle_svg)
            .unwrap()
            .contains("<svg"));
        let summary: Value = serde_json::from_slice(&run.stdout).unwrap();
        (summary, std::fs::read_to_string(&csv).unwrap())
    };
    let (summary, csv) = run("x=0.45:0.55:0.05,y=0:0:1", &[]);
    assert_eq!(
        csv.lines().next().unwrap(),
        "x_m,y_m,workable,worst_limit_margin_rad,cycle_time_s,moves,reason"
    );
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 3, "{csv}");
    let fewest = fewest_moves("unstacking");
    let times: Vec<f64> = rows
        .iter()
        .map(|r| {
            assert_eq!(r[2], "1", "{csv}");
            assert_eq!(r[5].parse::<usize>().unwrap(), fewest, "{csv}");
            r[4].parse().unwrap()
        })
        .collect();
    assert!(times.iter().all(|&t| t > 1.0), "{csv}");
    // where the buffer stands changes the motion, so the time
    assert!((times[0] - times[2]).abs() > 1e-3, "{csv}");
    let c = &summary["cycle_time"];
    assert_eq!(c["task_costs"], "moves");
    assert_eq!(c["timed"], 3);
    let given = c["given_cell"]["predicted"]["cycle_time"].as_f64().unwrap();
    // x 0.5 m is where the buffer stands in the cell: the same layout, the same time
    assert!((given - times[1]).abs() < 1e-6, "{given} {csv}");
    let planned = plan_json("unstacking", &[])["cycle_time"].as_f64().unwrap();
    assert!(
        (given - planned).abs() <= 1e-6 * planned,
        "predicted {given} s, tamp plan {planned} s"
    );
    // the time-cost plan of one layout: never predicted slower than the fewest moves (the CSV
    // rounds to 1 µs)
    let (summary, csv) = run("x=0.5:0.5:1,y=0:0:1", &["--task-costs", "time"]);
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let timed: f64 = row[4].parse().unwrap();
    assert!(timed <= given + 1e-6, "{timed} > {given}");
    assert_eq!(summary["cycle_time"]["task_costs"], "time");
}

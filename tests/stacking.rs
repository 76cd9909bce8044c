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

/// Plans `cells/<name>.toml` and checks the plan; returns the summary printed with --json.
fn plans_end_to_end(name: &str) -> Value {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let cell = cell_path(name);
    let run = tamp(&[
        "plan",
        "--cell",
        cell.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        run.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: Value = serde_json::from_slice(&run.stdout).unwrap();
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
    for file in ["trajectory.json", "trajectory.csv"] {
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
        // the cap placed before pin_1 but resting on a pin: no sequence reaches the goal (the
        // task layer says so; it does not yet name the rules that clash)
        (
            assembly.replace(
                "before = [{ first = \"pin_1\", then = \"cap\" }, { first = \"pin_2\", then = \"cap\" }]",
                "before = [{ first = \"cap\", then = \"pin_1\" }, { first = \"pin_2\", then = \"cap\" }]",
            ),
            &["[task]", "goal is unreachable"],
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
    // sweeps are a Hanoi cell's
    let run = tamp(&[
        "reach",
        cell.to_str().unwrap(),
        "--sweep",
        "x=0.4:0.5:0.1,y=0:0:1",
    ]);
    assert_eq!(run.status.code(), Some(2));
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

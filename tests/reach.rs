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
    assert_eq!(svg.matches("<rect class=\"layout\"").count(), 12);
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
    // the same exit code as reach's verdict: infeasible
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains(why), "reach: {verdict}\nplan: {stderr}");
    assert!(stderr.contains("bar 1"), "{stderr}");
}

// ---- reach and plan agree, collisions included (library calls: no process per layout) ----

use planner::cell::Cell;
use planner::pipeline::{plan, PlanError, PlanOptions};
use planner::reach::{check_layout, robot_for_cell, ReachFailure, ReachOptions, SweepSpec};

/// Whether reach's failure and plan's error are the same reason: the same bodies in contact,
/// the same bar out of reach, the same transfer, the same world or cell error.
fn same_reason(f: &ReachFailure, e: &PlanError) -> bool {
    match (f, e) {
        (ReachFailure::Collision { a, b, .. }, PlanError::Collision { a: pa, b: pb, .. }) => {
            (a, b) == (pa, pb)
        }
        (
            ReachFailure::Unreachable { bar, .. } | ReachFailure::ConfigurationChange { bar, .. },
            PlanError::Unreachable { bar: pb, .. } | PlanError::ConfigurationJump { bar: pb, .. },
        ) => bar == pb,
        (
            ReachFailure::NoTransfer { bar, disc, .. },
            PlanError::NoTransfer {
                bar: pb, disc: pd, ..
            },
        ) => (bar, disc) == (pb, pd),
        (
            ReachFailure::NoTransfer {
                bar,
                disc,
                detours_forbidden: true,
                ..
            },
            PlanError::CarriedDetourForbidden {
                bar: pb, disc: pd, ..
            },
        ) => (bar, disc) == (pb, pd),
        (ReachFailure::TransferBlocked { message, .. }, PlanError::World(w)) => {
            *message == w.to_string()
        }
        (ReachFailure::InvalidLayout { message }, PlanError::Cell(c)) => *message == c.to_string(),
        _ => false,
    }
}

/// Checks `cell` with reach and plans it: both workable, or both failing for the same reason.
/// Returns reach's failure.
fn agree(cell: &Cell) -> Option<ReachFailure> {
    let robot = robot_for_cell(cell).unwrap();
    let reach = check_layout(cell, &robot, &ReachOptions::default());
    let planned = plan(cell, &PlanOptions::default());
    match (&reach.reason, planned) {
        (None, Ok(p)) => {
            assert!(reach.workable);
            assert_eq!(p.output.summary.moves, reach.task.as_ref().unwrap().moves);
            None
        }
        (Some(f), Err(e)) => {
            assert!(!reach.workable);
            assert!(
                same_reason(f, &e),
                "reach: {f}\nplan: {e} ({e:?})\nbars {:?}",
                cell.bars.iter().map(|b| b.position).collect::<Vec<_>>()
            );
            Some(f.clone())
        }
        (r, p) => panic!(
            "reach and plan disagree: reach {:?}, plan {:?}",
            r.as_ref().map(ToString::to_string),
            p.map(|_| "planned").map_err(|e| e.to_string())
        ),
    }
}

#[test]
fn a_fixture_the_open_gripper_hits_is_unworkable_for_reach_and_plan() {
    // A small sensor block beside bar 3, lower than the bar: the fingers, open around a disc
    // going down to level 0, hit it.
    let mut cell = Cell::default();
    cell.obstacles.push(planner::cell::Fixture {
        name: "sensor".into(),
        center: [0.565, 0.2, 0.015],
        size: [0.02, 0.02, 0.03],
    });
    let f = agree(&cell).expect("unworkable");
    match &f {
        ReachFailure::Collision {
            bar, level, b, a, ..
        } => {
            assert_eq!((*bar, *level, b.as_str()), (3, 0, "sensor"), "{f}");
            assert!(a.starts_with("finger"), "{f}");
        }
        other => panic!("{other}"),
    }
    let text = f.to_string();
    assert!(text.contains("bar 3, level 0, place of disc 1"), "{text}");
    assert!(text.contains("collision between finger"), "{text}");
    // A little further out, the fingers pass it: both plan.
    cell.obstacles[0].center[0] = 0.6;
    assert_eq!(agree(&cell), None);
}

#[test]
fn a_bar_too_close_behind_another_is_unworkable_for_reach_and_plan() {
    // Bar 3 6.5 mm further than the widest disc behind bar 2: picking a disc from bar 2, a
    // finger comes down onto the largest disc resting on bar 3.
    let mut cell = Cell::default();
    cell.bars[2].position = [0.6, 0.0, 0.0];
    let f = agree(&cell).expect("unworkable");
    assert!(
        matches!(&f, ReachFailure::Collision { bar: 2, disc: 2, action: "pick", b, .. } if b == "disc_3"),
        "{f}"
    );
    // 1 cm further: free.
    cell.bars[2].position = [0.61, 0.0, 0.0];
    assert_eq!(agree(&cell), None);
}

#[test]
fn a_transfer_that_cannot_be_made_is_unworkable_for_reach_and_plan() {
    let cell = Cell::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/cells/blocked_1_3.toml"
    )))
    .unwrap();
    let f = agree(&cell).expect("unworkable");
    assert!(
        matches!(
            f,
            ReachFailure::NoTransfer {
                bar: 3,
                carrying: true,
                detours_forbidden: true,
                ..
            }
        ),
        "{f}"
    );
}

#[test]
fn reach_and_plan_agree_over_a_grid_of_layouts() {
    // Bar 3 moved over points of a sweep grid: workable, a finger on a disc of a neighbouring
    // bar (in front of and behind bar 2), out of reach, off the table. n = 2 keeps it short.
    let cell = Cell::default().with_discs(2);
    let (x, y) = planner::reach::parse_grid("x=0.4:0.9:0.1,y=0:0.4:0.1").unwrap();
    let spec = SweepSpec { x, y, bar: Some(3) };
    let mut kinds = std::collections::BTreeSet::new();
    let mut workable = 0;
    for (x, y) in [
        (0.4, 0.0),
        (0.6, 0.0),
        (0.7, 0.0),
        (0.5, 0.2),
        (0.6, 0.3),
        (0.8, 0.4),
        (0.9, 0.1),
    ] {
        match agree(&spec.layout(&cell, x, y)) {
            None => workable += 1,
            Some(f) => {
                kinds.insert(
                    format!("{f:?}")
                        .split([' ', '{'])
                        .next()
                        .unwrap()
                        .to_owned(),
                );
            }
        }
    }
    assert!(workable >= 2, "{workable}");
    // collisions, unreachable poses and invalid layouts all occur
    assert_eq!(kinds.len(), 3, "{kinds:?}");
}

#[test]
fn reach_walks_from_the_approach_joints_plan_stands_at() {
    let cell = Cell::default();
    let robot = robot_for_cell(&cell).unwrap();
    let reach = check_layout(&cell, &robot, &ReachOptions::default());
    let above = planner::pipeline::approach_joints(&cell, &robot);
    let p = plan(&cell, &PlanOptions::default()).unwrap();
    let targets: Vec<[f64; 6]> = p
        .output
        .krl
        .iter()
        .filter_map(|s| match s {
            planner::export::KrlStep::Ptp { target, .. } => Some(*target),
            _ => None,
        })
        .collect();
    assert_eq!(targets[0], above[0].unwrap(), "the plan starts above bar 1");
    for bar in 1..=3u8 {
        let q = above[usize::from(bar) - 1].unwrap();
        let pose = reach
            .poses
            .iter()
            .find(|p| p.bar == bar && p.level.is_none())
            .unwrap();
        assert_eq!(pose.chosen, Some(q), "bar {bar}");
        // plan goes to exactly these joints before each pick and place at this bar
        assert!(
            targets.contains(&q),
            "bar {bar}: {q:?} not among plan's targets"
        );
    }
}

#[test]
fn the_reason_is_the_bar_plan_meets_first_and_unused_bars_do_not_count() {
    // Bars 2 and 3 both 1.3 m out, beyond reach, on a larger table.
    let mut cell = Cell::default();
    cell.table.center = [0.9, 0.0];
    cell.table.size = [1.2, 1.2, 0.04];
    cell.bars[1].position = [1.3, 0.0, 0.0];
    cell.bars[2].position = [1.3, 0.2, 0.0];
    // Three discs: the first move goes to bar 3, so plan meets bar 3 first.
    assert_eq!(agree(&cell).unwrap().bar(), Some(3));
    // Two discs: the first move goes to bar 2.
    assert_eq!(agree(&cell.clone().with_discs(2)).unwrap().bar(), Some(2));
    // One disc, bar 3 back in reach: the task never uses bar 2, so it does not count.
    let mut one = cell.with_discs(1);
    one.bars[2].position = [0.5, 0.2, 0.0];
    assert_eq!(agree(&one), None);
    let robot = robot_for_cell(&one).unwrap();
    let r = check_layout(&one, &robot, &ReachOptions::default());
    assert!(!r.bars[1].workable);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.starts_with("bar 2 is not used")),
        "{:?}",
        r.warnings
    );
}

/// The default cell with two discs.
const TWO_DISCS: &str = "[discs]\ncount = 2\n";

/// `tamp reach CELL --cycle-time [--task-costs COSTS] --json`: the predicted cycle time and
/// moves.
fn reach_cycle_time(cell: &str, costs: &str, dir: &Path) -> (f64, u64) {
    let out = tamp(
        &[
            "reach",
            cell,
            "--cycle-time",
            "--task-costs",
            costs,
            "--json",
        ],
        dir,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["workable"], true);
    let c = &v["cycle_time"];
    assert_eq!(c["task_costs"], costs);
    let p = &c["predicted"];
    (
        p["cycle_time"].as_f64().unwrap_or_else(|| panic!("{c}")),
        p["moves"].as_u64().unwrap(),
    )
}

/// `tamp plan --cell CELL [--task-costs COSTS] --json`: the planned cycle time and moves.
fn plan_cycle_time(cell: &str, costs: &str, dir: &Path) -> (f64, u64) {
    let out = tamp(
        &[
            "plan",
            "--cell",
            cell,
            "--task-costs",
            costs,
            "--json",
            "-o",
            "out",
        ],
        dir,
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (
        v["cycle_time"].as_f64().unwrap(),
        v["moves"].as_u64().unwrap(),
    )
}

#[test]
fn the_predicted_cycle_time_is_what_tamp_plan_plans_in_both_cost_modes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("two.toml"), TWO_DISCS).unwrap();
    let window = concat!(env!("CARGO_MANIFEST_DIR"), "/cells/hand_in_window.toml");
    let mut window_times = Vec::new();
    for (cell, costs) in [
        ("two.toml", "moves"),
        ("two.toml", "time"),
        (window, "moves"),
        (window, "time"),
    ] {
        let (predicted, moves) = reach_cycle_time(cell, costs, dir.path());
        let (planned, plan_moves) = plan_cycle_time(cell, costs, dir.path());
        assert_eq!(moves, plan_moves, "{cell} {costs}");
        assert!(
            (predicted - planned).abs() < 1e-3,
            "{cell} {costs}: reach predicts {predicted} s, plan gives {planned} s"
        );
        if cell == window {
            window_times.push((predicted, moves));
        }
    }
    // The window cell's two plans differ: the two modes time different plans.
    let ((fewest, fewest_moves), (timed, timed_moves)) = (window_times[0], window_times[1]);
    assert_eq!(fewest_moves, 7);
    assert!(timed_moves > fewest_moves, "{timed_moves}");
    assert!(
        timed < fewest - 1.0,
        "time costs {timed} s, moves {fewest} s"
    );
}

#[test]
fn an_unworkable_layout_gets_no_cycle_time_and_keeps_its_reason() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("far.toml"), FAR_CELL).unwrap();
    let out = tamp(&["reach", "far.toml", "--cycle-time"], dir.path());
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("verdict: NOT workable: bar 1"), "{stdout}");
    assert!(
        stdout.contains("predicted cycle time: none (the layout is not workable)"),
        "{stdout}"
    );
    let out = tamp(&["reach", "far.toml", "--cycle-time", "--json"], dir.path());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["cycle_time"]["predicted"], serde_json::Value::Null);
    assert_eq!(v["reason"]["kind"], "unreachable");
    // Without the flag the JSON has no cycle time at all.
    let out = tamp(&["reach", "far.toml", "--json"], dir.path());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v.get("cycle_time").is_none(), "{v}");
}

/// The CSV's rows as maps from the header's names to the fields (no quoted commas in these).
fn csv_rows(csv: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            header
                .iter()
                .zip(l.splitn(header.len(), ','))
                .map(|(h, v)| ((*h).to_owned(), v.to_owned()))
                .collect()
        })
        .collect()
}

#[test]
fn a_sweep_with_cycle_times_names_the_fastest_layout_of_its_column() {
    let dir = tempfile::tempdir().unwrap();
    // The row of bars from 0.25 m to 0.9 m in front of the robot: near ones meet the base,
    // far ones are out of reach, the ones between are timed.
    let grid = "x=0.25:0.9:0.05,y=0:0:1";
    let run = |threads: &str, cycle: bool| {
        let mut args = vec!["reach", "--sweep", grid, "--svg", "m.svg", "--csv", "m.csv"];
        if cycle {
            args.extend(["--cycle-time", "--cycle-svg", "c.svg"]);
        }
        let out = Command::new(env!("CARGO_BIN_EXE_tamp"))
            .args(&args)
            .current_dir(dir.path())
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
        let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
        let files = (read("m.csv"), read("m.svg"), cycle.then(|| read("c.svg")));
        (text(&out.stdout), files)
    };
    let (stdout, (csv, svg, cycle_svg)) = run("2", true);
    let (_, one) = run("1", true);
    assert_eq!(
        one,
        (csv.clone(), svg.clone(), cycle_svg.clone()),
        "1 and 2 threads differ"
    );
    let rows = csv_rows(&csv);
    assert!(csv.starts_with("x_m,y_m,workable,worst_limit_margin_rad,cycle_time_s,moves,reason\n"));
    let timed: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r["workable"] == "1")
        .map(|r| {
            (
                r["x_m"].parse().unwrap(),
                r["cycle_time_s"].parse().unwrap(),
            )
        })
        .collect();
    assert!(timed.len() >= 2, "{csv}");
    assert!(rows
        .iter()
        .filter(|r| r["workable"] == "0")
        .all(|r| r["cycle_time_s"].is_empty() && !r["reason"].is_empty()));
    assert!(rows.iter().any(|r| r["workable"] == "0"), "{csv}");
    let (best_x, best_t) =
        timed.iter().copied().fold(
            (f64::NAN, f64::INFINITY),
            |b, p| if p.1 < b.1 { p } else { b },
        );
    let line = stdout
        .lines()
        .find(|l| l.starts_with("fastest layout:"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        line.starts_with(&format!(
            "fastest layout: x {best_x:.3} m, y 0.000 m: {best_t:.3} s"
        )),
        "{line} / {timed:?}"
    );
    // Moving the row away from the robot changes the time.
    let (near, far) = (timed[0].1, timed[timed.len() - 1].1);
    assert!((near - far).abs() > 1e-3, "{timed:?}");
    assert!(stdout.contains("the cell as given: "), "{stdout}");
    let cycle_svg = cycle_svg.unwrap();
    assert!(
        cycle_svg.contains(&format!("fastest {best_t:.3} s")),
        "{cycle_svg}"
    );
    assert!(cycle_svg.contains("cycle time</text>"));
    // Without the flag: the same map and the CSV without the two columns.
    let (plain_out, (plain_csv, plain_svg, _)) = run("2", false);
    assert_eq!(plain_svg, svg);
    assert!(!plain_out.contains("fastest"));
    let stripped: String = csv
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.splitn(7, ',').collect();
            format!("{},{},{},{},{}\n", f[0], f[1], f[2], f[3], f[6])
        })
        .collect();
    assert_eq!(plain_csv, stripped);
}

#[test]
fn cycle_time_options_without_their_flags_exit_2_and_say_why() {
    let dir = tempfile::tempdir().unwrap();
    for (args, expected) in [
        (
            vec!["reach", "--task-costs", "time"],
            "--task-costs time needs --cycle-time",
        ),
        (
            vec!["reach", "--cycle-time", "--cycle-svg", "c.svg"],
            "--cycle-svg c.svg needs --sweep and --cycle-time",
        ),
        (
            vec![
                "reach",
                "--sweep",
                "x=0.5:0.5:1,y=0:0:1",
                "--cycle-svg",
                "c.svg",
            ],
            "--cycle-svg c.svg needs --sweep and --cycle-time",
        ),
        (
            vec!["reach", "--cycle-time", "--task-costs", "fast"],
            "invalid value 'fast'",
        ),
    ] {
        let out = tamp(&args, dir.path());
        let stderr = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    assert!(!dir.path().join("c.svg").exists());
}

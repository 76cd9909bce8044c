//! Motion in the loop (issue 8): blocked moves avoided, time costs never slower, the cache.

use std::path::Path;
use std::process::Command;

use planner::cell::Cell;
use planner::feasibility::{Feasibility, MotionModel, MoveRefusal, TaskCosts};
use planner::pipeline::{plan, robot_for, PlanError, PlanOptions, TimingMode};
use task::TaskStep;

fn blocked_cell() -> Cell {
    Cell::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/cells/blocked_1_3.toml"
    )))
    .unwrap()
}

fn options(discs: usize, feasibility: Feasibility, task_costs: TaskCosts) -> PlanOptions {
    PlanOptions {
        discs: Some(discs),
        feasibility,
        task_costs,
        ..PlanOptions::default()
    }
}

/// The (from, to) bars of every move of a program.
fn moves(program: &task::TaskProgram) -> Vec<(u8, u8)> {
    let mut from = 0;
    let mut out = Vec::new();
    for s in &program.steps {
        match *s {
            TaskStep::Pick { bar, .. } => from = bar,
            TaskStep::Place { bar, .. } => out.push((from, bar)),
            TaskStep::Move { .. } => {}
        }
    }
    out
}

#[test]
fn blocked_direct_moves_give_the_adjacent_only_plan() {
    let cell = blocked_cell();
    // The rules-only plan needs a direct 1 -> 3 transfer with a disc: a clear error.
    let e = plan(&cell, &options(2, Feasibility::Rules, TaskCosts::Moves)).unwrap_err();
    assert!(
        matches!(e, PlanError::CarriedDetourForbidden { bar: 3, .. }),
        "{e}"
    );
    // With motion feasibility: 3^2 - 1 moves, only between adjacent bars, validated.
    let p = plan(&cell, &options(2, Feasibility::Motion, TaskCosts::Moves)).unwrap();
    let m = moves(&p.program);
    assert_eq!(m.len(), 8, "{m:?}");
    assert!(m.iter().all(|&(a, b)| a.abs_diff(b) == 1), "{m:?}");
    assert_eq!(p.output.summary.moves, 8);
    let report = p.in_the_loop.unwrap();
    assert!(!report.avoided.is_empty());
    for a in &report.avoided {
        assert_eq!(a.from.0.abs_diff(a.to.0), 2, "{a:?}");
        // the blocked cell forbids carried detours: the direct 1 <-> 3 carry collides
        assert!(
            matches!(&a.reason, MoveRefusal::Transfer { why, .. }
                if **why == MoveRefusal::CarriedDetourForbidden),
            "{a:?}"
        );
        assert!(a.reason.to_string().contains("transfer"), "{a:?}");
    }
}

#[test]
fn time_costs_are_never_slower_and_predicted_exactly() {
    for (cell, discs) in [(Cell::default(), 3), (blocked_cell(), 2)] {
        let fewest = plan(
            &cell,
            &options(discs, Feasibility::Motion, TaskCosts::Moves),
        )
        .unwrap();
        let timed = plan(&cell, &options(discs, Feasibility::Motion, TaskCosts::Time)).unwrap();
        let (tf, tt) = (
            fewest.output.summary.cycle_time,
            timed.output.summary.cycle_time,
        );
        assert!(tt <= tf + 1e-9, "time costs {tt} s > fewest moves {tf} s");
        let report = timed.in_the_loop.unwrap();
        assert!(report.post_converged);
        let predicted = report.predicted_cycle_time.unwrap();
        assert!(
            (predicted - tt).abs() < 1e-3,
            "predicted {predicted} s, pipeline {tt} s"
        );
    }
}

#[test]
fn repeated_geometry_is_not_planned_again() {
    let cell = Cell::default().with_discs(3);
    let robot = robot_for(&cell).unwrap();
    let mut model = MotionModel::new(&cell, &robot).unwrap();
    model.check_move(1, (1, 2), (3, 0)).unwrap();
    let first = model.calls;
    assert_eq!(first.transfers, 1);
    // down and up at the pick, down at the place, down at level 0 of the pick bar (where the
    // transfer attaches the disc)
    assert_eq!(first.lines, 4);
    // The same geometry again: no motion-layer call, only cache hits.
    model.check_move(1, (1, 2), (3, 0)).unwrap();
    assert_eq!(model.calls.total(), first.total());
    assert!(model.calls.cache_hits > first.cache_hits);
    // Another level at the place: one new line, the transfer is reused.
    model.check_move(1, (1, 2), (3, 1)).unwrap();
    assert_eq!(model.calls.transfers, 1);
    assert_eq!(model.calls.lines, 5);
    // Timings are cached by piece as well.
    let t = model.loaded_time(1, (1, 2), (3, 0)).unwrap();
    let timings = model.calls.timings;
    assert_eq!(model.loaded_time(1, (1, 2), (3, 0)), Some(t));
    assert_eq!(model.calls.timings, timings);
}

#[test]
fn learning_asks_each_geometry_once() {
    // Learning 3 discs to coverage asks the oracle about every legal pair of 27 states, but
    // there are only 3 discs x 6 bar pairs transfers and 3 bars x 3 levels x 2 lines.
    let p = plan(
        &Cell::default(),
        &options(3, Feasibility::Motion, TaskCosts::Moves),
    )
    .unwrap();
    let c = p.in_the_loop.unwrap().calls;
    assert!(c.transfers <= 18, "{c:?}");
    assert!(c.lines <= 18, "{c:?}");
    assert!(c.cache_hits > c.total(), "{c:?}");
}

#[test]
fn tamp_plan_says_which_moves_it_avoided() {
    let dir = tempfile::tempdir().unwrap();
    let cell = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/cells/blocked_1_3.toml");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_tamp"))
            .args(["plan", "--cell", cell, "--discs", "2", "-o"])
            .arg(dir.path())
            .args(extra)
            .output()
            .unwrap()
    };
    let rules = run(&[]);
    // infeasible: a move the robot cannot do
    assert_eq!(rules.status.code(), Some(1));
    let err = String::from_utf8_lossy(&rules.stderr);
    // the carried detour is forbidden by the cell, and the message says so
    assert!(
        err.contains("the direct transfer to bar 3") && err.contains("carry_detours = false"),
        "{err}"
    );
    let ok = run(&["--feasibility", "motion"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let out = String::from_utf8_lossy(&ok.stdout);
    assert!(out.contains("plan: 2 discs, 8 moves"), "{out}");
    assert!(out.contains("avoided moves"), "{out}");
    assert!(out.contains("from bar 1 to bar 3"), "{out}");
}

#[test]
fn undiscounted_post_optimisation_minimises_the_sum_of_costs() {
    // The task crate's post-optimisation, unchanged, with γ = 1 and negative costs: direct
    // 1 <-> 3 moves cost 10, the others 1. Fewest moves (3, cost 12) loses to the adjacent-only
    // plan (8 moves, cost 8).
    use task::{
        post_optimise, rollout_policy, Agent, Environment, Hanoi, HanoiSpec, LearnOptions, Oracle,
        Verdict, HANOI_ACTIONS,
    };
    let spec = HanoiSpec {
        discs: 2,
        start_bar: 1,
        goal_bar: 3,
    };
    let mut env = Oracle::new(Hanoi::new(&spec).unwrap(), |_: &_, a: usize| {
        let (f, t) = HANOI_ACTIONS[a];
        Verdict::Cost(if f.abs_diff(t) == 2 { 10.0 } else { 1.0 })
    });
    let options = LearnOptions::default();
    let mut agent = Agent::new(&env);
    agent.learn(&mut env, &options).unwrap();
    let post = post_optimise(&agent, 1.0, options.post_optimisation, false);
    assert!(post.report.converged);
    let plan = rollout_policy(&mut env, &agent, |r| post.action(r)).unwrap();
    let start_row = agent.row_of(&env, &env.start()).unwrap();
    assert!((post.q.row_max(start_row) - (1.0 - 8.0)).abs() < 1e-9);
    assert_eq!(plan.len() - 1, 8);
}

#[test]
fn with_detours_allowed_the_post_blocks_nothing_and_time_costs_keep_the_fewest_moves() {
    // The blocked cell with carried detours allowed: the 1 -> 3 carry of the large disc goes
    // round the post (one more waypoint than on the open cell), so nothing is avoided, and
    // the time-cost plan is the fewest-moves plan (see the feasibility module docs: a detour
    // is never slower than two moves through the middle bar when the planner finds the way
    // above it).
    let mut cell = blocked_cell();
    cell.motion.carry_detours = true;
    let fewest = plan(&cell, &options(2, Feasibility::Motion, TaskCosts::Moves)).unwrap();
    let timed = plan(&cell, &options(2, Feasibility::Motion, TaskCosts::Time)).unwrap();
    let open = plan(
        &Cell::default(),
        &options(2, Feasibility::Rules, TaskCosts::Moves),
    )
    .unwrap();
    assert_eq!(moves(&fewest.program), vec![(1, 2), (1, 3), (2, 3)]);
    assert!(fewest.in_the_loop.unwrap().avoided.is_empty());
    assert!(fewest.output.summary.waypoints > open.output.summary.waypoints);
    assert_eq!(timed.program, fewest.program);
    let (tf, tt) = (
        fewest.output.summary.cycle_time,
        timed.output.summary.cycle_time,
    );
    assert!((tf - tt).abs() < 1e-9, "{tf} vs {tt}");
    // the detour piece timed as without motion in the loop (its lines raised, the post's
    // waypoint dropped), not stopping at the detour's waypoints, and so predicted
    let rules = plan(&cell, &options(2, Feasibility::Rules, TaskCosts::Moves)).unwrap();
    assert_eq!(rules.program, fewest.program);
    let tr = rules.output.summary.cycle_time;
    assert!((tf - tr).abs() < 1e-9, "{tf} vs rules only {tr}");
    let detours: Vec<&str> = fewest
        .output
        .summary
        .pieces
        .iter()
        .map(|p| p.timing.as_str())
        .filter(|t| t.contains("detour"))
        .collect();
    assert_eq!(detours, ["detour, lines raised"]);
    let predicted = timed.in_the_loop.unwrap().predicted_cycle_time.unwrap();
    assert!(
        (predicted - tt).abs() < 1e-9,
        "predicted {predicted} s, planned {tt} s"
    );
}

#[test]
fn detours_in_a_cell_with_a_speed_zone_are_smooth_within_the_zone_and_predicted() {
    // tests/cells/detours_post.toml with a reduced-speed zone across the transfers between
    // bars 1 and 2: the detour pieces are still timed smoothly (slowed down for the zone),
    // not stopping at their waypoints, the zone is kept, and the loop predicts the plan.
    // Measured (debug): optimised 21.884 -> 20.106 s, blended 22.892 -> 21.895 s.
    let mut cell = blocked_cell();
    cell.motion.carry_detours = true;
    cell.speed_zones.push(planner::cell::SpeedZoneSpec {
        name: "window".into(),
        center: [0.5, -0.1, 0.2],
        size: [0.1, 0.06, 0.4],
        max_speed: 0.3,
    });
    for (timing, detour) in [
        (TimingMode::Optimised, "detour, lines raised"),
        (TimingMode::Blended, "smooth detour"),
    ] {
        let options = PlanOptions {
            timing,
            ..options(3, Feasibility::Motion, TaskCosts::Time)
        };
        let planned = plan(&cell, &options).unwrap();
        let s = &planned.output.summary;
        let z = &s.speed_zones[0];
        assert!(
            z.time_inside > 0.5 && z.peak_speed <= z.max_speed,
            "{timing:?}: {z:?}"
        );
        let smooth = s.pieces.iter().filter(|p| p.timing == detour).count();
        assert!(smooth >= 3, "{timing:?}: {:?}", s.pieces);
        let predicted = planned.in_the_loop.unwrap().predicted_cycle_time.unwrap();
        assert!(
            (predicted - s.cycle_time).abs() < 1e-9,
            "{timing:?}: predicted {predicted} s, planned {} s",
            s.cycle_time
        );
    }
}

#[test]
fn a_cell_whose_goal_every_way_is_blocked_fails_naming_the_impossible_moves() {
    // A tall post beside bar 2 that link_4 hits above bar 2: no disc can go to bar 2, so no
    // plan exists for two discs. Learning must end (all reachable pairs tried) and the error
    // must name the moves and the bodies, in both cost modes.
    let cell = Cell::from_toml_str(
        "[[obstacles]]\nname = \"post\"\ncenter = [0.5875, 0.0, 0.2]\nsize = [0.025, 0.02, 0.4]\n",
    )
    .unwrap();
    for costs in [TaskCosts::Moves, TaskCosts::Time] {
        let err = plan(&cell, &options(2, Feasibility::Motion, costs)).unwrap_err();
        let PlanError::GoalBlocked { avoided, .. } = &err else {
            panic!("{costs:?}: expected GoalBlocked, got {err:?}");
        };
        assert!(avoided.contains("-> bar 2 level 0"), "{avoided}");
        assert!(avoided.contains("`link_4` and `post`"), "{avoided}");
        let text = planner::error_chain(&err);
        assert!(text.contains("the goal cannot be reached"), "{text}");
    }
}

fn hand_in_window_cell() -> Cell {
    Cell::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cells/hand_in_window.toml"
    )))
    .unwrap()
}

#[test]
fn a_speed_zone_on_the_direct_path_makes_time_costs_pick_more_moves_in_less_time() {
    // The hand-in window beyond bar 2 slows every direct 1 <-> 3 motion; the time-cost plan
    // goes through bar 2 more often: more moves, a shorter cycle. Both plans are validated
    // trajectories (plan() fails otherwise), within the zone's speed.
    let cell = hand_in_window_cell();
    let fewest = plan(&cell, &options(3, Feasibility::Motion, TaskCosts::Moves)).unwrap();
    let timed = plan(&cell, &options(3, Feasibility::Motion, TaskCosts::Time)).unwrap();
    assert_eq!(fewest.output.summary.moves, 7);
    assert!(
        timed.output.summary.moves > 7,
        "{}",
        timed.output.summary.moves
    );
    assert_ne!(moves(&timed.program), moves(&fewest.program));
    let (tf, tt) = (
        fewest.output.summary.cycle_time,
        timed.output.summary.cycle_time,
    );
    assert!(tt < 0.95 * tf, "time costs {tt} s, fewest moves {tf} s");
    // The time-cost run reports both cycle times, and the fewest-moves one is what planning
    // that plan gives.
    let report = timed.in_the_loop.as_ref().unwrap();
    let other = report.fewest_moves.as_ref().unwrap();
    assert!(!other.same_plan);
    assert_eq!(other.moves, 7);
    assert!(
        (other.predicted_cycle_time - tf).abs() < 1e-3,
        "{} vs {tf}",
        other.predicted_cycle_time
    );
    assert!((report.predicted_cycle_time.unwrap() - tt).abs() < 1e-3);
    // The zone is entered and kept; without it the same plan is much faster, and the time
    // costs keep the fewest moves.
    for p in [&fewest, &timed] {
        let z = &p.output.summary.speed_zones[0];
        assert_eq!(z.zone, "hand_in_window");
        assert!(z.time_inside > 0.5, "{}", z.time_inside);
        assert!(z.peak_speed <= z.max_speed && z.peak_speed > 0.9 * z.max_speed);
    }
    let mut open = cell.clone();
    open.speed_zones.clear();
    let free = plan(&open, &options(3, Feasibility::Motion, TaskCosts::Time)).unwrap();
    assert_eq!(free.program, fewest.program);
    assert!(free.output.summary.cycle_time < tf - 10.0);
    assert!(free.output.summary.speed_zones.is_empty());
}

#[test]
fn tamp_plan_prints_both_cycle_times_when_time_costs_change_the_plan() {
    let dir = std::env::temp_dir().join(format!("tamp-zone-{}", std::process::id()));
    let run = |discs: &str, json: bool| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_tamp"));
        cmd.args(["plan", "--cell"])
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/cells/hand_in_window.toml"
            ))
            .args(["--discs", discs, "--task-costs", "time", "--output"])
            .arg(&dir);
        if json {
            cmd.arg("--json");
        }
        cmd.output().unwrap()
    };
    let text = run("3", false);
    assert!(
        text.status.success(),
        "{}",
        String::from_utf8_lossy(&text.stderr)
    );
    let out = String::from_utf8_lossy(&text.stdout);
    assert!(
        out.contains("speed zone hand_in_window: TCP at most"),
        "{out}"
    );
    assert!(out.contains("plan: 3 discs, 9 moves"), "{out}");
    assert!(
        out.contains("the fewest-moves plan differs: 7 moves, predicted cycle time"),
        "{out}"
    );
    // n = 2: the direct moves through the window are worth their time, the plan is the same.
    let json = run("2", true);
    assert!(json.status.success());
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["in_the_loop"]["fewest_moves"]["moves"], 3);
    assert_eq!(v["in_the_loop"]["fewest_moves"]["same_plan"], true);
    assert!(v["speed_zones"][0]["peak_speed"].as_f64().unwrap() <= 0.05);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn with_speed_zones_anywhere_time_costs_are_never_slower_than_fewest_moves() {
    // Zones over each bar, between bars, over the whole table, and a slow one at the start:
    // the time-cost plan's cycle time never exceeds the fewest-moves plan's, both as the model
    // predicts them and as planned.
    let zones = [
        ([0.5, -0.2, 0.1], [0.1, 0.1, 0.3], 0.1),
        ([0.5, 0.2, 0.1], [0.1, 0.1, 0.3], 0.05),
        ([0.55, -0.1, 0.15], [0.3, 0.08, 0.3], 0.2),
        ([0.55, 0.0, 0.2], [0.5, 0.8, 0.4], 0.5),
        ([0.6, 0.1, 0.2], [0.16, 0.1, 0.4], 0.1),
        // the hand-in window of cells/hand_in_window.toml, which changes the plan
        ([0.6, 0.0, 0.2], [0.16, 0.3, 0.4], 0.05),
    ];
    let mut changed = 0;
    for (k, (center, size, max_speed)) in zones.into_iter().enumerate() {
        let mut cell = Cell::default();
        cell.speed_zones.push(planner::cell::SpeedZoneSpec {
            name: format!("zone_{k}"),
            center,
            size,
            max_speed,
        });
        let timed = plan(&cell, &options(3, Feasibility::Motion, TaskCosts::Time)).unwrap();
        let report = timed.in_the_loop.as_ref().unwrap();
        let fewest = report.fewest_moves.as_ref().unwrap();
        let t = timed.output.summary.cycle_time;
        assert!(
            t <= fewest.predicted_cycle_time + 1e-9,
            "zone {k}: time costs {t} s, fewest moves {} s",
            fewest.predicted_cycle_time
        );
        assert!(
            (report.predicted_cycle_time.unwrap() - t).abs() < 1e-3,
            "zone {k}"
        );
        changed += usize::from(!fewest.same_plan);
    }
    assert!(changed >= 1, "no zone changed the plan");
}

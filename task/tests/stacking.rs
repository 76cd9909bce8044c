//! The five example stacking tasks of issue 18 learn, post-optimise and roll out to plans
//! optimal in moves (against breadth-first search of their arrangement graphs); three-peg Hanoi
//! as a stacking task steps and learns exactly like [`task::Hanoi`].

use task::stacking::{
    breadth_first, moves_of, solve, Arrangement, PickPlace, Search, StackStep, Stacking,
    StackingTask,
};
use task::{
    post_optimise, Agent, Environment, Hanoi, HanoiSpec, HanoiState, LearnOptions, LearnStatus,
    MovePurpose, PostOptimisation, ILLEGAL,
};

fn fixture(name: &str) -> StackingTask {
    let path = format!("{}/tests/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    toml::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The shortest plan's length by breadth-first search.
fn bfs_moves(task: &StackingTask) -> usize {
    let mut env = Stacking::new(task).unwrap();
    match breadth_first(&mut env, 10_000_000) {
        Search::Found { actions, .. } => actions.len(),
        other => panic!("no plan: {other:?}"),
    }
}

/// Learns `name`, checks the plan against BFS, replays it and checks the program; returns the
/// number of moves.
fn learns_optimally(name: &str) -> usize {
    let task = fixture(name);
    let solution = solve(&task, &LearnOptions::default()).unwrap();
    let learned = &solution.learned;
    assert_eq!(learned.learning.status, LearnStatus::Covered, "{name}");
    assert!(learned.post.converged, "{name}");
    let optimum = bfs_moves(&task);
    // Coverage reached every reachable arrangement: the bound checked before learning holds.
    assert!(
        learned.learning.states as u128 <= solution.env.state_estimate(),
        "{name}"
    );
    assert_eq!(solution.moves.len(), optimum, "{name}: not optimal");
    // Replay: every move allowed, only the last reaches the goal.
    let mut env = Stacking::new(&task).unwrap();
    let mut state = env.start();
    for (i, m) in solution.moves.iter().enumerate() {
        let a = env.action_index(m.from, m.to).unwrap();
        assert_eq!(env.pick_place(&state, a), Some(*m), "{name}: move {i}");
        let out = env.step(&state, a);
        assert_ne!(out.reward, ILLEGAL);
        assert_eq!(out.reward == 1.0, i + 1 == optimum, "{name}: move {i}");
        assert_eq!(env.is_target(&out.next), i + 1 == optimum);
        state = out.next;
    }
    // The program: move, pick, move, place per move, with the places and levels of the move.
    let program = &solution.program;
    assert_eq!(program.moves(), optimum);
    assert_eq!(program.places.len(), task.places.len());
    for (m, steps) in solution.moves.iter().zip(program.steps.chunks(4)) {
        assert_eq!(
            steps,
            [
                StackStep::Move {
                    place: m.from,
                    level: m.from_level,
                    purpose: MovePurpose::Pick
                },
                StackStep::Pick {
                    part: m.part,
                    place: m.from,
                    level: m.from_level
                },
                StackStep::Move {
                    place: m.to,
                    level: m.to_level,
                    purpose: MovePurpose::Place
                },
                StackStep::Place {
                    part: m.part,
                    place: m.to,
                    level: m.to_level
                },
            ]
        );
    }
    optimum
}

#[test]
fn hanoi_on_four_pegs_is_optimal() {
    // Frame–Stewart: 33 moves for 8 discs on 4 pegs.
    assert_eq!(learns_optimally("hanoi_4_pegs"), 33);
    let env = Stacking::new(&fixture("hanoi_4_pegs")).unwrap();
    assert!(env.is_dense());
    assert_eq!(env.key_bound(), Some(65_536));
    assert_eq!(env.state_estimate(), 65_536);
}

#[test]
fn hanoi_on_five_pegs_is_optimal() {
    // Frame–Stewart: 6 discs on 5 pegs in 15 moves.
    assert_eq!(learns_optimally("hanoi_5_pegs"), 15);
}

#[test]
fn sorting_is_optimal() {
    assert_eq!(learns_optimally("sorting"), 6);
}

#[test]
fn palletising_is_optimal() {
    assert_eq!(learns_optimally("palletising"), 8);
}

#[test]
fn assembly_is_optimal_and_the_cap_comes_last() {
    assert_eq!(learns_optimally("assembly"), 4);
    let task = fixture("assembly");
    let solution = solve(&task, &LearnOptions::default()).unwrap();
    let names: Vec<&str> = solution
        .moves
        .iter()
        .map(|m| task.parts[m.part].name.as_str())
        .collect();
    assert_eq!(names[0], "base");
    assert_eq!(names[3], "cap");
    let text = solution.program.describe();
    assert_eq!(text[1], "pick base from tray_base level 0");
    assert_eq!(text[15], "place cap on fixture level 3");
}

#[test]
fn unstacking_uses_the_buffer_and_is_optimal() {
    let moves = learns_optimally("unstacking");
    assert!(moves > 4, "the buffer is needed: {moves}");
}

#[test]
fn fast_post_optimisation_equals_listing_1_on_the_small_examples() {
    for name in ["assembly", "unstacking", "sorting"] {
        let mut env = Stacking::new(&fixture(name)).unwrap();
        let mut agent = Agent::new(&env);
        agent.learn(&mut env, &LearnOptions::default()).unwrap();
        let fast = post_optimise(&agent, 0.8, PostOptimisation::Fast, false);
        let listing = post_optimise(&agent, 0.8, PostOptimisation::Listing1, false);
        assert_eq!(fast.q, listing.q, "{name}");
        assert_eq!(fast.policy, listing.policy, "{name}");
    }
}

fn three_peg_hanoi(discs: usize) -> StackingTask {
    let mut text = String::new();
    for p in 1..=3 {
        text += &format!("[[places]]\nname = \"bar_{p}\"\nkind = \"peg\"\n");
    }
    for d in 1..=discs {
        text += &format!("[[parts]]\nname = \"disc_{d}\"\nsize = {d}\n");
    }
    let stack: Vec<String> = (1..=discs).rev().map(|d| format!("\"disc_{d}\"")).collect();
    let stack = stack.join(", ");
    text += &format!(
        "[task]\ninitial = {{ bar_1 = [{stack}] }}\ngoal.stacks = {{ bar_3 = [{stack}] }}\nrules.rest = \"smaller_on_larger\"\n"
    );
    toml::from_str(&text).unwrap()
}

/// The arrangement of a Hanoi state (disc d is part d − 1; every bar sorted, largest below).
fn arrangement(state: HanoiState, discs: usize) -> Arrangement {
    let bars = state.bars(discs);
    let stacks: Vec<Vec<usize>> = (1..=3u8)
        .map(|b| (0..discs).rev().filter(|&d| bars[d] == b).collect())
        .collect();
    Arrangement::from_stacks(&stacks)
}

#[test]
fn three_pegs_step_like_hanoi_in_the_same_action_order() {
    let discs = 4;
    let spec = HanoiSpec {
        discs,
        start_bar: 1,
        goal_bar: 3,
    };
    let mut hanoi = Hanoi::new(&spec).unwrap();
    let mut stacking = Stacking::new(&three_peg_hanoi(discs)).unwrap();
    assert_eq!(stacking.action_count(), 6);
    assert_eq!(stacking.start(), arrangement(hanoi.start(), discs));
    for code in 0..81 {
        let s = HanoiState(code);
        let a = arrangement(s, discs);
        // The dense key is the Hanoi code.
        assert_eq!(stacking.state_key(&a), Some(code as usize));
        assert_eq!(stacking.is_target(&a), hanoi.is_target(&s));
        for action in 0..6 {
            let h = hanoi.step(&s, action);
            let t = stacking.step(&a, action);
            assert_eq!(h.reward, t.reward, "state {code} action {action}");
            assert_eq!(arrangement(h.next, discs), t.next);
            assert_eq!(
                hanoi.pick_place(&s, action),
                stacking.pick_place(&a, action)
            );
        }
    }
}

#[test]
fn three_pegs_learn_the_same_plan_as_hanoi() {
    for discs in [2, 3, 5] {
        let spec = HanoiSpec {
            discs,
            start_bar: 1,
            goal_bar: 3,
        };
        let options = LearnOptions::default();
        let hanoi = task::solve(&spec, &options).unwrap();
        let stacking = solve(&three_peg_hanoi(discs), &options).unwrap();
        assert_eq!(hanoi.learning.steps, stacking.learned.learning.steps);
        assert_eq!(hanoi.optimised_q, stacking.learned.optimised_q);
        let hanoi_moves: Vec<(usize, usize)> = hanoi
            .optimised_moves()
            .iter()
            .map(|m| (usize::from(m.from - 1), usize::from(m.to - 1)))
            .collect();
        let moves: Vec<(usize, usize)> = stacking.moves.iter().map(|m| (m.from, m.to)).collect();
        assert_eq!(hanoi_moves, moves, "{discs} discs");
        // The program of the Hanoi roll-out through the generic path names the same levels.
        let env = Hanoi::new(&spec).unwrap();
        let generic = moves_of(&env, &hanoi.optimised);
        assert_eq!(generic, stacking.moves);
    }
}

/// Part and place indices of the assembly fixture.
const BASE: usize = 0;
const PIN_1: usize = 1;
const PIN_2: usize = 2;
const CAP: usize = 3;
const FIXTURE: usize = 4;

fn assembly_state(stacks: [&[usize]; 5]) -> Arrangement {
    Arrangement::from_stacks(&stacks.map(<[usize]>::to_vec))
}

#[test]
fn every_rule_forbids_its_moves_and_keeps_the_state() {
    let mut env = Stacking::new(&fixture("assembly")).unwrap();
    let forbidden = |env: &mut Stacking, s: Arrangement, from: usize, to: usize| {
        let a = env.action_index(from, to).unwrap();
        let out = env.step(&s, a);
        (
            out.reward == ILLEGAL && out.next == s,
            env.pick_place(&s, a).is_none(),
        )
    };
    let start = env.start();
    // An empty place has no top part to pick.
    let s = assembly_state([&[], &[PIN_1], &[PIN_2], &[CAP], &[BASE]]);
    assert_eq!(forbidden(&mut env, s, 0, FIXTURE), (true, true));
    // A slot holds one part (capacity), and a part larger than a slot's max_size never goes in.
    assert_eq!(forbidden(&mut env, start, 1, 2), (true, true));
    let s = assembly_state([&[], &[], &[PIN_2], &[CAP], &[BASE, PIN_1]]);
    // The cap (size 2) does not fit a pin slot (max_size 1).
    assert_eq!(forbidden(&mut env, s, 3, 1), (true, true));
    // pin_2 fits the pin_1 slot.
    assert_eq!(forbidden(&mut env, s, 2, 1), (false, false));
    // Rest table: any part on a bare place, the cap on a pin only.
    assert_eq!(forbidden(&mut env, start, 1, FIXTURE), (false, false));
    let s = assembly_state([&[], &[PIN_1], &[PIN_2], &[CAP], &[BASE]]);
    // The cap may not rest on the base.
    assert_eq!(forbidden(&mut env, s, 3, FIXTURE), (true, true));
    // Precedence: the cap goes to its goal only while both pins are at theirs …
    let s = assembly_state([&[], &[], &[PIN_2], &[CAP], &[BASE, PIN_1]]);
    assert_eq!(forbidden(&mut env, s, 3, FIXTURE), (true, true));
    let s = assembly_state([&[], &[], &[], &[CAP], &[BASE, PIN_1, PIN_2]]);
    let a = env.action_index(3, FIXTURE).unwrap();
    // The goal.
    assert_eq!(env.step(&s, a).reward, 1.0);
    // … and a part may not leave its goal while one that comes after it is at its own.
    let text = r#"
        places = [{ name = "x", kind = "flat" }, { name = "y", kind = "flat" }]
        parts = [{ name = "a" }, { name = "b" }]
        [task]
        initial = { y = ["b", "a"] }
        goal.at = { x = ["a", "b"] }
        rules.before = [{ first = "a", then = "b" }]
    "#;
    let mut order = Stacking::new(&toml::from_str(text).unwrap()).unwrap();
    // x = [b, a]: a may not leave while b is at x.
    let s = Arrangement::from_stacks(&[vec![1, 0], vec![]]);
    assert_eq!(forbidden(&mut order, s, 0, 1), (true, true));
    // x = [a, b]: b may leave.
    let s = Arrangement::from_stacks(&[vec![0, 1], vec![]]);
    assert_eq!(forbidden(&mut order, s, 0, 1), (false, false));
    // y = [a, b]: b may not go to x before a is there.
    let s = Arrangement::from_stacks(&[vec![], vec![0, 1]]);
    assert_eq!(forbidden(&mut order, s, 1, 0), (true, true));
    // A supply takes nothing, and a part never visits a place of rule never.
    let mut text =
        std::fs::read_to_string(format!("{}/tests/sorting.toml", env!("CARGO_MANIFEST_DIR")))
            .unwrap();
    text += "[task.rules]\nnever = [{ part = \"green_2\", place = \"bin_red\" }]\n";
    let mut sorting = Stacking::new(&toml::from_str(&text).unwrap()).unwrap();
    let start = sorting.start();
    // Green_2 to bin_red.
    assert_eq!(forbidden(&mut sorting, start, 0, 1), (true, true));
    let one = sorting
        .step(&start, sorting.action_index(0, 2).unwrap())
        .next;
    // Back onto the feeder.
    assert_eq!(forbidden(&mut sorting, one, 2, 0), (true, true));
    assert_eq!(forbidden(&mut sorting, one, 2, 3), (false, false));
}

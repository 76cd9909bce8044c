//! Bad stacking task descriptions get typed errors that name the part, the place and the rule;
//! random descriptions are accepted or refused, never a panic, and every accepted one learns to
//! a plan as short as breadth-first search finds.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use task::stacking::{
    breadth_first, solve, solve_within, Limits, Search, Stacking, StackingError, StackingTask,
};
use task::LearnOptions;

fn fixture_text(name: &str) -> String {
    let path = format!("{}/tests/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path).unwrap()
}

/// The error of the fixture `name` with `from` replaced by `to` (which must occur).
fn error(name: &str, from: &str, to: &str) -> StackingError {
    let text = fixture_text(name);
    assert!(text.contains(from), "{from:?} not in {name}");
    let task: StackingTask = toml::from_str(&text.replacen(from, to, 1)).unwrap();
    Stacking::new(&task).unwrap_err()
}

fn s(x: &str) -> String {
    x.to_string()
}

#[test]
fn an_unreachable_goal_is_explained_by_search() {
    // Without the buffer, unstacking can only reverse the stack.
    let e = error(
        "unstacking",
        "[[places]]\nname = \"buffer\"\nkind = \"flat\"\ncapacity = 4\n",
        "",
    );
    assert_eq!(e, StackingError::Unreachable { explored: 5 });
    assert!(
        e.to_string().contains("all 5 arrangements reachable"),
        "{e}"
    );
}

#[test]
fn an_unreachable_goal_too_large_to_search_first_is_found_by_learning() {
    let text = fixture_text("unstacking").replacen(
        "[[places]]\nname = \"buffer\"\nkind = \"flat\"\ncapacity = 4\n",
        "",
        1,
    );
    let task: StackingTask = toml::from_str(&text).unwrap();
    let limits = Limits {
        search_states: 0,
        ..Limits::default()
    };
    assert!(Stacking::with_limits(&task, &limits).is_ok());
    let e = solve_within(&task, &limits, &LearnOptions::default(), &mut |_| {}).unwrap_err();
    assert_eq!(e, StackingError::Unreachable { explored: 5 });
}

#[test]
fn a_precedence_cycle_is_named() {
    let e = error(
        "assembly",
        "before = [",
        "before = [{ first = \"cap\", then = \"pin_1\" }, ",
    );
    let StackingError::PrecedenceCycle { cycle } = &e else {
        panic!("{e:?}")
    };
    assert_eq!(cycle.first(), cycle.last());
    assert!(
        cycle.contains(&s("cap")) && cycle.contains(&s("pin_1")),
        "{cycle:?}"
    );
    assert!(
        e.to_string().contains("cap before pin_1") || e.to_string().contains("pin_1 before cap")
    );
}

#[test]
fn a_goal_stack_against_a_precedence_is_named() {
    let text = fixture_text("assembly")
        .replace(
            "goal.at = { fixture = [\"base\", \"pin_1\", \"pin_2\", \"cap\"] }",
            "goal.stacks = { fixture = [\"base\", \"pin_1\", \"pin_2\", \"cap\"] }",
        )
        .replace(
            "before = [{ first = \"pin_1\", then = \"cap\" }, { first = \"pin_2\", then = \"cap\" }]",
            "before = [{ first = \"cap\", then = \"pin_1\" }]",
        );
    let task: StackingTask = toml::from_str(&text).unwrap();
    let e = Stacking::new(&task).unwrap_err();
    assert_eq!(
        e,
        StackingError::GoalOrderConflict {
            upper: s("cap"),
            lower: s("pin_1"),
            place: s("fixture"),
        }
    );
    assert!(e
        .to_string()
        .contains("part \"cap\" must rest on \"pin_1\" at place \"fixture\" (goal stack), but \"pin_1\" must be placed after \"cap\""));
}

#[test]
fn a_part_larger_than_its_slot_is_named() {
    let e = error(
        "assembly",
        "tray_pin_1 = [\"pin_1\"], tray_pin_2 = [\"pin_2\"], tray_cap = [\"cap\"]",
        "tray_pin_1 = [\"cap\"], tray_pin_2 = [\"pin_2\"], tray_cap = [\"pin_1\"]",
    );
    assert_eq!(
        e,
        StackingError::TooLarge {
            part: s("cap"),
            size: 2,
            place: s("tray_pin_1"),
            max_size: 1,
            context: "the initial arrangement",
        }
    );
}

#[test]
fn parts_listed_twice_are_named() {
    let e = error("unstacking", "name = \"part_2\"", "name = \"part_1\"");
    assert_eq!(
        e,
        StackingError::Duplicate {
            what: "part",
            name: s("part_1")
        }
    );
    let e = error(
        "unstacking",
        "initial = { input = [\"part_1\", \"part_2\", \"part_3\", \"part_4\"] }",
        "initial = { input = [\"part_1\", \"part_2\", \"part_3\"], buffer = [\"part_4\", \"part_1\"] }",
    );
    assert_eq!(
        e,
        StackingError::PartTwice {
            part: s("part_1"),
            context: "the initial arrangement",
            first: s("buffer"),
            second: s("input"),
        }
    );
    let e = error(
        "unstacking",
        "\"part_3\", \"part_4\"] }\nrules",
        "\"part_3\", \"part_3\"] }\nrules",
    );
    assert!(
        matches!(
            e,
            StackingError::PartTwice {
                context: "the goal",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn unknown_names_are_named_with_where_they_were_found() {
    let e = error(
        "sorting",
        "\"blue_2\", \"green_2\"] }",
        "\"blue_3\", \"green_2\"] }",
    );
    assert_eq!(
        e,
        StackingError::UnknownPart {
            part: s("blue_3"),
            context: s("the initial arrangement, stack of place feeder"),
        }
    );
    let e = error("sorting", "bin_blue = [", "bin_yellow = [");
    assert_eq!(
        e,
        StackingError::UnknownPlace {
            place: s("bin_yellow"),
            context: s("the goal"),
        }
    );
}

#[test]
fn capacities_are_checked() {
    let e = error(
        "sorting",
        "bin_red = [\"red_1\", \"red_2\"]\nbin_green = [\"green_1\", \"green_2\"]\nbin_blue = [\"blue_1\", \"blue_2\"]",
        "bin_red = [\"red_1\", \"red_2\", \"blue_1\"]\nbin_green = [\"green_1\", \"green_2\"]\nbin_blue = [\"blue_2\"]",
    );
    assert!(
        e.to_string()
            .contains("puts 3 parts on place \"bin_red\", whose capacity is 2"),
        "{e}"
    );
    let e = error(
        "assembly",
        "tray_pin_2 = [\"pin_2\"]",
        "tray_pin_2 = [\"pin_2\", \"base\"]",
    );
    assert!(matches!(e, StackingError::PartTwice { .. }), "{e:?}");
    let e = error(
        "assembly",
        "name = \"tray_cap\"\nkind = \"slot\"",
        "name = \"tray_cap\"\nkind = \"slot\"\ncapacity = 2",
    );
    assert_eq!(
        e,
        StackingError::BadCapacity {
            place: s("tray_cap"),
            capacity: 2,
            expected: s("1 for a slot"),
        }
    );
    let e = error("sorting", "capacity = 6", "capacity = 17");
    assert!(
        e.to_string().contains("capacity 17, expected 1..=16"),
        "{e}"
    );
}

#[test]
fn an_initial_arrangement_breaking_the_rules_is_named() {
    let e = error(
        "hanoi_5_pegs",
        "initial = { peg_1 = [\"disc_6\", \"disc_5\"",
        "initial = { peg_1 = [\"disc_5\", \"disc_6\"",
    );
    assert_eq!(
        e,
        StackingError::RestForbidden {
            upper: s("disc_6"),
            lower: s("disc_5"),
            place: s("peg_1"),
            rule: "smaller_on_larger",
            context: "the initial arrangement",
        }
    );
    let e = error(
        "assembly",
        "before = [",
        "never = [{ part = \"pin_2\", place = \"tray_pin_2\" }]\nbefore = [",
    );
    assert!(
        e.to_string()
            .contains("puts part \"pin_2\" on place \"tray_pin_2\", which rule never forbids"),
        "{e}"
    );
    let e = error(
        "assembly",
        "tray_base = [\"base\"], tray_pin_1 = [\"pin_1\"], tray_pin_2 = [\"pin_2\"], tray_cap = [\"cap\"]",
        "tray_base = [\"base\"], tray_pin_1 = [\"pin_1\"], tray_pin_2 = [\"pin_2\"], fixture = [\"cap\"]",
    );
    assert_eq!(
        e,
        StackingError::InitialPrecedence {
            first: s("pin_1"),
            then: s("cap"),
        }
    );
}

#[test]
fn goals_that_cannot_hold_are_refused() {
    let e = error("sorting", "bin_blue = [", "feeder = [");
    assert!(matches!(e, StackingError::GoalOnSupply { .. }), "{e:?}");
    let e = error(
        "assembly",
        "goal.at = { fixture = [\"base\", \"pin_1\", \"pin_2\", \"cap\"] }",
        "goal.at = { fixture = [\"base\", \"pin_1\", \"pin_2\"] }",
    );
    assert!(
        e.to_string().contains("part \"cap\" has no goal place"),
        "{e}"
    );
    let e = error(
        "palletising",
        "column_4 = [\"box_8\", \"box_3\"]",
        "column_4 = [\"box_3\", \"box_8\"]",
    );
    assert!(
        matches!(
            e,
            StackingError::RestForbidden {
                context: "the goal",
                ..
            }
        ),
        "{e:?}"
    );
    let e = error(
        "sorting",
        "bin_red = [\"red_1\", \"red_2\"]\nbin_green = [\"green_1\", \"green_2\"]\nbin_blue = [\"blue_1\", \"blue_2\"]",
        "",
    );
    assert_eq!(e, StackingError::EmptyGoal);
}

#[test]
fn the_memory_budget_is_checked_before_learning() {
    let task: StackingTask = toml::from_str(&fixture_text("hanoi_4_pegs")).unwrap();
    let limits = Limits {
        memory_bytes: 16 << 20,
        ..Limits::default()
    };
    let e = Stacking::with_limits(&task, &limits).unwrap_err();
    let StackingError::TooManyStates {
        estimate,
        budget_mib,
        ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!((estimate, budget_mib), (65_536, 16));
    assert!(e.to_string().contains("up to 65536 arrangements"), "{e}");
}

#[test]
fn unknown_keys_are_refused_by_the_parser() {
    let text = fixture_text("sorting").replacen("supply = true", "supply = true\npose = 1", 1);
    let e = toml::from_str::<StackingTask>(&text).unwrap_err();
    assert!(e.to_string().contains("unknown field `pose`"), "{e}");
}

/// A random description in TOML: 2..=4 places, 1..=4 parts, random kinds, capacities, sizes,
/// supplies, stacks, goals and rules (often bad).
fn random_task(rng: &mut ChaCha8Rng) -> String {
    let places = rng.gen_range(2..=4);
    let parts = rng.gen_range(1..=4);
    let mut t = String::new();
    for p in 0..places {
        let kind = ["peg", "flat", "slot"][rng.gen_range(0..3)];
        t += &format!("[[places]]\nname = \"p{p}\"\nkind = \"{kind}\"\n");
        if rng.gen_bool(0.4) {
            t += &format!("capacity = {}\n", rng.gen_range(0..=4));
        }
        if rng.gen_bool(0.3) {
            t += &format!("max_size = {}\n", rng.gen_range(1..=3));
        }
        if rng.gen_bool(0.2) {
            t += "supply = true\n";
        }
    }
    for i in 0..parts {
        t += &format!(
            "[[parts]]\nname = \"q{i}\"\nsize = {}\n",
            rng.gen_range(1..=3)
        );
    }
    let stacks = |rng: &mut ChaCha8Rng, share: f64| {
        let mut map: Vec<Vec<String>> = vec![Vec::new(); places];
        for i in 0..parts {
            if rng.gen_bool(share) {
                map[rng.gen_range(0..places)].push(format!("\"q{}\"", i));
            }
        }
        let entries: Vec<String> = map
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.is_empty())
            .map(|(p, s)| format!("p{p} = [{}]", s.join(", ")))
            .collect();
        format!("{{ {} }}", entries.join(", "))
    };
    t += &format!("[task]\ninitial = {}\n", stacks(rng, 0.95));
    let which = if rng.gen_bool(0.5) { "stacks" } else { "at" };
    t += &format!("goal.{which} = {}\n", stacks(rng, 0.8));
    let rest = ["any", "smaller_on_larger", "not_larger_on_smaller"][rng.gen_range(0..3)];
    t += &format!("rules.rest = \"{rest}\"\n");
    if parts >= 2 && rng.gen_bool(0.4) {
        t += "rules.before = [{ first = \"q0\", then = \"q1\" }]\n";
    }
    if rng.gen_bool(0.3) {
        t += &format!(
            "rules.never = [{{ part = \"q0\", place = \"p{}\" }}]\n",
            rng.gen_range(0..places)
        );
    }
    t
}

#[test]
fn random_descriptions_are_refused_or_learned_optimally_never_a_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let (mut accepted, mut refused) = (0, 0);
    for case in 0..400 {
        let text = random_task(&mut rng);
        let task: StackingTask = toml::from_str(&text).unwrap_or_else(|e| panic!("{text}\n{e}"));
        match Stacking::new(&task) {
            Err(e) => {
                assert!(!e.to_string().is_empty());
                refused += 1;
            }
            Ok(mut env) => {
                let Search::Found { actions, .. } = breadth_first(&mut env, 1_000_000) else {
                    panic!("case {case}: accepted but unreachable\n{text}");
                };
                let solution = solve(&task, &LearnOptions::default())
                    .unwrap_or_else(|e| panic!("case {case}: {e}\n{text}"));
                assert_eq!(solution.moves.len(), actions.len(), "case {case}\n{text}");
                accepted += 1;
            }
        }
    }
    // Both branches are exercised.
    assert!(
        accepted >= 20 && refused >= 20,
        "{accepted} accepted, {refused} refused"
    );
}

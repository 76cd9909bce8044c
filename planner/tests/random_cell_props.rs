//! Property test (fixed seed: the same cases every run): a random cell near the default one (bars
//! moved, a box somewhere, other disc sizes, approach heights and speeds) either plans, the plan
//! within the limits, or fails with a typed error of bad input (exit code 2) or of an infeasible
//! request (exit code 1), never a panic. Sixteen cases of one or two discs (under a second in all).

use planner::cell::{Cell, Fixture};
use planner::failure::{classify, Kind};
use planner::pipeline::{plan, PlanOptions, TimingMode};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

/// The random edits of the default cell.
#[derive(Debug, Clone)]
struct Edits {
    discs: usize,
    bar_moves: [(f64, f64); 3],
    obstacle: Option<([f64; 3], f64)>,
    largest: f64,
    approach_height: f64,
    line_speed: f64,
    stops: bool,
}

fn edits() -> impl Strategy<Value = Edits> {
    let moves = prop::array::uniform3((-0.2f64..0.3, -0.15f64..0.15));
    let obstacle = prop::option::weighted(
        0.3,
        (
            (0.2f64..0.9, -0.4f64..0.4, 0.0f64..0.4).prop_map(|(x, y, z)| [x, y, z]),
            0.01f64..0.2,
        ),
    );
    (
        1usize..=2,
        moves,
        obstacle,
        0.05f64..0.12,
        0.005f64..0.1,
        0.05f64..1.0,
        any::<bool>(),
    )
        .prop_map(
            |(discs, bar_moves, obstacle, largest, approach_height, line_speed, stops)| Edits {
                discs,
                bar_moves,
                obstacle,
                largest,
                approach_height,
                line_speed,
                stops,
            },
        )
}

fn cell(e: &Edits) -> Cell {
    let mut cell = Cell::default().with_discs(e.discs);
    for (bar, (dx, dy)) in cell.bars.iter_mut().zip(e.bar_moves) {
        bar.position[0] += dx;
        bar.position[1] += dy;
    }
    if let Some((center, size)) = e.obstacle {
        cell.obstacles.push(Fixture {
            name: "box".into(),
            center,
            size: [size; 3],
        });
    }
    cell.discs.largest = e.largest;
    cell.motion.approach_height = e.approach_height;
    cell.motion.line_speed = e.line_speed;
    cell
}

proptest! {
    #![proptest_config(Config {
        cases: 16,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x6365_6c6c),
        failure_persistence: None,
        ..Config::default()
    })]

    #[test]
    fn a_random_cell_near_the_default_plans_within_the_limits_or_fails_typed(e in edits()) {
        let cell = cell(&e);
        let options = PlanOptions {
            timing: if e.stops { TimingMode::Stops } else { TimingMode::Blended },
            ..PlanOptions::default()
        };
        let outcome = plan(&cell, &options);
        eprintln!("{}", match &outcome { Ok(p) => format!("planned {:.2} s", p.output.summary.cycle_time), Err(e) => planner::error_chain(e) });
        match outcome {
            Ok(p) => {
                let s = &p.output.summary;
                prop_assert!(s.cycle_time > 0.0 && s.samples > 1);
                prop_assert_eq!(s.samples, p.output.points.len());
                prop_assert!(s.worst_limit_margin.margin >= -1e-6, "{:?}", s.worst_limit_margin);
                prop_assert_eq!(s.moves, (1 << e.discs) - 1);
            }
            Err(err) => {
                let (kind, _) = classify(&err);
                let text = planner::error_chain(&err);
                prop_assert!(
                    matches!(kind, Kind::Input | Kind::Infeasible),
                    "{:?}: {}", kind, text
                );
                prop_assert!(text.len() > 20, "a reason, not {:?}", text);
            }
        }
    }
}

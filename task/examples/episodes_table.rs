//! Prints the table of episodes and steps to the paper's criterion and to coverage, for
//! n = 2…10, as in `task/LEARNING.md`: the mean over seeds 0..3, from bar 1 to bar 3.
//!
//! `cargo run --release -p task --example episodes_table`

use task::{solve, EpsilonSchedule, Exploration, HanoiSpec, LearnOptions, StopCriterion};

fn main() {
    let random = EpsilonSchedule {
        start: 1.0,
        end: 1.0,
        decay: 1.0,
    };
    let runs: [(&str, Exploration, StopCriterion, usize); 4] = [
        (
            "paper, random (ε = 1)",
            Exploration::EpsilonGreedy,
            StopCriterion::Paper,
            8,
        ),
        (
            "paper, untried-first",
            Exploration::UntriedFirst,
            StopCriterion::Paper,
            8,
        ),
        (
            "coverage, untried-first",
            Exploration::UntriedFirst,
            StopCriterion::Coverage,
            10,
        ),
        (
            "coverage, random (ε = 1)",
            Exploration::EpsilonGreedy,
            StopCriterion::Coverage,
            7,
        ),
    ];
    print!("| n | states |");
    for (name, ..) in &runs {
        print!(" {name}: episodes | steps | optimal after post-opt. |");
    }
    println!();
    print!("|---|---|");
    for _ in &runs {
        print!("---|---|---|");
    }
    println!();
    let seeds = 3u64;
    // Rows from the first argument on (default 2), to resume a long run.
    let first: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(2);
    for discs in first..=10 {
        let spec = HanoiSpec {
            discs,
            start_bar: 1,
            goal_bar: 3,
        };
        print!("| {discs} | {} |", 3usize.pow(discs as u32));
        for &(_, exploration, stop, max_n) in &runs {
            if discs > max_n {
                print!(" – | – | – |");
                continue;
            }
            let (mut episodes, mut steps, mut optimal) = (0u64, 0u64, 0u64);
            for seed in 0..seeds {
                let options = LearnOptions {
                    exploration,
                    epsilon: random,
                    stop,
                    seed,
                    ..LearnOptions::default()
                };
                match solve(&spec, &options) {
                    Ok(s) => {
                        episodes += s.learning.episodes;
                        steps += s.learning.steps;
                        optimal += u64::from(s.optimised_moves().len() == spec.optimal_moves());
                    }
                    Err(e) => panic!("{spec:?} {options:?}: {e}"),
                }
            }
            print!(
                " {} | {} | {optimal}/{seeds} |",
                episodes / seeds,
                steps / seeds
            );
        }
        println!();
    }
}

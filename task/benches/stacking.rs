//! Learning speed of stacking tasks: check the description, learn to coverage, post-optimise
//! (fast), roll out and write the program — [`task::stacking::solve`] whole — for 4-peg Hanoi
//! with 8 parts (65,536 arrangements) and the palletising example; and each example alone.
//!
//! `cargo bench -p tamp-task --bench stacking -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use task::stacking::{solve, Stacking, StackingTask};
use task::LearnOptions;

fn fixture(name: &str) -> StackingTask {
    let path = format!("{}/tests/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    toml::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("valid fixture")
}

fn learn_and_post_optimise(c: &mut Criterion) {
    let mut group = c.benchmark_group("stacking_solve");
    group.sample_size(10);
    for (name, moves) in [
        ("hanoi_4_pegs", 33),
        ("palletising", 8),
        ("hanoi_5_pegs", 15),
        ("sorting", 6),
        ("assembly", 4),
        ("unstacking", 7),
    ] {
        let task = fixture(name);
        let options = LearnOptions::default();
        group.bench_function(name, |b| {
            b.iter(|| {
                let solution = solve(&task, &options).expect("solvable");
                assert_eq!(solution.moves.len(), moves, "{name}");
                solution.learned.learning.steps
            })
        });
    }
    group.finish();
}

fn check_only(c: &mut Criterion) {
    let mut group = c.benchmark_group("stacking_check");
    group.sample_size(10);
    for name in ["hanoi_4_pegs", "palletising"] {
        let task = fixture(name);
        group.bench_function(name, |b| {
            b.iter(|| Stacking::new(&task).expect("valid").state_estimate())
        });
    }
    group.finish();
}

criterion_group!(benches, learn_and_post_optimise, check_only);
criterion_main!(benches);

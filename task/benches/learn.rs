//! Learn and post-optimise Hanoi (the default options: least-tried exploration to coverage, fast
//! post-optimisation), for n = 4, 8, 10; and the two post-optimisations alone for n = 5.
//!
//! `cargo bench -p task --bench learn -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use task::{post_optimise, solve, Agent, Hanoi, HanoiSpec, LearnOptions, PostOptimisation};

fn learn_and_post_optimise(c: &mut Criterion) {
    let mut group = c.benchmark_group("learn_post_optimise");
    group.sample_size(10);
    for discs in [4usize, 8, 10] {
        let spec = HanoiSpec {
            discs,
            start_bar: 1,
            goal_bar: 3,
        };
        let options = LearnOptions::default();
        group.bench_with_input(BenchmarkId::from_parameter(discs), &spec, |b, spec| {
            b.iter(|| {
                let solution = solve(spec, &options).expect("solvable");
                assert_eq!(solution.optimised_moves().len(), spec.optimal_moves());
                solution.learning.steps
            })
        });
    }
    group.finish();
}

fn post_optimisations(c: &mut Criterion) {
    let spec = HanoiSpec {
        discs: 5,
        start_bar: 1,
        goal_bar: 3,
    };
    let mut env = Hanoi::new(&spec).unwrap();
    let mut agent = Agent::new(&env);
    agent.learn(&mut env, &LearnOptions::default()).unwrap();
    let mut group = c.benchmark_group("post_optimise_n5");
    group.sample_size(10);
    for method in [PostOptimisation::Listing1, PostOptimisation::Fast] {
        group.bench_function(format!("{method:?}"), |b| {
            b.iter(|| post_optimise(&agent, 0.8, method, false).1.row_updates)
        });
    }
    group.finish();
}

criterion_group!(benches, learn_and_post_optimise, post_optimisations);
criterion_main!(benches);

//! Speed of the collision world and the planner in a Hanoi cell around the Agilus.
//!
//! `cargo bench -p motion --bench world -- --warm-up-time 1 --measurement-time 3`

mod cell;

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use motion::planner::{plan_path, PlanOptions};

fn full_check(c: &mut Criterion) {
    let (_robot, world, carry) = cell::transfer_world();
    assert!(world.is_free(&carry), "{:?}", world.in_collision(&carry));
    let mut g = c.benchmark_group("world");
    g.bench_function("full_check_carrying", |b| {
        b.iter(|| world.is_free(black_box(&carry)))
    });
    g.bench_function("full_check_brute_force", |b| {
        b.iter(|| world.in_collision_brute_force(black_box(&carry)))
    });
    g.bench_function("min_distance", |b| {
        b.iter(|| world.distance(black_box(&carry)))
    });
    g.bench_function("min_distance_brute_force", |b| {
        b.iter(|| world.distance_brute_force(black_box(&carry)))
    });
    g.finish();
}

fn detour(c: &mut Criterion) {
    let (_robot, world, start, goal) = cell::detour_world();
    // The distribution over 100 seeds, printed once.
    let mut times = Vec::new();
    let mut solved = 0;
    for seed in 0..100 {
        let options = PlanOptions {
            seed,
            ..PlanOptions::default()
        };
        let t = Instant::now();
        let planned = plan_path(&world, &start, &goal, &options).expect("valid input");
        times.push(t.elapsed().as_secs_f64() * 1e3);
        solved += usize::from(planned.is_solved());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "detour transfer over 100 seeds: {solved}/100 solved; time [ms] min {:.2} p10 {:.2} median {:.2} p90 {:.2} max {:.2}",
        times[0], times[10], times[50], times[90], times[99]
    );
    let mut seed = 0;
    c.bench_function("plan_detour_transfer", |b| {
        b.iter(|| {
            seed = (seed + 1) % 100;
            let options = PlanOptions {
                seed,
                ..PlanOptions::default()
            };
            plan_path(&world, &start, &goal, &options)
        })
    });
}

criterion_group!(benches, full_check, detour);
criterion_main!(benches);

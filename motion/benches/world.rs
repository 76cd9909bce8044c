//! Speed of the collision world and the planner in a Hanoi cell around the Agilus.
//!
//! `cargo bench -p motion --bench world -- --warm-up-time 1 --measurement-time 3`

mod cell;

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use motion::planner::{plan_path, PlanOptions};

fn full_check(c: &mut Criterion) {
    let (robot, world, carry) = cell::transfer_world();
    assert!(world.is_free(&carry), "{:?}", world.in_collision(&carry));
    // CPU time per call, printed once: on a shared machine the wall-clock medians below also
    // contain the time spent waiting for a core.
    let n = 500_000;
    let cpu0 = cpu_seconds();
    for _ in 0..n {
        black_box(world.is_free(black_box(&carry)));
    }
    let check_us = (cpu_seconds() - cpu0) / n as f64 * 1e6;
    let cpu0 = cpu_seconds();
    for _ in 0..n / 4 {
        black_box(world.distance(black_box(&carry)).ok());
    }
    let distance_us = (cpu_seconds() - cpu0) / (n / 4) as f64 * 1e6;
    println!("CPU time per call: full check {check_us:.2} µs, min distance {distance_us:.2} µs");
    let mut g = c.benchmark_group("world");
    let mut frames = Vec::new();
    g.bench_function("robot_frames_only", |b| {
        b.iter(|| robot.frames(black_box(&carry), &mut frames))
    });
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

/// User + system CPU time of this process \[s\] (from /proc; 0 elsewhere), to tell the cost of
/// the work from the wait on a shared machine.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (ticks(11) + ticks(12)) / 100.0
}

fn detour(c: &mut Criterion) {
    let (_robot, world, start, goal) = cell::detour_world();
    // The distribution over 100 seeds, printed once.
    let mut times = Vec::new();
    let mut solved = 0;
    let cpu0 = cpu_seconds();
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
    let cpu_ms = (cpu_seconds() - cpu0) * 10.0;
    times.sort_by(f64::total_cmp);
    println!(
        "detour transfer over 100 seeds: {solved}/100 solved; wall time [ms] min {:.2} p10 {:.2} median {:.2} p90 {:.2} max {:.2}; mean CPU time {cpu_ms:.2} ms",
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

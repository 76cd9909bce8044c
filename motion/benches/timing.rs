//! Timing benches: retime 6 joints × 10 waypoints (with and without jerk limits; the blended
//! timing and the time-optimal one exactly through the waypoints, checked as sampled; without
//! jerk by the default reachability analysis and by the convex program), the checked
//! retiming of 10⁴ and 10⁵ dense waypoints without a jerk limit, and the collision-aware
//! optimisation of one transfer move.

mod cell;
mod paths;

use criterion::{criterion_group, criterion_main, Criterion};
use motion::optimise::{optimise, JointSpaceBall, OptimiseOptions, WorldDistance};
use motion::planner::{plan_path, PlanOptions};
use motion::timing::{
    retime, retime_checked, JointPath, OptimalOptions, TimingMethod, TimingOptions,
};
use paths::{dense, ten_waypoints};

fn bench_retime(c: &mut Criterion) {
    let limits = robots::Robot::agilus().limits;
    let path = ten_waypoints(0);
    c.bench_function("retime_10_waypoints_jerk", |b| {
        b.iter(|| retime(&path, &limits, &TimingOptions::default()).unwrap())
    });
    let plain = TimingOptions {
        limit_jerk: false,
        ..TimingOptions::default()
    };
    c.bench_function("retime_10_waypoints_no_jerk", |b| {
        b.iter(|| retime(&path, &limits, &plain).unwrap())
    });
}

fn bench_convex(c: &mut Criterion) {
    let limits = robots::Robot::agilus().limits;
    let path = ten_waypoints(0);
    let plain = OptimalOptions {
        limit_jerk: false,
        ..OptimalOptions::default()
    };
    c.bench_function("retime_checked_10_waypoints_no_jerk", |b| {
        b.iter(|| retime_checked(&path, &limits, &plain).unwrap())
    });
    // the same discrete problem by the convex program (the default: the reachability
    // analysis alone)
    let convex = OptimalOptions {
        method: TimingMethod::Convex,
        ..plain.clone()
    };
    c.bench_function("retime_checked_10_waypoints_no_jerk_convex", |b| {
        b.iter(|| retime_checked(&path, &limits, &convex).unwrap())
    });
    let jerk = OptimalOptions::default();
    c.bench_function("retime_checked_10_waypoints_jerk", |b| {
        b.iter(|| retime_checked(&path, &limits, &jerk).unwrap())
    });
}

fn bench_dense(c: &mut Criterion) {
    let limits = robots::Robot::agilus().limits;
    let plain = OptimalOptions {
        limit_jerk: false,
        ..OptimalOptions::default()
    };
    let mut group = c.benchmark_group("retime_checked_dense");
    group.sample_size(10);
    for n in [10_000, 100_000] {
        let path = dense(n);
        group.bench_function(format!("{n}_waypoints_no_jerk"), |b| {
            b.iter(|| retime_checked(&path, &limits, &plain).unwrap())
        });
    }
    group.finish();
}

fn bench_optimise(c: &mut Criterion) {
    let limits = robots::Robot::agilus().limits;
    // A transfer from above one bar to above another, an obstacle in between.
    let path = JointPath::new(vec![
        [-0.8, -1.2, 1.2, 0.0, 0.3, 0.0],
        [0.8, -1.2, 1.2, 0.0, 0.3, 0.0],
    ]);
    let ball = JointSpaceBall {
        centre: [0.0, -1.15, 1.2, 0.05, 0.3, 0.0],
        radius: 0.25,
    };
    let options = OptimiseOptions {
        clearance: 0.02,
        ..OptimiseOptions::default()
    };
    let out = optimise(&path, &limits, Some(&ball), &options).unwrap();
    eprintln!(
        "transfer: status {:?}, {} solves, {} iterations, duration {:.3} s (seed {:.3} s)",
        out.status,
        out.solves,
        out.iterations,
        motion::sample::Timed::duration(&out.trajectory),
        out.seed_duration
    );
    c.bench_function("optimise_transfer_with_obstacle", |b| {
        b.iter(|| optimise(&path, &limits, Some(&ball), &options).unwrap())
    });
}

/// The collision-aware optimisation of one real transfer: disc 1 carried from above bar 1 to
/// above bar 2 past a wall, along the planner's path, corners cut within 0.05 rad and pushed
/// back out of the wall by the sequential convex loop (as in `tests/optimise_world.rs`).
fn bench_optimise_world(c: &mut Criterion) {
    let (robot, world, start, goal) = cell::detour_world();
    let planned = plan_path(&world, &start, &goal, &PlanOptions::default()).unwrap();
    let path = JointPath::new(planned.path);
    let options = OptimiseOptions {
        via_tolerance: 0.05,
        clearance: 0.005,
        ..OptimiseOptions::default()
    };
    let adapter = WorldDistance::new(&world, options.clearance + options.activation);
    let out = optimise(&path, &robot.limits, Some(&adapter), &options).unwrap();
    eprintln!(
        "world transfer: {} waypoints, status {:?}, {} solves, {} iterations, duration {:.3} s (seed {:.3} s), min distance {:?}",
        path.waypoints.len(),
        out.status,
        out.solves,
        out.iterations,
        motion::sample::Timed::duration(&out.trajectory),
        out.seed_duration,
        out.min_distance
    );
    c.bench_function("optimise_transfer_world", |b| {
        b.iter(|| optimise(&path, &robot.limits, Some(&adapter), &options).unwrap())
    });
    // The same without the world: what the duration search alone costs.
    c.bench_function("optimise_transfer_world_blind", |b| {
        b.iter(|| optimise(&path, &robot.limits, None, &options).unwrap())
    });
    let mut distances = Vec::new();
    c.bench_function("world_signed_distances", |b| {
        b.iter(|| {
            distances.clear();
            motion::optimise::SignedDistance::signed_distances(&adapter, &start, &mut distances);
            distances.len()
        })
    });
}

criterion_group!(
    benches,
    bench_retime,
    bench_convex,
    bench_dense,
    bench_optimise,
    bench_optimise_world
);
criterion_main!(benches);

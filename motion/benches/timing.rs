//! Timing benches: retime 6 joints × 10 waypoints (with and without jerk limits) and the
//! collision-aware optimisation of one transfer move.

use criterion::{criterion_group, criterion_main, Criterion};
use motion::timing::{retime, JointPath, TimingOptions};
use rand::{Rng, SeedableRng};

fn ten_waypoints(seed: u64) -> JointPath {
    let limits = robots::Robot::agilus().limits;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    JointPath::new(
        (0..10)
            .map(|_| {
                std::array::from_fn(|j| {
                    let (lo, hi) = (limits.lower[j], limits.upper[j]);
                    0.5 * (lo + hi) + 0.5 * (hi - lo) * (rng.gen::<f64>() - 0.5)
                })
            })
            .collect(),
    )
}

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

criterion_group!(benches, bench_retime);
criterion_main!(benches);

//! The timing benches' paths (also used by `examples/profile_retime.rs`).

use motion::timing::JointPath;
use rand::{Rng, SeedableRng};

/// 6 joints × 10 random waypoints in the middle half of the Agilus' position range.
pub fn ten_waypoints(seed: u64) -> JointPath {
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

/// `n` waypoints 1 mrad apart along a smooth curve (an IK line's shape).
pub fn dense(n: usize) -> JointPath {
    JointPath::new(
        (0..n)
            .map(|i| {
                let x = i as f64 * 1e-3;
                [
                    0.5 * (0.1 * x).sin(),
                    -1.2 + 0.01 * x,
                    1.0,
                    0.3 * x.cos(),
                    0.2,
                    0.0,
                ]
            })
            .collect(),
    )
}

//! Prints, as JSON, 20 random 6-joint paths of 5–12 waypoints with the Agilus limits, our
//! convex time-optimal durations through the waypoints (the program's own, and as checked at
//! 4 ms, without and with jerk limits), the largest miss of a waypoint, and the spline we time
//! (densely sampled by its parameter), so that `scripts/compare_toppra.py --spline` can time
//! the same spline with TOPP-RA.
//!
//! `cargo run --release -p tamp-motion --example compare_toppra_spline > target/spline.json`

use motion::sample::Timed;
use motion::timing::spline::JointSpline;
use motion::timing::{retime_checked, time_exact, JointPath, OptimalOptions};
use rand::{Rng, SeedableRng};

fn main() {
    let limits = robots::Robot::agilus().limits;
    let mut cases = Vec::new();
    for seed in 0..20u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1000 + seed);
        let n = rng.gen_range(5..=12);
        let waypoints: Vec<motion::Joints> = (0..n)
            .map(|_| {
                std::array::from_fn(|j| {
                    let (lo, hi) = (limits.lower[j], limits.upper[j]);
                    0.5 * (lo + hi) + 0.5 * (hi - lo) * (rng.gen::<f64>() - 0.5)
                })
            })
            .collect();
        let path = JointPath::new(waypoints.clone());
        let plain = OptimalOptions {
            limit_jerk: false,
            ..OptimalOptions::default()
        };
        let jerk = OptimalOptions::default();
        let clock = std::time::Instant::now();
        let (raw, stats) = time_exact(&path, &limits, &plain).expect("valid path");
        let raw_ms = clock.elapsed().as_secs_f64() * 1e3;
        let checked = retime_checked(&path, &limits, &plain).expect("valid path");
        let clock = std::time::Instant::now();
        let with_jerk = retime_checked(&path, &limits, &jerk);
        let jerk_ms = clock.elapsed().as_secs_f64() * 1e3;
        let miss = raw
            .waypoint_times
            .iter()
            .zip(&waypoints)
            .map(|(&t, w)| {
                let q = raw.sample_at(t).positions;
                (0..6).map(|j| (q[j] - w[j]).abs()).fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        let spline = JointSpline::new(&waypoints).expect("distinct waypoints");
        let m = (spline.length() / 0.002).ceil() as usize;
        let s: Vec<f64> = (0..=m)
            .map(|k| spline.length() * k as f64 / m as f64)
            .collect();
        let q: Vec<motion::Joints> = s.iter().map(|&u| spline.eval(u)[0]).collect();
        cases.push(serde_json::json!({
            "seed": 1000 + seed,
            "waypoints": n,
            "sections": stats.sections,
            "stops_added": stats.stops_added,
            "duration_program": raw.duration(),
            "duration_no_jerk": checked.trajectory.duration(),
            "slow_down_no_jerk": checked.stats.slow_down,
            "duration_jerk": with_jerk.as_ref().map(|r| r.trajectory.duration()).ok(),
            "jerk_error": with_jerk.as_ref().err().map(|e| e.to_string()),
            "ms_no_jerk": raw_ms,
            "ms_jerk": jerk_ms,
            "waypoint_miss": miss,
            "path_length": spline.length(),
            "s": s,
            "q": q,
        }));
    }
    let out = serde_json::json!({
        "max_velocity": limits.max_velocity,
        "max_acceleration": limits.max_acceleration,
        "cases": cases,
    });
    println!("{out}");
}

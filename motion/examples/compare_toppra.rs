//! Prints, as JSON, a few 10-waypoint paths with the Agilus limits, our durations with and
//! without jerk limits, and the geometric path (densely sampled by arc length) that we time,
//! so that `scripts/compare_toppra.py` can time the same path with TOPP-RA.
//!
//! `cargo run -p motion --example compare_toppra > target/compare.json`

use motion::sample::Timed;
use motion::timing::path::BlendedPath;
use motion::timing::{retime, JointPath, TimingOptions};
use rand::{Rng, SeedableRng};

fn main() {
    let limits = robots::Robot::agilus().limits;
    let mut cases = Vec::new();
    for seed in 0..5u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let waypoints: Vec<motion::Joints> = (0..10)
            .map(|_| {
                std::array::from_fn(|j| {
                    let (lo, hi) = (limits.lower[j], limits.upper[j]);
                    0.5 * (lo + hi) + 0.5 * (hi - lo) * (rng.gen::<f64>() - 0.5)
                })
            })
            .collect();
        let path = JointPath::new(waypoints.clone());
        let plain = TimingOptions {
            limit_jerk: false,
            ..TimingOptions::default()
        };
        let jerk = TimingOptions::default();
        let a = retime(&path, &limits, &plain).expect("valid path");
        let b = retime(&path, &limits, &jerk).expect("valid path");
        // The geometric path without jerk limits: one section, blends within the tolerance.
        let devs: Vec<f64> = (0..waypoints.len())
            .map(|i| {
                if i == 0 || i + 1 == waypoints.len() {
                    0.0
                } else {
                    plain.via_tolerance
                }
            })
            .collect();
        let geo = BlendedPath::new(&waypoints, &devs);
        let n = (geo.length() / 0.002).ceil() as usize;
        let samples: Vec<(f64, motion::Joints)> = (0..=n)
            .map(|k| {
                let s = geo.length() * k as f64 / n as f64;
                (s, geo.eval(s).0)
            })
            .collect();
        cases.push(serde_json::json!({
            "seed": seed,
            "duration_no_jerk": a.trajectory.duration(),
            "duration_jerk": b.trajectory.duration(),
            "vias_made_stops_jerk": b.stats.vias_made_stops,
            "builds_jerk": b.stats.builds,
            "path_length": geo.length(),
            "s": samples.iter().map(|x| x.0).collect::<Vec<_>>(),
            "q": samples.iter().map(|x| x.1).collect::<Vec<_>>(),
        }));
    }
    let out = serde_json::json!({
        "max_velocity": limits.max_velocity,
        "max_acceleration": limits.max_acceleration,
        "cases": cases,
    });
    println!("{out}");
}

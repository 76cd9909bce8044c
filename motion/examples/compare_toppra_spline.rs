//! Prints, as JSON, 20 random 6-joint paths of 5–12 waypoints with the Agilus limits, our
//! time-optimal durations through the waypoints (the default method's own and the convex
//! program's, and as checked at 4 ms, without and with jerk limits), the largest miss of a
//! waypoint, the spline we time (densely sampled by its parameter) and, on 1,500 stations, its
//! exact derivatives up to the third, so that `scripts/compare_toppra_spline.py` can time the
//! same spline with TOPP-RA and with copp's jerk-limited TOPP3.
//!
//! `cargo run --release -p tamp-motion --example compare_toppra_spline > target/spline.json`
//! (an argument: the grid step `[rad]` of the jerk-limited programs, else the default).

use motion::sample::Timed;
use motion::timing::spline::JointSpline;
use motion::timing::{retime_checked, time_exact, JointPath, OptimalOptions, TimingMethod};
use rand::{Rng, SeedableRng};

fn main() {
    let limits = robots::Robot::agilus().limits;
    let defaults = OptimalOptions::default();
    let jerk_step = std::env::args()
        .nth(1)
        .map_or(defaults.jerk_step, |a| a.parse().expect("a grid step"));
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
        let jerk = OptimalOptions {
            jerk_step,
            ..OptimalOptions::default()
        };
        let clock = std::time::Instant::now();
        let (raw, stats) = time_exact(&path, &limits, &plain).expect("valid path");
        let raw_ms = clock.elapsed().as_secs_f64() * 1e3;
        let convex = OptimalOptions {
            method: TimingMethod::Convex,
            ..plain.clone()
        };
        let clock = std::time::Instant::now();
        let (by_program, _) = time_exact(&path, &limits, &convex).expect("valid path");
        let convex_ms = clock.elapsed().as_secs_f64() * 1e3;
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
        let stations = 1500;
        let copp: Vec<[motion::Joints; 4]> = (0..=stations)
            .map(|k| spline.eval(spline.length() * k as f64 / stations as f64))
            .collect();
        cases.push(serde_json::json!({
            "seed": 1000 + seed,
            "waypoints": n,
            "sections": stats.sections,
            "stops_added": stats.stops_added,
            "duration_program": raw.duration(),
            "duration_convex": by_program.duration(),
            "ms_convex": convex_ms,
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
            "copp_s": (0..=stations)
                .map(|k| spline.length() * k as f64 / stations as f64)
                .collect::<Vec<_>>(),
            "copp_q": copp.iter().map(|d| d[0]).collect::<Vec<_>>(),
            "copp_dq": copp.iter().map(|d| d[1]).collect::<Vec<_>>(),
            "copp_ddq": copp.iter().map(|d| d[2]).collect::<Vec<_>>(),
            "copp_dddq": copp.iter().map(|d| d[3]).collect::<Vec<_>>(),
        }));
    }
    let out = serde_json::json!({
        "max_velocity": limits.max_velocity,
        "max_acceleration": limits.max_acceleration,
        "max_jerk": limits.max_jerk,
        "cases": cases,
    });
    println!("{out}");
}

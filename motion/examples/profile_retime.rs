//! One checked retiming, repeated, with its figures: for profiling (`valgrind --tool=callgrind`)
//! and CPU-time measurements of the benches' inputs.
//!
//! `cargo run --release -p tamp-motion --example profile_retime -- ten jerk 10`
//! `cargo run --release -p tamp-motion --example profile_retime -- dense:10000 jerk 1`
//!
//! Arguments: the path (`ten`: the bench's 6 joints × 10 waypoints; `dense:N`: N waypoints
//! 1 mrad apart, the bench's dense path), `jerk` or `plain`, the repetitions and, optionally,
//! the grid step `[rad]` of the jerk-limited programs (else the default).

use motion::sample::Timed;
use motion::timing::{retime_checked, OptimalOptions};

#[path = "../benches/paths.rs"]
mod paths;
use paths::{dense, ten_waypoints};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let which = args.first().map_or("ten", String::as_str);
    let jerk = args.get(1).is_none_or(|a| a == "jerk");
    let reps: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    let path = match which.strip_prefix("dense:") {
        Some(n) => dense(n.parse().expect("dense:N")),
        None => ten_waypoints(0),
    };
    let limits = robots::Robot::agilus().limits;
    let defaults = OptimalOptions::default();
    let options = OptimalOptions {
        limit_jerk: jerk,
        jerk_step: args
            .get(3)
            .map_or(defaults.jerk_step, |a| a.parse().expect("a grid step")),
        ..defaults
    };
    let clock = std::time::Instant::now();
    let mut last = None;
    for _ in 0..reps {
        last = Some(retime_checked(&path, &limits, &options));
    }
    let ms = clock.elapsed().as_secs_f64() * 1e3 / reps as f64;
    match last.expect("at least one repetition") {
        Ok(r) => println!(
            "{which} jerk={jerk}: {ms:.3} ms per retiming, duration {:.6} s, {:?}",
            r.trajectory.duration(),
            r.stats
        ),
        Err(e) => println!("{which} jerk={jerk}: {ms:.3} ms, refused: {e}"),
    }
}

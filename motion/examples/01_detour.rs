//! Plans the detour transfer of the benches over 20 seeds for a few planner settings and
//! prints success, median time and mean collision checks.
//!
//! `cargo run --release -p motion --example 01_detour`

#[path = "../benches/cell.rs"]
mod cell;

use motion::planner::{plan_path, PlanOptions};

fn main() {
    let (_robot, world, start, goal) = cell::detour_world();
    for (step, shortcuts) in [(0.3, 60), (0.3, 20), (0.6, 20), (1.0, 20), (0.6, 0)] {
        let mut times = Vec::new();
        let (mut solved, mut checks, mut length) = (0, 0, 0.0);
        for seed in 0..20 {
            let options = PlanOptions {
                seed,
                step,
                shortcut_iterations: shortcuts,
                ..Default::default()
            };
            let planned = plan_path(&world, &start, &goal, &options).expect("valid input");
            times.push(planned.stats.time * 1e3);
            solved += usize::from(planned.is_solved());
            checks += planned.stats.collision_checks;
            length += planned.stats.length;
        }
        times.sort_by(f64::total_cmp);
        println!(
            "step {step} m, {shortcuts} shortcuts: {solved}/20 solved, median {:.2} ms, {} checks, length {:.3} m (means)",
            times[10],
            checks / 20,
            length / 20.0
        );
    }
}

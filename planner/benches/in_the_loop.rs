//! Motion in the loop (issue 8): `tamp plan --feasibility motion` for 4 discs on the default
//! cell (learning with the motion oracle, then the whole pipeline), and the time-cost mode; and
//! the time-cost mode on `cells/hand_in_window.toml`, where it picks more moves than the
//! fewest (and also learns the fewest-moves plan to report its cycle time).

use criterion::{criterion_group, criterion_main, Criterion};
use planner::cell::Cell;
use planner::feasibility::{Feasibility, TaskCosts};
use planner::pipeline::{plan, PlanOptions};

fn in_the_loop(c: &mut Criterion) {
    let mut g = c.benchmark_group("in_the_loop");
    g.sample_size(10);
    for (name, feasibility, task_costs) in [
        ("motion_moves/4", Feasibility::Motion, TaskCosts::Moves),
        ("motion_time/4", Feasibility::Motion, TaskCosts::Time),
    ] {
        let options = PlanOptions {
            discs: Some(4),
            feasibility,
            task_costs,
            ..PlanOptions::default()
        };
        g.bench_function(name, |b| {
            b.iter(|| plan(&Cell::default(), &options).unwrap())
        });
    }
    let window = Cell::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cells/hand_in_window.toml"
    )))
    .unwrap();
    for n in [3, 4] {
        let options = PlanOptions {
            discs: Some(n),
            task_costs: TaskCosts::Time,
            feasibility: Feasibility::Motion,
            ..PlanOptions::default()
        };
        g.bench_function(format!("hand_in_window_time/{n}"), |b| {
            b.iter(|| plan(&window, &options).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, in_the_loop);
criterion_main!(benches);

//! `tamp reach` per layout on the default cell: the check alone, the check with the cycle time
//! of the fewest-moves plan (`--cycle-time`), and with the time-cost plan's (`--cycle-time
//! --task-costs time`); and the prediction alone, split into learning and timing.

use criterion::{criterion_group, criterion_main, Criterion};
use planner::cell::Cell;
use planner::feasibility::{predicted_cycle_time, TaskCosts};
use planner::reach::{check, robot_for_cell, ReachOptions};

fn reach(c: &mut Criterion) {
    let mut g = c.benchmark_group("reach");
    g.sample_size(20);
    let cell = Cell::default();
    let robot = robot_for_cell(&cell).unwrap();
    for (name, cycle_time) in [
        ("check", None),
        ("check_cycle_moves", Some(TaskCosts::Moves)),
        ("check_cycle_time", Some(TaskCosts::Time)),
    ] {
        let options = ReachOptions {
            cycle_time,
            ..ReachOptions::default()
        };
        g.bench_function(name, |b| b.iter(|| check(&cell, &robot, &options)));
    }
    let (spec, learn) = planner::pipeline::task_spec(&cell);
    g.bench_function("learn_fewest_moves", |b| {
        b.iter(|| task::solve(&spec, &learn).unwrap())
    });
    let fewest = task::solve(&spec, &learn).unwrap().optimised;
    g.bench_function("time_fewest_moves", |b| {
        b.iter(|| {
            predicted_cycle_time(
                &cell,
                &robot,
                &spec,
                &learn,
                TaskCosts::Moves,
                Some(&fewest),
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, reach);
criterion_main!(benches);

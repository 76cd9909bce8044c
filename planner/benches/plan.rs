//! The whole pipeline of `tamp plan` (learning, IK, lines, timing, validation at 1 mm, scene)
//! on the default cell, for 3 and 6 discs, on one thread; rendering the files; and making the KRL
//! program of 6 discs (written, read back, its motion checked).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use planner::cell::Cell;
use planner::feasibility::{Feasibility, TaskCosts};
use planner::pipeline::{plan, PlanOptions, TimingMode};

fn pipeline(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for n in [3usize, 6] {
        for (name, timing) in [
            ("optimised", TimingMode::Optimised),
            ("blended", TimingMode::Blended),
            ("stops", TimingMode::Stops),
        ] {
            let options = PlanOptions {
                discs: Some(n),
                timing,
                ..PlanOptions::default()
            };
            g.bench_with_input(BenchmarkId::new(name, n), &options, |b, o| {
                b.iter(|| plan(&Cell::default(), o).unwrap())
            });
        }
    }
    g.finish();
    let blended = PlanOptions {
        timing: TimingMode::Blended,
        ..PlanOptions::default()
    };
    let p = plan(&Cell::default(), &blended).unwrap();
    c.bench_function("render_all/3", |b| {
        b.iter(|| planner::export::render_all(&p.output, None).unwrap())
    });
    // writing the KRL program of n = 6, reading it back and checking its motion (of the
    // blended plan, as the bar compares it with `plan/blended/6`)
    let six = PlanOptions {
        discs: Some(6),
        ..blended
    };
    let p6 = plan(&Cell::default(), &six).unwrap();
    c.bench_function("krl/6", |b| {
        b.iter(|| planner::export::krl::from_plan(&p6.output).unwrap())
    });
}

/// `tamp plan` of each stacking example of `cells/` (learning, poses, lines, transfers, timing,
/// validation, scene), and with motion in the loop: the bar is 1 s each.
fn stacking(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan_stacking");
    g.sample_size(10);
    let load = |name: &str| {
        let path = format!("{}/../cells/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        Cell::load(std::path::Path::new(&path)).expect("example cell")
    };
    for name in [
        "hanoi_4_pegs",
        "hanoi_5_pegs",
        "sorting",
        "palletising",
        "assembly",
        "unstacking",
    ] {
        let cell = load(name);
        g.bench_function(name, |b| {
            b.iter(|| plan(&cell, &PlanOptions::default()).unwrap())
        });
    }
    let cell = load("unstacking");
    for (name, feasibility, task_costs) in [
        ("unstacking_motion", Feasibility::Motion, TaskCosts::Moves),
        ("unstacking_time", Feasibility::Motion, TaskCosts::Time),
    ] {
        let options = PlanOptions {
            feasibility,
            task_costs,
            ..PlanOptions::default()
        };
        g.bench_function(name, |b| b.iter(|| plan(&cell, &options).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, pipeline, stacking);
criterion_main!(benches);

//! Plans a cell from its layout file: the library's whole stage chain, as `tamp plan` runs it.
//!
//! ```sh
//! cargo run -p tamp-planner --example 01_plan_cell [CELL.toml]
//! ```
//! Without an argument it plans `cells/default.toml` (three discs) and checks what it prints.

use planner::cell::Cell;
use planner::pipeline::{plan, PlanOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let given = std::env::args().nth(1);
    let path = given
        .clone()
        .unwrap_or_else(|| format!("{}/../cells/default.toml", env!("CARGO_MANIFEST_DIR")));
    let cell = Cell::load(std::path::Path::new(&path))?;
    let plan = plan(&cell, &PlanOptions::default())?;
    let s = &plan.output.summary;
    println!(
        "{path}: {} discs, {} moves, cycle time {:.3} s, {} samples every {} s, worst limit margin {:.3} ({} of {})",
        s.discs,
        s.moves,
        s.cycle_time,
        s.samples,
        s.sample_period,
        s.worst_limit_margin.margin,
        s.worst_limit_margin.quantity,
        s.worst_limit_margin.joint
    );
    // every plan is validated by the library before it is returned
    assert!(s.worst_limit_margin.margin >= 0.0);
    assert_eq!(s.samples, plan.output.points.len());
    assert_eq!(plan.output.events.len(), 2 * s.moves);
    if given.is_none() {
        // the default cell: three discs, the optimal 2^3 - 1 moves
        assert_eq!((s.discs, s.moves), (3, 7));
        assert!(
            s.cycle_time > 1.0 && s.cycle_time < 60.0,
            "{}",
            s.cycle_time
        );
    }
    Ok(())
}

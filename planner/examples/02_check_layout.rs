//! Checks a layout before planning it: every pose the task needs reachable, every vertical
//! line walkable, the task followed through the cell — the check `tamp reach` makes.
//!
//! ```sh
//! cargo run -p tamp-planner --example 02_check_layout
//! ```
//! It checks the default cell (workable), then the same cell with bar 3 moved out of reach
//! (not workable, and the report says why).

use planner::cell::Cell;
use planner::reach::{check_layout, robot_for_cell, ReachFailure, ReachOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut cell = Cell::default();
    let robot = robot_for_cell(&cell)?;
    let report = check_layout(&cell, &robot, &ReachOptions::default());
    println!(
        "default cell: workable {}, {} poses checked",
        report.workable,
        report.poses.len()
    );
    assert!(report.workable, "{:?}", report.reason_text);
    assert!(report.bars.iter().all(|b| b.workable));

    // bar 3 two metres away: the KR 6 R900 reaches 0.9 m
    cell.bars[2].position = [2.0, 0.0, 0.0];
    cell.table.size = [5.0, 5.0, 0.05];
    let report = check_layout(&cell, &robot, &ReachOptions::default());
    let why = report.reason_text.clone().unwrap_or_default();
    println!("bar 3 at x = 2 m: workable {}: {why}", report.workable);
    assert!(!report.workable);
    assert!(
        matches!(
            report.reason,
            Some(ReachFailure::Unreachable { bar: 3, .. })
                | Some(ReachFailure::InvalidLayout { .. })
        ),
        "{:?}",
        report.reason
    );
    Ok(())
}

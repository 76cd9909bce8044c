//! The planner library of tamp: the cell (layout file, defaults, validation, speed zones), the pipeline
//! that turns a task program into one validated trajectory, motion in the loop (`feasibility`:
//! the task layer learning from the motion layer's feasibility and cycle times), the exporters,
//! the reachability and cycle-time check of a layout (`reach`) and the HTML plan report
//! (`report`).
#![warn(missing_docs)]

pub mod cell;
pub mod export;
pub mod feasibility;
pub mod pipeline;
pub mod reach;
pub mod report;

/// An error and its sources, joined by `: ` (as the binary prints them).
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        out.push_str(": ");
        out.push_str(&s.to_string());
        source = s.source();
    }
    out
}

//! The planner library of tamp: plans a robot cell (a Towers-of-Hanoi pick-and-place task
//! for a KUKA KR 6 R900 sixx) from its layout file to a validated, timed joint trajectory and
//! the files a controller runs.
//!
//! # The stage chain
//! [`pipeline::plan`] runs one stage after the other, each computed once and passed on:
//!
//! ```text
//! cell        cell::Cell::load, validate (once), Cell::bodies, pipeline::robot_for
//!   │           (the robot with its tool and the one limit merge, pipeline::LimitOverride)
//! poses       pipeline::approach_joints: the IK of the approach poses, once
//!   │
//! task        pipeline::task_spec → feasibility::task_program: the task program, learned
//!   │           with the rules only, or with motion in the loop (feasibility::MotionModel)
//! lines,      pipeline::Builder: the vertical lines (motion::cartesian::walk, the one line
//! transfers     walk) and the transfers between the bars (planned detours where needed)
//!   │
//! timing      blended (the timing layer, line tops passed where they fit) or stops:
//!   │           samples, cycle time, the events and KRL steps as timed (no write-back)
//! validation  every sample against the limits (also by finite differences), the speed
//!   │           zones and the collision model; stops at the line tops once if refused
//! output      export::PlanOutput: samples, events, scene, summary, KRL steps
//!   │
//! export      export::json, csv, krl, ros2 (written whole through export::folder), and
//!             report (the HTML report, from the PlanOutput)
//! ```
//!
//! Every stage's failure is one [`pipeline::PlanError`], typed (which pose, which line, which
//! limit); [`failure`] classifies it for exit codes and JSON. Beside the chain: [`reach`]
//! checks a layout before it is planned (and maps where a bar may stand), and
//! [`feasibility`] is motion in the loop (the task layer learning which moves the robot can
//! make, and how long they take).
//!
//! ```no_run
//! let cell = planner::cell::Cell::load(std::path::Path::new("cells/default.toml"))?;
//! let plan = planner::pipeline::plan(&cell, &planner::pipeline::PlanOptions::default())?;
//! println!("{} moves in {:.3} s", plan.output.summary.moves, plan.output.summary.cycle_time);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! `examples/` holds small programs that use the library and check what they print:
//! `01_plan_cell` (plan a cell from its file), `02_check_layout` (the reach check) and
//! `03_retime_path` (retime a joint path); `cargo test` runs them.
#![warn(missing_docs)]

pub mod cell;
pub mod export;
pub mod failure;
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

//! The `tamp` library: the cell (layout file, defaults, validation), the pipeline that turns a
//! task program into one validated trajectory, the exporters, the reachability check of a
//! layout (`reach`) and the HTML plan report (`report`).
#![warn(missing_docs)]

pub mod cell;
pub mod export;
pub mod feasibility;
pub mod pipeline;
pub mod reach;
pub mod report;

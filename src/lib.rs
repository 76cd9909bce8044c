//! The `tamp` library: the cell (layout file, defaults, validation), the pipeline that turns a
//! task program into one validated trajectory, and the exporters.
#![warn(missing_docs)]

pub mod cell;
pub mod export;
pub mod feasibility;
pub mod pipeline;

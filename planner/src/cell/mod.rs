//! The cell: the layout file (TOML, JSON accepted), its built-in default, and its validation.
//!
//! One serde struct tree, every table with `deny_unknown_fields` and defaults, so that a layout
//! file only needs to say what differs from [`Cell::default`]. Everything is in SI units (m, rad,
//! s) and, unless said otherwise, in the robot's base frame (`base_link`): x forward, z up.
//!
//! ```
//! let cell = planner::cell::Cell::default();
//! cell.validate().unwrap();
//! assert_eq!(cell.bars.len(), 3);
//! assert_eq!(cell.disc_diameters().len(), 3);
//! ```
//!
//! `cells/default.toml` is a fully commented copy of the default and `cells/cell.schema.json` the
//! JSON Schema of the file (both tested against this module).
//!
//! One idea per file: `layout.rs` (the file's types), `defaults.rs` (the built-in cell),
//! `load.rs` (parsing and reading a file, the schema), `validate.rs` (every check of a layout,
//! in one place), `geometry.rs` (poses and sizes derived from a layout), `bodies.rs` (the
//! bodies the collision world and the exported scene are both built from) and `error.rs`.
//!
//! A stacking cell declares `[[places]]`, `[[parts]]` and `[task]` instead of the Hanoi of its
//! bars and discs: `stacking.rs` (their types and the task they give the task layer),
//! `stacking_check.rs` (their checks), `stations.rs` (poses at the places for both kinds of
//! cell, places and parts numbered from 1 as bars and discs are).

// The doc comments here are also the JSON Schema's descriptions (schemars), read by people
// editing a layout file: they keep units plain, `[m]`, which rustdoc would take for links.
#![allow(rustdoc::broken_intra_doc_links)]

mod bodies;
mod defaults;
mod error;
mod exact;
mod geometry;
mod layout;
mod load;
mod stacking;
mod stacking_check;
mod stations;
mod validate;

pub use bodies::{Body, BodyShape};
pub use error::CellError;
pub use layout::*;
pub use stacking::*;
pub use validate::MAX_COORDINATE_M;

/// How many bars a Hanoi cell has.
pub const BAR_COUNT: usize = 3;
/// The most discs a cell may hold: the most the task layer can learn ([`task::MAX_DISCS`],
/// bounded by memory).
pub const MAX_DISCS: usize = task::MAX_DISCS;
/// The built-in robot models, by the name `robot.model` takes.
pub const BUILT_IN_ROBOTS: &[&str] = &["agilus"];

//! The task stage: the Hanoi of a cell and the options it is learnt with.

use task::{HanoiSpec, LearnOptions};

use crate::cell::Cell;

/// The task of a cell: its Hanoi (all discs from bar 1 to bar 3) and the learning options
/// (the cell's seed) with which `tamp plan` solves it.
pub fn task_spec(cell: &Cell) -> (HanoiSpec, LearnOptions) {
    (
        HanoiSpec {
            discs: cell.discs.count,
            start_bar: 1,
            goal_bar: 3,
        },
        LearnOptions {
            seed: cell.motion.seed,
            ..LearnOptions::default()
        },
    )
}

//! The task program of the paper's Section 4: every (state, action) pair becomes
//! move(EulerC) → pick() → move(EulerC) → place(), carrying the bar and the disc level that the
//! motion layer turns into poses.

use serde::{Deserialize, Serialize};

use crate::hanoi::{HanoiState, HANOI_ACTIONS};
use crate::rollout::StateAction;

/// Why the robot moves: to pick a disc, or to place it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MovePurpose {
    /// Moving above a disc to pick it.
    Pick,
    /// Moving above a bar to place the held disc.
    Place,
}

/// One task of the program.
///
/// `level` is a slot on a bar, 0 = on the base: for a pick, the slot the picked disc occupies
/// (discs on the bar before the pick − 1); for a place, the slot it will occupy (discs on the bar
/// before the place).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskStep {
    /// move(EulerC): go to `bar` at `level`.
    Move {
        /// Bar 1..=3.
        bar: u8,
        /// Disc slot, 0 = on the base.
        level: usize,
        /// What follows: a pick or a place.
        purpose: MovePurpose,
    },
    /// pick(): grip disc `disc` at `level` of `bar`.
    Pick {
        /// Disc 1..=n, 1 the smallest.
        disc: usize,
        /// Bar 1..=3.
        bar: u8,
        /// Disc slot, 0 = on the base.
        level: usize,
    },
    /// place(): release disc `disc` at `level` of `bar`.
    Place {
        /// Disc 1..=n, 1 the smallest.
        disc: usize,
        /// Bar 1..=3.
        bar: u8,
        /// Disc slot, 0 = on the base.
        level: usize,
    },
}

/// A task program: four steps per move of a disc.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TaskProgram {
    /// The number of discs n.
    pub discs: usize,
    /// The steps, in order.
    pub steps: Vec<TaskStep>,
}

impl TaskProgram {
    /// The program of a Hanoi state–action sequence. Pairs whose action is illegal in their
    /// state (none, for a roll-out) and the final cancel are skipped.
    pub fn from_sequence(discs: usize, sequence: &[StateAction<HanoiState>]) -> Self {
        let mut steps = Vec::with_capacity(4 * sequence.len());
        for pair in sequence {
            let Some(action) = pair.action else { continue };
            let (from, to) = HANOI_ACTIONS[action];
            let (tops, counts) = pair.state.tops_and_counts(discs);
            let Some(disc) = tops[usize::from(from - 1)] else {
                continue;
            };
            let pick_level = counts[usize::from(from - 1)] - 1;
            let place_level = counts[usize::from(to - 1)];
            steps.push(TaskStep::Move {
                bar: from,
                level: pick_level,
                purpose: MovePurpose::Pick,
            });
            steps.push(TaskStep::Pick {
                disc,
                bar: from,
                level: pick_level,
            });
            steps.push(TaskStep::Move {
                bar: to,
                level: place_level,
                purpose: MovePurpose::Place,
            });
            steps.push(TaskStep::Place {
                disc,
                bar: to,
                level: place_level,
            });
        }
        Self { discs, steps }
    }

    /// The number of disc moves (pick–place pairs).
    pub fn moves(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| matches!(s, TaskStep::Pick { .. }))
            .count()
    }
}

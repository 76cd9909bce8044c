//! The task program of any pick-and-place environment: each move becomes
//! move → pick → move → place, naming places, parts and levels (the paper's Section 4, with
//! places and parts where Hanoi has bars and discs).

use serde::{Deserialize, Serialize};

use super::env::{Arrangement, Stacking};
use crate::env::{Environment, Oracle};
use crate::hanoi::{Hanoi, HanoiState, HANOI_ACTIONS};
use crate::rollout::StateAction;
use crate::{MovePurpose, Verdict};

/// One move of a part: from the top of one place to the top of another (0-based indices).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PartMove {
    /// The part moved.
    pub part: usize,
    /// The place it leaves.
    pub from: usize,
    /// Its level there (0 = on the place).
    pub from_level: usize,
    /// The place it goes to.
    pub to: usize,
    /// Its level there.
    pub to_level: usize,
}

/// An environment whose actions move one part from place to place.
pub trait PickPlace: Environment {
    /// The move `action` makes in `state`, or `None` if the rules forbid it.
    fn pick_place(&self, state: &Self::State, action: usize) -> Option<PartMove>;

    /// The names of the places, in index order.
    fn place_names(&self) -> Vec<String>;

    /// The names of the parts, in index order.
    fn part_names(&self) -> Vec<String>;
}

impl PickPlace for Stacking {
    fn pick_place(&self, state: &Arrangement, action: usize) -> Option<PartMove> {
        let (part, from_level, to_level) = self.allowed(state, action)?;
        let (from, to) = self.moves()[action];
        Some(PartMove {
            part,
            from: usize::from(from),
            from_level,
            to: usize::from(to),
            to_level,
        })
    }

    fn place_names(&self) -> Vec<String> {
        self.task().places.iter().map(|p| p.name.clone()).collect()
    }

    fn part_names(&self) -> Vec<String> {
        self.task().parts.iter().map(|p| p.name.clone()).collect()
    }
}

/// Hanoi as a pick-and-place environment: bar b is place b − 1, disc d is part d − 1.
impl PickPlace for Hanoi {
    fn pick_place(&self, state: &HanoiState, action: usize) -> Option<PartMove> {
        let (from, to) = HANOI_ACTIONS[action];
        let disc = self.moved_disc(state, from, to)?;
        let (_, counts) = state.tops_and_counts(self.spec().discs);
        Some(PartMove {
            part: disc - 1,
            from: usize::from(from - 1),
            from_level: counts[usize::from(from - 1)] - 1,
            to: usize::from(to - 1),
            to_level: counts[usize::from(to - 1)],
        })
    }

    fn place_names(&self) -> Vec<String> {
        (1..=3).map(|b| format!("bar_{b}")).collect()
    }

    fn part_names(&self) -> Vec<String> {
        (1..=self.spec().discs)
            .map(|d| format!("disc_{d}"))
            .collect()
    }
}

/// An oracle keeps the moves of the environment it wraps (it only forbids or prices them).
impl<E, F> PickPlace for Oracle<E, F>
where
    E: PickPlace,
    F: FnMut(&E::State, usize) -> Verdict,
{
    fn pick_place(&self, state: &E::State, action: usize) -> Option<PartMove> {
        self.inner.pick_place(state, action)
    }

    fn place_names(&self) -> Vec<String> {
        self.inner.place_names()
    }

    fn part_names(&self) -> Vec<String> {
        self.inner.part_names()
    }
}

/// One step of a [`StackProgram`] (0-based place and part indices; names in the program).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StackStep {
    /// move(EulerC): go to `place` at `level`.
    Move {
        /// The place.
        place: usize,
        /// The level, 0 = on the place.
        level: usize,
        /// What follows: a pick or a place.
        purpose: MovePurpose,
    },
    /// pick(): grip `part` at `level` of `place`.
    Pick {
        /// The part.
        part: usize,
        /// The place.
        place: usize,
        /// The level it occupies.
        level: usize,
    },
    /// place(): release `part` at `level` of `place`.
    Place {
        /// The part.
        part: usize,
        /// The place.
        place: usize,
        /// The level it will occupy.
        level: usize,
    },
}

/// A task program over places and parts: four steps per move, and the names to read it by.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct StackProgram {
    /// Place names by index.
    pub places: Vec<String>,
    /// Part names by index.
    pub parts: Vec<String>,
    /// The steps, in order.
    pub steps: Vec<StackStep>,
}

/// The moves of a state–action sequence in `env` (pairs whose action is forbidden, none in a
/// roll-out, and the final cancel are skipped).
pub fn moves_of<E: PickPlace>(env: &E, sequence: &[StateAction<E::State>]) -> Vec<PartMove> {
    sequence
        .iter()
        .filter_map(|pair| env.pick_place(&pair.state, pair.action?))
        .collect()
}

impl StackProgram {
    /// The program of a state–action sequence in `env`.
    pub fn from_sequence<E: PickPlace>(env: &E, sequence: &[StateAction<E::State>]) -> Self {
        let mut steps = Vec::with_capacity(4 * sequence.len());
        for m in moves_of(env, sequence) {
            steps.extend([
                StackStep::Move {
                    place: m.from,
                    level: m.from_level,
                    purpose: MovePurpose::Pick,
                },
                StackStep::Pick {
                    part: m.part,
                    place: m.from,
                    level: m.from_level,
                },
                StackStep::Move {
                    place: m.to,
                    level: m.to_level,
                    purpose: MovePurpose::Place,
                },
                StackStep::Place {
                    part: m.part,
                    place: m.to,
                    level: m.to_level,
                },
            ]);
        }
        Self {
            places: env.place_names(),
            parts: env.part_names(),
            steps,
        }
    }

    /// The number of part moves (pick–place pairs).
    pub fn moves(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| matches!(s, StackStep::Pick { .. }))
            .count()
    }

    /// One line per step with the names, e.g. `pick cap from tray_cap level 0`.
    pub fn describe(&self) -> Vec<String> {
        let place = |p: usize| self.places.get(p).map_or("?", String::as_str);
        let part = |p: usize| self.parts.get(p).map_or("?", String::as_str);
        self.steps
            .iter()
            .map(|s| match *s {
                StackStep::Move {
                    place: p,
                    level,
                    purpose,
                } => format!(
                    "move to {} level {level} to {}",
                    place(p),
                    match purpose {
                        MovePurpose::Pick => "pick",
                        MovePurpose::Place => "place",
                    }
                ),
                StackStep::Pick {
                    part: q,
                    place: p,
                    level,
                } => format!("pick {} from {} level {level}", part(q), place(p)),
                StackStep::Place {
                    part: q,
                    place: p,
                    level,
                } => format!("place {} on {} level {level}", part(q), place(p)),
            })
            .collect()
    }
}

//! Any stacking pick-and-place task, declared and learned the way the Towers of Hanoi are:
//! places (pegs, flat fixtures, slots), parts, an initial arrangement, a goal and rules
//! ([`StackingTask`]); the environment [`Stacking`] whose states are arrangements and whose
//! P·(P−1) actions move the top part of one place onto another; [`solve`], which learns it with
//! the same agent, post-optimisation and roll-out as Hanoi and writes a [`StackProgram`].
//!
//! ```
//! use task::stacking::{solve, StackingTask};
//! let task: StackingTask = serde_json::from_str(r#"{
//!   "places": [{"name": "in", "kind": "flat"}, {"name": "buffer", "kind": "flat"},
//!              {"name": "out", "kind": "flat"}],
//!   "parts": [{"name": "a"}, {"name": "b"}],
//!   "task": {"initial": {"in": ["a", "b"]}, "goal": {"stacks": {"out": ["a", "b"]}}}
//! }"#).unwrap();
//! let solution = solve(&task, &task::LearnOptions::default()).unwrap();
//! assert_eq!(solution.moves.len(), 3); // b to the buffer, a out, b out
//! assert_eq!(solution.program.steps.len(), 4 * 3);
//! ```
//!
//! # Rules and state
//! Only the top part of a stack is picked; a place holds at most its capacity (a slot one part)
//! and no part larger than its `max_size`; nothing is put on a supply; a part never visits a
//! place of rule `never`; rule `rest` says which part may rest on which. Precedence
//! (`first` before `then`) is a predicate on the arrangement, so the state is the arrangement
//! alone (see [`Precedence`]). A state is an [`Arrangement`]: per part, its place and level in a
//! u128. When the rest rule is `smaller_on_larger` the stacks' order is fixed by the sizes and a
//! state has the dense key Σ place_i · P^i (P^parts keys, the 65,536 of 4-peg Hanoi with 8
//! parts); otherwise the agent keeps a hash map. Before anything is learned [`Stacking::new`]
//! bounds the number of arrangements ([`Stacking::state_estimate`]), refuses a task whose
//! learning would exceed the memory budget ([`Limits`]), and, when the bound is small, searches
//! the arrangement graph breadth-first so that an unreachable goal is refused with a reason.
//!
//! # How the cell plugs in
//! The cell file's `[[places]]` entries carry this layer's keys (`name`, `kind`, `capacity`,
//! `max_size`, `supply`) plus the pose; its `[[parts]]` entries carry `name`, `size`, `kind`
//! plus the shape; its `[task]` section is [`TaskSection`] as it is. The cell deserialises its
//! own entries (with `deny_unknown_fields`), builds [`Place`] and [`Part`] lists in the same
//! order and hands a [`StackingTask`] to [`Stacking::new`]. Every index this layer returns — a
//! [`PartMove`]'s `from`/`to`/`part`, a [`StackStep`]'s `place`/`part` — is the index into the
//! cell's own lists, so the planner looks up the pose of place `i` and the grasp of part `j`
//! and the level gives the height on the stack. Motion in the loop wraps [`Stacking`] in
//! [`crate::Oracle`] exactly as it wraps [`crate::Hanoi`] ([`PickPlace`] passes through it).
//!
//! Limits: at most [`MAX_PLACES`] places, [`MAX_PARTS`] parts and [`MAX_LEVELS`] parts per
//! place (4 bits each in the state code).

mod description;
mod env;
mod error;
mod program;
mod search;
mod validate;

pub use description::{
    Goal, Never, Part, Place, PlaceKind, Precedence, RestEntry, RestRule, Rules, StackingTask,
    TaskSection, MAX_SIZE,
};
pub use env::{bytes_per_state, Arrangement, Limits, Stacking};
pub use error::StackingError;
pub use program::{moves_of, PartMove, PickPlace, StackProgram, StackStep};
pub use search::{breadth_first, Search};

use crate::learned::{learn_and_roll_out, Learned};
use crate::{LearnOptions, LearnStatus, Progress, TaskError};

/// The most places (P·(P−1) = 240 actions).
pub const MAX_PLACES: usize = 16;
/// The most parts.
pub const MAX_PARTS: usize = 16;
/// The most parts on one place (the largest capacity).
pub const MAX_LEVELS: usize = 16;

/// Everything [`solve`] found for a stacking task.
#[derive(Debug, Clone)]
pub struct StackingSolution {
    /// The checked environment.
    pub env: Stacking,
    /// The agent, the learning and post-optimisation reports and both roll-outs.
    pub learned: Learned<Arrangement>,
    /// The moves of the post-optimised roll-out.
    pub moves: Vec<PartMove>,
    /// The task program of the post-optimised roll-out.
    pub program: StackProgram,
}

/// Checks `task`, learns it with `options`, post-optimises, rolls out and builds the program.
///
/// # Errors
/// Every [`StackingError`] of [`Stacking::new`], and [`StackingError::Learning`] when learning
/// fails (bad options, or no plan when learning stopped before coverage).
pub fn solve(
    task: &StackingTask,
    options: &LearnOptions,
) -> Result<StackingSolution, StackingError> {
    solve_with_progress(task, options, &mut |_| {})
}

/// [`solve`] with a progress callback for learning (called every 2^16 steps).
pub fn solve_with_progress(
    task: &StackingTask,
    options: &LearnOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<StackingSolution, StackingError> {
    solve_within(task, &Limits::default(), options, progress)
}

/// [`solve_with_progress`] within `limits`. When the goal is unreachable but the task was too
/// large for the search of [`Stacking::with_limits`], learning to coverage finds that out (it
/// tries every action of every reachable arrangement) and a search counts the arrangements.
pub fn solve_within(
    task: &StackingTask,
    limits: &Limits,
    options: &LearnOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<StackingSolution, StackingError> {
    let mut env = Stacking::with_limits(task, limits)?;
    let learned = match learn_and_roll_out(&mut env, options, progress) {
        Err(
            e @ TaskError::NoPlan {
                status: LearnStatus::Covered,
                ..
            },
        ) => {
            return Err(match breadth_first(&mut env, usize::MAX) {
                Search::Unreachable { explored } => env.unreachable(explored),
                _ => StackingError::Learning(e),
            })
        }
        other => other?,
    };
    let moves = moves_of(&env, &learned.optimised);
    let program = StackProgram::from_sequence(&env, &learned.optimised);
    Ok(StackingSolution {
        env,
        learned,
        moves,
        program,
    })
}

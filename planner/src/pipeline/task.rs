//! The task stage: the Hanoi of a cell and the options it is learnt with, or a stacking
//! cell's task learnt into its program.

use task::stacking::{StackProgram, StackStep};
use task::{HanoiSpec, LearnOptions, TaskProgram, TaskStep};

use crate::cell::{Cell, CellError};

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

/// The task program of a stacking cell, learnt with the cell's seed: the task layer's
/// [`StackProgram`] (0-based places and parts, with their names) and the same steps as the
/// pipeline runs them ([`TaskProgram`]: place `i` is "bar" `i + 1`, part `k` "disc" `k + 1`).
///
/// # Errors
/// [`CellError::Task`] when the task layer refuses the task or finds no plan.
pub fn stacking_program(cell: &Cell) -> Result<(TaskProgram, StackProgram), CellError> {
    let spec = cell.stacking_task().ok_or_else(|| CellError::Stacking {
        subject: "task".into(),
        message: "a stacking cell needs [[places]], [[parts]] and [task]".into(),
    })?;
    let options = LearnOptions {
        seed: cell.motion.seed,
        ..LearnOptions::default()
    };
    let solution = task::stacking::solve(&spec, &options).map_err(CellError::Task)?;
    Ok((task_program_of(cell, &solution.program), solution.program))
}

/// The steps of a stacking cell's `program` as the pipeline runs them ([`TaskProgram`]: place
/// `i` is "bar" `i + 1`, part `k` "disc" `k + 1`).
pub(crate) fn task_program_of(cell: &Cell, program: &StackProgram) -> TaskProgram {
    let number = |place: usize| u8::try_from(place + 1).unwrap_or(u8::MAX);
    let steps = program
        .steps
        .iter()
        .map(|s| match *s {
            StackStep::Move {
                place,
                level,
                purpose,
            } => TaskStep::Move {
                bar: number(place),
                level,
                purpose,
            },
            StackStep::Pick { part, place, level } => TaskStep::Pick {
                disc: part + 1,
                bar: number(place),
                level,
            },
            StackStep::Place { part, place, level } => TaskStep::Place {
                disc: part + 1,
                bar: number(place),
                level,
            },
        })
        .collect();
    TaskProgram {
        discs: cell.parts.len(),
        steps,
    }
}

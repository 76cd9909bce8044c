//! Motion in the loop on a stacking cell: the same two environments as for Hanoi, over the
//! task layer's [`Stacking`] arrangements.
//!
//! - feasibility only: [`task::Oracle`] over [`Stacking`], a move the robot cannot make in the
//!   cell being illegal (−∞);
//! - time costs: [`TimedStacking`], whose state also holds the place the robot stands above,
//!   with reward R(s, a) − (time of the move \[s\]), post-optimised undiscounted.
//!
//! A move's spots ([`MoveSpots`]) come from the arrangement: the pick at the top of the stack
//! it leaves, the place on top of the stack it joins, each grasp at the height of the parts
//! below it ([`Cell::part_grasp`]), exactly where `tamp plan` later walks its lines. The cache
//! keys of [`MotionModel`] hold that height, so two stacks of one count but different parts are
//! two lines, and a transfer is keyed by (part, from, to) as on Hanoi: the part is held at the
//! same relative pose at every height of a place. The parts resting on the places are not in
//! the model's world: they stay below the transfer height, which clears the tallest stack any
//! place can hold ([`Cell::stacking_transfer_height`]); the pipeline's validation checks them.

use task::stacking::{Arrangement, PartMove, PickPlace, StackProgram, Stacking};
use task::{Environment, LearnOptions, Oracle, Outcome, StateAction, Verdict, ILLEGAL};

use super::model::{MotionModel, MoveSpots, Spot};
use super::{learn_plan, timed_outcome, FewestMoves, LoopReport, TaskCosts};
use crate::cell::{Cell, CellError};
use crate::pipeline::PlanError;

/// The parts (1-based) of `place` (0-based) in `state` below `level`, bottom first.
fn below(state: &Arrangement, parts: usize, place: usize, level: usize) -> Vec<usize> {
    let mut on: Vec<(usize, usize)> = (0..parts)
        .filter(|&i| state.place_of(i) == place && state.level_of(i) < level)
        .map(|i| (state.level_of(i), i + 1))
        .collect();
    on.sort_unstable();
    on.into_iter().map(|(_, p)| p).collect()
}

/// The place (1-based) of a 0-based index.
fn number(place: usize) -> u8 {
    u8::try_from(place + 1).unwrap_or(u8::MAX)
}

/// The spots of move `m` in `state` (the arrangement before it).
fn spots(model: &MotionModel, state: &Arrangement, parts: usize, m: &PartMove) -> MoveSpots {
    let part = m.part + 1;
    let from = model.stack_spot(
        number(m.from),
        &below(state, parts, m.from, m.from_level),
        part,
    );
    let to = model.stack_spot(number(m.to), &below(state, parts, m.to, m.to_level), part);
    MoveSpots {
        from,
        to,
        attach: from,
    }
}

/// The spot where the robot stands after placing on `at` (1-based; 0: the start): the grasp
/// of the top part of `at` in `state`.
fn standing(model: &MotionModel, state: &Arrangement, parts: usize, at: u8) -> Option<Spot> {
    if at == 0 {
        return Some(Spot::start(0));
    }
    let place = usize::from(at) - 1;
    let top = (0..parts)
        .filter(|&i| state.place_of(i) == place)
        .max_by_key(|&i| state.level_of(i))?;
    let level = state.level_of(top);
    Some(model.stack_spot(at, &below(state, parts, place, level), top + 1))
}

/// A state of [`TimedStacking`]: the arrangement, and the place the robot stands above
/// (1-based; 0 before the first move).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StackState {
    /// Where the parts are.
    pub arrangement: Arrangement,
    /// The place of the last place, 0 before the first move.
    pub at: u8,
}

/// A stacking task in a cell with time costs: R = R_task − (empty piece + loaded piece + two
/// gripper dwells) \[s\]; a move the robot cannot make is illegal.
pub struct TimedStacking<'m> {
    env: Stacking,
    model: &'m mut MotionModel,
}

impl<'m> TimedStacking<'m> {
    /// The environment of `env` in `model`'s cell.
    pub fn new(env: Stacking, model: &'m mut MotionModel) -> Self {
        Self { env, model }
    }

    /// The time of action `a` in `s` \[s\], `None` if illegal or impossible.
    pub fn move_time(&mut self, s: &StackState, a: usize) -> Option<f64> {
        let n = self.env.parts();
        let m = self.env.pick_place(&s.arrangement, a)?;
        let spots = spots(self.model, &s.arrangement, n, &m);
        let at = standing(self.model, &s.arrangement, n, s.at)?;
        let empty = self.model.empty_spots_time(&at, &spots.from)?;
        let loaded = self.model.loaded_spots_time(m.part + 1, &spots)?;
        Some(empty + loaded + 2.0 * self.model.gripper_dwell())
    }
}

impl Environment for TimedStacking<'_> {
    type State = StackState;

    fn action_count(&self) -> usize {
        self.env.action_count()
    }

    fn start(&self) -> StackState {
        StackState {
            arrangement: self.env.start(),
            at: 0,
        }
    }

    fn is_target(&self, s: &StackState) -> bool {
        self.env.is_target(&s.arrangement)
    }

    fn step(&mut self, s: &StackState, a: usize) -> Outcome<StackState> {
        let out = self.env.step(&s.arrangement, a);
        let at = self.env.moves()[a].1 + 1;
        timed_outcome(
            out,
            || self.move_time(s, a),
            s,
            |arrangement| StackState { arrangement, at },
        )
    }

    fn state_key(&self, s: &StackState) -> Option<usize> {
        let places = self.env.places() + 1;
        Some(self.env.state_key(&s.arrangement)? * places + usize::from(s.at))
    }

    fn key_bound(&self) -> Option<usize> {
        let places = self.env.places() + 1;
        self.env.key_bound().map(|k| k * places)
    }
}

/// The fewest-moves plan of `env` with the moves `model` cannot make illegal, and whether its
/// post-optimisation converged.
fn fewest_moves_plan(
    model: &mut MotionModel,
    env: &Stacking,
    learn: &LearnOptions,
) -> Result<(Vec<StateAction<Arrangement>>, bool), PlanError> {
    let rules = env.clone();
    let n = env.parts();
    let mut oracle = Oracle::new(env.clone(), |s: &Arrangement, a: usize| {
        match rules.pick_place(s, a) {
            Some(m) => {
                let spots = spots(model, s, n, &m);
                if model.check_spots(m.part + 1, &spots).is_err() {
                    Verdict::Illegal
                } else {
                    Verdict::Keep
                }
            }
            None => Verdict::Keep,
        }
    });
    match learn_plan(&mut oracle, learn, learn.gamma) {
        Ok(learned) => Ok(learned),
        Err(e) => {
            drop(oracle);
            Err(super::goal_blocked(model, e))
        }
    }
}

/// The cycle time `model` predicts for the moves of `plan` in `env` (the final retreat
/// included) \[s\]; `None` if a move is impossible.
fn sequence_time(
    model: &mut MotionModel,
    env: &Stacking,
    plan: &[StateAction<Arrangement>],
) -> Option<f64> {
    let mut timed = TimedStacking::new(env.clone(), model);
    let mut s = timed.start();
    let mut total = 0.0;
    for p in plan {
        if let Some(a) = p.action {
            total += timed.move_time(&s, a)?;
            let out = timed.step(&s, a);
            if out.reward == ILLEGAL {
                return None;
            }
            s = out.next;
        }
    }
    let last = standing(model, &s.arrangement, env.parts(), s.at)?;
    Some(total + model.final_spot_time(&last)?)
}

/// The program of a stacking cell with motion in the loop (feasibility, and time costs when
/// `costs` says so), and what motion in the loop did.
///
/// # Errors
/// [`CellError::Task`] when the task layer refuses the task, [`PlanError::GoalBlocked`] when no
/// plan the robot can make reaches the goal, and the errors of building the model.
pub(crate) fn stacking_program(
    cell: &Cell,
    model: &mut MotionModel,
    learn: &LearnOptions,
    costs: TaskCosts,
) -> Result<(StackProgram, LoopReport), PlanError> {
    let spec = cell.stacking_task().ok_or_else(|| CellError::Stacking {
        subject: "task".into(),
        message: "a stacking cell needs [[places]], [[parts]] and [task]".into(),
    })?;
    let env = Stacking::new(&spec).map_err(CellError::Task)?;
    let mut fewest = None;
    let (sequence, predicted, post_converged) = match costs {
        TaskCosts::Moves => {
            let (plan, converged) = fewest_moves_plan(model, &env, learn)?;
            (plan, None, converged)
        }
        TaskCosts::Time => {
            let mut timed = TimedStacking::new(env.clone(), model);
            let (plan, converged) = match learn_plan(&mut timed, learn, 1.0) {
                Ok(learned) => learned,
                Err(e) => {
                    drop(timed);
                    return Err(super::goal_blocked(model, e));
                }
            };
            drop(timed);
            let sequence: Vec<StateAction<Arrangement>> = plan
                .iter()
                .map(|p| StateAction {
                    state: p.state.arrangement,
                    action: p.action,
                })
                .collect();
            let total = sequence_time(model, &env, &sequence).unwrap_or(f64::NAN);
            let (moves_plan, _) = fewest_moves_plan(model, &env, learn)?;
            fewest = Some(FewestMoves {
                moves: moves_plan.iter().filter(|p| p.action.is_some()).count(),
                predicted_cycle_time: sequence_time(model, &env, &moves_plan).unwrap_or(f64::NAN),
                same_plan: moves_plan == sequence,
            });
            (sequence, Some(total), converged)
        }
    };
    let program = StackProgram::from_sequence(&env, &sequence);
    let report = LoopReport {
        feasibility: super::Feasibility::Motion,
        task_costs: costs,
        calls: model.calls,
        avoided: model.avoided(),
        moves: program.moves(),
        predicted_cycle_time: predicted,
        fewest_moves: fewest,
        post_converged,
    };
    Ok((program, report))
}

/// The cycle time the model predicts for the plan `tamp plan` makes of the stacking `cell`
/// with task costs `costs` (and its default optimised timing), as
/// [`super::predicted_cycle_time`] does for Hanoi: [`TaskCosts::Moves`] times the rules-only
/// fewest-moves plan (learnt with the cell's seed, `tamp plan`'s default; the task does not
/// depend on the layout, so a sweep may pass it as `fewest`), [`TaskCosts::Time`] learns the
/// time-cost plan with motion feasibility as [`super::stacking_task_program`] does.
///
/// # Errors
/// As [`super::predicted_cycle_time`]: [`super::PredictError::Plan`] when the model cannot be
/// built or the task not learned, [`super::PredictError::ImpossibleMove`] when a move of the
/// plan is impossible in the model (naming the moves it found impossible).
pub fn predicted_stacking_cycle_time(
    cell: &Cell,
    robot: &robots::Robot,
    costs: TaskCosts,
    fewest: Option<&[StateAction<Arrangement>]>,
) -> Result<super::PredictedCycle, super::PredictError> {
    let above = crate::pipeline::poses::approach_joints(cell, robot);
    let mut model = MotionModel::with_approach(cell, robot, &above)?;
    // `tamp plan`'s default optimised timing
    model.corner = crate::pipeline::timing::TopCorner::raising(cell);
    let learn = LearnOptions {
        seed: cell.motion.seed,
        ..LearnOptions::default()
    };
    let impossible = |model: &MotionModel| super::PredictError::ImpossibleMove {
        avoided: super::avoided_text(model),
    };
    match costs {
        TaskCosts::Moves => {
            let spec = cell.stacking_task().ok_or_else(|| {
                PlanError::from(CellError::Stacking {
                    subject: "task".into(),
                    message: "a stacking cell needs [[places]], [[parts]] and [task]".into(),
                })
            })?;
            let env = Stacking::new(&spec)
                .map_err(CellError::Task)
                .map_err(PlanError::from)?;
            let solved;
            let sequence = match fewest {
                Some(s) => s,
                None => {
                    solved = task::stacking::solve(&spec, &learn)
                        .map_err(CellError::Task)
                        .map_err(PlanError::from)?
                        .learned
                        .optimised;
                    &solved
                }
            };
            let cycle_time =
                sequence_time(&mut model, &env, sequence).ok_or_else(|| impossible(&model))?;
            Ok(super::PredictedCycle {
                task_costs: costs,
                moves: sequence.iter().filter(|p| p.action.is_some()).count(),
                cycle_time,
                fewest_moves: None,
                calls: model.calls,
            })
        }
        TaskCosts::Time => {
            let (program, report) = stacking_program(cell, &mut model, &learn, costs)?;
            match report.predicted_cycle_time.filter(|t| t.is_finite()) {
                Some(cycle_time) => Ok(super::PredictedCycle {
                    task_costs: costs,
                    moves: program.moves(),
                    cycle_time,
                    fewest_moves: report.fewest_moves,
                    calls: report.calls,
                }),
                None => Err(impossible(&model)),
            }
        }
    }
}

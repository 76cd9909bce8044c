//! Motion in the loop (issue 8): the task layer learns from the motion layer.
//!
//! [`MotionModel`] answers, for a move of the top disc, whether the robot can do it in this cell
//! — the pick and place poses reachable along their vertical lines without a change of
//! configuration, and a collision-free transfer between the two approach poses with the disc
//! attached (the pipeline's planner, its options and seed) — and how long its motion takes (the
//! gripper-to-gripper pieces retimed by the timing layer exactly as the pipeline does, a
//! planned detour's piece also by its smooth timings, raised or through its waypoints, each
//! certified in the cell without the other discs: on every detour cell of tests/cells the
//! predicted cycle time is the planned one to the last digit).
//!
//! Two environments use it:
//! - feasibility only ([`Feasibility::Motion`], [`TaskCosts::Moves`]): the task crate's
//!   [`task::Oracle`] over [`Hanoi`], an impossible move being [`Verdict::Illegal`] (−∞);
//! - time costs ([`TaskCosts::Time`]): [`TimedCell`], whose state also holds the bar the robot
//!   stands above (the empty motion to the next pick depends on it), with reward
//!   R(s, a) − (time of the move \[s\]); post-optimised undiscounted (γ = 1) so that the greedy plan
//!   minimises the sum of move times, i.e. the cycle time.
//!
//! # When time costs can change the plan, and what can block a move
//! Every move is timed as lines, gripper dwells and joint-space transfers between the bars'
//! fixed approach joints ([`crate::pipeline::approach_joints`]). Without speed zones, a direct
//! transfer a → b is never slower than a → c → b: each joint travels no further (triangle
//! inequality per joint), and the two moves add two lines, two dwells and a stop. And when a
//! carried disc can go a → c and c → b, the two transfers joined above bar c are themselves a
//! collision-free carried detour a → b (above bar c the disc clears every stack, since the
//! approach height clears the highest). Hence:
//! - with detours allowed, no obstacle can block a 1 ↔ 3 carry while 1 ↔ 2 and 2 ↔ 3 stay
//!   possible — only a planner that misses the detour through bar 2 could; a cell blocks
//!   1 ↔ 3 by forbidding carried detours (`motion.carry_detours = false`,
//!   `tests/cells/blocked_1_3.toml`), not by its geometry;
//! - obstacles alone do not make time costs pick more moves: that needs the planner's detour
//!   a → b to be slower than the two moves through bar c, i.e. worse than the detour it could
//!   have taken above bar c (on every obstacle cell tried the planner's detour was faster).
//!
//! Reduced-speed zones (`speed_zones` in the cell, `motion::zone`) break the triangle: a motion
//! whose TCP passes a zone is slowed near it, and the collision planner does not route around
//! a zone (it is not an obstacle). A zone across the direct path 1 ↔ 3 makes the direct moves
//! slow, and time costs then trade them for moves through bar 2: on
//! `cells/hand_in_window.toml` (n = 3) 9 moves and 42.0 s against the fewest-moves plan's 7
//! moves and 50.1 s. [`LoopReport::fewest_moves`]
//! gives the fewest-moves plan's cycle time next to the time-cost plan's.
//!
//! # Cache keys, and why they are sound
//! Every answer is cached; a key holds everything the motion depends on in the model:
//! - a line (approach or retreat) at (bar, level, direction): its poses are
//!   [`Cell::grasp_pose`]/[`Cell::approach_pose`], functions of bar and level only, and the IK
//!   walk starts from the bar's approach joints (fixed per bar);
//! - a loaded transfer at (disc, from bar, to bar): it runs between the two approach poses (no
//!   level in them), in the static world (table, bars, fixtures) with disc `disc` attached at
//!   its grasp (the same relative pose at every level). The discs resting on the bars are not
//!   in this world: they stay below the approach height, which clears the highest stack; the
//!   final validation of the pipeline checks them;
//! - the timing of a loaded piece at (disc, from, from level, to, to level), and of an empty
//!   piece at (bar the robot stands above, level of the disc it placed there, from, from level):
//!   a piece is the retreat line, the transfer and the approach line, so these are exactly the
//!   keys of its parts.

use robots::Robot;
use serde::Serialize;
use task::{
    post_optimise, rollout_policy, Agent, Environment, Hanoi, HanoiSpec, HanoiState, LearnOptions,
    Oracle, Outcome, StateAction, TaskError, TaskProgram, Verdict, HANOI_ACTIONS, ILLEGAL,
};

mod model;
mod refusal;
mod stacking;

pub use model::{MotionCalls, MotionModel, MoveSpots, Spot};
pub use refusal::{AvoidedMove, Direction, MoveRefusal, Naming};
pub use stacking::{predicted_stacking_cycle_time, StackState, TimedStacking};

use crate::cell::Cell;
use crate::pipeline::poses::{approach_joints, ApproachSolution};
use crate::pipeline::PlanError;

/// Which moves the task layer may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Feasibility {
    /// The rules of the game only (the paper).
    #[default]
    Rules,
    /// The rules, and only moves the motion layer can do in this cell.
    Motion,
}

/// What the task layer's post-optimisation minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskCosts {
    /// The number of moves (the paper: reward 1 at the goal, discounted).
    #[default]
    Moves,
    /// The motion time of the moves \[s\] (implies motion feasibility).
    Time,
}

/// What motion in the loop did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopReport {
    /// The feasibility mode.
    pub feasibility: Feasibility,
    /// The cost mode.
    pub task_costs: TaskCosts,
    /// Motion-layer calls and cache hits.
    pub calls: MotionCalls,
    /// Every reason a move was judged impossible (one entry per reason).
    pub avoided: Vec<AvoidedMove>,
    /// Moves of the plan.
    pub moves: usize,
    /// The cycle time the model predicts for the plan (time costs only; the model times the
    /// pieces as the plan's timing does, lines raised with the optimised timing) \[s\].
    pub predicted_cycle_time: Option<f64>,
    /// With time costs: the fewest-moves plan under the same feasibility (the plan
    /// `--task-costs moves --feasibility motion` gives), for comparison.
    pub fewest_moves: Option<FewestMoves>,
    /// Whether the post-optimisation reached its fixed point (else the plan may not be optimal).
    pub post_converged: bool,
}

/// The fewest-moves plan of a cell, timed by the same model as the time-cost plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FewestMoves {
    /// Its moves.
    pub moves: usize,
    /// Its cycle time as the model predicts it (what `tamp plan` gives for it) \[s\].
    pub predicted_cycle_time: f64,
    /// Whether it is the same sequence of moves as the time-cost plan.
    pub same_plan: bool,
}

/// A slot on a bar: (bar 1..=3, level).
type Slot = (u8, usize);

/// The disc, pick (bar, level) and place (bar, level) of action `a` in `s`, if the rules allow it.
fn geometry(s: &HanoiState, discs: usize, a: usize) -> Option<(usize, Slot, Slot)> {
    let (from, to) = HANOI_ACTIONS[a];
    let (tops, counts) = s.tops_and_counts(discs);
    let disc = tops[usize::from(from - 1)]?;
    if tops[usize::from(to - 1)].is_some_and(|t| t < disc) {
        return None;
    }
    Some((
        disc,
        (from, counts[usize::from(from - 1)] - 1),
        (to, counts[usize::from(to - 1)]),
    ))
}

/// A state of [`TimedCell`]: the discs, and the bar the robot stands above (0 = the start).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CellState {
    /// Where the discs are.
    pub hanoi: HanoiState,
    /// The bar of the last place (the robot is above it), 0 before the first move.
    pub at: u8,
}

/// Hanoi in a cell with time costs: R = R_hanoi − (empty piece + loaded piece + two gripper
/// dwells) \[s\]; a move the robot cannot do is illegal.
pub struct TimedCell<'m> {
    hanoi: Hanoi,
    model: &'m mut MotionModel,
}

impl<'m> TimedCell<'m> {
    /// The environment of `spec` in `model`'s cell.
    pub fn new(spec: &HanoiSpec, model: &'m mut MotionModel) -> Result<Self, TaskError> {
        Ok(Self {
            hanoi: Hanoi::new(spec)?,
            model,
        })
    }

    /// The time of action `a` in `s` \[s\], `None` if illegal or impossible.
    pub fn move_time(&mut self, s: &CellState, a: usize) -> Option<f64> {
        let n = self.hanoi.spec().discs;
        let (disc, from, to) = geometry(&s.hanoi, n, a)?;
        let at_level = if s.at == 0 {
            0
        } else {
            s.hanoi.tops_and_counts(n).1[usize::from(s.at - 1)].checked_sub(1)?
        };
        let empty = self.model.empty_time((s.at, at_level), from)?;
        let loaded = self.model.loaded_time(disc, from, to)?;
        Some(empty + loaded + 2.0 * self.model.gripper_dwell())
    }
}

impl Environment for TimedCell<'_> {
    type State = CellState;

    fn action_count(&self) -> usize {
        HANOI_ACTIONS.len()
    }

    fn start(&self) -> CellState {
        CellState {
            hanoi: self.hanoi.start(),
            at: 0,
        }
    }

    fn is_target(&self, s: &CellState) -> bool {
        self.hanoi.is_target(&s.hanoi)
    }

    fn step(&mut self, s: &CellState, a: usize) -> Outcome<CellState> {
        let out = self.hanoi.step(&s.hanoi, a);
        timed_outcome(
            out,
            || self.move_time(s, a),
            s,
            |hanoi| CellState {
                hanoi,
                at: HANOI_ACTIONS[a].1,
            },
        )
    }

    fn state_key(&self, s: &CellState) -> Option<usize> {
        Some(s.hanoi.0 as usize * 4 + usize::from(s.at))
    }

    fn key_bound(&self) -> Option<usize> {
        self.hanoi.key_bound().map(|k| 4 * k)
    }
}

/// The outcome of a timed move from `s`: illegal (the state kept) when the rules forbid it
/// (`out`) or the robot cannot make it (`time` gives none), else the reward less the move's
/// time and the next state `next(out.next)`.
fn timed_outcome<I, S: Copy>(
    out: Outcome<I>,
    time: impl FnOnce() -> Option<f64>,
    s: &S,
    next: impl FnOnce(I) -> S,
) -> Outcome<S> {
    let illegal = Outcome {
        reward: ILLEGAL,
        next: *s,
    };
    if out.reward == ILLEGAL {
        return illegal;
    }
    match time() {
        Some(t) => Outcome {
            reward: out.reward - t,
            next: next(out.next),
        },
        None => illegal,
    }
}

/// A rolled-out plan: states and actions.
type Plan<S> = Vec<StateAction<S>>;

/// Learns to coverage in `env`, post-optimises with discount `gamma` and rolls out the plan.
fn learn_plan<E: Environment>(
    env: &mut E,
    options: &LearnOptions,
    gamma: f64,
) -> Result<(Plan<E::State>, bool), TaskError> {
    options.validate()?;
    let mut agent = Agent::new(env);
    let learning = agent.learn(env, options)?;
    let rows = agent.states().len();
    if learning.status == task::LearnStatus::Covered && !(0..rows).any(|r| agent.is_target_row(r)) {
        return Err(TaskError::GoalNotReached {
            states: rows,
            status: learning.status,
        });
    }
    let post = post_optimise(&agent, gamma, options.post_optimisation, false);
    let plan = rollout_policy(env, &agent, |row| post.action(row)).map_err(|source| {
        TaskError::NoPlan {
            status: learning.status,
            source,
        }
    })?;
    Ok((plan, post.report.converged))
}

/// The fewest-moves plan of `spec` with the moves `model` cannot do illegal (the paper's
/// rewards, discounted), and whether its post-optimisation converged.
fn fewest_moves_plan(
    model: &mut MotionModel,
    spec: &HanoiSpec,
    learn: &LearnOptions,
) -> Result<(Plan<HanoiState>, bool), PlanError> {
    let n = spec.discs;
    let mut env = Oracle::new(
        Hanoi::new(spec)?,
        |s: &HanoiState, a: usize| match geometry(s, n, a) {
            Some((disc, from, to)) if model.check_move(disc, from, to).is_err() => Verdict::Illegal,
            _ => Verdict::Keep,
        },
    );
    match learn_plan(&mut env, learn, learn.gamma) {
        Ok(learned) => Ok(learned),
        Err(e) => {
            drop(env);
            Err(goal_blocked(model, e))
        }
    }
}

/// The cycle time `model` predicts for the moves of `plan` (as [`TimedCell`] times them, the
/// final retreat included) \[s\]; `None` if a move is impossible.
fn sequence_time(
    model: &mut MotionModel,
    spec: &HanoiSpec,
    plan: &[StateAction<HanoiState>],
) -> Option<f64> {
    let mut env = TimedCell::new(spec, model).ok()?;
    let mut s = env.start();
    let mut total = 0.0;
    for p in plan {
        if let Some(a) = p.action {
            total += env.move_time(&s, a)?;
            let out = env.step(&s, a);
            if out.reward == ILLEGAL {
                return None;
            }
            s = out.next;
        }
    }
    let n = spec.discs;
    let level = s.hanoi.tops_and_counts(n).1[usize::from(s.at.max(1) - 1)].checked_sub(1)?;
    Some(total + model.final_time(s.at, level)?)
}

/// [`PlanError::GoalBlocked`] naming the impossible moves when `e` says the goal was never
/// reached; otherwise `e` as it is.
fn goal_blocked(model: &MotionModel, e: TaskError) -> PlanError {
    if !matches!(e, TaskError::GoalNotReached { .. }) {
        return e.into();
    }
    PlanError::GoalBlocked {
        avoided: avoided_text(model),
        source: e,
    }
}

/// The task program of `spec` in `cell` under `feasibility` and `costs`, and what motion in the
/// loop did (`None` for rules-only, fewest moves: plain [`task::solve`]).
///
/// # Errors
/// [`PlanError::Task`] when no plan reaches the goal (e.g. every way is blocked), and the errors
/// of building the collision world.
pub fn task_program(
    cell: &Cell,
    robot: &Robot,
    above: &[ApproachSolution],
    spec: &HanoiSpec,
    learn: &LearnOptions,
    feasibility: Feasibility,
    (costs, raised): (TaskCosts, bool),
) -> Result<(TaskProgram, Option<LoopReport>), PlanError> {
    if feasibility == Feasibility::Rules && costs == TaskCosts::Moves {
        return Ok((task::solve(spec, learn)?.program, None));
    }
    let mut model = MotionModel::with_approach(cell, robot, above)?;
    if raised {
        model.corner = crate::pipeline::timing::TopCorner::raising(cell);
    }
    let n = spec.discs;
    let mut fewest = None;
    let (sequence, predicted, post_converged) = match costs {
        TaskCosts::Moves => {
            let (plan, converged) = fewest_moves_plan(&mut model, spec, learn)?;
            (plan, None, converged)
        }
        TaskCosts::Time => {
            let mut env = TimedCell::new(spec, &mut model)?;
            // Undiscounted: the value of the start is 1 − (sum of move times).
            let (plan, converged) = match learn_plan(&mut env, learn, 1.0) {
                Ok(learned) => learned,
                Err(e) => {
                    drop(env);
                    return Err(goal_blocked(&model, e));
                }
            };
            let mut total = 0.0;
            for p in &plan {
                if let Some(a) = p.action {
                    total += env.move_time(&p.state, a).unwrap_or(f64::NAN);
                }
            }
            let sequence: Vec<StateAction<HanoiState>> = plan
                .iter()
                .map(|p| StateAction {
                    state: p.state.hanoi,
                    action: p.action,
                })
                .collect();
            let last = plan.last().map(|p| p.state.at).unwrap_or(spec.goal_bar);
            let fin = model.final_time(last, n - 1).unwrap_or(f64::NAN);
            // The fewest-moves plan under the same feasibility, timed by the same model.
            let (moves_plan, _) = fewest_moves_plan(&mut model, spec, learn)?;
            let moves = moves_plan.iter().filter(|p| p.action.is_some()).count();
            fewest = Some(FewestMoves {
                moves,
                predicted_cycle_time: sequence_time(&mut model, spec, &moves_plan)
                    .unwrap_or(f64::NAN),
                same_plan: moves_plan == sequence,
            });
            (sequence, Some(total + fin), converged)
        }
    };
    let program = TaskProgram::from_sequence(n, &sequence);
    let report = LoopReport {
        feasibility: Feasibility::Motion,
        task_costs: costs,
        calls: model.calls,
        avoided: model.avoided(),
        moves: program.moves(),
        predicted_cycle_time: predicted,
        fewest_moves: fewest,
        post_converged,
    };
    Ok((program, Some(report)))
}

/// The program of a stacking cell with motion in the loop: only moves the robot can make in the
/// cell (its places' lines and the carried transfers, [`MotionModel`]), the fewest of them with
/// [`TaskCosts::Moves`], the least motion time with [`TaskCosts::Time`] (the module
/// documentation of `stacking.rs`); learnt with the cell's seed.
///
/// # Errors
/// As [`task_program`]; [`crate::cell::CellError::Task`] when the task layer refuses the task.
pub fn stacking_task_program(
    cell: &Cell,
    robot: &Robot,
    above: &[ApproachSolution],
    (costs, raised): (TaskCosts, bool),
) -> Result<(task::stacking::StackProgram, LoopReport), PlanError> {
    let mut model = MotionModel::with_approach(cell, robot, above)?;
    if raised {
        model.corner = crate::pipeline::timing::TopCorner::raising(cell);
    }
    let learn = LearnOptions {
        seed: cell.motion.seed,
        ..LearnOptions::default()
    };
    stacking::stacking_program(cell, &mut model, &learn, costs)
}

/// The cycle time the model predicts for a plan, and what it took to predict it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictedCycle {
    /// The cost mode whose plan was timed: [`TaskCosts::Moves`] the plan `tamp plan` makes by
    /// default (rules only, fewest moves), [`TaskCosts::Time`] the plan of `tamp plan
    /// --task-costs time` (motion feasibility, time costs).
    pub task_costs: TaskCosts,
    /// Moves of the plan.
    pub moves: usize,
    /// The cycle time the model predicts for it, i.e. `tamp plan`'s `cycle_time` with the
    /// default optimised timing \[s\].
    pub cycle_time: f64,
    /// With time costs: the fewest-moves plan under motion feasibility, timed by the same model.
    pub fewest_moves: Option<FewestMoves>,
    /// Motion-layer calls and cache hits.
    pub calls: MotionCalls,
}

/// Why [`predicted_cycle_time`] gives no cycle time.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PredictError {
    /// The model could not be built or the task not learned (as `tamp plan` would fail).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A move of the plan is impossible in the model (a layout `tamp reach` calls workable
    /// should not get this).
    #[error("the model cannot time the plan: {avoided}")]
    ImpossibleMove {
        /// The moves the model found impossible, with their reasons, `; `-separated.
        avoided: String,
    },
}

/// The moves `model` found impossible, `; `-separated (`none recorded` when none).
fn avoided_text(model: &MotionModel) -> String {
    let avoided = model.avoided();
    if avoided.is_empty() {
        "none recorded".to_owned()
    } else {
        describe(&avoided)
    }
}

/// Each impossible move with its reason, `; `-separated.
fn describe(avoided: &[AvoidedMove]) -> String {
    avoided
        .iter()
        .map(|m| format!("{}: {}", m.example(), m.message))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The cycle time the model predicts for the plan `tamp plan` makes of `cell` with task costs
/// `costs` (and its default optimised timing): [`TaskCosts::Moves`] times the rules-only
/// fewest-moves plan ([`task::solve`], `tamp plan`'s default), [`TaskCosts::Time`] learns the
/// time-cost plan with motion feasibility exactly as [`task_program`] does.
///
/// `fewest` may give the rules-only solution of `spec` and `learn` when the caller has it
/// already (it depends on them only, not on the layout): with [`TaskCosts::Moves`] it is timed
/// instead of learning again.
///
/// # Errors
/// [`PredictError::Plan`] when the collision world cannot be built or the task cannot be
/// learned (every way blocked), [`PredictError::ImpossibleMove`] when the model finds a move of
/// the fewest-moves plan impossible (naming the moves it found impossible).
pub fn predicted_cycle_time(
    cell: &Cell,
    robot: &Robot,
    spec: &HanoiSpec,
    learn: &LearnOptions,
    costs: TaskCosts,
    fewest: Option<&[StateAction<HanoiState>]>,
) -> Result<PredictedCycle, PredictError> {
    match costs {
        TaskCosts::Moves => {
            let solved;
            let sequence = match fewest {
                Some(s) => s,
                None => {
                    solved = task::solve(spec, learn).map_err(PlanError::from)?.optimised;
                    &solved
                }
            };
            // `tamp plan`'s default optimised timing of the fewest-moves plan
            let mut model = MotionModel::new(cell, robot)?;
            model.corner = crate::pipeline::timing::TopCorner::raising(cell);
            let cycle_time = sequence_time(&mut model, spec, sequence).ok_or_else(|| {
                PredictError::ImpossibleMove {
                    avoided: avoided_text(&model),
                }
            })?;
            Ok(PredictedCycle {
                task_costs: costs,
                moves: sequence.iter().filter(|p| p.action.is_some()).count(),
                cycle_time,
                fewest_moves: None,
                calls: model.calls,
            })
        }
        TaskCosts::Time => {
            let (program, report) = task_program(
                cell,
                robot,
                &approach_joints(cell, robot),
                spec,
                learn,
                Feasibility::Motion,
                (costs, true),
            )?;
            // Time costs always run the model, so the report and its prediction are there.
            let cycle_time = report.as_ref().and_then(|r| r.predicted_cycle_time);
            match (report, cycle_time) {
                (Some(report), Some(cycle_time)) if cycle_time.is_finite() => Ok(PredictedCycle {
                    task_costs: costs,
                    moves: program.moves(),
                    cycle_time,
                    fewest_moves: report.fewest_moves,
                    calls: report.calls,
                }),
                (report, _) => Err(PredictError::ImpossibleMove {
                    avoided: report.map(|r| describe(&r.avoided)).unwrap_or_default(),
                }),
            }
        }
    }
}

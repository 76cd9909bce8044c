//! The task layer of tamp: the Towers of Hanoi as a reinforcement-learning environment, the
//! value-based Q-learning agent of the paper, its post-optimisation, the policy roll-out and the
//! task program (move → pick → move → place) that the motion layer turns into poses.
//!
//! ```
//! use task::{solve, HanoiSpec, LearnOptions};
//! let spec = HanoiSpec { discs: 3, start_bar: 1, goal_bar: 3 };
//! let solution = solve(&spec, &LearnOptions::default()).unwrap();
//! assert_eq!(solution.optimised_moves().len(), 7); // 2^3 − 1
//! assert_eq!(solution.program.steps.len(), 4 * 7);
//! ```
//!
//! The pieces, in the paper's terms:
//! - [`Environment`] (Equations 1–2: R(s, a) and T(s, a)), with [`Hanoi`] and the [`Oracle`]
//!   wrapper through which a motion planner can forbid pairs or give them a cost;
//! - [`Agent`]: the Q-matrix growing from 0 × 6, the state store DS, RR and RS; Equation 4 with
//!   γ and α; ε-greedy or least-tried exploration; stop criteria [`StopCriterion`];
//! - [`post_optimise`]: Listing 1 ([`postopt::listing1`]) and a fast equivalent ([`postopt::fast`]);
//! - [`rollout()`]: Equation 5 with a cycle guard;
//! - [`TaskProgram`]: the paper's Section 4.
//!
//! Beyond Hanoi, [`stacking`] declares any stacking pick-and-place task (places, parts, the
//! initial arrangement, the goal and rules), checks it, and learns it with the same agent,
//! post-optimisation and roll-out through [`learn_and_roll_out`], writing a
//! [`stacking::StackProgram`] over places and parts; its module docs say how the cell plugs in.
//!
//! Episodes and steps needed by each stop criterion: see `task/LEARNING.md`.
#![warn(missing_docs)]

pub mod agent;
pub mod env;
mod error;
pub mod hanoi;
pub mod learned;
pub mod postopt;
pub mod program;
pub mod rollout;
pub mod stacking;
mod wide;

use serde::{Deserialize, Serialize};

pub use agent::{
    Agent, EpsilonSchedule, Exploration, LearnOptions, LearnReport, LearnStatus, PostOptimisation,
    Progress, QMatrix, StopCriterion,
};
pub use env::{Environment, Oracle, Outcome, Verdict, ILLEGAL};
pub use error::{RolloutError, TaskError};
pub use hanoi::{
    action_index, Hanoi, HanoiSpec, HanoiState, BYTES_PER_STATE, HANOI_ACTIONS, MAX_DISCS,
};
pub use learned::{learn_and_roll_out, Learned};
pub use postopt::{post_optimise, PostOptimised, PostReport};
pub use program::{MovePurpose, TaskProgram, TaskStep};
pub use rollout::{rollout, rollout_policy, StateAction};

/// A move of the top disc: (from bar, to bar), bars 1..=3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiscMove {
    /// The bar the disc leaves.
    pub from: u8,
    /// The bar the disc goes to.
    pub to: u8,
}

/// Everything [`solve`] found: the agent (Q-matrix, DS, RR, RS), both roll-outs, the program.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The problem.
    pub spec: HanoiSpec,
    /// What learning did.
    pub learning: LearnReport,
    /// What post-optimisation did.
    pub post: PostReport,
    /// The trained agent; its Q-matrix is the learned one.
    pub agent: Agent<HanoiState>,
    /// The post-optimised Q-matrix (rows as in `agent.states()`).
    pub optimised_q: QMatrix,
    /// The roll-out of the learned Q-matrix, or why it fails (e.g. cycles).
    pub learned: Result<Vec<StateAction<HanoiState>>, RolloutError>,
    /// The roll-out of the post-optimised Q-matrix.
    pub optimised: Vec<StateAction<HanoiState>>,
    /// The task program of the optimised roll-out.
    pub program: TaskProgram,
}

impl Solution {
    /// The moves of the optimised roll-out.
    pub fn optimised_moves(&self) -> Vec<DiscMove> {
        moves_of(&self.optimised)
    }

    /// The moves of the learned roll-out, if it reaches the goal.
    pub fn learned_moves(&self) -> Option<Vec<DiscMove>> {
        self.learned.as_ref().ok().map(|s| moves_of(s))
    }
}

/// The disc moves of a Hanoi state–action sequence.
pub fn moves_of(sequence: &[StateAction<HanoiState>]) -> Vec<DiscMove> {
    sequence
        .iter()
        .filter_map(|p| p.action)
        .map(|a| {
            let (from, to) = HANOI_ACTIONS[a];
            DiscMove { from, to }
        })
        .collect()
}

/// Learns `spec` with `options`, post-optimises, rolls out both policies and builds the task
/// program: the whole task layer in one call.
///
/// # Errors
/// [`TaskError`] for a bad spec or bad options, and [`TaskError::NoPlan`] when the post-optimised
/// policy does not reach the goal (possible only when learning stopped before coverage).
pub fn solve(spec: &HanoiSpec, options: &LearnOptions) -> Result<Solution, TaskError> {
    solve_with_progress(spec, options, &mut |_| {})
}

/// [`solve`] with a progress callback for learning (called every 2^16 steps).
pub fn solve_with_progress(
    spec: &HanoiSpec,
    options: &LearnOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Solution, TaskError> {
    let mut env = Hanoi::new(spec)?;
    let Learned {
        learning,
        post,
        agent,
        optimised_q,
        learned,
        optimised,
    } = learn_and_roll_out(&mut env, options, progress)?;
    let program = TaskProgram::from_sequence(spec.discs, &optimised);
    Ok(Solution {
        spec: *spec,
        learning,
        post,
        agent,
        optimised_q,
        learned,
        optimised,
        program,
    })
}

//! The whole task layer over any [`Environment`]: learn, post-optimise, roll out both policies.
//! [`crate::solve`] (Hanoi) and [`crate::stacking::solve`] (any stacking task) are built on it.

use crate::agent::{Agent, LearnOptions, LearnReport, Progress, QMatrix};
use crate::env::Environment;
use crate::postopt::{post_optimise, PostOptimised, PostReport};
use crate::rollout::{rollout, rollout_policy, StateAction};
use crate::{RolloutError, TaskError};

/// What [`learn_and_roll_out`] found: the agent (Q-matrix, DS, RR, RS) and both roll-outs.
#[derive(Debug, Clone)]
pub struct Learned<S> {
    /// What learning did.
    pub learning: LearnReport,
    /// What post-optimisation did.
    pub post: PostReport,
    /// The trained agent; its Q-matrix is the learned one.
    pub agent: Agent<S>,
    /// The post-optimised Q-matrix (rows as in `agent.states()`).
    pub optimised_q: QMatrix,
    /// The roll-out of the learned Q-matrix, or why it fails (e.g. cycles).
    pub learned: Result<Vec<StateAction<S>>, RolloutError>,
    /// The roll-out of the post-optimised Q-matrix.
    pub optimised: Vec<StateAction<S>>,
}

/// Learns `env` with `options` (calling `progress` every 2^16 steps), post-optimises and rolls
/// out the learned and the post-optimised policies. The environment must have been checked
/// already (its constructor does that); `options` are checked here.
///
/// # Errors
/// [`TaskError`] for bad options, and [`TaskError::NoPlan`] when the post-optimised policy does
/// not reach the goal.
pub fn learn_and_roll_out<E: Environment>(
    env: &mut E,
    options: &LearnOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<Learned<E::State>, TaskError> {
    options.validate()?;
    let mut agent = Agent::new(env);
    let learning = agent.learn_with_progress(env, options, progress)?;
    let PostOptimised {
        q: optimised_q,
        policy,
        report: post,
    } = post_optimise(
        &agent,
        options.gamma,
        options.post_optimisation,
        options.scale,
    );
    let learned = rollout(env, &agent, agent.q());
    let optimised =
        rollout_policy(env, &agent, |row| usize::from(policy[row])).map_err(|source| {
            TaskError::NoPlan {
                status: learning.status,
                source,
            }
        })?;
    Ok(Learned {
        learning,
        post,
        agent,
        optimised_q,
        learned,
        optimised,
    })
}

//! The environment of the paper's Equations 1 and 2: a start state, the action set A, the reward
//! model R(s, a) and the transition model T(s, a), deterministic.
//!
//! [`Environment`] is the abstraction the agent learns from. [`Oracle`] wraps any environment and
//! lets an outside judge (the motion layer, issue 8) override legality or add a cost per
//! (state, action) pair.

use std::fmt::Debug;
use std::hash::Hash;

/// The reward of an illegal action: the state stays as it is.
pub const ILLEGAL: f64 = f64::NEG_INFINITY;

/// What the environment returns for one action: r = R(s, a) and s' = T(s, a).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome<S> {
    /// The reward: finite, or [`ILLEGAL`] (−∞) for a forbidden action. Never NaN or +∞.
    pub reward: f64,
    /// The following state; equal to the current state for an illegal action.
    pub next: S,
}

/// A deterministic, finite environment in the paper's terms.
///
/// Actions are numbered `0..action_count()`. A target state ends an episode; the agent takes no
/// action there, so its Q-matrix row stays zero.
pub trait Environment {
    /// A state. Small and copyable (for Hanoi, a base-3 code).
    type State: Copy + Eq + Hash + Debug;

    /// |A|, the number of actions (the column count of the Q-matrix).
    fn action_count(&self) -> usize;

    /// The start state communicated to the agent at the start of every episode.
    fn start(&self) -> Self::State;

    /// Whether `state` is a target state (ends the episode).
    fn is_target(&self, state: &Self::State) -> bool;

    /// R(s, a) and T(s, a) at once. Takes `&mut self` so that an oracle may cache.
    fn step(&mut self, state: &Self::State, action: usize) -> Outcome<Self::State>;

    /// A dense key in `0..key_bound()` for each state, if the environment has one: the agent then
    /// keeps its state store in flat arrays instead of a hash map.
    fn state_key(&self, _state: &Self::State) -> Option<usize> {
        None
    }

    /// The exclusive upper bound of [`Environment::state_key`], if keys exist.
    fn key_bound(&self) -> Option<usize> {
        None
    }

    /// The number of reachable states if known (used for progress reporting only).
    fn state_count_hint(&self) -> Option<usize> {
        None
    }
}

/// An oracle's judgement of one (state, action) pair that the wrapped environment allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Keep the environment's reward and transition.
    Keep,
    /// Forbid the action (e.g. the robot cannot reach or would collide): reward −∞, state stays.
    Illegal,
    /// Allow it at a cost: the reward becomes R(s, a) − `cost` (e.g. a weight times the motion
    /// time \[s\]). Must be finite.
    Cost(f64),
}

/// An environment whose legal actions are judged by an oracle (motion in the loop).
///
/// The oracle is asked only about actions that the wrapped environment allows; illegal ones stay
/// illegal. The post-optimisation ([`crate::post_optimise`]) is correct for any finite rewards,
/// so costs are handled; note that with costs an untried pair keeps Q = 0, so learn to coverage.
///
/// ```
/// use task::{Environment, Hanoi, HanoiSpec, Oracle, Verdict};
/// let hanoi = Hanoi::new(&HanoiSpec::default()).unwrap();
/// // Forbid every move onto bar 2.
/// let mut env = Oracle::new(hanoi, |_s: &task::HanoiState, a: usize| {
///     if task::HANOI_ACTIONS[a].1 == 2 { Verdict::Illegal } else { Verdict::Keep }
/// });
/// let start = env.start();
/// assert_eq!(env.step(&start, 0).reward, f64::NEG_INFINITY); // a12
/// assert_eq!(env.step(&start, 1).reward, 0.0); // a13
/// ```
#[derive(Debug, Clone)]
pub struct Oracle<E, F> {
    /// The wrapped environment.
    pub inner: E,
    /// The judge of each legal (state, action) pair.
    pub oracle: F,
}

impl<E, F> Oracle<E, F> {
    /// Wraps `inner` with `oracle`.
    pub fn new(inner: E, oracle: F) -> Self {
        Self { inner, oracle }
    }
}

impl<E, F> Environment for Oracle<E, F>
where
    E: Environment,
    F: FnMut(&E::State, usize) -> Verdict,
{
    type State = E::State;

    fn action_count(&self) -> usize {
        self.inner.action_count()
    }

    fn start(&self) -> Self::State {
        self.inner.start()
    }

    fn is_target(&self, state: &Self::State) -> bool {
        self.inner.is_target(state)
    }

    fn step(&mut self, state: &Self::State, action: usize) -> Outcome<Self::State> {
        let out = self.inner.step(state, action);
        if out.reward == ILLEGAL {
            return out;
        }
        match (self.oracle)(state, action) {
            Verdict::Keep => out,
            Verdict::Illegal => Outcome {
                reward: ILLEGAL,
                next: *state,
            },
            Verdict::Cost(cost) => Outcome {
                reward: out.reward - cost,
                next: out.next,
            },
        }
    }

    fn state_key(&self, state: &Self::State) -> Option<usize> {
        self.inner.state_key(state)
    }

    fn key_bound(&self) -> Option<usize> {
        self.inner.key_bound()
    }

    fn state_count_hint(&self) -> Option<usize> {
        self.inner.state_count_hint()
    }
}

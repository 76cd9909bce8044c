//! Exhaustive breadth-first search over an environment's state graph: the shortest plan in
//! moves, or the proof that the goal is unreachable. [`crate::stacking::Stacking::new`] uses it
//! to explain an unreachable goal; the tests use it as the reference for optimal plans.

use std::collections::HashSet;

use crate::env::{Environment, ILLEGAL};

/// What [`breadth_first`] found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Search {
    /// A shortest sequence of actions from the start to a target state.
    Found {
        /// The actions, in order.
        actions: Vec<usize>,
        /// States reached before the target was dequeued.
        explored: usize,
    },
    /// Every state reachable from the start was visited; none is a target.
    Unreachable {
        /// States reachable from the start.
        explored: usize,
    },
    /// More than the limit of states were reached first.
    Limit {
        /// The limit.
        states: usize,
    },
}

/// Breadth-first search from `env.start()` over the allowed actions (reward ≠ −∞), visiting at
/// most `limit` states. Memory: a map entry per visited state.
pub fn breadth_first<E: Environment>(env: &mut E, limit: usize) -> Search {
    let start = env.start();
    let mut seen = Seen::new(env);
    seen.insert(env, &start);
    // Each state, its parent's index and the action that reached it.
    let mut nodes: Vec<(E::State, usize, usize)> = vec![(start, usize::MAX, usize::MAX)];
    let mut head = 0;
    while head < nodes.len() {
        let at = head;
        head += 1;
        let state = nodes[at].0;
        if env.is_target(&state) {
            let mut actions = Vec::new();
            let mut node = at;
            while nodes[node].1 != usize::MAX {
                actions.push(nodes[node].2);
                node = nodes[node].1;
            }
            actions.reverse();
            return Search::Found {
                actions,
                explored: nodes.len(),
            };
        }
        for action in 0..env.action_count() {
            let out = env.step(&state, action);
            if out.reward == ILLEGAL || !seen.insert(env, &out.next) {
                continue;
            }
            if nodes.len() >= limit {
                return Search::Limit { states: limit };
            }
            nodes.push((out.next, at, action));
        }
    }
    Search::Unreachable {
        explored: nodes.len(),
    }
}

/// The visited set: a bit per dense key, or a hash set.
enum Seen<S> {
    Dense(Vec<u64>),
    Hashed(HashSet<S>),
}

impl<S: Copy + Eq + std::hash::Hash> Seen<S> {
    fn new<E: Environment<State = S>>(env: &E) -> Self {
        match env.key_bound() {
            Some(bound) => Seen::Dense(vec![0; bound.div_ceil(64)]),
            None => Seen::Hashed(HashSet::new()),
        }
    }

    /// Marks `state`; whether it was new.
    fn insert<E: Environment<State = S>>(&mut self, env: &E, state: &S) -> bool {
        match self {
            Seen::Dense(bits) => {
                let key = env
                    .state_key(state)
                    .expect("a dense environment gives keys");
                let (word, bit) = (key / 64, 1u64 << (key % 64));
                let new = bits[word] & bit == 0;
                bits[word] |= bit;
                new
            }
            Seen::Hashed(set) => set.insert(*state),
        }
    }
}

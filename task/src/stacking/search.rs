//! Exhaustive breadth-first search over an environment's state graph: the shortest plan in
//! moves, or the proof that the goal is unreachable. [`crate::stacking::Stacking::new`] uses it
//! to explain an unreachable goal; the tests use it as the reference for optimal plans.

use std::collections::{HashMap, VecDeque};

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
    // Each state's parent index and the action that reached it.
    let mut index: HashMap<E::State, usize> = HashMap::from([(start, 0)]);
    let mut nodes: Vec<(E::State, usize, usize)> = vec![(start, usize::MAX, usize::MAX)];
    let mut queue = VecDeque::from([0usize]);
    while let Some(at) = queue.pop_front() {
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
            if out.reward == ILLEGAL || index.contains_key(&out.next) {
                continue;
            }
            if nodes.len() >= limit {
                return Search::Limit { states: limit };
            }
            index.insert(out.next, nodes.len());
            queue.push_back(nodes.len());
            nodes.push((out.next, at, action));
        }
    }
    Search::Unreachable {
        explored: nodes.len(),
    }
}

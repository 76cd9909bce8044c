//! Policy roll-out (Equation 5): from the start state, take π(s) = argmax Q(s, ·) in the
//! environment until a target state, giving [(s_t, a), …, (s_target, cancel)].

use crate::agent::{Agent, QMatrix};
use crate::env::Environment;
use crate::RolloutError;

/// One element of a state–action sequence: a state and the action taken there, `None` (cancel)
/// at the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateAction<S> {
    /// The state s_t.
    pub state: S,
    /// The action π(s_t), or `None` at the target state.
    pub action: Option<usize>,
}

/// Rolls out the greedy policy of `q` (rows as in `agent`) in `env`.
///
/// Ties in a row go to the first action in the action order. The roll-out stops with
/// [`RolloutError::Cycle`] as soon as a state comes back (an illegal action leaves the state as
/// it is, so it is caught too), and with [`RolloutError::UnknownState`] when it reaches a state
/// the agent never saw; it makes at most |S| moves.
pub fn rollout<E: Environment>(
    env: &mut E,
    agent: &Agent<E::State>,
    q: &QMatrix,
) -> Result<Vec<StateAction<E::State>>, RolloutError> {
    let start = env.start();
    let mut row = agent
        .row_of(env, &start)
        .ok_or(RolloutError::UnknownStart)?;
    let mut state = start;
    // first_visit[row] = move count at which the row was first reached, + 1 (0 = never).
    let mut first_visit = vec![0usize; agent.states().len()];
    first_visit[row] = 1;
    let mut sequence = Vec::new();
    while !env.is_target(&state) {
        let action = q.argmax(row);
        sequence.push(StateAction {
            state,
            action: Some(action),
        });
        let step = sequence.len();
        let out = env.step(&state, action);
        let next = agent
            .row_of(env, &out.next)
            .ok_or(RolloutError::UnknownState { step })?;
        if first_visit[next] != 0 {
            return Err(RolloutError::Cycle {
                step,
                row: next,
                first_visit: first_visit[next] - 1,
            });
        }
        first_visit[next] = step + 1;
        state = out.next;
        row = next;
    }
    sequence.push(StateAction {
        state,
        action: None,
    });
    Ok(sequence)
}

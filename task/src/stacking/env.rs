//! The generic stacking environment: states are arrangements, actions move the top part of
//! one place onto another.

use super::description::StackingTask;
use super::error::StackingError;
use super::search::{breadth_first, Search};
use super::validate::{compile, Compiled, NONE};
use crate::env::{Environment, Outcome, ILLEGAL};

/// An arrangement: for every part (index i, byte i of the code) its place (high nibble) and its
/// level in that place's stack (low nibble, 0 = on the place). Places and levels are 0-based.
/// Every arrangement has exactly one code, so equal codes are equal arrangements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Arrangement(pub u128);

impl Arrangement {
    /// The arrangement of `stacks` (each place's stack, bottom first, by part index).
    pub fn from_stacks(stacks: &[Vec<usize>]) -> Self {
        let mut code = 0u128;
        for (place, stack) in stacks.iter().enumerate() {
            for (level, &part) in stack.iter().enumerate() {
                code |= u128::from(((place as u8) << 4) | level as u8) << (8 * part);
            }
        }
        Self(code)
    }

    /// The place (0-based) of part `part`.
    pub fn place_of(&self, part: usize) -> usize {
        ((self.0 >> (8 * part + 4)) & 0xf) as usize
    }

    /// The level (0 = on the place) of part `part`.
    pub fn level_of(&self, part: usize) -> usize {
        ((self.0 >> (8 * part)) & 0xf) as usize
    }

    /// Each of `places` places' stacks, bottom first, for `parts` parts.
    pub fn stacks(&self, places: usize, parts: usize) -> Vec<Vec<usize>> {
        let mut stacks = vec![Vec::new(); places];
        let mut by_level: Vec<(usize, usize, usize)> = (0..parts)
            .map(|i| (self.place_of(i), self.level_of(i), i))
            .collect();
        by_level.sort_unstable();
        for (place, _, part) in by_level {
            stacks[place].push(part);
        }
        stacks
    }
}

/// The memory the learning pipeline needs per state for `actions` actions \[bytes\]: Q, RR, the
/// post-optimised Q (f64 each), RS, the try counts and the reversed graph (u32 each) per pair,
/// and the state store, its index and the search arrays per state. For the 6 actions of Hanoi
/// this is the measured 240 bytes of [`crate::BYTES_PER_STATE`].
pub fn bytes_per_state(actions: usize) -> u64 {
    36 * actions as u64 + 24
}

/// The memory budget of learning: by default 1 GiB, as for Hanoi.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// The most memory learning may need \[bytes\].
    pub memory_bytes: u64,
    /// Up to this many estimated arrangements, [`Stacking::new`] searches the arrangement graph
    /// breadth-first to prove the goal reachable (or explain that it is not). Beyond, learning
    /// to coverage is that search: [`crate::stacking::solve`] refuses the goal as unreachable
    /// when coverage ends without having seen it.
    pub search_states: u128,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            memory_bytes: 1 << 30,
            search_states: 1 << 14,
        }
    }
}

/// The largest dense key range (a u32 per key: 64 MiB).
const DENSE_KEYS: usize = 1 << 24;

/// A checked stacking task as a reinforcement-learning environment.
///
/// Action `a` moves the top part of place `from` onto place `to` (0-based), numbered by
/// `from`, then `to`, skipping `to == from`: for three places a12, a13, a21, a23, a31, a32, the
/// order of [`crate::HANOI_ACTIONS`]. The reward is that of the paper's Equation 1: +1 for the
/// move that reaches the goal, 0 for any other allowed move, −∞ (the state kept) for a move the
/// rules forbid.
#[derive(Debug, Clone)]
pub struct Stacking {
    task: StackingTask,
    c: Compiled,
    actions: Vec<(u8, u8)>,
    start: Arrangement,
    goal_mask: u128,
    goal_bits: u128,
    dense: Option<usize>,
    estimate: u128,
}

impl Stacking {
    /// Checks `task` within the default [`Limits`].
    ///
    /// # Errors
    /// A [`StackingError`] naming the part, place and rule of the first problem found.
    pub fn new(task: &StackingTask) -> Result<Self, StackingError> {
        Self::with_limits(task, &Limits::default())
    }

    /// Checks `task`: the description, then the estimated state count against the memory budget,
    /// then (for up to `limits.search_states` estimated states) that the goal is reachable.
    ///
    /// # Errors
    /// As [`Stacking::new`]; [`StackingError::TooManyStates`] over the budget,
    /// [`StackingError::Unreachable`] when the search finds no way to the goal.
    pub fn with_limits(task: &StackingTask, limits: &Limits) -> Result<Self, StackingError> {
        let c = compile(task)?;
        let places = task.places.len();
        let parts = task.parts.len();
        let actions: Vec<(u8, u8)> = (0..places)
            .flat_map(|f| {
                (0..places)
                    .filter(move |&t| t != f)
                    .map(move |t| (f as u8, t as u8))
            })
            .collect();
        let estimate = estimate_states(&c);
        let per_state = bytes_per_state(actions.len());
        let dense = (places as u128)
            .checked_pow(parts as u32)
            .filter(|&b| c.forced_order && b <= DENSE_KEYS as u128)
            .map(|b| b as usize);
        let needed =
            estimate.saturating_mul(u128::from(per_state)) + dense.map_or(0, |b| 4 * b as u128);
        if needed > u128::from(limits.memory_bytes) {
            return Err(StackingError::TooManyStates {
                estimate,
                bytes_per_state: per_state,
                needed_mib: needed.div_ceil(1 << 20),
                budget_mib: limits.memory_bytes >> 20,
            });
        }
        let (mut goal_mask, mut goal_bits) = (0u128, 0u128);
        for part in 0..parts {
            let (place, level) = (c.goal_place[part], c.goal_level[part]);
            if place == NONE {
                continue;
            }
            let shift = 8 * part;
            if level == NONE {
                goal_mask |= 0xf0 << shift;
                goal_bits |= u128::from(place << 4) << shift;
            } else {
                goal_mask |= 0xff << shift;
                goal_bits |= u128::from((place << 4) | level) << shift;
            }
        }
        let env = Self {
            start: Arrangement::from_stacks(&c.initial),
            task: task.clone(),
            c,
            actions,
            goal_mask,
            goal_bits,
            dense,
            estimate,
        };
        if estimate <= limits.search_states {
            let mut probe = env.clone();
            if let Search::Unreachable { explored } = breadth_first(&mut probe, usize::MAX) {
                return Err(probe.unreachable(explored));
            }
        }
        Ok(env)
    }

    /// Why the goal is unreachable, once a search visited all `explored` arrangements
    /// reachable from the start without meeting it: the goal parts that are at their goal
    /// place in none of them ([`StackingError::NeverAtGoal`]), or, when each gets there in some
    /// arrangement but never all together, [`StackingError::Unreachable`].
    pub fn unreachable(&mut self, explored: usize) -> StackingError {
        let n = self.parts();
        let goal: u32 = (0..n)
            .filter(|&i| self.c.goal_place[i] != NONE)
            .fold(0, |m, i| m | 1 << i);
        let mut seen_at_goal = 0u32;
        let mut seen = std::collections::HashSet::new();
        let mut queue = std::collections::VecDeque::from([self.start]);
        seen.insert(self.start);
        while let Some(state) = queue.pop_front() {
            for i in 0..n {
                if goal & (1 << i) != 0 && self.at_goal(&state, i) {
                    seen_at_goal |= 1 << i;
                }
            }
            if seen_at_goal == goal {
                return StackingError::Unreachable { explored };
            }
            for action in 0..self.action_count() {
                let out = self.step(&state, action);
                if out.reward != ILLEGAL && seen.insert(out.next) {
                    queue.push_back(out.next);
                }
            }
        }
        let never = (0..n)
            .filter(|&i| goal & !seen_at_goal & (1 << i) != 0)
            .map(|i| {
                (
                    self.task.parts[i].name.clone(),
                    self.task.places[usize::from(self.c.goal_place[i])]
                        .name
                        .clone(),
                )
            })
            .collect();
        StackingError::NeverAtGoal { explored, never }
    }

    /// The description.
    pub fn task(&self) -> &StackingTask {
        &self.task
    }

    /// The number of places P.
    pub fn places(&self) -> usize {
        self.task.places.len()
    }

    /// The number of parts.
    pub fn parts(&self) -> usize {
        self.task.parts.len()
    }

    /// The (from, to) places (0-based) of every action, in action order.
    pub fn moves(&self) -> &[(u8, u8)] {
        &self.actions
    }

    /// The action moving the top part of `from` onto `to` (0-based places).
    pub fn action_index(&self, from: usize, to: usize) -> Option<usize> {
        self.actions
            .iter()
            .position(|&m| m == (from as u8, to as u8))
    }

    /// An upper bound of the number of arrangements (the one checked against the memory budget):
    /// supplies hold a bottom part of their initial stack, every other place up to its capacity,
    /// in any order (in the size order for `smaller_on_larger`).
    pub fn state_estimate(&self) -> u128 {
        self.estimate
    }

    /// Whether states have a dense key (`smaller_on_larger`, P^parts ≤ 2^24).
    pub fn is_dense(&self) -> bool {
        self.dense.is_some()
    }

    /// The part moved by `action` in `state` and its pick and place levels, if the rules allow
    /// the move: (part, pick level, place level).
    pub fn allowed(&self, state: &Arrangement, action: usize) -> Option<(usize, usize, usize)> {
        let (from, to) = self.actions[action];
        let c = &self.c;
        let (from, to) = (usize::from(from), usize::from(to));
        if c.supply[to] {
            return None;
        }
        // One pass over the part bytes: the top part of `from` and the height of `to`.
        let (from_hi, to_hi) = ((from as u8) << 4, (to as u8) << 4);
        let (mut top, mut top_level, mut height, mut lower) = (usize::MAX, 0u8, 0u8, usize::MAX);
        let mut code = state.0;
        for part in 0..self.parts() {
            let byte = code as u8;
            code >>= 8;
            let level = byte & 0xf;
            if byte & 0xf0 == from_hi {
                if top == usize::MAX || level > top_level {
                    top = part;
                    top_level = level;
                }
            } else if byte & 0xf0 == to_hi && level + 1 > height {
                height = level + 1;
                lower = part;
            }
        }
        if top == usize::MAX {
            return None;
        }
        let (part, pick_level) = (top, usize::from(top_level));
        let place_level = usize::from(height);
        if place_level >= usize::from(c.cap[to])
            || c.size[part] > c.max_size[to]
            || c.never[part] & (1 << to) != 0
        {
            return None;
        }
        if lower != usize::MAX && c.rest_on[part] & (1 << lower) == 0 {
            return None;
        }
        if c.preds[part] != 0
            && usize::from(c.goal_place[part]) == to
            && !self.all_at_goal(state, c.preds[part])
        {
            return None;
        }
        if c.succs[part] != 0
            && usize::from(c.goal_place[part]) == from
            && self.any_at_goal(state, c.succs[part])
        {
            return None;
        }
        Some((part, pick_level, place_level))
    }

    fn at_goal(&self, state: &Arrangement, part: usize) -> bool {
        state.place_of(part) == usize::from(self.c.goal_place[part])
    }

    fn all_at_goal(&self, state: &Arrangement, mask: u32) -> bool {
        (0..self.parts()).all(|p| mask & (1 << p) == 0 || self.at_goal(state, p))
    }

    fn any_at_goal(&self, state: &Arrangement, mask: u32) -> bool {
        (0..self.parts()).any(|p| mask & (1 << p) != 0 && self.at_goal(state, p))
    }
}

impl Environment for Stacking {
    type State = Arrangement;

    fn action_count(&self) -> usize {
        self.actions.len()
    }

    fn start(&self) -> Arrangement {
        self.start
    }

    fn is_target(&self, state: &Arrangement) -> bool {
        if state.0 & self.goal_mask != self.goal_bits {
            return false;
        }
        // An exact stack has nothing above its listed parts.
        (0..self.places()).all(|p| {
            let len = self.c.exact_len[p];
            len == NONE
                || !(0..self.parts()).any(|i| (state.0 >> (8 * i)) as u8 == ((p as u8) << 4 | len))
        })
    }

    fn step(&mut self, state: &Arrangement, action: usize) -> Outcome<Arrangement> {
        let Some((part, _, level)) = self.allowed(state, action) else {
            return Outcome {
                reward: ILLEGAL,
                next: *state,
            };
        };
        let to = u128::from(self.actions[action].1);
        let shift = 8 * part;
        let next = Arrangement((state.0 & !(0xff << shift)) | ((to << 4 | level as u128) << shift));
        let reward = if self.is_target(&next) { 1.0 } else { 0.0 };
        Outcome { reward, next }
    }

    fn state_key(&self, state: &Arrangement) -> Option<usize> {
        self.dense?;
        let p = self.places();
        Some(
            (0..self.parts())
                .rev()
                .fold(0, |key, i| key * p + state.place_of(i)),
        )
    }

    fn key_bound(&self) -> Option<usize> {
        self.dense
    }
}

/// C(n, k) in u128 (n ≤ 32).
fn choose(n: usize, k: usize) -> u128 {
    (0..k).fold(1u128, |acc, i| acc * (n - i) as u128 / (i as u128 + 1))
}

/// The upper bound of [`Stacking::state_estimate`].
fn estimate_states(c: &Compiled) -> u128 {
    let n = c.size.len();
    let places = c.cap.len();
    // supplies[m]: ways the supplies hold n − m parts in total (each a bottom part of its
    // initial stack, so one way per count).
    let mut supplies = vec![0u128; n + 1];
    supplies[0] = 1;
    for p in (0..places).filter(|&p| c.supply[p]) {
        let mut next = vec![0u128; n + 1];
        for (held, &ways) in supplies.iter().enumerate() {
            for k in 0..=c.initial[p].len().min(n - held) {
                next[held + k] = next[held + k].saturating_add(ways);
            }
        }
        supplies = next;
    }
    // free[t]: ways t labelled parts stand on the other places (capacities kept).
    let mut free = vec![0u128; n + 1];
    free[0] = 1;
    let factorial = |k: usize| (1..=k as u128).product::<u128>();
    for p in (0..places).filter(|&p| !c.supply[p]) {
        let mut next = vec![0u128; n + 1];
        for (t, &ways) in free.iter().enumerate() {
            for k in 0..=usize::from(c.cap[p]).min(n - t) {
                let orders = if c.forced_order { 1 } else { factorial(k) };
                let add = ways.saturating_mul(choose(t + k, k)).saturating_mul(orders);
                next[t + k] = next[t + k].saturating_add(add);
            }
        }
        free = next;
    }
    (0..=n).fold(0u128, |sum, m| {
        // m parts off the supplies: which ones is fixed by the supplies' counts.
        sum.saturating_add(supplies[n - m].saturating_mul(free[m]))
    })
}

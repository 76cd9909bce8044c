//! The agent of the paper's value-based learning: the Q-matrix, the state store DS and the
//! matrices RR (received reward) and RS (received following state), trained with Equation 4 and
//! ε-greedy (or least-tried) exploration.

use std::collections::HashMap;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::env::{Environment, ILLEGAL};
use crate::TaskError;

mod hot;
mod q_matrix;
use hot::Hot;
pub use q_matrix::QMatrix;
mod search;
use search::{Caught, Search};

/// RS entry of a pair never tried.
pub const UNTRIED: u32 = u32::MAX;

/// How the agent picks an action while learning.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Exploration {
    /// ε-greedy: with probability ε (from the schedule) any of the actions uniformly at random
    /// (the paper's random exploration, which also tries illegal actions), otherwise the greedy
    /// action of the Q-matrix, ties broken at random.
    EpsilonGreedy,
    /// Untried actions first, then the least-tried legal action, ties broken at random (an
    /// edge-counting walk). Ignores ε.
    LeastTried,
    /// Untried actions first (at random among them); in a state whose actions are all tried, walk
    /// the shortest known path (breadth-first search over RS) to the nearest state with an
    /// untried action; once every reached pair is tried, greedy on Q. Reaches coverage in about
    /// 1.2 steps per pair. Ignores ε. The default.
    UntriedFirst,
}

/// The ε of ε-greedy per episode k (0-based): max(`end`, `start` · `decay`^k).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpsilonSchedule {
    /// ε in the first episode, in [0, 1].
    pub start: f64,
    /// The floor of ε, in [0, 1].
    pub end: f64,
    /// Factor applied after every episode, in [0, 1] (1 = constant ε).
    pub decay: f64,
}

impl Default for EpsilonSchedule {
    /// Purely random at first, decaying by 1 % per episode to 0.1.
    fn default() -> Self {
        Self {
            start: 1.0,
            end: 0.1,
            decay: 0.99,
        }
    }
}

impl EpsilonSchedule {
    /// ε in episode `episode` (0-based).
    pub fn at(&self, episode: u64) -> f64 {
        let k = episode.min(i32::MAX as u64) as i32;
        (self.start * self.decay.powi(k)).max(self.end)
    }
}

/// When learning stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum StopCriterion {
    /// The paper's criterion: a positive value in the start state's row.
    Paper,
    /// Every action of every reached state tried (the default: it yields optimal plans after
    /// post-optimisation, since the tried pairs then hold the whole reachable model).
    Coverage,
    /// After this many episodes.
    Episodes(u64),
    /// After this many steps (actions tried).
    Steps(u64),
}

/// Which post-optimisation to run after learning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum PostOptimisation {
    /// The paper's Listing 1 exactly: |S| sweeps over all |S| × |A| pairs (O(|S|²)).
    Listing1,
    /// A worklist over the reversed RS graph until nothing changes: the same Q-matrix, in
    /// about O(|S| · |A|) for Hanoi.
    Fast,
}

/// The options of learning and post-optimisation (plain data; [`LearnOptions::validate`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LearnOptions {
    /// The discount factor γ of Equation 4, in (0, 1). Default 0.8 (the paper's).
    pub gamma: f64,
    /// The learning rate α of the extended Equation 4, in (0, 1]; 1 is the plain Equation 4.
    pub alpha: f64,
    /// How actions are chosen while learning.
    pub exploration: Exploration,
    /// ε per episode for [`Exploration::EpsilonGreedy`].
    pub epsilon: EpsilonSchedule,
    /// When learning stops.
    pub stop: StopCriterion,
    /// A safety budget of steps for every criterion (learning stops with
    /// [`LearnStatus::BudgetExhausted`] when it is spent first).
    pub max_steps: u64,
    /// The seed of every random choice.
    pub seed: u64,
    /// The post-optimisation method.
    pub post_optimisation: PostOptimisation,
    /// Whether to scale the post-optimised Q-matrix into [−∞, 1] (divide by the largest finite
    /// value when that is positive).
    pub scale: bool,
}

impl Default for LearnOptions {
    fn default() -> Self {
        Self {
            gamma: 0.8,
            alpha: 1.0,
            exploration: Exploration::UntriedFirst,
            epsilon: EpsilonSchedule::default(),
            stop: StopCriterion::Coverage,
            max_steps: 20_000_000_000,
            seed: 0,
            post_optimisation: PostOptimisation::Fast,
            scale: false,
        }
    }
}

impl LearnOptions {
    /// Checks the ranges: γ in (0, 1), α in (0, 1], ε parameters in [0, 1], budgets ≥ 1.
    pub fn validate(&self) -> Result<(), TaskError> {
        if !(self.gamma > 0.0 && self.gamma < 1.0) {
            return Err(TaskError::GammaOutOfRange { gamma: self.gamma });
        }
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err(TaskError::AlphaOutOfRange { alpha: self.alpha });
        }
        for (name, value) in [
            ("start", self.epsilon.start),
            ("end", self.epsilon.end),
            ("decay", self.epsilon.decay),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(TaskError::EpsilonOutOfRange { name, value });
            }
        }
        match self.stop {
            StopCriterion::Episodes(0) => return Err(TaskError::EmptyBudget { what: "episode" }),
            StopCriterion::Steps(0) => return Err(TaskError::EmptyBudget { what: "step" }),
            _ => {}
        }
        if self.max_steps == 0 {
            return Err(TaskError::EmptyBudget { what: "step" });
        }
        Ok(())
    }
}

/// How learning ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum LearnStatus {
    /// The paper's criterion was met.
    PaperCriterion,
    /// Every action of every reached state was tried.
    Covered,
    /// The requested budget of episodes or steps was used.
    BudgetReached,
    /// The safety budget `max_steps` ran out before the criterion was met.
    BudgetExhausted,
}

/// What learning did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnReport {
    /// How it ended.
    pub status: LearnStatus,
    /// Episodes begun (the last one may be unfinished when a criterion is met mid-episode).
    pub episodes: u64,
    /// Actions tried (steps), illegal ones included.
    pub steps: u64,
    /// States found (rows of the Q-matrix).
    pub states: usize,
    /// Distinct (state, action) pairs tried.
    pub tried_pairs: u64,
    /// Wall-clock time spent \[s\].
    pub seconds: f64,
}

/// A snapshot passed to the progress callback of [`Agent::learn_with_progress`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Episodes begun.
    pub episodes: u64,
    /// Steps made.
    pub steps: u64,
    /// States found.
    pub states: usize,
    /// Distinct pairs tried.
    pub tried_pairs: u64,
    /// Pairs to try for coverage (assuming one target state), if the environment knows its state
    /// count.
    pub pairs_hint: Option<u64>,
}

#[derive(Debug, Clone)]
enum Store<S> {
    Dense(Vec<u32>),
    Hashed(HashMap<S, u32>),
}

/// The learning agent: Q-matrix, DS, RR, RS and try counts, all grown a row per new state.
#[derive(Debug, Clone)]
pub struct Agent<S> {
    actions: usize,
    ds: Vec<S>,
    target: Vec<bool>,
    q: QMatrix,
    rr: Vec<f64>,
    rs: Vec<u32>,
    tries: Vec<u32>,
    store: Store<S>,
    /// Learning's scratch, kept only while [`Agent::learn_with_progress`] runs.
    hot: Hot,
}

impl<S: Copy + Eq + std::hash::Hash + std::fmt::Debug> Agent<S> {
    /// An agent that knows no state yet (a 0 × |A| Q-matrix).
    pub fn new<E: Environment<State = S>>(env: &E) -> Self {
        let actions = env.action_count();
        let store = match env.key_bound() {
            Some(bound) => Store::Dense(vec![UNTRIED; bound]),
            None => Store::Hashed(HashMap::new()),
        };
        Self {
            actions,
            ds: Vec::new(),
            target: Vec::new(),
            q: QMatrix::new(actions),
            rr: Vec::new(),
            rs: Vec::new(),
            tries: Vec::new(),
            store,
            hot: Hot::default(),
        }
    }

    /// The number of actions.
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// The state store DS: the state of each Q-matrix row, in the order found.
    pub fn states(&self) -> &[S] {
        &self.ds
    }

    /// Whether row `row` is a target state.
    pub fn is_target_row(&self, row: usize) -> bool {
        self.target[row]
    }

    /// The learned Q-matrix.
    pub fn q(&self) -> &QMatrix {
        &self.q
    }

    /// RR(row, action): the reward received (0 if never tried).
    pub fn rr(&self, row: usize, action: usize) -> f64 {
        self.rr[row * self.actions + action]
    }

    /// RS(row, action): the row of the following state received, or `None` if never tried.
    pub fn rs(&self, row: usize, action: usize) -> Option<usize> {
        match self.rs[row * self.actions + action] {
            UNTRIED => None,
            r => Some(r as usize),
        }
    }

    /// How often (row, action) was tried.
    pub fn tries(&self, row: usize, action: usize) -> u32 {
        self.tries[row * self.actions + action]
    }

    /// The flat RR and RS arrays (row-major, RS = [`UNTRIED`] for untried pairs).
    pub fn model(&self) -> (&[f64], &[u32]) {
        (&self.rr, &self.rs)
    }

    /// The row of `state`, if known.
    pub fn row_of<E: Environment<State = S>>(&self, env: &E, state: &S) -> Option<usize> {
        match &self.store {
            Store::Dense(v) => {
                let key = env.state_key(state).expect("dense environment gives keys");
                match v[key] {
                    UNTRIED => None,
                    r => Some(r as usize),
                }
            }
            Store::Hashed(m) => m.get(state).map(|&r| r as usize),
        }
    }

    /// The row of `state`, adding a zero row to Q, RR, RS if it is new.
    fn row_or_insert<E: Environment<State = S>>(&mut self, env: &E, state: &S) -> (usize, bool) {
        let next = self.ds.len() as u32;
        let slot = match &mut self.store {
            Store::Dense(v) => &mut v[env.state_key(state).expect("dense environment gives keys")],
            Store::Hashed(m) => m.entry(*state).or_insert(UNTRIED),
        };
        if *slot != UNTRIED {
            return (*slot as usize, false);
        }
        *slot = next;
        self.ds.push(*state);
        self.target.push(env.is_target(state));
        self.q.push_zero_row();
        self.rr.extend(std::iter::repeat_n(0.0, self.actions));
        self.rs.extend(std::iter::repeat_n(UNTRIED, self.actions));
        self.tries.extend(std::iter::repeat_n(0, self.actions));
        let q_max = self.q.row_max(next as usize);
        self.hot.push_row(self.actions, q_max);
        (next as usize, true)
    }

    /// Trains on `env` until the stop criterion of `options`.
    pub fn learn<E: Environment<State = S>>(
        &mut self,
        env: &mut E,
        options: &LearnOptions,
    ) -> Result<LearnReport, TaskError> {
        self.learn_with_progress(env, options, &mut |_| {})
    }

    /// [`Agent::learn`], calling `progress` every 2^16 steps.
    pub fn learn_with_progress<E: Environment<State = S>>(
        &mut self,
        env: &mut E,
        options: &LearnOptions,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<LearnReport, TaskError> {
        options.validate()?;
        let began = Instant::now();
        let k = self.actions;
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        // One target state, whose actions are never tried.
        let pairs_hint = env
            .state_count_hint()
            .map(|n| (n.saturating_sub(1) as u64) * k as u64);
        self.hot = Hot::of(self);
        let start = env.start();
        let (start_row, _) = self.row_or_insert(env, &start);
        let (mut untried, mut tried_pairs) = self.pair_counts();
        let mut episodes: u64 = 0;
        let mut steps: u64 = 0;
        let mut candidates: Vec<usize> = Vec::with_capacity(k);
        let mut search = Search::default();
        let status = 'learning: loop {
            // A new episode.
            let mut row = start_row;
            // The state of `row` (a dense key is one state's: the same as `self.ds[row]`).
            let mut state = self.ds[row];
            let epsilon = options.epsilon.at(episodes);
            episodes += 1;
            search.path.clear();
            if self.target[row] {
                break LearnStatus::Covered;
            }
            let mut episode_steps: u64 = 0;
            loop {
                if steps >= options.max_steps {
                    break 'learning LearnStatus::BudgetExhausted;
                }
                episode_steps += 1;
                // (Untried-first while pairs are untried finds its way by itself, below.)
                let searching = options.exploration == Exploration::UntriedFirst && untried > 0;
                match self.caught_episode(row, start_row, episode_steps, searching, &mut search) {
                    Caught::Free => {}
                    Caught::Episode => break,
                    Caught::Start => break 'learning LearnStatus::Covered,
                }
                if let StopCriterion::Steps(n) = options.stop {
                    if steps >= n {
                        break 'learning LearnStatus::BudgetReached;
                    }
                }
                let action = match self.next_action(
                    row,
                    untried > 0,
                    options,
                    epsilon,
                    &mut rng,
                    &mut candidates,
                    &mut search,
                ) {
                    Some(a) => a,
                    // Every pair reachable from the start is tried; the untried ones sit in
                    // states that only one-way moves led out of (motion in the loop can make
                    // a move possible one way only). Nothing more can be learned.
                    None if row == start_row => break 'learning LearnStatus::Covered,
                    // Stuck where no known move leads to an untried pair (and, since the
                    // episode has not ended, to no target either): start a new episode.
                    None => break,
                };
                let out = env.step(&state, action);
                steps += 1;
                let (next, new) = self.row_or_insert(env, &out.next);
                if new && !self.target[next] {
                    untried += k as u64;
                }
                let i = row * k + action;
                if self.hot.is_untried(row, action) {
                    untried -= 1;
                    tried_pairs += 1;
                }
                let value = self.update(i, out.reward, next, options);
                if steps & 0xffff == 0 {
                    let states = self.ds.len();
                    progress(Progress {
                        episodes,
                        steps,
                        states,
                        tried_pairs,
                        pairs_hint,
                    });
                }
                if let Some(status) =
                    stop_after_step(&options.stop, row == start_row, value, untried)
                {
                    break 'learning status;
                }
                if self.target[next] {
                    break;
                }
                row = next;
                state = out.next;
            }
            if let StopCriterion::Episodes(n) = options.stop {
                if episodes >= n {
                    break LearnStatus::BudgetReached;
                }
            }
        };
        self.hot = Hot::default();
        Ok(LearnReport {
            status,
            episodes,
            steps,
            states: self.ds.len(),
            tried_pairs,
            seconds: began.elapsed().as_secs_f64(),
        })
    }

    /// Whether an episode at its `episode_steps`-th step in `row` is caught: a long episode may
    /// be caught where no known move leads to a target or to an untried pair (one-way moves),
    /// where nothing can change any more, so the episode ends; when the start itself is caught,
    /// learning is over. Checked at powers of two from 1024 steps, so the check costs little
    /// and never alters a free episode; never while `searching` untried-first.
    fn caught_episode(
        &self,
        row: usize,
        start_row: usize,
        episode_steps: u64,
        searching: bool,
        search: &mut Search,
    ) -> Caught {
        if searching
            || episode_steps < 1024
            || !episode_steps.is_power_of_two()
            || !self.caught(row, search)
        {
            Caught::Free
        } else if self.caught(start_row, search) {
            Caught::Start
        } else {
            Caught::Episode
        }
    }

    /// The pairs still untried among the reached non-target states, and the distinct pairs
    /// tried.
    fn pair_counts(&self) -> (u64, u64) {
        let k = self.actions;
        let untried = self
            .target
            .iter()
            .enumerate()
            .filter(|(_, &t)| !t)
            .map(|(r, _)| (0..k).filter(|&a| self.tries(r, a) == 0).count() as u64)
            .sum();
        let tried = self.tries.iter().filter(|&&t| t > 0).count() as u64;
        (untried, tried)
    }

    /// The action to take in `row`: untried-first while `untried` pairs remain (`None` when no
    /// known way leads to one), then greedy; or ε-greedy.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn next_action(
        &self,
        row: usize,
        untried: bool,
        options: &LearnOptions,
        epsilon: f64,
        rng: &mut ChaCha8Rng,
        candidates: &mut Vec<usize>,
        search: &mut Search,
    ) -> Option<usize> {
        if options.exploration == Exploration::UntriedFirst && untried {
            self.choose_untried_first(row, rng, candidates, search)
        } else if options.exploration == Exploration::UntriedFirst {
            // Everything reached is tried: exploit (greedy on Q, ties at random).
            Some(self.choose_greedy(row, rng, candidates))
        } else {
            Some(self.choose(row, options, epsilon, rng, candidates))
        }
    }

    /// Records the step of pair `i` (reward, following row `next`) in RR, RS and the tries,
    /// and updates Q(`i`) by equation 4 (extended with α when α < 1); returns the new Q value.
    #[inline]
    fn update(&mut self, i: usize, reward: f64, next: usize, options: &LearnOptions) -> f64 {
        let (w, bit) = self.hot.at(i / self.actions, i % self.actions);
        self.hot.untried[w] &= !bit;
        if reward == ILLEGAL {
            self.hot.illegal[w] |= bit;
        } else {
            self.hot.illegal[w] &= !bit;
        }
        self.tries[i] = self.tries[i].saturating_add(1);
        self.rr[i] = reward;
        self.rs[i] = next as u32;
        // Equation 4 (extended with α when α < 1).
        let future = if self.target[next] {
            0.0
        } else {
            self.hot.q_max[next]
        };
        let target_value = reward + options.gamma * future;
        let old = self.q.as_slice()[i];
        let value = if options.alpha == 1.0 || target_value == ILLEGAL || old == ILLEGAL {
            target_value
        } else {
            (1.0 - options.alpha) * old + options.alpha * target_value
        };
        self.q.as_mut_slice()[i] = value;
        let row = i / self.actions;
        self.hot.q_max[row] = self.q.row_max(row);
        value
    }

    /// [`Exploration::UntriedFirst`]: an untried action of `row`, else the first move of the
    /// shortest known way to a row with one; `None` when no known way leads to one.
    fn choose_untried_first(
        &self,
        row: usize,
        rng: &mut ChaCha8Rng,
        candidates: &mut Vec<usize>,
        search: &mut Search,
    ) -> Option<usize> {
        let k = self.actions;
        candidates.clear();
        self.hot.untried_into(row, candidates);
        if !candidates.is_empty() {
            search.path.clear();
            return Some(candidates[rng.gen_range(0..candidates.len())]);
        }
        if let Some(a) = search.path.pop() {
            return Some(a as usize);
        }
        // Breadth-first search over the known legal transitions for the nearest row with an
        // untried action; the path is stored reversed, so that `pop` gives the next action.
        let generation = search.begin(self.ds.len(), row);
        let mut head = 0;
        let mut found = None;
        'bfs: while head < search.queue.len() {
            let r = search.queue[head] as usize;
            head += 1;
            for a in 0..k {
                let i = r * k + a;
                let next = self.rs[i];
                // (the cached arrays first: an illegal move's next row is `r`, stamped)
                if next == UNTRIED || search.stamp[next as usize] == generation {
                    continue;
                }
                let n = next as usize;
                if self.target[n] || self.hot.is_illegal(r, a) {
                    continue;
                }
                search.stamp[n] = generation;
                search.parent[n] = (r as u32, a as u8);
                if self.hot.any_untried(n) {
                    found = Some(n);
                    break 'bfs;
                }
                search.queue.push(next);
            }
        }
        match found {
            Some(mut n) => {
                while n != row {
                    let (p, a) = search.parent[n];
                    search.path.push(u32::from(a));
                    n = p as usize;
                }
                search.path.pop().map(|a| a as usize)
            }
            None => None,
        }
    }

    /// Whether no known legal move from `row` leads, in any number of moves, to a target or to
    /// a row with an untried action (`row` included).
    fn caught(&self, row: usize, search: &mut Search) -> bool {
        let k = self.actions;
        search.path.clear();
        let generation = search.begin(self.ds.len(), row);
        let mut head = 0;
        while head < search.queue.len() {
            let r = search.queue[head] as usize;
            head += 1;
            for a in 0..k {
                let i = r * k + a;
                if self.tries[i] == 0 {
                    return false;
                }
                let next = self.rs[i];
                if next == UNTRIED || self.rr[i] == ILLEGAL {
                    continue;
                }
                let n = next as usize;
                if self.target[n] {
                    return false;
                }
                if search.stamp[n] != generation {
                    search.stamp[n] = generation;
                    search.queue.push(next);
                }
            }
        }
        true
    }

    /// The greedy action of the Q-matrix in `row`, ties broken at random.
    fn choose_greedy(
        &self,
        row: usize,
        rng: &mut ChaCha8Rng,
        candidates: &mut Vec<usize>,
    ) -> usize {
        let q = self.q.row(row);
        let best = q.iter().copied().fold(ILLEGAL, f64::max);
        candidates.clear();
        candidates.extend((0..self.actions).filter(|&a| q[a] == best));
        candidates[rng.gen_range(0..candidates.len())]
    }

    fn choose(
        &self,
        row: usize,
        options: &LearnOptions,
        epsilon: f64,
        rng: &mut ChaCha8Rng,
        candidates: &mut Vec<usize>,
    ) -> usize {
        let k = self.actions;
        candidates.clear();
        match options.exploration {
            Exploration::EpsilonGreedy => {
                if epsilon > 0.0 && rng.gen::<f64>() < epsilon {
                    return rng.gen_range(0..k);
                }
                let q = self.q.row(row);
                let best = q.iter().copied().fold(ILLEGAL, f64::max);
                candidates.extend((0..k).filter(|&a| q[a] == best));
            }
            Exploration::LeastTried | Exploration::UntriedFirst => {
                let base = row * k;
                let mut least = u32::MAX;
                for a in 0..k {
                    let t = self.tries[base + a];
                    if t > 0 && self.rr[base + a] == ILLEGAL {
                        continue; // known illegal
                    }
                    if t < least {
                        least = t;
                        candidates.clear();
                    }
                    if t == least {
                        candidates.push(a);
                    }
                }
                if candidates.is_empty() {
                    // Every action is known to be illegal: the agent is stuck; try any.
                    return rng.gen_range(0..k);
                }
            }
        }
        if candidates.len() == 1 {
            candidates[0]
        } else {
            candidates[rng.gen_range(0..candidates.len())]
        }
    }
}

/// Whether learning stops after a step: the paper's criterion (a positive value at the start)
/// or coverage (no pair left untried).
fn stop_after_step(
    stop: &StopCriterion,
    at_start: bool,
    value: f64,
    untried: u64,
) -> Option<LearnStatus> {
    match stop {
        StopCriterion::Paper if at_start && value > 0.0 => Some(LearnStatus::PaperCriterion),
        StopCriterion::Coverage if untried == 0 => Some(LearnStatus::Covered),
        _ => None,
    }
}

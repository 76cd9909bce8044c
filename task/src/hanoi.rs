//! The Towers of Hanoi: n discs, three bars, the six actions of the paper's Figure 4.

use serde::{Deserialize, Serialize};

use crate::env::{Environment, Outcome, ILLEGAL};
use crate::TaskError;

/// The largest number of discs supported, so that learning and post-optimising stay within
/// 1 GiB: there are 3^n states and the whole pipeline needs about [`BYTES_PER_STATE`] bytes per
/// state (peak RSS for n = 12: 126 MB), so n = 13 needs about 0.4 GiB and n = 14 about 1.1 GiB.
pub const MAX_DISCS: usize = 13;

/// Peak memory per state \[bytes\], measured for n = 12 (126 MB / 531,441 states): Q and RR
/// (6 × f64 each), RS and the try counts (6 × u32 each), the state store and its index, the
/// exploration's search arrays, and the post-optimisation's reversed graph, values and policy.
pub const BYTES_PER_STATE: usize = 240;

/// The six actions in the paper's order: a12, a13, a21, a23, a31, a32, as (from bar, to bar).
pub const HANOI_ACTIONS: [(u8, u8); 6] = [(1, 2), (1, 3), (2, 1), (2, 3), (3, 1), (3, 2)];

/// The action index of a move from bar `from` to bar `to` (both 1..=3, different).
pub fn action_index(from: u8, to: u8) -> Option<usize> {
    HANOI_ACTIONS.iter().position(|&m| m == (from, to))
}

/// A Hanoi problem: how many discs, where they start and where they must end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct HanoiSpec {
    /// The number of discs n, 1..=[`MAX_DISCS`].
    pub discs: usize,
    /// The bar all discs start on, 1..=3.
    pub start_bar: u8,
    /// The bar all discs must end on, 1..=3, not the start bar.
    pub goal_bar: u8,
}

impl Default for HanoiSpec {
    /// The paper's two-disc example: from bar 1 to bar 2.
    fn default() -> Self {
        Self {
            discs: 2,
            start_bar: 1,
            goal_bar: 2,
        }
    }
}

impl HanoiSpec {
    /// Checks the ranges: 1 ≤ n ≤ [`MAX_DISCS`], bars in 1..=3, start ≠ goal.
    pub fn validate(&self) -> Result<(), TaskError> {
        if self.discs == 0 {
            return Err(TaskError::NoDiscs);
        }
        if self.discs > MAX_DISCS {
            let mib = |n: usize| {
                let states = 3f64.powi(n.min(60) as i32);
                (states * BYTES_PER_STATE as f64 / (1024.0 * 1024.0)).ceil() as u64
            };
            return Err(TaskError::TooManyDiscs {
                discs: self.discs,
                max: MAX_DISCS,
                bytes_per_state: BYTES_PER_STATE,
                max_mib: mib(MAX_DISCS),
                needed_mib: mib(self.discs),
            });
        }
        for (which, bar) in [("start", self.start_bar), ("goal", self.goal_bar)] {
            if !(1..=3).contains(&bar) {
                return Err(TaskError::BarOutOfRange { which, bar });
            }
        }
        if self.start_bar == self.goal_bar {
            return Err(TaskError::SameBars {
                bar: self.start_bar,
            });
        }
        Ok(())
    }

    /// The length of the optimal plan, 2^n − 1.
    pub fn optimal_moves(&self) -> usize {
        (1usize << self.discs) - 1
    }
}

/// A Hanoi state: the bar of every disc, packed as base-3 digits (digit i = bar of disc i + 1,
/// minus 1; disc 1 is the smallest). Since a bar's discs are always sorted, this fixes the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct HanoiState(pub u32);

impl HanoiState {
    /// The state with every one of `discs` discs on `bar` (1..=3).
    pub fn all_on(discs: usize, bar: u8) -> Self {
        Self::from_bars(&vec![bar; discs])
    }

    /// The state from the bar of each disc, smallest disc first (bars 1..=3).
    pub fn from_bars(bars: &[u8]) -> Self {
        let code = bars
            .iter()
            .rev()
            .fold(0u32, |acc, &b| acc * 3 + u32::from(b - 1));
        Self(code)
    }

    /// The bar (1..=3) of each of `discs` discs, smallest first.
    pub fn bars(&self, discs: usize) -> Vec<u8> {
        let mut code = self.0;
        (0..discs)
            .map(|_| {
                let bar = (code % 3) as u8 + 1;
                code /= 3;
                bar
            })
            .collect()
    }

    /// The bar (1..=3) of disc `disc` (1 = smallest).
    pub fn bar_of(&self, disc: usize) -> u8 {
        ((self.0 / 3u32.pow(disc as u32 - 1)) % 3) as u8 + 1
    }

    /// The top (smallest) disc on each bar (index 0 = bar 1), 1-based, or `None` if the bar is
    /// empty; and the number of discs on each bar.
    pub fn tops_and_counts(&self, discs: usize) -> ([Option<usize>; 3], [usize; 3]) {
        let mut tops = [None; 3];
        let mut counts = [0; 3];
        let mut code = self.0;
        for disc in 1..=discs {
            let b = (code % 3) as usize;
            code /= 3;
            if tops[b].is_none() {
                tops[b] = Some(disc);
            }
            counts[b] += 1;
        }
        (tops, counts)
    }
}

/// The Towers of Hanoi environment: R(s, a) is −∞ for an illegal move (empty source bar, or a
/// larger disc onto a smaller), +1 for the move that reaches the goal, 0 otherwise.
#[derive(Debug, Clone)]
pub struct Hanoi {
    spec: HanoiSpec,
    start: HanoiState,
    goal: HanoiState,
    pow3: Vec<u32>,
}

impl Hanoi {
    /// Builds the environment after checking `spec`.
    pub fn new(spec: &HanoiSpec) -> Result<Self, TaskError> {
        spec.validate()?;
        Ok(Self {
            spec: *spec,
            start: HanoiState::all_on(spec.discs, spec.start_bar),
            goal: HanoiState::all_on(spec.discs, spec.goal_bar),
            pow3: (0..spec.discs).map(|i| 3u32.pow(i as u32)).collect(),
        })
    }

    /// The problem.
    pub fn spec(&self) -> &HanoiSpec {
        &self.spec
    }

    /// The goal state (every disc on the goal bar).
    pub fn goal(&self) -> HanoiState {
        self.goal
    }

    /// The move of the top disc from bar `from` to bar `to` in `state`: the disc (1-based), or
    /// `None` if illegal.
    pub fn moved_disc(&self, state: &HanoiState, from: u8, to: u8) -> Option<usize> {
        let (tops, _) = state.tops_and_counts(self.spec.discs);
        let disc = tops[usize::from(from - 1)]?;
        match tops[usize::from(to - 1)] {
            Some(t) if t < disc => None,
            _ => Some(disc),
        }
    }
}

impl Environment for Hanoi {
    type State = HanoiState;

    fn action_count(&self) -> usize {
        HANOI_ACTIONS.len()
    }

    fn start(&self) -> HanoiState {
        self.start
    }

    fn is_target(&self, state: &HanoiState) -> bool {
        *state == self.goal
    }

    fn step(&mut self, state: &HanoiState, action: usize) -> Outcome<HanoiState> {
        let (from, to) = HANOI_ACTIONS[action];
        match self.moved_disc(state, from, to) {
            None => Outcome {
                reward: ILLEGAL,
                next: *state,
            },
            Some(disc) => {
                let p = self.pow3[disc - 1];
                let code = state.0 - u32::from(from - 1) * p + u32::from(to - 1) * p;
                let next = HanoiState(code);
                let reward = if next == self.goal { 1.0 } else { 0.0 };
                Outcome { reward, next }
            }
        }
    }

    fn state_key(&self, state: &HanoiState) -> Option<usize> {
        Some(state.0 as usize)
    }

    fn key_bound(&self) -> Option<usize> {
        Some(3usize.pow(self.spec.discs as u32))
    }

    fn state_count_hint(&self) -> Option<usize> {
        self.key_bound()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(discs: usize, start_bar: u8, goal_bar: u8) -> Hanoi {
        Hanoi::new(&HanoiSpec {
            discs,
            start_bar,
            goal_bar,
        })
        .unwrap()
    }

    #[test]
    fn state_code_round_trips() {
        let bars = [3, 1, 2, 2, 3];
        let s = HanoiState::from_bars(&bars);
        assert_eq!(s.bars(5), bars);
        for (i, &b) in bars.iter().enumerate() {
            assert_eq!(s.bar_of(i + 1), b);
        }
    }

    #[test]
    fn two_disc_transitions_match_figure_8() {
        // Figure 8's RS row of s1 (both on bar 1): a12 → s2 = (small on 2), a13 → s4 = (small on 3),
        // the other four are illegal and leave the state.
        let mut h = env(2, 1, 2);
        let s1 = h.start();
        let out: Vec<_> = (0..6).map(|a| h.step(&s1, a)).collect();
        assert_eq!(out[0].next.bars(2), vec![2, 1]);
        assert_eq!(out[1].next.bars(2), vec![3, 1]);
        for o in &out[2..] {
            assert_eq!(o.reward, ILLEGAL);
            assert_eq!(o.next, s1);
        }
        // s7 = (small 3, big 2): a32 reaches the goal with reward 1, a21 moves the big disc back.
        let s7 = HanoiState::from_bars(&[3, 2]);
        let a32 = h.step(&s7, 5);
        assert_eq!(a32.next, h.goal());
        assert_eq!(a32.reward, 1.0);
        let a21 = h.step(&s7, 2);
        assert_eq!(a21.next.bars(2), vec![3, 1]);
        assert_eq!(a21.reward, 0.0);
        // s3 = (small 2, big 3): a32 would put the big disc on the small one.
        let s3 = HanoiState::from_bars(&[2, 3]);
        assert_eq!(h.step(&s3, 5).reward, ILLEGAL);
    }

    #[test]
    fn every_state_has_two_or_three_legal_moves() {
        let mut h = env(4, 2, 3);
        for code in 0..81 {
            let s = HanoiState(code);
            let legal = (0..6).filter(|&a| h.step(&s, a).reward != ILLEGAL).count();
            let perfect = (1..=3).any(|b| s == HanoiState::all_on(4, b));
            assert_eq!(legal, if perfect { 2 } else { 3 }, "state {:?}", s.bars(4));
        }
    }

    #[test]
    fn bad_specs_are_refused() {
        let ok = HanoiSpec::default();
        assert!(ok.validate().is_ok());
        let e = |s: HanoiSpec| s.validate().unwrap_err();
        assert_eq!(e(HanoiSpec { discs: 0, ..ok }), TaskError::NoDiscs);
        assert!(matches!(
            e(HanoiSpec {
                discs: MAX_DISCS + 1,
                ..ok
            }),
            TaskError::TooManyDiscs { max: MAX_DISCS, .. }
        ));
        assert_eq!(
            e(HanoiSpec { start_bar: 4, ..ok }),
            TaskError::BarOutOfRange {
                which: "start",
                bar: 4
            }
        );
        assert_eq!(
            e(HanoiSpec { goal_bar: 0, ..ok }),
            TaskError::BarOutOfRange {
                which: "goal",
                bar: 0
            }
        );
        assert_eq!(
            e(HanoiSpec { goal_bar: 1, ..ok }),
            TaskError::SameBars { bar: 1 }
        );
        assert_eq!(action_index(3, 1), Some(4));
        assert_eq!(action_index(2, 2), None);
    }
}

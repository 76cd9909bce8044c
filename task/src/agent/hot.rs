//! The per-row summaries that learning reads for rows it is not standing in.

use super::Agent;
use crate::ILLEGAL;

/// Per-row summaries that learning reads for rows it is not standing in (the next row of a
/// step, the rows of a breadth-first search): small arrays that stay in cache where the
/// Q-matrix, RR, RS and the tries do not. Built from them when learning begins, kept equal to
/// them at every step, dropped when it ends (so they add nothing to the memory after it).
#[derive(Debug, Clone, Default)]
pub(super) struct Hot {
    /// u64 words per row in the bit sets (bit `a` of a row: action `a`).
    pub(super) words: usize,
    /// Per row, the actions never tried (tries = 0).
    pub(super) untried: Vec<u64>,
    /// Per row, the actions tried and found illegal (RR = −∞).
    pub(super) illegal: Vec<u64>,
    /// Per row, max over the actions of Q(row, ·) ([`QMatrix::row_max`]).
    pub(super) q_max: Vec<f64>,
}

impl Hot {
    /// The summaries of `agent`'s rows.
    pub(super) fn of<S>(agent: &Agent<S>) -> Self {
        let k = agent.actions;
        let words = k.div_ceil(64).max(1);
        let rows = agent.ds.len();
        let mut hot = Hot {
            words,
            untried: vec![0; rows * words],
            illegal: vec![0; rows * words],
            q_max: (0..rows).map(|r| agent.q.row_max(r)).collect(),
        };
        for i in 0..rows * k {
            let (r, a) = (i / k, i % k);
            let bit = 1u64 << (a % 64);
            if agent.tries[i] == 0 {
                hot.untried[r * words + a / 64] |= bit;
            } else if agent.rr[i] == ILLEGAL {
                hot.illegal[r * words + a / 64] |= bit;
            }
        }
        hot
    }

    /// A new row: every action untried, none illegal, Q-row maximum `q_max`.
    pub(super) fn push_row(&mut self, actions: usize, q_max: f64) {
        for w in 0..self.words {
            let bits = actions.saturating_sub(64 * w).min(64);
            self.untried.push(if bits == 64 {
                u64::MAX
            } else {
                (1u64 << bits) - 1
            });
            self.illegal.push(0);
        }
        self.q_max.push(q_max);
    }

    /// The word and bit of action `a` of `row`.
    pub(super) fn at(&self, row: usize, a: usize) -> (usize, u64) {
        (row * self.words + a / 64, 1u64 << (a % 64))
    }

    /// Whether `row` has an untried action.
    pub(super) fn any_untried(&self, row: usize) -> bool {
        self.untried[row * self.words..(row + 1) * self.words]
            .iter()
            .any(|&w| w != 0)
    }

    /// Whether action `a` of `row` was never tried.
    pub(super) fn is_untried(&self, row: usize, a: usize) -> bool {
        let (w, bit) = self.at(row, a);
        self.untried[w] & bit != 0
    }

    /// Whether action `a` of `row` was tried and found illegal.
    pub(super) fn is_illegal(&self, row: usize, a: usize) -> bool {
        let (w, bit) = self.at(row, a);
        self.illegal[w] & bit != 0
    }

    /// Appends the untried actions of `row` to `out`, in increasing order.
    pub(super) fn untried_into(&self, row: usize, out: &mut Vec<usize>) {
        for (w, &word) in self.untried[row * self.words..(row + 1) * self.words]
            .iter()
            .enumerate()
        {
            let mut m = word;
            while m != 0 {
                out.push(64 * w + m.trailing_zeros() as usize);
                m &= m - 1;
            }
        }
    }
}

//! Post-optimisation (the paper's Section 3): recompute the Q-matrix from what the environment
//! returned during learning, RR and RS, so that the greedy policy follows shortest paths.
//!
//! Both methods compute, for every tried pair, Q(s, a) = RR(s, a) + γ · max Q(RS(s, a), ·),
//! starting from Q = 0; untried pairs keep Q = 0 and target rows stay zero.
//! [`listing1`] does exactly |S| in-place sweeps, as the paper's Listing 1. [`fast`] runs the same
//! update from a worklist over the reversed RS graph until nothing changes, so it stops at the
//! fixed point of that update. For the paper's rewards (0, +1 at the goal, −∞) |S| sweeps reach
//! that fixed point, so the two give the same matrix bit for bit (tested for n ≤ 5).
//!
//! For general finite rewards (e.g. negative time costs from a motion oracle, issue 8) [`fast`]
//! still returns the exact fixed point — the Q-matrix of Listing 1 run until it stops changing —
//! while |S| sweeps may stop short of it when the optimal returns do not settle within |S|
//! backups; [`PostReport::converged`] says whether the fixed point was reached within the update
//! budget. Rewards must be finite or −∞ (never NaN or +∞).

use std::collections::VecDeque;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::agent::{Agent, PostOptimisation, QMatrix, UNTRIED};
use crate::env::ILLEGAL;
use crate::wide::Wide;

/// What a post-optimisation did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PostReport {
    /// The method.
    pub method: PostOptimisation,
    /// Sweeps over all pairs (Listing 1: |S|; fast: 1, the first pass).
    pub sweeps: usize,
    /// Row recomputations after the first sweep (fast only).
    pub row_updates: u64,
    /// Whether the fixed point was reached (Listing 1: whether its last sweep changed nothing).
    pub converged: bool,
    /// Wall-clock time spent \[s\].
    pub seconds: f64,
}

/// The result of a post-optimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct PostOptimised {
    /// The post-optimised Q-matrix (rows as in the agent's state store).
    pub q: QMatrix,
    /// The greedy policy (Equation 5) per row: the first action with the largest value. For
    /// [`fast`] it is taken from values with a wide exponent, so it stays right where γ^k
    /// underflows f64 and the Q-matrix shows zeros (γ = 0.8 and distances over ~3300: n = 12).
    pub policy: Vec<u8>,
    /// What was done.
    pub report: PostReport,
}

impl PostOptimised {
    /// π(row).
    pub fn action(&self, row: usize) -> usize {
        usize::from(self.policy[row])
    }
}

/// Post-optimises the agent's model with `method`, then optionally scales into [−∞, 1].
pub fn post_optimise<S>(
    agent: &Agent<S>,
    gamma: f64,
    method: PostOptimisation,
    scale: bool,
) -> PostOptimised
where
    S: Copy + Eq + std::hash::Hash + std::fmt::Debug,
{
    let mut result = match method {
        PostOptimisation::Listing1 => listing1(agent, gamma),
        PostOptimisation::Fast => fast(agent, gamma),
    };
    if scale {
        scale_q(&mut result.q);
    }
    result
}

/// Scales the finite values of `q` by the largest finite value when it is positive, so that they
/// lie in [−∞, 1] ("Scaling of the Q-Matrix values between [−∞, 1]" in Listing 1).
pub fn scale_q(q: &mut QMatrix) {
    let max = q
        .as_slice()
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if max > 0.0 {
        for v in q.as_mut_slice().iter_mut().filter(|v| v.is_finite()) {
            *v /= max;
        }
    }
}

/// The paper's Listing 1: reset Q to zero, then |S| sweeps over every state and action,
/// Q(s, a) = RR(s, a) + γ · max Q(RS(s, a), ·), in place. O(|S|² · |A|²): for small |S| only.
pub fn listing1<S>(agent: &Agent<S>, gamma: f64) -> PostOptimised
where
    S: Copy + Eq + std::hash::Hash + std::fmt::Debug,
{
    let began = Instant::now();
    let k = agent.actions();
    let rows = agent.states().len();
    let (rr, rs) = agent.model();
    let mut q = QMatrix::zeros(rows, k);
    let mut changed = true;
    for _ in 0..rows {
        changed = false;
        for t in 0..rows {
            for a in 0..k {
                let i = t * k + a;
                if rs[i] == UNTRIED {
                    continue;
                }
                let value = rr[i] + gamma * q.row_max(rs[i] as usize);
                if value != q.as_slice()[i] {
                    changed = true;
                }
                q.as_mut_slice()[i] = value;
            }
        }
    }
    let policy = (0..rows).map(|r| q.argmax(r) as u8).collect();
    let report = PostReport {
        method: PostOptimisation::Listing1,
        sweeps: rows,
        row_updates: 0,
        converged: !changed,
        seconds: began.elapsed().as_secs_f64(),
    };
    PostOptimised { q, policy, report }
}

/// The fast post-optimisation: one sweep from Q = 0, then a FIFO worklist — when the value
/// max Q(s, ·) of a row changes, its predecessors in the reversed RS graph are recomputed — until
/// nothing changes. Gives Listing 1's Q-matrix in O(|S| · |A|) for Hanoi; memory: the reversed
/// graph (one u32 per legal tried pair) and one f64 per state.
pub fn fast<S>(agent: &Agent<S>, gamma: f64) -> PostOptimised
where
    S: Copy + Eq + std::hash::Hash + std::fmt::Debug,
{
    let began = Instant::now();
    let k = agent.actions();
    let rows = agent.states().len();
    let (rr, rs) = agent.model();
    // Reversed graph in CSR form over the tried pairs that are not −∞ (those never change).
    let mut offsets = vec![0u32; rows + 1];
    for (i, &next) in rs.iter().enumerate() {
        if next != UNTRIED && rr[i] != ILLEGAL {
            offsets[next as usize + 1] += 1;
        }
    }
    for r in 0..rows {
        offsets[r + 1] += offsets[r];
    }
    let mut fill = offsets.clone();
    let mut preds = vec![0u32; offsets[rows] as usize];
    for (i, &next) in rs.iter().enumerate() {
        if next != UNTRIED && rr[i] != ILLEGAL {
            let slot = &mut fill[next as usize];
            preds[*slot as usize] = (i / k) as u32;
            *slot += 1;
        }
    }
    drop(fill);

    let mut q = QMatrix::zeros(rows, k);
    let mut value = vec![Wide::ZERO; rows];
    // First sweep, against the zero matrix.
    {
        let qs = q.as_mut_slice();
        for i in 0..rows * k {
            if rs[i] != UNTRIED {
                qs[i] = rr[i] + gamma * 0.0;
            }
        }
    }
    let mut queue: VecDeque<u32> = VecDeque::new();
    let mut queued = vec![false; rows];
    let push_preds = |t: usize, queue: &mut VecDeque<u32>, queued: &mut Vec<bool>| {
        for &p in &preds[offsets[t] as usize..offsets[t + 1] as usize] {
            if !queued[p as usize] {
                queued[p as usize] = true;
                queue.push_back(p);
            }
        }
    };
    for (t, slot) in value.iter_mut().enumerate() {
        let v = q.row_max(t);
        if v != 0.0 {
            *slot = Wide::from_f64(v);
            push_preds(t, &mut queue, &mut queued);
        }
    }
    // The backed-up value of pair i against the current values.
    let backup = |i: usize, value: &[Wide], qs: &[f64]| {
        if rs[i] != UNTRIED && rr[i] != ILLEGAL {
            value[rs[i] as usize].backup(rr[i], gamma)
        } else {
            Wide::from_f64(qs[i])
        }
    };
    let budget = 1000u64 * rows as u64 + 1000;
    let mut row_updates = 0u64;
    let mut converged = true;
    while let Some(t) = queue.pop_front() {
        let t = t as usize;
        queued[t] = false;
        if row_updates >= budget {
            converged = false;
            break;
        }
        row_updates += 1;
        let mut best = Wide::NEG_INFINITY;
        for a in 0..k {
            let i = t * k + a;
            let w = backup(i, &value, q.as_slice());
            q.as_mut_slice()[i] = w.to_f64();
            best = best.max(w);
        }
        if best != value[t] {
            value[t] = best;
            push_preds(t, &mut queue, &mut queued);
        }
    }
    let policy = (0..rows)
        .map(|t| {
            let mut best = (0u8, Wide::NEG_INFINITY);
            for a in 0..k {
                let w = backup(t * k + a, &value, q.as_slice());
                if a == 0 || w.cmp(&best.1) == std::cmp::Ordering::Greater {
                    best = (a as u8, w);
                }
            }
            best.0
        })
        .collect();
    let report = PostReport {
        method: PostOptimisation::Fast,
        sweeps: 1,
        row_updates,
        converged,
        seconds: began.elapsed().as_secs_f64(),
    };
    PostOptimised { q, policy, report }
}

//! Jerk limits by sequential convex programming around the previous solution.
//!
//! The joint jerk `ṡ (q' a' + 3 q'' a + q''' ṡ²)` is linear in `(a, b = ṡ²)` once its leading
//! `ṡ` is frozen at a reference `ṡ̄`; with `b ≤ ṡ̄²` also imposed, every solution keeps the true
//! jerk limit at the nodes (`√b ≤ ṡ̄`). The first reference is the solution without the jerk
//! limit (an upper bound on the speed); each next one is the last solution's speed widened by a
//! trust factor `1 + δ` that shrinks from 20 % to 0.5 %, so the speed may grow where the last
//! solution was held back by the freeze. Iterations stop when the time improves by less than
//! 0.1 % at a small trust factor; the best solution is kept. (Starting at 5 % and stopping from
//! the third program on took 3 programs instead of 5 on the bench's ten waypoints, 2.5e9
//! instructions against 4.3e9, but gave slower times on the detour pieces of `tamp plan`:
//! 1.30× the obstacle-free piece against 1.14×.) References never go below 5 % of
//! the top speed (still conservative: `b ≤ ṡ̄²` holds with any reference), which keeps the
//! programs well conditioned near the ends.
//!
//! Each program after the first is solved by constraint generation
//! ([`super::convex::solve_from`]) from the limit rows near their bounds at the last solution:
//! its optimum is the whole program's, with a tenth of the rows.

use super::convex::{solve_from, Bounds, GridSolution, Guess, JerkBound};
use super::grid::Grid;
use crate::Joints;

/// The trust factors `δ` tried in turn.
const TRUST: [f64; 7] = [0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.005];

/// The jerk-limited solution and the number of convex programs solved.
pub fn solve_with_jerk(
    grid: &Grid,
    bounds: &Bounds,
    jerk: &Joints,
    unlimited: &GridSolution,
) -> Option<(GridSolution, usize)> {
    let top = unlimited
        .b
        .iter()
        .fold(0.0f64, |m, &b| m.max(b))
        .sqrt()
        .max(1e-9);
    let floor = 0.05 * top;
    let mut speed: Vec<f64> = unlimited.b.iter().map(|b| b.max(0.0).sqrt()).collect();
    // the limit rows of each program after the first chosen at the last solution
    let (mut guess_b, mut guess_a) = (Vec::new(), Vec::new());
    let mut best: Option<GridSolution> = None;
    let mut solves = 0;
    for (k, delta) in std::iter::once(0.0).chain(TRUST).enumerate() {
        solves += 1;
        let mut found = None;
        // a first program the solver stalls on is tried again from a slower reference
        for retry in [1.0, 0.8, 0.6, 0.4] {
            if retry < 1.0 && best.is_some() {
                break;
            }
            let reference: Vec<f64> = speed.iter().map(|v| (v * retry).max(floor)).collect();
            solves += usize::from(retry < 1.0);
            found = solve_from(
                grid,
                bounds,
                Some(JerkBound {
                    jerk: *jerk,
                    speed: &reference,
                }),
                // (the first program takes every row: from the unlimited solution the
                // generation creeps along the path a few hundred rows per program)
                best.is_some().then_some(Guess {
                    b: &guess_b,
                    a: &guess_a,
                }),
            );
            if found.is_some() {
                break;
            }
        }
        let Some(sol) = found else {
            if best.is_some() {
                break;
            }
            return None;
        };
        let improved = best.as_ref().map_or(f64::INFINITY, |b| b.time - sol.time);
        let last = sol.b.clone();
        guess_b.clone_from(&sol.b);
        guess_a.clone_from(&sol.a);
        if best.as_ref().is_none_or(|b| sol.time < b.time) {
            best = Some(sol);
        }
        if k > 3 && improved < 1e-3 * best.as_ref().map_or(0.0, |b| b.time) {
            break;
        }
        let next = TRUST.get(k).copied().unwrap_or(delta);
        speed = last
            .iter()
            .map(|b| ((1.0 + next) * b.max(0.0).sqrt()).max(floor))
            .collect();
    }
    best.map(|b| (b, solves))
}

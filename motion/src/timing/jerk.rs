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
//! Every program is solved by the band interior-point method ([`super::ipm`], warm-started
//! from the last solution) with constraint generation ([`super::convex::solve_by`]): each
//! program after the first from the limit rows near their bounds at the last solution (about
//! a tenth of the rows), the first from those near their bounds at the unlimited solution's
//! speeds (with `s̈ = 0`) and every jerk row at the first node of its interval (about 40 %;
//! from the unlimited solution's rows alone the generation crept along the path a few
//! hundred rows per program). The optimum is the whole program's either way ([`WHOLE_FROM`]
//! says why the early programs are not solved as relaxations).
//!
//! Tried and not kept: the first programs (before the third, fourth or fifth) on every other
//! node of the grid, their solutions carried to the full grid (`a` linear, `b` its integral)
//! as the next reference: the bench's ten waypoints came out 0.8–2.4 % slower (5.759–5.848 s
//! against 5.713 s) in as many or more iterations (138–498 against 127): the coarse grid's
//! jerk rows, fewer, let speeds through that the full grid's frozen rows then pay for. The
//! first program's first rows with one sign of each jerk pair only (the one with less slack
//! at the guess, 4,025 rows against 7,001) took 169 iterations against 127, the other sign
//! 309; a looser early stop for the first program's first round (up to 3e-2) 133–151.

use super::convex::{generate, Bounds, Generation, GridSolution, Guess, JerkBound, Solver};
use super::grid::Grid;
use crate::Joints;

/// Most programs of the sequence.
const PROGRAMS: usize = 8;

/// The sequence stops once a program improves the time by less than this fraction.
const STOP: f64 = 1e-3;

/// Programs before this one would each be solved as the relaxation of their first rows only,
/// the solution the next reference (none: every program is solved whole). With the frozen
/// rows of session 10 it halved the bench's iterations but the detour pieces of
/// tests/cells/detours_post.toml came out 1–1.6 % slower, so it is off.
const WHOLE_FROM: usize = 0;

/// The jerk-limited solution (its `iterations`: all programs') and the number of convex
/// programs solved.
pub fn solve_with_jerk(
    grid: &Grid,
    bounds: &Bounds,
    jerk: &Joints,
    unlimited: &GridSolution,
) -> Option<(GridSolution, usize)> {
    sequence(grid, bounds, jerk, unlimited, WHOLE_FROM)
}

/// [`solve_with_jerk`] with the programs from `whole_from` on solved whole.
fn sequence(
    grid: &Grid,
    bounds: &Bounds,
    jerk: &Joints,
    unlimited: &GridSolution,
    whole_from: usize,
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
    // (the first program's: the unlimited solution's speeds with `s̈ = 0`: its first round
    // took 21 iterations on the ipm tests' first path, against 32 from the unlimited `s̈`)
    let mut guess = GridSolution {
        a: vec![0.0; unlimited.b.len()],
        ..unlimited.clone()
    };
    let mut best: Option<GridSolution> = None;
    // the last program solved only in part: its reference and solution
    let mut partial: Option<(Vec<f64>, GridSolution)> = None;
    let mut last_time = f64::INFINITY;
    let (mut solves, mut iterations) = (0, 0);
    for k in 0..PROGRAMS {
        solves += 1;
        let mut found = None;
        let solved_any = k > 0;
        // a first program the solver stalls on is tried again from a slower reference
        for retry in [1.0, 0.8, 0.6, 0.4] {
            if retry < 1.0 && solved_any {
                break;
            }
            let reference: Vec<f64> = speed.iter().map(|v| (v * retry).max(floor)).collect();
            solves += usize::from(retry < 1.0);
            let generation = Generation {
                // (the first program: half the jerk rows besides, see the module docs)
                screen: solved_any,
                solver: Solver::Banded,
                whole: k >= whole_from,
            };
            found = program(grid, bounds, jerk, &reference, &guess, generation)
                .map(|(sol, whole)| (sol, whole, reference));
            if found.is_some() {
                break;
            }
        }
        let Some((sol, whole, reference)) = found else {
            break;
        };
        iterations += sol.iterations;
        let improved = last_time - sol.time;
        last_time = sol.time;
        guess.clone_from(&sol);
        if !whole {
            partial = Some((reference, sol));
        } else if best.as_ref().is_none_or(|b| sol.time < b.time) {
            best = Some(sol);
        }
        if whole && improved < STOP * last_time {
            break;
        }
        // the next tangents at this solution
        speed = guess.b.iter().map(|b| b.max(0.0).sqrt().max(floor)).collect();
    }
    if best.is_none() {
        // the solver failed before a program was solved whole: the last partial one, whole
        let (reference, sol) = partial?;
        let generation = Generation {
            screen: true,
            solver: Solver::Banded,
            whole: true,
        };
        solves += 1;
        best = program(grid, bounds, jerk, &reference, &sol, generation).map(|(s, _)| s);
        iterations += best.as_ref().map_or(0, |b| b.iterations);
    }
    best.map(|b| (GridSolution { iterations, ..b }, solves))
}

/// One program of the sequence: the jerk rows with `ṡ` frozen at `reference`, the rows
/// chosen at `guess`.
fn program(
    grid: &Grid,
    bounds: &Bounds,
    jerk: &Joints,
    reference: &[f64],
    guess: &GridSolution,
    generation: Generation,
) -> Option<(GridSolution, bool)> {
    let bound = JerkBound {
        jerk: *jerk,
        speed: reference,
    };
    let guess = Guess {
        b: &guess.b,
        a: &guess.a,
    };
    generate(grid, bounds, Some(bound), Some(guess), generation)
}

#[cfg(test)]
mod tests {
    use super::super::convex::GridSolution;
    use super::super::ipm::tests::cases;
    use super::super::topp::topp_grid;
    use super::sequence;

    #[test]
    fn relaxed_early_programs_reach_the_whole_sequences_time() {
        for (k, (grid, bounds, jerk, _)) in cases().into_iter().enumerate() {
            let reach = topp_grid(&grid, &bounds.velocity, &bounds.acceleration);
            let unlimited = GridSolution {
                time: reach.duration(),
                b: reach.x,
                a: reach.u,
                iterations: 0,
            };
            let (whole, whole_programs) = sequence(&grid, &bounds, &jerk, &unlimited, 0).unwrap();
            let (ours, programs) =
                sequence(&grid, &bounds, &jerk, &unlimited, super::STOP_FROM).unwrap();
            let rel = (ours.time - whole.time) / whole.time;
            eprintln!(
                "case {k}: whole {:.6} s ({whole_programs} programs, {} its), relaxed first {:.6} s ({programs}, {} its)",
                whole.time, whole.iterations, ours.time, ours.iterations
            );
            assert!(rel.abs() < 1e-5, "case {k}: {rel:.2e}");
            assert!(ours.iterations < whole.iterations, "case {k}");
        }
    }
}

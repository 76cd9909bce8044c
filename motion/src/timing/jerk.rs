//! Jerk limits by a sequence of convex programs, each around the previous solution.
//!
//! The joint jerk `ṡ (q' a' + 3 q'' a + q''' ṡ²) = √b L(a, b)`, with `L` linear in `(a, b =
//! ṡ²)`, keeps its limit where `|L| ≤ J / √b`. `J / √b` is convex in `b`, so its tangent at a
//! reference `b̄ = ṡ̄²` lies below it everywhere: `|L| ≤ (J / ṡ̄) (3/2 − b / (2 b̄))` is linear,
//! keeps the true limit at the nodes for any `b` (no cap `b ≤ ṡ̄²`, no trust region), and is
//! exact at `b = b̄` (the convex–concave procedure). The first reference is the solution
//! without the jerk limit; each next one is the last solution, which is then feasible for the
//! next program, so the times never grow. The sequence stops when a program improves the time
//! by less than 0.1 %; the best solution is kept. References never go below 5 % of the top
//! speed (any tangent is conservative), which keeps the programs well conditioned near the
//! ends.
//!
//! Until session 11 the jerk's leading `ṡ` was frozen at the reference with `b ≤ ṡ̄²` imposed
//! and trust factors `1 + δ` (20 % down to 0.5 %) let the speed grow: the bench's ten
//! waypoints took 5 programs, 127 iterations, 2.82e8 instructions for 5.712820 s; the tangent
//! takes 2 programs, 51 iterations, 1.34e8 instructions for 5.710394 s (each of
//! `compare_toppra_spline`'s 20 paths 0.03–0.05 % faster). The frozen form's first program
//! is contained in the tangent's (for `b ≤ ṡ̄²` the tangent's bound is the looser).
//!
//! Every program is solved by the band interior-point method ([`super::ipm`], warm-started
//! from the last solution) with constraint generation ([`super::convex::solve_by`]): each
//! program after the first from the limit rows near their bounds at the last solution (about
//! a tenth of the rows) and the last program's last rows (where the first program's tangent
//! was far below `J / √b` the rows it held look loose at the new tangents, and the first
//! round's relaxation ran away: on tests/cells/detours_post.toml, blended, 2,719 iterations
//! and 5 band solves handed to Clarabel, with the rows carried 1,102 and none), the first
//! from those near their bounds at the unlimited solution's speeds (with `s̈ = 0`) and, at
//! the first node of each interval, both signs of the jerk row of the joint fastest along
//! the path against its limit (largest `|q'_j| / J_j`: the `q' a'` term bounds `a'` on every
//! interval; from the unlimited solution's rows alone the generation crept along the path a
//! few hundred rows per program). The optimum is the whole program's either way. The
//! equalities and the limit rows, which no reference changes, are built once for the
//! sequence ([`super::convex::FixedRows`]).
//!
//! Session 12 (the bench's ten waypoints, `profile_retime ten jerk 1` under callgrind, the
//! whole example): 1.296e8 → 8.39e7 instructions, 51 → 50 iterations, 5.710394 s either way
//! (the last program's time 5.710320011116407 → …403 s); CPU time per retiming 15.8 → 9.7 ms
//! at a load of 3 on 2 cores. Until then the first round took every joint's first-node jerk
//! rows (6,529 limit rows of 24,342 against 1,569 now, 11 iterations against 10; its later
//! rounds and the second program as before: 2,164, 1,481 and 1,486 rows); with the joints
//! fastest by `|q'_j|` and by `|q''_j|` too 2,348 rows, with `|q'''_j|` besides 2,470, both in
//! 50 iterations. `compare_toppra_spline`'s 20 jerk-limited durations moved by at most
//! 1.3e-9; the ipm tests' paths took 59, 71, 41, 49, 46, 37 iterations against 60, 70, 43,
//! 49, 48, 39, their times the same to the µs. The rest of the instructions came out of the
//! band method ([`super::ipm`]: same operations, durations bit-identical).
//!
//! Session 12, second pass (the same bench): 8.39e7 → 8.06e7 instructions (`retime_checked`
//! 7.75e7 → 7.42e7), 50 iterations, the rounds' times bit-identical: the jerk rows written
//! out by column instead of searched for ([`super::convex`]'s `jerk_rows`, → 8.17e7), the kept
//! rows copied to the band method as whole slices (→ 8.13e7), the early check scanning from
//! the last rows, the jerk rows, which break first (→ 8.06e7). The rounds (rows, iterations):
//! 1,569/10, 2,164/11 and 1,481/15 (the last, solved to the end) for the first program, 1,486/14
//! for the second. Not kept: the slacks row by row over the offsets (8.42e7: the scatter by row
//! index is cheaper); the band method's start scaled to 0.95 or 0.98 of the room instead of 0.9,
//! its complementarity started at 0.3, 0.1 or 0.03 of the time's share (48–58 iterations against
//! 50, times moved by up to 1e-7 s); a coarser jerk grid (`jerk_step` 0.06: 415 nodes, 7.11e7,
//! 5.721900 s, `compare_toppra_spline`'s jerk-limited worst 1.0216× copp against the bar of
//! 1.02; 0.07: 357 nodes, 6.03e7, 5.733910 s; 0.08: 312 nodes, 5.15e7, 5.744467 s).
//!
//! Tried and not kept (with the frozen rows, session 10): the first programs on every other
//! node of the grid, their solutions carried to the full grid (`a` linear, `b` its integral)
//! as the next reference: the bench's ten waypoints came out 0.8–2.4 % slower (5.759–5.848 s
//! against 5.713 s) in as many or more iterations (138–498 against 127): the coarse grid's
//! jerk rows, fewer, let speeds through that the full grid's frozen rows then pay for. The
//! first program's first rows with one sign of each jerk pair only (the one with less slack
//! at the guess, 4,025 rows against 7,001) took 169 iterations against 127, the other sign
//! 309; a looser early stop for the first program's first round (up to 3e-2) 133–151. The
//! early programs solved as relaxations of their first rows only (the solution the next
//! reference) halved the iterations but made the detour pieces of
//! tests/cells/detours_post.toml 1–1.6 % slower; with the tangent rows (relaxed from the
//! second program on) the ipm tests' paths came out up to 9.6e-5 slower, so it is gone.

use super::convex::{generate, Bounds, Generation, GridSolution, Guess, JerkBound, Solver};
use super::grid::Grid;
use crate::Joints;

/// Most programs of the sequence.
const PROGRAMS: usize = 8;

/// The sequence stops once a program improves the time by less than this fraction.
const STOP: f64 = 1e-3;

/// The jerk-limited solution (its `iterations`: all programs') and the number of convex
/// programs solved.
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
    // (the first program's: the unlimited solution's speeds with `s̈ = 0`: its first round
    // took 21 iterations on the ipm tests' first path, against 32 from the unlimited `s̈`)
    let mut guess = GridSolution {
        a: vec![0.0; unlimited.b.len()],
        ..unlimited.clone()
    };
    let mut best: Option<GridSolution> = None;
    let mut last_time = f64::INFINITY;
    let mut rows: Option<Vec<bool>> = None;
    let mut fixed = None;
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
                // (the first program: a jerk row of each interval besides, see the module docs)
                screen: solved_any,
                solver: Solver::Banded,
            };
            let bound = JerkBound {
                jerk: *jerk,
                speed: &reference,
            };
            let at = Guess {
                b: &guess.b,
                a: &guess.a,
            };
            // (`fixed`: the rows no reference changes, built once for the sequence)
            let carry = rows.as_deref();
            found = generate(
                grid,
                bounds,
                Some(bound),
                Some(at),
                generation,
                carry,
                &mut fixed,
            );
            if found.is_some() {
                break;
            }
        }
        let Some((sol, kept)) = found else {
            break;
        };
        rows = Some(kept);
        iterations += sol.iterations;
        let improved = last_time - sol.time;
        last_time = sol.time;
        guess.clone_from(&sol);
        if best.as_ref().is_none_or(|b| sol.time < b.time) {
            best = Some(sol);
        }
        if improved < STOP * last_time {
            break;
        }
        // the next tangents at this solution
        speed = guess
            .b
            .iter()
            .map(|b| b.max(0.0).sqrt().max(floor))
            .collect();
    }
    best.map(|b| (GridSolution { iterations, ..b }, solves))
}

#[cfg(test)]
mod tests {
    use super::super::convex::GridSolution;
    use super::super::ipm::tests::cases;
    use super::super::topp::topp_grid;
    use super::solve_with_jerk;

    #[test]
    fn the_sequence_keeps_the_true_jerk_limit_at_the_nodes_and_reaches_it() {
        for (k, (grid, bounds, jerk, _)) in cases().into_iter().enumerate() {
            let reach = topp_grid(&grid, &bounds.velocity, &bounds.acceleration);
            let unlimited = GridSolution {
                time: reach.duration(),
                b: reach.x,
                a: reach.u,
                iterations: 0,
            };
            let (sol, programs) = solve_with_jerk(&grid, &bounds, &jerk, &unlimited).unwrap();
            eprintln!(
                "case {k}: {:.6} s ({programs} programs, {} its), unlimited {:.6} s",
                sol.time, sol.iterations, unlimited.time
            );
            assert!(sol.time > unlimited.time, "case {k}");
            // the joint jerk ṡ (q' a' + 3 q'' a + q''' ṡ²) at both ends of each interval off
            // the rest intervals, with the solution's speed (not a reference's)
            let n = grid.intervals();
            let mut worst = 0.0f64;
            for i in 1..n - 1 {
                let h = grid.s[i + 1] - grid.s[i];
                let slope = (sol.a[i + 1] - sol.a[i]) / h;
                for e in [i, i + 1] {
                    let node = &grid.nodes[e];
                    let b = sol.b[e].max(0.0);
                    for j in 0..6 {
                        let l =
                            node[1][j] * slope + 3.0 * node[2][j] * sol.a[e] + grid.third[i][j] * b;
                        worst = worst.max(b.sqrt() * l.abs() / jerk[j]);
                    }
                }
            }
            assert!(worst <= 1.0 + 1e-6, "case {k}: jerk {worst} of the limit");
            assert!(
                worst > 0.99,
                "case {k}: the jerk limit is not reached ({worst})"
            );
        }
    }
}

//! The agent, both post-optimisations and the roll-out, against the paper and against
//! breadth-first search.

use std::collections::VecDeque;

use task::{
    post_optimise, rollout, solve, Agent, Environment, EpsilonSchedule, Exploration, Hanoi,
    HanoiSpec, HanoiState, LearnOptions, LearnStatus, MovePurpose, Oracle, PostOptimisation,
    QMatrix, RolloutError, StopCriterion, TaskError, TaskStep, Verdict, HANOI_ACTIONS, ILLEGAL,
};

fn spec(discs: usize, start_bar: u8, goal_bar: u8) -> HanoiSpec {
    HanoiSpec {
        discs,
        start_bar,
        goal_bar,
    }
}

/// Shortest-path length from the start to the goal by breadth-first search over `env`.
fn bfs_distance<E: Environment>(env: &mut E) -> Option<usize> {
    let start = env.start();
    let mut seen = std::collections::HashMap::new();
    seen.insert(start, 0usize);
    let mut queue = VecDeque::from([start]);
    while let Some(s) = queue.pop_front() {
        let d = seen[&s];
        if env.is_target(&s) {
            return Some(d);
        }
        for a in 0..env.action_count() {
            let out = env.step(&s, a);
            if out.reward != ILLEGAL && !seen.contains_key(&out.next) {
                seen.insert(out.next, d + 1);
                queue.push_back(out.next);
            }
        }
    }
    None
}

/// Replays `moves` from the start: every move legal, the last one reaching the goal.
fn replay(spec: &HanoiSpec, moves: &[task::DiscMove]) {
    let mut env = Hanoi::new(spec).unwrap();
    let mut s = env.start();
    for (i, m) in moves.iter().enumerate() {
        let a = task::action_index(m.from, m.to).unwrap();
        let out = env.step(&s, a);
        assert_ne!(out.reward, ILLEGAL, "move {i} {m:?} is illegal");
        assert_eq!(env.is_target(&out.next), i + 1 == moves.len(), "move {i}");
        s = out.next;
    }
}

#[test]
fn two_discs_reproduce_figure_9_and_the_optimised_moves() {
    let solution = solve(&spec(2, 1, 2), &LearnOptions::default()).unwrap();
    assert_eq!(solution.learning.status, LearnStatus::Covered);
    assert_eq!(solution.agent.states().len(), 9);
    // Figure 9, ninth iteration: rows s1..s9 identified by the bars of (small, big) disc as
    // worked out from Figures 2 and 8; entries are powers of γ = 0.8 (None = −∞).
    let n = None;
    let p = |k: i32| Some(k);
    let figure9: [([u8; 2], [Option<i32>; 6]); 9] = [
        ([1, 1], [p(3), p(2), n, n, n, n]),
        ([2, 1], [n, p(3), p(3), p(2), n, n]),
        ([2, 3], [n, n, p(2), p(3), p(3), n]),
        ([3, 1], [p(1), n, n, n, p(3), p(3)]),
        ([1, 3], [p(3), p(3), n, n, n, p(1)]),
        ([3, 3], [n, n, n, n, p(2), p(3)]),
        ([3, 2], [n, n, p(2), n, p(1), p(0)]),
        ([1, 2], [p(0), p(1), n, p(2), n, n]),
        ([2, 2], [None; 6]), // the goal row stays zero, marked below
    ];
    // The values as printed in the paper (two decimals, truncated).
    let printed = |k: i32| [1.0, 0.8, 0.64, 0.51][k as usize];
    let env = Hanoi::new(&spec(2, 1, 2)).unwrap();
    for (bars, row) in figure9 {
        let r = solution
            .agent
            .row_of(&env, &HanoiState::from_bars(&bars))
            .unwrap();
        let q = solution.optimised_q.row(r);
        if bars == [2, 2] {
            assert_eq!(q, &[0.0; 6], "goal row");
            continue;
        }
        for a in 0..6 {
            match row[a] {
                None => assert_eq!(q[a], ILLEGAL, "state {bars:?} action {a}"),
                Some(k) => {
                    assert!(
                        (q[a] - 0.8f64.powi(k)).abs() < 1e-12,
                        "{bars:?} {a}: {}",
                        q[a]
                    );
                    assert!((q[a] - printed(k)).abs() < 0.005, "{bars:?} {a}");
                }
            }
        }
    }
    let moves: Vec<_> = solution
        .optimised_moves()
        .iter()
        .map(|m| (m.from, m.to))
        .collect();
    assert_eq!(moves, vec![(1, 3), (1, 2), (3, 2)]);
}

#[test]
fn q_matrix_grows_from_zero_rows_and_rr_rs_match_the_environment() {
    let mut env = Hanoi::new(&spec(3, 1, 3)).unwrap();
    let mut agent = Agent::new(&env);
    assert_eq!((agent.q().rows(), agent.q().actions()), (0, 6));
    let one = LearnOptions {
        stop: StopCriterion::Steps(1),
        ..LearnOptions::default()
    };
    let report = agent.learn(&mut env, &one).unwrap();
    assert_eq!(report.status, LearnStatus::BudgetReached);
    assert_eq!(report.steps, 1);
    // Least-tried exploration tries a legal or an illegal action; the start row plus at most one.
    assert!(matches!(agent.q().rows(), 1 | 2));
    let report = agent
        .learn(
            &mut env,
            &LearnOptions {
                stop: StopCriterion::Episodes(3),
                ..LearnOptions::default()
            },
        )
        .unwrap();
    assert_eq!(report.episodes, 3);
    assert_eq!(agent.q().rows(), agent.states().len());
    for (r, s) in agent.states().iter().enumerate() {
        assert_eq!(agent.row_of(&env, s), Some(r));
        for a in 0..6 {
            match agent.rs(r, a) {
                None => {
                    assert_eq!(agent.tries(r, a), 0);
                    assert_eq!(agent.q().get(r, a), 0.0);
                }
                Some(next) => {
                    let out = env.step(s, a);
                    assert_eq!(agent.states()[next], out.next);
                    assert_eq!(agent.rr(r, a), out.reward);
                    if out.reward == ILLEGAL {
                        assert_eq!(agent.q().get(r, a), ILLEGAL);
                    }
                }
            }
        }
    }
    // The goal row, if reached, was never acted in.
    for r in 0..agent.states().len() {
        if agent.is_target_row(r) {
            assert!((0..6).all(|a| agent.rs(r, a).is_none()));
        }
    }
}

#[test]
fn paper_criterion_with_random_exploration_gives_a_positive_start_row() {
    for seed in 0..5 {
        let options = LearnOptions {
            exploration: Exploration::EpsilonGreedy,
            epsilon: EpsilonSchedule {
                start: 1.0,
                end: 1.0,
                decay: 1.0,
            },
            stop: StopCriterion::Paper,
            seed,
            ..LearnOptions::default()
        };
        let solution = solve(&spec(3, 1, 2), &options).unwrap();
        assert_eq!(solution.learning.status, LearnStatus::PaperCriterion);
        assert!(solution.agent.q().row(0).iter().any(|&v| v > 0.0));
        // Plain Equation 4 values only grow, so the learned greedy policy reaches the goal
        // (perhaps the long way).
        let learned = solution
            .learned_moves()
            .expect("learned policy reaches the goal");
        assert!(learned.len() >= 7);
        replay(&solution.spec, &learned);
        replay(&solution.spec, &solution.optimised_moves());
    }
}

#[test]
fn both_post_optimisations_agree_bit_for_bit_up_to_five_discs() {
    let mut compared = 0;
    for discs in 1..=5 {
        for (i, stop) in [
            StopCriterion::Coverage,
            StopCriterion::Paper,
            StopCriterion::Episodes(2),
        ]
        .into_iter()
        .enumerate()
        {
            for exploration in [Exploration::LeastTried, Exploration::EpsilonGreedy] {
                let mut env =
                    Hanoi::new(&spec(discs, 1 + (i as u8 % 3), 1 + ((i as u8 + 1) % 3))).unwrap();
                let mut agent = Agent::new(&env);
                let options = LearnOptions {
                    stop,
                    exploration,
                    seed: discs as u64,
                    ..LearnOptions::default()
                };
                agent.learn(&mut env, &options).unwrap();
                let (slow, slow_report) =
                    post_optimise(&agent, 0.8, PostOptimisation::Listing1, false);
                let (fast, fast_report) = post_optimise(&agent, 0.8, PostOptimisation::Fast, false);
                assert!(slow_report.converged && fast_report.converged);
                let same = slow
                    .as_slice()
                    .iter()
                    .zip(fast.as_slice())
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "n = {discs}, {stop:?}, {exploration:?}");
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 30);
}

#[test]
fn post_optimised_plans_are_optimal_for_every_start_and_goal_up_to_eight_discs() {
    for discs in 1..=8 {
        for start_bar in 1..=3u8 {
            for goal_bar in (1..=3u8).filter(|&g| g != start_bar) {
                let s = spec(discs, start_bar, goal_bar);
                let solution = solve(&s, &LearnOptions::default()).unwrap();
                assert_eq!(solution.agent.states().len(), 3usize.pow(discs as u32));
                let moves = solution.optimised_moves();
                assert_eq!(moves.len(), (1 << discs) - 1, "{s:?}");
                replay(&s, &moves);
                assert_eq!(solution.program.moves(), moves.len());
            }
        }
    }
}

#[test]
fn same_seed_same_result_and_another_seed_another_path() {
    let options = LearnOptions {
        seed: 7,
        ..LearnOptions::default()
    };
    let a = solve(&spec(4, 2, 1), &options).unwrap();
    let b = solve(&spec(4, 2, 1), &options).unwrap();
    assert_eq!(a.agent.states(), b.agent.states());
    assert_eq!(a.learning.steps, b.learning.steps);
    assert_eq!(a.optimised_q, b.optimised_q);
    let c = solve(
        &spec(4, 2, 1),
        &LearnOptions {
            seed: 8,
            ..LearnOptions::default()
        },
    )
    .unwrap();
    assert_ne!(a.agent.states(), c.agent.states());
    assert_eq!(a.optimised_moves(), c.optimised_moves());
}

#[test]
fn learning_rate_alpha_still_yields_optimal_plans() {
    let options = LearnOptions {
        alpha: 0.5,
        ..LearnOptions::default()
    };
    let solution = solve(&spec(4, 1, 3), &options).unwrap();
    assert_eq!(solution.optimised_moves().len(), 15);
}

#[test]
fn roll_out_reports_a_cycle_instead_of_running_for_ever() {
    let s = spec(2, 1, 2);
    let mut env = Hanoi::new(&s).unwrap();
    let mut agent = Agent::new(&env);
    agent.learn(&mut env, &LearnOptions::default()).unwrap();
    // A policy that moves the small disc 1 → 3 → 1 → … : a13 best in the start state, a31 best in
    // the state after it.
    let mut q = QMatrix::zeros(agent.states().len(), 6);
    let start = agent.row_of(&env, &env.start()).unwrap();
    let after = agent.row_of(&env, &HanoiState::from_bars(&[3, 1])).unwrap();
    q.set(start, 1, 1.0);
    q.set(after, 4, 1.0);
    let err = rollout(&mut env, &agent, &q).unwrap_err();
    assert_eq!(
        err,
        RolloutError::Cycle {
            step: 2,
            row: start,
            first_visit: 0
        }
    );
    // An all-zero matrix picks a12 in the start state, then a12 again, which is illegal there: the
    // state stays, which is a cycle too.
    let zero = QMatrix::zeros(agent.states().len(), 6);
    assert!(matches!(
        rollout(&mut env, &agent, &zero),
        Err(RolloutError::Cycle { step: 2, .. })
    ));
}

#[test]
fn task_program_carries_bars_levels_and_discs() {
    let solution = solve(&spec(2, 1, 2), &LearnOptions::default()).unwrap();
    let steps = &solution.program.steps;
    assert_eq!(solution.program.discs, 2);
    assert_eq!(steps.len(), 12);
    // 1 → 3: small disc from level 1 of bar 1 to level 0 of bar 3.
    assert_eq!(
        steps[..4],
        [
            TaskStep::Move {
                bar: 1,
                level: 1,
                purpose: MovePurpose::Pick
            },
            TaskStep::Pick {
                disc: 1,
                bar: 1,
                level: 1
            },
            TaskStep::Move {
                bar: 3,
                level: 0,
                purpose: MovePurpose::Place
            },
            TaskStep::Place {
                disc: 1,
                bar: 3,
                level: 0
            },
        ]
    );
    // 1 → 2: big disc from the base of bar 1 to the base of bar 2.
    assert_eq!(
        steps[5],
        TaskStep::Pick {
            disc: 2,
            bar: 1,
            level: 0
        }
    );
    assert_eq!(
        steps[7],
        TaskStep::Place {
            disc: 2,
            bar: 2,
            level: 0
        }
    );
    // 3 → 2: small disc onto the big one.
    assert_eq!(
        steps[9],
        TaskStep::Pick {
            disc: 1,
            bar: 3,
            level: 0
        }
    );
    assert_eq!(
        steps[11],
        TaskStep::Place {
            disc: 1,
            bar: 2,
            level: 1
        }
    );
    let json = serde_json::to_string(&solution.program).unwrap();
    let back: task::TaskProgram = serde_json::from_str(&json).unwrap();
    assert_eq!(back, solution.program);
}

#[test]
fn an_oracle_that_forbids_moves_gets_the_shortest_plan_of_what_remains() {
    // Forbid every direct move between bars 1 and 3 (the classic "adjacent" variant: 3^n − 1
    // moves).
    let s = spec(3, 1, 3);
    let judge = |_: &HanoiState, a: usize| match HANOI_ACTIONS[a] {
        (1, 3) | (3, 1) => Verdict::Illegal,
        _ => Verdict::Keep,
    };
    let mut env = Oracle::new(Hanoi::new(&s).unwrap(), judge);
    let shortest = bfs_distance(&mut env).unwrap();
    assert_eq!(shortest, 26);
    let mut agent = Agent::new(&env);
    agent.learn(&mut env, &LearnOptions::default()).unwrap();
    let (q, _) = post_optimise(&agent, 0.8, PostOptimisation::Fast, false);
    let plan = rollout(&mut env, &agent, &q).unwrap();
    assert_eq!(plan.len() - 1, shortest);
}

#[test]
fn fast_post_optimisation_is_the_fixed_point_for_negative_costs() {
    // Every move of the largest disc costs 0.3; the others cost 0.01. Learn to coverage, then
    // check that the update of Listing 1 changes nothing any more at any tried pair.
    let s = spec(3, 1, 2);
    let judge = |st: &HanoiState, a: usize| {
        let (from, _) = HANOI_ACTIONS[a];
        let (tops, _) = st.tops_and_counts(3);
        if tops[usize::from(from - 1)] == Some(3) {
            Verdict::Cost(0.3)
        } else {
            Verdict::Cost(0.01)
        }
    };
    let mut env = Oracle::new(Hanoi::new(&s).unwrap(), judge);
    let mut agent = Agent::new(&env);
    agent.learn(&mut env, &LearnOptions::default()).unwrap();
    let gamma = 0.9;
    let (q, report) = post_optimise(&agent, gamma, PostOptimisation::Fast, false);
    assert!(report.converged);
    let mut negative = 0;
    for r in 0..agent.states().len() {
        for a in 0..6 {
            if let Some(next) = agent.rs(r, a) {
                let expected = agent.rr(r, a) + gamma * q.row_max(next);
                let got = q.get(r, a);
                assert!(got == expected || (got - expected).abs() < 1e-12, "{r} {a}");
                negative += usize::from(got.is_finite() && got < 0.0);
            }
        }
    }
    assert!(negative > 0, "costs make some values negative");
    let plan = rollout(&mut env, &agent, &q).unwrap();
    assert!(env.is_target(&plan.last().unwrap().state));
}

#[test]
fn bad_options_are_refused() {
    let s = spec(2, 1, 2);
    let err = |o: LearnOptions| solve(&s, &o).unwrap_err();
    let d = LearnOptions::default();
    assert_eq!(
        err(LearnOptions { gamma: 1.0, ..d }),
        TaskError::GammaOutOfRange { gamma: 1.0 }
    );
    assert_eq!(
        err(LearnOptions { gamma: 0.0, ..d }),
        TaskError::GammaOutOfRange { gamma: 0.0 }
    );
    assert_eq!(
        err(LearnOptions { alpha: 0.0, ..d }),
        TaskError::AlphaOutOfRange { alpha: 0.0 }
    );
    assert_eq!(
        err(LearnOptions { alpha: 1.5, ..d }),
        TaskError::AlphaOutOfRange { alpha: 1.5 }
    );
    assert!(matches!(
        err(LearnOptions {
            gamma: f64::NAN,
            ..d
        }),
        TaskError::GammaOutOfRange { .. }
    ));
    // A budget too small to reach the goal: no plan, said clearly.
    let e = err(LearnOptions {
        stop: StopCriterion::Steps(2),
        ..d
    });
    assert!(matches!(e, TaskError::NoPlan { .. }), "{e:?}");
}

#[test]
#[ignore = "slow in debug: run with --release --ignored"]
fn post_optimised_plans_are_optimal_up_to_twelve_discs() {
    for discs in 9..=12 {
        for (start_bar, goal_bar) in [(1, 3), (2, 1), (3, 2)] {
            let s = spec(discs, start_bar, goal_bar);
            let solution = solve(&s, &LearnOptions::default()).unwrap();
            let moves = solution.optimised_moves();
            assert_eq!(moves.len(), (1 << discs) - 1, "{s:?}");
            replay(&s, &moves);
        }
    }
}

//! Learning terminates when one-way moves trap the agent away from the goal (motion in the loop
//! can make a move possible in one direction only).

use task::{Agent, Environment, LearnOptions, LearnStatus, Outcome, ILLEGAL};

/// States 0..=4 on a line, goal 4, start 0. Action 0 steps right, action 1 steps left — except
/// that from state 2 nothing leads right when `wall` (the goal is cut off) and state 3 is a
/// trap with no way out when `trap`.
struct Line {
    wall: bool,
    trap: bool,
}

impl Environment for Line {
    type State = u8;
    fn action_count(&self) -> usize {
        2
    }
    fn start(&self) -> u8 {
        0
    }
    fn is_target(&self, s: &u8) -> bool {
        *s == 4
    }
    fn step(&mut self, s: &u8, a: usize) -> Outcome<u8> {
        let illegal = Outcome {
            reward: ILLEGAL,
            next: *s,
        };
        let next = match a {
            0 if *s == 2 && self.wall => return illegal,
            0 if *s == 3 && self.trap => return illegal,
            0 => s + 1,
            _ if *s == 0 => return illegal,
            _ if *s == 3 && self.trap => return illegal,
            _ => s - 1,
        };
        Outcome {
            reward: if next == 4 { 1.0 } else { 0.0 },
            next,
        }
    }
}

fn learn(env: &mut Line) -> (LearnStatus, usize, bool) {
    let mut agent = Agent::new(env);
    let options = LearnOptions {
        max_steps: 1_000_000,
        ..LearnOptions::default()
    };
    let report = agent.learn(env, &options).unwrap();
    let reached = (0..agent.states().len()).any(|r| agent.is_target_row(r));
    (report.status, report.states, reached)
}

#[test]
fn open_line_reaches_the_goal() {
    let (status, states, reached) = learn(&mut Line {
        wall: false,
        trap: false,
    });
    assert_eq!(status, LearnStatus::Covered);
    assert_eq!(states, 5);
    assert!(reached);
}

#[test]
fn a_wall_before_the_goal_ends_learning_covered_without_the_goal() {
    let (status, states, reached) = learn(&mut Line {
        wall: true,
        trap: false,
    });
    // states 0, 1, 2 reachable; everything there tried, the goal never seen
    assert_eq!(status, LearnStatus::Covered);
    assert_eq!(states, 3);
    assert!(!reached);
}

#[test]
fn a_one_way_trap_ends_the_episode_instead_of_wandering_to_the_budget() {
    // 3 can be entered but not left: every episode that enters it is stuck; learning must
    // still finish (covered), well before the step budget.
    // Over several seeds, so that some enter the trap while pairs elsewhere are untried.
    for seed in 0..16 {
        let mut env = Line {
            wall: false,
            trap: true,
        };
        let mut agent = Agent::new(&env);
        let options = LearnOptions {
            max_steps: 1_000_000,
            seed,
            ..LearnOptions::default()
        };
        let report = agent.learn(&mut env, &options).unwrap();
        assert_eq!(report.status, LearnStatus::Covered, "seed {seed}");
        assert!(report.steps < 100, "seed {seed}: {} steps", report.steps);
        assert_eq!(report.states, 4);
    }
}

#[test]
fn every_exploration_leaves_a_one_way_trap() {
    use task::{EpsilonSchedule, Exploration, StopCriterion};
    for exploration in [Exploration::LeastTried, Exploration::EpsilonGreedy] {
        for seed in 0..8 {
            let mut env = Line {
                wall: false,
                trap: true,
            };
            let mut agent = Agent::new(&env);
            let options = LearnOptions {
                max_steps: 10_000_000,
                seed,
                exploration,
                epsilon: EpsilonSchedule::default(),
                stop: StopCriterion::Episodes(50),
                ..LearnOptions::default()
            };
            let report = agent.learn(&mut env, &options).unwrap();
            // each trapped episode ends within a few thousand steps instead of at the budget
            assert_ne!(
                report.status,
                LearnStatus::BudgetExhausted,
                "{exploration:?} {seed}"
            );
            assert!(
                report.steps < 200_000,
                "{exploration:?} {seed}: {}",
                report.steps
            );
        }
    }
}

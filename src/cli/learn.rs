//! `tamp learn`: learn the Towers of Hanoi (or a stacking cell's task, `learn_cell.rs`) by
//! Q-learning, post-optimise, print the plan.

use std::fmt::Write as _;
use std::io::{IsTerminal, Write as _};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use task::{
    EpsilonSchedule, Exploration, HanoiSpec, LearnOptions, PostOptimisation, StopCriterion,
    TaskProgram,
};

/// Learn the Towers of Hanoi by Q-learning and post-optimise the plan.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Number of discs n (1..=13: 3^n states at about 240 bytes each must fit in 1 GiB).
    #[arg(
        long,
        required_unless_present = "cell",
        conflicts_with = "cell",
        allow_negative_numbers = true
    )]
    pub discs: Option<usize>,
    /// A stacking cell (TOML, or JSON by extension): learn its [task] over its places and parts
    /// instead of the Towers of Hanoi (the start and goal are the cell's).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["start_bar", "goal_bar"])]
    pub cell: Option<std::path::PathBuf>,
    /// The bar the discs start on (1..=3).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub start_bar: u8,
    /// The bar the discs must end on (1..=3, not the start bar).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
    pub goal_bar: u8,
    /// Discount factor γ of Equation 4, in (0, 1).
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    pub gamma: f64,
    /// Learning rate α of the extended Equation 4, in (0, 1]; 1 = the plain Equation 4.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub alpha: f64,
    /// How actions are chosen while learning [default: untried-first, or epsilon-greedy when an
    /// --epsilon option is given].
    #[arg(long, value_enum)]
    pub exploration: Option<ExplorationArg>,
    /// ε of ε-greedy in the first episode, in [0, 1] (1 = the paper's random exploration).
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon: Option<f64>,
    /// The floor of ε, in [0, 1].
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon_end: Option<f64>,
    /// Factor applied to ε after each episode, in [0, 1].
    #[arg(long, allow_negative_numbers = true)]
    pub epsilon_decay: Option<f64>,
    /// When learning stops: `paper` (a positive value in the start row), `coverage` (every action
    /// of every reached state tried; yields optimal plans), `episodes:N` or `steps:N`.
    #[arg(long, default_value = "coverage", value_parser = parse_stop)]
    pub stop: StopCriterion,
    /// Safety budget of steps for every stop criterion.
    #[arg(long, default_value_t = LearnOptions::default().max_steps, allow_negative_numbers = true)]
    pub max_steps: u64,
    /// The post-optimisation: `fast`, or `listing1` (the paper's, O(|S|²): small n only).
    #[arg(long, value_enum, default_value_t = PostArg::Fast)]
    pub post: PostArg,
    /// Scale the post-optimised Q-matrix into [−∞, 1].
    #[arg(long)]
    pub scale: bool,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub seed: u64,
    /// Include the Q-matrix in the JSON output: `auto` = for n ≤ 6.
    #[arg(long, value_enum, default_value_t = QMatrixArg::Auto)]
    pub q_matrix: QMatrixArg,
    /// Print one JSON object instead of the summary (no timings, so it is byte-for-byte
    /// reproducible).
    #[arg(long)]
    pub json: bool,
}

/// Exploration strategies.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ExplorationArg {
    /// Untried actions first, else the shortest known path to the nearest untried action.
    UntriedFirst,
    /// Untried actions first, then the least-tried.
    LeastTried,
    /// ε-greedy with the ε schedule.
    EpsilonGreedy,
}

/// Post-optimisation methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PostArg {
    /// Worklist over the reversed RS graph until nothing changes.
    Fast,
    /// The paper's Listing 1: |S| sweeps.
    Listing1,
}

/// When to print the Q-matrix in JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum QMatrixArg {
    /// For n ≤ 6.
    Auto,
    /// Always.
    Always,
    /// Never.
    Never,
}

fn parse_stop(text: &str) -> Result<StopCriterion, String> {
    let budget = |n: &str| {
        n.parse::<u64>()
            .map_err(|e| format!("`{n}` is not a count: {e}"))
    };
    match text.split_once(':') {
        None if text == "paper" => Ok(StopCriterion::Paper),
        None if text == "coverage" => Ok(StopCriterion::Coverage),
        Some(("episodes", n)) => Ok(StopCriterion::Episodes(budget(n)?)),
        Some(("steps", n)) => Ok(StopCriterion::Steps(budget(n)?)),
        _ => Err(format!(
            "`{text}` is not a stop criterion: expected paper, coverage, episodes:N or steps:N"
        )),
    }
}

#[derive(Serialize)]
struct QRow {
    state: Vec<u8>,
    q: Vec<Option<f64>>,
}

#[derive(Serialize)]
struct Report<'a> {
    discs: usize,
    start_bar: u8,
    goal_bar: u8,
    #[serde(flatten)]
    figures: LearnFigures,
    learned_moves: Option<Vec<[u8; 2]>>,
    learned_rollout_error: Option<String>,
    optimised_moves: Vec<[u8; 2]>,
    optimal_moves: usize,
    program: &'a TaskProgram,
    #[serde(skip_serializing_if = "Option::is_none")]
    q_matrix: Option<Vec<QRow>>,
}

fn pairs(moves: &[task::DiscMove]) -> Vec<[u8; 2]> {
    moves.iter().map(|m| [m.from, m.to]).collect()
}

/// Runs `tamp learn`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let options = options_of(&args);
    let Some(discs) = args.discs else {
        return super::learn_cell::run(&args, &options);
    };
    let spec = HanoiSpec {
        discs,
        start_bar: args.start_bar,
        goal_bar: args.goal_bar,
    };
    spec.validate().context("bad Hanoi problem")?;
    options.validate().context("bad learning options")?;

    let began = Instant::now();
    let mut bar: Option<ProgressBar> = None;
    let on_terminal = std::io::stderr().is_terminal();
    let mut progress = |p: task::Progress| {
        if !on_terminal || began.elapsed() < Duration::from_millis(500) {
            return;
        }
        let pb = bar.get_or_insert_with(|| {
            let pb = ProgressBar::new(p.pairs_hint.unwrap_or(0));
            pb.set_style(
                ProgressStyle::with_template(
                    "learning [{bar:40}] {pos}/{len} pairs tried, {msg} ({elapsed})",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            pb
        });
        bar_update(pb, &p);
    };
    let result = task::solve_with_progress(&spec, &options, &mut progress);
    if let Some(pb) = bar {
        pb.finish_and_clear();
    }
    let solution = result.context("learning failed")?;
    report_hanoi(&args, &spec, &options, &solution)
}

/// The learning options the arguments give.
pub(crate) fn options_of(args: &Args) -> LearnOptions {
    let defaults = LearnOptions::default();
    let any_epsilon =
        args.epsilon.is_some() || args.epsilon_end.is_some() || args.epsilon_decay.is_some();
    let exploration = match args.exploration {
        Some(ExplorationArg::UntriedFirst) => Exploration::UntriedFirst,
        Some(ExplorationArg::LeastTried) => Exploration::LeastTried,
        Some(ExplorationArg::EpsilonGreedy) => Exploration::EpsilonGreedy,
        None if any_epsilon => Exploration::EpsilonGreedy,
        None => defaults.exploration,
    };
    LearnOptions {
        gamma: args.gamma,
        alpha: args.alpha,
        exploration,
        epsilon: EpsilonSchedule {
            start: args.epsilon.unwrap_or(defaults.epsilon.start),
            end: args.epsilon_end.unwrap_or(defaults.epsilon.end),
            decay: args.epsilon_decay.unwrap_or(defaults.epsilon.decay),
        },
        stop: args.stop,
        max_steps: args.max_steps,
        seed: args.seed,
        post_optimisation: match args.post {
            PostArg::Fast => PostOptimisation::Fast,
            PostArg::Listing1 => PostOptimisation::Listing1,
        },
        scale: args.scale,
    }
}

fn report_hanoi(
    args: &Args,
    spec: &HanoiSpec,
    options: &LearnOptions,
    solution: &task::Solution,
) -> anyhow::Result<ExitCode> {
    let mut out = String::new();
    if args.json {
        let show_q = match args.q_matrix {
            QMatrixArg::Auto => spec.discs <= 6,
            QMatrixArg::Always => true,
            QMatrixArg::Never => false,
        };
        let q_matrix = show_q.then(|| {
            solution
                .agent
                .states()
                .iter()
                .enumerate()
                .map(|(r, s)| QRow {
                    state: s.bars(spec.discs),
                    q: solution
                        .optimised_q
                        .row(r)
                        .iter()
                        .map(|&v| v.is_finite().then_some(v))
                        .collect(),
                })
                .collect()
        });
        let report = Report {
            discs: spec.discs,
            start_bar: spec.start_bar,
            goal_bar: spec.goal_bar,
            figures: LearnFigures::new(options, &solution.learning),
            learned_moves: solution.learned_moves().as_deref().map(pairs),
            learned_rollout_error: solution.learned.as_ref().err().map(|e| e.to_string()),
            optimised_moves: pairs(&solution.optimised_moves()),
            optimal_moves: spec.optimal_moves(),
            program: &solution.program,
            q_matrix,
        };
        out.push_str(&serde_json::to_string(&report)?);
        out.push('\n');
    } else {
        let l = &solution.learning;
        writeln!(
            out,
            "tamp learn: {} discs, bar {} -> bar {}, gamma {}, alpha {}, seed {}",
            spec.discs, spec.start_bar, spec.goal_bar, options.gamma, options.alpha, options.seed
        )?;
        learning_lines(&mut out, l, &solution.post)?;
        let optimised = solution.optimised_moves();
        let before = match &solution.learned {
            Ok(sequence) => format!("{} learned", sequence.len() - 1),
            Err(e) => format!(
                "the learned policy gives no plan ({e}; its values had not spread back to the start)"
            ),
        };
        writeln!(
            out,
            "moves: {before}; {} after post-optimisation (optimal: {})",
            optimised.len(),
            spec.optimal_moves()
        )?;
        if optimised.len() <= 63 {
            let text: Vec<String> = optimised
                .iter()
                .map(|m| format!("{}->{}", m.from, m.to))
                .collect();
            writeln!(out, "plan: {}", text.join(" "))?;
        }
    }
    write_out(&out)
}

/// Writes `out` to standard output (a closed pipe is not an error).
pub(crate) fn write_out(out: &str) -> anyhow::Result<ExitCode> {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(out.as_bytes())
        .and_then(|_| stdout.flush())
    {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        other => other.context("cannot write to standard output")?,
    }
    Ok(ExitCode::SUCCESS)
}

fn bar_update(pb: &ProgressBar, p: &task::Progress) {
    if pb.length() == Some(0) {
        pb.set_length(p.tried_pairs.max(1));
    }
    pb.set_position(p.tried_pairs);
    pb.set_message(format!(
        "{} states, {} episodes, {} steps",
        p.states, p.episodes, p.steps
    ));
}

/// The settings and figures of a learning, as both JSON reports of `tamp learn` give them (in
/// this order, between the task and the moves).
#[derive(Serialize)]
pub(crate) struct LearnFigures {
    gamma: f64,
    alpha: f64,
    seed: u64,
    status: task::LearnStatus,
    states: usize,
    episodes: u64,
    steps: u64,
    tried_pairs: u64,
}

impl LearnFigures {
    /// The figures of learning `l` with `options`.
    pub(crate) fn new(options: &LearnOptions, l: &task::LearnReport) -> Self {
        Self {
            gamma: options.gamma,
            alpha: options.alpha,
            seed: options.seed,
            status: l.status,
            states: l.states,
            episodes: l.episodes,
            steps: l.steps,
            tried_pairs: l.tried_pairs,
        }
    }
}

/// The two lines every text report of `tamp learn` gives: the learning and the
/// post-optimisation.
pub(crate) fn learning_lines(
    out: &mut String,
    l: &task::LearnReport,
    post: &task::PostReport,
) -> std::fmt::Result {
    writeln!(
        out,
        "learning: {} states, {} episodes, {} steps, {} pairs tried ({:?}) in {}",
        l.states,
        l.episodes,
        l.steps,
        l.tried_pairs,
        l.status,
        seconds(l.seconds)
    )?;
    writeln!(
        out,
        "post-optimisation ({:?}): {}",
        post.method,
        seconds(post.seconds)
    )
}

pub(crate) fn seconds(s: f64) -> String {
    if s < 1.0 {
        format!("{:.3} ms", s * 1e3)
    } else {
        format!("{s:.3} s")
    }
}

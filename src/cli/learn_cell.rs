//! `tamp learn --cell FILE`: learn a stacking cell's task (its places, parts and [task]) by
//! the same Q-learning and post-optimisation, and print the plan by the names of its parts and
//! places.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::Context;
use planner::cell::Cell;
use serde::Serialize;
use task::stacking::{breadth_first, Search};
use task::LearnOptions;

use super::learn::{learning_lines, write_out, Args, LearnFigures};

/// Arrangements searched at most for the fewest moves printed next to the plan.
const SEARCH_LIMIT: usize = 2_000_000;

/// One move of the plan, by name.
#[derive(Serialize)]
struct NamedMove<'a> {
    part: &'a str,
    from: &'a str,
    to: &'a str,
}

#[derive(Serialize)]
struct Report<'a> {
    places: &'a [String],
    parts: &'a [String],
    #[serde(flatten)]
    figures: LearnFigures,
    learned_moves: Option<usize>,
    optimised_moves: Vec<NamedMove<'a>>,
    /// The fewest moves by breadth-first search (none when the graph is too large to search).
    optimal_moves: Option<usize>,
    program: &'a task::stacking::StackProgram,
}

/// Runs `tamp learn --cell`.
pub(crate) fn run(args: &Args, options: &LearnOptions) -> anyhow::Result<ExitCode> {
    let path = args.cell.as_deref().context("no cell given")?;
    let cell = Cell::load(path).with_context(|| format!("bad cell {}", path.display()))?;
    let spec = cell.stacking_task().with_context(|| {
        format!(
            "{} is a Hanoi cell (no [[places]], [[parts]] and [task]): learn it with --discs",
            path.display()
        )
    })?;
    options.validate().context("bad learning options")?;
    let solution = task::stacking::solve(&spec, options).context("learning failed")?;
    let optimal = match breadth_first(&mut solution.env.clone(), SEARCH_LIMIT) {
        Search::Found { actions, .. } => Some(actions.len()),
        _ => None,
    };
    let program = &solution.program;
    let named: Vec<NamedMove> = solution
        .moves
        .iter()
        .map(|m| NamedMove {
            part: &program.parts[m.part],
            from: &program.places[m.from],
            to: &program.places[m.to],
        })
        .collect();
    let l = &solution.learned.learning;
    let learned = solution
        .learned
        .learned
        .as_ref()
        .ok()
        .map(|s| s.len().saturating_sub(1));
    let mut out = String::new();
    if args.json {
        let report = Report {
            places: &program.places,
            parts: &program.parts,
            figures: LearnFigures::new(options, l),
            learned_moves: learned,
            optimised_moves: named,
            optimal_moves: optimal,
            program,
        };
        out.push_str(&serde_json::to_string(&report)?);
        out.push('\n');
    } else {
        writeln!(
            out,
            "tamp learn: {} parts on {} places ({}), gamma {}, alpha {}, seed {}",
            program.parts.len(),
            program.places.len(),
            path.display(),
            options.gamma,
            options.alpha,
            options.seed
        )?;
        learning_lines(&mut out, l, &solution.learned.post)?;
        let fewest = optimal.map_or("not searched: too many arrangements".to_owned(), |n| {
            n.to_string()
        });
        let before = learned.map_or("no plan from the learned policy".to_owned(), |n| {
            format!("{n} learned")
        });
        writeln!(
            out,
            "moves: {before}; {} after post-optimisation (fewest by breadth-first search: {fewest})",
            named.len()
        )?;
        if named.len() <= 63 {
            let text: Vec<String> = named
                .iter()
                .map(|m| format!("{} {}->{}", m.part, m.from, m.to))
                .collect();
            writeln!(out, "plan: {}", text.join(", "))?;
        }
    }
    write_out(&out)
}

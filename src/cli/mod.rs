//! Argument parsing: one module per subcommand, each with its `Args` and its `run`.

// The doc comments of the arguments are the `--help` texts: they keep units plain, `[m]`,
// which rustdoc would take for links.
#![allow(rustdoc::broken_intra_doc_links)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod completions;
#[macro_use]
pub mod output;
pub mod fk;
pub mod ik;
pub mod learn;
mod learn_cell;
pub mod limit_args;
pub mod modes;
pub mod plan;
pub mod reach;
pub mod report;
pub mod retime;
pub mod robot_args;
pub mod rsi;

/// Task-and-motion planning for industrial joint-arm robots.
#[derive(Debug, Parser)]
#[command(name = "tamp", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands of `tamp`.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Learn the Towers of Hanoi by Q-learning and post-optimise the plan.
    Learn(learn::Args),
    /// Forward kinematics: the TCP pose of joint values.
    Fk(fk::Args),
    /// Inverse kinematics: every joint solution of a TCP pose.
    Ik(ik::Args),
    /// Plan the task in a cell: a validated timed trajectory and a KUKA program.
    Plan(plan::Args),
    /// Time a list of joint waypoints within the robot's limits.
    Retime(retime::Args),
    /// Check that the robot reaches every pose the task needs in a layout, or map where a bar
    /// may stand (`--sweep`). Exit code 0: workable, 1: not workable, 2: bad input.
    Reach(reach::Args),
    /// Write the HTML report of a planned trajectory (`trajectory.json`).
    Report(report::Args),
    /// Print a shell completion script: `tamp completions bash > /etc/bash_completion.d/tamp`.
    Completions(completions::Args),
    /// Stream a planned trajectory (`trajectory.json`) to a KUKA controller over Ethernet RSI.
    /// Exit code 0: every sample streamed, 1: the stream ended early, 2: refused.
    Rsi(rsi::Args),
}

impl Cli {
    /// The subcommand was asked for JSON output (`--json`): failures are printed as JSON too.
    pub fn json(&self) -> bool {
        match &self.command {
            Command::Learn(a) => a.json,
            Command::Fk(a) => a.json,
            Command::Ik(a) => a.json,
            Command::Plan(a) => a.json,
            Command::Retime(a) => a.json,
            Command::Reach(a) => a.json,
            Command::Report(_) => false,
            Command::Rsi(a) => a.json,
            Command::Completions(_) => false,
        }
    }
}

/// Runs one subcommand and returns the process exit code.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Learn(args) => learn::run(args),
        Command::Fk(args) => fk::run(args),
        Command::Ik(args) => ik::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Retime(args) => retime::run(args),
        Command::Reach(args) => reach::run(args),
        Command::Report(args) => report::run(args),
        Command::Completions(args) => completions::run(args),
        Command::Rsi(args) => rsi::run(args),
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory as _;

    #[test]
    fn every_help_text_is_plain_without_rustdoc_escapes() {
        let mut cli = super::Cli::command();
        cli.build();
        let mut checked = 0;
        for sub in cli.get_subcommands_mut() {
            let long = sub.render_long_help().to_string();
            let short = sub.render_help().to_string();
            for text in [&long, &short] {
                assert!(
                    !text.contains("\\[") && !text.contains("\\]"),
                    "tamp {} --help:\n{text}",
                    sub.get_name()
                );
            }
            checked += 1;
        }
        assert!(checked >= 9, "{checked} subcommands");
        // the modes are value enums: clap lists them
        let plan = cli.find_subcommand_mut("plan").unwrap();
        let help = plan.render_help().to_string();
        assert!(help.contains("possible values: blended, stops"), "{help}");
        assert!(help.contains("possible values: rules, motion"), "{help}");
    }
}

//! Argument parsing: one module per subcommand, each with its `Args` and its `run`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod plan;
pub mod reach;
pub mod report;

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
    /// Plan a cell: learned task, validated timed trajectory, KUKA program.
    Plan(plan::Args),
    /// Check that the robot reaches every pose the task needs in a layout, or map where a bar
    /// may stand (`--sweep`). Exit code 0: workable, 1: not workable, 2: bad input.
    Reach(reach::Args),
    /// Write the HTML report of a planned trajectory (`trajectory.json`).
    Report(report::Args),
}

/// Runs one subcommand and returns the process exit code.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Plan(args) => plan::run(args),
        Command::Reach(args) => reach::run(args),
        Command::Report(args) => report::run(args),
    }
}

//! Argument parsing: one module per subcommand, each with its `Args` and its `run`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod retime;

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
    /// Time a list of joint waypoints within the robot's limits.
    Retime(retime::Args),
}

/// Runs one subcommand and returns the process exit code.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Retime(args) => retime::run(args),
    }
}

//! `tamp completions bash|zsh|fish`: the shell completion script, on stdout.

use std::process::ExitCode;

use clap::CommandFactory as _;

/// Arguments of `tamp completions`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shell: `bash`, `zsh` or `fish`.
    #[arg(value_enum)]
    pub shell: ShellArg,
}

/// The shells tamp writes completions for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ShellArg {
    /// Bash.
    Bash,
    /// Zsh.
    Zsh,
    /// Fish.
    Fish,
}

/// Prints the completion script of `shell`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let shell = match args.shell {
        ShellArg::Bash => clap_complete::Shell::Bash,
        ShellArg::Zsh => clap_complete::Shell::Zsh,
        ShellArg::Fish => clap_complete::Shell::Fish,
    };
    let mut command = super::Cli::command();
    clap_complete::generate(shell, &mut command, "tamp", &mut std::io::stdout());
    Ok(ExitCode::SUCCESS)
}

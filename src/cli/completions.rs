//! `tamp completions bash|zsh|fish`: the shell completion script, on stdout.

use std::process::ExitCode;

use clap::CommandFactory as _;

/// Arguments of `tamp completions`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shell: `bash`, `zsh` or `fish`.
    #[arg(value_parser = ["bash", "zsh", "fish"])]
    pub shell: String,
}

/// Prints the completion script of `shell`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let shell = match args.shell.as_str() {
        "zsh" => clap_complete::Shell::Zsh,
        "fish" => clap_complete::Shell::Fish,
        _ => clap_complete::Shell::Bash,
    };
    let mut command = super::Cli::command();
    clap_complete::generate(shell, &mut command, "tamp", &mut std::io::stdout());
    Ok(ExitCode::SUCCESS)
}

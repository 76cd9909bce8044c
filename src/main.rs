//! The `tamp` command-line program: parses arguments, calls the libraries, prints.
//!
//! Every error is printed with its whole chain and exits with code 2 (bad input or an
//! impossible request); commands that give a verdict (such as `reach`) choose 0 or 1 themselves.

use std::process::ExitCode;

use clap::Parser;

mod cli;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}

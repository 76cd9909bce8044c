//! The `tamp` command-line program: parses arguments, calls the libraries, prints.
//!
//! Every error is printed with its whole chain and exits with code 2 (bad input or an
//! impossible request); commands that give a verdict (such as `reach`) choose 0 or 1 themselves.

use std::process::ExitCode;

use clap::Parser;

mod cli;

fn main() -> ExitCode {
    default_sigpipe();
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}

/// A closed pipe on standard output (`tamp plan --json | head`) ends the program quietly, as
/// it does other command-line tools, instead of a panic in `println!`.
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: called first in `main`, before any other thread exists; `SIG_DFL` is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Elsewhere a closed pipe is a write error, which `println!` reports as a panic.
#[cfg(not(unix))]
fn default_sigpipe() {}

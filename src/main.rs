//! The `tamp` command-line program: parses arguments, calls the libraries, prints.
//!
//! Exit codes, the same for every subcommand: 0 done, 1 infeasible (a layout or a move the
//! robot cannot do, a pose out of reach), 2 bad input or usage, or an output that cannot be
//! written. The kind comes from the error itself ([`planner::failure::classify`]). With
//! `--json`, a failure also prints one JSON object on standard output: `error` (the message),
//! `kind` (`infeasible`, `input`, `usage`, `output`) and the error's structured fields.

use std::io::Write as _;
use std::process::ExitCode;

use clap::Parser;
use planner::failure::{self, Kind};

mod cli;

/// The longest piece of an error message echoed (a user's string can be 100 MB long).
const MAX_MESSAGE_PART: usize = 400;

fn main() -> ExitCode {
    default_sigpipe();
    let args = match cli::Cli::try_parse() {
        Ok(args) => args,
        Err(e) => return usage(&e),
    };
    let json = args.json();
    match cli::run(args) {
        Ok(code) => code,
        Err(err) => {
            let (kind, fields) = failure::classify(err.as_ref());
            let message: Vec<String> = err
                .chain()
                .map(|e| failure::cut(&e.to_string(), MAX_MESSAGE_PART))
                .collect();
            fail(kind, &message.join(": "), fields, json)
        }
    }
}

/// A command line clap refuses (or `--help`, `--version`, which are no failure).
fn usage(e: &clap::Error) -> ExitCode {
    if e.exit_code() == 0 {
        return match e.print() {
            Ok(()) => ExitCode::SUCCESS,
            Err(_) => ExitCode::from(Kind::Output.exit_code()),
        };
    }
    let json = std::env::args_os().skip(1).any(|a| a == "--json");
    let text = e.render().to_string();
    let first = text.lines().next().unwrap_or("bad usage");
    let message = failure::cut(first.trim_start_matches("error: "), MAX_MESSAGE_PART);
    if json {
        print_json(Kind::Usage, &message, serde_json::Map::new());
    }
    let _ = e.print();
    ExitCode::from(Kind::Usage.exit_code())
}

/// Prints a failure (stderr, and stdout as JSON with `--json`) and gives its exit code.
fn fail(
    kind: Kind,
    message: &str,
    fields: serde_json::Map<String, serde_json::Value>,
    json: bool,
) -> ExitCode {
    let _ = writeln!(std::io::stderr(), "error: {message}");
    if json {
        print_json(kind, message, fields);
    }
    ExitCode::from(kind.exit_code())
}

/// One JSON object on standard output: `error`, `kind`, then the fields (a write error here has
/// nowhere left to go).
fn print_json(kind: Kind, message: &str, fields: serde_json::Map<String, serde_json::Value>) {
    let mut object = serde_json::Map::new();
    object.insert("error".into(), message.into());
    object.insert("kind".into(), kind.name().into());
    for (k, v) in fields {
        object.entry(k).or_insert(v);
    }
    let mut stdout = std::io::stdout().lock();
    let _ = writeln!(stdout, "{}", serde_json::Value::Object(object));
    let _ = stdout.flush();
}

/// A closed pipe on standard output (`tamp plan --json | head`) ends the program quietly, as
/// it does other command-line tools, instead of a panic in `println!`. A full or closed
/// standard output (`> /dev/full`, `>&-`) is an output failure: exit code 2 and a message.
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: called first in `main`, before any other thread exists; `SIG_DFL` is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Elsewhere a closed pipe is a write error, reported as an output failure.
#[cfg(not(unix))]
fn default_sigpipe() {}

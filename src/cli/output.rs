//! Standard output that reports a failed write (a full disk, a closed descriptor) as an error
//! (exit code 2 and a message) instead of the panic of `println!`.
//!
//! A command collects what it prints in an [`Out`] with [`outln!`] and writes it at the end
//! with [`Out::finish`]. A pipe closed by its reader ends the program quietly (SIGPIPE, see
//! `main`).

use std::fmt;
use std::io::Write as _;

use planner::failure::{Failure, Kind};

/// Text for standard output, written at the end.
#[derive(Debug, Default)]
pub struct Out {
    buf: String,
}

/// Appends one line to an [`Out`]: `outln!(out)`, `outln!(out, "{x}")`.
macro_rules! outln {
    ($out:expr) => {
        $out.line(format_args!(""))
    };
    ($out:expr, $($arg:tt)*) => {
        $out.line(format_args!($($arg)*))
    };
}

impl Out {
    /// An empty output.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends `args` and a newline.
    pub fn line(&mut self, args: fmt::Arguments<'_>) {
        let _ = fmt::Write::write_fmt(&mut self.buf, args);
        self.buf.push('\n');
    }

    /// Writes everything to standard output and flushes it.
    ///
    /// # Errors
    /// An output failure (exit code 2) naming the OS error when standard output cannot be
    /// written.
    pub fn finish(self) -> anyhow::Result<()> {
        write_stdout(self.buf.as_bytes())
    }
}

/// Writes `bytes` to standard output and flushes it; a failure is an output failure.
pub fn write_stdout(bytes: &[u8]) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(bytes)
        .and_then(|()| stdout.flush())
        .map_err(|e| {
            Failure {
                kind: Kind::Output,
                message: format!("cannot write to standard output: {e}"),
            }
            .into()
        })
}

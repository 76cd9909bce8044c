//! The command line: NUL-separated arguments parsed as `tamp` parses them (src/cli, included).
//! Parsing only: what a parsed command does is fuzzed through its input files.
#![no_main]

#[allow(dead_code, unused_imports)]
#[path = "../../src/cli/mod.rs"]
mod cli;

use clap::Parser;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let args = std::iter::once(&b"tamp"[..]).chain(data.split(|b| *b == 0));
    let args: Vec<std::ffi::OsString> = args
        .map(|a| String::from_utf8_lossy(a).into_owned().into())
        .collect();
    let _ = cli::Cli::try_parse_from(args);
});

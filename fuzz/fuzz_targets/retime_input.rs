//! `tamp retime`'s input file, run through the binary's own code (src/cli, included): the
//! command's parsing, checks, timing and output JSON of the file's text
//! (`cli::retime::retime_text`, what `tamp retime` runs between reading its input and writing
//! its output; the file handling is the same for every command and tested end to end).
#![no_main]

#[allow(dead_code, unused_imports)]
#[path = "../../src/cli/mod.rs"]
mod cli;

use std::sync::OnceLock;

use clap::Parser;

static ARGS: OnceLock<cli::retime::Args> = OnceLock::new();

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let args = ARGS.get_or_init(|| {
        match cli::Cli::try_parse_from(["tamp", "retime", "in.json", "-o", "out.json"]) {
            Ok(cli::Cli {
                command: cli::Command::Retime(args),
            }) => args,
            _ => panic!("fixed arguments parse"),
        }
    });
    let _ = cli::retime::retime_text(args, text);
});

//! `tamp retime`'s input file, run through the binary's own code (src/cli, included): the
//! command reads it, times it and writes its output in a scratch folder.
#![no_main]

#[allow(dead_code, unused_imports)]
#[path = "../../src/cli/mod.rs"]
mod cli;

use clap::Parser;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let dir = tempfile::tempdir().expect("scratch folder");
    let input = dir.path().join("in.json");
    std::fs::write(&input, data).expect("write the input");
    let out = dir.path().join("out.json");
    let args = cli::Cli::try_parse_from([
        "tamp".as_ref(),
        "retime".as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ])
    .expect("fixed arguments parse");
    let _ = cli::run(args);
});

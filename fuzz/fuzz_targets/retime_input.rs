//! `tamp retime`'s input file, read by the binary's own code (src/cli, included): the
//! command's parsing and checks of the file's text (`cli::retime::read_text`), then the
//! timing's own range checks and work budgets, everything `retime_checked` refuses before its
//! work. The timing itself is not run per input (about 150 inputs/s where it is: whole
//! jerk-limited timings); the property tests of `motion/tests/retime_props.rs` and the tests of
//! `tests/retime.rs` cover it.
#![no_main]

#[allow(dead_code, unused_imports)]
#[path = "../../src/cli/mod.rs"]
mod cli;

use std::sync::OnceLock;

use clap::Parser;
use motion::timing::budget;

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
    let Ok(r) = cli::retime::read_text(args, text) else {
        return;
    };
    let o = &r.options;
    let _ = budget::check_ranges(&r.limits, o.limit_jerk, o.period)
        .and_then(|()| r.path.check(&r.limits))
        .and_then(|()| {
            budget::check_grid(
                &r.path,
                o.path_step,
                o.min_per_waypoint,
                &o.budget,
                o.limit_jerk,
            )
        })
        .and_then(|_| {
            let least = budget::duration_lower_bound(&r.path, &r.limits);
            budget::check_samples(least, o.period, &o.budget, "the shortest possible duration")
        });
});

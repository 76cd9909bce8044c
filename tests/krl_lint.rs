//! The independent KRL checker: `krllint` (PyPI, 0.1.8, a KRL style and syntax checker) on
//! the programs `tamp plan` writes for the default cell (3 discs), 8 thinner discs and 12
//! discs; and each module within the line limit, every name within 24 characters.
//!
//! The test needs krllint, so a plain `cargo test` lists it as ignored (never a silent pass):
//! `.ci/run` installs krllint into a virtual environment under `target/krllint-venv` and runs
//! it with `TAMP_KRLLINT` set: `cargo test --test krl_lint -- --ignored`. Without the tool
//! (`TAMP_KRLLINT` unset and no `target/krllint-venv`) the test fails.

use std::path::{Path, PathBuf};
use std::process::Command;

fn krllint() -> PathBuf {
    let path = match std::env::var_os("TAMP_KRLLINT") {
        Some(p) => PathBuf::from(p),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("target/krllint-venv/bin/krllint"),
    };
    let runs = Command::new(&path)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        runs,
        "krllint does not run at {}: run .ci/run (it installs it), or \
         `python3 -m venv target/krllint-venv && target/krllint-venv/bin/pip install krllint==0.1.8`, \
         or set TAMP_KRLLINT to it",
        path.display()
    );
    path
}

/// The KRL files of the plan of `cell` (TOML), written into `dir/name`: through the library,
/// as `tamp plan` makes them, without the trajectory files (1.6 GB for 12 discs).
fn krl_files(dir: &Path, cell: &str, name: &str) -> PathBuf {
    let cell = planner::cell::Cell::from_toml_str(cell).unwrap();
    let plan = planner::pipeline::plan(&cell, &planner::pipeline::PlanOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {}", planner::error_chain(&e)));
    let krl = planner::export::krl::from_plan(&plan.output)
        .unwrap_or_else(|e| panic!("{name}: {}", planner::error_chain(&e)));
    let out = dir.join(name);
    std::fs::create_dir(&out).unwrap();
    for (file, text) in &krl.files {
        std::fs::write(out.join(file), text).unwrap();
    }
    out
}

#[test]
#[ignore = "needs krllint: run by .ci/run"]
fn krllint_finds_nothing_in_the_programs_of_3_8_and_12_discs() {
    let lint = krllint();
    let root = tempfile::tempdir().unwrap();
    let cases = [
        ("three", ""),
        ("eight", "[discs]\ncount = 8\nthickness = 0.008\n"),
        ("twelve", "[discs]\ncount = 12\nthickness = 0.006\n"),
    ];
    for (name, cell) in cases {
        let out = krl_files(root.path(), cell, name);
        let run = Command::new(&lint).arg(&out).output().unwrap();
        let text = String::from_utf8_lossy(&run.stdout);
        assert!(run.status.success(), "{name}: krllint failed: {text}");
        for line in [
            "0 violated conventions",
            "0 found warnings",
            "0 found errors",
            "0 fatal errors",
        ] {
            assert!(text.contains(line), "{name}: {text}");
        }
        // each module within the line limit, every name within 24 characters
        let mut modules = 0;
        for entry in std::fs::read_dir(&out).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "src") {
                let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
                assert!(stem.len() <= 24, "{stem}");
                let src = std::fs::read_to_string(&path).unwrap();
                let motions = src
                    .lines()
                    .filter(|l| {
                        ["PTP XP", "LIN XP", "PTP XL"]
                            .iter()
                            .any(|m| l.starts_with(m))
                    })
                    .count();
                assert!(motions <= 1400, "{stem}: {motions}");
                modules += usize::from(stem.contains("_M"));
            }
        }
        // 12 discs: 4,095 moves, some 24,000 motions, in modules of at most 1,400
        let least = if name == "twelve" { 17 } else { 1 };
        assert!(modules >= least, "{name}: {modules} modules");
    }
}

//! The independent KRL checker: `krllint` (PyPI, 0.1.8, a KRL style and syntax checker) on
//! the programs `tamp plan` writes for the default cell (3 discs) and 8 thinner discs (12 discs:
//! not yet, its plan and KRL check take minutes in the test profile).
//!
//! `.ci/run` installs krllint into a virtual environment under `target/krllint-venv` and sets
//! `TAMP_KRLLINT` to it. Without the tool this test FAILS (a plain `cargo test` never skips it
//! silently); `TAMP_SKIP_KRLLINT=1` skips it explicitly.

use std::path::{Path, PathBuf};
use std::process::Command;

fn krllint() -> Option<PathBuf> {
    let path = match std::env::var_os("TAMP_KRLLINT") {
        Some(p) => PathBuf::from(p),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("target/krllint-venv/bin/krllint"),
    };
    if path.is_file() {
        return Some(path);
    }
    if std::env::var("TAMP_SKIP_KRLLINT").as_deref() == Ok("1") {
        eprintln!("krllint test skipped: TAMP_SKIP_KRLLINT=1");
        return None;
    }
    panic!(
        "krllint not found at {}: run .ci/run (it installs it), or \
         `python3 -m venv target/krllint-venv && target/krllint-venv/bin/pip install krllint==0.1.8`, \
         or set TAMP_SKIP_KRLLINT=1 to skip this test explicitly",
        path.display()
    );
}

fn plan(dir: &Path, cell: Option<&str>, name: &str) -> PathBuf {
    let out = dir.join(name);
    let mut args = vec!["plan", "-q", "-o", out.to_str().unwrap()];
    let path = dir.join(format!("{name}.toml"));
    if let Some(text) = cell {
        std::fs::write(&path, text).unwrap();
        args.extend(["--cell", path.to_str().unwrap()]);
    }
    let run = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(&args)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    out
}

#[test]
fn krllint_finds_nothing_in_the_programs_of_3_and_8_discs() {
    let Some(lint) = krllint() else { return };
    let root = tempfile::tempdir().unwrap();
    let cases = [
        ("three", None),
        ("eight", Some("[discs]\ncount = 8\nthickness = 0.008\n")),
    ];
    for (name, cell) in cases {
        let out = plan(root.path(), cell, name);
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
                    .filter(|l| l.starts_with("PTP XP") || l.starts_with("LIN XP"))
                    .count();
                assert!(motions <= 1400, "{stem}: {motions}");
                modules += usize::from(stem.contains("_M"));
            }
        }
        assert!(modules >= 1, "{name}");
    }
}

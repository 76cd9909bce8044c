//! `tamp reach --sweep … --shard K/N` and `tamp reach --merge PART.csv…` end to end: the merge
//! of N shards (given in any order) writes the CSV and both maps byte for byte as the sweep
//! done whole; bad shards, a missing part and parts of another sweep exit 2 naming the problem
//! and write nothing.

use std::path::Path;
use std::process::{Command, Output};

fn tamp(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run tamp")
}

fn ok(out: &Output) -> String {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

const GRID: &str = "x=0.35:1.15:0.2,y=-0.1:0.1:0.1";

#[test]
fn merged_shards_are_byte_identical_to_the_whole_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let whole = [
        "reach",
        "--sweep",
        GRID,
        "--cycle-time",
        "--svg",
        "whole.svg",
        "--csv",
        "whole.csv",
        "--cycle-svg",
        "whole-cycle.svg",
    ];
    ok(&tamp(d, &whole));
    let csv = String::from_utf8(read(d, "whole.csv")).unwrap();
    assert!(
        csv.contains(",1,") && csv.contains(",0,"),
        "both outcomes: {csv}"
    );
    for n in [1u32, 3, 4] {
        let mut parts = Vec::new();
        for k in (1..=n).rev() {
            let shard = format!("{k}/{n}");
            let stdout = ok(&tamp(
                d,
                &["reach", "--sweep", GRID, "--cycle-time", "--shard", &shard],
            ));
            let name = format!("reach-sweep.part-{k}-of-{n}.csv");
            assert!(
                stdout.contains(&format!("shard {k}/{n}: checked")),
                "{stdout}"
            );
            assert!(stdout.contains(&name), "{stdout}");
            parts.push(name);
        }
        let mut args = vec![
            "reach",
            "--svg",
            "m.svg",
            "--csv",
            "m.csv",
            "--cycle-svg",
            "m-cycle.svg",
            "--merge",
        ];
        args.extend(parts.iter().map(String::as_str));
        let stdout = ok(&tamp(d, &args));
        assert!(
            stdout.contains(&format!("merged {n} parts: 15 layouts (5 × 3)")),
            "{stdout}"
        );
        for (merged, whole) in [
            ("m.csv", "whole.csv"),
            ("m.svg", "whole.svg"),
            ("m-cycle.svg", "whole-cycle.svg"),
        ] {
            assert!(
                read(d, merged) == read(d, whole),
                "{n} shards: {merged} differs from {whole}"
            );
        }
        for p in &parts {
            std::fs::remove_file(d.join(p)).unwrap();
        }
    }
}

#[test]
fn bad_shards_and_incomplete_merges_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = "x=0.45:0.55:0.1,y=0:0:1";
    ok(&tamp(d, &["reach", "--sweep", grid, "--shard", "1/2"]));
    ok(&tamp(
        d,
        &[
            "reach", "--sweep", grid, "--shard", "2/2", "--csv", "two.csv",
        ],
    ));
    ok(&tamp(
        d,
        &[
            "reach",
            "--sweep",
            grid,
            "--bar",
            "1",
            "--shard",
            "2/2",
            "--csv",
            "other.csv",
        ],
    ));
    let cases: [(&[&str], &str); 6] = [
        (
            &["reach", "--sweep", grid, "--shard", "3/2"],
            "cannot read the shard `3/2`: expected K/N with 1 ≤ K ≤ N",
        ),
        (
            &["reach", "--sweep", grid, "--shard", "1/2", "--svg", "x.svg"],
            "a shard writes no map",
        ),
        (
            &["reach", "--merge", "reach-sweep.part-1-of-2.csv"],
            "part 2/2 is missing (1 of 2 given)",
        ),
        (
            &[
                "reach",
                "--merge",
                "reach-sweep.part-1-of-2.csv",
                "other.csv",
            ],
            "is of another sweep",
        ),
        (
            &["reach", "--merge", "two.csv", "two.csv"],
            "part 2/2 is given twice",
        ),
        (
            &["reach", "--merge", "nope.csv"],
            "cannot read the part file nope.csv",
        ),
    ];
    for (args, want) in cases {
        let out = tamp(d, args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_ne!(out.status.code(), Some(0), "{args:?}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    assert!(!d.join("reach-sweep.svg").exists() && !d.join("x.svg").exists());
    assert!(!d.join("reach-sweep.csv").exists());
    // and the good pair merges
    ok(&tamp(
        d,
        &["reach", "--merge", "two.csv", "reach-sweep.part-1-of-2.csv"],
    ));
    let csv = String::from_utf8(read(d, "reach-sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
}

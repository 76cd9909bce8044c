//! End to end: outputs never destroy data. `tamp plan -o DIR` replaces only an empty folder or
//! one tamp wrote, refuses the working directory, a folder holding an input, a file, a parent
//! that cannot be written, before any work; a killed run leaves the old folder or the new one;
//! two runs on one folder do not interleave; single output files are never an input or another
//! output; a full standard output is an error, never a panic; two runs give the same bytes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn tamp_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run tamp")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

const PLAN_FILES: [&str; 7] = [
    ".tamp-manifest",
    "HANOI.dat",
    "HANOI.src",
    "HANOI_M01.dat",
    "HANOI_M01.src",
    "trajectory.csv",
    "trajectory.json",
];

/// The discs of a complete plan folder: every file there, the JSON whole, the CSV's rows as
/// many as the samples.
fn complete_plan(dir: &Path) -> u64 {
    assert_eq!(names(dir), PLAN_FILES, "{}", dir.display());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trajectory.json")).unwrap())
            .expect("trajectory.json whole");
    let samples = json["summary"]["samples"].as_u64().unwrap();
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().count() as u64, samples + 1, "csv rows");
    for program in ["HANOI.src", "HANOI_M01.src"] {
        assert!(std::fs::read_to_string(dir.join(program))
            .unwrap()
            .ends_with("\nEND\n"));
    }
    json["summary"]["discs"].as_u64().unwrap()
}

#[test]
fn a_users_folder_the_working_directory_and_the_input_cell_are_kept() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    // a user's folder
    std::fs::create_dir_all(r.join("victim/src")).unwrap();
    std::fs::write(r.join("victim/notes.txt"), "mine").unwrap();
    std::fs::write(r.join("victim/src/main.rs"), "fn main() {}").unwrap();
    let out = tamp_in(r, &["plan", "--discs", "1", "-q", "-o", "victim"]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("output folder victim") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(names(&r.join("victim")), ["notes.txt", "src"]);
    // the working directory, given three ways, and its parent
    let work = r.join("work");
    std::fs::create_dir(&work).unwrap();
    std::fs::write(work.join("project.txt"), "x").unwrap();
    let abs = work.to_str().unwrap().to_owned();
    for target in [".", abs.as_str(), "..", "../work"] {
        for force in [false, true] {
            let mut args = vec!["plan", "--discs", "1", "-q", "-o", target];
            if force {
                args.push("--force");
            }
            let out = tamp_in(&work, &args);
            assert_eq!(out.status.code(), Some(2), "{target}");
            assert!(
                text(&out.stderr).contains("working directory"),
                "{target}: {}",
                text(&out.stderr)
            );
        }
    }
    assert_eq!(names(&work), ["project.txt"]);
    // a folder holding the input cell
    std::fs::create_dir(r.join("mycell")).unwrap();
    std::fs::write(r.join("mycell/cell.toml"), "[discs]\ncount = 1\n").unwrap();
    let out = tamp_in(
        r,
        &[
            "plan",
            "--cell",
            "mycell/cell.toml",
            "-q",
            "--force",
            "-o",
            "mycell",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("holds the input mycell/cell.toml"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(names(&r.join("mycell")), ["cell.toml"]);
    assert_eq!(
        names(r),
        ["mycell", "victim", "work"],
        "nothing else written"
    );
}

#[test]
fn a_file_a_missing_or_read_only_parent_is_refused_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    std::fs::write(r.join("file"), "data").unwrap();
    let read_only = if cfg!(target_os = "linux") {
        // even root cannot create a folder in /proc
        "/proc/tamp-output".to_owned()
    } else {
        let ro = r.join("ro");
        std::fs::create_dir(&ro).unwrap();
        let mut p = std::fs::metadata(&ro).unwrap().permissions();
        p.set_readonly(true);
        std::fs::set_permissions(&ro, p).unwrap();
        ro.join("out").to_str().unwrap().to_owned()
    };
    for (target, expect) in [
        ("file", "exists and is not a folder (a file)"),
        ("no/such/out", "its parent no/such does not exist"),
        (read_only.as_str(), "cannot write into its parent"),
    ] {
        let began = Instant::now();
        // 6 discs take seconds to plan: the refusal comes before
        let out = tamp_in(r, &["plan", "--discs", "6", "-q", "-o", target]);
        assert_eq!(out.status.code(), Some(2), "{target}");
        assert!(
            text(&out.stderr).contains(expect),
            "{target}: {}",
            text(&out.stderr)
        );
        assert!(
            began.elapsed() < Duration::from_secs(2),
            "{target}: planned first"
        );
    }
    assert_eq!(std::fs::read_to_string(r.join("file")).unwrap(), "data");
    assert!(!r.join("no").exists());
}

#[test]
fn tamps_own_folder_is_replaced_and_force_keeps_a_foreign_one_beside() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    for discs in ["1", "2"] {
        let out = tamp_in(r, &["plan", "--discs", discs, "-q", "-o", "out"]);
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    assert_eq!(complete_plan(&r.join("out")), 2);
    // a file tamp wrote and the user changed is not tamp's any more
    let src = r.join("out/HANOI.src");
    let edited = std::fs::read_to_string(&src).unwrap() + "; my edit\n";
    std::fs::write(&src, &edited).unwrap();
    let out = tamp_in(r, &["plan", "--discs", "1", "-q", "-o", "out"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("HANOI.src was changed"),
        "{}",
        text(&out.stderr)
    );
    let out = tamp_in(r, &["plan", "--discs", "1", "-q", "--force", "-o", "out"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("out.replaced-1"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(complete_plan(&r.join("out")), 1);
    assert_eq!(
        std::fs::read_to_string(r.join("out.replaced-1/HANOI.src")).unwrap(),
        edited
    );
    assert_eq!(names(r), ["out", "out.replaced-1"]);
}

/// Kills `tamp plan` of 6 discs over an old 2-disc folder: once as soon as its temporary
/// folder appears (mid-write), then at a few fixed times. The folder is always a complete old
/// or new plan, and the next run works and leaves no temporary folder.
#[test]
fn a_run_killed_at_any_moment_leaves_the_old_folder_or_the_new_and_blocks_nothing() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let out = tamp_in(r, &["plan", "--discs", "2", "-q", "-o", "out"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let mut seen = std::collections::BTreeSet::new();
    let temp_exists = || names(r).iter().any(|n| n.starts_with(".out.tamp-tmp-"));
    for kill_at in [None, Some(300), Some(1200), Some(2500)] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tamp"))
            .args(["plan", "--discs", "6", "-q", "-o", "out"])
            .current_dir(r)
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let began = Instant::now();
        loop {
            let due = match kill_at {
                None => temp_exists(),
                Some(ms) => began.elapsed() >= Duration::from_millis(ms),
            };
            if due || began.elapsed() > Duration::from_secs(60) {
                break;
            }
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        seen.insert(complete_plan(&r.join("out")));
    }
    assert!(seen.iter().all(|d| *d == 2 || *d == 6), "{seen:?}");
    // the next run works and removes what the killed ones left
    let out = tamp_in(r, &["plan", "--discs", "3", "-q", "-o", "out"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(complete_plan(&r.join("out")), 3);
    assert_eq!(names(r), ["out"], "temporary folders left");
}

#[test]
fn two_concurrent_runs_on_one_folder_do_not_interleave() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let spawn = |discs: &str| {
        Command::new(env!("CARGO_BIN_EXE_tamp"))
            .args(["plan", "--discs", discs, "-q", "-o", "out"])
            .current_dir(r)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    for _ in 0..3 {
        let (a, b) = (spawn("2"), spawn("3"));
        for c in [a, b] {
            let o = c.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", text(&o.stderr));
        }
        let discs = complete_plan(&r.join("out"));
        assert!(discs == 2 || discs == 3);
        assert_eq!(names(r), ["out"]);
    }
}

#[test]
fn a_single_output_file_is_never_an_input_or_another_output() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let out = tamp_in(r, &["plan", "--discs", "1", "-q", "-o", "out"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let trajectory = std::fs::read(r.join("out/trajectory.json")).unwrap();
    std::fs::write(r.join("cell.toml"), "[discs]\ncount = 1\n").unwrap();
    std::fs::write(
        r.join("in.json"),
        r#"{"waypoints": [[0,-1.57,1.57,0,0,0],[0.5,-1.2,1.3,0.2,0.4,0.1]]}"#,
    )
    .unwrap();
    let sweep = "x=0.5:0.5:1,y=0:0:1";
    let cases: [(&[&str], &str); 6] = [
        (
            &["report", "out/trajectory.json", "-o", "out/trajectory.json"],
            "is the input",
        ),
        (
            &["report", "out/trajectory.json", "-o", "out"],
            "is a folder",
        ),
        (&["retime", "in.json", "-o", "./in.json"], "is the input"),
        (
            &["reach", "cell.toml", "--sweep", sweep, "--csv", "cell.toml"],
            "is the input cell.toml",
        ),
        (
            &["reach", "--sweep", sweep, "--csv", "x", "--svg", "x"],
            "are the same file",
        ),
        (
            &[
                "reach",
                "--sweep",
                sweep,
                "--cycle-time",
                "--cycle-svg",
                "reach-sweep.csv",
            ],
            "are the same file",
        ),
    ];
    for (args, expect) in cases {
        let out = tamp_in(r, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            text(&out.stderr).contains(expect),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    assert_eq!(
        std::fs::read(r.join("out/trajectory.json")).unwrap(),
        trajectory
    );
    assert_eq!(
        std::fs::read_to_string(r.join("cell.toml")).unwrap(),
        "[discs]\ncount = 1\n"
    );
    assert_eq!(names(r), ["cell.toml", "in.json", "out"]);
    // an existing output file is replaced whole, nothing left beside
    std::fs::write(r.join("report.html"), "old").unwrap();
    let out = tamp_in(r, &["report", "out/trajectory.json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        std::fs::read_to_string(r.join("report.html"))
            .unwrap()
            .len()
            > 1000
    );
    assert_eq!(names(r), ["cell.toml", "in.json", "out", "report.html"]);
}

#[test]
fn a_full_standard_output_is_exit_2_and_a_message_never_a_panic() {
    if !Path::new("/dev/full").exists() {
        return; // no /dev/full on this platform
    }
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let out = tamp_in(r, &["plan", "--discs", "1", "-q", "-o", "out"]);
    assert!(out.status.success());
    std::fs::write(
        r.join("in.json"),
        r#"{"waypoints": [[0,-1.57,1.57,0,0,0],[0.5,-1.2,1.3,0.2,0.4,0.1]]}"#,
    )
    .unwrap();
    let sweep = "x=0.5:0.5:1,y=0:0:1";
    let cases: [&[&str]; 10] = [
        &["fk", "--joints", "0,-1.57,1.57,0,0,0"],
        &["ik", "--pose", "500,0,500,0,90,0"],
        &["reach"],
        &["reach", "--sweep", sweep],
        &["plan", "--discs", "1", "--json", "-o", "out2"],
        &["plan", "--discs", "1", "-o", "out3"],
        &["retime", "in.json"],
        &["retime", "in.json", "-o", "t.json"],
        &["report", "out/trajectory.json"],
        &["learn", "--discs", "2"],
    ];
    for args in cases {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_tamp"))
            .args(args)
            .current_dir(r)
            .stdout(full)
            .output()
            .unwrap();
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.contains("standard output"), "{args:?}: {err}");
    }
}

/// Every file under `dir` (relative path, bytes), sorted.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((
                    p.strip_prefix(dir).unwrap().to_owned(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn two_identical_runs_give_identical_bytes_in_every_file() {
    let runs: Vec<_> = (0..2)
        .map(|_| {
            let root = tempfile::tempdir().unwrap();
            let r = root.path();
            std::fs::write(
                r.join("in.json"),
                r#"{"waypoints": [[0,-1.57,1.57,0,0,0],[0.5,-1.2,1.3,0.2,0.4,0.1],[1.0,-1.0,1.0,0,0.5,0.3]]}"#,
            )
            .unwrap();
            for args in [
                &["plan", "--discs", "2", "-q", "--report", "-o", "plan"][..],
                &["reach", "--sweep", "x=0.45:0.55:0.05,y=-0.05:0.05:0.05"],
                &["retime", "in.json", "-o", "retimed.json"],
            ] {
                let o = tamp_in(r, args);
                assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
            }
            let learn = tamp_in(r, &["learn", "--discs", "3", "--json"]);
            assert!(learn.status.success());
            std::fs::write(r.join("learn.json"), &learn.stdout).unwrap();
            (tree(r), root)
        })
        .collect();
    let (a, b) = (&runs[0].0, &runs[1].0);
    let files: Vec<_> = a.iter().map(|f| f.0.display().to_string()).collect();
    for want in [
        "plan/trajectory.json",
        "plan/report.html",
        "reach-sweep.csv",
        "reach-sweep.svg",
        "retimed.json",
        "learn.json",
    ] {
        assert!(files.iter().any(|f| f == want), "{want} missing: {files:?}");
    }
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.0, y.0);
        assert!(
            x.1 == y.1,
            "{} differs between two identical runs",
            x.0.display()
        );
    }
}

//! `tamp rsi` end to end: the binary streams a `trajectory.json` written by `tamp plan` to the
//! controller simulator on 127.0.0.1, which lands on every sample; `--dry-run` checks without
//! the network; refused trajectories and starts exit with code 2 and say why. Bounded: the
//! simulator's cycle count, the server's timeouts, a deadline on every child process.

#[path = "../rsi/tests/support/sim.rs"]
mod sim;

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use serde_json::Value;
use sim::SimOptions;

/// A plan of one disc with the controller's files (`--rsi`), made once for every test here.
fn planned() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("tamp-rsi-e2e");
        // this test's own folder, from an earlier run (perhaps of an older tamp)
        let _ = std::fs::remove_dir_all(&dir);
        let out = tamp(
            &["plan", "--discs", "1", "-q", "-o", dir.to_str().unwrap()]
                .into_iter()
                .chain(["--rsi", "10.0.0.2:49152"])
                .collect::<Vec<_>>(),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    })
    .as_path()
}

fn tamp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .output()
        .expect("run tamp")
}

fn trajectory_json() -> Value {
    let text = std::fs::read_to_string(planned().join("trajectory.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn positions(v: &Value) -> Vec<[f64; 6]> {
    v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let q = p["positions"].as_array().unwrap();
            std::array::from_fn(|i| q[i].as_f64().unwrap())
        })
        .collect()
}

/// Waits for `child` at most `limit`, killing it after.
fn wait(mut child: Child, limit: Duration) -> (i32, String, String) {
    let until = Instant::now() + limit;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > until {
            let _ = child.kill();
            panic!("tamp rsi did not end within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut out = String::new();
    let mut err = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut out)
        .unwrap();
    if let Some(mut stderr) = child.stderr.take() {
        stderr.read_to_string(&mut err).unwrap();
    }
    (status.code().unwrap_or(-1), out, err)
}

/// Starts `tamp rsi FILE --listen 127.0.0.1:0 --json` and the simulator at `start`; returns
/// the exit code, standard output, standard error and what the simulator saw.
fn stream(file: &Path, start: [f64; 6], samples: usize) -> (i32, String, String, sim::SimRecord) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args([
            "rsi",
            file.to_str().unwrap(),
            "--listen",
            "127.0.0.1:0",
            "--json",
        ])
        .args(["--wait", "20"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run tamp rsi");
    let mut lines = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    lines.read_line(&mut line).unwrap();
    let address = line
        .split_whitespace()
        .nth(3)
        .unwrap_or_else(|| panic!("no address in {line:?}"));
    let mut options = SimOptions::new(address.parse().unwrap(), start);
    options.max_cycles = samples + 1000;
    let record = sim::spawn(options).join().unwrap();
    let mut rest = String::new();
    lines.read_to_string(&mut rest).unwrap();
    let (code, out, _) = wait(child, Duration::from_secs(30));
    (code, out, line + &rest, record)
}

#[test]
fn streams_a_plan_to_the_simulator_sample_by_sample() {
    let v = trajectory_json();
    let q = positions(&v);
    let file = planned().join("trajectory.json");
    // A reply later than the 4 ms cycle (this machine starved of CPU) ends the stream, as it
    // must: the server stops the robot and exits 1. That outcome is checked and the stream
    // tried again, at most three times; any other failure fails at once.
    let mut attempts = 0;
    let (summary, record) = loop {
        attempts += 1;
        let (code, out, err, record) = stream(&file, q[0], q.len());
        let summary: Value =
            serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{e}: {out} {err}"));
        if code == 1 && summary["end"]["kind"] == "late_reply" && attempts < 3 {
            assert_eq!(summary["stop_sent"], true, "{out}");
            assert_eq!(summary["complete"], false, "{out}");
            eprintln!("attempt {attempts}: a late reply ended the stream; trying again");
            continue;
        }
        assert_eq!(code, 0, "{err} {out}");
        break (summary, record);
    };
    assert_eq!(summary["complete"], true);
    assert_eq!(summary["samples_sent"].as_u64(), Some(q.len() as u64));
    assert_eq!(summary["end"]["kind"], "complete");
    assert_eq!(summary["missed_cycles"], 0);
    assert!(summary["reply_time"]["worst_us"].as_u64().is_some());
    // The Agilus's joint values are its axis values: the simulator stands on every sample.
    assert!(record.applied.len() >= q.len());
    for (k, p) in record.applied.iter().enumerate() {
        let expected = &q[k.min(q.len() - 1)];
        let d = p
            .iter()
            .zip(expected)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-6, "cycle {k}: {d} rad off");
    }
}

#[test]
fn a_start_off_the_first_sample_is_refused_naming_the_axis() {
    let v = trajectory_json();
    let mut start = positions(&v)[0];
    start[2] += 0.01;
    let file = planned().join("trajectory.json");
    let (code, out, err, record) = stream(&file, start, 10);
    assert_eq!(code, 2, "{out}");
    assert!(
        err.contains("refused to start: A3 actual position"),
        "{err}"
    );
    assert_eq!(record.stop_at, Some(0));
}

#[test]
fn dry_run_checks_without_the_network() {
    let file = planned().join("trajectory.json");
    let samples = positions(&trajectory_json()).len();
    let out = tamp(&["rsi", file.to_str().unwrap(), "--dry-run", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dry_run"], true);
    assert_eq!(v["samples"].as_u64(), Some(samples as u64));
    // Twelve milliseconds is not the plan's sample period: refused, saying so.
    let out = tamp(&["rsi", file.to_str().unwrap(), "--dry-run", "--cycle", "12"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("4.000 ms after the previous one"), "{err}");
}

#[test]
fn a_trajectory_with_a_jump_is_refused_before_streaming() {
    let mut v = trajectory_json();
    let points = v["points"].as_array_mut().unwrap();
    let middle = points.len() / 2;
    for p in &mut points[middle..] {
        let a2 = p["positions"][1].as_f64().unwrap();
        p["positions"][1] = Value::from(a2 + 0.05);
    }
    let file = planned().join("jump.json");
    std::fs::write(&file, serde_json::to_string(&v).unwrap()).unwrap();
    // Refused before the socket opens: a bounded wait that a stream would exceed.
    let child = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(["rsi", file.to_str().unwrap(), "--listen", "127.0.0.1:0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (code, _, err) = wait(child, Duration::from_secs(20));
    assert_eq!(code, 2);
    assert!(err.contains("refused before streaming"), "{err}");
    assert!(
        err.contains(&format!("sample {middle}: A2 Velocity")),
        "{err}"
    );
}

#[test]
fn plan_writes_the_controller_side_for_its_trajectory() {
    let dir = planned();
    let config = std::fs::read_to_string(dir.join("tamp_rsi_ethernet.xml")).unwrap();
    assert!(
        config.contains("<IP_NUMBER>10.0.0.2</IP_NUMBER>") && config.contains("<PORT>49152</PORT>")
    );
    let krl = std::fs::read_to_string(dir.join("tamp_rsi.src")).unwrap();
    let first = positions(&trajectory_json())[0].map(f64::to_degrees);
    let line = krl
        .lines()
        .find(|l| l.starts_with("PTP {"))
        .expect("a PTP to the start");
    let values: Vec<f64> = line
        .trim_start_matches("PTP {")
        .trim_end_matches('}')
        .split(", ")
        .map(|a| a[3..].parse().unwrap())
        .collect();
    assert_eq!(values.len(), 6, "{line}");
    for (v, f) in values.iter().zip(first) {
        assert!((v - f).abs() < 1e-5, "{line} vs {first:?}");
    }
    assert!(krl.contains("RSI_ON(#ABSOLUTE, #IPO_FAST)"));
    let flow = std::fs::read_to_string(dir.join("tamp_rsi_context.txt")).unwrap();
    assert!(flow.contains("ConfigFile = tamp_rsi_ethernet.xml"));
    // An address the controller cannot reach is refused before anything is written.
    let never = Path::new(env!("CARGO_TARGET_TMPDIR")).join("tamp-rsi-never");
    let out = tamp(&[
        "plan",
        "--discs",
        "1",
        "-q",
        "-o",
        never.to_str().unwrap(),
        "--rsi",
        "0.0.0.0:49152",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not 0.0.0.0:49152"));
    assert!(!never.exists());
}

//! The report in a real browser: `tamp report` writes `report.html` from a `trajectory.json`,
//! then headless chromium loads it (1) with `#selftest`, where the page checks that no script
//! error was logged, that moving the time slider moves the robot, that the canvas is not blank
//! and that every joint's four plots (position, velocity, acceleration, jerk) are drawn with
//! their limit lines, and writes its verdict into the DOM; (2) for a screenshot, which must not
//! be blank.
//!
//! Skipped with a message when chromium is absent (`.ci/run` installs it; under `CI=true` its
//! absence is a failure).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use planner::cell::Cell;
use serde_json::json;

fn chromium() -> Option<PathBuf> {
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        for dir in ["/usr/bin", "/usr/local/bin", "/snap/bin"] {
            let p = Path::new(dir).join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Runs a command with a deadline; kills it when it overruns. Its output goes to files (a pipe
/// left unread would fill up and stall chromium's `--dump-dom`).
fn run_with_deadline(mut cmd: Command, limit: Duration) -> (String, String) {
    let dir = tempfile::tempdir().expect("temporary folder");
    let (out_path, err_path) = (dir.path().join("stdout"), dir.path().join("stderr"));
    let mut child = cmd
        .stdout(std::fs::File::create(&out_path).expect("stdout file"))
        .stderr(std::fs::File::create(&err_path).expect("stderr file"))
        .stdin(Stdio::null())
        .spawn()
        .expect("start chromium");
    let start = Instant::now();
    let read =
        |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap_or_default()).into_owned();
    loop {
        if child.try_wait().expect("wait for chromium").is_some() {
            return (read(&out_path), read(&err_path));
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium took longer than {limit:?}; stderr:\n{}",
                read(&err_path)
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn browser(exe: &Path, profile: &Path, extra: &[String], url: &str) -> (String, String) {
    let mut cmd = Command::new(exe);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--enable-logging=stderr",
        "--v=0",
    ])
    .arg(format!("--user-data-dir={}", profile.display()))
    .args(extra)
    .arg(url);
    run_with_deadline(cmd, Duration::from_secs(120))
}

/// A short but complete trajectory: one disc carried from bar 1 to bar 3.
fn trajectory_json() -> String {
    let cell = Cell::default().with_discs(1).resolved();
    let q0 = [-0.4, -1.3, 1.7, 0.0, 1.2, 0.0];
    let q1 = [0.4, -1.1, 1.4, 0.2, 1.0, -0.3];
    let n = 200;
    let points: Vec<_> = (0..=n)
        .map(|i| {
            let t = 2.0 * i as f64 / n as f64;
            let s = 0.5 - 0.5 * (std::f64::consts::PI * t / 2.0).cos();
            let (pi, w) = (std::f64::consts::PI, std::f64::consts::PI * t / 2.0);
            let ds = 0.25 * pi * w.sin();
            let dds = 0.125 * pi * pi * w.cos();
            let ddds = -0.0625 * pi * pi * pi * w.sin();
            let along = |d: f64| (0..6).map(|j| d * (q1[j] - q0[j])).collect::<Vec<f64>>();
            let q: Vec<f64> = (0..6).map(|j| q0[j] + s * (q1[j] - q0[j])).collect();
            json!({"positions": q, "velocities": along(ds), "accelerations": along(dds),
                "jerks": along(ddds), "time_from_start": t})
        })
        .collect();
    let eye = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let at = |x: f64, y: f64, z: f64| {
        [
            [1.0, 0.0, 0.0, x],
            [0.0, 1.0, 0.0, y],
            [0.0, 0.0, 1.0, z],
            [0.0, 0.0, 0.0, 1.0],
        ]
    };
    let mut statics = vec![
        json!({"name": "table", "type": "box", "size": [0.5, 0.8, 0.04], "pose": at(0.55, 0.0, -0.02)}),
    ];
    for (i, b) in cell.bars.iter().enumerate() {
        statics.push(
            json!({"name": format!("bar_{}", i + 1), "type": "cylinder", "radius": b.radius,
            "height": b.height, "pose": at(b.position[0], b.position[1], b.height / 2.0)}),
        );
    }
    json!({
        "joint_names": ["a1", "a2", "a3", "a4", "a5", "a6"],
        "points": points,
        "events": [
            {"time": 0.0, "kind": "pick", "disc": 1, "bar": 1},
            {"time": 2.0, "kind": "place", "disc": 1, "bar": 3}
        ],
        "cell": cell,
        "summary": {"discs": 1, "moves": 1, "cycle_time": 2.0},
        "scene": {
            "frame": "base_link",
            "base_pose": eye,
            "static": statics,
            "discs": [{
                "name": "disc_1", "disc": 1, "type": "cylinder", "radius": 0.045, "height": 0.012,
                "inner_radius": 0.011,
                "poses": [
                    {"from": 0.0, "to": 2.0, "attached_to": "tool0", "pose": at(0.0, 0.0, 0.12)},
                    {"from": 2.0, "to": 2.0, "pose": at(0.5, 0.2, 0.006)}
                ]
            }],
            "tool": []
        }
    })
    .to_string()
}

#[test]
fn the_report_replays_in_a_headless_browser() {
    let Some(exe) = chromium() else {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("chromium is absent under CI: .ci/run should have installed it");
        }
        eprintln!("SKIPPED: chromium is not installed (apt-get install chromium to run this test)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("trajectory.json");
    std::fs::write(&traj, trajectory_json()).unwrap();
    let html = dir.path().join("report.html");
    let out = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .arg("report")
        .arg(&traj)
        .arg("-o")
        .arg(&html)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "tamp report: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(!page.contains("https://") && !page.contains("http://"));
    let url = format!("file://{}", html.display());

    // 1. The self-test, its verdict read from the DOM.
    let profile = tempfile::tempdir().unwrap();
    let out = browser(
        &exe,
        profile.path(),
        &["--virtual-time-budget=10000".into(), "--dump-dom".into()],
        &format!("{url}#selftest"),
    );
    let (dom, stderr) = out;
    let verdict = dom
        .lines()
        .find_map(|l| {
            ["SELFTEST PASS {", "SELFTEST FAIL {"]
                .iter()
                .find_map(|m| l.find(m))
                .map(|i| l[i..].to_owned())
        })
        .unwrap_or_else(|| panic!("no self-test verdict in the DOM; stderr:\n{stderr}"));
    assert!(
        verdict.starts_with("SELFTEST PASS"),
        "{verdict}\nstderr:\n{stderr}"
    );
    assert!(
        !stderr.contains("Uncaught"),
        "the page logged an error:\n{stderr}"
    );

    // 2. A screenshot that is not blank: many pixels away from white and the canvas grey, and
    // the robot's orange among them.
    let profile = tempfile::tempdir().unwrap();
    let shot = dir.path().join("shot.png");
    let out = browser(
        &exe,
        profile.path(),
        &[
            "--virtual-time-budget=5000".into(),
            "--window-size=1280,900".into(),
            "--hide-scrollbars".into(),
            format!("--screenshot={}", shot.display()),
        ],
        &url,
    );
    assert!(shot.is_file(), "no screenshot; stderr:\n{}", out.1);
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{:?}", info.color_type);
    let (mut orange, mut drawn, mut total) = (0usize, 0usize, 0usize);
    for px in buf[..info.buffer_size()].chunks(channels) {
        let (r, g, b) = (i32::from(px[0]), i32::from(px[1]), i32::from(px[2]));
        total += 1;
        let near = |c: [i32; 3]| (r - c[0]).abs() + (g - c[1]).abs() + (b - c[2]).abs() < 24;
        if !near([255, 255, 255]) && !near([246, 247, 249]) && !near([238, 241, 245]) {
            drawn += 1;
        }
        if r > 120 && r > g + 40 && g > b + 30 {
            orange += 1;
        }
    }
    assert!(
        drawn * 50 > total,
        "screenshot nearly blank: {drawn} of {total} pixels drawn"
    );
    assert!(
        orange > 500,
        "no robot in the screenshot: {orange} orange pixels"
    );
}

//! The report in a real browser, looked at as a person would: `tamp plan --report` writes the
//! page of the default plan (3 discs, with `--timings`) and of 8 thin discs (255 moves, some
//! 667 s), and headless chromium
//! 1. loads each with `#selftest`: the page checks that no script error was logged, that the
//!    time slider moves the robot, that every joint's four plots are drawn with their limits,
//!    that the time range zooms and the rad toggle swaps units, and writes its verdict;
//! 2. loads each with `#measure`: the page writes where things are (the canvas, the box of the
//!    robot's projected collision shapes, the bar labels, every plot and its line) and every
//!    piece of text that lies outside the viewport, its section or its SVG (cut at an edge);
//! 3. takes a screenshot of the whole page, whose pixels are checked against that layout: the
//!    robot's orange fills its box inside the 3D view, the bars' numbers are drawn where they
//!    project, the TCP's path is drawn, every plot has a curve of its line's blue along its
//!    width, and the page is not blank.
//!
//! It also prints the time the page took to render (the script's end, after the first draw,
//! from the navigation's start, by the page's clock) and chromium's wall time, with the load
//! average: figures, not assertions (the bar is 2 s).
//!
//! The test needs chromium, so a plain `cargo test` lists it as ignored (never a silent pass):
//! `.ci/run` installs Debian's `chromium` and runs `cargo test --test report_browser --
//! --ignored`. Without chromium (`TAMP_CHROMIUM` unset and no `/usr/bin/chromium`) it fails.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// Window width of every run [CSS px].
const WIDTH: u32 = 1280;

fn chromium() -> PathBuf {
    let path = match std::env::var_os("TAMP_CHROMIUM") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from("/usr/bin/chromium"),
    };
    assert!(
        path.is_file(),
        "chromium is not at {}: run .ci/run (it installs it), or `apt-get install chromium`, \
         or set TAMP_CHROMIUM to it",
        path.display()
    );
    path
}

/// Runs a command with a deadline; kills it when it overruns. Its output goes to files (a pipe
/// left unread would fill up and stall chromium's `--dump-dom`). Returns stdout, stderr and
/// the wall time.
fn run_with_deadline(mut cmd: Command, limit: Duration) -> (String, String, Duration) {
    let dir = tempfile::tempdir().expect("temporary folder");
    let (out_path, err_path) = (dir.path().join("stdout"), dir.path().join("stderr"));
    let start = Instant::now();
    let mut child = cmd
        .stdout(std::fs::File::create(&out_path).expect("stdout file"))
        .stderr(std::fs::File::create(&err_path).expect("stderr file"))
        .stdin(Stdio::null())
        .spawn()
        .expect("start chromium");
    let read =
        |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap_or_default()).into_owned();
    loop {
        if child.try_wait().expect("wait for chromium").is_some() {
            return (read(&out_path), read(&err_path), start.elapsed());
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium took longer than {limit:?}; stderr:\n{}",
                read(&err_path)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// One headless chromium run of `url` with a fresh profile.
fn browser(extra: &[String], url: &str) -> (String, String, Duration) {
    let profile = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(chromium());
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--force-device-scale-factor=1",
        "--enable-logging=stderr",
        "--v=0",
    ])
    .arg(format!("--user-data-dir={}", profile.path().display()))
    .args(extra)
    .arg(url);
    run_with_deadline(cmd, Duration::from_secs(180))
}

/// The text after `marker` in the dumped DOM's `#selftest`, unescaped.
fn verdict(dom: &str, markers: &[&str], stderr: &str) -> String {
    let line = dom
        .lines()
        .find_map(|l| {
            markers
                .iter()
                .find_map(|m| l.find(m))
                .map(|i| l[i..].to_owned())
        })
        .unwrap_or_else(|| panic!("no {markers:?} in the DOM; stderr:\n{stderr}"));
    let line = line.split("</pre>").next().unwrap_or_default();
    line.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&nbsp;", "\u{a0}")
        .replace("&amp;", "&")
}

/// A decoded screenshot: width, height, RGB.
struct Shot {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
}

impl Shot {
    fn load(path: &Path) -> Shot {
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        let channels = info.color_type.samples();
        assert!(channels >= 3, "{:?}", info.color_type);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        let rgb = buf[..info.buffer_size()]
            .chunks(channels)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        Shot {
            width: info.width as usize,
            height: info.height as usize,
            rgb,
        }
    }

    /// The pixels of the box (page CSS px, clipped to the shot) that `keep` accepts, and the
    /// box's pixel count.
    fn count(&self, b: &Value, keep: impl Fn([i32; 3]) -> bool) -> (usize, usize) {
        let f = |k: &str| b[k].as_f64().unwrap();
        let x0 = f("left").max(0.0) as usize;
        let y0 = f("top").max(0.0) as usize;
        let x1 = ((f("left") + f("width")).ceil() as usize).min(self.width);
        let y1 = ((f("top") + f("height")).ceil() as usize).min(self.height);
        let (mut n, mut total) = (0, 0);
        for y in y0..y1 {
            for x in x0..x1 {
                total += 1;
                let p = self.rgb[y * self.width + x].map(i32::from);
                if keep(p) {
                    n += 1;
                }
            }
        }
        (n, total)
    }
}

/// The robot's orange, at any of the page's shades (0.4 … 1 of (242, 140, 40)).
fn orange(p: [i32; 3]) -> bool {
    p[0] > 80 && p[0] > p[1] + 30 && p[1] > p[2] + 20
}

/// The plots' line blue (33, 96, 196), anti-aliased onto white.
fn line_blue(p: [i32; 3]) -> bool {
    p[2] > p[0] + 50 && p[2] > p[1] + 30
}

/// The TCP's path: its strong and faint blues on the view's grey, the table or the robot.
fn path_blue(p: [i32; 3]) -> bool {
    p[2] > p[0] + 25 && p[2] > p[1] + 10 && p[2] > 150
}

/// A box around a point [CSS px].
fn around(at: &Value, half: f64) -> Value {
    serde_json::json!({
        "left": at[0].as_f64().unwrap() - half, "top": at[1].as_f64().unwrap() - half,
        "width": 2.0 * half, "height": 2.0 * half
    })
}

/// Everything checked of one page; returns (page render ms, chromium wall s of the shot).
fn check_page(name: &str, html: &Path, discs: usize, timings: bool) -> (f64, f64) {
    let url = format!("file://{}", html.display());
    let size = std::fs::metadata(html).unwrap().len();
    let page = std::fs::read_to_string(html).unwrap();
    assert!(!page.contains("https://") && !page.contains("http://"));

    // 1. The self-test.
    let (dom, stderr, _) = browser(
        &["--virtual-time-budget=20000".into(), "--dump-dom".into()],
        &format!("{url}#selftest"),
    );
    let v = verdict(&dom, &["SELFTEST PASS {", "SELFTEST FAIL {"], &stderr);
    assert!(
        v.starts_with("SELFTEST PASS"),
        "{name}: {v}\nstderr:\n{stderr}"
    );
    assert!(
        !stderr.contains("Uncaught"),
        "{name}: the page logged an error:\n{stderr}"
    );

    // 2. The layout.
    let window = format!("--window-size={WIDTH},900");
    let (dom, stderr, _) = browser(&[window, "--dump-dom".into()], &format!("{url}#measure"));
    let m: Value = serde_json::from_str(
        verdict(&dom, &["MEASURE {"], &stderr)
            .strip_prefix("MEASURE ")
            .unwrap(),
    )
    .unwrap_or_else(|e| panic!("{name}: the layout is not JSON: {e}"));
    assert_eq!(m["errors"], serde_json::json!([]), "{name}: {m}");
    let render_ms = m["render_ms"].as_f64().unwrap();
    // No text cut at an edge, no page wider than the window.
    assert!(m["texts"].as_u64().unwrap() > 200, "{name}: {}", m["texts"]);
    assert_eq!(
        m["cut_count"], 0,
        "{name}: text cut at an edge: {}",
        m["cut"]
    );
    let doc = &m["doc"];
    assert!(
        doc["width"].as_f64() <= doc["viewport"].as_f64(),
        "{name}: the page is wider than the window: {doc}"
    );
    // The summary's labelled values with units.
    let rows: Vec<(String, String)> = m["summary"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r[0].as_str().unwrap().into(), r[1].as_str().unwrap().into()))
        .collect();
    let row = |label: &str| {
        rows.iter()
            .find(|r| r.0 == label)
            .map(|r| r.1.clone())
            .unwrap_or_else(|| panic!("{name}: no {label} in {rows:?}"))
    };
    assert!(row("Cycle time").ends_with(" s"));
    assert_eq!(
        row("Task").split(' ').next(),
        Some(discs.to_string().as_str())
    );
    let clearance = row("Least clearance");
    assert!(
        clearance.contains(" mm between ") && clearance.contains(" and "),
        "{clearance}"
    );
    for q in ["position", "velocity", "acceleration", "jerk"] {
        let margin = row(&format!("Limit margin, {q}"));
        assert!(margin.contains(" % of the "), "{margin}");
    }
    // Planning times: the stage table, or how to record them.
    assert_eq!(page.contains("<table class=\"stages\">"), timings, "{name}");
    assert_eq!(!page.contains("Not recorded"), timings, "{name}");
    // Degrees by default, in the plots and in the limit table.
    let units = &m["units"];
    assert_eq!(
        units,
        &serde_json::json!({"plot_deg": true, "plot_rad": false, "table_deg": true, "table_rad": false}),
        "{name}"
    );
    // The current event is named.
    let middle = m["event_at_middle"]["name"].as_str().unwrap();
    assert!(
        (middle.starts_with("pick disc ") || middle.starts_with("place disc "))
            && middle.contains(" at bar "),
        "{name}: {middle}"
    );
    assert_eq!(m["event_at_start"], "start");
    let labels: Vec<&str> = m["labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["1", "2", "3"], "{name}");
    assert!(m["tcp_points_in_view"].as_u64().unwrap() > 100, "{name}");

    // 3. The screenshot of the whole page.
    let height = doc["height"].as_f64().unwrap().ceil() as u32;
    let dir = tempfile::tempdir().unwrap();
    let shot_path = dir.path().join("shot.png");
    let (_, stderr, wall) = browser(
        &[
            format!("--window-size={WIDTH},{height}"),
            format!("--screenshot={}", shot_path.display()),
        ],
        &url,
    );
    assert!(
        shot_path.is_file(),
        "{name}: no screenshot; stderr:\n{stderr}"
    );
    let shot = Shot::load(&shot_path);
    if let Some(keep) = std::env::var_os("TAMP_KEEP_SHOTS") {
        let _ = std::fs::copy(&shot_path, Path::new(&keep).join(format!("{name}.png")));
    }
    assert_eq!(shot.width, WIDTH as usize);
    assert!(
        shot.height >= height as usize - 1,
        "{name}: {}",
        shot.height
    );
    // The robot: its box inside the 3D view, and its orange filling a good part of it.
    let canvas = &m["canvas"];
    let robot = &m["robot"];
    let inside = |b: &Value| {
        let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
        f(b, "left") >= f(canvas, "left")
            && f(b, "top") >= f(canvas, "top")
            && f(b, "left") + f(b, "width") <= f(canvas, "left") + f(canvas, "width")
            && f(b, "top") + f(b, "height") <= f(canvas, "top") + f(canvas, "height")
    };
    assert!(
        inside(robot),
        "{name}: the robot is not inside the view: {robot} of {canvas}"
    );
    assert!(robot["width"].as_f64().unwrap() > 100.0 && robot["height"].as_f64().unwrap() > 150.0);
    let (drawn, area) = shot.count(robot, orange);
    assert!(
        drawn * 4 > area,
        "{name}: {drawn} orange pixels of the robot's {area}"
    );
    let (everywhere, _) = shot.count(canvas, orange);
    assert!(
        drawn * 10 >= everywhere * 9,
        "{name}: orange outside the robot's box: {drawn} of {everywhere}"
    );
    // The bars' numbers: dark text where each bar's label projects.
    for l in m["labels"].as_array().unwrap() {
        let (dark, _) = shot.count(&around(&l["at"], 9.0), |p| p[0] + p[1] + p[2] < 200);
        assert!(
            dark >= 8,
            "{name}: bar {} not labelled: {dark} dark pixels",
            l["label"]
        );
    }
    // The TCP's path in the view.
    let (path, _) = shot.count(canvas, path_blue);
    assert!(path > 300, "{name}: {path} pixels of the TCP's path");
    // Every plot has its curve: line-blue pixels along its line's width.
    let plots = m["plots"].as_array().unwrap();
    assert_eq!(
        plots.len(),
        25,
        "{name}: 6 joints × 4 quantities and the TCP speed"
    );
    for p in plots {
        let line = &p["line"];
        assert!(!line.is_null(), "{name}: {p}");
        let width = line["width"].as_f64().unwrap();
        assert!(
            width > 0.8 * (p["rect"]["width"].as_f64().unwrap() - 60.0),
            "{name}: {p}"
        );
        // the line's box, grown by its stroke and anti-aliasing
        let f = |k: &str| line[k].as_f64().unwrap();
        let grown = serde_json::json!({"left": f("left") - 3.0, "top": f("top") - 3.0,
            "width": f("width") + 6.0, "height": f("height") + 6.0});
        let (blue, _) = shot.count(&grown, line_blue);
        assert!(
            blue as f64 >= 0.8 * width,
            "{name}: {} {} plot: {blue} line pixels over {width:.0} px",
            p["quantity"],
            p["joint"]
        );
        // and no line blue elsewhere in the plot
        let (all, _) = shot.count(&p["rect"], line_blue);
        assert!(
            all <= blue + blue / 10 + 20,
            "{name}: {p}: {all} blue, {blue} at the line"
        );
    }
    // Not blank: much of the page is neither the background nor white.
    let bg = |p: [i32; 3]| {
        [
            [255, 255, 255],
            [246, 247, 249],
            [238, 241, 245],
            [250, 251, 252],
        ]
        .iter()
        .any(|c| (p[0] - c[0]).abs() + (p[1] - c[1]).abs() + (p[2] - c[2]).abs() < 24)
    };
    let not_bg = shot.rgb.iter().filter(|p| !bg(p.map(i32::from))).count();
    assert!(
        not_bg * 25 > shot.rgb.len(),
        "{name}: nearly blank: {not_bg}"
    );
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    eprintln!(
        "{name}: {:.1} MB page, rendered in {render_ms:.0} ms (page clock: navigation start to \
         the end of the script after the first draw); chromium screenshot run {:.2} s wall; \
         load average {}",
        size as f64 / 1e6,
        wall.as_secs_f64(),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    (render_ms, wall.as_secs_f64())
}

fn tamp(args: &[&str], dir: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run tamp");
    assert!(
        out.status.success(),
        "tamp {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[ignore = "needs chromium: run by .ci/run"]
fn the_default_and_an_8_disc_report_look_right_in_headless_chromium() {
    chromium();
    let dir = tempfile::tempdir().unwrap();
    tamp(
        &[
            "plan",
            "-q",
            "--report",
            "--timings",
            "timings.json",
            "-o",
            "three",
        ],
        dir.path(),
    );
    std::fs::write(
        dir.path().join("eight.toml"),
        "[discs]\ncount = 8\nthickness = 0.008\n",
    )
    .unwrap();
    tamp(
        &[
            "plan",
            "-q",
            "--cell",
            "eight.toml",
            "--report",
            "-o",
            "eight",
        ],
        dir.path(),
    );
    let mut figures = Vec::new();
    for (name, discs, timings) in [("three", 3, true), ("eight", 8, false)] {
        let html = dir.path().join(name).join("report.html");
        figures.push((name, check_page(name, &html, discs, timings)));
    }
    eprintln!("render times (ms, page clock; bar 2000 ms): {figures:?}");
}

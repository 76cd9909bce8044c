//! `tamp plan --report` end to end, for the jerk: with jerk limits given on the command line
//! (a different one per axis), the report's jerk plots draw their limit lines at ±max_jerk and
//! their lines reach the extremes of the jerks written in `trajectory.json`; the limit table
//! gives each joint's peak |jerk| against its limit; and `tamp report` rebuilds the same bytes
//! from `trajectory.json`.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

/// The jerk limits given to `tamp plan` [rad/s³]: below the Agilus defaults, so they bind.
const MAX_JERK: [f64; 6] = [90.0, 80.0, 100.0, 110.0, 120.0, 150.0];

fn tamp(args: &[&str], dir: &Path) -> Output {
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
    out
}

/// Joint `joint`'s plot of `q`.
fn svg<'a>(html: &'a str, joint: usize, q: &str) -> &'a str {
    let key = format!("<svg class=\"plot\" data-joint=\"{joint}\" data-quantity=\"{q}\"");
    let at = html
        .find(&key)
        .unwrap_or_else(|| panic!("no {q} plot of joint {joint}"));
    &html[at..at + html[at..].find("</svg>").expect("closed svg")]
}

/// The number in attribute `name` of the first tag of `text` that has it.
fn attr(text: &str, name: &str) -> f64 {
    let key = format!(" {name}=\"");
    let at = text.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
    let len = text[at..].find('"').expect("closed attribute");
    text[at..at + len]
        .parse()
        .unwrap_or_else(|_| panic!("{name} is not a number"))
}

/// The tags of `svg` that start with `start`.
fn tags<'a>(svg: &'a str, start: &'a str) -> impl Iterator<Item = &'a str> + 'a {
    svg.match_indices(start)
        .map(move |(i, _)| &svg[i..i + svg[i..].find('>').unwrap()])
}

/// The pixel row of value `v`: from the plot's value range and its frame rectangle.
fn row_of(svg: &str, v: f64) -> f64 {
    let frame = tags(svg, "<rect ").next().expect("a frame");
    let (top, height) = (attr(frame, "y"), attr(frame, "height"));
    let (lo, hi) = (attr(svg, "data-y-min"), attr(svg, "data-y-max"));
    top + height * (hi - v) / (hi - lo)
}

fn line_rows(svg: &str) -> Vec<f64> {
    let key = "<polyline class=\"line\" points=\"";
    let at = svg.find(key).expect("a line") + key.len();
    svg[at..at + svg[at..].find('"').unwrap()]
        .split_whitespace()
        .map(|p| p.split_once(',').unwrap().1.parse().unwrap())
        .collect()
}

#[test]
fn the_reports_jerk_plots_and_table_match_the_trajectory_and_its_jerk_limits() {
    let dir = tempfile::tempdir().unwrap();
    let limits = MAX_JERK.map(|j| j.to_string()).join(",");
    tamp(
        &[
            "plan",
            "--quiet",
            "--discs",
            "2",
            "--report",
            "--max-jerk",
            &limits,
            "-o",
            "out",
        ],
        dir.path(),
    );
    let html = std::fs::read_to_string(dir.path().join("out/report.html")).unwrap();
    let json: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/trajectory.json")).unwrap(),
    )
    .unwrap();
    let points = json["points"].as_array().unwrap();
    let jerk = |i: usize, j: usize| points[i]["jerks"][j].as_f64().expect("jerks written");
    let time = |i: usize| points[i]["time_from_start"].as_f64().unwrap();
    assert!(
        points.len() > 1200,
        "{} samples: too few to thin",
        points.len()
    );
    assert!(!html.contains("Δa/Δt"), "the written jerks are plotted");
    let mut near_the_limit = 0;
    for (j, &max_jerk) in MAX_JERK.iter().enumerate() {
        let svg = svg(&html, j, "jerk");
        assert!(svg.contains("jerk [rad/s³]"));
        // The limit lines at ±max_jerk (rows rounded to 0.1 px).
        let rows: Vec<f64> = tags(svg, "<line ")
            .filter(|t| t.contains("class=\"limit\""))
            .map(|t| attr(t, "y1"))
            .collect();
        assert_eq!(rows.len(), 2, "joint {j}");
        assert!(
            (rows[0] - row_of(svg, -max_jerk)).abs() < 0.051,
            "joint {j}: {rows:?}"
        );
        assert!(
            (rows[1] - row_of(svg, max_jerk)).abs() < 0.051,
            "joint {j}: {rows:?}"
        );
        // The line reaches the written extremes, thinned to at most 1200 points (of more samples).
        let (mut low, mut high, mut peak_at) = (f64::INFINITY, f64::NEG_INFINITY, 0);
        for i in 0..points.len() {
            low = low.min(jerk(i, j));
            high = high.max(jerk(i, j));
            if jerk(i, j).abs() > jerk(peak_at, j).abs() {
                peak_at = i;
            }
        }
        let peak = jerk(peak_at, j).abs();
        assert!(peak <= max_jerk * (1.0 + 1e-6), "joint {j}: {peak}");
        if peak > 0.5 * max_jerk {
            near_the_limit += 1;
        }
        let line = line_rows(svg);
        assert!(line.len() <= 1200 && line.len() > 100, "{}", line.len());
        let top = line.iter().cloned().fold(f64::INFINITY, f64::min);
        let bottom = line.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!((top - row_of(svg, high)).abs() < 0.051, "joint {j}: {top}");
        assert!(
            (bottom - row_of(svg, low)).abs() < 0.051,
            "joint {j}: {bottom}"
        );
        // The limit table: the peak, its time, the limit.
        let key = format!("<td data-joint=\"{j}\" data-quantity=\"jerk\"");
        let cell = tags(&html, &key).next().expect("a jerk cell");
        assert!((attr(cell, "data-peak") - peak).abs() < 2e-6, "joint {j}");
        assert!(
            (attr(cell, "data-limit") - max_jerk).abs() < 1e-9,
            "joint {j}"
        );
        assert!(
            (attr(cell, "data-time") - time(peak_at)).abs() < 2e-6,
            "joint {j}"
        );
    }

    // A1 … A3 at least move (A4 may not), at jerks the limit binds.
    assert!(
        near_the_limit >= 3,
        "{near_the_limit} joints near their jerk limit"
    );

    // The same bytes again from trajectory.json, and a page of sensible size.
    tamp(
        &["report", "out/trajectory.json", "-o", "again.html"],
        dir.path(),
    );
    let again = std::fs::read_to_string(dir.path().join("again.html")).unwrap();
    assert!(again == html, "tamp report and plan --report differ");
    assert!(html.len() < 3_000_000, "{} bytes", html.len());
}

/// The `<section id="…">` of `html`.
fn section<'a>(html: &'a str, id: &str) -> &'a str {
    let start = html
        .find(&format!("<section id=\"{id}\">"))
        .unwrap_or_else(|| panic!("no section {id}"));
    &html[start..start + html[start..].find("</section>").unwrap()]
}

#[test]
fn planning_times_are_on_the_page_only_when_recorded_and_never_change_its_bytes_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let read = |p: &str| std::fs::read(dir.path().join(p)).unwrap();
    // Without --timings: two runs write the same trajectory.json and the same page, which says
    // how to record the times.
    for out in ["a", "b"] {
        tamp(
            &["plan", "--quiet", "--discs", "2", "--report", "-o", out],
            dir.path(),
        );
    }
    assert!(read("a/trajectory.json") == read("b/trajectory.json"));
    assert!(read("a/report.html") == read("b/report.html"));
    let page = String::from_utf8(read("a/report.html")).unwrap();
    let times = section(&page, "timings");
    assert!(times.contains("Not recorded"), "{times}");
    assert!(times.contains("tamp plan --timings") && !times.contains("<table"));
    // With --timings: the file lists the stages in ms, the page shows them in a table, and
    // trajectory.json is still the same bytes.
    tamp(
        &[
            "plan",
            "--quiet",
            "--discs",
            "2",
            "--report",
            "--timings",
            "t.json",
            "-o",
            "c",
        ],
        dir.path(),
    );
    assert!(read("c/trajectory.json") == read("a/trajectory.json"));
    let t: Value = serde_json::from_slice(&read("t.json")).unwrap();
    assert_eq!(t["format"], "tamp-timings");
    let stages = t["stages"].as_array().unwrap();
    let names: Vec<&str> = stages
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    for stage in ["cell", "task", "motion", "timing", "validation"] {
        assert!(names.contains(&stage), "{names:?}");
    }
    let total = t["total_ms"].as_f64().unwrap();
    let sum: f64 = stages.iter().map(|s| s["ms"].as_f64().unwrap()).sum();
    assert!(
        total > 0.0 && sum <= total * (1.0 + 1e-9),
        "{sum} of {total}"
    );
    let page = String::from_utf8(read("c/report.html")).unwrap();
    let table = section(&page, "timings");
    assert!(!table.contains("Not recorded"));
    for s in stages {
        let row = format!(
            "<tr><td>{}</td><td class=\"ms\">{:.1}</td>",
            s["stage"].as_str().unwrap(),
            s["ms"].as_f64().unwrap()
        );
        assert!(table.contains(&row), "{row} not in {table}");
    }
    assert!(table.contains(&format!("<th>total</th><td class=\"ms\">{total:.1}</td>")));
    // Everything else on the page is the same as without the timings.
    let without = String::from_utf8(read("a/report.html")).unwrap();
    let cut = |h: &str| h.replace(section(h, "timings"), "");
    assert!(
        cut(&page) == cut(&without),
        "the pages differ beyond the timings"
    );
    // `tamp report` with the same file rebuilds the page byte for byte.
    tamp(
        &[
            "report",
            "c/trajectory.json",
            "--timings",
            "t.json",
            "-o",
            "again.html",
        ],
        dir.path(),
    );
    assert!(read("again.html") == read("c/report.html"));
    // A file that is not a timings file is refused by name, nothing written.
    std::fs::write(dir.path().join("bad.json"), "{\"stages\": 3}").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args([
            "report",
            "c/trajectory.json",
            "--timings",
            "bad.json",
            "-o",
            "bad.html",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad.json") && err.contains("tamp plan --timings"),
        "{err}"
    );
    assert!(!dir.path().join("bad.html").exists());
}

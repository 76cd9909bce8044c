//! `tamp retime`: time a list of joint waypoints within the robot's limits and write the
//! trajectory (shaped like ROS's JointTrajectory) as JSON.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use motion::sample::Timed;
use motion::timing::{budget, retime_checked, JointLimits, JointPath, OptimalOptions};
use planner::export::json::JsonSample;
use serde::{Deserialize, Serialize};

/// Arguments of `tamp retime`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input JSON: `waypoints` (joint vectors [rad]), optional `stops` (booleans) and optional
    /// per-joint `max_velocity` [rad/s], `max_acceleration` [rad/s²], `max_jerk` [rad/s³].
    pub input: PathBuf,
    /// Output JSON file (written to a temporary file, then renamed; an existing file is
    /// replaced, the input never); stdout when absent.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Print the one-line summary (and a failure) as JSON.
    #[arg(long)]
    pub json: bool,
    /// Sampling period [s] (0.004 = KUKA RSI, 0.012 = IPO; 0.0001 … 1).
    #[arg(long, default_value_t = 0.004, allow_negative_numbers = true)]
    pub period: f64,
    /// Limit only velocity and acceleration.
    #[arg(long, conflicts_with_all = ["max_jerk", "jerk_scale"])]
    pub no_jerk_limit: bool,
    /// How far a waypoint that is not a stop may be passed [rad]: 0 = exactly, along a C²
    /// spline through the waypoints; more = blended corners where that validates (0 … 0.5).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub via_tolerance: f64,
    /// Limits on the command line override those of the input file, which override the robot's.
    #[command(flatten)]
    pub limits: super::limit_args::LimitArgs,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    waypoints: Vec<Vec<f64>>,
    #[serde(default)]
    stops: Option<Vec<bool>>,
    #[serde(default)]
    max_velocity: Option<Vec<f64>>,
    #[serde(default)]
    max_acceleration: Option<Vec<f64>>,
    #[serde(default)]
    max_jerk: Option<Vec<f64>>,
}

#[derive(Debug, Serialize)]
struct Output<'a> {
    joint_names: &'a [String],
    points: Vec<JsonSample<'a>>,
    duration: f64,
    period: f64,
    stats: motion::timing::optimal::OptimalStats,
    validation: motion::validate::ValidationReport,
}

/// The one-line summary of a retime.
#[derive(Debug, Serialize)]
pub struct Done<'a> {
    waypoints: usize,
    duration: f64,
    samples: usize,
    period: f64,
    output: Option<&'a std::path::Path>,
    /// Wall-clock time of the timing [s] (changes from run to run).
    solve_time: f64,
}

/// One value for all joints or six; `what` names the limit in errors.
fn per_joint(values: &[f64], what: &str) -> anyhow::Result<[f64; 6]> {
    match values.len() {
        1 => Ok([values[0]; 6]),
        6 => Ok(std::array::from_fn(|j| values[j])),
        n => bail!("{what}: expected 1 or 6 values (one per joint), got {n}"),
    }
}

/// Runs `tamp retime`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(out) = &args.output {
        planner::export::file::check_outputs(&[out], &[&args.input])?;
    }
    let text = std::fs::read_to_string(&args.input)
        .with_context(|| format!("reading {}", args.input.display()))?;
    let (json, done) = retime_text(&args, &text)?;
    write_output(&args, &json, &done)?;
    Ok(ExitCode::SUCCESS)
}

/// The retiming of the input file's `text` with the flags of `args`: the output JSON and the
/// summary; reads and writes no file (the fuzz target `retime_input` runs this).
///
/// # Errors
/// A malformed input, a flag or limit out of range, work over the budget, or a timing that
/// fails (as `tamp retime` reports them).
pub fn retime_text<'a>(args: &'a Args, text: &str) -> anyhow::Result<(String, Done<'a>)> {
    let input: Input = serde_json::from_str(text)
        .with_context(|| format!("parsing {} as retime input", args.input.display()))?;
    for (flag, value, (lo, hi)) in [
        ("--period", args.period, budget::PERIOD_RANGE),
        (
            "--via-tolerance",
            args.via_tolerance,
            budget::VIA_TOLERANCE_RANGE,
        ),
    ] {
        if !(lo..=hi).contains(&value) {
            bail!(
                "{flag} {}: expected {} … {} {}",
                kinematics::Readable(value),
                kinematics::Readable(lo),
                kinematics::Readable(hi),
                if flag == "--period" { "s" } else { "rad" }
            );
        }
    }
    let robot = robots::Robot::agilus();
    let mut limits: JointLimits = robot.limits;
    let file_limits = [
        (
            "max_velocity (input file)",
            &input.max_velocity,
            &mut limits.max_velocity,
        ),
        (
            "max_acceleration (input file)",
            &input.max_acceleration,
            &mut limits.max_acceleration,
        ),
        (
            "max_jerk (input file)",
            &input.max_jerk,
            &mut limits.max_jerk,
        ),
    ];
    for (what, given, slot) in file_limits {
        if let Some(v) = given {
            *slot = per_joint(v, what)?;
        }
    }
    args.limits.apply(&mut limits)?;
    let mut waypoints = Vec::with_capacity(input.waypoints.len());
    for (i, w) in input.waypoints.iter().enumerate() {
        if w.len() != 6 {
            bail!("waypoint {i} has {} joint values, the robot has 6", w.len());
        }
        waypoints.push(std::array::from_fn(|j| w[j]));
    }
    let n_waypoints = waypoints.len();
    let path = match input.stops {
        Some(stops) => {
            if stops.len() != waypoints.len() {
                bail!(
                    "{} stop flags for {} waypoints",
                    stops.len(),
                    waypoints.len()
                );
            }
            JointPath::with_stops(waypoints, stops)
        }
        None => JointPath::new(waypoints),
    };
    let options = OptimalOptions {
        limit_jerk: !args.no_jerk_limit,
        via_tolerance: args.via_tolerance,
        period: args.period,
        ..OptimalOptions::default()
    };
    // Checked as written (finite differences included) before anything is written.
    let started = std::time::Instant::now();
    let timed =
        retime_checked(&path, &limits, &options).context("timing the path (nothing written)")?;
    let solve_time = started.elapsed().as_secs_f64();
    let samples = &timed.samples;
    let validation = timed.validation;
    let out = Output {
        joint_names: robot.chain.joint_names(),
        points: samples.iter().map(JsonSample::exact).collect(),
        duration: timed.trajectory.duration(),
        period: args.period,
        stats: timed.stats,
        validation,
    };
    let json = serde_json::to_string_pretty(&out)? + "\n";
    let done = Done {
        waypoints: n_waypoints,
        duration: out.duration,
        samples: out.points.len(),
        period: args.period,
        output: args.output.as_deref(),
        solve_time,
    };
    Ok((json, done))
}

/// Writes the trajectory (to `-o` or standard output) and the one-line summary (text, or JSON
/// with `--json`; on standard error when standard output carries the trajectory).
fn write_output(args: &Args, json: &str, done: &Done) -> anyhow::Result<()> {
    let line = format!(
        "retimed {} waypoints: {:.3} s, {} samples every {} ms{} (timing took {:.1} ms)",
        done.waypoints,
        done.duration,
        done.samples,
        done.period * 1e3,
        done.output
            .map(|p| format!(", wrote {}", p.display()))
            .unwrap_or_default(),
        done.solve_time * 1e3
    );
    match &args.output {
        Some(file) => {
            planner::export::file::write(file, json.as_bytes())?;
            let mut text = super::output::Out::new();
            if args.json {
                outln!(text, "{}", serde_json::to_string(done)?);
            } else {
                outln!(text, "{line}");
            }
            text.finish()?;
        }
        None => {
            super::output::write_stdout(json.as_bytes())?;
            if !args.json {
                eprintln!("{line}");
            }
        }
    }
    Ok(())
}

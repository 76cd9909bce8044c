//! `tamp retime`: time a list of joint waypoints within the robot's limits and write the
//! trajectory (shaped like ROS's JointTrajectory) as JSON.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use motion::sample::Timed;
use motion::timing::{retime_checked, JointLimits, JointPath, OptimalOptions};
use serde::{Deserialize, Serialize};

/// Arguments of `tamp retime`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input JSON: `waypoints` (joint vectors \[rad\]), optional `stops` (booleans) and optional
    /// per-joint `max_velocity` [rad/s], `max_acceleration` [rad/s²], `max_jerk` [rad/s³].
    pub input: PathBuf,
    /// Output JSON file (written to a temporary file, then renamed); stdout when absent.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Sampling period \[s\] (0.004 = KUKA RSI, 0.012 = IPO).
    #[arg(long, default_value_t = 0.004)]
    pub period: f64,
    /// Limit only velocity and acceleration.
    #[arg(long, conflicts_with_all = ["max_jerk", "jerk_scale"])]
    pub no_jerk_limit: bool,
    /// How far a waypoint that is not a stop may be passed \[rad\]: 0 = exactly, along a C²
    /// spline through the waypoints; more = blended corners where that validates.
    #[arg(long, default_value_t = 0.0)]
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
struct Point {
    positions: [f64; 6],
    velocities: [f64; 6],
    accelerations: [f64; 6],
    jerks: [f64; 6],
    time_from_start: f64,
}

#[derive(Debug, Serialize)]
struct Output<'a> {
    joint_names: &'a [String],
    points: Vec<Point>,
    duration: f64,
    period: f64,
    stats: motion::timing::optimal::OptimalStats,
    validation: motion::validate::ValidationReport,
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
    let text = std::fs::read_to_string(&args.input)
        .with_context(|| format!("reading {}", args.input.display()))?;
    let input: Input = serde_json::from_str(&text)
        .with_context(|| format!("parsing {} as retime input", args.input.display()))?;
    if !(args.period > 0.0 && args.period.is_finite()) {
        bail!(
            "--period {} must be a positive number of seconds",
            args.period
        );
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
    let timed =
        retime_checked(&path, &limits, &options).context("timing the path (nothing written)")?;
    let samples = &timed.samples;
    let validation = timed.validation;
    let out = Output {
        joint_names: robot.chain.joint_names(),
        points: samples
            .iter()
            .map(|s| Point {
                positions: s.positions,
                velocities: s.velocities,
                accelerations: s.accelerations,
                jerks: s.jerks,
                time_from_start: s.time,
            })
            .collect(),
        duration: timed.trajectory.duration(),
        period: args.period,
        stats: timed.stats,
        validation,
    };
    let json = serde_json::to_string_pretty(&out)?;
    match &args.output {
        Some(path) => {
            let mut tmp = path.clone().into_os_string();
            tmp.push(".tmp");
            let tmp = PathBuf::from(tmp);
            std::fs::write(&tmp, json + "\n")
                .with_context(|| format!("writing {}", tmp.display()))?;
            std::fs::rename(&tmp, path)
                .with_context(|| format!("renaming to {}", path.display()))?;
        }
        None => println!("{json}"),
    }
    Ok(ExitCode::SUCCESS)
}

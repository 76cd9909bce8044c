//! `tamp report TRAJECTORY.json -o report.html`: the self-contained HTML report of a plan.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use planner::report::{self, ReportOptions, TrajectoryFile};

/// Arguments of `tamp report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `trajectory.json` written by `tamp plan`.
    pub trajectory: PathBuf,
    /// Where to write the report.
    #[arg(short, long, default_value = "report.html")]
    pub output: PathBuf,
    /// Period of the robot poses replayed in the 3D view [s] (0.001 … 10; at most
    /// 100,000 poses over the trajectory). Without it: 0.025 s, longer for a trajectory
    /// longer than 200 s (at most 8,000 poses, so the page opens quickly).
    #[arg(long, allow_negative_numbers = true)]
    pub frame_period: Option<f64>,
    /// The planning time per stage to show, as `tamp plan --timings FILE` wrote it (without
    /// it the page says the times were not recorded).
    #[arg(long, value_name = "FILE")]
    pub timings: Option<PathBuf>,
}

/// Largest timings file read \[bytes\].
const MAX_TIMINGS_BYTES: u64 = 1 << 20;

/// Reads a timings file written by `tamp plan --timings`.
fn read_timings(path: &Path) -> anyhow::Result<report::Timings> {
    let size = std::fs::metadata(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .len();
    if size > MAX_TIMINGS_BYTES {
        anyhow::bail!(
            "{}: {size} bytes, expected a timings file of at most {MAX_TIMINGS_BYTES} bytes",
            path.display()
        );
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    report::Timings::parse(&text).with_context(|| format!("{}", path.display()))
}

/// The range of `--frame-period` \[s\].
const FRAME_PERIOD_RANGE: (f64, f64) = (1e-3, 10.0);

/// Most replay poses in one report (each about 1.5 kB in the page).
const MAX_FRAMES: usize = 100_000;

/// Reads a `trajectory.json` written by `tamp plan`.
pub fn read_trajectory(path: &Path) -> anyhow::Result<TrajectoryFile> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let file: TrajectoryFile = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a tamp trajectory.json", path.display()))?;
    let known = planner::export::json::FORMAT_VERSION;
    match file.format_version {
        Some(v) if v > known => anyhow::bail!(
            "{} has format_version {v}: this tamp reads format versions up to {known} \
             (a newer tamp wrote it)",
            path.display()
        ),
        _ => Ok(file),
    }
}

/// Reads the trajectory, builds the report, writes it.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (lo, hi) = FRAME_PERIOD_RANGE;
    let defaults = ReportOptions::default();
    let period = args.frame_period.unwrap_or(defaults.frame_period);
    if !(lo..=hi).contains(&period) {
        anyhow::bail!(
            "--frame-period {}: expected {lo} … {hi} s",
            kinematics::Readable(period)
        );
    }
    let mut inputs = vec![args.trajectory.as_path()];
    inputs.extend(args.timings.as_deref());
    planner::export::file::check_outputs(&[&args.output], &inputs)?;
    let file = read_trajectory(&args.trajectory)?;
    let timings = args.timings.as_deref().map(read_timings).transpose()?;
    let duration = file.points.samples.last().map_or(0.0, |p| p.time);
    let options = match args.frame_period {
        Some(frame_period) => ReportOptions {
            frame_period,
            max_frames: MAX_FRAMES,
            ..defaults
        },
        None => defaults,
    };
    // an explicit period is kept as given, within the budget
    let frames = (duration / period).ceil() + 1.0;
    let frames = if args.frame_period.is_some() {
        frames
    } else {
        0.0
    };
    if frames.is_nan() || frames > MAX_FRAMES as f64 {
        anyhow::bail!(
            "--frame-period {} s: the replay of {} would take {frames:.3e} poses ({} s of \
             motion), more than the budget of {MAX_FRAMES}; give a longer --frame-period",
            kinematics::Readable(period),
            args.trajectory.display(),
            kinematics::Readable(duration)
        );
    }
    let robot = planner::reach::robot_for_cell(&file.cell)?;
    let mut input = report::from_trajectory_json(&file, &robot, &options);
    input.timings = timings;
    report::write(&args.output, &input)?;
    let mut out = super::output::Out::new();
    outln!(
        out,
        "wrote {} ({} samples, {} replay frames)",
        args.output.display(),
        input.samples.len(),
        input.frames.len()
    );
    out.finish()?;
    Ok(ExitCode::SUCCESS)
}

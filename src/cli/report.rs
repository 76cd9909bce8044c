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
    /// Period of the robot poses replayed in the 3D view [s].
    #[arg(long, default_value_t = ReportOptions::default().frame_period)]
    pub frame_period: f64,
}

/// Reads a `trajectory.json` written by `tamp plan`.
pub fn read_trajectory(path: &Path) -> anyhow::Result<TrajectoryFile> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{} is not a tamp trajectory.json", path.display()))
}

/// Reads the trajectory, builds the report, writes it.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(args.frame_period.is_finite() && args.frame_period > 0.0) {
        anyhow::bail!(
            "--frame-period {} is not a positive number of seconds",
            args.frame_period
        );
    }
    planner::export::file::check_outputs(&[&args.output], &[&args.trajectory])?;
    let file = read_trajectory(&args.trajectory)?;
    let robot = planner::reach::robot_for_cell(&file.cell)?;
    let options = ReportOptions {
        frame_period: args.frame_period,
        ..ReportOptions::default()
    };
    let input = report::from_trajectory_json(&file, &robot, &options);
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

//! The options that choose the robot and the tool, shared by the commands that use a robot.

use std::path::PathBuf;

use anyhow::{bail, Context};
use clap::Args;
use nalgebra::Isometry3;
use robots::{Robot, Tool};

/// Which robot and which tool.
#[derive(Debug, Clone, Args)]
pub struct RobotArgs {
    /// A robot description (URDF) instead of the built-in KUKA KR 6 R900 sixx. Its sidecar TOML
    /// is the file beside it with extension `.toml` (robot.urdf → robot.toml) unless `--sidecar`.
    #[arg(long, value_name = "URDF")]
    pub robot: Option<PathBuf>,
    /// The sidecar TOML of `--robot` (limits, OPW parameters, tool, collision geometry).
    #[arg(long, value_name = "TOML", requires = "robot")]
    pub sidecar: Option<PathBuf>,
    /// The TCP in the tool0 frame as X,Y,Z[,A,B,C] (mm, deg, KUKA convention), or `gripper` for
    /// the robot file's tool (built-in: 110 mm out of the flange). Default: tool0 itself.
    #[arg(long, value_name = "X,Y,Z[,A,B,C]|gripper", allow_hyphen_values = true)]
    pub tool: Option<String>,
}

impl RobotArgs {
    /// Loads the robot and sets its tool as the options say.
    pub fn load(&self) -> anyhow::Result<Robot> {
        let robot = match &self.robot {
            None => Robot::agilus(),
            Some(urdf) => {
                let sidecar = self
                    .sidecar
                    .clone()
                    .unwrap_or_else(|| Robot::sidecar_path_for(urdf));
                Robot::from_files(urdf, &sidecar).with_context(|| {
                    format!(
                        "loading the robot from `{}` and `{}`",
                        urdf.display(),
                        sidecar.display()
                    )
                })?
            }
        };
        let tcp = match self.tool.as_deref() {
            None => Isometry3::identity(),
            Some("gripper") => robot.tool.tcp,
            Some(text) => {
                let v = parse_numbers(text, "--tool")?;
                let xyzabc = match v.len() {
                    3 => [v[0], v[1], v[2], 0.0, 0.0, 0.0],
                    6 => [v[0], v[1], v[2], v[3], v[4], v[5]],
                    n => {
                        bail!("--tool takes 3 or 6 numbers (X,Y,Z[,A,B,C] in mm and deg), got {n}")
                    }
                };
                kinematics::pose::try_from_kuka_xyzabc(xyzabc).context("--tool")?
            }
        };
        let gripper = robot.tool.gripper;
        Ok(robot.with_tool(Tool { tcp, gripper }))
    }
}

/// Parses comma-separated numbers, refusing NaN and infinities.
pub fn parse_numbers(text: &str, what: &str) -> anyhow::Result<Vec<f64>> {
    text.split(',')
        .map(|s| {
            let s = s.trim();
            let v: f64 = s
                .parse()
                .with_context(|| format!("{what}: `{s}` is not a number"))?;
            if !v.is_finite() {
                bail!("{what}: `{s}` is not a finite number");
            }
            Ok(v)
        })
        .collect()
}

/// Parses exactly six comma-separated numbers.
pub fn parse_six(text: &str, what: &str) -> anyhow::Result<[f64; 6]> {
    let v = parse_numbers(text, what)?;
    match <[f64; 6]>::try_from(v.as_slice()) {
        Ok(a) => Ok(a),
        Err(_) => bail!("{what} takes 6 comma-separated numbers, got {}", v.len()),
    }
}

/// KUKA Status as KRL writes it: 'B010'.
pub fn status_text(status: u8) -> String {
    format!("'B{status:03b}'")
}

/// KUKA Turn as KRL writes it: 'B000010'.
pub fn turn_text(turn: u8) -> String {
    format!("'B{turn:06b}'")
}

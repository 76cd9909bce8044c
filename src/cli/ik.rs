//! `tamp ik`: every joint solution of a TCP pose.

use std::process::ExitCode;

use anyhow::Context;
use clap::Args as ClapArgs;
use kinematics::{IkSolutions, Joints, NumericIkOptions};
use serde::Serialize;

use super::limit_args::LimitArgs;
use super::robot_args::{parse_six, status_text, turn_text, RobotArgs};

/// Inverse kinematics: every solution within the limits for a TCP pose.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The TCP pose X,Y,Z,A,B,C in the KUKA convention (mm, deg) unless `--m-rad`.
    #[arg(long, value_name = "X,Y,Z,A,B,C", allow_hyphen_values = true)]
    pub pose: String,
    /// Sort the solutions nearest to these joint values first (deg, or rad with `--m-rad`).
    #[arg(long, value_name = "J1,…,J6", allow_hyphen_values = true)]
    pub near: Option<String>,
    /// The pose is in metres and radians (and `--near` in radians).
    #[arg(long = "m-rad")]
    pub m_rad: bool,
    /// Print JSON: {"solutions": [{"joints": [rad], "status", "turn", "error_m"}, …], "reason"}.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub robot: RobotArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
}

#[derive(Serialize)]
struct Solution {
    joints: Joints,
    status: Option<u8>,
    turn: Option<u8>,
    error_m: f64,
    error_rad: f64,
}

#[derive(Serialize)]
struct Output {
    solutions: Vec<Solution>,
    reason: Option<String>,
}

/// Runs `tamp ik`. Exit code 0 with solutions, 1 when the pose has none (the reason is printed),
/// 2 on bad input.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut robot = args.robot.load()?;
    args.limits.apply(&mut robot.limits)?;
    let pose = parse_pose(&args)?;
    let near = match &args.near {
        None => None,
        Some(text) => {
            let mut q = parse_six(text, "--near")?;
            if !args.m_rad {
                q = q.map(f64::to_radians);
            }
            Some(q)
        }
    };
    let out = solve(&robot, &pose, near)?;
    print(&args, &robot, &out)?;
    Ok(if out.solutions.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// The TCP pose of `--pose`, each value within its range (±100 m, ±360°).
fn parse_pose(args: &Args) -> anyhow::Result<nalgebra::Isometry3<f64>> {
    let p = parse_six(&args.pose, "--pose")?;
    // a position within ±100 m, angles within ±360°
    let (length, angle, units) = if args.m_rad {
        (100.0, std::f64::consts::TAU, ("m", "rad"))
    } else {
        (1e5, 360.0, ("mm", "deg"))
    };
    for (i, (name, v)) in ["X", "Y", "Z", "A", "B", "C"].iter().zip(p).enumerate() {
        let (bound, unit) = if i < 3 {
            (length, units.0)
        } else {
            (angle, units.1)
        };
        if v.abs() > bound {
            anyhow::bail!(
                "--pose: {name} = {}: expected -{bound} … {bound} {unit}",
                kinematics::Readable(v)
            );
        }
    }
    Ok(if args.m_rad {
        kinematics::pose::from_xyz_abc_rad([p[0], p[1], p[2]], [p[3], p[4], p[5]])
    } else {
        kinematics::pose::try_from_kuka_xyzabc(p).context("--pose")?
    })
}

/// Every analytic solution of `pose` (nearest to `near` first when given), or one numeric one
/// for a robot without analytic IK.
fn solve(
    robot: &robots::Robot,
    pose: &nalgebra::Isometry3<f64>,
    near: Option<Joints>,
) -> anyhow::Result<Output> {
    Ok(if robot.opw.is_some() {
        let all: IkSolutions = match &near {
            Some(q) => robot.inverse_near(pose, q),
            None => robot.inverse(pose),
        };
        Output {
            reason: all.unreachable.map(|u| u.to_string()),
            solutions: all
                .solutions
                .iter()
                .map(|s| Solution {
                    joints: s.joints,
                    status: Some(s.status),
                    turn: Some(s.turn),
                    error_m: s.error_m,
                    error_rad: s.error_rad,
                })
                .collect(),
        }
    } else {
        // No analytic IK for this robot: one numeric solution.
        let start: Joints = near.unwrap_or_else(|| {
            std::array::from_fn(|i| 0.5 * (robot.limits.lower[i] + robot.limits.upper[i]))
        });
        let tool0 = pose * robot.tool.tcp.inverse();
        let r = robot
            .chain
            .inverse_numeric(&tool0, &start, &NumericIkOptions::default())?;
        let joints: Joints = std::array::from_fn(|i| r.joints[i]);
        // The numeric solver keeps the URDF's limits: check the robot's (with the overrides).
        let outside = robot.limits.check(&joints).err();
        if let (true, Some(e)) = (r.converged(), outside) {
            Output {
                solutions: vec![],
                reason: Some(format!("the numeric solution is outside the limits: {e}")),
            }
        } else if r.converged() {
            Output {
                solutions: vec![Solution {
                    joints,
                    status: None,
                    turn: None,
                    error_m: r.error_m,
                    error_rad: r.error_rad,
                }],
                reason: None,
            }
        } else {
            Output {
                solutions: vec![],
                reason: Some(format!(
                    "numeric IK did not converge after {} restarts: residual {:.3} mm, {:.4}°",
                    r.restarts,
                    r.error_m * 1000.0,
                    r.error_rad.to_degrees()
                )),
            }
        }
    })
}

/// Prints the solutions (or why there is none), as text or JSON.
fn print(args: &Args, robot: &robots::Robot, out: &Output) -> anyhow::Result<()> {
    let mut text = super::output::Out::new();
    if args.json {
        outln!(text, "{}", serde_json::to_string_pretty(out)?);
    } else if out.solutions.is_empty() {
        outln!(
            text,
            "no solution: {}",
            out.reason.as_deref().unwrap_or("unknown")
        );
    } else {
        outln!(text, "{} solutions (A1…A6 in deg)", out.solutions.len());
        for s in &out.solutions {
            let a = robot.kuka_axes.to_kuka_deg(&s.joints);
            let config = match (s.status, s.turn) {
                (Some(st), Some(t)) => format!("S {} T {}", status_text(st), turn_text(t)),
                _ => String::new(),
            };
            outln!(
                text,
                "{:9.3} {:9.3} {:9.3} {:9.3} {:9.3} {:9.3}  {config}  error {:.1e} m {:.1e} rad",
                a[0],
                a[1],
                a[2],
                a[3],
                a[4],
                a[5],
                s.error_m,
                s.error_rad
            );
        }
    }
    text.finish()?;
    Ok(())
}

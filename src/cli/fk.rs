//! `tamp fk`: the TCP pose of a joint configuration.

use std::process::ExitCode;

use anyhow::Context;
use clap::Args as ClapArgs;
use serde::Serialize;

use super::limit_args::LimitArgs;
use super::robot_args::{parse_six, status_text, turn_text, RobotArgs};

/// Forward kinematics: the TCP pose for joint values.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// Joint values J1,…,J6 (= KUKA A1…A6), in radians unless `--deg`.
    #[arg(long, value_name = "J1,J2,J3,J4,J5,J6", allow_hyphen_values = true)]
    pub joints: String,
    /// The joint values are in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Print JSON: {"position": [m], "quaternion_xyzw": [...], "kuka_xyzabc": [mm, deg], …}.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub robot: RobotArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
}

#[derive(Serialize)]
struct Output {
    joints: [f64; 6],
    position: [f64; 3],
    quaternion_xyzw: [f64; 4],
    kuka_xyzabc: [f64; 6],
    status: Option<u8>,
    turn: Option<u8>,
}

/// Runs `tamp fk`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut robot = args.robot.load()?;
    args.limits.apply(&mut robot.limits)?;
    let mut q = parse_six(&args.joints, "--joints")?;
    if args.deg {
        q = q.map(f64::to_radians);
    }
    robot.limits.check(&q).context("--joints")?;
    let tcp = robot.tcp_pose(&q);
    let t = tcp.translation.vector;
    let r = tcp.rotation.coords;
    let xyzabc = kinematics::pose::kuka_xyzabc(&tcp);
    let config = robot.opw.as_ref().map(|o| o.status_turn(&q));
    let out = Output {
        joints: q,
        position: [t.x, t.y, t.z],
        quaternion_xyzw: [r.x, r.y, r.z, r.w],
        kuka_xyzabc: xyzabc,
        status: config.map(|c| c.0),
        turn: config.map(|c| c.1),
    };
    let mut text = super::output::Out::new();
    if args.json {
        outln!(text, "{}", serde_json::to_string_pretty(&out)?);
    } else {
        outln!(text, "robot    {}", robot.name);
        outln!(text, "position [m]       {:.6} {:.6} {:.6}", t.x, t.y, t.z);
        outln!(
            text,
            "quaternion (xyzw)  {:.9} {:.9} {:.9} {:.9}",
            r.x,
            r.y,
            r.z,
            r.w
        );
        outln!(
            text,
            "KUKA {{X {:.3}, Y {:.3}, Z {:.3}, A {:.4}, B {:.4}, C {:.4}}} (mm, deg)",
            xyzabc[0],
            xyzabc[1],
            xyzabc[2],
            xyzabc[3],
            xyzabc[4],
            xyzabc[5]
        );
        if let Some((s, tn)) = config {
            outln!(text, "S {}  T {}", status_text(s), turn_text(tn));
        }
    }
    text.finish()?;
    Ok(ExitCode::SUCCESS)
}

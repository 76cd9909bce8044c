//! `tamp rsi TRAJECTORY.json`: stream a planned trajectory to a KUKA controller over Ethernet
//! RSI, one sample per cycle, and print what the stream did.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use ::rsi::{ControllerFiles, Cycle, Limits, Mode, Server, ServerOptions, Trajectory};
use anyhow::Context as _;
use planner::export::PlanOutput;
use planner::report::TrajectoryFile;
use robots::Robot;

use super::limit_args::LimitArgs;

/// Arguments of `tamp rsi`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The `trajectory.json` written by `tamp plan` (sampled at the RSI cycle: the default
    /// motion.sample_period of 4 ms).
    pub trajectory: PathBuf,
    /// Address and UDP port to listen on: the RSI Ethernet configuration's IP_NUMBER and PORT.
    #[arg(long, default_value = "0.0.0.0:49152")]
    pub listen: SocketAddr,
    /// How the correction AK is meant; must match RSI_ON in the KRL program: `absolute`
    /// (RSI_ON(#ABSOLUTE): AK is the whole correction since RSI was switched on) or `relative`
    /// (RSI_ON(#RELATIVE): AK is the step since the previous cycle).
    #[arg(long, value_enum, default_value = "absolute")]
    pub mode: ModeArg,
    /// The RSI cycle [ms]: 4 (RSI_ON(…, #IPO_FAST)) or 12 (#IPO).
    #[arg(long, default_value_t = 4, allow_negative_numbers = true)]
    pub cycle: u32,
    /// How far the robot may stand from the first sample on any axis for the stream to
    /// start [rad], in (0, 0.005].
    #[arg(long, default_value_t = ServerOptions::default().start_tolerance, allow_negative_numbers = true)]
    pub start_tolerance: f64,
    /// How long to wait for the controller's first datagram [s], in (0, 3600].
    #[arg(long, default_value_t = 120.0, allow_negative_numbers = true)]
    pub wait: f64,
    /// Run the server thread under the real-time FIFO scheduler at this priority, 1…99
    /// (Linux; needs CAP_SYS_NICE or root; refused with an error otherwise).
    #[arg(long, value_name = "PRIORITY", allow_negative_numbers = true)]
    pub realtime_priority: Option<u8>,
    /// Check the trajectory, the limits and the options without opening the socket.
    #[arg(long)]
    pub dry_run: bool,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Tighter joint limits to check the stream against (on top of those the plan used).
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// [`rsi::Mode`] on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ModeArg {
    /// RSI_ON(#ABSOLUTE).
    Absolute,
    /// RSI_ON(#RELATIVE).
    Relative,
}

/// The trajectory of `(time, joints)` samples in the controller's axis values A1…A6 [rad],
/// with the robot's limits mapped alike.
fn axis_trajectory(samples: impl Iterator<Item = (f64, [f64; 6])>, robot: &Robot) -> Trajectory {
    let map = &robot.kuka_axes;
    let axis = |q: &[f64; 6]| map.to_kuka_deg(q).map(f64::to_radians);
    let l = &robot.limits;
    let (a, b) = (axis(&l.lower), axis(&l.upper));
    let limits = Limits {
        lower: std::array::from_fn(|i| a[i].min(b[i])),
        upper: std::array::from_fn(|i| a[i].max(b[i])),
        max_velocity: l.max_velocity,
        max_acceleration: l.max_acceleration,
    };
    let (times, positions) = samples.map(|(t, q)| (t, axis(&q))).unzip();
    Trajectory {
        times,
        positions,
        limits,
    }
}

fn file_trajectory(file: &TrajectoryFile, robot: &Robot) -> Trajectory {
    let samples = file.points.samples.iter().map(|p| (p.time, p.positions));
    axis_trajectory(samples, robot)
}

/// `tamp plan --rsi PC:PORT`: checks that the plan can be streamed (absolute mode, the cycle
/// of the plan's sample period) and returns the controller's files for it, to be written
/// with [`write_controller_files`].
pub fn controller_files(plan: &PlanOutput, server: SocketAddr) -> anyhow::Result<ControllerFiles> {
    let SocketAddr::V4(v4) = server else {
        anyhow::bail!("--rsi {server}: the RSI Ethernet object speaks IPv4 only");
    };
    let period = plan.cell.motion.sample_period;
    let cycle = if (period - 0.004).abs() < 1e-9 {
        Cycle::Fast
    } else if (period - 0.012).abs() < 1e-9 {
        Cycle::Ipo
    } else {
        anyhow::bail!(
            "--rsi: motion.sample_period is {period} s; RSI streams one sample per 4 ms or 12 ms cycle"
        );
    };
    let robot = planner::pipeline::robot_for(&plan.cell)?;
    let samples = plan.points.iter().map(|p| (p.time, p.positions));
    let trajectory = axis_trajectory(samples, &robot);
    let options = ServerOptions {
        cycle,
        ..ServerOptions::default()
    };
    Server::check(&trajectory, &options).context("--rsi: the plan is not streamable")?;
    Ok(ControllerFiles::new(
        &trajectory,
        v4,
        Mode::Absolute,
        cycle,
    )?)
}

fn options(args: &Args) -> anyhow::Result<ServerOptions> {
    let cycle = match args.cycle {
        4 => Cycle::Fast,
        12 => Cycle::Ipo,
        other => anyhow::bail!("--cycle {other}: RSI runs every 4 ms or every 12 ms"),
    };
    if !(args.wait > 0.0 && args.wait <= 3600.0) {
        anyhow::bail!("--wait {} s is outside (0, 3600]", args.wait);
    }
    Ok(ServerOptions {
        listen: args.listen,
        mode: match args.mode {
            ModeArg::Absolute => Mode::Absolute,
            ModeArg::Relative => Mode::Relative,
        },
        cycle,
        start_tolerance: args.start_tolerance,
        first_datagram_timeout: Duration::from_secs_f64(args.wait),
        realtime_priority: args.realtime_priority,
        ..ServerOptions::default()
    })
}

/// Reads the trajectory, checks it, streams it (unless `--dry-run`), prints the summary.
/// Exit code 0: every sample streamed (or, dry, streamable); 1: the stream ended early.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let options = options(&args)?;
    let mut file = super::report::read_trajectory(&args.trajectory)?;
    args.limits.apply_to_cell(&mut file.cell)?;
    let robot = planner::reach::robot_for_cell(&file.cell)?;
    let trajectory = file_trajectory(&file, &robot);
    let name = args.trajectory.display();
    Server::check(&trajectory, &options).with_context(|| format!("{name}: not streamable"))?;
    let samples = trajectory.positions.len();
    let seconds = (samples - 1) as f64 * options.cycle.period();
    if args.dry_run {
        if args.json {
            let report = serde_json::json!({
                "dry_run": true, "samples": samples, "duration": seconds,
                "mode": options.mode, "cycle": options.cycle, "listen": args.listen.to_string(),
            });
            println!("{report}");
        } else {
            println!(
                "dry run: {samples} samples ({seconds:.3} s) at {} ms, every step within the \
                 robot's limits; would listen on {} in {:?} mode",
                options.cycle.ipoc_step(),
                args.listen,
                options.mode
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let server = Server::spawn(trajectory, options)?;
    eprintln!(
        "rsi: listening on {} for the controller ({samples} samples, {seconds:.3} s)",
        server.local_addr()
    );
    let summary = server.join()?;
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!("{summary}");
    }
    Ok(if summary.complete {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

//! `tamp reach [CELL]`: can the robot reach every pose of the task in this layout?
//! `tamp reach --sweep x=MIN:MAX:STEP,y=MIN:MAX:STEP [--bar N]`: where may the bar(s) stand?

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};
use tamp::cell::Cell;
use tamp::reach::{self, ReachError, ReachOptions, ReachReport, SweepSpec};

/// Arguments of `tamp reach`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The layout file (TOML, or JSON); the built-in default cell when left out.
    pub cell: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Map a grid of layouts: `x=MIN:MAX:STEP,y=MIN:MAX:STEP` [m], base frame.
    #[arg(long, value_name = "GRID")]
    pub sweep: Option<String>,
    /// With `--sweep`: move only this bar (1 … 3); without, the whole row moves (with the table).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub bar: Option<i64>,
    /// With `--sweep`: where to write the SVG heat map.
    #[arg(long, default_value = "reach-sweep.svg")]
    pub svg: PathBuf,
    /// With `--sweep`: where to write the CSV.
    #[arg(long, default_value = "reach-sweep.csv")]
    pub csv: PathBuf,
    #[command(flatten)]
    pub limits: super::limit_args::LimitArgs,
}

/// Runs the check or the sweep.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut cell = match &args.cell {
        Some(path) => Cell::load(path)?,
        None => {
            let c = Cell::default();
            c.validate()?;
            c
        }
    };
    args.limits.apply_to_cell(&mut cell)?;
    let robot = reach::robot_for_cell(&cell)?;
    let options = ReachOptions::default();
    match &args.sweep {
        Some(grid) => run_sweep(&args, grid, &cell, &robot, &options),
        None => {
            if let Some(bar) = args.bar {
                anyhow::bail!("--bar {bar} needs --sweep: it chooses the bar the sweep moves");
            }
            let report = reach::check(&cell, &robot, &options);
            if args.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print_report(&cell, &robot.name, &report);
            }
            Ok(if report.workable {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
    }
}

fn deg(q: &[f64; 6]) -> String {
    q.iter()
        .map(|v| format!("{:7.2}", v.to_degrees()))
        .collect::<Vec<_>>()
        .join(" ")
}

fn print_report(cell: &Cell, robot: &str, r: &ReachReport) {
    println!(
        "robot {robot}, {} discs, TCP heights in mm, joints in degrees (A1 … A6)",
        cell.discs.count
    );
    for b in &r.bars {
        let p = &cell.bars[usize::from(b.bar) - 1].position;
        println!(
            "\nbar {} at x {:.3} m, y {:.3} m: {}",
            b.bar,
            p[0],
            p[1],
            match &b.reason_text {
                None => "workable".to_owned(),
                Some(t) => format!("NOT workable: {t}"),
            }
        );
        println!(
            "  {:<11} {:>7} {:>4}  {:<55} {:>10} {:>8} {:>9} {:>10}",
            "pose", "z", "IK", "chosen joints", "margin [°]", "manip.", "cond.", "clear. mm"
        );
        for p in r.poses.iter().filter(|p| p.bar == b.bar) {
            let name = match p.level {
                Some(l) => format!("level {l}"),
                None => "approach".to_owned(),
            };
            let chosen = p.chosen.as_ref().map_or("-".to_owned(), deg);
            let margin = p.limit_margins.map_or("-".to_owned(), |m| {
                let (j, v) = m
                    .iter()
                    .enumerate()
                    .min_by(|a, b| a.1.total_cmp(b.1))
                    .map(|(j, v)| (j, *v))
                    .unwrap_or((0, 0.0));
                format!("{:.1} A{}", v.to_degrees(), j + 1)
            });
            println!(
                "  {:<11} {:>7.1} {:>4}  {:<55} {:>10} {:>8} {:>9} {:>10}",
                name,
                p.tcp[2] * 1e3,
                p.solutions,
                chosen,
                margin,
                p.manipulability.map_or("-".into(), |m| format!("{m:.4}")),
                p.condition.map_or("-".into(), |c| format!("{c:.1}")),
                p.clearance
                    .map_or("-".into(), |c| format!("{:.1}", c * 1e3)),
            );
        }
        for d in r.descents.iter().filter(|d| d.bar == b.bar) {
            println!(
                "  descent to level {}: {} steps, largest joint step {:.2}°{}",
                d.level,
                d.steps,
                d.largest_joint_step.to_degrees(),
                if d.continuous { "" } else { " — broken" }
            );
        }
    }
    println!();
    if let Some(t) = &r.task {
        println!(
            "task followed as `tamp plan` does: {} moves, {} direct transfers, {} detours, {} \
             states checked for collision along the lines (discs where they stand)",
            t.moves, t.direct_transfers, t.detours, t.states_checked
        );
    }
    for w in &r.warnings {
        println!("warning: {w}");
    }
    match &r.reason_text {
        None => println!("verdict: workable"),
        Some(t) => println!("verdict: NOT workable: {t}"),
    }
}

fn run_sweep(
    args: &Args,
    grid: &str,
    cell: &Cell,
    robot: &robots::Robot,
    options: &ReachOptions,
) -> anyhow::Result<ExitCode> {
    let (x, y) = reach::parse_grid(grid)?;
    let bar = match args.bar {
        None => None,
        Some(b) if (1..=3).contains(&b) => Some(b as u8),
        Some(b) => return Err(ReachError::BarOutOfRange { bar: b }.into()),
    };
    let spec = SweepSpec { x, y, bar };
    spec.validate()?;
    let total = x.count() * y.count();
    let bar_display = if std::io::stderr().is_terminal() {
        let pb = ProgressBar::new(total);
        pb.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} layouts, {eta} left")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        pb
    } else {
        ProgressBar::hidden()
    };
    let result = reach::sweep(cell, robot, &spec, options, &|| bar_display.inc(1))?;
    bar_display.finish_and_clear();
    std::fs::write(&args.svg, result.svg())
        .with_context(|| format!("cannot write {}", args.svg.display()))?;
    std::fs::write(&args.csv, result.csv())
        .with_context(|| format!("cannot write {}", args.csv.display()))?;
    let summary = format!(
        "checked {} layouts ({} × {}) in {:.3} s on {} threads: {} workable; wrote {} and {}",
        result.points.len(),
        result.nx,
        result.ny,
        result.seconds,
        rayon::current_num_threads(),
        result.workable,
        args.svg.display(),
        args.csv.display()
    );
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "layouts": result.points.len(),
                "workable": result.workable,
                "seconds": result.seconds,
                "threads": rayon::current_num_threads(),
                "svg": args.svg,
                "csv": args.csv,
            })
        );
    } else {
        println!("{summary}");
    }
    Ok(ExitCode::SUCCESS)
}

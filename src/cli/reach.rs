//! `tamp reach [CELL]`: can the robot reach every pose of the task in this layout?
//! `tamp reach --sweep x=MIN:MAX:STEP,y=MIN:MAX:STEP [--bar N]`: where may the bar(s) stand?

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressStyle};

use super::modes::TaskCostsArg;
use super::output::Out;
use planner::cell::Cell;
use planner::feasibility::TaskCosts;
use planner::reach::{self, CycleTimeCheck, ReachError, ReachOptions, ReachReport, SweepSpec};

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
    /// With `--sweep` on a stacking cell: move only the place of this name; without, every
    /// place moves (with the table), the mean of their positions at the grid point.
    #[arg(long, value_name = "NAME", conflicts_with = "bar")]
    pub place: Option<String>,
    /// With `--sweep` or `--merge`: where to write the SVG heat map [default: reach-sweep.svg].
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
    /// With `--sweep` or `--merge`: where to write the CSV [default: reach-sweep.csv; with
    /// `--shard K/N`, the part file reach-sweep.part-K-of-N.csv].
    #[arg(long, value_name = "PATH")]
    pub csv: Option<PathBuf>,
    /// With `--sweep`: check only the K-th of N interleaved parts of the grid (the layouts whose
    /// index, row by row, is K − 1 modulo N) and write them as a part file (`--csv`), for
    /// `--merge`; no map. K from 1 to N.
    #[arg(long, value_name = "K/N", requires = "sweep")]
    pub shard: Option<String>,
    /// Join the part files of every shard 1 … N of one sweep (any order) into the CSV and maps
    /// of the whole sweep, byte for byte as the sweep done whole; the cell, grid and options
    /// come from the parts.
    #[arg(long, value_name = "PART.csv", num_args = 1.., conflicts_with_all = ["sweep", "cell", "bar", "cycle_time", "task_costs", "json"])]
    pub merge: Vec<PathBuf>,
    /// Also predict, for every workable layout, the cycle time of the plan `tamp plan` would
    /// make for it (its default optimised timing, same limits): the fewest-moves plan by default,
    /// the time-cost plan with `--task-costs time`. A sweep adds the `cycle_time_s` and `moves`
    /// columns to the CSV, writes a second heat map (`--cycle-svg`) and names the fastest
    /// layout.
    #[arg(long)]
    pub cycle_time: bool,
    /// With `--cycle-time`: whose plan is timed: `moves` (fewest moves, `tamp plan`'s default)
    /// or `time` (the plan of `tamp plan --task-costs time`, motion in the loop).
    #[arg(long, value_name = "COSTS", value_enum)]
    pub task_costs: Option<TaskCostsArg>,
    /// With `--sweep --cycle-time`: where to write the cycle-time heat map
    /// [default: reach-sweep-cycle-time.svg].
    #[arg(long, value_name = "PATH")]
    pub cycle_svg: Option<PathBuf>,
    #[command(flatten)]
    pub limits: super::limit_args::LimitArgs,
}

/// Runs the check, the sweep, a shard of it or the merge.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !args.merge.is_empty() {
        return run_merge(&args);
    }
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
    // The cell's collision world, built once up front: a body it cannot hold is bad input
    // (exit 2), not an unworkable layout.
    planner::pipeline::collision_world(&cell, &robot)?;
    if let (false, Some(costs)) = (args.cycle_time, &args.task_costs) {
        anyhow::bail!(
            "--task-costs {} needs --cycle-time: it chooses the plan whose cycle time is \
             predicted",
            super::modes::name(costs)
        );
    }
    if let (true, Some(path)) = (!args.cycle_time || args.sweep.is_none(), &args.cycle_svg) {
        anyhow::bail!(
            "--cycle-svg {} needs --sweep and --cycle-time: it is the sweep's cycle-time heat map",
            path.display()
        );
    }
    let options = ReachOptions {
        cycle_time: args
            .cycle_time
            .then_some(args.task_costs.map_or(TaskCosts::Moves, TaskCosts::from)),
        ..ReachOptions::default()
    };
    if cell.is_stacking() {
        return places_reach(&args, &cell, &robot, &options);
    }
    if let Some(name) = &args.place {
        anyhow::bail!(
            "--place {name} moves a stacking cell's place: this cell's bars are moved with --bar N"
        );
    }
    match &args.sweep {
        Some(grid) => run_sweep(&args, grid, &cell, &robot, &options),
        None => {
            if let Some(bar) = args.bar {
                anyhow::bail!("--bar {bar} needs --sweep: it chooses the bar the sweep moves");
            }
            let report = reach::check(&cell, &robot, &options);
            let mut out = Out::new();
            if args.json {
                outln!(out, "{}", serde_json::to_string_pretty(&report)?);
            } else {
                print_report(&mut out, &cell, &robot.name, &report);
                if let Some(c) = &report.cycle_time {
                    print_cycle_time(&mut out, c);
                }
            }
            out.finish()?;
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

fn print_report(out: &mut Out, cell: &Cell, robot: &str, r: &ReachReport) {
    outln!(
        out,
        "robot {robot}, {} discs, TCP heights in mm, joints in degrees (A1 … A6)",
        cell.discs.count
    );
    for b in &r.bars {
        let p = &cell.bars[usize::from(b.bar) - 1].position;
        outln!(
            out,
            "\nbar {} at x {:.3} m, y {:.3} m: {}",
            b.bar,
            p[0],
            p[1],
            match &b.reason_text {
                None => "workable".to_owned(),
                Some(t) => format!("NOT workable: {t}"),
            }
        );
        outln!(
            out,
            "  {:<11} {:>7} {:>4}  {:<55} {:>10} {:>8} {:>9} {:>10}",
            "pose",
            "z",
            "IK",
            "chosen joints",
            "margin [°]",
            "manip.",
            "cond.",
            "clear. mm"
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
            outln!(
                out,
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
            outln!(
                out,
                "  descent to level {}: {} steps, largest joint step {:.2}°{}",
                d.level,
                d.steps,
                d.largest_joint_step.to_degrees(),
                if d.continuous { "" } else { " — broken" }
            );
        }
    }
    outln!(out);
    if let Some(t) = &r.task {
        outln!(
            out,
            "task followed as `tamp plan` does: {} moves, {} direct transfers, {} detours, {} \
             states checked for collision along the lines (discs where they stand)",
            t.moves,
            t.direct_transfers,
            t.detours,
            t.states_checked
        );
    }
    for w in &r.warnings {
        outln!(out, "warning: {w}");
    }
    match &r.reason_text {
        None => outln!(out, "verdict: workable"),
        Some(t) => outln!(out, "verdict: NOT workable: {t}"),
    }
}

/// Which plan a cycle time is for, in words.
fn plan_words(costs: TaskCosts) -> &'static str {
    match costs {
        TaskCosts::Moves => "the fewest-moves plan, `tamp plan`'s default",
        TaskCosts::Time => "the time-cost plan of `tamp plan --task-costs time`",
    }
}

fn print_cycle_time(out: &mut Out, c: &CycleTimeCheck) {
    match (&c.predicted, &c.error) {
        (Some(p), _) => {
            outln!(
                out,
                "predicted cycle time: {:.3} s ({}: {} moves, optimised timing)",
                p.cycle_time,
                plan_words(c.task_costs),
                p.moves
            );
            if let Some(f) = &p.fewest_moves {
                if f.same_plan {
                    outln!(out, "the fewest-moves plan is the same plan");
                } else {
                    outln!(
                        out,
                        "the fewest-moves plan differs: {} moves, predicted cycle time {:.3} s",
                        f.moves,
                        f.predicted_cycle_time
                    );
                }
            }
        }
        (None, Some(e)) => outln!(out, "predicted cycle time: none: {e}"),
        (None, None) => outln!(
            out,
            "predicted cycle time: none (the layout is not workable)"
        ),
    }
}

/// The sweep's grid and bar.
fn sweep_spec(args: &Args, grid: &str) -> anyhow::Result<SweepSpec> {
    let (x, y) = reach::parse_grid(grid)?;
    let bar = match args.bar {
        None => None,
        Some(b) if (1..=3).contains(&b) => Some(b as u8),
        Some(b) => return Err(ReachError::BarOutOfRange { bar: b }.into()),
    };
    let spec = SweepSpec { x, y, bar };
    spec.validate()?;
    Ok(spec)
}

/// The sweep's grid and place on a stacking cell (`--place NAME`, the index of its place).
fn place_sweep_spec(args: &Args, grid: &str, cell: &Cell) -> anyhow::Result<SweepSpec> {
    let (x, y) = reach::parse_grid(grid)?;
    let bar = match &args.place {
        None => None,
        Some(name) => {
            let index = cell
                .places
                .iter()
                .position(|p| &p.name == name)
                .ok_or_else(|| {
                    let names: Vec<&str> = cell.places.iter().map(|p| p.name.as_str()).collect();
                    planner::cell::CellError::Stacking {
                        subject: format!("--place {name}"),
                        message: format!("no such place: expected one of {}", names.join(", ")),
                    }
                })?;
            Some(u8::try_from(index + 1)?)
        }
    };
    let spec = SweepSpec { x, y, bar };
    spec.validate_for(cell)?;
    Ok(spec)
}

/// A progress bar of `total` layouts on a terminal; hidden otherwise.
fn progress_bar(total: u64) -> ProgressBar {
    if std::io::stderr().is_terminal() {
        let pb = ProgressBar::new(total);
        pb.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} layouts, {eta} left")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        pb
    } else {
        ProgressBar::hidden()
    }
}

/// `--svg` and `--csv`, or their defaults.
fn map_paths(args: &Args) -> (PathBuf, PathBuf) {
    (
        args.svg
            .clone()
            .unwrap_or_else(|| PathBuf::from("reach-sweep.svg")),
        args.csv
            .clone()
            .unwrap_or_else(|| PathBuf::from("reach-sweep.csv")),
    )
}

/// `--sweep GRID --shard K/N`: one part file.
fn run_shard(
    args: &Args,
    grid: &str,
    text: &str,
    cell: &Cell,
    robot: &robots::Robot,
    options: &ReachOptions,
) -> anyhow::Result<ExitCode> {
    let shard = reach::Shard::parse(text)?;
    for (given, flag) in [(&args.svg, "--svg"), (&args.cycle_svg, "--cycle-svg")] {
        if let Some(path) = given {
            anyhow::bail!(
                "{flag} {} with --shard {text}: a shard writes no map, only its part file \
                 (--csv); `tamp reach --merge` draws the maps of the whole sweep",
                path.display()
            );
        }
    }
    let csv = args.csv.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "reach-sweep.part-{}-of-{}.csv",
            shard.index, shard.count
        ))
    });
    let inputs: Vec<&std::path::Path> = [&args.cell, &cell.robot.urdf, &cell.robot.sidecar]
        .into_iter()
        .flatten()
        .map(PathBuf::as_path)
        .collect();
    planner::export::file::check_outputs(&[csv.as_path()], &inputs)?;
    let spec = if cell.is_stacking() {
        place_sweep_spec(args, grid, cell)?
    } else {
        sweep_spec(args, grid)?
    };
    let total = spec.x.count() * spec.y.count();
    let bar_display = progress_bar(shard.indices(total).count() as u64);
    let part = reach::sweep_shard(cell, robot, &spec, shard, options, &|| bar_display.inc(1))?;
    bar_display.finish_and_clear();
    planner::export::file::write(&csv, part.to_csv().as_bytes())?;
    let workable = part.points.iter().filter(|p| p.1.workable).count();
    let mut out = Out::new();
    if args.json {
        outln!(
            out,
            "{}",
            serde_json::json!({
                "shard": [shard.index, shard.count],
                "layouts": part.points.len(),
                "of": total,
                "workable": workable,
                "seconds": part.seconds,
                "threads": rayon::current_num_threads(),
                "csv": csv,
            })
        );
    } else {
        outln!(
            out,
            "shard {}/{}: checked {} of the {total} layouts in {:.3} s on {} threads: {workable} \
             workable; wrote {} (join the parts with `tamp reach --merge`)",
            shard.index,
            shard.count,
            part.points.len(),
            part.seconds,
            rayon::current_num_threads(),
            csv.display()
        );
    }
    out.finish()?;
    Ok(ExitCode::SUCCESS)
}

/// `--merge PART.csv…`: the CSV and maps of the whole sweep.
fn run_merge(args: &Args) -> anyhow::Result<ExitCode> {
    if let Some(s) = &args.shard {
        anyhow::bail!("--shard {s} with --merge: a merge joins every shard's part file");
    }
    if args.limits.parse()? != planner::pipeline::LimitOverride::default() {
        anyhow::bail!(
            "joint-limit flags with --merge: the limits are those of the sweep whose parts \
             are merged"
        );
    }
    let mut parts = Vec::with_capacity(args.merge.len());
    for path in &args.merge {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("cannot read the part file {}: {e}", path.display()))?;
        parts.push(reach::SweepPart::from_csv(
            &path.display().to_string(),
            &text,
        )?);
    }
    let result = reach::merge(&parts)?;
    let (svg, csv) = map_paths(args);
    let cycle_svg = match (result.cycle_time, &args.cycle_svg) {
        (Some(_), path) => Some(
            path.clone()
                .unwrap_or_else(|| PathBuf::from("reach-sweep-cycle-time.svg")),
        ),
        (None, Some(path)) => anyhow::bail!(
            "--cycle-svg {}: the parts have no cycle times (their sweep ran without \
             --cycle-time)",
            path.display()
        ),
        (None, None) => None,
    };
    let mut outputs = vec![svg.as_path(), csv.as_path()];
    outputs.extend(cycle_svg.as_deref());
    let inputs: Vec<&std::path::Path> = args.merge.iter().map(PathBuf::as_path).collect();
    planner::export::file::check_outputs(&outputs, &inputs)?;
    planner::export::file::write(&svg, result.svg().as_bytes())?;
    planner::export::file::write(&csv, result.csv().as_bytes())?;
    if let Some(path) = &cycle_svg {
        planner::export::file::write(path, result.cycle_time_svg().as_bytes())?;
    }
    let mut out = Out::new();
    outln!(
        out,
        "merged {} parts: {} layouts ({} × {}), {} workable; wrote {} and {}{}",
        parts.len(),
        result.points.len(),
        result.nx,
        result.ny,
        result.workable,
        svg.display(),
        csv.display(),
        cycle_svg
            .map(|p| format!(" and {}", p.display()))
            .unwrap_or_default()
    );
    out.finish()?;
    Ok(ExitCode::SUCCESS)
}

fn run_sweep(
    args: &Args,
    grid: &str,
    cell: &Cell,
    robot: &robots::Robot,
    options: &ReachOptions,
) -> anyhow::Result<ExitCode> {
    if let Some(text) = &args.shard {
        return run_shard(args, grid, text, cell, robot, options);
    }
    let cycle_svg = args
        .cycle_svg
        .clone()
        .unwrap_or_else(|| PathBuf::from("reach-sweep-cycle-time.svg"));
    let (svg, csv) = map_paths(args);
    let mut outputs = vec![svg.as_path(), csv.as_path()];
    if options.cycle_time.is_some() {
        outputs.push(&cycle_svg);
    }
    let inputs: Vec<&std::path::Path> = [&args.cell, &cell.robot.urdf, &cell.robot.sidecar]
        .into_iter()
        .flatten()
        .map(PathBuf::as_path)
        .collect();
    planner::export::file::check_outputs(&outputs, &inputs)?;
    let spec = if cell.is_stacking() {
        place_sweep_spec(args, grid, cell)?
    } else {
        sweep_spec(args, grid)?
    };
    let bar_display = progress_bar(spec.x.count() * spec.y.count());
    let result = reach::sweep(cell, robot, &spec, options, &|| bar_display.inc(1))?;
    bar_display.finish_and_clear();
    planner::export::file::write(&svg, result.svg().as_bytes())?;
    planner::export::file::write(&csv, result.csv().as_bytes())?;
    // The cell as given, timed the same way, for comparison with the fastest layout.
    let given = match options.cycle_time {
        Some(costs) => {
            planner::export::file::write(&cycle_svg, result.cycle_time_svg().as_bytes())?;
            if cell.is_stacking() {
                let workable = reach::places::check_place_layout(cell, robot).workable;
                Some(reach::places::place_cycle_time(
                    cell, robot, costs, workable,
                ))
            } else {
                reach::check_layout(cell, robot, options).cycle_time
            }
        }
        None => None,
    };
    let summary = format!(
        "checked {} layouts ({} × {}) in {:.3} s on {} threads: {} workable; wrote {} and {}",
        result.points.len(),
        result.nx,
        result.ny,
        result.seconds,
        rayon::current_num_threads(),
        result.workable,
        svg.display(),
        csv.display()
    );
    let mut out = Out::new();
    let point = |p: &reach::SweepPoint| serde_json::json!({"x": p.x, "y": p.y, "cycle_time": p.cycle_time, "moves": p.moves});
    if args.json {
        let mut value = serde_json::json!({
            "layouts": result.points.len(),
            "workable": result.workable,
            "seconds": result.seconds,
            "threads": rayon::current_num_threads(),
            "svg": svg,
            "csv": csv,
        });
        if let (Some(costs), Some(map)) = (result.cycle_time, value.as_object_mut()) {
            map.insert(
                "cycle_time".into(),
                serde_json::json!({
                    "task_costs": costs,
                    "svg": cycle_svg,
                    "fastest": result.fastest().map(point),
                    "slowest_cycle_time": result.slowest_cycle_time(),
                    "timed": result.points.iter().filter(|p| p.cycle_time.is_some()).count(),
                    "given_cell": given,
                }),
            );
        }
        outln!(out, "{value}");
    } else {
        outln!(out, "{summary}");
        if let Some(costs) = result.cycle_time {
            print_sweep_cycle_times(&mut out, &result, costs, given.as_ref(), &cycle_svg);
        }
    }
    out.finish()?;
    Ok(ExitCode::SUCCESS)
}

fn print_sweep_cycle_times(
    out: &mut Out,
    result: &reach::SweepResult,
    costs: TaskCosts,
    given: Option<&CycleTimeCheck>,
    svg: &std::path::Path,
) {
    let timed = result
        .points
        .iter()
        .filter(|p| p.cycle_time.is_some())
        .count();
    outln!(
        out,
        "cycle times ({}, optimised timing) of {timed} workable layouts; wrote {}",
        plan_words(costs),
        svg.display()
    );
    match result.fastest() {
        Some(p) => {
            outln!(
 out,
            "fastest layout: x {:.3} m, y {:.3} m: {:.3} s ({} moves); slowest workable: {:.3} s",
            p.x,
            p.y,
            p.cycle_time.unwrap_or(f64::NAN),
            p.moves.map_or("?".to_owned(), |m| m.to_string()),
            result.slowest_cycle_time().unwrap_or(f64::NAN)
        )
        }
        None => outln!(out, "fastest layout: none (no workable layout was timed)"),
    }
    let untimed = result.workable - timed;
    if untimed > 0 {
        outln!(
            out,
            "warning: {untimed} workable layouts got no cycle time (see the CSV's reason)"
        );
    }
    match given.map(|c| (c.seconds(), &c.error)) {
        Some((Some(t), _)) => {
            let gain = result
                .fastest()
                .and_then(|p| p.cycle_time)
                .map(|f| format!(" (the fastest layout is {:.3} s shorter)", t - f))
                .unwrap_or_default();
            outln!(out, "the cell as given: {t:.3} s{gain}");
        }
        Some((None, Some(e))) => outln!(out, "the cell as given: no cycle time: {e}"),
        _ => outln!(out, "the cell as given: not workable"),
    }
}

/// `tamp reach` on a stacking cell: every place's poses (`planner::reach::places`). Exit 1 when
/// a place is not workable.
fn places_reach(
    args: &Args,
    cell: &Cell,
    robot: &robots::Robot,
    options: &ReachOptions,
) -> anyhow::Result<ExitCode> {
    if args.bar.is_some() {
        return Err(planner::cell::CellError::Stacking {
            subject: "tamp reach on a stacking cell".into(),
            message: "--bar moves a Hanoi cell's bar; a stacking cell's sweep moves a place (--place NAME) or every place".into(),
        }
        .into());
    }
    if let Some(grid) = &args.sweep {
        return run_sweep(args, grid, cell, robot, options);
    }
    if args.cycle_time {
        return Err(planner::cell::CellError::Stacking {
            subject: "tamp reach --cycle-time on a stacking cell".into(),
            message: "without --sweep there is no layout to compare: tamp plan gives the cell's cycle time (with --task-costs time, of the time-cost plan); --sweep --cycle-time predicts it for every layout of the sweep".into(),
        }
        .into());
    }
    if let Some(name) = &args.place {
        anyhow::bail!("--place {name} needs --sweep: it chooses the place the sweep moves");
    }
    let verdicts = reach::places::check_places(cell, robot);
    let workable = verdicts.iter().all(|v| v.workable);
    let mut out = Out::new();
    if args.json {
        let value = serde_json::json!({ "workable": workable, "places": verdicts });
        outln!(out, "{}", serde_json::to_string_pretty(&value)?);
    } else {
        outln!(
            out,
            "robot {}, {} parts on {} places, TCP heights in mm",
            robot.name,
            cell.parts.len(),
            cell.places.len()
        );
        for v in &verdicts {
            outln!(
                out,
                "place {} at x {:.3} m, y {:.3} m, z {:.3} m: {}",
                v.place,
                v.position[0],
                v.position[1],
                v.position[2],
                if v.workable {
                    "workable"
                } else {
                    "NOT workable"
                }
            );
            for p in &v.poses {
                outln!(
                    out,
                    "  {:<13} z {:7.1}  {} IK solutions{}",
                    p.pose,
                    p.z * 1e3,
                    p.solutions,
                    p.failure
                        .as_ref()
                        .map_or(String::new(), |f| format!(": {f}"))
                );
            }
        }
        outln!(
            out,
            "{}",
            if workable {
                "every place workable"
            } else {
                "NOT workable"
            }
        );
    }
    out.finish()?;
    Ok(if workable {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

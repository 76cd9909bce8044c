//! `tamp plan`: from a cell layout to a validated timed trajectory and a KUKA program.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use planner::cell::Cell;
use planner::export::folder::OutputFolder;
use planner::export::{self, Summary};
use planner::feasibility::LoopReport;
use planner::pipeline::{self, PlanOptions};

use super::modes::{FeasibilityArg, TaskCostsArg, TimingArg};
use super::output::Out;

/// Plan the cell (Hanoi, or a stacking cell's places and parts): learn the task, plan, time and validate the motion, write the files.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Cell layout file (TOML, or JSON by extension); the built-in default cell without it
    /// (cells/default.toml is a commented copy).
    #[arg(long, value_name = "FILE")]
    pub cell: Option<PathBuf>,
    /// Number of discs (overrides the cell's discs.count; a Hanoi cell only).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub discs: Option<usize>,
    /// Output folder: trajectory.json, trajectory.csv, the KRL program NAME.src/.dat and its
    /// modules NAME_Mnn.src/.dat, and tamp's manifest `.tamp-manifest`, written whole. An
    /// existing folder is replaced only when it is empty or tamp wrote it (its manifest matches
    /// every file); anything else is refused.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "DIR",
        default_value = "out"
    )]
    pub output: PathBuf,
    /// Timing, jerk-limited either way: `blended` (the timing layer, stopping only for the
    /// gripper and at detour waypoints; each line top passed without stopping where the line
    /// and the transfer fit together above the bar), `stops` (stop at every waypoint,
    /// S-curves) or `optimised`, the default (each direct retreat-transfer-approach piece
    /// blended with its vertical lines raised above their tops, so that the transfer starts
    /// while the line is still fast, as soon as the carried disc clears the bars; blended where
    /// that does not validate; with motion in the loop, blended, as its time model). Every
    /// timing falls back to a safer one rather than fail.
    #[arg(long, value_name = "MODE", value_enum, default_value_t = TimingArg::Optimised)]
    pub timing: TimingArg,
    /// Which moves the task layer may use: `rules` (the game's rules only) or `motion` (also
    /// asks the motion layer: reach and collision-free transfers in this cell).
    #[arg(long, value_name = "MODE", value_enum, default_value_t = FeasibilityArg::Rules)]
    pub feasibility: FeasibilityArg,
    /// What the task plan minimises: `moves` (fewest moves) or `time` (the motion time of the
    /// moves, i.e. the cycle time; implies motion feasibility).
    #[arg(long, value_name = "COSTS", value_enum, default_value_t = TaskCostsArg::Moves)]
    pub task_costs: TaskCostsArg,
    /// Name of the KRL program (overrides the cell's krl.name): a letter, then letters,
    /// digits or `_`, at most 24 characters.
    #[arg(long, value_name = "NAME")]
    pub krl_name: Option<String>,
    /// Print nothing on success.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Print the summary as JSON.
    #[arg(long, conflicts_with = "quiet")]
    pub json: bool,
    /// Also write `report.html` into the output folder: summary, task sequence, joint plots and
    /// a 3D replay, in one self-contained file.
    #[arg(long)]
    pub report: bool,
    /// Also write the wall-clock planning time per stage and in all to FILE (JSON, in ms);
    /// with `--report` the page shows them. Never in `trajectory.json`, whose bytes do not
    /// change from run to run.
    #[arg(long, value_name = "FILE")]
    pub timings: Option<PathBuf>,
    /// Also write the trajectory as a ROS 2 `control_msgs/action/FollowJointTrajectory` goal
    /// (YAML for `ros2 action send_goal`) to FILE.
    #[arg(long, value_name = "FILE")]
    pub ros2: Option<PathBuf>,
    /// Also write the controller's side of `tamp rsi` into the output folder: the RSI Ethernet
    /// configuration naming this PC's address and port as the controller reaches it, the RSI
    /// context's signal flow and the KRL program `tamp_rsi.src` (absolute mode).
    #[arg(long, value_name = "PC_ADDRESS:PORT")]
    pub rsi: Option<std::net::SocketAddr>,
    /// Replace an output folder that tamp did not write (its contents are kept beside it as
    /// `DIR.replaced-N`, never deleted).
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub limits: super::limit_args::LimitArgs,
}

/// Runs `tamp plan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut cell = match &args.cell {
        Some(path) => Cell::load(path)?,
        None => Cell::default(),
    };
    args.limits.apply_to_cell(&mut cell)?;
    if let Some(name) = &args.krl_name {
        cell.krl.name = name.clone();
    }
    // what the KRL program needs (its names, KUKA's Status and Turn of the robot): refused
    // before any work
    export::krl::precheck(&cell).context("cannot write the KRL program")?;
    let inputs: Vec<&std::path::Path> = [&args.cell, &cell.robot.urdf, &cell.robot.sidecar]
        .into_iter()
        .flatten()
        .map(PathBuf::as_path)
        .collect();
    if let Some(path) = &args.timings {
        check_timings_path(path, &args, &inputs)?;
    }
    let folder = OutputFolder::prepare(&args.output, &inputs, args.force)?;
    let options = PlanOptions {
        discs: args.discs,
        timing: args.timing.into(),
        feasibility: args.feasibility.into(),
        task_costs: args.task_costs.into(),
    };
    let mut plan = plan_cell(&cell, &options, !args.quiet && !args.json)?;
    let krl = export::krl::from_plan(&plan.output).context("cannot write the KRL program")?;
    plan.output.summary.krl = Some(krl.summary.clone());
    let mut files = export::render_all(&plan.output, Some(&krl))?;
    let timings = planner::report::Timings::from_summary(&plan.output.summary);
    if args.report {
        let robot = pipeline::robot_for(&plan.output.cell)?;
        let mut input = planner::report::from_plan(
            &plan.output,
            &robot,
            &planner::report::ReportOptions::default(),
        )?;
        if args.timings.is_some() {
            input.timings = Some(timings.clone());
        }
        files.push(("report.html".to_owned(), planner::report::render(&input)));
    }
    if let Some(server) = args.rsi {
        let rsi = super::rsi::controller_files(&plan.output, server)?;
        files.extend(
            rsi.files()
                .map(|(name, text)| (name.to_owned(), text.to_owned())),
        );
    }
    let kept = folder.write(&files)?;
    if let Some(path) = &args.ros2 {
        export::ros2::write(path, &plan.output, &Default::default())?;
    }
    if let Some(path) = &args.timings {
        export::file::write(path, timings.to_json().as_bytes())
            .with_context(|| format!("cannot write the timings {}", path.display()))?;
    }
    print_result(&args, &plan, kept.as_deref())?;
    Ok(ExitCode::SUCCESS)
}

/// Refuses a `--timings` path that is an input, an output or inside the output folder.
fn check_timings_path(
    path: &std::path::Path,
    args: &Args,
    inputs: &[&std::path::Path],
) -> anyhow::Result<()> {
    let outputs: Vec<&std::path::Path> = [Some(path), args.ros2.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    export::file::check_outputs(&outputs, inputs)?;
    let inside = std::path::absolute(path)
        .ok()
        .and_then(|p| p.parent().map(|d| d.to_owned()))
        .zip(std::path::absolute(&args.output).ok())
        .is_some_and(|(dir, out)| dir == out);
    if inside {
        anyhow::bail!(
            "--timings {}: inside the output folder {}, which tamp writes whole; \
             expected a path outside it",
            path.display(),
            args.output.display()
        );
    }
    Ok(())
}

/// Plans the cell, with a spinner naming the stage on a terminal; a stacking cell's error
/// lists which places and parts the numbers stand for.
fn plan_cell(cell: &Cell, options: &PlanOptions, spinner: bool) -> anyhow::Result<pipeline::Plan> {
    let bar = if spinner && std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new_spinner();
        bar.enable_steady_tick(std::time::Duration::from_millis(80));
        Some(bar)
    } else {
        None
    };
    let result = pipeline::plan_with_progress(cell, options, &mut |stage| {
        if let Some(bar) = &bar {
            bar.set_message(format!("planning: {stage}"));
        }
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    result.with_context(|| {
        if !cell.is_stacking() {
            return "cannot plan the cell".to_owned();
        }
        // the plan's messages number places as bars and parts as discs, from 1
        let list = |names: Vec<String>| {
            names
                .iter()
                .enumerate()
                .map(|(i, n)| format!("{} {n}", i + 1))
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!(
            "cannot plan the cell (bar numbers are its places: {}; disc numbers its parts: {})",
            list(
                (1..=cell.place_count())
                    .map(|i| cell.place_name(i))
                    .collect()
            ),
            list((1..=cell.part_count()).map(|i| cell.part_name(i)).collect())
        )
    })
}

/// Prints the summary (or the JSON summary) and notes a replaced folder.
fn print_result(
    args: &Args,
    plan: &pipeline::Plan,
    kept: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    let s = &plan.output.summary;
    let mut out = Out::new();
    if args.json {
        let mut value = serde_json::to_value(s)?;
        if let Some(map) = value.as_object_mut() {
            // wall-clock figures: printed, never written into trajectory.json
            map.insert("planning_time".into(), s.planning_time.into());
            map.insert("stages".into(), serde_json::to_value(&s.stages)?);
            if let Some(r) = &plan.in_the_loop {
                map.insert("in_the_loop".into(), serde_json::to_value(r)?);
            }
            if let Some(p) = &plan.stack_program {
                map.insert("part_moves".into(), serde_json::to_value(part_moves(p))?);
            }
            if let Some(k) = kept {
                map.insert("replaced_kept_in".into(), serde_json::to_value(k)?);
            }
        }
        outln!(out, "{}", serde_json::to_string_pretty(&value)?);
    } else if !args.quiet {
        print_summary(&mut out, s, &args.output, plan.stack_program.as_ref());
        if let Some(r) = &plan.in_the_loop {
            print_loop(&mut out, r);
        }
    }
    if let Some(k) = kept {
        eprintln!(
            "note: {} was not tamp's output; its contents are kept in {}",
            args.output.display(),
            k.display()
        );
    }
    out.finish()?;
    Ok(())
}

/// `1 move`, `7 moves`.
fn count(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

/// A stacking program's moves by name: `part_4 input -> buffer`.
fn part_moves(p: &task::stacking::StackProgram) -> Vec<String> {
    let name = |list: &[String], i: usize| list.get(i).cloned().unwrap_or_default();
    p.steps
        .chunks(4)
        .filter_map(|c| match c {
            [_, task::stacking::StackStep::Pick { part, place, .. }, _, task::stacking::StackStep::Place { place: to, .. }] => {
                Some(format!(
                    "{} {} -> {}",
                    name(&p.parts, *part),
                    name(&p.places, *place),
                    name(&p.places, *to)
                ))
            }
            _ => None,
        })
        .collect()
}

fn print_summary(
    out: &mut Out,
    s: &Summary,
    dir: &std::path::Path,
    stacking: Option<&task::stacking::StackProgram>,
) {
    let pieces = match stacking {
        Some(p) => format!(
            "{} on {}",
            count(p.parts.len(), "part"),
            count(p.places.len(), "place")
        ),
        None => count(s.discs, "disc"),
    };
    outln!(
        out,
        "plan: {}, {}, {}",
        pieces,
        count(s.moves, "move"),
        count(s.waypoints, "waypoint")
    );
    if let Some(p) = stacking {
        outln!(out, "moves: {}", part_moves(p).join(", "));
    }
    outln!(out,
        "cycle time: {:.3} s (point to point with a stop at every waypoint: {:.3} s with jerk-limited S-curves, ratio {:.3}; {:.3} s with trapezoids, jerk unbounded, ratio {:.3})",
        s.cycle_time,
        s.point_to_point_cycle_time,
        s.cycle_time_ratio,
        s.trapezoid_cycle_time,
        s.trapezoid_ratio
    );
    let stages: Vec<String> = s
        .stages
        .iter()
        .map(|t| format!("{} {:.1} ms", t.stage, t.seconds * 1e3))
        .collect();
    outln!(
        out,
        "planning time: {:.1} ms ({})",
        s.planning_time * 1e3,
        stages.join(", ")
    );
    let m = &s.worst_limit_margin;
    // A margin the validation accepted (within its 1e-6 tolerance) is shown as 0.0 %, never "-0.0 %".
    let percent = if m.margin > -1e-6 {
        (m.margin * 100.0).max(0.0)
    } else {
        m.margin * 100.0
    };
    outln!(
        out,
        "worst limit margin: {:.1} % of the {} limit of {} at t = {:.3} s",
        percent,
        m.quantity,
        m.joint,
        m.time
    );
    match &s.least_clearance {
        Some(c) => outln!(
            out,
            "least clearance: {:.1} mm between {} and {} at t = {:.3} s",
            c.distance * 1e3,
            c.body_a,
            c.body_b,
            c.time
        ),
        None => {
            outln!(out, "least clearance: not checked");
        }
    }
    outln!(
        out,
        "line tops: {} of {} passed without stopping{}",
        s.line_tops_passed,
        s.line_tops,
        if s.line_tops_fallback {
            " (the passed corners did not validate: timed again stopping at every top)"
        } else {
            ""
        }
    );
    if s.stops_fallback {
        outln!(
            out,
            "timing: the plan as timed did not validate: timed again with a stop at every waypoint"
        );
    }
    if !s.pieces.is_empty() {
        print_pieces(out, &s.pieces);
    }
    for z in &s.speed_zones {
        outln!(
            out,
            "speed zone {}: TCP at most {:.3} m/s inside (limit {:.3} m/s), {:.3} s inside",
            z.zone,
            z.peak_speed,
            z.max_speed,
            z.time_inside
        );
    }
    outln!(
        out,
        "samples: {} every {} ms; written to {}",
        s.samples,
        s.sample_period * 1e3,
        dir.display()
    );
}

/// The pieces' timings: how many of each, then every piece's.
fn print_pieces(out: &mut Out, pieces: &[planner::export::PieceTime]) {
    let mut kinds: Vec<(&str, usize, f64)> = Vec::new();
    for p in pieces {
        match kinds.iter_mut().find(|k| k.0 == p.timing) {
            Some(k) => {
                k.1 += 1;
                k.2 += p.duration;
            }
            None => kinds.push((&p.timing, 1, p.duration)),
        }
    }
    let counts: Vec<String> = kinds
        .iter()
        .map(|(name, n, t)| format!("{n} {name} ({t:.3} s)"))
        .collect();
    outln!(out, "pieces: {} timed: {}", pieces.len(), counts.join(", "));
    let each: Vec<String> = pieces
        .iter()
        .enumerate()
        .map(|(i, p)| format!("{} {} {:.3} s", i + 1, p.timing, p.duration))
        .collect();
    outln!(out, "piece times: {}", each.join("; "));
}

fn print_loop(out: &mut Out, r: &LoopReport) {
    let c = &r.calls;
    outln!(
 out,
        "motion in the loop: {} motion-layer calls ({} lines, {} transfers, {} timings), {} cache hits",
        c.total(),
        c.lines,
        c.transfers,
        c.timings,
        c.cache_hits
    );
    if let Some(t) = r.predicted_cycle_time {
        outln!(
            out,
            "predicted cycle time (task costs, timed as planned): {t:.3} s"
        );
    }
    if let Some(f) = &r.fewest_moves {
        if f.same_plan {
            outln!(
                out,
                "the fewest-moves plan is the same plan ({})",
                count(f.moves, "move")
            );
        } else {
            outln!(
 out,
                "the fewest-moves plan differs: {}, predicted cycle time {:.3} s (time costs: {}{})",
                count(f.moves, "move"),
                f.predicted_cycle_time,
                count(r.moves, "move"),
                r.predicted_cycle_time
                    .map(|t| format!(", {t:.3} s, {:.1} % shorter", 100.0 * (1.0 - t / f.predicted_cycle_time)))
                    .unwrap_or_default()
            );
        }
    }
    if !r.post_converged {
        outln!(
            out,
            "warning: the post-optimisation stopped before its fixed point"
        );
    }
    if r.avoided.is_empty() {
        outln!(out, "avoided moves: none");
    } else {
        outln!(out, "avoided moves ({}):", r.avoided.len());
        for m in &r.avoided {
            outln!(
                out,
                "  {} ({} move geometr{}, e.g. {})",
                m.message,
                m.count,
                if m.count == 1 { "y" } else { "ies" },
                m.example()
            );
        }
    }
}

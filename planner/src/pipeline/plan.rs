//! The orchestrator: the stage chain of `tamp plan`.

use std::time::Instant;

use robots::Robot;
use task::TaskProgram;

use super::builder::Builder;
use super::poses::{approach_joints, ApproachSolution};
use super::robot::robot_for;
use super::sample::sample;
use super::scene::build_scene;
use super::segments::{joint_s_curve, joint_trapezoid_duration, zoned, Segment};
use super::task::task_spec;
use super::timing::{
    timed_blended, timed_pieces, Piece, PieceTimer, PieceTiming, Timed, TopCorner,
};
use super::validation::{validate_collisions, validate_limits, validate_zones};
use super::PlanError;
use crate::cell::Cell;
use crate::export::{
    Event, KrlStep, LeastClearance, LimitMargin, PlanOutput, Sample, StageTime, Summary, ZoneSpeed,
};

/// How the joint path is timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimingMode {
    /// The timing layer (`motion::timing::retime`): jerk-limited, stopping for the gripper,
    /// passing the tops of the lines without stopping where the motions fit together near the
    /// top (`TopCorner`), not stopping at the waypoints in between; a detour piece timed as
    /// one smooth path through (or past) its waypoints where that is certified collision-free
    /// and faster (`detours`; without motion in the loop), else stopping at each detour
    /// waypoint.
    Blended,
    /// Stop at every waypoint: synchronised S-curves for transfers, S-curves along the line
    /// for approach and retreat.
    Stops,
    /// Each direct gripper-to-gripper piece (retreat line, transfer, approach line) blended
    /// with its lines raised above their tops (`raised`: the transfer starts while the line
    /// is still fast, once the carried disc clears the bars, `TopCorner::cleared`); a direct
    /// piece that cannot be raised as one path through its waypoints timed time-optimally by
    /// the convex program (`motion::timing::retime_checked`, jerk-limited) where that is
    /// faster; a detour piece with its lines raised and its waypoints dropped where that is
    /// certified collision-free (`detours`), else its smooth detour; other pieces, and any
    /// piece whose plan does not validate, blended (then
    /// stopping at its line tops, then the whole plan with stops). In a cell with speed
    /// zones the raised pieces and the detours' are slowed down for them as the blended ones
    /// are (a raised piece kept where that is faster than blended). With motion in the loop
    /// (motion feasibility or time costs) the loop's time model times the pieces the same
    /// way, so the predicted cycle time is the planned one.
    ///
    /// The default, as for `tamp plan` and the Python package: its cycle times are the
    /// shortest (the default cell, n = 3: 17.185 s against blended's 18.6 s).
    #[default]
    Optimised,
}

/// Options of [`plan`] beyond the cell.
#[derive(Debug, Clone, Default)]
pub struct PlanOptions {
    /// Override of the cell's disc count.
    pub discs: Option<usize>,
    /// How the path is timed.
    pub timing: TimingMode,
    /// Which moves the task layer may use: the rules only, or also what the motion layer can do.
    pub feasibility: crate::feasibility::Feasibility,
    /// What the task layer minimises: moves, or motion time.
    pub task_costs: crate::feasibility::TaskCosts,
}

/// A finished plan: the files' content and the task program it came from.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Everything the exporters write.
    pub output: PlanOutput,
    /// The task program.
    pub program: TaskProgram,
    /// What motion in the loop did (`None` for rules-only, fewest moves).
    pub in_the_loop: Option<crate::feasibility::LoopReport>,
    /// A stacking cell's program with the names of its places and parts (`None` for Hanoi).
    pub stack_program: Option<task::stacking::StackProgram>,
}

/// Plans the whole cell: learning, poses, IK, segments, timing, validation, scene.
///
/// # Errors
/// [`PlanError`] for an invalid cell, an unreachable pose (which disc, bar, level, why), a
/// configuration change along a line, or a limit broken by a sample.
pub fn plan(cell: &Cell, options: &PlanOptions) -> Result<Plan, PlanError> {
    plan_with_progress(cell, options, &mut |_| {})
}

/// [`plan`], calling `progress` with the name of each stage as it starts. The stage chain:
/// cell (validated once, its robot) → poses (approach IK, once) → task (spec, program, with
/// motion in the loop if asked) → motion (lines and transfers into one path) → timing →
/// validation (falling back to stops at the line tops once) → scene → [`PlanOutput`].
///
/// On a stacking cell an error that numbers a disc and a bar names the part and the place
/// ([`PlanError::named`]).
pub fn plan_with_progress(
    cell: &Cell,
    options: &PlanOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<Plan, PlanError> {
    plan_stages(cell, options, progress).map_err(|e| e.named(cell))
}

/// The stage chain of [`plan_with_progress`].
fn plan_stages(
    cell: &Cell,
    options: &PlanOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<Plan, PlanError> {
    let started = Instant::now();
    let mut clock = StageClock::default();
    progress("cell");
    let (cell, robot, above) = cell_stage(cell, options)?;
    clock.done("cell");

    progress("task");
    let (program, in_the_loop, stack_program) = task_stage(&cell, &robot, &above, options)?;
    clock.done("task");

    progress("motion");
    let (mut b, moves) = Builder::for_program(&cell, &robot, &above, &program)?;
    // the in-the-loop time model times detours as this does (`MotionModel::detour_time`), so
    // that a plan's predicted cycle time is the planned one
    let raised = (options.timing == TimingMode::Optimised).then(|| TopCorner::cleared(&cell));
    b.smooth_detours(raised.as_ref())?;
    clock.done("motion");

    progress("timing");
    let corner = TopCorner::for_cell(&cell);
    let mut timer = PieceTimer::new(
        &robot,
        &b.zones,
        corner,
        cell.motion.sample_period,
        PieceTiming::Optimised,
    )
    .with_raised_rule(TopCorner::cleared(&cell));
    let mode = options.timing;
    let (pieces, timed) = time_path(&robot, &cell, &b, mode, &corner, &mut timer)?;
    let (p2p, trapezoids) = reference_cycle_times(&robot, &b);
    clock.done("timing");

    progress("validation");
    let validated = validate_with_fallback(&robot, &cell, &b, mode, &pieces, &mut timer, timed)?;
    clock.done("validation");

    progress("scene");
    let scene = build_scene(
        &cell,
        &robot,
        &validated.timed.events,
        validated.timed.cycle_time,
    );
    clock.done("scene");

    let summary = summary(
        &cell,
        &b,
        mode,
        moves,
        (p2p, trapezoids),
        &validated,
        started,
        clock.stages,
    );
    let Timed {
        points,
        events,
        krl,
        ..
    } = validated.timed;
    let output = PlanOutput {
        joint_names: robot.chain.joint_names().to_vec(),
        points,
        events,
        cell: cell.resolved(),
        summary,
        scene,
        krl,
    };
    Ok(Plan {
        output,
        program,
        in_the_loop,
        stack_program,
    })
}

/// The cell stage: the disc count override, the cell validated once and its work bounded,
/// its robot, the approach IK (solved once) and every place checked in reach.
fn cell_stage(
    cell: &Cell,
    options: &PlanOptions,
) -> Result<(Cell, Robot, Vec<ApproachSolution>), PlanError> {
    if options.discs.is_some() && cell.is_stacking() {
        return Err(PlanError::Cell(crate::cell::CellError::Stacking {
            subject: "--discs".into(),
            message: "a stacking cell's parts are its [[parts]]; the disc count is a Hanoi cell's"
                .into(),
        }));
    }
    let cell = match options.discs {
        Some(n) => cell.clone().with_discs(n),
        None => cell.clone(),
    };
    cell.validate()?;
    super::budget::check_before(&cell)?;
    let robot = robot_for(&cell)?;
    let above = approach_joints(&cell, &robot);
    super::poses::places_in_reach(&cell, &robot, &above)?;
    Ok((cell, robot, above))
}

/// What the task stage gives: the program, what motion in the loop did, and a stacking
/// cell's program with its names.
type TaskStage = (
    TaskProgram,
    Option<crate::feasibility::LoopReport>,
    Option<task::stacking::StackProgram>,
);

/// The task stage: the program learned (or searched, for a stacking cell) under the rules,
/// with motion in the loop and time costs when asked.
fn task_stage(
    cell: &Cell,
    robot: &Robot,
    above: &[ApproachSolution],
    options: &PlanOptions,
) -> Result<TaskStage, PlanError> {
    // the loop's time model times the pieces as the plan's timing does (raised or blended)
    let raised = options.timing == TimingMode::Optimised;
    Ok(if cell.is_stacking() {
        let rules_only = options.feasibility == crate::feasibility::Feasibility::Rules
            && options.task_costs == crate::feasibility::TaskCosts::Moves;
        if rules_only {
            let (program, stack) = super::task::stacking_program(cell)?;
            (program, None, Some(stack))
        } else {
            let (stack, report) = crate::feasibility::stacking_task_program(
                cell,
                robot,
                above,
                (options.task_costs, raised),
            )?;
            (
                super::task::task_program_of(cell, &stack),
                Some(report),
                Some(stack),
            )
        }
    } else {
        let (spec, learn) = task_spec(cell);
        let (program, in_the_loop) = crate::feasibility::task_program(
            cell,
            robot,
            above,
            &spec,
            &learn,
            options.feasibility,
            (options.task_costs, raised),
        )?;
        (program, in_the_loop, None)
    })
}

/// The wall-clock time of each stage, as the summary lists them.
struct StageClock {
    since: Instant,
    stages: Vec<StageTime>,
}

impl Default for StageClock {
    fn default() -> Self {
        Self {
            since: Instant::now(),
            stages: Vec::new(),
        }
    }
}

impl StageClock {
    /// Ends the stage `name`; the next one starts now.
    fn done(&mut self, name: &str) {
        self.stages.push(StageTime {
            stage: name.into(),
            seconds: self.since.elapsed().as_secs_f64(),
        });
        self.since = Instant::now();
    }
}

/// The timing stage: the builder's path timed as `mode` says; the pieces it was timed in
/// (blended, optimised) and what the timing gives ([`Timed`]: samples, cycle time, the events
/// and KRL steps as timed). The builder is not changed. `timer` times the optimised pieces
/// (and keeps them for the validation's fallbacks).
fn time_path(
    robot: &Robot,
    cell: &Cell,
    b: &Builder,
    mode: TimingMode,
    corner: &TopCorner,
    timer: &mut PieceTimer,
) -> Result<(Vec<Piece>, Timed), PlanError> {
    let mut pieces = b.pieces.clone();
    pieces.push(b.current.clone());
    Ok(match mode {
        TimingMode::Stops => (Vec::new(), timed_stops(robot, cell, b)?),
        TimingMode::Blended => {
            let timed = timed_blended(robot, cell, b, &pieces, Some(corner))?;
            (pieces, timed)
        }
        TimingMode::Optimised => {
            let timed = timed_pieces(timer, cell, b, &pieces)?;
            (pieces, timed)
        }
    })
}

/// The stop-everywhere timing of the builder's segments.
fn timed_stops(robot: &Robot, cell: &Cell, b: &Builder) -> Result<Timed, PlanError> {
    let total: f64 = b.segments.iter().map(Segment::duration).sum();
    super::budget::check_duration(total, cell.motion.sample_period)?;
    Ok(Timed {
        points: sample(robot, &b.segments, cell.motion.sample_period),
        cycle_time: total,
        events: b.events.clone(),
        krl: b.krl.clone(),
        runs: Vec::new(),
    })
}

/// The time an error of the validation names, if it names one.
fn error_time(e: &PlanError) -> Option<f64> {
    match e {
        PlanError::LimitExceeded { time, .. }
        | PlanError::ZoneSpeedExceeded { time, .. }
        | PlanError::Collision { time, .. } => Some(*time),
        _ => None,
    }
}

/// The point-to-point references of the summary: the same waypoints with a stop at each,
/// every segment a synchronised joint-space S-curve, and the same as trapezoids \[s\].
fn reference_cycle_times(robot: &Robot, b: &Builder) -> (f64, f64) {
    let (mut p2p, mut trapezoids) = (0.0, 0.0);
    for (seg, &factor) in b.segments.iter().zip(&b.zone_factors) {
        let (s_curve, trapezoid) = match seg {
            Segment::Joint { q0, q1, .. } | Segment::Line { q0, q1, .. } => {
                // the references keep the zones too, as the planned motions do: each segment
                // capped near the zones, or else slowed as a whole, as its own S-curve needs.
                // A joint segment is that S-curve, zoned already; a line's is zoned here.
                let profile = joint_s_curve(q0, q1, &robot.limits);
                let (capped, slower) = match seg {
                    Segment::Joint { capped, .. } => (capped.clone(), factor),
                    _ => match zoned(
                        robot,
                        &b.zones,
                        Segment::Joint {
                            q0: *q0,
                            q1: *q1,
                            profile,
                            capped: None,
                        },
                    ) {
                        (Segment::Joint { capped, .. }, f) => (capped, f),
                        (_, f) => (None, f),
                    },
                };
                let trapezoid = joint_trapezoid_duration(q0, q1, &robot.limits);
                match capped {
                    // the trapezoid keeps its ratio to the S-curve
                    Some(c) => (c.duration, c.duration / profile.duration * trapezoid),
                    None => (slower * profile.duration, slower * trapezoid),
                }
            }
            Segment::Dwell { duration, .. } => (*duration, *duration),
        };
        p2p += s_curve;
        trapezoids += trapezoid;
    }
    (p2p, trapezoids)
}

/// What the validation stage passes on: the timing it validated, and its figures.
struct Validated {
    timed: Timed,
    worst: LimitMargin,
    speed_zones: Vec<ZoneSpeed>,
    least: LeastClearance,
    checks: usize,
    fallback: bool,
    stops_fallback: bool,
    line_tops_passed: usize,
}

/// The validation stage: limits, zones and collisions of the samples; should it refuse a
/// blended plan with passed tops (a fixture the top rule knows nothing of), the plan is timed
/// again stopping at every top and validated again. Should it refuse an optimised plan, the
/// piece at the time the validation names is timed the next safer way ([`PieceTiming`]) and
/// the plan validated again. A plan that is still refused is timed with stops at every
/// waypoint, as [`TimingMode::Stops`]: raising a limit never makes a plan fail.
fn validate_with_fallback(
    robot: &Robot,
    cell: &Cell,
    b: &Builder,
    mode: TimingMode,
    pieces: &[Piece],
    timer: &mut PieceTimer,
    mut timed: Timed,
) -> Result<Validated, PlanError> {
    let period = cell.motion.sample_period;
    let zones = b.zones.clone();
    let validate = |points: &[Sample], events: &[Event]| -> Result<_, PlanError> {
        let worst = validate_limits(robot, points)?;
        let speed_zones = validate_zones(robot, &zones, points, period)?;
        let (least, checks) = validate_collisions(cell, robot, points, events)?;
        Ok((worst, speed_zones, least, checks))
    };
    let mut validated = validate(&timed.points, &timed.events);
    let mut fallback = false;
    if mode == TimingMode::Optimised {
        // every demotion makes one distinct piece safer: at most twice per piece
        for _ in 0..2 * pieces.len() {
            let Err(e) = &validated else { break };
            let Some(piece) = error_time(e).and_then(|t| timed.piece_at(t)) else {
                break;
            };
            if !timer.demote(&pieces[piece]) {
                break;
            }
            timed = timed_pieces(timer, cell, b, pieces)?;
            validated = validate(&timed.points, &timed.events);
            fallback = true;
        }
    }
    if validated.is_err() && mode == TimingMode::Blended && timed.tops_passed(b) > 0 {
        timed = timed_blended(robot, cell, b, pieces, None)?;
        validated = validate(&timed.points, &timed.events);
        fallback = true;
    }
    let mut stops_fallback = false;
    if validated.is_err() && mode != TimingMode::Stops {
        timed = timed_stops(robot, cell, b)?;
        validated = validate(&timed.points, &timed.events);
        fallback = true;
        stops_fallback = true;
    }
    let line_tops_passed = timed.tops_passed(b);
    let (worst, speed_zones, least, checks) = validated?;
    Ok(Validated {
        timed,
        worst,
        speed_zones,
        least,
        checks,
        fallback,
        stops_fallback,
        line_tops_passed,
    })
}

/// Per piece, how it was timed and its motion time: the optimised timing's pieces, or those of
/// the stop-everywhere timing (between the gripper dwells).
fn piece_times(cell: &Cell, timed: &Timed) -> Vec<crate::export::PieceTime> {
    let named = timed.piece_times();
    if !named.is_empty() {
        return named
            .into_iter()
            .map(|p| crate::export::PieceTime {
                timing: p.timing.into(),
                duration: p.duration,
            })
            .collect();
    }
    let dwell = cell.motion.gripper_dwell;
    let mut starts = vec![0.0];
    starts.extend(timed.events.iter().map(|e| e.time + dwell));
    let mut ends: Vec<f64> = timed.events.iter().map(|e| e.time).collect();
    ends.push(timed.cycle_time);
    starts
        .iter()
        .zip(ends)
        .map(|(s, e)| crate::export::PieceTime {
            timing: "stops".into(),
            duration: e - s,
        })
        .filter(|p| p.duration > 0.0)
        .collect()
}

/// The summary of a validated plan.
#[allow(clippy::too_many_arguments)]
fn summary(
    cell: &Cell,
    b: &Builder,
    mode: TimingMode,
    moves: usize,
    (p2p, trapezoids): (f64, f64),
    v: &Validated,
    started: Instant,
    stages: Vec<StageTime>,
) -> Summary {
    let cycle_time = v.timed.cycle_time;
    let waypoints = v
        .timed
        .krl
        .iter()
        .filter(|s| matches!(s, KrlStep::Ptp { .. }))
        .count();
    Summary {
        discs: cell.part_count(),
        moves,
        cycle_time,
        point_to_point_cycle_time: p2p,
        cycle_time_ratio: if p2p > 0.0 { cycle_time / p2p } else { 1.0 },
        trapezoid_cycle_time: trapezoids,
        trapezoid_ratio: if trapezoids > 0.0 {
            cycle_time / trapezoids
        } else {
            1.0
        },
        planning_time: started.elapsed().as_secs_f64(),
        stages,
        samples: v.timed.points.len(),
        sample_period: cell.motion.sample_period,
        waypoints,
        worst_limit_margin: v.worst.clone(),
        least_clearance: Some(v.least.clone()),
        collision_checks: v.checks,
        line_tops: b.top_steps.len(),
        line_tops_passed: v.line_tops_passed,
        line_tops_fallback: v.fallback,
        stops_fallback: v.stops_fallback,
        pieces: if mode == TimingMode::Optimised
            || v.stops_fallback
            || v.timed
                .runs
                .iter()
                .any(|r| matches!(r.1, Some((PieceTiming::Detour, _))))
        {
            piece_times(cell, &v.timed)
        } else {
            Vec::new()
        },
        speed_zones: v.speed_zones.clone(),
        krl: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::EventKind;
    use crate::pipeline::timing::tests::jerk_ratios;
    use crate::pipeline::{approach_joints, robot_for, task_spec};

    /// The timing stage leaves the builder as it was and gives the events and KRL steps timed.
    #[test]
    fn timing_gives_its_result_without_writing_back() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        let above = approach_joints(&cell, &robot);
        let (spec, learn) = task_spec(&cell);
        let sequence = task::solve(&spec, &learn).unwrap().optimised;
        let program = task::TaskProgram::from_sequence(2, &sequence);
        let (b, moves) = Builder::for_program(&cell, &robot, &above, &program).unwrap();
        assert_eq!(moves, 3);
        let (events, krl) = (b.events.clone(), b.krl.clone());
        let corner = TopCorner::for_cell(&cell);
        let mut timer = PieceTimer::new(&robot, &b.zones, corner, 0.004, PieceTiming::Optimised);
        let (pieces, timed) =
            time_path(&robot, &cell, &b, TimingMode::Blended, &corner, &mut timer).unwrap();
        assert_eq!((b.events.clone(), b.krl.clone()), (events.clone(), krl));
        assert_eq!(pieces.len(), events.len() + 1);
        // the events at the ends of the timed pieces, in order, within the cycle
        assert_eq!(timed.events.len(), events.len());
        assert!(timed.events.windows(2).all(|w| w[0].time < w[1].time));
        assert!(timed.events.last().unwrap().time < timed.cycle_time);
        assert!(timed.tops_passed(&b) <= b.top_steps.len());
        let last = timed.points.last().unwrap();
        assert!((last.time - timed.cycle_time).abs() < 1e-9);
        // stopping at every waypoint takes longer, and keeps the builder's events
        let (none, stops) =
            time_path(&robot, &cell, &b, TimingMode::Stops, &corner, &mut timer).unwrap();
        assert!(none.is_empty());
        assert_eq!(stops.events, events);
        assert!(stops.cycle_time > timed.cycle_time);
    }

    #[test]
    fn default_cell_plans_seven_moves_within_limits() {
        let plan = plan(&Cell::default(), &PlanOptions::default()).unwrap();
        let s = &plan.output.summary;
        assert_eq!(s.moves, 7);
        assert_eq!(plan.output.events.len(), 14);
        assert!(s.worst_limit_margin.margin >= 0.0);
        let (reported, between) = jerk_ratios(&plan, &robot_for(&plan.output.cell).unwrap());
        assert!(
            reported <= 1.0 + 1e-9 && between <= 1.0 + 1e-6,
            "{reported} {between}"
        );
        assert!(
            s.cycle_time > 1.0 && s.cycle_time < 60.0,
            "{}",
            s.cycle_time
        );
        // consecutive samples move every joint by little (no configuration jump)
        for w in plan.output.points.windows(2) {
            for i in 0..6 {
                assert!((w[1].positions[i] - w[0].positions[i]).abs() < 0.05);
            }
        }
        // every pick and place happens with the TCP on the disc's centre
        let robot = robot_for(&plan.output.cell).unwrap();
        let mut counts = [3usize, 0, 0];
        for e in &plan.output.events {
            let p = plan
                .output
                .points
                .iter()
                .find(|p| (p.time - e.time).abs() < 0.5 * s.sample_period + 1e-9 || p.time > e.time)
                .unwrap();
            let tcp = robot.tcp_pose(&p.positions).translation.vector;
            let bar = usize::from(e.bar);
            let level = match e.kind {
                EventKind::Pick => {
                    counts[bar - 1] -= 1;
                    counts[bar - 1]
                }
                EventKind::Place => {
                    counts[bar - 1] += 1;
                    counts[bar - 1] - 1
                }
            };
            let want = plan.output.cell.disc_center(bar, level).coords;
            assert!((tcp - want).norm() < 2e-3, "{e:?}: {tcp} vs {want}");
        }
        assert_eq!(counts, [0, 0, 3]);
    }

    /// Raising a limit never makes a feasible plan fail: the velocity, acceleration and jerk
    /// limits each raised by a factor of 1 … 1,000 (log-uniform; capped at the physical
    /// ranges a cell may give, `robots::limits::RANGES`), in every timing, plan and validate.
    mod raised_limits {
        use super::*;
        use proptest::prelude::*;
        use proptest::test_runner::{Config, RngSeed};

        proptest! {
            #![proptest_config(Config {
                cases: 6,
                failure_persistence: None,
                rng_seed: RngSeed::Fixed(15),
                ..Config::default()
            })]
            #[test]
            fn raising_a_limit_never_makes_a_feasible_plan_fail(
                v in 0.0f64..3.0,
                a in 0.0f64..3.0,
                j in 0.0f64..3.0,
                mode in 0usize..3,
            ) {
                let mut cell = Cell::default().with_discs(1);
                let base = robot_for(&cell).unwrap().limits;
                let [speed, acceleration, jerk] = robots::limits::RANGES;
                let up = |x: [f64; 6], e: f64, most: f64| x.map(|x| (x * 10f64.powf(e)).min(most));
                cell.limits.max_velocity = Some(up(base.max_velocity, v, speed.1));
                cell.limits.max_acceleration = Some(up(base.max_acceleration, a, acceleration.1));
                cell.limits.max_jerk = Some(up(base.max_jerk, j, jerk.1));
                let timing = [TimingMode::Blended, TimingMode::Stops, TimingMode::Optimised][mode];
                let options = PlanOptions { timing, ..PlanOptions::default() };
                let planned = plan(&cell, &options);
                prop_assert!(planned.is_ok(), "{timing:?} at 10^{v:.2}, 10^{a:.2}, 10^{j:.2}: {:?}", planned.err());
            }
        }

        #[test]
        fn a_hundred_times_the_jerk_limit_plans() {
            // the case: blended, its passed corners refused (A2's jerk), timed again
            let mut cell = Cell::default();
            let base = robot_for(&cell).unwrap().limits;
            cell.limits.max_jerk = Some(base.max_jerk.map(|x| 100.0 * x));
            let blended = PlanOptions {
                timing: TimingMode::Blended,
                ..PlanOptions::default()
            };
            let planned = plan(&cell, &blended).unwrap();
            assert!(planned.output.summary.line_tops_fallback);
        }
    }
}

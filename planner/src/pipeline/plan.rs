//! The orchestrator: the stage chain of `tamp plan`.

use std::time::Instant;

use motion::timing::JointPath;
use task::{TaskProgram, TaskStep};

use super::builder::Builder;
use super::poses::{approach_error, approach_joints};
use super::robot::{robot_for, HOME};
use super::sample::sample;
use super::scene::build_scene;
use super::segments::{joint_s_curve, joint_trapezoid_duration, zoned, Segment};
use super::task::task_spec;
use super::timing::{timed_blended, Piece, TopCorner};
use super::validation::{validate_collisions, validate_limits, validate_zones};
use super::world::planning_world;
use super::PlanError;
use crate::cell::Cell;
use crate::export::{Event, EventKind, KrlStep, PlanOutput, Point, StageTime, Summary};

/// How the joint path is timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimingMode {
    /// The timing layer (`motion::timing::retime`): jerk-limited, stopping for the gripper and
    /// at each detour waypoint, passing the tops of the lines without stopping where the
    /// motions fit together near the top (`TopCorner`), not stopping at the waypoints in
    /// between.
    #[default]
    Blended,
    /// Stop at every waypoint: synchronised S-curves for transfers, S-curves along the line
    /// for approach and retreat.
    Stops,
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
}

/// Plans the whole cell: learning, poses, IK, segments, timing, validation, scene.
///
/// # Errors
/// [`PlanError`] for an invalid cell, an unreachable pose (which disc, bar, level, why), a
/// configuration change along a line, or a limit broken by a sample.
pub fn plan(cell: &Cell, options: &PlanOptions) -> Result<Plan, PlanError> {
    plan_with_progress(cell, options, &mut |_| {})
}

/// [`plan`], calling `progress` with the name of each stage as it starts.
pub fn plan_with_progress(
    cell: &Cell,
    options: &PlanOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<Plan, PlanError> {
    let started = Instant::now();
    let mut stages = Vec::new();
    let stage = |name: &str, since: &mut Instant, stages: &mut Vec<StageTime>| {
        stages.push(StageTime {
            stage: name.into(),
            seconds: since.elapsed().as_secs_f64(),
        });
        *since = Instant::now();
    };
    let mut clock = Instant::now();
    progress("cell");
    let cell = match options.discs {
        Some(n) => cell.clone().with_discs(n),
        None => cell.clone(),
    };
    cell.validate()?;
    let robot = robot_for(&cell)?;
    stage("cell", &mut clock, &mut stages);

    progress("task");
    let n = cell.discs.count;
    let (spec, learn) = task_spec(&cell);
    let (program, in_the_loop) = crate::feasibility::task_program(
        &cell,
        &robot,
        &spec,
        &learn,
        options.feasibility,
        options.task_costs,
    )?;
    stage("task", &mut clock, &mut stages);

    progress("motion");
    let mut b = Builder {
        cell: &cell,
        robot: &robot,
        segments: Vec::new(),
        krl: Vec::new(),
        events: Vec::new(),
        time: 0.0,
        q: HOME,
        pieces: Vec::new(),
        current: Piece {
            path: JointPath::with_stops(Vec::new(), Vec::new()),
            tops: Vec::new(),
        },
        top_steps: Vec::new(),
        world: planning_world(&cell, &robot)?,
        planned: 0,
        zones: cell.speed_zones.iter().map(|z| z.to_zone()).collect(),
        zone_factors: Vec::new(),
    };
    let above = approach_joints(&cell, &robot);
    let start = approach_error(&above, 1, n, n - 1)?;
    b.q = start;
    b.waypoint(start, true);
    b.krl.push(KrlStep::Ptp {
        target: start,
        approximate: false,
        vel_axis: [20; 6],
        acc_axis: [20; 6],
    });
    let mut moves = 0;
    let mut held: Option<usize> = None;
    for step in &program.steps {
        match *step {
            TaskStep::Move { bar, level, .. } => {
                let disc = held.unwrap_or(0);
                let q1 = approach_error(&above, bar, disc, level)?;
                b.transfer(q1, disc, bar, held.is_some())?;
            }
            TaskStep::Pick { disc, bar, level } | TaskStep::Place { disc, bar, level } => {
                let picking = matches!(step, TaskStep::Pick { .. });
                let what = if picking { "pick" } else { "place" };
                let top = cell.approach_pose(bar.into());
                let grasp = cell.grasp_pose(bar.into(), level);
                b.ik(&grasp, &b.q, what, disc, bar, level)?;
                b.line(top, grasp, what, disc, bar, level)?;
                if picking {
                    b.gripper(EventKind::Pick, disc, bar);
                    b.world.attach_obstacle(&format!("disc_{disc}"), &b.q)?;
                    held = Some(disc);
                } else {
                    b.gripper(EventKind::Place, disc, bar);
                    b.world.detach_to_world(&b.q)?;
                    held = None;
                    moves += 1;
                }
                b.line(grasp, top, "retreat", disc, bar, level)?;
            }
        }
    }
    stage("motion", &mut clock, &mut stages);

    if let Some(KrlStep::Ptp { approximate, .. }) = b
        .krl
        .iter_mut()
        .rev()
        .find(|s| matches!(s, KrlStep::Ptp { .. }))
    {
        *approximate = false;
    }
    progress("timing");
    let period = cell.motion.sample_period;
    let corner = TopCorner::for_cell(&cell);
    let mut pieces = Vec::new();
    let (mut points, mut cycle_time) = match options.timing {
        TimingMode::Stops => (
            sample(&robot, &b.segments, period),
            b.segments.iter().map(Segment::duration).sum(),
        ),
        TimingMode::Blended => {
            pieces = std::mem::take(&mut b.pieces);
            pieces.push(b.current.clone());
            timed_blended(&robot, &cell, &mut b, &pieces, Some(&corner))?
        }
    };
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
                        &robot,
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
    stage("timing", &mut clock, &mut stages);

    progress("validation");
    let zones = b.zones.clone();
    let validate = |points: &[Point], events: &[Event]| -> Result<_, PlanError> {
        let worst = validate_limits(&robot, points)?;
        let speed_zones = validate_zones(&robot, &zones, points, period)?;
        let (least, checks) = validate_collisions(&cell, &robot, points, events)?;
        Ok((worst, speed_zones, least, checks))
    };
    let mut validated = validate(&points, &b.events);
    let passed_tops = b.krl.iter().enumerate().any(|(k, s)| {
        matches!(
            s,
            KrlStep::Ptp {
                approximate: true,
                ..
            }
        ) && b.top_steps.iter().any(|t| t.2 == k)
    });
    let mut fallback = false;
    if validated.is_err() && options.timing == TimingMode::Blended && passed_tops {
        // A passed top that the validation refuses (a fixture the top rule knows nothing
        // of): the whole plan stops at the tops instead, and is validated again.
        (points, cycle_time) = timed_blended(&robot, &cell, &mut b, &pieces, None)?;
        validated = validate(&points, &b.events);
        fallback = true;
    }
    let line_tops_passed = b
        .top_steps
        .iter()
        .filter(|t| {
            matches!(
                b.krl.get(t.2),
                Some(KrlStep::Ptp {
                    approximate: true,
                    ..
                })
            )
        })
        .count();
    let (worst, speed_zones, least, checks) = validated?;
    stage("validation", &mut clock, &mut stages);

    progress("scene");
    let scene = build_scene(&cell, &robot, &b.events, cycle_time);
    stage("scene", &mut clock, &mut stages);

    let waypoints = b
        .krl
        .iter()
        .filter(|s| matches!(s, KrlStep::Ptp { .. }))
        .count();
    let summary = Summary {
        discs: n,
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
        samples: points.len(),
        sample_period: cell.motion.sample_period,
        waypoints,
        worst_limit_margin: worst,
        least_clearance: Some(least),
        collision_checks: checks,
        line_tops: b.top_steps.len(),
        line_tops_passed,
        line_tops_fallback: fallback,
        speed_zones,
    };
    let output = PlanOutput {
        joint_names: robot.chain.joint_names().to_vec(),
        points,
        events: b.events,
        cell: cell.resolved(),
        summary,
        scene,
        krl: b.krl,
    };
    Ok(Plan {
        output,
        program,
        in_the_loop,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::timing::tests::jerk_ratios;
    use crate::pipeline::robot_for;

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
}

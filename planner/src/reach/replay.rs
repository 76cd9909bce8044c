//! The collision part of the reach verdict: the task program followed as `tamp plan` follows
//! it, with the discs where they stand at each step.
//!
//! The program is the one `tamp plan` makes by default (rules only, fewest moves:
//! [`task::solve`] with [`crate::pipeline::task_spec`]); the caller solves it. Every transfer is planned as the
//! pipeline plans it ([`crate::pipeline::transfer_path`], in the planning world with the cell's
//! clearances, the carried disc attached); every approach and retreat line is walked from the
//! bar's approach joints ([`crate::pipeline::approach_joints`]) and each step of it checked by
//! `check_motion` at the cell's check resolution in the world of the pipeline's final
//! validation ([`crate::pipeline::collision_world`]: no clearances, any contact counts): the
//! open gripper going down around the disc it picks, the disc carried up along the bar, the
//! disc carried down onto its place, the open gripper coming up.
//!
//! As in `tamp plan`, a transfer that cannot be made is reported before any collision (the
//! pipeline plans every transfer before it validates), and collisions in the order of the task.

use std::collections::BTreeMap;

use kinematics::Joints;
use robots::Robot;
use serde::Serialize;
use task::TaskStep;

use super::{Phase, ReachFailure};
use crate::cell::Cell;
use crate::pipeline::{collision_world, planning_world, transfer_path, PlanError, TransferRefusal};

/// What following the task found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskCheck {
    /// Moves of the program followed.
    pub moves: usize,
    /// Transfers that are the direct joint motion.
    pub direct_transfers: usize,
    /// Transfers that needed a planned detour.
    pub detours: usize,
    /// Robot states checked for collision along the lines.
    pub states_checked: usize,
}

/// The joints of every descent, by (bar, level): the 2 mm steps from just below the approach
/// joints down to the grasp.
pub(super) type Descents = BTreeMap<(u8, usize), Vec<Joints>>;

/// One stage of a line for the checks: where, what, and the joints from top to bottom.
struct Line<'a> {
    bar: u8,
    level: usize,
    disc: usize,
    picking: bool,
    top: Joints,
    down: &'a [Joints],
}

/// Checks the motion along a line, given as its IK states (2 mm apart): each step between two
/// states is cut so that the TCP moves at most `resolution` between checked states, and each
/// state is checked for contact. Along a vertical line the tool (gripper, carried disc) only
/// translates, by the TCP's travel, and the links move less than the tool, so no point moves
/// much more than `resolution` between checks — what the pipeline's final check guarantees
/// (its `check_motion` bounds the motion by Σ|Δq|·reach instead, several times more states
/// here). The first collision, as a failure, with the TCP height where it happens.
fn check_path(
    world: &motion::world::CollisionWorld,
    robot: &Robot,
    path: &[Joints],
    resolution: f64,
    states: &mut usize,
    failure: impl Fn(f64, String, String) -> ReachFailure,
) -> Option<ReachFailure> {
    let mut check = |q: &Joints| {
        *states += 1;
        world.in_collision(q).map(|c| {
            let z = robot.tcp_pose(q).translation.vector.z;
            failure(z, c.a, c.b)
        })
    };
    if let Some(f) = path.first().and_then(&mut check) {
        return Some(f);
    }
    for w in path.windows(2) {
        let travel = (robot.tcp_pose(&w[1]).translation.vector
            - robot.tcp_pose(&w[0]).translation.vector)
            .norm();
        let steps = (travel / resolution).ceil().max(1.0) as usize;
        for k in 1..=steps {
            let t = k as f64 / steps as f64;
            let q: Joints = std::array::from_fn(|j| w[0][j] + t * (w[1][j] - w[0][j]));
            if let Some(f) = check(&q) {
                return Some(f);
            }
        }
    }
    None
}

fn check_line(
    world: &motion::world::CollisionWorld,
    robot: &Robot,
    line: &Line<'_>,
    phase: Phase,
    resolution: f64,
    states: &mut usize,
) -> Option<ReachFailure> {
    let mut path = Vec::with_capacity(line.down.len() + 1);
    path.push(line.top);
    path.extend_from_slice(line.down);
    if phase == Phase::Retreat {
        path.reverse();
    }
    check_path(world, robot, &path, resolution, states, |z, a, b| {
        ReachFailure::Collision {
            bar: line.bar,
            level: line.level,
            disc: line.disc,
            action: if line.picking { "pick" } else { "place" },
            phase,
            z,
            a,
            b,
        }
    })
}

/// Follows the task program (see the module docs). Returns the figures and the failure
/// `tamp plan` would report first, if any: the first transfer it cannot make, else the first
/// collision.
///
/// # Errors
/// When the collision worlds cannot be built or the task cannot be solved.
pub(super) fn follow_task(
    cell: &Cell,
    robot: &Robot,
    program: &task::TaskProgram,
    above: &[Joints],
    descents: &Descents,
) -> Result<(TaskCheck, Option<ReachFailure>), PlanError> {
    let mut world = collision_world(cell, robot)?;
    let mut planning = planning_world(cell, robot)?;
    let resolution = cell.motion.check_resolution;
    let mut check = TaskCheck {
        moves: program.moves(),
        direct_transfers: 0,
        detours: 0,
        states_checked: 0,
    };
    let mut collision: Option<ReachFailure> = None;
    let mut q = above[0];
    let mut held: Option<usize> = None;
    for step in &program.steps {
        match *step {
            TaskStep::Move { bar, .. } => {
                let target = above[usize::from(bar) - 1];
                let disc = held.unwrap_or(0);
                let carrying = held.is_some();
                let refused = match transfer_path(cell, &planning, &q, &target, carrying) {
                    Ok(Ok(t)) => {
                        check.detours += usize::from(t.detour);
                        check.direct_transfers += usize::from(!t.detour);
                        None
                    }
                    Ok(Err(refusal)) => Some(ReachFailure::NoTransfer {
                        bar,
                        disc,
                        carrying,
                        iterations: match refusal {
                            TransferRefusal::NoPath { iterations } => iterations,
                            TransferRefusal::NoDetoursWithDisc => {
                                motion::planner::PlanOptions::default().max_iterations
                            }
                        },
                        detours_forbidden: refusal == TransferRefusal::NoDetoursWithDisc,
                    }),
                    Err(e) => Some(ReachFailure::TransferBlocked {
                        bar,
                        disc,
                        message: e.to_string(),
                    }),
                };
                if refused.is_some() {
                    return Ok((check, refused));
                }
                q = target;
            }
            TaskStep::Pick { disc, bar, level } | TaskStep::Place { disc, bar, level } => {
                let picking = matches!(step, TaskStep::Pick { .. });
                let down = descents
                    .get(&(bar, level))
                    .map(Vec::as_slice)
                    .unwrap_or(&[]);
                let grasp = *down.last().unwrap_or(&q);
                let line = Line {
                    bar,
                    level,
                    disc,
                    picking,
                    top: q,
                    down,
                };
                let states = &mut check.states_checked;
                if collision.is_none() {
                    collision =
                        check_line(&world, robot, &line, Phase::Descent, resolution, states);
                }
                let name = format!("disc_{disc}");
                if picking {
                    world.attach_obstacle(&name, &grasp)?;
                    planning.attach_obstacle(&name, &grasp)?;
                    held = Some(disc);
                } else {
                    world.detach_to_world(&grasp)?;
                    planning.detach_to_world(&grasp)?;
                    held = None;
                }
                if collision.is_none() {
                    collision =
                        check_line(&world, robot, &line, Phase::Retreat, resolution, states);
                }
            }
        }
    }
    Ok((check, collision))
}

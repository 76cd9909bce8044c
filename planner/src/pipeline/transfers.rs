//! The transfers stage: the joint motion between two bars, direct or a planned detour.

use kinematics::Joints;

use crate::cell::Cell;

/// Why [`transfer_path`] gives no transfer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TransferRefusal {
    /// The direct motion collides and the cell forbids detours with a disc.
    NoDetoursWithDisc,
    /// The planner found no path within its budget.
    NoPath {
        /// The planner's budget.
        iterations: usize,
    },
}

/// A transfer as `tamp plan` makes it: the waypoints after the start, and whether it is a
/// planned detour (not the direct motion).
pub(crate) struct Transfer {
    pub(crate) waypoints: Vec<Joints>,
    pub(crate) detour: bool,
}

/// The transfer from `q0` to `q1` in `world` as every part of tamp plans it: the direct joint
/// motion when it is free, else RRT-Connect with shortcuts (the cell's seed, its check
/// resolution but at least 2 mm) — carrying a disc only when the cell allows detours
/// (`motion.carry_detours`).
///
/// # Errors
/// The planner's: a start or goal in collision, joints outside the limits.
pub(crate) fn transfer_path(
    cell: &Cell,
    world: &motion::world::CollisionWorld,
    q0: &Joints,
    q1: &Joints,
    carrying: bool,
) -> Result<Result<Transfer, TransferRefusal>, motion::world::WorldError> {
    use motion::planner::PlanStatus;
    let options = motion::planner::PlanOptions {
        seed: cell.motion.seed,
        resolution: cell.motion.check_resolution.max(0.002),
        ..motion::planner::PlanOptions::default()
    };
    let planned = motion::planner::plan_path(world, q0, q1, &options)?;
    Ok(match planned.status {
        PlanStatus::Direct => Ok(Transfer {
            waypoints: vec![*q1],
            detour: false,
        }),
        PlanStatus::Solved if !carrying || cell.motion.carry_detours => Ok(Transfer {
            waypoints: planned.path.into_iter().skip(1).collect(),
            detour: true,
        }),
        PlanStatus::Solved => Err(TransferRefusal::NoDetoursWithDisc),
        _ => Err(TransferRefusal::NoPath {
            iterations: options.max_iterations,
        }),
    })
}

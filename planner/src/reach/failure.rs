//! Why a layout is not workable ([`ReachFailure`]), as the check reports it and as it reads.

use kinematics::Unreachable;
use serde::Serialize;

use super::Phase;

/// Why a layout is not workable.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ReachFailure {
    /// A pose has no IK solution within the limits.
    Unreachable {
        /// The bar.
        bar: u8,
        /// The level (`None`: the approach).
        level: Option<usize>,
        /// Approach, descent or grasp.
        phase: Phase,
        /// Height of the TCP where it fails \[m\].
        z: f64,
        /// Why, from the IK.
        why: Option<Unreachable>,
    },
    /// Along a descent the nearest solution jumps: the arm would change configuration.
    ConfigurationChange {
        /// The bar.
        bar: u8,
        /// The level the descent goes to.
        level: usize,
        /// Height of the TCP where it jumps \[m\].
        z: f64,
        /// The joint (1 … 6) that jumps most.
        joint: usize,
        /// By how much \[rad\].
        step: f64,
    },
    /// The layout itself is invalid (bars overlap, off the table, …).
    InvalidLayout {
        /// The validation error.
        message: String,
    },
    /// Along a pick or a place of the task, the robot, its gripper or the carried disc hits
    /// another body (a bar, a fixture, the table, a disc, or the robot itself).
    Collision {
        /// The bar of the pick or place.
        bar: u8,
        /// Its level.
        level: usize,
        /// The disc picked or placed.
        disc: usize,
        /// `pick` or `place`.
        action: &'static str,
        /// Down to the grasp ([`Phase::Descent`]) or back up ([`Phase::Retreat`]).
        phase: Phase,
        /// Height of the TCP at the contact \[m\].
        z: f64,
        /// One body (a robot body or the carried disc).
        a: String,
        /// The other.
        b: String,
    },
    /// A transfer of the task finds no collision-free motion (as `tamp plan` plans it).
    NoTransfer {
        /// The bar it goes to.
        bar: u8,
        /// The disc carried (0: none).
        disc: usize,
        /// Whether a disc is carried.
        carrying: bool,
        /// The planner's budget.
        iterations: usize,
        /// The direct motion collides and the cell forbids detours with a disc
        /// (`motion.carry_detours = false`).
        detours_forbidden: bool,
    },
    /// The planner refuses a transfer: its start or goal is in collision within the cell's
    /// clearances (the approach pose itself is too close to something).
    TransferBlocked {
        /// The bar it goes to.
        bar: u8,
        /// The disc carried (0: none).
        disc: usize,
        /// The planner's error.
        message: String,
    },
}

impl ReachFailure {
    /// The bar this failure belongs to (`None`: the whole layout).
    pub fn bar(&self) -> Option<u8> {
        match self {
            ReachFailure::Unreachable { bar, .. }
            | ReachFailure::ConfigurationChange { bar, .. }
            | ReachFailure::Collision { bar, .. }
            | ReachFailure::NoTransfer { bar, .. }
            | ReachFailure::TransferBlocked { bar, .. } => Some(*bar),
            ReachFailure::InvalidLayout { .. } => None,
        }
    }
}

/// What a transfer carries, in words: `disc 2`, or `empty gripper` for disc 0 (none).
fn carried(disc: usize) -> String {
    if disc == 0 {
        "empty gripper".to_owned()
    } else {
        format!("disc {disc}")
    }
}

impl std::fmt::Display for ReachFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReachFailure::Unreachable {
                bar,
                level,
                phase,
                z,
                why,
            } => {
                let at = match level {
                    Some(l) => format!("bar {bar}, level {l}, {phase}"),
                    None => format!("bar {bar}, {phase}"),
                };
                let why = why.map_or_else(|| "no IK solution".to_owned(), |w| w.to_string());
                write!(
                    f,
                    "{at}: unreachable at TCP height {:.1} mm: {why}",
                    z * 1e3
                )
            }
            ReachFailure::ConfigurationChange {
                bar,
                level,
                z,
                joint,
                step,
            } => write!(
                f,
                "bar {bar}, descent to level {level}: the arm changes configuration at TCP height \
                 {:.1} mm (A{joint} jumps {:.1}°)",
                z * 1e3,
                step.to_degrees()
            ),
            ReachFailure::InvalidLayout { message } => write!(f, "invalid layout: {message}"),
            ReachFailure::Collision {
                bar,
                level,
                disc,
                action,
                phase,
                z,
                a,
                b,
            } => write!(
                f,
                "bar {bar}, level {level}, {action} of disc {disc} ({phase} at TCP height \
                 {:.1} mm): collision between {a} and {b}",
                z * 1e3
            ),
            ReachFailure::NoTransfer {
                bar,
                disc,
                carrying,
                iterations,
                detours_forbidden,
            } => write!(
                f,
                "no collision-free transfer {} bar {bar} ({}) within {iterations} \
                 planner iterations{}",
                if *carrying { "to" } else { "empty to" },
                carried(*disc),
                if *detours_forbidden {
                    " (the direct motion collides and carried discs may not detour)"
                } else {
                    ""
                }
            ),
            ReachFailure::TransferBlocked { bar, disc, message } => write!(
                f,
                "the transfer to bar {bar} ({}) cannot start or end: {message}",
                carried(*disc)
            ),
        }
    }
}

//! Why no plan could be made: one error type for every stage.

use robots::RobotError;
use task::TaskError;

use crate::cell::CellError;

/// Why no plan could be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The cell is invalid.
    #[error("invalid cell")]
    Cell(#[from] CellError),
    /// The robot could not be loaded or its limits are bad.
    #[error("robot")]
    Robot(#[from] RobotError),
    /// The task layer failed.
    #[error("task")]
    Task(#[from] TaskError),
    /// A pose of the program has no IK solution.
    #[error(
        "the {pose} pose of {} at level {level} is out of reach: {}",
        on(*.disc, *.bar, .names), ik_reason(.why)
    )]
    Unreachable {
        /// Which pose.
        pose: PoseKind,
        /// The disc.
        disc: usize,
        /// The bar.
        bar: u8,
        /// The level.
        level: usize,
        /// Why, from the IK (none when it gives no reason).
        why: Option<kinematics::Unreachable>,
        /// A stacking cell's names of the disc (part) and bar (place).
        names: Option<Box<Names>>,
    },
    /// A straight line would need a change of configuration.
    #[error(
        "the {line} line of {} crosses a singularity: joint A{joint} jumps by {jump:.3} rad",
        on(*.disc, *.bar, .names)
    )]
    ConfigurationJump {
        /// Which line.
        line: LineKind,
        /// The disc.
        disc: usize,
        /// The bar.
        bar: u8,
        /// The joint (1-based).
        joint: usize,
        /// The jump \[rad\].
        jump: f64,
        /// A stacking cell's names of the disc (part) and bar (place).
        names: Option<Box<Names>>,
    },
    /// The timing layer refused the path.
    #[error("timing")]
    Timing(#[from] motion::timing::TimingError),
    /// The collision world refused the cell.
    #[error("collision world")]
    World(#[from] motion::world::WorldError),
    /// No collision-free transfer was found.
    #[error("no collision-free transfer {} {} within {iterations} planner iterations", load.preposition(), to(*.disc, *.bar, .names))]
    NoTransfer {
        /// Carrying a disc or empty.
        load: Load,
        /// Disc carried, or the disc about to be picked.
        disc: usize,
        /// The bar moved to.
        bar: u8,
        /// The planner's budget.
        iterations: usize,
        /// A stacking cell's names of the disc (part) and bar (place).
        names: Option<Box<Names>>,
    },
    /// The direct motion of a transfer carrying a disc collides, and the cell forbids carried
    /// detours (`motion.carry_detours = false`).
    #[error("the direct transfer to {} carrying {} collides, and the cell forbids detours with a disc (motion.carry_detours = false)", place(*.bar, .names), part(*.disc, .names))]
    CarriedDetourForbidden {
        /// The disc carried.
        disc: usize,
        /// The bar moved to.
        bar: u8,
        /// A stacking cell's names of the disc (part) and bar (place).
        names: Option<Box<Names>>,
    },
    /// A transfer cannot start or end where it must (its start or goal configuration is in
    /// collision, or too close to an obstacle).
    #[error("the transfer {} {} cannot be planned", load.preposition(), to(*.disc, *.bar, .names))]
    TransferEnds {
        /// Carrying a disc or empty.
        load: Load,
        /// Disc carried, or the disc about to be picked.
        disc: usize,
        /// The bar moved to.
        bar: u8,
        /// What the collision world says.
        #[source]
        source: motion::world::WorldError,
        /// A stacking cell's names of the disc (part) and bar (place).
        names: Option<Box<Names>>,
    },
    /// The final check found a collision.
    #[error("validation: collision between {a} and {b} at t = {time:.3} s")]
    Collision {
        /// One body.
        a: String,
        /// The other.
        b: String,
        /// When \[s\].
        time: f64,
    },
    /// A sample breaks a joint limit.
    #[error("validation: {quantity} of joint {joint} at t = {time:.3} s is {value:.4}, limit {limit:.4}")]
    LimitExceeded {
        /// Which limit.
        quantity: LimitQuantity,
        /// The joint name.
        joint: String,
        /// When \[s\].
        time: f64,
        /// The value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// A sample moves the TCP faster than a reduced-speed zone allows.
    #[error("validation: the TCP moves at {speed:.4} m/s in speed zone {zone:?} at t = {time:.3} s, limit {limit:.4} m/s")]
    ZoneSpeedExceeded {
        /// The zone.
        zone: String,
        /// When \[s\].
        time: f64,
        /// The TCP's speed [m/s].
        speed: f64,
        /// The zone's limit [m/s].
        limit: f64,
    },
    /// With motion in the loop, the goal cannot be reached: the moves the robot cannot make
    /// cut every way to it.
    #[error("motion in the loop forbids every way to the goal; impossible moves: {avoided}")]
    GoalBlocked {
        /// The impossible moves with their reasons, `; `-separated.
        avoided: String,
        /// What the task layer found.
        #[source]
        source: TaskError,
    },
}

/// A stacking cell's names for the numbers of an error: the part whose number is the disc's
/// (none for an empty gripper) and the place whose number is the bar's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Names {
    /// The part, if any.
    pub part: Option<String>,
    /// The place.
    pub place: String,
}

/// `disc 2` on a Hanoi cell, `part cap` (or `no part`) on a stacking cell.
fn part(disc: usize, names: &Option<Box<Names>>) -> String {
    match names.as_deref() {
        None => format!("disc {disc}"),
        Some(Names { part: Some(p), .. }) => format!("part {p}"),
        Some(Names { part: None, .. }) => "no part".to_owned(),
    }
}

/// `bar 3` on a Hanoi cell, `place fixture` on a stacking cell.
fn place(bar: u8, names: &Option<Box<Names>>) -> String {
    match names {
        None => format!("bar {bar}"),
        Some(n) => format!("place {}", n.place),
    }
}

/// `disc 2 on bar 1`, `part cap on place fixture`.
fn on(disc: usize, bar: u8, names: &Option<Box<Names>>) -> String {
    format!("{} on {}", part(disc, names), place(bar, names))
}

/// `bar 3 (disc 2)`, `place fixture (part cap)`.
fn to(disc: usize, bar: u8, names: &Option<Box<Names>>) -> String {
    format!("{} ({})", place(bar, names), part(disc, names))
}

impl PlanError {
    /// The error with the names of a stacking cell's part and place where it gives their
    /// numbers (a Hanoi cell's error unchanged).
    pub fn named(mut self, cell: &crate::cell::Cell) -> Self {
        if !cell.is_stacking() {
            return self;
        }
        let name = |disc: usize, bar: u8| {
            Some(Box::new(Names {
                part: (1..=cell.part_count())
                    .contains(&disc)
                    .then(|| cell.part_name(disc)),
                place: cell.place_name(bar.into()),
            }))
        };
        match &mut self {
            PlanError::Unreachable {
                disc, bar, names, ..
            }
            | PlanError::ConfigurationJump {
                disc, bar, names, ..
            }
            | PlanError::NoTransfer {
                disc, bar, names, ..
            }
            | PlanError::CarriedDetourForbidden { disc, bar, names }
            | PlanError::TransferEnds {
                disc, bar, names, ..
            } => *names = name(*disc, *bar),
            _ => {}
        }
        self
    }
}

/// The IK's reason for an unreachable pose, as the messages give it.
fn ik_reason(why: &Option<kinematics::Unreachable>) -> String {
    why.map_or_else(|| "no IK solution".into(), |u| u.to_string())
}

/// Which joint limit a sample breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitQuantity {
    /// The position range.
    Position,
    /// The maximum speed.
    Velocity,
    /// The maximum acceleration.
    Acceleration,
    /// The maximum jerk, as the timing reports it.
    Jerk,
    /// The maximum jerk, as the finite difference of the accelerations between consecutive
    /// samples (what a controller replaying the samples sees).
    JerkBetweenSamples,
}

impl std::fmt::Display for LimitQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LimitQuantity::Position => "position",
            LimitQuantity::Velocity => "velocity",
            LimitQuantity::Acceleration => "acceleration",
            LimitQuantity::Jerk => "jerk",
            LimitQuantity::JerkBetweenSamples => "jerk between samples",
        })
    }
}

/// A vertical line of a pick or a place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineKind {
    /// Down onto a disc to pick it.
    Pick,
    /// Down onto a bar to place a disc.
    Place,
    /// Up from the grasp after a pick or a place.
    Retreat,
}

impl std::fmt::Display for LineKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LineKind::Pick => "pick",
            LineKind::Place => "place",
            LineKind::Retreat => "retreat",
        })
    }
}

/// A pose of the program: the approach pose above a bar, or a pose on a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseKind {
    /// Above a bar, at the transfer height.
    ApproachAbove,
    /// On a line (its end, or a step of it).
    Line(LineKind),
}

impl std::fmt::Display for PoseKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PoseKind::ApproachAbove => f.write_str("approach above"),
            PoseKind::Line(l) => l.fmt(f),
        }
    }
}

/// Whether a transfer carries a disc.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Load {
    /// Carrying a disc.
    Carrying,
    /// Empty (on the way to a pick).
    Empty,
}

impl Load {
    /// `to` or `empty to`, as the messages say.
    fn preposition(self) -> &'static str {
        match self {
            Load::Carrying => "to",
            Load::Empty => "empty to",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;

    fn errors() -> Vec<PlanError> {
        vec![
            PlanError::Unreachable {
                pose: PoseKind::Line(LineKind::Pick),
                disc: 4,
                bar: 5,
                level: 2,
                why: None,
                names: None,
            },
            PlanError::NoTransfer {
                load: Load::Empty,
                disc: 0,
                bar: 2,
                iterations: 10,
                names: None,
            },
            PlanError::CarriedDetourForbidden {
                disc: 2,
                bar: 5,
                names: None,
            },
        ]
    }

    #[test]
    fn a_stacking_cell_names_its_part_and_place_where_a_hanoi_cell_numbers_them() {
        let hanoi = Cell::default();
        let text: Vec<String> = errors()
            .into_iter()
            .map(|e| e.named(&hanoi).to_string())
            .collect();
        assert_eq!(
            text,
            [
                "the pick pose of disc 4 on bar 5 at level 2 is out of reach: no IK solution",
                "no collision-free transfer empty to bar 2 (disc 0) within 10 planner iterations",
                "the direct transfer to bar 5 carrying disc 2 collides, and the cell forbids detours with a disc (motion.carry_detours = false)",
            ]
        );
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../cells/assembly.toml");
        let assembly = Cell::load(&path).unwrap();
        let named: Vec<PlanError> = errors().into_iter().map(|e| e.named(&assembly)).collect();
        let text: Vec<String> = named.iter().map(|e| e.to_string()).collect();
        assert_eq!(
            text,
            [
                "the pick pose of part cap on place fixture at level 2 is out of reach: no IK solution",
                "no collision-free transfer empty to place tray_pin_1 (no part) within 10 planner iterations",
                "the direct transfer to place fixture carrying part pin_1 collides, and the cell forbids detours with a disc (motion.carry_detours = false)",
            ]
        );
        // the typed fields carry the names, and keep the numbers
        assert!(matches!(
            &named[0],
            PlanError::Unreachable { disc: 4, bar: 5, names: Some(n), .. }
                if n.part.as_deref() == Some("cap") && n.place == "fixture"
        ));
    }
}

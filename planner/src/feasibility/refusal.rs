//! Why the motion layer refuses a move ([`MoveRefusal`], [`Direction`]), how its messages name
//! discs and bars or parts and places ([`Naming`]), and the refusals of a plan as the summary
//! lists them ([`AvoidedMove`]).

use serde::Serialize;

use crate::cell::Cell;

/// Which way a vertical line is walked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Down from the approach pose to the grasp.
    Approach,
    /// Up from the grasp to the approach pose.
    Retreat,
}

impl std::fmt::Display for Direction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Direction::Approach => "approach",
            Direction::Retreat => "retreat",
        })
    }
}

/// Why [`MotionModel`](super::MotionModel) judges a move, or a part of one, impossible for the robot. Its message
/// ([`MoveRefusal::text`]) names discs and bars on a Hanoi cell (`Display`), parts and places
/// on a stacking cell.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum MoveRefusal {
    /// The IK has no solution for the approach pose above the bar.
    ApproachUnreachable {
        /// The bar (1..=3), or the stacking place (1-based).
        bar: u8,
    },
    /// A vertical line needs a change of configuration.
    ConfigurationJump {
        /// Down or up.
        direction: Direction,
        /// The bar.
        bar: u8,
        /// The level.
        level: usize,
        /// The joint that jumps (1-based).
        joint: usize,
    },
    /// A vertical line leaves the robot's reach.
    LineOutOfReach {
        /// Down or up.
        direction: Direction,
        /// The bar.
        bar: u8,
        /// The level.
        level: usize,
    },
    /// The direct transfer carrying a disc collides, and the cell forbids carried detours.
    CarriedDetourForbidden,
    /// The planner found no collision-free transfer within its budget.
    NoPath {
        /// The planner's budget.
        iterations: usize,
    },
    /// The collision world refused a question (a start or goal in collision, a bad body).
    World(motion::world::WorldError),
    /// The transfer of a disc is impossible.
    Transfer {
        /// The disc (a stacking cell's part, 1-based).
        disc: usize,
        /// From bar.
        from: u8,
        /// To bar.
        to: u8,
        /// Why.
        why: Box<MoveRefusal>,
    },
    /// The empty transfer to a bar is impossible.
    EmptyTransfer {
        /// To bar.
        to: u8,
        /// Why.
        why: Box<MoveRefusal>,
    },
    /// No empty piece (retreat, empty transfer, approach) could be timed between two bars.
    NoEmptyMotion {
        /// The bar the robot stands above (0: the start).
        from: u8,
        /// The bar of the next pick.
        to: u8,
    },
}

impl From<motion::world::WorldError> for MoveRefusal {
    fn from(e: motion::world::WorldError) -> Self {
        MoveRefusal::World(e)
    }
}

impl std::error::Error for MoveRefusal {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            // transparent: the world error's own source
            MoveRefusal::World(e) => std::error::Error::source(e),
            _ => None,
        }
    }
}

impl std::fmt::Display for MoveRefusal {
    /// The message with a Hanoi cell's names (disc 2, bar 3).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text(&Naming::default()))
    }
}

impl MoveRefusal {
    /// The message, naming the discs (parts) and bars (places) as `names` does.
    pub fn text(&self, names: &Naming) -> String {
        match self {
            MoveRefusal::ApproachUnreachable { bar } => {
                format!(
                    "the approach pose above {} is out of reach",
                    names.place(*bar)
                )
            }
            MoveRefusal::ConfigurationJump {
                direction,
                bar,
                level,
                joint,
            } => format!(
                "the {direction} line at {}, level {level} changes configuration (A{joint})",
                names.place(*bar)
            ),
            MoveRefusal::LineOutOfReach {
                direction,
                bar,
                level,
            } => format!(
                "the {direction} line at {}, level {level} leaves the reach",
                names.place(*bar)
            ),
            MoveRefusal::CarriedDetourForbidden => format!(
                "the direct transfer collides (no detours with a {})",
                names.carried()
            ),
            MoveRefusal::NoPath { iterations } => {
                format!("no collision-free transfer within {iterations} planner iterations")
            }
            MoveRefusal::World(e) => e.to_string(),
            MoveRefusal::Transfer {
                disc,
                from,
                to,
                why,
            } => format!(
                "transfer of {} from {} to {}: {}",
                names.part(*disc),
                names.place(*from),
                names.place(*to),
                why.text(names)
            ),
            MoveRefusal::EmptyTransfer { to, why } => {
                format!(
                    "empty transfer to {}: {}",
                    names.place(*to),
                    why.text(names)
                )
            }
            MoveRefusal::NoEmptyMotion { from, to } => format!(
                "no empty motion from {} to {}",
                names.place(*from),
                names.place(*to)
            ),
        }
    }
}

/// How the messages of [`MoveRefusal`] and [`AvoidedMove`] name what they speak of: a Hanoi
/// cell's numbered discs and bars (the default: `disc 2`, `bar 3`), or a stacking cell's
/// parts and places by name (`part box_5`, `place column_1`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Naming {
    /// A stacking cell's part names, index order (empty on a Hanoi cell).
    parts: Vec<String>,
    /// A stacking cell's place names, index order (empty on a Hanoi cell).
    places: Vec<String>,
}

impl Naming {
    /// The names of `cell`: its parts and places when it is a stacking cell, else the numbers.
    pub fn of(cell: &Cell) -> Self {
        if !cell.is_stacking() {
            return Self::default();
        }
        Self {
            parts: (1..=cell.part_count()).map(|p| cell.part_name(p)).collect(),
            places: (1..=cell.place_count())
                .map(|p| cell.place_name(p))
                .collect(),
        }
    }

    fn is_stacking(&self) -> bool {
        !self.places.is_empty()
    }

    /// `disc 2`, or `part box_5` (1-based).
    pub fn part(&self, part: usize) -> String {
        match self.parts.get(part.wrapping_sub(1)) {
            Some(name) => format!("part {name}"),
            None => format!("disc {part}"),
        }
    }

    /// `bar 3`, or `place column_1` (1-based; 0 on a stacking cell: the start).
    pub fn place(&self, place: u8) -> String {
        match self.places.get(usize::from(place).wrapping_sub(1)) {
            Some(name) => format!("place {name}"),
            None if place == 0 && self.is_stacking() => "the start".to_owned(),
            None => format!("bar {place}"),
        }
    }

    /// What the robot carries: `disc`, or `part`.
    fn carried(&self) -> &'static str {
        if self.is_stacking() {
            "part"
        } else {
            "disc"
        }
    }
}

/// A reason why moves allowed by the rules were impossible for the robot, with the first move
/// (by geometry) it forbade and how many distinct geometries it forbade. Written (JSON) as
/// its counts, numbers and message; on a stacking cell also with the part's and places' names.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AvoidedMove {
    /// Distinct move geometries forbidden for this reason.
    pub count: usize,
    /// The disc (0: an empty motion).
    pub disc: usize,
    /// Bar and level of the pick.
    pub from: (u8, usize),
    /// Bar and level of the place.
    pub to: (u8, usize),
    /// Why, as its message in the cell's names ([`MoveRefusal::text`]).
    #[serde(rename = "reason")]
    pub message: String,
    /// Why.
    #[serde(skip)]
    pub reason: MoveRefusal,
    /// A stacking cell's name of the part (absent for an empty motion and on a Hanoi cell).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    /// A stacking cell's names of the pick's and the place's places (absent on a Hanoi cell).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub places: Option<(String, String)>,
    /// The names the messages use.
    #[serde(skip)]
    pub(super) names: Naming,
}

impl AvoidedMove {
    /// The move as `disc 2 bar 1 level 0 -> bar 3 level 0` (`empty` for a motion without a
    /// disc) on a Hanoi cell, `part box_5 place input level 3 -> place column_1 level 0` on a
    /// stacking cell.
    pub fn example(&self) -> String {
        let what = if self.disc == 0 {
            "empty".to_owned()
        } else {
            self.names.part(self.disc)
        };
        format!(
            "{what} {} level {} -> {} level {}",
            self.names.place(self.from.0),
            self.from.1,
            self.names.place(self.to.0),
            self.to.1
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_name_discs_and_bars_on_hanoi_and_parts_and_places_on_a_stacking_cell() {
        let transfer = MoveRefusal::Transfer {
            disc: 2,
            from: 1,
            to: 3,
            why: Box::new(MoveRefusal::CarriedDetourForbidden),
        };
        let empty = MoveRefusal::NoEmptyMotion { from: 0, to: 2 };
        let line = MoveRefusal::ConfigurationJump {
            direction: Direction::Retreat,
            bar: 3,
            level: 1,
            joint: 4,
        };
        // Hanoi: the numbers, as ever
        assert_eq!(
            transfer.to_string(),
            "transfer of disc 2 from bar 1 to bar 3: the direct transfer collides (no detours with a disc)"
        );
        assert_eq!(empty.to_string(), "no empty motion from bar 0 to bar 2");
        assert_eq!(
            line.text(&Naming::of(&Cell::default())),
            "the retreat line at bar 3, level 1 changes configuration (A4)"
        );
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../cells/unstacking.toml");
        let names = Naming::of(&Cell::load(std::path::Path::new(path)).unwrap());
        assert_eq!(
            transfer.text(&names),
            "transfer of part part_2 from place input to place output: the direct transfer collides (no detours with a part)"
        );
        assert_eq!(
            empty.text(&names),
            "no empty motion from the start to place buffer"
        );
        assert_eq!(
            line.text(&names),
            "the retreat line at place output, level 1 changes configuration (A4)"
        );
    }
}

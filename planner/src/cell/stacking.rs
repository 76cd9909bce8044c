//! A stacking cell's own entries: `[[places]]` (a peg, a flat fixture or bin, a slot, each
//! with its pose), `[[parts]]` (a ring, cube, box or cylinder with its dimensions) and `[task]`
//! (the initial arrangement, the goal and the rules, as the task layer reads them). When
//! `places` is given the cell is a stacking cell and `bars`/`discs` are not used; without it the
//! cell is the Towers of Hanoi on its three bars (`bars`/`discs` are the shorthand for it).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use task::stacking::{Part, Place, PlaceKind, StackingTask, TaskSection};

use super::Cell;

/// What a place is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PlaceShape {
    /// A vertical peg on the table: rings are threaded on it from its foot up and leave along
    /// its axis.
    Peg,
    /// A fixture surface or a bin floor: parts stack on top, from the surface up.
    Flat,
    /// A pocket for exactly one part (capacity 1).
    Slot,
}

/// A place where parts stand, with its pose in the base frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlaceSpec {
    /// A unique name (the task's stacks and rules, messages, the collision body of a raised
    /// fixture).
    pub name: String,
    /// Peg, flat or slot.
    pub kind: PlaceShape,
    /// A peg's foot, or the centre of a flat place's or slot's surface, where the lowest part
    /// stands [m]. A peg stands on the table; a flat place or slot above the table top stands
    /// on a fixture block of its footprint (a collision body).
    #[serde(deserialize_with = "super::exact::array")]
    pub position: [f64; 3],
    /// Rotation about the vertical [rad], −π … π: the grasp at this place turns with it (and
    /// the footprint of a flat place or slot).
    #[serde(default)]
    pub yaw: f64,
    /// The most parts it holds (a slot: 1); by default as many as there are parts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capacity: Option<usize>,
    /// The largest part `size` (rank) it takes, if limited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_size: Option<u32>,
    /// A supply (a feeder, an input stack): parts are only taken from it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub supply: bool,
    /// A peg's radius [m], 0.001 … 0.2 (default 0.008).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// A peg's height above its foot [m], 0.01 … 1 (default 0.08).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// A flat place's or slot's footprint along its own x and y [m], 0.005 … 2 each (default
    /// 0.1 × 0.1): parts must fit in it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "super::exact::option_array")]
    pub size: Option<[f64; 2]>,
}

/// The default peg radius [m].
pub const PEG_RADIUS: f64 = 0.008;
/// The default peg height [m].
pub const PEG_HEIGHT: f64 = 0.08;
/// The default footprint of a flat place or slot [m].
pub const PLACE_SIZE: [f64; 2] = [0.1, 0.1];

impl PlaceSpec {
    /// The peg's radius [m] (a flat place or slot: none).
    pub fn peg_radius(&self) -> f64 {
        self.radius.unwrap_or(PEG_RADIUS)
    }

    /// The peg's height [m].
    pub fn peg_height(&self) -> f64 {
        self.height.unwrap_or(PEG_HEIGHT)
    }

    /// The footprint along the place's x and y [m]: a flat place's or slot's size, a peg's
    /// diameter.
    pub fn footprint(&self) -> [f64; 2] {
        match self.kind {
            PlaceShape::Peg => [2.0 * self.peg_radius(); 2],
            _ => self.size.unwrap_or(PLACE_SIZE),
        }
    }
}

/// What a part is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PartShape {
    /// A ring with a hole (`hole`), threaded on a peg or lying flat.
    Ring,
    /// A cube: all three dimensions equal.
    Cube,
    /// A box.
    Box,
    /// A vertical cylinder (a pin): x and y the diameter.
    Cylinder,
}

/// A part to be moved: its shape and dimensions in its own frame, which turns with the grasp
/// (x along the gripper's opening).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// A unique name (the task's stacks and rules, messages, its collision body).
    pub name: String,
    /// Ring, cube, box or cylinder.
    pub shape: PartShape,
    /// Extent along x (across the gripper's fingers: the grip width), y and height z [m],
    /// 0.002 … 0.5 each; a cube's three are equal, a ring's or cylinder's x and y are its
    /// diameter.
    #[serde(deserialize_with = "super::exact::array")]
    pub dimensions: [f64; 3],
    /// A ring's hole diameter [m]: wider than every peg, narrower than the ring.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hole: Option<f64>,
    /// The size rank for the rules (`smaller_on_larger`, a place's `max_size`), 1 … 1000; by
    /// default its larger horizontal dimension in millimetres, rounded up.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<u32>,
    /// An optional label (e.g. what a sorting task sorts by).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// Its mass [kg], 0 … 6 (the robot's payload), informative.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
}

impl PartShape {
    /// Its name in the file.
    pub fn name(self) -> &'static str {
        match self {
            PartShape::Ring => "ring",
            PartShape::Cube => "cube",
            PartShape::Box => "box",
            PartShape::Cylinder => "cylinder",
        }
    }
}

impl PartSpec {
    /// The size rank the rules use.
    pub fn rank(&self) -> u32 {
        self.size.unwrap_or_else(|| {
            let mm = (self.dimensions[0].max(self.dimensions[1]) * 1000.0).ceil();
            mm.clamp(1.0, f64::from(task::stacking::MAX_SIZE)) as u32
        })
    }

    /// Its height [m].
    pub fn height(&self) -> f64 {
        self.dimensions[2]
    }

    /// Its width between the gripper's fingers [m].
    pub fn grip_width(&self) -> f64 {
        self.dimensions[0]
    }
}

impl Cell {
    /// Whether the cell declares its own places and parts (else it is the Hanoi of its bars
    /// and discs).
    pub fn is_stacking(&self) -> bool {
        !self.places.is_empty()
    }

    /// The stacking task of a stacking cell, in the task layer's terms (places and parts in the
    /// cell's order); `None` for a Hanoi cell or one without `[task]`.
    pub fn stacking_task(&self) -> Option<StackingTask> {
        let section: &TaskSection = self.task.as_ref()?;
        if !self.is_stacking() {
            return None;
        }
        Some(StackingTask {
            places: self
                .places
                .iter()
                .map(|p| Place {
                    name: p.name.clone(),
                    kind: match p.kind {
                        PlaceShape::Peg => PlaceKind::Peg,
                        PlaceShape::Flat => PlaceKind::Flat,
                        PlaceShape::Slot => PlaceKind::Slot,
                    },
                    capacity: p.capacity,
                    max_size: p.max_size,
                    supply: p.supply,
                })
                .collect(),
            parts: self
                .parts
                .iter()
                .map(|p| Part {
                    name: p.name.clone(),
                    size: p.rank(),
                    kind: p.kind.clone(),
                })
                .collect(),
            task: section.clone(),
        })
    }

    /// The number of places: a stacking cell's places, or the bars.
    pub fn place_count(&self) -> usize {
        if self.is_stacking() {
            self.places.len()
        } else {
            self.bars.len()
        }
    }

    /// The number of parts: a stacking cell's parts, or the discs.
    pub fn part_count(&self) -> usize {
        if self.is_stacking() {
            self.parts.len()
        } else {
            self.discs.count
        }
    }

    /// The name of place `place` (1-based): a stacking cell's, or `bar_<n>`.
    pub fn place_name(&self, place: usize) -> String {
        match self.places.get(place.wrapping_sub(1)) {
            Some(p) => p.name.clone(),
            None => format!("bar_{place}"),
        }
    }

    /// The name (and collision body) of part `part` (1-based): a stacking cell's, or
    /// `disc_<n>`.
    pub fn part_name(&self, part: usize) -> String {
        match self.parts.get(part.wrapping_sub(1)) {
            Some(p) if self.is_stacking() => p.name.clone(),
            _ => format!("disc_{part}"),
        }
    }
}

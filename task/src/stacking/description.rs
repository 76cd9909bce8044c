//! The declarative description of a stacking task: places, parts, the initial arrangement, the
//! goal and the rules. Plain data, deserialisable from the cell file (`[[places]]`, `[[parts]]`,
//! `[task]`) or a task file of its own ([`StackingTask`]); checked by
//! [`crate::stacking::Stacking::new`].
//!
//! The task layer knows no poses: a place is a name, a kind, a capacity. The cell keeps each
//! place's pose (and each part's shape) in its own `[[places]]`/`[[parts]]` entries and gives
//! this layer the same lists in the same order, so place `i` here is place `i` there.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A whole stacking task: what a task file holds.
///
/// ```toml
/// [[places]]
/// name = "peg_1"
/// kind = "peg"
/// [[places]]
/// name = "peg_2"
/// kind = "peg"
/// [[places]]
/// name = "peg_3"
/// kind = "peg"
///
/// [[parts]]
/// name = "small"
/// size = 1
/// [[parts]]
/// name = "large"
/// size = 2
///
/// [task]
/// initial = { peg_1 = ["large", "small"] }   # each place's stack, bottom first
/// goal.stacks = { peg_3 = ["large", "small"] }
/// rules.rest = "smaller_on_larger"
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StackingTask {
    /// The places, in the order of the action numbering.
    pub places: Vec<Place>,
    /// The parts.
    pub parts: Vec<Part>,
    /// Start, goal and rules.
    pub task: TaskSection,
}

/// What a place is, for the rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlaceKind {
    /// Parts are threaded on it, like the bars of the Towers of Hanoi.
    Peg,
    /// A fixture surface or a bin; parts stack on top.
    Flat,
    /// Room for exactly one part (capacity 1).
    Slot,
}

/// A place where parts can stand: a peg, a flat surface or a slot.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Place {
    /// A unique name (used in the stacks, the rules and every message).
    pub name: String,
    /// The kind.
    pub kind: PlaceKind,
    /// The most parts it holds, 1..=[`crate::stacking::MAX_LEVELS`]; default 1 for a slot and the
    /// number of parts otherwise. A slot's capacity must be 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capacity: Option<usize>,
    /// The largest part size it takes (e.g. a slot's size), if limited; 1..=[`MAX_SIZE`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_size: Option<u32>,
    /// A supply (a feeder, an input stack): parts are only taken from it, never put on it. Its
    /// initial stack is given, not built, so the rest rule does not apply to it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub supply: bool,
}

/// The largest size rank a part or a place may give.
pub const MAX_SIZE: u32 = 1000;

/// A part to be moved.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// A unique name.
    pub name: String,
    /// A size rank, 1..=[`MAX_SIZE`] (larger = bigger), for `smaller_on_larger` and a place's
    /// `max_size`. Default 1.
    #[serde(default = "one")]
    pub size: u32,
    /// An optional label, e.g. the kind a sorting task sorts by (informative here: the goal
    /// names the parts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
}

fn one() -> u32 {
    1
}

/// The `[task]` section: the initial arrangement, the goal and the rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// Each place's stack at the start, bottom first, by place name; every part appears exactly
    /// once; places not listed start empty.
    pub initial: BTreeMap<String, Vec<String>>,
    /// What must hold at the end.
    pub goal: Goal,
    /// What the moves must respect.
    #[serde(default)]
    pub rules: Rules,
}

/// The goal: exact stacks, parts at places in any order, or both (for different parts). Parts
/// the goal does not name may end anywhere.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    /// Places that must hold exactly this stack, bottom first.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub stacks: BTreeMap<String, Vec<String>>,
    /// Places that must hold (at least) these parts, in any order.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub at: BTreeMap<String, Vec<String>>,
}

/// The rules every move obeys. Besides these, always: only the top part of a stack can be
/// picked, a place holds at most its capacity, a part never goes on a place whose `max_size` it
/// exceeds, nothing is put on a supply place.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rules {
    /// Which part may rest on which (on a bare place any part may rest).
    #[serde(default)]
    pub rest: RestRule,
    /// Precedences: `first` must be placed before `then` (see [`Precedence`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub before: Vec<Precedence>,
    /// Places a part must never visit (it must not start there either).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub never: Vec<Never>,
}

/// Which part may rest on which other part.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestRule {
    /// Any part on any part.
    #[default]
    Any,
    /// Only a strictly smaller part (by `size`) on a larger one: the Towers of Hanoi. The order of
    /// every stack is then fixed by the sizes, which gives the dense state key.
    SmallerOnLarger,
    /// A part on a part of the same size or larger.
    NotLargerOnSmaller,
    /// An explicit table: each entry lets `part` rest on the parts listed in `on`; a part with no
    /// entry rests only on a bare place. In TOML: `rest.table = [{ part = "cap", on = ["pin_1"] }]`.
    Table(Vec<RestEntry>),
}

impl RestRule {
    /// The rule's name in the description, for messages.
    pub fn name(&self) -> &'static str {
        match self {
            RestRule::Any => "any",
            RestRule::SmallerOnLarger => "smaller_on_larger",
            RestRule::NotLargerOnSmaller => "not_larger_on_smaller",
            RestRule::Table(_) => "table",
        }
    }
}

/// One entry of [`RestRule::Table`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RestEntry {
    /// The upper part.
    pub part: String,
    /// The parts it may rest on.
    pub on: Vec<String>,
}

/// `first` placed before `then`, defined on the arrangement (no history in the state): `then`
/// may be put on its goal place only while `first` is at its goal place, and `first` may not
/// leave its goal place while `then` is at its own. So whenever `then` is at its goal, `first`
/// is at its goal too and got there earlier, and in every plan `first` is placed (for the last
/// time) before `then`. Both parts need a goal place.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Precedence {
    /// The part placed first.
    pub first: String,
    /// The part placed after it.
    pub then: String,
}

/// A place `part` must never visit.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Never {
    /// The part.
    pub part: String,
    /// The place it must never visit.
    pub place: String,
}

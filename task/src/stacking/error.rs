//! Why a stacking task description is refused, or could not be learned.

use thiserror::Error;

use crate::TaskError;

/// `base, pin_2 (bottom first)` or `no part` for a longest stack.
fn longest_text(stack: &[String]) -> String {
    if stack.is_empty() {
        "no part of them".to_owned()
    } else {
        format!("{} (bottom first)", stack.join(", "))
    }
}

/// A bad stacking task description, or a failure to learn it. Each variant names the part, the
/// place and the rule involved.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum StackingError {
    /// No places, or no parts.
    #[error("the task has no {what}: at least one is needed")]
    Empty {
        /// "places" or "parts".
        what: &'static str,
    },
    /// A single place: no part can move.
    #[error("the task has a single place ({place:?}): at least two are needed for a part to move")]
    OnePlace {
        /// The place.
        place: String,
    },
    /// More places or parts than the state encoding holds.
    #[error(
        "the task has {count} {what}, at most {max} are supported (4 bits each in the state code)"
    )]
    TooMany {
        /// "places" or "parts".
        what: &'static str,
        /// How many were given.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// Two places or two parts share a name.
    #[error("the {what} name {name:?} is listed twice")]
    Duplicate {
        /// "place" or "part".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A name that is not among the parts.
    #[error("unknown part {part:?} in {context}")]
    UnknownPart {
        /// The name given.
        part: String,
        /// Where it was found.
        context: String,
    },
    /// A name that is not among the places.
    #[error("unknown place {place:?} in {context}")]
    UnknownPlace {
        /// The name given.
        place: String,
        /// Where it was found.
        context: String,
    },
    /// A part appears twice in the initial arrangement or in the goal.
    #[error("part {part:?} is listed twice in {context}: at {first:?} and at {second:?}")]
    PartTwice {
        /// The part.
        part: String,
        /// "the initial arrangement" or "the goal".
        context: &'static str,
        /// The place of the first mention.
        first: String,
        /// The place of the second mention.
        second: String,
    },
    /// A part missing from the initial arrangement.
    #[error(
        "part {part:?} is on no place in the initial arrangement: every part must start somewhere"
    )]
    PartNotPlaced {
        /// The part.
        part: String,
    },
    /// A capacity outside its range, or a slot with a capacity other than 1.
    #[error("place {place:?} has capacity {capacity}, expected {expected}")]
    BadCapacity {
        /// The place.
        place: String,
        /// The value given.
        capacity: usize,
        /// The range expected.
        expected: String,
    },
    /// A size rank outside 1..=1000.
    #[error("the size of {what} {name:?} is {size}, expected 1..={max}")]
    BadSize {
        /// "part" or "place".
        what: &'static str,
        /// Its name.
        name: String,
        /// The value given.
        size: u32,
        /// The largest size allowed.
        max: u32,
    },
    /// More parts on a place than its capacity.
    #[error("{context} puts {count} parts on place {place:?}, whose capacity is {capacity}")]
    CapacityExceeded {
        /// The place.
        place: String,
        /// Its capacity.
        capacity: usize,
        /// Parts put there.
        count: usize,
        /// "the initial arrangement" or "the goal".
        context: &'static str,
    },
    /// A part larger than the place it is put on.
    #[error("{context} puts part {part:?} (size {size}) on place {place:?}, which takes parts up to size {max_size}")]
    TooLarge {
        /// The part.
        part: String,
        /// Its size.
        size: u32,
        /// The place.
        place: String,
        /// The place's `max_size`.
        max_size: u32,
        /// "the initial arrangement" or "the goal".
        context: &'static str,
    },
    /// A stack in which a part rests on one the rest rule forbids.
    #[error("{context} has part {upper:?} resting on {lower:?} at place {place:?}, which rule rest = {rule} forbids")]
    RestForbidden {
        /// The upper part.
        upper: String,
        /// The part under it.
        lower: String,
        /// The place.
        place: String,
        /// The rest rule's name.
        rule: &'static str,
        /// "the initial arrangement" or "the goal".
        context: &'static str,
    },
    /// A part at a place it must never visit.
    #[error(
        "{context} puts part {part:?} on place {place:?}, which rule never forbids it to visit"
    )]
    NeverVisit {
        /// The part.
        part: String,
        /// The place.
        place: String,
        /// "the initial arrangement" or "the goal".
        context: &'static str,
    },
    /// The goal puts a part on a supply place, where nothing can be put.
    #[error(
        "the goal puts part {part:?} on place {place:?}, a supply: parts are only taken from it"
    )]
    GoalOnSupply {
        /// The part.
        part: String,
        /// The supply place.
        place: String,
    },
    /// The goal is empty.
    #[error("the goal names no part: give goal.stacks or goal.at")]
    EmptyGoal,
    /// A precedence names a part with no goal place, or the same part twice.
    #[error("rule before: {first:?} before {then:?}: {why}")]
    BadPrecedence {
        /// The first part.
        first: String,
        /// The second part.
        then: String,
        /// What is wrong.
        why: String,
    },
    /// The precedences form a cycle.
    #[error("rule before: the precedences form a cycle, {}, so none of them can be placed first", cycle.join(" before "))]
    PrecedenceCycle {
        /// The parts of the cycle, the first repeated at the end.
        cycle: Vec<String>,
    },
    /// An exact goal stack contradicts a precedence.
    #[error("the goal is unreachable: part {upper:?} must rest on {lower:?} at place {place:?} (goal stack), but {lower:?} must be placed after {upper:?} (rule before), and {upper:?} cannot leave its goal while {lower:?} is at its own")]
    GoalOrderConflict {
        /// The part higher in the goal stack, which must come first.
        upper: String,
        /// The part lower in the goal stack, which must come after.
        lower: String,
        /// The place.
        place: String,
    },
    /// The initial arrangement has a part at its goal place without a part that must come first.
    #[error("the initial arrangement breaks rule before: part {then:?} is at its goal place but {first:?}, which must be placed before it, is not at its own")]
    InitialPrecedence {
        /// The part that must come first.
        first: String,
        /// The part already at its goal.
        then: String,
    },
    /// An `at` goal whose parts no stack keeps the rules.
    #[error("the goal is unreachable: parts {} must all stand at place {place:?}, but no stack of them (with parts the goal leaves free in between, at most {capacity}) keeps {rules}; the longest that does holds {}", parts.join(", "), longest_text(longest))]
    NoGoalOrder {
        /// The place.
        place: String,
        /// The parts the goal puts there.
        parts: Vec<String>,
        /// The rules that order them, in words.
        rules: String,
        /// The longest stack the rules allow there, bottom first.
        longest: Vec<String>,
        /// The place's capacity.
        capacity: usize,
    },
    /// A part that must leave its place has no other place that takes it.
    #[error("the goal is unreachable: part {part:?} must leave place {place:?}, but no other place takes it: {}", refusals.join("; "))]
    NowhereToGo {
        /// The part.
        part: String,
        /// The place it starts on.
        place: String,
        /// Why each other place refuses it.
        refusals: Vec<String>,
    },
    /// An exhaustive search found no way to the goal, and these goal parts never reach their
    /// goal place in any arrangement reachable under the rules.
    #[error("the goal is unreachable: in none of the {explored} arrangements reachable from the start under the rules is {}", never.iter().map(|(part, place)| format!("part {part:?} at place {place:?}")).collect::<Vec<_>>().join(" or "))]
    NeverAtGoal {
        /// Arrangements reachable from the start.
        explored: usize,
        /// (part, goal place) of the goal parts that never get there.
        never: Vec<(String, String)>,
    },
    /// An exhaustive search found no way to the goal.
    #[error("the goal is unreachable: a breadth-first search over all {explored} arrangements reachable from the start under the rules found none that meets the goal")]
    Unreachable {
        /// Arrangements reachable from the start.
        explored: usize,
    },
    /// The estimated number of states needs more memory than the budget.
    #[error("the task is too large to learn: up to {estimate} arrangements at about {bytes_per_state} bytes each need about {needed_mib} MiB, the memory budget is {budget_mib} MiB")]
    TooManyStates {
        /// The estimated (upper bound) number of arrangements.
        estimate: u128,
        /// Memory per state \[bytes\].
        bytes_per_state: u64,
        /// Estimated memory \[MiB\].
        needed_mib: u128,
        /// The budget \[MiB\].
        budget_mib: u64,
    },
    /// Learning, post-optimisation or the roll-out failed.
    #[error(transparent)]
    Learning(#[from] TaskError),
}

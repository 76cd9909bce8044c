//! Checking a [`StackingTask`] and compiling it into the bit masks the environment steps with.

use std::collections::HashMap;

use super::description::{Place, PlaceKind, RestRule, StackingTask, MAX_SIZE};
use super::error::StackingError;
use super::{MAX_LEVELS, MAX_PARTS, MAX_PLACES};

/// "No goal" in the per-part and per-place goal tables.
pub(crate) const NONE: u8 = u8::MAX;

const INITIAL: &str = "the initial arrangement";
const GOAL: &str = "the goal";

/// A checked description, as indices and bit masks (parts and places ≤ 16).
#[derive(Debug, Clone)]
pub(crate) struct Compiled {
    /// Capacity of each place.
    pub cap: Vec<u8>,
    /// `max_size` of each place (`u32::MAX` when unlimited).
    pub max_size: Vec<u32>,
    /// Whether each place is a supply.
    pub supply: Vec<bool>,
    /// Size of each part.
    pub size: Vec<u32>,
    /// Per upper part: bit `l` set when it may rest on part `l`.
    pub rest_on: Vec<u32>,
    /// Per part: bit `p` set when it must never visit place `p`.
    pub never: Vec<u32>,
    /// Per part: its goal place, or [`NONE`].
    pub goal_place: Vec<u8>,
    /// Per part: its goal level in an exact stack, or [`NONE`].
    pub goal_level: Vec<u8>,
    /// Per place: the length of its exact goal stack, or [`NONE`].
    pub exact_len: Vec<u8>,
    /// Per part: bit `a` set when part `a` must be placed before it.
    pub preds: Vec<u32>,
    /// Per part: bit `b` set when it must be placed before part `b`.
    pub succs: Vec<u32>,
    /// Each place's initial stack, bottom first.
    pub initial: Vec<Vec<usize>>,
    /// Whether the rest rule fixes the order of every stack (`smaller_on_larger`).
    pub forced_order: bool,
}

fn index<'a>(
    names: impl Iterator<Item = &'a str>,
    what: &'static str,
) -> Result<HashMap<&'a str, usize>, StackingError> {
    let mut map = HashMap::new();
    for (i, name) in names.enumerate() {
        if map.insert(name, i).is_some() {
            return Err(StackingError::Duplicate {
                what,
                name: name.to_string(),
            });
        }
    }
    Ok(map)
}

struct Names<'a> {
    task: &'a StackingTask,
    places: HashMap<&'a str, usize>,
    parts: HashMap<&'a str, usize>,
}

impl Names<'_> {
    fn place(&self, name: &str, context: impl FnOnce() -> String) -> Result<usize, StackingError> {
        self.places
            .get(name)
            .copied()
            .ok_or_else(|| StackingError::UnknownPlace {
                place: name.to_string(),
                context: context(),
            })
    }

    fn part(&self, name: &str, context: impl FnOnce() -> String) -> Result<usize, StackingError> {
        self.parts
            .get(name)
            .copied()
            .ok_or_else(|| StackingError::UnknownPart {
                part: name.to_string(),
                context: context(),
            })
    }

    fn place_name(&self, p: usize) -> String {
        self.task.places[p].name.clone()
    }

    fn part_name(&self, i: usize) -> String {
        self.task.parts[i].name.clone()
    }
}

fn capacity(place: &Place, parts: usize) -> Result<u8, StackingError> {
    let bad = |capacity: usize, expected: &str| StackingError::BadCapacity {
        place: place.name.clone(),
        capacity,
        expected: expected.to_string(),
    };
    match (place.kind, place.capacity) {
        (PlaceKind::Slot, None | Some(1)) => Ok(1),
        (PlaceKind::Slot, Some(c)) => Err(bad(c, "1 for a slot")),
        (_, Some(c)) if !(1..=MAX_LEVELS).contains(&c) => Err(bad(c, &format!("1..={MAX_LEVELS}"))),
        (_, Some(c)) => Ok(c as u8),
        (_, None) => Ok(parts.clamp(1, MAX_LEVELS) as u8),
    }
}

/// Checks `task` and compiles it.
pub(crate) fn compile(task: &StackingTask) -> Result<Compiled, StackingError> {
    for (what, count, max) in [
        ("places", task.places.len(), MAX_PLACES),
        ("parts", task.parts.len(), MAX_PARTS),
    ] {
        if count == 0 {
            return Err(StackingError::Empty { what });
        }
        if count > max {
            return Err(StackingError::TooMany { what, count, max });
        }
    }
    if task.places.len() == 1 {
        return Err(StackingError::OnePlace {
            place: task.places[0].name.clone(),
        });
    }
    let names = Names {
        task,
        places: index(task.places.iter().map(|p| p.name.as_str()), "place")?,
        parts: index(task.parts.iter().map(|p| p.name.as_str()), "part")?,
    };
    let n = task.parts.len();
    let mut cap = Vec::new();
    let mut max_size = Vec::new();
    for place in &task.places {
        cap.push(capacity(place, n)?);
        if let Some(s) = place.max_size {
            check_size("place", &place.name, s)?;
        }
        max_size.push(place.max_size.unwrap_or(u32::MAX));
    }
    for part in &task.parts {
        check_size("part", &part.name, part.size)?;
    }
    let mut c = Compiled {
        cap,
        max_size,
        supply: task.places.iter().map(|p| p.supply).collect(),
        size: task.parts.iter().map(|p| p.size).collect(),
        rest_on: rest_masks(&names)?,
        never: vec![0; n],
        goal_place: vec![NONE; n],
        goal_level: vec![NONE; n],
        exact_len: vec![NONE; task.places.len()],
        preds: vec![0; n],
        succs: vec![0; n],
        initial: vec![Vec::new(); task.places.len()],
        forced_order: task.task.rules.rest == RestRule::SmallerOnLarger,
    };
    for never in &task.task.rules.never {
        let context = || format!("rule never ({} at {})", never.part, never.place);
        let part = names.part(&never.part, context)?;
        let place = names.place(&never.place, context)?;
        c.never[part] |= 1 << place;
    }
    initial(&names, &mut c)?;
    goal(&names, &mut c)?;
    precedences(&names, &mut c)?;
    goal_orders(&names, &c)?;
    nowhere_to_go(&names, &c)?;
    Ok(c)
}

/// The most parts a goal place's order search takes (2^k · k states).
const ORDER_SEARCH_PARTS: usize = 12;

/// Every place whose goal is `at` (parts in any order) must have an order of them that the
/// rules let stand: each part on a bare place or on one it may rest on (parts the goal does not
/// name may stand in between), every part that must be placed before another at the same place
/// below it, no more than the place's capacity. Else the goal is unreachable, and the error
/// names the place, the parts and the longest stack the rules allow.
fn goal_orders(names: &Names, c: &Compiled) -> Result<(), StackingError> {
    let n = c.size.len();
    for place in 0..c.cap.len() {
        if c.exact_len[place] != NONE {
            continue;
        }
        let goal: Vec<usize> = (0..n)
            .filter(|&i| usize::from(c.goal_place[i]) == place)
            .collect();
        if goal.len() < 2 {
            continue;
        }
        // parts with no goal may stand in between, if they may visit the place at all
        let fillers: Vec<usize> = (0..n)
            .filter(|&i| {
                c.goal_place[i] == NONE
                    && c.never[i] & (1 << place) == 0
                    && c.size[i] <= c.max_size[place]
            })
            .collect();
        let parts: Vec<usize> = goal.iter().chain(&fillers).copied().collect();
        if parts.len() > ORDER_SEARCH_PARTS {
            continue;
        }
        let k = parts.len();
        let goal_mask = (1u32 << goal.len()) - 1;
        // must_below[j]: the local parts that must be placed before part j at this place
        let must_below: Vec<u32> = parts
            .iter()
            .map(|&p| {
                (0..k)
                    .filter(|&q| c.preds[p] & (1 << parts[q]) != 0)
                    .fold(0, |m, q| m | 1 << q)
            })
            .collect();
        let cap = usize::from(c.cap[place]);
        // reached[(set, top)]: a stack of `set` with `top` on top keeps the rules
        let mut reached = vec![false; (1 << k) * k];
        let mut best: (usize, u32, usize) = (0, 0, 0);
        for j in 0..k {
            if must_below[j] == 0 {
                reached[(1 << j) * k + j] = true;
            }
        }
        for set in 1u32..(1 << k) {
            for top in 0..k {
                if !reached[set as usize * k + top] {
                    continue;
                }
                let goal_count = (set & goal_mask).count_ones() as usize;
                if set & goal_mask == goal_mask {
                    return Ok(());
                }
                if goal_count > best.0 {
                    best = (goal_count, set, top);
                }
                if set.count_ones() as usize >= cap {
                    continue;
                }
                for next in 0..k {
                    let bit = 1u32 << next;
                    if set & bit == 0
                        && c.rest_on[parts[next]] & (1 << parts[top]) != 0
                        && must_below[next] & !set == 0
                    {
                        reached[(set | bit) as usize * k + next] = true;
                    }
                }
            }
        }
        // the longest stack found, bottom first
        let mut stack = Vec::new();
        let (_, mut set, mut top) = best;
        while set != 0 {
            stack.push(parts[top]);
            set &= !(1 << top);
            match (0..k).find(|&l| {
                set & (1 << l) != 0
                    && reached[set as usize * k + l]
                    && c.rest_on[parts[top]] & (1 << parts[l]) != 0
            }) {
                Some(l) => top = l,
                None => break,
            }
        }
        stack.reverse();
        return Err(StackingError::NoGoalOrder {
            place: names.place_name(place),
            parts: goal.iter().map(|&p| names.part_name(p)).collect(),
            rules: order_rules(names, &goal),
            longest: stack.iter().map(|&p| names.part_name(p)).collect(),
            capacity: cap,
        });
    }
    Ok(())
}

/// The rules that order `parts`, in words: the rest rule, and the precedences among them.
fn order_rules(names: &Names, parts: &[usize]) -> String {
    let mut rules = format!("rule rest = {}", names.task.task.rules.rest.name());
    let before: Vec<String> = names
        .task
        .task
        .rules
        .before
        .iter()
        .filter(|r| {
            [&r.first, &r.then]
                .iter()
                .all(|n| parts.iter().any(|&p| &names.task.parts[p].name == *n))
        })
        .map(|r| format!("{} before {}", r.first, r.then))
        .collect();
    if !before.is_empty() {
        rules.push_str(&format!(" and rule before ({})", before.join(", ")));
    }
    rules
}

/// A part that must leave the place it starts on (it or a part below it has a goal elsewhere,
/// or the place's exact goal stack does not have it there) needs another place that takes it:
/// not a supply, not forbidden by rule never, not too small for it. Else the goal is
/// unreachable, and the error says why each place refuses it.
fn nowhere_to_go(names: &Names, c: &Compiled) -> Result<(), StackingError> {
    for (place, stack) in c.initial.iter().enumerate() {
        let mut below_moves = false;
        for (level, &part) in stack.iter().enumerate() {
            let goal = c.goal_place[part];
            let exact = c.exact_len[place] != NONE;
            let moves = below_moves
                || (goal != NONE && usize::from(goal) != place)
                || (exact
                    && (usize::from(goal) != place || usize::from(c.goal_level[part]) != level));
            below_moves = moves;
            if !moves {
                continue;
            }
            let refusals: Vec<String> = (0..c.cap.len())
                .filter(|&q| q != place)
                .map(|q| {
                    let name = names.place_name(q);
                    if c.supply[q] {
                        Some(format!("{name} is a supply"))
                    } else if c.never[part] & (1 << q) != 0 {
                        Some(format!("{name} is forbidden to it (rule never)"))
                    } else if c.size[part] > c.max_size[q] {
                        Some(format!(
                            "{name} takes parts up to size {} (it has size {})",
                            c.max_size[q], c.size[part]
                        ))
                    } else {
                        None
                    }
                })
                .collect::<Option<Vec<String>>>()
                .unwrap_or_default();
            if !refusals.is_empty() {
                return Err(StackingError::NowhereToGo {
                    part: names.part_name(part),
                    place: names.place_name(place),
                    refusals,
                });
            }
        }
    }
    Ok(())
}

fn check_size(what: &'static str, name: &str, size: u32) -> Result<(), StackingError> {
    if (1..=MAX_SIZE).contains(&size) {
        Ok(())
    } else {
        Err(StackingError::BadSize {
            what,
            name: name.to_string(),
            size,
            max: MAX_SIZE,
        })
    }
}

fn rest_masks(names: &Names) -> Result<Vec<u32>, StackingError> {
    let parts = &names.task.parts;
    let n = parts.len();
    let all = (1u32 << n) - 1;
    let mask = |allowed: &dyn Fn(usize, usize) -> bool| {
        (0..n)
            .map(|u| {
                (0..n)
                    .filter(|&l| l != u && allowed(u, l))
                    .fold(0, |m, l| m | 1 << l)
            })
            .collect::<Vec<u32>>()
    };
    Ok(match &names.task.task.rules.rest {
        RestRule::Any => (0..n).map(|u| all & !(1 << u)).collect(),
        RestRule::SmallerOnLarger => mask(&|u, l| parts[u].size < parts[l].size),
        RestRule::NotLargerOnSmaller => mask(&|u, l| parts[u].size <= parts[l].size),
        RestRule::Table(entries) => {
            let mut masks = vec![0u32; n];
            for entry in entries {
                let context = || format!("rule rest.table (entry for {})", entry.part);
                let upper = names.part(&entry.part, context)?;
                for lower in &entry.on {
                    masks[upper] |= 1 << names.part(lower, context)?;
                }
            }
            masks
        }
    })
}

/// The checks every stack (initial or goal, exact) must pass; `exact` also checks the rest rule.
fn check_stack(
    names: &Names,
    c: &Compiled,
    place: usize,
    stack: &[usize],
    context: &'static str,
) -> Result<(), StackingError> {
    if stack.len() > usize::from(c.cap[place]) {
        return Err(StackingError::CapacityExceeded {
            place: names.place_name(place),
            capacity: usize::from(c.cap[place]),
            count: stack.len(),
            context,
        });
    }
    for &part in stack {
        if c.size[part] > c.max_size[place] {
            return Err(StackingError::TooLarge {
                part: names.part_name(part),
                size: c.size[part],
                place: names.place_name(place),
                max_size: c.max_size[place],
                context,
            });
        }
        if c.never[part] & (1 << place) != 0 {
            return Err(StackingError::NeverVisit {
                part: names.part_name(part),
                place: names.place_name(place),
                context,
            });
        }
    }
    Ok(())
}

fn check_rest(
    names: &Names,
    c: &Compiled,
    place: usize,
    stack: &[usize],
    context: &'static str,
) -> Result<(), StackingError> {
    for pair in stack.windows(2) {
        if c.rest_on[pair[1]] & (1 << pair[0]) == 0 {
            return Err(StackingError::RestForbidden {
                upper: names.part_name(pair[1]),
                lower: names.part_name(pair[0]),
                place: names.place_name(place),
                rule: names.task.task.rules.rest.name(),
                context,
            });
        }
    }
    Ok(())
}

/// Resolves the named stacks of `map` into part indices, refusing a part listed twice (also
/// against `seen`, the places of parts already listed).
fn resolve(
    names: &Names,
    map: &std::collections::BTreeMap<String, Vec<String>>,
    context: &'static str,
    seen: &mut [Option<usize>],
) -> Result<Vec<(usize, Vec<usize>)>, StackingError> {
    let mut out = Vec::new();
    for (place_name, stack) in map {
        let place = names.place(place_name, || context.to_string())?;
        let mut parts = Vec::new();
        for part_name in stack {
            let part = names.part(part_name, || {
                format!("{context}, stack of place {place_name}")
            })?;
            if let Some(first) = seen[part] {
                return Err(StackingError::PartTwice {
                    part: part_name.clone(),
                    context,
                    first: names.place_name(first),
                    second: place_name.clone(),
                });
            }
            seen[part] = Some(place);
            parts.push(part);
        }
        out.push((place, parts));
    }
    Ok(out)
}

fn initial(names: &Names, c: &mut Compiled) -> Result<(), StackingError> {
    let mut seen = vec![None; c.size.len()];
    for (place, stack) in resolve(names, &names.task.task.initial, INITIAL, &mut seen)? {
        check_stack(names, c, place, &stack, INITIAL)?;
        // A supply's stack is given, never built by the robot: the rest rule is for moves.
        if !c.supply[place] {
            check_rest(names, c, place, &stack, INITIAL)?;
        }
        c.initial[place] = stack;
    }
    if let Some(part) = seen.iter().position(Option::is_none) {
        return Err(StackingError::PartNotPlaced {
            part: names.part_name(part),
        });
    }
    Ok(())
}

fn goal(names: &Names, c: &mut Compiled) -> Result<(), StackingError> {
    let goal = &names.task.task.goal;
    let mut seen = vec![None; c.size.len()];
    let exact = resolve(names, &goal.stacks, GOAL, &mut seen)?;
    let at = resolve(names, &goal.at, GOAL, &mut seen)?;
    if seen.iter().all(Option::is_none) {
        return Err(StackingError::EmptyGoal);
    }
    for (place, stack) in &exact {
        check_stack(names, c, *place, stack, GOAL)?;
        check_rest(names, c, *place, stack, GOAL)?;
        c.exact_len[*place] = stack.len() as u8;
        for (level, &part) in stack.iter().enumerate() {
            c.goal_place[part] = *place as u8;
            c.goal_level[part] = level as u8;
        }
    }
    for (place, parts) in &at {
        if let Some((_, stack)) = exact.iter().find(|(p, _)| p == place) {
            // An exact stack leaves no room for other parts at its place.
            return Err(StackingError::CapacityExceeded {
                place: names.place_name(*place),
                capacity: stack.len(),
                count: stack.len() + parts.len(),
                context: GOAL,
            });
        }
        check_stack(names, c, *place, parts, GOAL)?;
        for &part in parts {
            c.goal_place[part] = *place as u8;
        }
    }
    for (part, place) in seen.iter().enumerate() {
        if let Some(place) = *place {
            if c.supply[place] {
                return Err(StackingError::GoalOnSupply {
                    part: names.part_name(part),
                    place: names.place_name(place),
                });
            }
        }
    }
    Ok(())
}

fn precedences(names: &Names, c: &mut Compiled) -> Result<(), StackingError> {
    let n = c.size.len();
    for rule in &names.task.task.rules.before {
        let context = || format!("rule before ({} before {})", rule.first, rule.then);
        let first = names.part(&rule.first, context)?;
        let then = names.part(&rule.then, context)?;
        let bad = |why: String| StackingError::BadPrecedence {
            first: rule.first.clone(),
            then: rule.then.clone(),
            why,
        };
        if first == then {
            return Err(bad("a part cannot come before itself".into()));
        }
        for part in [first, then] {
            if c.goal_place[part] == NONE {
                return Err(bad(format!(
                    "part {:?} has no goal place, so it is never placed",
                    names.part_name(part)
                )));
            }
        }
        c.preds[then] |= 1 << first;
        c.succs[first] |= 1 << then;
    }
    // Transitive closure: closure[b] = every part that must come before b.
    let mut closure = c.preds.clone();
    for k in 0..n {
        for b in 0..n {
            if closure[b] & (1 << k) != 0 {
                closure[b] |= closure[k];
            }
        }
    }
    if let Some(start) = (0..n).find(|&p| closure[p] & (1 << p) != 0) {
        return Err(StackingError::PrecedenceCycle {
            cycle: cycle_through(names, c, &closure, start),
        });
    }
    for place in (0..c.exact_len.len()).filter(|&p| c.exact_len[p] != NONE) {
        let stack: Vec<usize> = (0..n).filter(|&i| c.goal_place[i] == place as u8).collect();
        for &lower in &stack {
            for &upper in &stack {
                if c.goal_level[upper] > c.goal_level[lower] && closure[lower] & (1 << upper) != 0 {
                    return Err(StackingError::GoalOrderConflict {
                        upper: names.part_name(upper),
                        lower: names.part_name(lower),
                        place: names.place_name(place),
                    });
                }
            }
        }
    }
    let at_goal = |part: usize| {
        c.goal_place[part] != NONE && c.initial[usize::from(c.goal_place[part])].contains(&part)
    };
    for then in 0..n {
        if c.preds[then] == 0 || !at_goal(then) {
            continue;
        }
        if let Some(first) = (0..n).find(|&a| c.preds[then] & (1 << a) != 0 && !at_goal(a)) {
            return Err(StackingError::InitialPrecedence {
                first: names.part_name(first),
                then: names.part_name(then),
            });
        }
    }
    Ok(())
}

/// A cycle of direct precedences through `start` (which precedes itself), in "before" order.
fn cycle_through(names: &Names, c: &Compiled, closure: &[u32], start: usize) -> Vec<String> {
    // Walk backwards over direct predecessors that still reach `start`.
    let mut cycle = vec![start];
    let mut at = start;
    for _ in 0..c.size.len() {
        let next = (0..c.size.len())
            .find(|&a| {
                c.preds[at] & (1 << a) != 0 && (a == start || closure[a] & (1 << start) != 0)
            })
            .unwrap_or(start);
        cycle.push(next);
        if next == start {
            break;
        }
        at = next;
    }
    cycle.reverse();
    cycle.into_iter().map(|p| names.part_name(p)).collect()
}

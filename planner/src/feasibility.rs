//! Motion in the loop (issue 8): the task layer learns from the motion layer.
//!
//! [`MotionModel`] answers, for a move of the top disc, whether the robot can do it in this cell
//! — the pick and place poses reachable along their vertical lines without a change of
//! configuration, and a collision-free transfer between the two approach poses with the disc
//! attached (the pipeline's planner, its options and seed) — and how long its motion takes (the
//! gripper-to-gripper pieces retimed by the timing layer exactly as the pipeline does).
//!
//! Two environments use it:
//! - feasibility only ([`Feasibility::Motion`], [`TaskCosts::Moves`]): the task crate's
//!   [`task::Oracle`] over [`Hanoi`], an impossible move being [`Verdict::Illegal`] (−∞);
//! - time costs ([`TaskCosts::Time`]): [`TimedCell`], whose state also holds the bar the robot
//!   stands above (the empty motion to the next pick depends on it), with reward
//!   R(s, a) − (time of the move \[s\]); post-optimised undiscounted (γ = 1) so that the greedy plan
//!   minimises the sum of move times, i.e. the cycle time.
//!
//! # When time costs can change the plan, and what can block a move
//! Every move is timed as lines, gripper dwells and joint-space transfers between the bars'
//! fixed approach joints ([`crate::pipeline::approach_joints`]). Without speed zones, a direct
//! transfer a → b is never slower than a → c → b: each joint travels no further (triangle
//! inequality per joint), and the two moves add two lines, two dwells and a stop. And when a
//! carried disc can go a → c and c → b, the two transfers joined above bar c are themselves a
//! collision-free carried detour a → b (above bar c the disc clears every stack, since the
//! approach height clears the highest). Hence:
//! - with detours allowed, no obstacle can block a 1 ↔ 3 carry while 1 ↔ 2 and 2 ↔ 3 stay
//!   possible — only a planner that misses the detour through bar 2 could; a cell blocks
//!   1 ↔ 3 by forbidding carried detours (`motion.carry_detours = false`,
//!   `tests/cells/blocked_1_3.toml`), not by its geometry;
//! - obstacles alone do not make time costs pick more moves: that needs the planner's detour
//!   a → b to be slower than the two moves through bar c, i.e. worse than the detour it could
//!   have taken above bar c (on every obstacle cell tried the planner's detour was faster).
//!
//! Reduced-speed zones (`speed_zones` in the cell, `motion::zone`) break the triangle: a motion
//! whose TCP passes a zone is slowed near it, and the collision planner does not route around
//! a zone (it is not an obstacle). A zone across the direct path 1 ↔ 3 makes the direct moves
//! slow, and time costs then trade them for moves through bar 2: on
//! `cells/hand_in_window.toml` (n = 3) 9 moves and 42.0 s against the fewest-moves plan's 7
//! moves and 50.1 s. [`LoopReport::fewest_moves`]
//! gives the fewest-moves plan's cycle time next to the time-cost plan's.
//!
//! # Cache keys, and why they are sound
//! Every answer is cached; a key holds everything the motion depends on in the model:
//! - a line (approach or retreat) at (bar, level, direction): its poses are
//!   [`Cell::grasp_pose`]/[`Cell::approach_pose`], functions of bar and level only, and the IK
//!   walk starts from the bar's approach joints (fixed per bar);
//! - a loaded transfer at (disc, from bar, to bar): it runs between the two approach poses (no
//!   level in them), in the static world (table, bars, fixtures) with disc `disc` attached at
//!   its grasp (the same relative pose at every level). The discs resting on the bars are not
//!   in this world: they stay below the approach height, which clears the highest stack; the
//!   final validation of the pipeline checks them;
//! - the timing of a loaded piece at (disc, from, from level, to, to level), and of an empty
//!   piece at (bar the robot stands above, level of the disc it placed there, from, from level):
//!   a piece is the retreat line, the transfer and the approach line, so these are exactly the
//!   keys of its parts.

use std::collections::BTreeMap;

use kinematics::Joints;
use robots::Robot;
use serde::Serialize;
use task::{
    post_optimise, rollout_policy, Agent, Environment, Hanoi, HanoiSpec, HanoiState, LearnOptions,
    Oracle, Outcome, StateAction, TaskError, TaskProgram, Verdict, HANOI_ACTIONS, ILLEGAL,
};

use crate::cell::Cell;
use crate::pipeline::lines::{walk_line, MAX_LINE_JUMP};
use crate::pipeline::poses::{approach_error, approach_joints, ApproachSolution};
use crate::pipeline::timing::{time_piece, Piece, TopCorner};
use crate::pipeline::transfers::{transfer_path, TransferRefusal};
use crate::pipeline::world::{disc_obstacle, planning_world};
use crate::pipeline::PlanError;

/// Which moves the task layer may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Feasibility {
    /// The rules of the game only (the paper).
    #[default]
    Rules,
    /// The rules, and only moves the motion layer can do in this cell.
    Motion,
}

/// What the task layer's post-optimisation minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TaskCosts {
    /// The number of moves (the paper: reward 1 at the goal, discounted).
    #[default]
    Moves,
    /// The motion time of the moves \[s\] (implies motion feasibility).
    Time,
}

/// How often the motion layer was asked, and how often the cache answered instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MotionCalls {
    /// IK walks along an approach or retreat line.
    pub lines: usize,
    /// Transfer planner calls (`motion::planner::plan_path`).
    pub transfers: usize,
    /// Timing-layer calls (`motion::timing::retime`).
    pub timings: usize,
    /// Questions answered from the cache.
    pub cache_hits: usize,
}

impl MotionCalls {
    /// Calls into the motion layer (lines + transfers + timings).
    pub fn total(&self) -> usize {
        self.lines + self.transfers + self.timings
    }
}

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

/// Why [`MotionModel`] judges a move, or a part of one, impossible for the robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MoveRefusal {
    /// The IK has no solution for the approach pose above the bar.
    #[error("the approach pose above bar {bar} is out of reach")]
    ApproachUnreachable {
        /// The bar (1..=3).
        bar: u8,
    },
    /// A vertical line needs a change of configuration.
    #[error("the {direction} line at bar {bar}, level {level} changes configuration (A{joint})")]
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
    #[error("the {direction} line at bar {bar}, level {level} leaves the reach")]
    LineOutOfReach {
        /// Down or up.
        direction: Direction,
        /// The bar.
        bar: u8,
        /// The level.
        level: usize,
    },
    /// The direct transfer carrying a disc collides, and the cell forbids carried detours.
    #[error("the direct transfer collides (no detours with a disc)")]
    CarriedDetourForbidden,
    /// The planner found no collision-free transfer within its budget.
    #[error("no collision-free transfer within {iterations} planner iterations")]
    NoPath {
        /// The planner's budget.
        iterations: usize,
    },
    /// The collision world refused a question (a start or goal in collision, a bad body).
    #[error(transparent)]
    World(#[from] motion::world::WorldError),
    /// The transfer of a disc is impossible.
    #[error("transfer of disc {disc} from bar {from} to bar {to}: {why}")]
    Transfer {
        /// The disc.
        disc: usize,
        /// From bar.
        from: u8,
        /// To bar.
        to: u8,
        /// Why.
        why: Box<MoveRefusal>,
    },
    /// The empty transfer to a bar is impossible.
    #[error("empty transfer to bar {to}: {why}")]
    EmptyTransfer {
        /// To bar.
        to: u8,
        /// Why.
        why: Box<MoveRefusal>,
    },
    /// No empty piece (retreat, empty transfer, approach) could be timed between two bars.
    #[error("no empty motion from bar {from} to bar {to}")]
    NoEmptyMotion {
        /// The bar the robot stands above (0: the start).
        from: u8,
        /// The bar of the next pick.
        to: u8,
    },
}

/// A reason why moves allowed by the rules were impossible for the robot, with the first move
/// (by geometry) it forbade and how many distinct geometries it forbade.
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
    /// Why (written as its message).
    #[serde(serialize_with = "as_text")]
    pub reason: MoveRefusal,
}

fn as_text<S: serde::Serializer>(r: &MoveRefusal, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(r)
}

impl AvoidedMove {
    /// The move as `disc 2 bar 1 level 0 -> bar 3 level 0` (`empty` for a motion without a
    /// disc).
    pub fn example(&self) -> String {
        let what = if self.disc == 0 {
            "empty".to_owned()
        } else {
            format!("disc {}", self.disc)
        };
        format!(
            "{what} bar {} level {} -> bar {} level {}",
            self.from.0, self.from.1, self.to.0, self.to.1
        )
    }
}

/// What motion in the loop did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopReport {
    /// The feasibility mode.
    pub feasibility: Feasibility,
    /// The cost mode.
    pub task_costs: TaskCosts,
    /// Motion-layer calls and cache hits.
    pub calls: MotionCalls,
    /// Every reason a move was judged impossible (one entry per reason).
    pub avoided: Vec<AvoidedMove>,
    /// Moves of the plan.
    pub moves: usize,
    /// The cycle time the model predicts for the plan (time costs only; the model times the
    /// pieces as the default blended timing does) \[s\].
    pub predicted_cycle_time: Option<f64>,
    /// With time costs: the fewest-moves plan under the same feasibility (the plan
    /// `--task-costs moves --feasibility motion` gives), for comparison.
    pub fewest_moves: Option<FewestMoves>,
    /// Whether the post-optimisation reached its fixed point (else the plan may not be optimal).
    pub post_converged: bool,
}

/// The fewest-moves plan of a cell, timed by the same model as the time-cost plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FewestMoves {
    /// Its moves.
    pub moves: usize,
    /// Its cycle time as the model predicts it (what `tamp plan` gives for it) \[s\].
    pub predicted_cycle_time: f64,
    /// Whether it is the same sequence of moves as the time-cost plan.
    pub same_plan: bool,
}

/// The motion layer as the task layer sees it: feasibility and duration of moves, cached.
pub struct MotionModel {
    cell: Cell,
    robot: Robot,
    world: motion::world::CollisionWorld,
    start: Joints,
    above: [Option<Joints>; 3],
    lines: BTreeMap<(u8, usize, bool), Result<Vec<Joints>, MoveRefusal>>,
    transfers: BTreeMap<(usize, u8, u8), Result<Vec<Joints>, MoveRefusal>>,
    empty: BTreeMap<(u8, u8), Result<Vec<Joints>, MoveRefusal>>,
    loaded_times: BTreeMap<(usize, u8, usize, u8, usize), Option<f64>>,
    empty_times: BTreeMap<(u8, usize, u8, usize), Option<f64>>,
    avoided: BTreeMap<(usize, u8, usize, u8, usize), MoveRefusal>,
    zones: Vec<motion::zone::SpeedZone>,
    /// How the line tops are passed, as in the pipeline.
    corner: TopCorner,
    /// The calls so far.
    pub calls: MotionCalls,
}

impl MotionModel {
    /// The model of `cell` (validated) with its `robot` ([`crate::pipeline::robot_for`]).
    pub fn new(cell: &Cell, robot: &Robot) -> Result<Self, PlanError> {
        Self::with_approach(cell, robot, &approach_joints(cell, robot))
    }

    /// [`MotionModel::new`] with the approach joints solved already
    /// ([`crate::pipeline::approach_joints`]).
    pub fn with_approach(
        cell: &Cell,
        robot: &Robot,
        approach: &[ApproachSolution],
    ) -> Result<Self, PlanError> {
        let mut world = planning_world(cell, robot)?;
        for d in 1..=cell.discs.count {
            world.remove_obstacle(&format!("disc_{d}"))?;
        }
        let n = cell.discs.count;
        let start = approach_error(approach, 1, n, n.saturating_sub(1))?;
        let above = [0, 1, 2].map(|i| approach[i].ok());
        Ok(Self {
            cell: cell.clone(),
            robot: robot.clone(),
            world,
            start,
            above,
            lines: BTreeMap::new(),
            transfers: BTreeMap::new(),
            empty: BTreeMap::new(),
            loaded_times: BTreeMap::new(),
            empty_times: BTreeMap::new(),
            avoided: BTreeMap::new(),
            zones: cell.speed_zones.iter().map(|z| z.to_zone()).collect(),
            corner: TopCorner::for_cell(cell),
            calls: MotionCalls::default(),
        })
    }

    fn above(&self, bar: u8) -> Result<Joints, MoveRefusal> {
        self.above[usize::from(bar - 1)].ok_or(MoveRefusal::ApproachUnreachable { bar })
    }

    /// The IK waypoints of the line at (`bar`, `level`): down from the approach pose (`down`) or
    /// up from the grasp, as the pipeline records them (`pipeline::line_waypoints` of the 2 mm
    /// steps).
    fn line(&mut self, bar: u8, level: usize, down: bool) -> Result<Vec<Joints>, MoveRefusal> {
        if let Some(r) = self.lines.get(&(bar, level, down)) {
            self.calls.cache_hits += 1;
            return r.clone();
        }
        self.calls.lines += 1;
        let r = self.walk(bar, level, down);
        self.lines.insert((bar, level, down), r.clone());
        r
    }

    fn walk(&mut self, bar: u8, level: usize, down: bool) -> Result<Vec<Joints>, MoveRefusal> {
        let top = self.cell.approach_pose(bar.into());
        let grasp = self.cell.grasp_pose(bar.into(), level);
        let mut q = self.above(bar)?;
        let (from, to) = if down {
            (top, grasp)
        } else {
            q = self.line(bar, level, true)?.last().copied().unwrap_or(q);
            (grasp, top)
        };
        let direction = if down {
            Direction::Approach
        } else {
            Direction::Retreat
        };
        walk_line(&self.robot, &from, &to, q).map_err(|e| match e.first_jump(MAX_LINE_JUMP) {
            Some((j, _)) => MoveRefusal::ConfigurationJump {
                direction,
                bar,
                level,
                joint: j + 1,
            },
            None => MoveRefusal::LineOutOfReach {
                direction,
                bar,
                level,
            },
        })
    }

    fn plan(
        &mut self,
        q0: &Joints,
        q1: &Joints,
        carrying: bool,
    ) -> Result<Vec<Joints>, MoveRefusal> {
        self.calls.transfers += 1;
        match transfer_path(&self.cell, &self.world, q0, q1, carrying)? {
            Ok(t) => Ok(t.waypoints),
            Err(TransferRefusal::NoDetoursWithDisc) => Err(MoveRefusal::CarriedDetourForbidden),
            Err(TransferRefusal::NoPath { iterations }) => Err(MoveRefusal::NoPath { iterations }),
        }
    }

    /// The transfer of `disc` between the approach poses of `from` and `to` (waypoints after
    /// the start).
    fn transfer(&mut self, disc: usize, from: u8, to: u8) -> Result<Vec<Joints>, MoveRefusal> {
        if let Some(r) = self.transfers.get(&(disc, from, to)) {
            self.calls.cache_hits += 1;
            return r.clone();
        }
        let r = (|| {
            let grasp = self.line(from, 0, true)?.last().copied();
            // a line that walks holds its end at least
            let grasp = grasp.ok_or(MoveRefusal::LineOutOfReach {
                direction: Direction::Approach,
                bar: from,
                level: 0,
            })?;
            let (q0, q1) = (self.above(from)?, self.above(to)?);
            let obstacle = disc_obstacle(&self.cell, disc, from.into(), 0)?;
            let name = obstacle.name.clone();
            self.world.add_obstacle(obstacle)?;
            self.world.attach_obstacle(&name, &grasp)?;
            let r = self.plan(&q0, &q1, true);
            self.world.detach();
            r.map_err(|why| MoveRefusal::Transfer {
                disc,
                from,
                to,
                why: Box::new(why),
            })
        })();
        self.transfers.insert((disc, from, to), r.clone());
        r
    }

    fn empty_transfer(&mut self, from: u8, to: u8) -> Result<Vec<Joints>, MoveRefusal> {
        if let Some(r) = self.empty.get(&(from, to)) {
            self.calls.cache_hits += 1;
            return r.clone();
        }
        let q0 = if from == 0 {
            Ok(self.start)
        } else {
            self.above(from)
        };
        let r = q0.and_then(|q0| {
            let q1 = self.above(to)?;
            self.plan(&q0, &q1, false)
        });
        let r = r.map_err(|why| MoveRefusal::EmptyTransfer {
            to,
            why: Box::new(why),
        });
        self.empty.insert((from, to), r.clone());
        r
    }

    /// Whether `disc` can be moved from (`from`, `from_level`) to (`to`, `to_level`): the
    /// reason if not.
    pub fn check_move(
        &mut self,
        disc: usize,
        from: (u8, usize),
        to: (u8, usize),
    ) -> Result<(), MoveRefusal> {
        let r = self
            .line(from.0, from.1, true)
            .and_then(|_| self.line(from.0, from.1, false))
            .and_then(|_| self.transfer(disc, from.0, to.0))
            .and_then(|_| self.line(to.0, to.1, true))
            .map(|_| ());
        if let Err(reason) = &r {
            self.avoided
                .entry((disc, from.0, from.1, to.0, to.1))
                .or_insert_with(|| reason.clone());
        }
        r
    }

    /// Times the piece made of `parts` one after the other as the pipeline does: the end of
    /// every part stops (the tops of the lines, the detour waypoints and the gripper), and the
    /// ends of the parts in `tops` are line tops the timing may pass.
    fn retime(&mut self, parts: &[&[Joints]], tops: &[usize]) -> Option<f64> {
        let mut points = Vec::new();
        let mut stops = Vec::new();
        let mut top_flags = Vec::new();
        for (p, part) in parts.iter().enumerate() {
            points.extend_from_slice(part);
            stops.extend((0..part.len()).map(|i| i + 1 == part.len()));
            top_flags.extend((0..part.len()).map(|i| i + 1 == part.len() && tops.contains(&p)));
        }
        if points
            .windows(2)
            .all(|w| crate::pipeline::sample::joint_gap(&w[0], &w[1]) <= 1e-9)
        {
            return Some(0.0);
        }
        self.calls.timings += 1;
        let piece = Piece {
            path: motion::timing::JointPath::with_stops(points, stops),
            tops: top_flags,
        };
        match time_piece(&self.robot, &self.zones, Some(&self.corner), &piece) {
            Ok(Some(t)) => Some(motion::sample::Timed::duration(&t.timed.trajectory)),
            Ok(None) => Some(0.0),
            Err(_) => None,
        }
    }

    /// The duration of the piece from the grasp at `from` to the grasp at `to` carrying `disc`
    /// (retreat, transfer, approach) \[s\], or `None` if impossible.
    pub fn loaded_time(&mut self, disc: usize, from: (u8, usize), to: (u8, usize)) -> Option<f64> {
        let key = (disc, from.0, from.1, to.0, to.1);
        if let Some(t) = self.loaded_times.get(&key) {
            self.calls.cache_hits += 1;
            return *t;
        }
        let t = self.check_move(disc, from, to).ok().and_then(|_| {
            let up = self.line(from.0, from.1, false).ok()?;
            let start = *self.line(from.0, from.1, true).ok()?.last()?;
            let mid = self.transfer(disc, from.0, to.0).ok()?;
            let down = self.line(to.0, to.1, true).ok()?;
            {
                let (parts, tops) = piece_parts(&start, &up, &mid, &down);
                self.retime(&parts, &tops)
            }
        });
        self.loaded_times.insert(key, t);
        t
    }

    /// The duration of the empty piece from the place at (`at`, `at_level`) (`at` = 0: the start
    /// above bar 1) to the grasp at `to` \[s\], or `None` if impossible.
    pub fn empty_time(&mut self, at: (u8, usize), to: (u8, usize)) -> Option<f64> {
        let key = (at.0, at.1, to.0, to.1);
        if let Some(t) = self.empty_times.get(&key) {
            self.calls.cache_hits += 1;
            return *t;
        }
        let t = (|| {
            let (start, up) = if at.0 == 0 {
                (self.start, Vec::new())
            } else {
                (
                    *self.line(at.0, at.1, true).ok()?.last()?,
                    self.line(at.0, at.1, false).ok()?,
                )
            };
            let mid = self.empty_transfer(at.0, to.0).ok()?;
            let down = self.line(to.0, to.1, true).ok()?;
            {
                let (parts, tops) = piece_parts(&start, &up, &mid, &down);
                self.retime(&parts, &tops)
            }
        })();
        if t.is_none() {
            self.avoided
                .entry((0, at.0, at.1, to.0, to.1))
                .or_insert(MoveRefusal::NoEmptyMotion {
                    from: at.0,
                    to: to.0,
                });
        }
        self.empty_times.insert(key, t);
        t
    }

    /// The final piece: the retreat after the last place at (`bar`, `level`) \[s\].
    pub fn final_time(&mut self, bar: u8, level: usize) -> Option<f64> {
        let start = *self.line(bar, level, true).ok()?.last()?;
        let up = self.line(bar, level, false).ok()?;
        self.retime(&[&[start], &up], &[])
    }

    /// Every reason a move was judged impossible so far, with its first move and count.
    pub fn avoided(&self) -> Vec<AvoidedMove> {
        // one entry per message, in the messages' order
        let mut by_reason: BTreeMap<String, AvoidedMove> = BTreeMap::new();
        for (&(disc, f, fl, t, tl), reason) in &self.avoided {
            by_reason
                .entry(reason.to_string())
                .or_insert_with(|| AvoidedMove {
                    count: 0,
                    disc,
                    from: (f, fl),
                    to: (t, tl),
                    reason: reason.clone(),
                })
                .count += 1;
        }
        by_reason.into_values().collect()
    }
}

/// A slot on a bar: (bar 1..=3, level).
type Slot = (u8, usize);

/// The parts of a piece that each end in a stop, as the pipeline times them: the start, the
/// retreat line, every waypoint of the transfer (a detour stops at each), the approach line;
/// and which parts end at a line top that meets the transfer (the retreat line and the
/// transfer's last waypoint).
fn piece_parts<'a>(
    start: &'a Joints,
    up: &'a [Joints],
    mid: &'a [Joints],
    down: &'a [Joints],
) -> (Vec<&'a [Joints]>, Vec<usize>) {
    let mut parts = vec![std::slice::from_ref(start), up];
    let mut tops = if up.is_empty() { vec![] } else { vec![1] };
    parts.extend(mid.chunks(1));
    if !mid.is_empty() {
        tops.push(parts.len() - 1);
    }
    parts.push(down);
    (parts, tops)
}

/// The disc, pick (bar, level) and place (bar, level) of action `a` in `s`, if the rules allow it.
fn geometry(s: &HanoiState, discs: usize, a: usize) -> Option<(usize, Slot, Slot)> {
    let (from, to) = HANOI_ACTIONS[a];
    let (tops, counts) = s.tops_and_counts(discs);
    let disc = tops[usize::from(from - 1)]?;
    if tops[usize::from(to - 1)].is_some_and(|t| t < disc) {
        return None;
    }
    Some((
        disc,
        (from, counts[usize::from(from - 1)] - 1),
        (to, counts[usize::from(to - 1)]),
    ))
}

/// A state of [`TimedCell`]: the discs, and the bar the robot stands above (0 = the start).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CellState {
    /// Where the discs are.
    pub hanoi: HanoiState,
    /// The bar of the last place (the robot is above it), 0 before the first move.
    pub at: u8,
}

/// Hanoi in a cell with time costs: R = R_hanoi − (empty piece + loaded piece + two gripper
/// dwells) \[s\]; a move the robot cannot do is illegal.
pub struct TimedCell<'m> {
    hanoi: Hanoi,
    model: &'m mut MotionModel,
}

impl<'m> TimedCell<'m> {
    /// The environment of `spec` in `model`'s cell.
    pub fn new(spec: &HanoiSpec, model: &'m mut MotionModel) -> Result<Self, TaskError> {
        Ok(Self {
            hanoi: Hanoi::new(spec)?,
            model,
        })
    }

    /// The time of action `a` in `s` \[s\], `None` if illegal or impossible.
    pub fn move_time(&mut self, s: &CellState, a: usize) -> Option<f64> {
        let n = self.hanoi.spec().discs;
        let (disc, from, to) = geometry(&s.hanoi, n, a)?;
        let at_level = if s.at == 0 {
            0
        } else {
            s.hanoi.tops_and_counts(n).1[usize::from(s.at - 1)].checked_sub(1)?
        };
        let empty = self.model.empty_time((s.at, at_level), from)?;
        let loaded = self.model.loaded_time(disc, from, to)?;
        Some(empty + loaded + 2.0 * self.model.cell.motion.gripper_dwell)
    }
}

impl Environment for TimedCell<'_> {
    type State = CellState;

    fn action_count(&self) -> usize {
        HANOI_ACTIONS.len()
    }

    fn start(&self) -> CellState {
        CellState {
            hanoi: self.hanoi.start(),
            at: 0,
        }
    }

    fn is_target(&self, s: &CellState) -> bool {
        self.hanoi.is_target(&s.hanoi)
    }

    fn step(&mut self, s: &CellState, a: usize) -> Outcome<CellState> {
        let out = self.hanoi.step(&s.hanoi, a);
        let illegal = Outcome {
            reward: ILLEGAL,
            next: *s,
        };
        if out.reward == ILLEGAL {
            return illegal;
        }
        match self.move_time(s, a) {
            Some(t) => Outcome {
                reward: out.reward - t,
                next: CellState {
                    hanoi: out.next,
                    at: HANOI_ACTIONS[a].1,
                },
            },
            None => illegal,
        }
    }

    fn state_key(&self, s: &CellState) -> Option<usize> {
        Some(s.hanoi.0 as usize * 4 + usize::from(s.at))
    }

    fn key_bound(&self) -> Option<usize> {
        self.hanoi.key_bound().map(|k| 4 * k)
    }
}

/// A rolled-out plan: states and actions.
type Plan<S> = Vec<StateAction<S>>;

/// Learns to coverage in `env`, post-optimises with discount `gamma` and rolls out the plan.
fn learn_plan<E: Environment>(
    env: &mut E,
    options: &LearnOptions,
    gamma: f64,
) -> Result<(Plan<E::State>, bool), TaskError> {
    options.validate()?;
    let mut agent = Agent::new(env);
    let learning = agent.learn(env, options)?;
    let rows = agent.states().len();
    if learning.status == task::LearnStatus::Covered && !(0..rows).any(|r| agent.is_target_row(r)) {
        return Err(TaskError::GoalNotReached {
            states: rows,
            status: learning.status,
        });
    }
    let post = post_optimise(&agent, gamma, options.post_optimisation, false);
    let plan = rollout_policy(env, &agent, |row| post.action(row)).map_err(|source| {
        TaskError::NoPlan {
            status: learning.status,
            source,
        }
    })?;
    Ok((plan, post.report.converged))
}

/// The fewest-moves plan of `spec` with the moves `model` cannot do illegal (the paper's
/// rewards, discounted), and whether its post-optimisation converged.
fn fewest_moves_plan(
    model: &mut MotionModel,
    spec: &HanoiSpec,
    learn: &LearnOptions,
) -> Result<(Plan<HanoiState>, bool), PlanError> {
    let n = spec.discs;
    let mut env = Oracle::new(
        Hanoi::new(spec)?,
        |s: &HanoiState, a: usize| match geometry(s, n, a) {
            Some((disc, from, to)) if model.check_move(disc, from, to).is_err() => Verdict::Illegal,
            _ => Verdict::Keep,
        },
    );
    match learn_plan(&mut env, learn, learn.gamma) {
        Ok(learned) => Ok(learned),
        Err(e) => {
            drop(env);
            Err(goal_blocked(model, e))
        }
    }
}

/// The cycle time `model` predicts for the moves of `plan` (as [`TimedCell`] times them, the
/// final retreat included) \[s\]; `None` if a move is impossible.
fn sequence_time(
    model: &mut MotionModel,
    spec: &HanoiSpec,
    plan: &[StateAction<HanoiState>],
) -> Option<f64> {
    let mut env = TimedCell::new(spec, model).ok()?;
    let mut s = env.start();
    let mut total = 0.0;
    for p in plan {
        if let Some(a) = p.action {
            total += env.move_time(&s, a)?;
            let out = env.step(&s, a);
            if out.reward == ILLEGAL {
                return None;
            }
            s = out.next;
        }
    }
    let n = spec.discs;
    let level = s.hanoi.tops_and_counts(n).1[usize::from(s.at.max(1) - 1)].checked_sub(1)?;
    Some(total + model.final_time(s.at, level)?)
}

/// [`PlanError::GoalBlocked`] naming the impossible moves when `e` says the goal was never
/// reached; otherwise `e` as it is.
fn goal_blocked(model: &MotionModel, e: TaskError) -> PlanError {
    if !matches!(e, TaskError::GoalNotReached { .. }) {
        return e.into();
    }
    PlanError::GoalBlocked {
        avoided: avoided_text(model),
        source: e,
    }
}

/// The task program of `spec` in `cell` under `feasibility` and `costs`, and what motion in the
/// loop did (`None` for rules-only, fewest moves: plain [`task::solve`]).
///
/// # Errors
/// [`PlanError::Task`] when no plan reaches the goal (e.g. every way is blocked), and the errors
/// of building the collision world.
pub fn task_program(
    cell: &Cell,
    robot: &Robot,
    above: &[ApproachSolution],
    spec: &HanoiSpec,
    learn: &LearnOptions,
    feasibility: Feasibility,
    costs: TaskCosts,
) -> Result<(TaskProgram, Option<LoopReport>), PlanError> {
    if feasibility == Feasibility::Rules && costs == TaskCosts::Moves {
        return Ok((task::solve(spec, learn)?.program, None));
    }
    let mut model = MotionModel::with_approach(cell, robot, above)?;
    let n = spec.discs;
    let mut fewest = None;
    let (sequence, predicted, post_converged) = match costs {
        TaskCosts::Moves => {
            let (plan, converged) = fewest_moves_plan(&mut model, spec, learn)?;
            (plan, None, converged)
        }
        TaskCosts::Time => {
            let mut env = TimedCell::new(spec, &mut model)?;
            // Undiscounted: the value of the start is 1 − (sum of move times).
            let (plan, converged) = match learn_plan(&mut env, learn, 1.0) {
                Ok(learned) => learned,
                Err(e) => {
                    drop(env);
                    return Err(goal_blocked(&model, e));
                }
            };
            let mut total = 0.0;
            for p in &plan {
                if let Some(a) = p.action {
                    total += env.move_time(&p.state, a).unwrap_or(f64::NAN);
                }
            }
            let sequence: Vec<StateAction<HanoiState>> = plan
                .iter()
                .map(|p| StateAction {
                    state: p.state.hanoi,
                    action: p.action,
                })
                .collect();
            let last = plan.last().map(|p| p.state.at).unwrap_or(spec.goal_bar);
            let fin = model.final_time(last, n - 1).unwrap_or(f64::NAN);
            // The fewest-moves plan under the same feasibility, timed by the same model.
            let (moves_plan, _) = fewest_moves_plan(&mut model, spec, learn)?;
            let moves = moves_plan.iter().filter(|p| p.action.is_some()).count();
            fewest = Some(FewestMoves {
                moves,
                predicted_cycle_time: sequence_time(&mut model, spec, &moves_plan)
                    .unwrap_or(f64::NAN),
                same_plan: moves_plan == sequence,
            });
            (sequence, Some(total + fin), converged)
        }
    };
    let program = TaskProgram::from_sequence(n, &sequence);
    let report = LoopReport {
        feasibility: Feasibility::Motion,
        task_costs: costs,
        calls: model.calls,
        avoided: model.avoided(),
        moves: program.moves(),
        predicted_cycle_time: predicted,
        fewest_moves: fewest,
        post_converged,
    };
    Ok((program, Some(report)))
}

/// The cycle time the model predicts for a plan, and what it took to predict it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictedCycle {
    /// The cost mode whose plan was timed: [`TaskCosts::Moves`] the plan `tamp plan` makes by
    /// default (rules only, fewest moves), [`TaskCosts::Time`] the plan of `tamp plan
    /// --task-costs time` (motion feasibility, time costs).
    pub task_costs: TaskCosts,
    /// Moves of the plan.
    pub moves: usize,
    /// The cycle time the model predicts for it, i.e. `tamp plan`'s `cycle_time` with the
    /// default blended timing \[s\].
    pub cycle_time: f64,
    /// With time costs: the fewest-moves plan under motion feasibility, timed by the same model.
    pub fewest_moves: Option<FewestMoves>,
    /// Motion-layer calls and cache hits.
    pub calls: MotionCalls,
}

/// Why [`predicted_cycle_time`] gives no cycle time.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PredictError {
    /// The model could not be built or the task not learned (as `tamp plan` would fail).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A move of the plan is impossible in the model (a layout `tamp reach` calls workable
    /// should not get this).
    #[error("the model cannot time the plan: {avoided}")]
    ImpossibleMove {
        /// The moves the model found impossible, with their reasons, `; `-separated.
        avoided: String,
    },
}

/// The moves `model` found impossible, `; `-separated (`none recorded` when none).
fn avoided_text(model: &MotionModel) -> String {
    let avoided = model.avoided();
    if avoided.is_empty() {
        "none recorded".to_owned()
    } else {
        describe(&avoided)
    }
}

/// Each impossible move with its reason, `; `-separated.
fn describe(avoided: &[AvoidedMove]) -> String {
    avoided
        .iter()
        .map(|m| format!("{}: {}", m.example(), m.reason))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The cycle time the model predicts for the plan `tamp plan` makes of `cell` with task costs
/// `costs` (and its default blended timing): [`TaskCosts::Moves`] times the rules-only
/// fewest-moves plan ([`task::solve`], `tamp plan`'s default), [`TaskCosts::Time`] learns the
/// time-cost plan with motion feasibility exactly as [`task_program`] does.
///
/// `fewest` may give the rules-only solution of `spec` and `learn` when the caller has it
/// already (it depends on them only, not on the layout): with [`TaskCosts::Moves`] it is timed
/// instead of learning again.
///
/// # Errors
/// [`PredictError::Plan`] when the collision world cannot be built or the task cannot be
/// learned (every way blocked), [`PredictError::ImpossibleMove`] when the model finds a move of
/// the fewest-moves plan impossible (naming the moves it found impossible).
pub fn predicted_cycle_time(
    cell: &Cell,
    robot: &Robot,
    spec: &HanoiSpec,
    learn: &LearnOptions,
    costs: TaskCosts,
    fewest: Option<&[StateAction<HanoiState>]>,
) -> Result<PredictedCycle, PredictError> {
    match costs {
        TaskCosts::Moves => {
            let solved;
            let sequence = match fewest {
                Some(s) => s,
                None => {
                    solved = task::solve(spec, learn).map_err(PlanError::from)?.optimised;
                    &solved
                }
            };
            let mut model = MotionModel::new(cell, robot)?;
            let cycle_time = sequence_time(&mut model, spec, sequence).ok_or_else(|| {
                PredictError::ImpossibleMove {
                    avoided: avoided_text(&model),
                }
            })?;
            Ok(PredictedCycle {
                task_costs: costs,
                moves: sequence.iter().filter(|p| p.action.is_some()).count(),
                cycle_time,
                fewest_moves: None,
                calls: model.calls,
            })
        }
        TaskCosts::Time => {
            let (program, report) = task_program(
                cell,
                robot,
                &approach_joints(cell, robot),
                spec,
                learn,
                Feasibility::Motion,
                costs,
            )?;
            // Time costs always run the model, so the report and its prediction are there.
            let cycle_time = report.as_ref().and_then(|r| r.predicted_cycle_time);
            match (report, cycle_time) {
                (Some(report), Some(cycle_time)) if cycle_time.is_finite() => Ok(PredictedCycle {
                    task_costs: costs,
                    moves: program.moves(),
                    cycle_time,
                    fewest_moves: report.fewest_moves,
                    calls: report.calls,
                }),
                (report, _) => Err(PredictError::ImpossibleMove {
                    avoided: report.map(|r| describe(&r.avoided)).unwrap_or_default(),
                }),
            }
        }
    }
}

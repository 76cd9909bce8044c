//! The motion layer as the task layer sees it ([`MotionModel`]): whether the robot can make a
//! move of the top disc in the cell, how long its motion takes, and why not ([`MoveRefusal`]),
//! every answer cached (the cache keys: the module documentation of [`crate::feasibility`]).

use std::collections::BTreeMap;

use kinematics::Joints;
use nalgebra::Isometry3;
use robots::Robot;
use serde::Serialize;

use crate::cell::Cell;
use crate::pipeline::lines::{walk_line, MAX_LINE_JUMP};
use crate::pipeline::parts::carried_part_obstacle;
use crate::pipeline::poses::{approach_error, approach_joints, ApproachSolution};
use crate::pipeline::timing::{time_piece, Piece, TopCorner};
use crate::pipeline::transfers::{transfer_path, TransferRefusal};
use crate::pipeline::world::{disc_obstacle, fixed_world, planning_world};
use crate::pipeline::PlanError;

use super::refusal::{AvoidedMove, Direction, MoveRefusal, Naming};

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

/// A cache key of a grasp: place, level and the grasp height's bits (0 on a Hanoi cell, whose
/// level fixes the height).
type SpotKey = (u8, usize, u64);

/// A grasp where a line ends: a place (a Hanoi bar, 1-based; 0 is the start above place 1, for
/// an empty piece only), a level on it and the grasp pose. On a stacking cell the height of a
/// grasp depends on the parts below, not only on their number, so the key holds the height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spot {
    /// The place (1-based; 0: the start).
    pub place: u8,
    /// The level (0 = on the place).
    pub level: usize,
    /// The grasp height's bits on a stacking cell, 0 on a Hanoi cell.
    height: u64,
    /// The TCP pose of the grasp.
    grasp: Isometry3<f64>,
}

impl Spot {
    /// The start above place 1, where the first empty piece begins (`level` only keys it).
    pub fn start(level: usize) -> Self {
        Self {
            place: 0,
            level,
            height: 0,
            grasp: Isometry3::identity(),
        }
    }

    fn key(&self) -> SpotKey {
        (self.place, self.level, self.height)
    }
}

/// The spots of one move: the pick, the place, and the grasp at which the carried part is
/// attached for the transfer (a Hanoi move: level 0 of the pick bar; a stacking move: the
/// pick).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveSpots {
    /// The pick.
    pub from: Spot,
    /// The place.
    pub to: Spot,
    /// Where the carried part is attached.
    pub attach: Spot,
}

/// The motion layer as the task layer sees it: feasibility and duration of moves, cached.
pub struct MotionModel {
    cell: Cell,
    robot: Robot,
    world: motion::world::CollisionWorld,
    /// The world a detour piece's smooth timings are certified in, as the pipeline's are: the
    /// cell's fixed bodies without clearances, the carried part attached (no other parts:
    /// where one of them blocks a timing certified here, the plan keeps the detour's stops and
    /// is slower than predicted); made at the first detour.
    certify: Option<motion::world::CollisionWorld>,
    start: Joints,
    above: Vec<Option<Joints>>,
    lines: BTreeMap<(SpotKey, bool), Result<Vec<Joints>, MoveRefusal>>,
    transfers: BTreeMap<(usize, u8, u8), Result<Vec<Joints>, MoveRefusal>>,
    empty: BTreeMap<(u8, u8), Result<Vec<Joints>, MoveRefusal>>,
    loaded_times: BTreeMap<(usize, SpotKey, SpotKey), Option<f64>>,
    empty_times: BTreeMap<(SpotKey, SpotKey), Option<f64>>,
    avoided: BTreeMap<(usize, u8, usize, u8, usize), MoveRefusal>,
    zones: Vec<motion::zone::SpeedZone>,
    /// How the line tops are passed, as in the pipeline.
    pub(crate) corner: TopCorner,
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
        let n = cell.part_count();
        for d in 1..=n {
            world.remove_obstacle(&cell.part_name(d))?;
        }
        let start = approach_error(approach, 1, n, n.saturating_sub(1))?;
        let above = approach.iter().map(|a| a.ok()).collect();
        Ok(Self {
            cell: cell.clone(),
            robot: robot.clone(),
            world,
            certify: None,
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
        self.above
            .get(usize::from(bar).wrapping_sub(1))
            .copied()
            .flatten()
            .ok_or(MoveRefusal::ApproachUnreachable { bar })
    }

    /// The grasp at level `level` of Hanoi bar `bar` ([`Cell::grasp_pose`]).
    pub fn spot(&self, bar: u8, level: usize) -> Spot {
        Spot {
            place: bar,
            level,
            height: 0,
            grasp: self.cell.grasp_pose(bar.into(), level),
        }
    }

    /// The grasp of `part` on stacking place `place` on top of the parts `below` (all
    /// 1-based, bottom first; [`Cell::part_grasp`]).
    pub fn stack_spot(&self, place: u8, below: &[usize], part: usize) -> Spot {
        let grasp = self.cell.part_grasp(place.into(), below, part);
        Spot {
            place,
            level: below.len(),
            height: grasp.translation.vector.z.to_bits(),
            grasp,
        }
    }

    /// The IK waypoints of the line at `spot`: down from the approach pose (`down`) or up from
    /// the grasp, as the pipeline records them (`pipeline::line_waypoints` of the 2 mm steps).
    fn line(&mut self, spot: &Spot, down: bool) -> Result<Vec<Joints>, MoveRefusal> {
        if let Some(r) = self.lines.get(&(spot.key(), down)) {
            self.calls.cache_hits += 1;
            return r.clone();
        }
        self.calls.lines += 1;
        let r = self.walk(spot, down);
        self.lines.insert((spot.key(), down), r.clone());
        r
    }

    fn walk(&mut self, spot: &Spot, down: bool) -> Result<Vec<Joints>, MoveRefusal> {
        let (bar, level) = (spot.place, spot.level);
        let top = self.cell.place_approach(bar.into());
        let grasp = spot.grasp;
        let mut q = self.above(bar)?;
        let (from, to) = if down {
            (top, grasp)
        } else {
            q = self.line(spot, true)?.last().copied().unwrap_or(q);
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

    /// The transfer of `disc` between the approach poses of `attach.place` and `to`
    /// (waypoints after the start), the disc attached as it is held at `attach` (the same
    /// relative pose at every grasp of the place, so the key holds no level).
    fn transfer(&mut self, disc: usize, attach: &Spot, to: u8) -> Result<Vec<Joints>, MoveRefusal> {
        let from = attach.place;
        if let Some(r) = self.transfers.get(&(disc, from, to)) {
            self.calls.cache_hits += 1;
            return r.clone();
        }
        let r = (|| {
            let grasp = self.line(attach, true)?.last().copied();
            // a line that walks holds its end at least
            let grasp = grasp.ok_or(MoveRefusal::LineOutOfReach {
                direction: Direction::Approach,
                bar: from,
                level: attach.level,
            })?;
            let (q0, q1) = (self.above(from)?, self.above(to)?);
            let obstacle = if self.cell.is_stacking() {
                carried_part_obstacle(&self.cell, from.into(), &attach.grasp, disc)?
            } else {
                disc_obstacle(&self.cell, disc, from.into(), attach.level)?
            };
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

    /// Whether `disc` can be moved from (`from`, `from_level`) to (`to`, `to_level`) on a Hanoi
    /// cell: the reason if not.
    pub fn check_move(
        &mut self,
        disc: usize,
        from: (u8, usize),
        to: (u8, usize),
    ) -> Result<(), MoveRefusal> {
        let spots = self.hanoi_spots(from, to);
        self.check_spots(disc, &spots)
    }

    /// The spots of a Hanoi move: pick, place, and the grasp the carried disc is attached at
    /// for the transfer (level 0 of the pick bar).
    fn hanoi_spots(&self, from: (u8, usize), to: (u8, usize)) -> MoveSpots {
        MoveSpots {
            from: self.spot(from.0, from.1),
            to: self.spot(to.0, to.1),
            attach: self.spot(from.0, 0),
        }
    }

    /// Whether `disc` (a stacking cell's part, 1-based) can be moved as `spots` say: the pick
    /// line down and up, the carried transfer, the place line down; the reason if not.
    pub fn check_spots(&mut self, disc: usize, spots: &MoveSpots) -> Result<(), MoveRefusal> {
        let MoveSpots { from, to, attach } = spots;
        let r = self
            .line(from, true)
            .and_then(|_| self.line(from, false))
            .and_then(|_| self.transfer(disc, attach, to.place))
            .and_then(|_| self.line(to, true))
            .map(|_| ());
        if let Err(reason) = &r {
            self.avoided
                .entry((disc, from.place, from.level, to.place, to.level))
                .or_insert_with(|| reason.clone());
        }
        r
    }

    /// Times the piece made of `parts` one after the other as the pipeline does: the end of
    /// every part stops (the tops of the lines, the detour waypoints and the gripper), and the
    /// ends of the parts in `tops` are line tops the timing may pass; a `detour` piece
    /// (its transfer a planned detour) also by its smooth timings where they are faster
    /// ([`MotionModel::detour_time`]).
    fn retime(&mut self, parts: &[&[Joints]], tops: &[usize], detour: Detour) -> Option<f64> {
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
            smooth: None,
            raised: None,
        };
        let timed = match time_piece(&self.robot, &self.zones, Some(&self.corner), &piece) {
            Ok(Some(t)) => motion::sample::Timed::duration(&t.timed.trajectory),
            Ok(None) => 0.0,
            Err(_) => return None,
        };
        let smooth = match detour {
            Detour::No => None,
            Detour::Empty => self.detour_time(&piece, None),
            Detour::Carrying(disc, at) => self.detour_time(&piece, Some((disc, &at))),
        };
        Some(smooth.map_or(timed, |s| s.min(timed)))
    }

    /// The duration of the detour piece `piece`'s smooth timing as the pipeline makes it
    /// (`detours::detour_timings`, with the model's rules): certified in the model's `certify`
    /// world (made at the first detour) with `carried` (the disc and where it is picked up)
    /// attached at the piece's start. `None` where none is certified, or `carried` cannot be
    /// attached.
    fn detour_time(&mut self, piece: &Piece, carried: Option<(usize, &Spot)>) -> Option<f64> {
        let start = *piece.path.waypoints.first()?;
        if self.certify.is_none() {
            self.certify = Some(fixed_world(&self.cell, &self.robot).ok()?);
        }
        let world = self.certify.as_mut()?;
        if let Some((disc, at)) = carried {
            let obstacle = if self.cell.is_stacking() {
                carried_part_obstacle(&self.cell, at.place.into(), &at.grasp, disc).ok()?
            } else {
                disc_obstacle(&self.cell, disc, at.place.into(), at.level).ok()?
            };
            let name = obstacle.name.clone();
            world.add_obstacle(obstacle).ok()?;
            if world.attach_obstacle(&name, &start).is_err() {
                world.remove_obstacle(&name).ok()?;
                return None;
            }
        }
        self.calls.timings += 1;
        let steps = (
            self.cell.motion.sample_period,
            self.cell.motion.check_resolution,
        );
        let raised = self.corner.raised_rule();
        let (lifted, smooth) = crate::pipeline::detours::detour_timings(
            &self.robot,
            &self.zones,
            (raised.as_ref(), &self.corner.unraised()),
            piece,
            steps,
            world,
        );
        if carried.is_some() {
            world.detach();
        }
        lifted
            .or(smooth)
            .map(|r| motion::sample::Timed::duration(&r.motion))
    }

    /// The duration of the piece from the grasp at `from` to the grasp at `to` carrying `disc`
    /// (retreat, transfer, approach) on a Hanoi cell \[s\], or `None` if impossible.
    pub fn loaded_time(&mut self, disc: usize, from: (u8, usize), to: (u8, usize)) -> Option<f64> {
        let spots = self.hanoi_spots(from, to);
        self.loaded_spots_time(disc, &spots)
    }

    /// [`MotionModel::loaded_time`] of a move given by its spots.
    pub fn loaded_spots_time(&mut self, disc: usize, spots: &MoveSpots) -> Option<f64> {
        let key = (disc, spots.from.key(), spots.to.key());
        if let Some(t) = self.loaded_times.get(&key) {
            self.calls.cache_hits += 1;
            return *t;
        }
        let t = self.check_spots(disc, spots).ok().and_then(|_| {
            let MoveSpots { from, to, attach } = spots;
            let up = self.line(from, false).ok()?;
            let start = *self.line(from, true).ok()?.last()?;
            let mid = self.transfer(disc, attach, to.place).ok()?;
            let down = self.line(to, true).ok()?;
            {
                let (parts, tops) = piece_parts(&start, &up, &mid, &down);
                let detour = if mid.len() > 1 {
                    Detour::Carrying(disc, *from)
                } else {
                    Detour::No
                };
                self.retime(&parts, &tops, detour)
            }
        });
        self.loaded_times.insert(key, t);
        t
    }

    /// The duration of the empty piece from the place at (`at`, `at_level`) (`at` = 0: the start
    /// above bar 1) to the grasp at `to` on a Hanoi cell \[s\], or `None` if impossible.
    pub fn empty_time(&mut self, at: (u8, usize), to: (u8, usize)) -> Option<f64> {
        let at = self.spot_or_start(at.0, at.1);
        let to = self.spot(to.0, to.1);
        self.empty_spots_time(&at, &to)
    }

    /// The spot of a Hanoi bar's level, or the start (place 0) when `bar` is 0.
    fn spot_or_start(&self, bar: u8, level: usize) -> Spot {
        if bar == 0 {
            Spot::start(level)
        } else {
            self.spot(bar, level)
        }
    }

    /// [`MotionModel::empty_time`] between two spots (`at.place` = 0: the start,
    /// [`Spot::start`]).
    pub fn empty_spots_time(&mut self, at: &Spot, to: &Spot) -> Option<f64> {
        let key = (at.key(), to.key());
        if let Some(t) = self.empty_times.get(&key) {
            self.calls.cache_hits += 1;
            return *t;
        }
        let t = (|| {
            let (start, up) = if at.place == 0 {
                (self.start, Vec::new())
            } else {
                (
                    *self.line(at, true).ok()?.last()?,
                    self.line(at, false).ok()?,
                )
            };
            let mid = self.empty_transfer(at.place, to.place).ok()?;
            let down = self.line(to, true).ok()?;
            {
                let (parts, tops) = piece_parts(&start, &up, &mid, &down);
                let detour = if mid.len() > 1 {
                    Detour::Empty
                } else {
                    Detour::No
                };
                self.retime(&parts, &tops, detour)
            }
        })();
        if t.is_none() {
            self.avoided
                .entry((0, at.place, at.level, to.place, to.level))
                .or_insert(MoveRefusal::NoEmptyMotion {
                    from: at.place,
                    to: to.place,
                });
        }
        self.empty_times.insert(key, t);
        t
    }

    /// The gripper's dwell at each pick and place \[s\].
    pub(crate) fn gripper_dwell(&self) -> f64 {
        self.cell.motion.gripper_dwell
    }

    /// The final piece: the retreat after the last place at (`bar`, `level`) on a Hanoi cell
    /// \[s\].
    pub fn final_time(&mut self, bar: u8, level: usize) -> Option<f64> {
        let spot = self.spot(bar, level);
        self.final_spot_time(&spot)
    }

    /// [`MotionModel::final_time`] after the last place at `spot`.
    pub fn final_spot_time(&mut self, spot: &Spot) -> Option<f64> {
        let start = *self.line(spot, true).ok()?.last()?;
        let up = self.line(spot, false).ok()?;
        self.retime(&[&[start], &up], &[], Detour::No)
    }

    /// Every reason a move was judged impossible so far, with its first move and count.
    pub fn avoided(&self) -> Vec<AvoidedMove> {
        let names = Naming::of(&self.cell);
        let stacking = self.cell.is_stacking();
        // one entry per message, in the messages' order
        let mut by_reason: BTreeMap<String, AvoidedMove> = BTreeMap::new();
        for (&(disc, f, fl, t, tl), reason) in &self.avoided {
            let message = reason.text(&names);
            by_reason
                .entry(message.clone())
                .or_insert_with(|| AvoidedMove {
                    count: 0,
                    disc,
                    from: (f, fl),
                    to: (t, tl),
                    message,
                    reason: reason.clone(),
                    part: (stacking && disc > 0).then(|| self.cell.part_name(disc)),
                    places: stacking.then(|| {
                        let name = |p: u8| match p {
                            0 => "start".to_owned(),
                            p => self.cell.place_name(p.into()),
                        };
                        (name(f), name(t))
                    }),
                    names: names.clone(),
                })
                .count += 1;
        }
        by_reason.into_values().collect()
    }
}

/// Whether a piece's transfer is a planned detour ([`MotionModel::retime`]), and what it
/// carries.
#[derive(Debug, Clone, Copy)]
enum Detour {
    /// A direct transfer.
    No,
    /// A detour with the empty gripper.
    Empty,
    /// A detour carrying the disc (a stacking cell's part), picked up at the spot.
    Carrying(usize, Spot),
}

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

//! The path of a task program: its segments, KRL steps, gripper events and the pieces the
//! blended timing takes.

use kinematics::Joints;
use motion::cartesian::WalkError;
use motion::zone::SpeedZone;
use nalgebra::Isometry3;
use robots::Robot;

use super::error::{Load, PoseKind};
use super::lines::{walk_line, MAX_LINE_JUMP};
use super::poses::{approach_error, ApproachSolution};
use super::robot::HOME;
use super::segments::{joint_s_curve, zoned, SCurve, Segment, LINE_JERK_PER_ACCELERATION};
use super::timing::Piece;
use super::transfers::{transfer_path, TransferRefusal};
use super::world::planning_world;
use super::LineKind;
use super::PlanError;
use crate::cell::Cell;
use crate::export::{Event, EventKind, GripperAction, KrlStep};
use motion::timing::JointPath;
use task::{TaskProgram, TaskStep};

pub(crate) struct Builder<'a> {
    pub(crate) cell: &'a Cell,
    pub(crate) robot: &'a Robot,
    pub(crate) segments: Vec<Segment>,
    pub(crate) krl: Vec<KrlStep>,
    pub(crate) events: Vec<Event>,
    pub(crate) time: f64,
    pub(crate) q: Joints,
    /// Waypoints of the gripper-to-gripper pieces done so far, and of the current one, with
    /// their stops (the gripper and the top of every line) and which stops are line tops.
    pub(crate) pieces: Vec<Piece>,
    pub(crate) current: Piece,
    /// The KRL step that ends at each line top where a line meets a transfer: (piece,
    /// waypoint in the piece, step).
    pub(crate) top_steps: Vec<(usize, usize, usize)>,
    /// The world while planning (planning clearances, the carried disc attached).
    pub(crate) world: motion::world::CollisionWorld,
    /// Whether the current piece's transfer is a planned detour.
    pub(crate) detour: bool,
    /// Per finished piece: whether its transfer is a planned detour.
    pub(crate) detours: Vec<bool>,
    /// Planner calls that needed more than the direct motion.
    pub(crate) planned: usize,
    /// The cell's reduced-speed zones.
    pub(crate) zones: Vec<SpeedZone>,
    /// Per segment, how many times slower it runs for the zones when slowed as a whole (1:
    /// not slowed).
    pub(crate) zone_factors: Vec<f64>,
}

impl<'a> Builder<'a> {
    /// The motion stage: the path of `program` in `cell` — from the approach pose above bar 1
    /// (`above`, [`super::approach_joints`]), its lines and transfers, gripper events and KRL
    /// steps — and the number of moves.
    pub(crate) fn for_program(
        cell: &'a Cell,
        robot: &'a Robot,
        above: &[ApproachSolution],
        program: &TaskProgram,
    ) -> Result<(Self, usize), PlanError> {
        let n = cell.part_count();
        // what rests on each place (1-based parts, bottom first): a part's height depends on
        // the parts below it
        let mut stacks = cell.initial_stacks();
        let mut b = Builder {
            cell,
            robot,
            segments: Vec::new(),
            krl: Vec::new(),
            events: Vec::new(),
            time: 0.0,
            q: HOME,
            pieces: Vec::new(),
            current: Piece {
                path: JointPath::with_stops(Vec::new(), Vec::new()),
                tops: Vec::new(),
                smooth: None,
                raised: None,
            },
            top_steps: Vec::new(),
            world: planning_world(cell, robot)?,
            detour: false,
            detours: Vec::new(),
            planned: 0,
            zones: cell.speed_zones.iter().map(|z| z.to_zone()).collect(),
            zone_factors: Vec::new(),
        };
        let start = approach_error(above, 1, n, n - 1)?;
        b.q = start;
        b.waypoint(start, true);
        b.krl.push(KrlStep::Ptp {
            target: start,
            approximate: false,
            vel_axis: [20; 6],
            acc_axis: [20; 6],
        });
        let mut moves = 0;
        let mut held: Option<usize> = None;
        for step in &program.steps {
            match *step {
                TaskStep::Move { bar, level, .. } => {
                    let disc = held.unwrap_or(0);
                    let q1 = approach_error(above, bar, disc, level)?;
                    b.transfer(q1, disc, bar, held.is_some())?;
                }
                TaskStep::Pick { disc, bar, level } | TaskStep::Place { disc, bar, level } => {
                    let picking = matches!(step, TaskStep::Pick { .. });
                    let kind = if picking {
                        LineKind::Pick
                    } else {
                        LineKind::Place
                    };
                    let at = (disc, bar, level);
                    let on = &mut stacks[usize::from(bar) - 1];
                    let top = cell.place_approach(bar.into());
                    let grasp = cell.part_grasp(bar.into(), &on[..level.min(on.len())], disc);
                    if picking {
                        on.truncate(level);
                    } else {
                        on.push(disc);
                    }
                    b.ik(&grasp, &b.q, PoseKind::Line(kind), at)?;
                    b.line(top, grasp, kind, at)?;
                    if picking {
                        b.gripper(EventKind::Pick, disc, bar);
                        b.world.attach_obstacle(&cell.part_name(disc), &b.q)?;
                        held = Some(disc);
                    } else {
                        b.gripper(EventKind::Place, disc, bar);
                        b.world.detach_to_world(&b.q)?;
                        held = None;
                        moves += 1;
                    }
                    b.line(grasp, top, LineKind::Retreat, at)?;
                }
            }
        }
        if let Some(KrlStep::Ptp { approximate, .. }) = b
            .krl
            .iter_mut()
            .rev()
            .find(|s| matches!(s, KrlStep::Ptp { .. }))
        {
            *approximate = false;
        }
        Ok((b, moves))
    }

    /// With `raised` (the top rule of the raised lines, [`super::timing::TopCorner::cleared`]:
    /// the optimised timing), the timing with raised lines of every finished piece whose
    /// transfer is a planned detour ([`super::detours::raised_detour`]); where there is none,
    /// its smooth timing ([`super::detours::smooth_detour`]); each certified in the world of the
    /// piece as the validation builds it: the cell's collision world, each gripper event before
    /// the piece applied at the piece's first waypoint; with speed zones, slowed down for them
    /// as the blended pieces are (and no convex program's timing, which has no zones).
    ///
    /// # Errors
    /// The world's: a part that cannot be attached or detached.
    pub(crate) fn smooth_detours(
        &mut self,
        raised: Option<&super::timing::TopCorner>,
    ) -> Result<(), PlanError> {
        if self.detours.iter().any(|&d| d) {
            let mut world = super::world::collision_world(self.cell, self.robot)?;
            let rule = super::timing::TopCorner::for_cell(self.cell);
            let resolution = self.cell.motion.check_resolution;
            for (i, piece) in self.pieces.iter_mut().enumerate() {
                let q = piece.path.waypoints.first().copied().unwrap_or(HOME);
                if let Some(e) = i.checked_sub(1).and_then(|k| self.events.get(k)) {
                    match e.kind {
                        EventKind::Pick => {
                            world.attach_obstacle(&self.cell.part_name(e.disc), &q)?
                        }
                        EventKind::Place => {
                            world.detach_to_world(&q)?;
                        }
                    }
                }
                if self.detours.get(i).copied().unwrap_or(false) {
                    let steps = (self.cell.motion.sample_period, resolution);
                    let (lifted, smooth) = super::detours::detour_timings(
                        self.robot,
                        &self.zones,
                        (raised, &rule),
                        piece,
                        steps,
                        &world,
                    );
                    piece.raised = lifted.map(Box::new);
                    piece.smooth = smooth.map(Box::new);
                }
            }
        }
        Ok(())
    }

    /// The IK solution for `pose` nearest `near`, or why there is none.
    pub(crate) fn ik(
        &self,
        pose: &Isometry3<f64>,
        near: &Joints,
        kind: PoseKind,
        (disc, bar, level): (usize, u8, usize),
    ) -> Result<Joints, PlanError> {
        let sols = self.robot.inverse_near(pose, near);
        match sols.solutions.first() {
            Some(s) => Ok(s.joints),
            None => Err(PlanError::Unreachable {
                pose: kind,
                disc,
                bar,
                level,
                why: sols.unreachable,
                names: None,
            }),
        }
    }

    pub(crate) fn percent(value: f64, limit: f64) -> u32 {
        ((value / limit * 100.0).ceil() as u32).clamp(1, 100)
    }

    pub(crate) fn push(&mut self, seg: Segment, approximate: bool) {
        // the KRL speeds below are those of the motion slowed as a whole (a PTP motion has
        // one speed), also where a joint motion is capped near the zones only
        let (seg, factor) = zoned(self.robot, &self.zones, seg);
        self.zone_factors.push(factor);
        let (vel, acc) = match &seg {
            Segment::Joint {
                q0, q1, profile, ..
            }
            | Segment::Line {
                q0, q1, profile, ..
            } => {
                let mut vel = [1; 6];
                let mut acc = [1; 6];
                // joint segments: exact peaks; lines: chord estimate
                let scale = match seg {
                    Segment::Joint { .. } => 1.0,
                    _ => 1.0 / profile.length.max(1e-12),
                };
                for i in 0..6 {
                    let d = (q1[i] - q0[i]).abs() * scale;
                    let l = &self.robot.limits;
                    vel[i] = Self::percent(d * profile.peak, l.max_velocity[i]);
                    acc[i] = Self::percent(d * profile.acceleration, l.max_acceleration[i]);
                }
                (vel, acc)
            }
            Segment::Dwell { .. } => ([0; 6], [0; 6]),
        };
        if !matches!(seg, Segment::Dwell { .. }) {
            self.krl.push(KrlStep::Ptp {
                target: seg.end(),
                approximate,
                vel_axis: vel,
                acc_axis: acc,
            });
        }
        self.time += seg.duration();
        self.q = seg.end();
        self.segments.push(seg);
    }

    /// A transfer to `q1`: direct when that motion is free, else RRT-Connect with shortcuts
    /// ([`transfer_path`]).
    pub(crate) fn transfer(
        &mut self,
        q1: Joints,
        disc: usize,
        bar: u8,
        carrying: bool,
    ) -> Result<(), PlanError> {
        let load = if carrying {
            Load::Carrying
        } else {
            Load::Empty
        };
        let planned =
            transfer_path(self.cell, &self.world, &self.q, &q1, carrying).map_err(|source| {
                PlanError::TransferEnds {
                    load,
                    disc,
                    bar,
                    source,
                    names: None,
                }
            })?;
        match planned {
            Ok(t) => {
                self.planned += usize::from(t.detour);
                self.detour |= t.detour;
                // A detour stops at each of its waypoints: the planner checked the straight
                // segments between them, and the jerk filter would cut their corners.
                let (detour, last) = (t.detour, t.waypoints.len().saturating_sub(1));
                for (k, q) in t.waypoints.into_iter().enumerate() {
                    self.joint_move(q);
                    if detour && k < last {
                        if let Some(stop) = self.current.path.stops.last_mut() {
                            *stop = true;
                        }
                        if let Some(KrlStep::Ptp { approximate, .. }) = self.krl.last_mut() {
                            *approximate = false;
                        }
                    }
                }
                Ok(())
            }
            Err(TransferRefusal::NoDetoursWithDisc) => Err(PlanError::CarriedDetourForbidden {
                disc,
                bar,
                names: None,
            }),
            Err(TransferRefusal::NoPath { iterations }) => Err(PlanError::NoTransfer {
                load,
                disc,
                bar,
                iterations,
                names: None,
            }),
        }
    }

    pub(crate) fn joint_move(&mut self, q1: Joints) {
        let profile = joint_s_curve(&self.q, &q1, &self.robot.limits);
        self.waypoint(q1, false);
        self.push(
            Segment::Joint {
                q0: self.q,
                q1,
                profile,
                capped: None,
            },
            true,
        );
    }

    /// The line from `from` to `to` ([`walk_line`]): its waypoints, one segment, and the stop
    /// at its top (a corner the blended timing may pass where a transfer meets it).
    pub(crate) fn line(
        &mut self,
        from: Isometry3<f64>,
        to: Isometry3<f64>,
        kind: LineKind,
        (disc, bar, level): (usize, u8, usize),
    ) -> Result<(), PlanError> {
        let delta = to.translation.vector - from.translation.vector;
        let length = delta.norm();
        let m = &self.cell.motion;
        let profile = SCurve::new(
            length,
            m.line_speed,
            m.line_acceleration,
            m.line_jerk
                .unwrap_or(LINE_JERK_PER_ACCELERATION * m.line_acceleration),
        );
        // The top of every line is a stop: the jerk filter then never mixes the line with the
        // transfer, so the robot keeps to the vertical line near the bar. The blended timing
        // passes it where the line and the transfer fit together above the bar (`TopCorner`).
        let retreat = kind == LineKind::Retreat;
        if !retreat {
            if let Some(top) = self.current.path.stops.last_mut() {
                *top = true;
            }
            // a corner the blended timing may round, when a transfer led here
            if self.current.path.waypoints.len() > 1 {
                self.mark_top();
            }
            // ... and so no approximation there in KRL either (until the timing passes it)
            if let Some(KrlStep::Ptp { approximate, .. }) = self.krl.last_mut() {
                *approximate = false;
            }
        }
        // walk the line to check continuity and find the end configuration
        let mut kept = walk_line(self.robot, &from, &to, self.q).map_err(|e| {
            match e.first_jump(MAX_LINE_JUMP) {
                Some((j, jump)) => PlanError::ConfigurationJump {
                    line: kind,
                    disc,
                    bar,
                    joint: j + 1,
                    jump,
                    names: None,
                },
                None => PlanError::Unreachable {
                    pose: PoseKind::Line(kind),
                    disc,
                    bar,
                    level,
                    why: match e {
                        WalkError::Unreachable { why, .. } => why,
                        WalkError::Jump { .. } => None,
                    },
                    names: None,
                },
            }
        })?;
        let q = kept.pop().unwrap_or(self.q);
        for w in kept {
            self.waypoint(w, false);
        }
        self.waypoint(q, retreat);
        let direction = if length > 0.0 { delta / length } else { delta };
        self.push(
            Segment::Line {
                from,
                direction,
                q0: self.q,
                q1: q,
                profile,
            },
            false,
        );
        if retreat {
            self.mark_top();
        }
        Ok(())
    }

    /// Marks the last waypoint of the current piece, reached by the last KRL step, as a line
    /// top that meets a transfer.
    pub(crate) fn mark_top(&mut self) {
        let w = self.current.path.waypoints.len() - 1;
        self.current.tops[w] = true;
        if let Some(step) = self.krl.len().checked_sub(1) {
            self.top_steps.push((self.pieces.len(), w, step));
        }
    }

    /// Appends a waypoint to the current piece.
    pub(crate) fn waypoint(&mut self, q: Joints, stop: bool) {
        self.current.path.waypoints.push(q);
        self.current.path.stops.push(stop);
        self.current.tops.push(false);
    }

    pub(crate) fn gripper(&mut self, kind: EventKind, disc: usize, bar: u8) {
        let dwell = self.cell.motion.gripper_dwell;
        self.events.push(Event {
            time: self.time,
            kind,
            disc,
            bar,
        });
        self.krl.push(KrlStep::Gripper {
            action: match kind {
                EventKind::Pick => GripperAction::Close,
                EventKind::Place => GripperAction::Open,
            },
            disc,
            bar,
            dwell,
        });
        let q = self.q;
        let piece = std::mem::replace(&mut self.current, Piece::start(q));
        self.detours.push(std::mem::take(&mut self.detour));
        self.pieces.push(piece);
        self.push(Segment::Dwell { q, duration: dwell }, false);
    }
}

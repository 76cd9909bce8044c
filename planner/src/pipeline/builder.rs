//! The path of a task program: its segments, KRL steps, gripper events and the pieces the
//! blended timing takes.

use kinematics::Joints;
use motion::zone::SpeedZone;
use nalgebra::{Isometry3, Translation3};
use robots::Robot;

use super::lines::{line_waypoints, MAX_LINE_JUMP};
use super::segments::{joint_s_curve, zoned, SCurve, Segment, LINE_JERK_PER_ACCELERATION};
use super::timing::Piece;
use super::transfers::{transfer_path, TransferRefusal};
use super::PlanError;
use crate::cell::Cell;
use crate::export::{Event, EventKind, GripperAction, KrlStep};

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
    /// Planner calls that needed more than the direct motion.
    pub(crate) planned: usize,
    /// The cell's reduced-speed zones.
    pub(crate) zones: Vec<SpeedZone>,
    /// Per segment, how many times slower it runs for the zones when slowed as a whole (1:
    /// not slowed).
    pub(crate) zone_factors: Vec<f64>,
}

impl Builder<'_> {
    pub(crate) fn ik(
        &self,
        pose: &Isometry3<f64>,
        near: &Joints,
        what: &'static str,
        disc: usize,
        bar: u8,
        level: usize,
    ) -> Result<Joints, PlanError> {
        let sols = self.robot.inverse_near(pose, near);
        match sols.solutions.first() {
            Some(s) => Ok(s.joints),
            None => Err(PlanError::Unreachable {
                what,
                disc,
                bar,
                level,
                reason: sols
                    .unreachable
                    .map(|u| u.to_string())
                    .unwrap_or_else(|| "no IK solution".into()),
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
        let planned =
            transfer_path(self.cell, &self.world, &self.q, &q1, carrying).map_err(|source| {
                PlanError::TransferEnds {
                    what: if carrying { "to" } else { "empty to" },
                    disc,
                    bar,
                    source,
                }
            })?;
        match planned {
            Ok(t) => {
                self.planned += usize::from(t.detour);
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
            Err(refusal) => Err(PlanError::NoTransfer {
                what: if carrying { "to" } else { "empty to" },
                disc,
                bar,
                iterations: match refusal {
                    TransferRefusal::NoPath { iterations } => iterations,
                    TransferRefusal::NoDetoursWithDisc => {
                        motion::planner::PlanOptions::default().max_iterations
                    }
                },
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

    pub(crate) fn line(
        &mut self,
        from: Isometry3<f64>,
        to: Isometry3<f64>,
        what: &'static str,
        disc: usize,
        bar: u8,
        level: usize,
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
        let retreat = what == "retreat";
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
        let steps = ((length / 0.002).ceil() as usize).max(1);
        let mut q = self.q;
        let mut walked = vec![q];
        for k in 1..=steps {
            let p = Isometry3::from_parts(
                Translation3::from(from.translation.vector + delta * (k as f64 / steps as f64)),
                from.rotation,
            );
            let next = self.ik(&p, &q, what, disc, bar, level)?;
            for j in 0..6 {
                let jump = (next[j] - q[j]).abs();
                if jump > MAX_LINE_JUMP {
                    return Err(PlanError::ConfigurationJump {
                        what,
                        disc,
                        bar,
                        joint: j + 1,
                        jump,
                    });
                }
            }
            q = next;
            walked.push(q);
        }
        let mut kept = line_waypoints(&walked);
        kept.pop();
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
        self.pieces.push(piece);
        self.push(Segment::Dwell { q, duration: dwell }, false);
    }
}

//! The timing stage: each gripper-to-gripper piece timed by `motion::timing`, line tops
//! passed where the motions fit, the whole sampled on one grid.

use kinematics::Joints;
use motion::sample::Timed as _;
use motion::timing::JointPath;
use motion::zone::SpeedZone;
use nalgebra::Vector3;
use robots::Robot;

use super::builder::Builder;
pub(crate) use super::corner::{corner_at, TopCorner};
use super::sample::rest;
use super::PlanError;
use crate::cell::Cell;
use crate::export::{Event, KrlStep, Sample};

/// How far a blended trajectory may pass from a waypoint that is not a stop (per joint) \[rad\].
/// The tops of the lines are stops for `retime` (passed afterwards, [`TopCorner`]), so this
/// applies to the line's own intermediate IK points (nearly collinear, cut by far less) and to
/// the transfer's waypoints.
pub(crate) const VIA_TOLERANCE: f64 = 0.05;

/// Fractions of the acceleration limits also tried for each section before the jerk filter
/// (`motion::timing::TimingOptions::filter_acceleration_scales`): short sections come out
/// shorter with a gentler base profile and a shorter filter window.
pub(crate) const FILTER_ACCELERATION_SCALES: [f64; 4] = [0.85, 0.7, 0.55, 0.4];

/// A gripper-to-gripper piece as the blended timing takes it: its waypoints with their stops,
/// and which of the stops are line tops where a line meets a transfer (corners the timing may
/// pass without stopping, [`TopCorner`]).
#[derive(Debug, Clone)]
pub(crate) struct Piece {
    /// The waypoints and stops.
    pub(crate) path: JointPath,
    /// Per waypoint: a line top that meets a transfer.
    pub(crate) tops: Vec<bool>,
    /// For a piece whose transfer is a planned detour: its smooth timing, certified
    /// collision-free in the piece's world ([`super::detours::smooth_detour`]), if it is.
    pub(crate) smooth: Option<Box<PieceRun>>,
    /// For a piece whose transfer is a planned detour, with the optimised timing's raised
    /// lines: its timing with the lines raised, certified collision-free in the piece's world
    /// ([`super::detours::raised_detour`]), if it is.
    pub(crate) raised: Option<Box<PieceRun>>,
}

impl Piece {
    /// A piece that starts (at rest) at `q`.
    pub(crate) fn start(q: Joints) -> Self {
        Self {
            path: JointPath::with_stops(vec![q], vec![true]),
            tops: vec![false],
            smooth: None,
            raised: None,
        }
    }
}

/// A timed piece: the trajectory, and per waypoint of the piece whether it is a line top
/// passed without stopping.
#[derive(Debug, Clone)]
pub(crate) struct TimedPiece {
    /// The trajectory.
    pub(crate) timed: motion::timing::TimedPath,
    /// Per waypoint of the piece: a top passed without stopping.
    pub(crate) rounded: Vec<bool>,
}

/// Times one gripper-to-gripper piece (its waypoints and stops, repeats dropped) with the
/// timing layer, jerk-limited section by section (stop to stop): a single segment as an
/// S-curve, a gently turning line as a spline through its points with an S-curve of its
/// parameter, anything else time-optimal with blends within [`VIA_TOLERANCE`] and the
/// moving-average filter. The piece stops at the gripper and at each detour waypoint. At the
/// top of a line that meets a transfer, with a `corner` rule, the transfer begins before the
/// line ends by as much as the limits and the rule allow (one section through a smooth
/// corner, the robot keeping to the vertical line while near the bar); without one, or where
/// no overlap fits, the robot stops there. With speed zones, each section is slowed down as a
/// whole, and the tops are passed only where that is faster. The pipeline and the in-the-loop
/// time model both use it, so predicted and planned cycle times agree. `None` when the piece
/// does not move.
pub(crate) fn time_piece(
    robot: &Robot,
    zones: &[SpeedZone],
    corner: Option<&TopCorner>,
    piece: &Piece,
) -> Result<Option<TimedPiece>, motion::timing::TimingError> {
    time_piece_scanned(robot, zones, corner, piece, false)
}

/// [`time_piece`], with `bounded` the overlap at each top searched up to
/// [`super::raised::most_overlap`] (the same rule is checked; for the raised pieces of
/// [`super::raised`]).
pub(crate) fn time_piece_scanned(
    robot: &Robot,
    zones: &[SpeedZone],
    corner: Option<&TopCorner>,
    piece: &Piece,
    bounded: bool,
) -> Result<Option<TimedPiece>, motion::timing::TimingError> {
    use motion::sample::Timed;
    // the raised lines where the rule raises them; with speed zones only where faster than
    // blended, as [`PieceTimer::run`] keeps them (a zone slows the joined sections down)
    let raised = corner
        .and_then(TopCorner::raised_rule)
        .and_then(|rule| super::raised::raised_timing(robot, zones, &rule, piece))
        .map(|(t, _)| t);
    if raised.is_some() && zones.is_empty() {
        return Ok(raised);
    }
    use motion::timing::{retime, TimingOptions};
    let options = TimingOptions {
        via_tolerance: VIA_TOLERANCE,
        limit_jerk: true,
        filter_acceleration_scales: FILTER_ACCELERATION_SCALES.to_vec(),
        ..TimingOptions::default()
    };
    let n = piece.path.waypoints.len();
    let (pts, stops, owners) = super::optimised::kept_points(piece);
    if pts.len() < 2 {
        return Ok(None);
    }
    let plain = retime(
        &JointPath::with_stops(pts.clone(), stops),
        &robot.limits,
        &options,
    )?;
    // the kept points that are interior line tops: the corners the timing may pass
    let tops: Vec<usize> = match corner {
        Some(_) => (1..pts.len() - 1)
            .filter(|&k| {
                owners[k]
                    .iter()
                    .any(|&i| piece.tops.get(i).copied().unwrap_or(false))
            })
            .collect(),
        None => Vec::new(),
    };
    // The zones first: a transfer through one is capped near it, and its ends, near the bars,
    // can still be joined to the lines.
    let mut zoned = plain;
    if !zones.is_empty() {
        motion::zone::slow_down_for_zones(&mut zoned.trajectory, robot, zones);
    }
    // The trajectory with the tops of `chosen` (a bit set over `tops`) passed where that
    // gains time, one after the other, and which were passed.
    let with = |chosen: usize| -> (motion::timing::TimedPath, Vec<bool>) {
        let mut t = zoned.clone();
        let mut rounded = vec![false; n];
        for (c, &k) in tops.iter().enumerate() {
            let Some(rule) = corner.filter(|_| chosen & (1 << c) != 0) else {
                continue;
            };
            let traj = &t.trajectory;
            let at = traj.waypoint_times[k];
            let Some(s) = (1..traj.sections.len()).find(|&s| (traj.starts[s] - at).abs() < 1e-9)
            else {
                continue;
            };
            let top = robot.tcp_pose(&pts[k]).translation.vector;
            let earlier: Vec<Vector3<f64>> = tops[..c]
                .iter()
                .map(|&e| robot.tcp_pose(&pts[e]).translation.vector)
                .collect();
            let bound = bounded.then_some(&earlier[..]);
            if let Some((overlap, slowed, factor)) =
                corner_at(robot, &options, rule, &top, traj, s, bound)
            {
                let mut factors = vec![1.0; traj.sections.len()];
                factors[slowed] = factor;
                t.trajectory.slow_down(&factors);
                t.trajectory.overlap_sections(s, overlap);
                for &i in &owners[k] {
                    rounded[i] = true;
                }
            }
        }
        if !zones.is_empty() {
            motion::zone::slow_down_for_zones(&mut t.trajectory, robot, zones);
        }
        (t, rounded)
    };
    let all = (1usize << tops.len()) - 1;
    let mut best = with(all);
    if !zones.is_empty() && tops.len() <= 3 {
        // a passed top joins the line to the transfer: a zone that slows one slows both
        for chosen in (0..all).rev() {
            let t = with(chosen);
            if t.0.trajectory.duration() < best.0.trajectory.duration() {
                best = t;
            }
        }
    }
    let blended = TimedPiece {
        timed: best.0,
        rounded: best.1,
    };
    Ok(Some(match raised {
        Some(r) if r.timed.trajectory.duration() < blended.timed.trajectory.duration() => r,
        _ => blended,
    }))
}

/// How a piece is timed, the safest last: each falls back to the next where its plan does not
/// validate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum PieceTiming {
    /// One path through the piece's waypoints, time-optimal ([`super::optimised`]).
    Optimised,
    /// [`time_piece`] with the line tops passed where the motions fit ([`TopCorner`]).
    Blended,
    /// [`time_piece`] stopping at every line top.
    TopsStopped,
    /// A detour piece as one smooth path through its waypoints, time-optimal and certified
    /// collision-free ([`super::detours`]): how a piece was timed, never a level of
    /// [`PieceTimer`] (used at the levels `Optimised` and `Blended`).
    Detour,
    /// A direct piece with its lines raised above their tops, blended ([`super::raised`]):
    /// how a piece was timed at the level `Optimised`, never a level itself.
    Raised,
    /// A detour piece with its lines raised above their tops and its waypoints dropped,
    /// blended and certified collision-free ([`super::detours::raised_detour`]): how a piece
    /// was timed at the level `Optimised`, never a level itself.
    RaisedDetour,
}

impl PieceTiming {
    /// The name the summary gives it.
    pub(crate) fn name(self) -> &'static str {
        match self {
            PieceTiming::Optimised => "optimised",
            PieceTiming::Blended => "blended",
            PieceTiming::TopsStopped => "blended, stopping at the line tops",
            PieceTiming::Detour => "smooth detour",
            PieceTiming::Raised => "blended, lines raised",
            PieceTiming::RaisedDetour => "detour, lines raised",
        }
    }

    /// The next safer timing, if any.
    pub(crate) fn safer(self) -> Option<Self> {
        match self {
            PieceTiming::Optimised => Some(PieceTiming::Blended),
            PieceTiming::Blended => Some(PieceTiming::TopsStopped),
            PieceTiming::TopsStopped
            | PieceTiming::Detour
            | PieceTiming::Raised
            | PieceTiming::RaisedDetour => None,
        }
    }
}

/// The motion of a timed piece.
#[derive(Debug, Clone)]
pub(crate) enum PieceMotion {
    /// Timed by [`time_piece`].
    Blended(motion::timing::Trajectory),
    /// Timed by the convex retiming ([`super::optimised`]).
    Optimal(motion::timing::optimal::Timing),
}

impl motion::sample::Timed for PieceMotion {
    fn duration(&self) -> f64 {
        match self {
            PieceMotion::Blended(t) => t.duration(),
            PieceMotion::Optimal(t) => t.duration(),
        }
    }
    fn sample_at(&self, t: f64) -> motion::sample::Sample {
        match self {
            PieceMotion::Blended(x) => x.sample_at(t),
            PieceMotion::Optimal(x) => x.sample_at(t),
        }
    }
}

/// A piece as timed: its motion, per waypoint whether it is a line top passed without
/// stopping, and how it was timed.
#[derive(Debug, Clone)]
pub(crate) struct PieceRun {
    /// The motion.
    pub(crate) motion: PieceMotion,
    /// Per waypoint of the piece: a top passed without stopping.
    pub(crate) rounded: Vec<bool>,
    /// How it was timed.
    pub(crate) how: PieceTiming,
}

/// Times the pieces of a plan, each as its [`PieceTiming`] says (one for all at first, safer
/// ones for pieces that [`PieceTimer::demote`] names), each distinct piece once. The same piece
/// (bit for bit: same bars, levels and detour) recurs often. Only looked up, never iterated:
/// the output does not depend on the maps' order.
pub(crate) struct PieceTimer<'a> {
    robot: &'a Robot,
    zones: &'a [SpeedZone],
    corner: TopCorner,
    raised: Option<TopCorner>,
    period: f64,
    first: PieceTiming,
    levels: std::collections::HashMap<Vec<u64>, PieceTiming>,
    cache: std::collections::HashMap<(Vec<u64>, PieceTiming), Option<PieceRun>>,
}

impl<'a> PieceTimer<'a> {
    /// A timer that times every piece as `first` says, with `corner` the rule at the line tops
    /// and the cell's sample `period` (for the optimised timing's check as sampled).
    pub(crate) fn new(
        robot: &'a Robot,
        zones: &'a [SpeedZone],
        corner: TopCorner,
        period: f64,
        first: PieceTiming,
    ) -> Self {
        Self {
            robot,
            zones,
            corner,
            raised: None,
            period,
            first,
            levels: std::collections::HashMap::new(),
            cache: std::collections::HashMap::new(),
        }
    }

    /// Raises the lines of the direct pieces at the level `Optimised` ([`super::raised`]) with
    /// the top rule `rule` ([`TopCorner::cleared`]); without it, none are raised.
    pub(crate) fn with_raised_rule(mut self, rule: TopCorner) -> Self {
        self.raised = Some(rule);
        self
    }

    /// The piece's bits, its identity.
    fn key(piece: &Piece) -> Vec<u64> {
        piece
            .path
            .waypoints
            .iter()
            .flat_map(|q| q.map(f64::to_bits))
            .chain(piece.path.stops.iter().map(|&s| u64::from(s)))
            .chain(piece.tops.iter().map(|&s| u64::from(s)))
            .chain(piece.smooth.iter().map(|s| s.motion.duration().to_bits()))
            .chain(piece.raised.iter().map(|s| s.motion.duration().to_bits()))
            .collect()
    }

    /// How `piece` is timed now.
    pub(crate) fn level(&self, piece: &Piece) -> PieceTiming {
        self.levels
            .get(&Self::key(piece))
            .copied()
            .unwrap_or(self.first)
    }

    /// Times `piece` (every piece equal to it) the next safer way from now on: false when it
    /// is timed the safest way already.
    pub(crate) fn demote(&mut self, piece: &Piece) -> bool {
        match self.level(piece).safer() {
            Some(next) => {
                self.levels.insert(Self::key(piece), next);
                true
            }
            None => false,
        }
    }

    /// `piece` timed as [`PieceTimer::level`] says (an optimised piece is blended where it
    /// cannot be optimised or where the blended timing is faster); `None` when it does not
    /// move.
    pub(crate) fn run(&mut self, piece: &Piece) -> Result<Option<PieceRun>, PlanError> {
        let level = self.level(piece);
        let key = (Self::key(piece), level);
        if let Some(known) = self.cache.get(&key) {
            return Ok(known.clone());
        }
        // the raised lines (as the loop's time model); else the one time-optimal path (slow)
        let raised = match (level, &self.raised) {
            (PieceTiming::Optimised, Some(rule)) => {
                super::raised::raised_timing(self.robot, self.zones, rule, piece)
            }
            _ => None,
        };
        let optimised = match level {
            PieceTiming::Optimised if self.zones.is_empty() && self.raised.is_none() => {
                super::optimised::optimised_piece(self.robot, &self.corner, piece, self.period)
            }
            _ => None,
        };
        // a detour's smooth timing, certified by the builder, where the tops may be passed,
        // and with raised lines where those of the direct pieces are
        let smooth = match level {
            PieceTiming::Optimised | PieceTiming::Blended => piece.smooth.as_deref().cloned(),
            _ => None,
        };
        let raised_detour = match (level, &self.raised) {
            (PieceTiming::Optimised, Some(_)) => piece.raised.as_deref().cloned(),
            _ => None,
        };
        let how = level.max(PieceTiming::Blended);
        let corner = (how == PieceTiming::Blended).then_some(&self.corner);
        // a raised piece is kept without timing the piece blended (that costs as much again;
        // the raised one was faster for every piece measured, `cycle_figures`): the blended
        // timing is the fallback should the validation refuse it. Not with speed zones: a
        // zone slows a raised piece's joined sections down as a whole (the default cell's
        // carry of one disc through a zone, raised 2.416 s against blended 2.1 s)
        let blended = match raised {
            Some(_) if self.zones.is_empty() => None,
            _ => time_piece(self.robot, self.zones, corner, piece)?.map(|t| PieceRun {
                motion: PieceMotion::Blended(t.timed.trajectory),
                rounded: t.rounded,
                how,
            }),
        };
        let optimised = optimised.map(|o| PieceRun {
            motion: PieceMotion::Optimal(o.timing),
            rounded: o.rounded,
            how: PieceTiming::Optimised,
        });
        let raised = raised.map(|(r, _)| PieceRun {
            motion: PieceMotion::Blended(r.timed.trajectory),
            rounded: r.rounded,
            how: PieceTiming::Raised,
        });
        // the fastest of the blended piece, the optimised one, the raised one and the
        // detour's, the earlier where two take as long
        let fresh = [optimised, raised, smooth, raised_detour]
            .into_iter()
            .flatten()
            .fold(blended, |best, run| match best {
                Some(b) if b.motion.duration() <= run.motion.duration() => Some(b),
                _ => Some(run),
            });
        self.cache.insert(key, fresh.clone());
        Ok(fresh)
    }
}

/// What [`join`] gives: the samples, the end time of every piece but the last (= the gripper
/// events), the total duration, per piece and waypoint whether it is a line top passed
/// without stopping, and per piece its start time and how it was timed with its duration
/// (`None`: it does not move).
pub(crate) struct Joined {
    /// The samples.
    pub(crate) points: Vec<Sample>,
    /// The gripper events' times.
    pub(crate) ends: Vec<f64>,
    /// The duration \[s\].
    pub(crate) total: f64,
    /// Per piece and waypoint: a top passed without stopping.
    pub(crate) rounded: Vec<Vec<bool>>,
    /// Per piece: its start \[s\], how it was timed and its duration \[s\].
    pub(crate) runs: Vec<(f64, Option<(PieceTiming, f64)>)>,
}

/// Times every gripper-to-gripper piece with `timer`, joins them with the dwells and samples
/// the whole on one grid.
pub(crate) fn join(
    timer: &mut PieceTimer,
    pieces: &[Piece],
    dwell: f64,
    period: f64,
) -> Result<Joined, PlanError> {
    use motion::sample::Timed;
    // (start, motion or rest pose, duration)
    let mut spans: Vec<(f64, Option<PieceMotion>, Joints, f64)> = Vec::new();
    let mut ends = Vec::new();
    let mut t = 0.0;
    let mut rounded = Vec::with_capacity(pieces.len());
    let mut runs = Vec::with_capacity(pieces.len());
    for (i, piece) in pieces.iter().enumerate() {
        let last = *piece.path.waypoints.last().unwrap_or(&[0.0; 6]);
        let timed = timer.run(piece)?;
        rounded.push(
            timed
                .as_ref()
                .map_or_else(|| vec![false; piece.tops.len()], |t| t.rounded.clone()),
        );
        runs.push((t, timed.as_ref().map(|r| (r.how, r.motion.duration()))));
        if let Some(PieceRun { motion, .. }) = timed {
            let d = motion.duration();
            spans.push((t, Some(motion), last, d));
            t += d;
        }
        if i + 1 < pieces.len() {
            ends.push(t);
            spans.push((t, None, last, dwell));
            t += dwell;
        }
    }
    let total = t;
    super::budget::check_duration(total, period)?;
    let count = (total / period).floor() as usize;
    let mut times: Vec<f64> = (0..=count).map(|k| k as f64 * period).collect();
    if total - count as f64 * period > 1e-6 {
        times.push(total);
    }
    let mut out = Vec::with_capacity(times.len());
    let mut k = 0;
    for time in times {
        while k + 1 < spans.len() && time > spans[k].0 + spans[k].3 + 1e-12 {
            k += 1;
        }
        let (start, traj, at, _) = &spans[k];
        let p = match traj {
            Some(tr) => {
                let s = tr.sample_at(time - start);
                Sample {
                    time,
                    positions: s.positions,
                    velocities: s.velocities,
                    accelerations: s.accelerations,
                    jerks: s.jerks,
                }
            }
            None => Sample { time, ..rest(at) },
        };
        out.push(p);
    }
    Ok(Joined {
        points: out,
        ends,
        total,
        rounded,
        runs,
    })
}

/// How one piece of a timed plan was timed and its motion time.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PieceTime {
    /// How it was timed ([`PieceTiming::name`], or "stops").
    pub(crate) timing: &'static str,
    /// Its motion time \[s\].
    pub(crate) duration: f64,
}

/// What the timing stage gives the stages after it: the samples, the cycle time, and the
/// builder's gripper events and KRL steps as timed (the events at their times, a line top
/// the timing passes approximated in KRL too). The builder itself is left as it was.
pub(crate) struct Timed {
    /// The samples.
    pub(crate) points: Vec<Sample>,
    /// The cycle time \[s\].
    pub(crate) cycle_time: f64,
    /// The gripper events at their times.
    pub(crate) events: Vec<Event>,
    /// The KRL steps, the passed tops approximated.
    pub(crate) krl: Vec<KrlStep>,
    /// Per piece: its start \[s\], how it was timed and its duration \[s\] (`None`: it does
    /// not move); empty for the stop-everywhere timing.
    pub(crate) runs: Vec<(f64, Option<(PieceTiming, f64)>)>,
}

impl Timed {
    /// How many line tops the KRL program approximates (the timing passes them).
    pub(crate) fn tops_passed(&self, b: &Builder) -> usize {
        b.top_steps
            .iter()
            .filter(|t| {
                matches!(
                    self.krl.get(t.2),
                    Some(KrlStep::Ptp {
                        approximate: true,
                        ..
                    })
                )
            })
            .count()
    }
}

/// The blended timing of `pieces` (the builder's, the current one last) with the top rule
/// `corner` (none: stop at every line top): see [`timed_pieces`].
pub(crate) fn timed_blended(
    robot: &Robot,
    cell: &Cell,
    b: &Builder,
    pieces: &[Piece],
    corner: Option<&TopCorner>,
) -> Result<Timed, PlanError> {
    let (rule, first) = match corner {
        Some(c) => (*c, PieceTiming::Blended),
        None => (TopCorner::for_cell(cell), PieceTiming::TopsStopped),
    };
    let mut timer = PieceTimer::new(robot, &b.zones, rule, cell.motion.sample_period, first);
    timed_pieces(&mut timer, cell, b, pieces)
}

/// The timing of `pieces` (the builder's, the current one last) by `timer`: the samples and
/// the cycle time, the gripper events at their times and the KRL approximation of the tops
/// (passed: approximated).
pub(crate) fn timed_pieces(
    timer: &mut PieceTimer,
    cell: &Cell,
    b: &Builder,
    pieces: &[Piece],
) -> Result<Timed, PlanError> {
    let Joined {
        points,
        ends,
        total,
        rounded,
        runs,
    } = join(
        timer,
        pieces,
        cell.motion.gripper_dwell,
        cell.motion.sample_period,
    )?;
    let mut events = b.events.clone();
    for (e, t) in events.iter_mut().zip(ends) {
        e.time = t;
    }
    // the robot does not stop at a top passed by the timing: approximated in KRL too
    let mut krl = b.krl.clone();
    let last = krl.iter().rposition(|s| matches!(s, KrlStep::Ptp { .. }));
    for &(piece, waypoint, step) in &b.top_steps {
        let passed = rounded
            .get(piece)
            .and_then(|r| r.get(waypoint))
            .copied()
            .unwrap_or(false);
        if let Some(KrlStep::Ptp { approximate, .. }) = krl.get_mut(step) {
            *approximate = passed && Some(step) != last;
        }
    }
    Ok(Timed {
        points,
        cycle_time: total,
        events,
        krl,
        runs,
    })
}

impl Timed {
    /// The piece running (or dwelling after it) at `time`.
    pub(crate) fn piece_at(&self, time: f64) -> Option<usize> {
        self.runs
            .iter()
            .rposition(|(start, _)| *start <= time + 1e-9)
    }

    /// Per piece, how it was timed and its motion time (a piece that does not move left out).
    pub(crate) fn piece_times(&self) -> Vec<PieceTime> {
        self.runs
            .iter()
            .filter_map(|(_, r)| {
                r.map(|(how, duration)| PieceTime {
                    timing: how.name(),
                    duration,
                })
            })
            .collect()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::export::{EventKind, PlanOutput};
    use crate::pipeline::validation::validate_collisions;
    use crate::pipeline::*;
    use robots::Robot;

    /// The largest |jerk| / limit over the samples: reported, and by finite differences of the
    /// accelerations at the sample period.
    pub(crate) fn jerk_ratios(plan: &Plan, robot: &Robot) -> (f64, f64) {
        let j = &robot.limits.max_jerk;
        let points = &plan.output.points;
        let reported = points
            .iter()
            .flat_map(|p| (0..6).map(move |i| p.jerks[i].abs() / j[i]))
            .fold(0.0, f64::max);
        let between = points
            .windows(2)
            .flat_map(|w| {
                let dt = w[1].time - w[0].time;
                (0..6)
                    .map(move |i| (w[1].accelerations[i] - w[0].accelerations[i]).abs() / dt / j[i])
            })
            .fold(0.0, f64::max);
        (reported, between)
    }

    /// The farthest the TCP is off a bar's axis (within 3 cm of it) while more than `drop`
    /// and 1 mm below the line tops \[m\] (the drop of a passed top: [`TopCorner::drop`]).
    pub(crate) fn off_the_line(out: &crate::export::PlanOutput, robot: &Robot, drop: f64) -> f64 {
        let cell = &out.cell;
        let low = cell.transfer_height() - drop - 1e-3;
        let mut worst: f64 = 0.0;
        for p in &out.points {
            let tcp = robot.tcp_pose(&p.positions).translation.vector;
            for bar in &cell.bars {
                let d = (tcp.x - bar.position[0]).hypot(tcp.y - bar.position[1]);
                if tcp.z < low && d < 0.03 {
                    worst = worst.max(d);
                }
            }
        }
        worst
    }

    #[test]
    fn every_timing_keeps_the_jerk_limit_and_the_vertical_lines() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        for timing in [
            TimingMode::Blended,
            TimingMode::Stops,
            TimingMode::Optimised,
        ] {
            let options = PlanOptions {
                timing,
                ..PlanOptions::default()
            };
            let plan = plan(&cell, &options).unwrap();
            let (reported, between) = jerk_ratios(&plan, &robot);
            assert!(
                reported <= 1.0 + 1e-9,
                "{timing:?}: reported jerk {reported}"
            );
            assert!(
                between <= 1.0 + 1e-6,
                "{timing:?}: jerk between samples {between}"
            );
            // the jerk is used, not just kept far below its limit
            assert!(
                reported > 0.5 && between > 0.5,
                "{timing:?}: {reported} {between}"
            );
            // (the optimised timing's raised lines turn once the carried disc clears the bars)
            let corner = match timing {
                TimingMode::Optimised => TopCorner::cleared(&cell),
                _ => TopCorner::for_cell(&cell),
            };
            let off = off_the_line(&plan.output, &robot, corner.drop);
            assert!(
                off < 5e-4,
                "{timing:?}: {off} m off the vertical line near a bar"
            );
        }
    }

    /// Per piece (between the start, the end of each gripper dwell and the end), the least of
    /// `max_j |q̇_j| / max_velocity_j` over its samples more than 30 ms from both its ends:
    /// near 0 where the robot stops inside the piece.
    fn least_speed_inside_pieces(plan: &Plan, robot: &Robot) -> Vec<f64> {
        let out = &plan.output;
        let end = out.points.last().map_or(0.0, |p| p.time);
        let dwell = out.cell.motion.gripper_dwell;
        let mut bounds = vec![(0.0, 0.0)];
        bounds.extend(out.events.iter().map(|e| (e.time, e.time + dwell)));
        bounds.push((end, end));
        let vmax = &robot.limits.max_velocity;
        bounds
            .windows(2)
            .map(|w| {
                out.points
                    .iter()
                    .filter(|p| p.time > w[0].1 + 0.03 && p.time < w[1].0 - 0.03)
                    .map(|p| {
                        (0..6)
                            .map(|j| p.velocities[j].abs() / vmax[j])
                            .fold(0.0, f64::max)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .filter(|v| v.is_finite())
            .collect()
    }

    #[test]
    fn line_tops_are_passed_without_stopping_and_krl_approximates_them() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        let options = PlanOptions {
            timing: TimingMode::Blended,
            ..PlanOptions::default()
        };
        let blended = plan(&cell, &options).unwrap();
        let least = least_speed_inside_pieces(&blended, &robot);
        // start, 3 moves of pick + place, the final retreat: 7 pieces, none at rest inside
        assert_eq!(least.len(), 7, "{least:?}");
        assert!(least.iter().all(|&v| v > 3e-3), "{least:?}");
        // the same measure finds the stops of the stop-everywhere timing
        let stops = PlanOptions {
            timing: TimingMode::Stops,
            ..PlanOptions::default()
        };
        let stopping = least_speed_inside_pieces(&plan(&cell, &stops).unwrap(), &robot);
        assert!(stopping.iter().any(|&v| v < 1e-3), "{stopping:?}");
        // KRL stops (no C_PTP) only where the robot does: the start, the repeated start
        // above bar 1 before the first descent, each grasp, and the end
        let exact = blended
            .output
            .krl
            .iter()
            .filter(|s| {
                matches!(
                    s,
                    KrlStep::Ptp {
                        approximate: false,
                        ..
                    }
                )
            })
            .count();
        assert_eq!(exact, blended.output.events.len() + 3);
    }

    /// Over a plan of `cell` (default timing): the least distance between the carried disc and
    /// any bar \[m\], and the farthest the TCP is off a bar's axis (within 5 cm of it) while
    /// more than 2 mm below the line tops \[m\].
    fn carried_clearance(cell: &Cell, robot: &Robot) -> (f64, f64) {
        let out = plan(cell, &PlanOptions::default()).unwrap().output;
        let mut world = collision_world(cell, robot).unwrap();
        let top = cell.transfer_height();
        let (mut least, mut cut): (f64, f64) = (f64::INFINITY, 0.0);
        let mut next = 0;
        for p in &out.points {
            while next < out.events.len() && out.events[next].time <= p.time + 1e-9 {
                let e = &out.events[next];
                match e.kind {
                    EventKind::Pick => world
                        .attach_obstacle(&format!("disc_{}", e.disc), &p.positions)
                        .unwrap(),
                    EventKind::Place => {
                        world.detach_to_world(&p.positions).unwrap();
                    }
                }
                next += 1;
            }
            let Some(carried) = world.attached().map(str::to_owned) else {
                continue;
            };
            for d in world.closest_pairs(&p.positions, 0.05).unwrap() {
                let bar = [&d.body_a, &d.body_b].iter().any(|b| b.starts_with("bar_"));
                if bar && (d.body_a == carried || d.body_b == carried) {
                    least = least.min(d.distance);
                }
            }
            let tcp = robot.tcp_pose(&p.positions).translation.vector;
            for b in &cell.bars {
                let off = (tcp.x - b.position[0]).hypot(tcp.y - b.position[1]);
                if tcp.z < top - 2e-3 && off < 0.05 {
                    cut = cut.max(off);
                }
            }
        }
        (least, cut)
    }

    #[test]
    fn the_carried_ring_clears_the_bars_through_the_passed_tops() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        let (least, cut) = carried_clearance(&cell, &robot);
        // the corners are cut: the ring leaves the vertical line below the top ...
        assert!(cut > 2e-3, "{cut}");
        // ... and keeps clear of every bar meanwhile (the hole is 3 mm wider than the bar)
        assert!(least > 2e-3 && least.is_finite(), "{least}");
    }

    /// Figures: `cargo test --release -p tamp --lib -- --ignored carried_clearance_figures
    /// --nocapture`.
    #[test]
    #[ignore]
    fn carried_clearance_figures() {
        for n in 1..=6 {
            let cell = Cell::default().with_discs(n);
            let robot = robot_for(&cell).unwrap();
            let (least, cut) = carried_clearance(&cell, &robot);
            println!(
                "n = {n}: carried disc to bar {:.2} mm, TCP off the axis below the top {:.1} mm",
                least * 1e3,
                cut * 1e3
            );
        }
    }

    #[test]
    fn a_passed_top_that_does_not_validate_falls_back_to_the_stop() {
        // A lip beside bar 1 towards bar 3, just outside the ring's rim (45 mm) and 4 to 8 mm
        // below the carried ring's bottom at the top: the vertical line and a transfer from
        // the top miss it, a corner that leaves the line below the top hits it.
        let cell = Cell::default().with_discs(1);
        let robot = robot_for(&cell).unwrap();
        let bar = cell.bars[0].position;
        let mut lipped = cell.clone();
        lipped.obstacles.push(crate::cell::Fixture {
            name: "lip".into(),
            center: [bar[0], bar[1] + 0.052, 0.096],
            size: [0.01, 0.01, 0.004],
        });
        let blended = PlanOptions {
            timing: TimingMode::Blended,
            ..PlanOptions::default()
        };
        let passed = plan(&cell, &blended).unwrap().output;
        match validate_collisions(&lipped, &robot, &passed.points, &passed.events) {
            Err(PlanError::Collision { a, b, .. }) => assert!(a == "lip" || b == "lip"),
            other => panic!("{other:?}"),
        }
        let stopping = plan(&lipped, &blended).unwrap();
        let stopped = &stopping.output;
        let s = &stopped.summary;
        assert!(
            s.cycle_time > passed.summary.cycle_time + 0.2,
            "{}",
            s.cycle_time
        );
        // stopping at every top: the robot comes to rest inside the pieces, and KRL does not
        // approximate the tops
        let least = least_speed_inside_pieces(&stopping, &robot);
        assert!(least.iter().any(|&v| v < 1e-3), "{least:?}");
        let exact = |o: &PlanOutput| {
            o.krl
                .iter()
                .filter(|s| {
                    matches!(
                        s,
                        KrlStep::Ptp {
                            approximate: false,
                            ..
                        }
                    )
                })
                .count()
        };
        assert!(exact(stopped) > exact(&passed));
        // the summary says so
        assert!(s.line_tops_fallback && s.line_tops_passed == 0 && s.line_tops > 0);
        let p = &passed.summary;
        assert!(!p.line_tops_fallback && p.line_tops_passed > 0, "{p:?}");
        assert!(p.line_tops_passed <= p.line_tops && p.line_tops == s.line_tops);
    }

    #[test]
    fn the_cells_line_jerk_times_the_lines_of_the_stops_timing() {
        let cell = Cell::default().with_discs(1);
        let stops = PlanOptions {
            timing: TimingMode::Stops,
            ..PlanOptions::default()
        };
        let with = |jerk: Option<f64>| {
            let mut c = cell.clone();
            c.motion.line_jerk = jerk;
            plan(&c, &stops).unwrap().output.summary.cycle_time
        };
        let default = with(None);
        // the default is ten times the line acceleration, exactly
        assert_eq!(with(Some(10.0 * cell.motion.line_acceleration)), default);
        assert!(with(Some(2.0)) > default + 0.1, "a gentler jerk is slower");
        let mut bad = cell.clone();
        bad.motion.line_jerk = Some(0.0);
        let e = plan(&bad, &stops).unwrap_err();
        assert!(
            crate::error_chain(&e).contains("motion.line_jerk = 0"),
            "{e:?}"
        );
    }
}

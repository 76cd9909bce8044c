//! Raised tops: a direct gripper-to-gripper piece whose vertical lines run on above their
//! tops by a height `h`, the transfer joining the raised tops, timed by the blended timing
//! ([`time_piece`]) with the top rule moved up with them (the rule's drop `h` more, so that the
//! TCP still keeps to the vertical line until it is within the rule's drop of the real top).
//!
//! Why it is faster: at a line top the blended timing overlaps the line's end with the
//! transfer's start only while the TCP is within the rule's drop of the top, where a line that
//! ends there runs slowly (it decelerates to its stop at the top). A line that ends `h` higher
//! passes the same height still fast, so the transfer (the first joint's rest-to-rest motion,
//! which may only start there) starts earlier; the line's deceleration and the next line's
//! start are spent above the bars while the transfer runs. The raised transfer is not the one
//! the planner checked: the validation checks it (collisions at the check resolution), and a
//! piece it refuses falls back to the blended timing ([`super::timing::PieceTimer::demote`]).

use kinematics::Joints;
use motion::timing::JointPath;
use motion::timing::Section;
use motion::zone::SpeedZone;
use nalgebra::{Isometry3, Vector3};
use robots::Robot;

use super::corner::{tcp_moved, tcp_reach};
use super::lines::{walk_line, LINE_WALK};
use super::optimised::{interior_tops, kept_points};
use super::sample::joint_gap;
use super::timing::{time_piece_scanned, Piece, TimedPiece, TopCorner};

/// The heights \[m\] the lines are raised by ([`raise_for`]): on the default cell (dwell 0,
/// `cycle_figures` with `TAMP_FIGURES_RAISES`, the two lines' turn over at the top joined,
/// [`APEX_REACH`]) the transfers between neighbouring bars are the fastest with 60 mm, those
/// from bar 1 to bar 3 with 100 mm (each piece's best of 50, 60, 70, 80, 100 mm: n = 3 / 4 / 5
/// 12.982 / 27.408 / 56.378 s of motion; these two 5 ms more for n = 5, none for n = 3, 4);
/// each height costs one blended timing per distinct piece (the other one is tried where
/// the first gives none).
pub(crate) const RAISES: [f64; 2] = [0.06, 0.10];

/// The share of each section that the overlap at a raised top may be at most (the blended
/// timing's half would stop the long raised lines' overlap short: 13.39 s against 13.22 s on
/// the default cell).
pub(crate) const OVERLAP_SHARE: f64 = 0.7;

/// `pose` moved up by `h` \[m\].
fn up(pose: &Isometry3<f64>, h: f64) -> Isometry3<f64> {
    let mut p = *pose;
    p.translation.vector += Vector3::new(0.0, 0.0, h);
    p
}

/// A direct piece with its lines raised by `h` \[m\]: the piece (its raised tops the only
/// interior tops and stops) and the indices of its two raised tops; `None` when the piece is
/// not a direct one (two interior tops, nothing between them) or a raised line does not walk.
pub(crate) fn raised_piece(robot: &Robot, piece: &Piece, h: f64) -> Option<(Piece, [usize; 2])> {
    let (_, _, owners) = kept_points(piece);
    match interior_tops(piece, &owners)[..] {
        [ta, tb] if tb == ta + 1 => raised_through(robot, piece, h, &[]),
        _ => None,
    }
}

/// A piece with two interior tops (a direct one, or a detour with its waypoints between
/// them) with its lines raised by `h` \[m\] and `inner` between the raised tops instead of
/// what was between the tops, passed without stopping: the piece (its raised tops the only
/// interior tops and stops) and the indices of its two raised tops; `None` when the piece has
/// not two interior tops or a raised line does not walk.
pub(crate) fn raised_through(
    robot: &Robot,
    piece: &Piece,
    h: f64,
    inner: &[Joints],
) -> Option<(Piece, [usize; 2])> {
    let (pts, stops, owners) = kept_points(piece);
    let tops = interior_tops(piece, &owners);
    let [ta, tb] = tops[..] else {
        return None;
    };
    let (top_a, top_b) = (robot.tcp_pose(&pts[ta]), robot.tcp_pose(&pts[tb]));
    // up from top A; down to top B from where the walk up from top B ends
    let rise = walk_line(robot, &top_a, &up(&top_a, h), pts[ta]).ok()?;
    let b_up = motion::cartesian::walk(robot, &top_b, &up(&top_b, h), pts[tb], &LINE_WALK).ok()?;
    let high_b = *b_up.joints.last()?;
    let mut fall = walk_line(robot, &up(&top_b, h), &top_b, high_b).ok()?;
    let end = fall.last_mut()?;
    if joint_gap(end, &pts[tb]) > 1e-6 {
        return None;
    }
    *end = pts[tb];
    let mut waypoints: Vec<Joints> = pts[..=ta].to_vec();
    let mut flags: Vec<bool> = stops[..=ta].to_vec();
    flags[ta] = false;
    waypoints.extend_from_slice(&rise);
    flags.extend(rise.iter().map(|_| false));
    let high_a = waypoints.len() - 1;
    flags[high_a] = true;
    waypoints.extend_from_slice(inner);
    flags.extend(inner.iter().map(|_| false));
    waypoints.push(high_b);
    flags.push(true);
    let high_b = waypoints.len() - 1;
    waypoints.extend_from_slice(&fall);
    flags.extend(fall.iter().map(|_| false));
    waypoints.extend_from_slice(&pts[tb + 1..]);
    flags.extend_from_slice(&stops[tb + 1..]);
    let mut marks = vec![false; waypoints.len()];
    marks[high_a] = true;
    marks[high_b] = true;
    let raised = Piece {
        path: JointPath::with_stops(waypoints, flags),
        tops: marks,
        smooth: None,
        raised: None,
    };
    Some((raised, [high_a, high_b]))
}

/// Step \[s\] of [`rule_bound`]'s scan of a section.
const RULE_BOUND_STEP: f64 = 1e-3;

/// An estimate from above of the overlap \[s\] the top rule allows where `next` begins before
/// `first` ends at the top at `top`: the overlap fails the rule where one motion is still more
/// than the rule's drop below the top while the other has moved the TCP more than the rule's
/// lateral distance off the vertical, so it is at most the time the one spends within the drop
/// (at the end of `first`, at the start of `next`) plus the time the other keeps within the
/// lateral distance, the smaller of the two pairings, and 10 ms. It only narrows the search of
/// [`corner_at`], which checks the rule itself.
///
/// One of the pairings is mostly short (a line leaves the drop soon, a transfer the vertical),
/// the other long (a line keeps the vertical, a transfer its height): the spans are scanned
/// as far as a growing cap, until the smaller pairing is known, each position computed
/// once and its TCP only where the reach bound from the last one computed does not tell
/// ([`RuleScan`]); the same figure as scanning every span to its end through the forward
/// kinematics.
fn rule_bound(
    robot: &Robot,
    rule: &TopCorner,
    top: &Vector3<f64>,
    first: &Section,
    next: &Section,
) -> f64 {
    let reach = tcp_reach(robot);
    let (mut end_of_first, mut start_of_next) = (
        RuleScan::new(first, true, reach),
        RuleScan::new(next, false, reach),
    );
    let mut cap = RULE_BOUND_CAP;
    loop {
        let pairing = |a: &mut RuleScan, a_high: bool, b: &mut RuleScan| {
            let (x, x_known) = a.lasts(robot, rule, top, a_high, cap);
            let (y, y_known) = b.lasts(robot, rule, top, !a_high, cap);
            (x + y, x_known && y_known)
        };
        let (a, a_known) = pairing(&mut end_of_first, true, &mut start_of_next);
        let (b, b_known) = pairing(&mut end_of_first, false, &mut start_of_next);
        // a pairing not known is at least what it is so far
        match (a_known, b_known) {
            (true, true) => return a.min(b) + 0.01,
            (true, false) if a <= b => return a + 0.01,
            (false, true) if b <= a => return b + 0.01,
            _ => cap *= 4,
        }
    }
}

/// The first cap \[steps\] of [`rule_bound`]'s scans (growing fourfold).
const RULE_BOUND_CAP: usize = 32;

/// The positions along a section every [`RULE_BOUND_STEP`], from its end back or from its
/// start on, computed as far as [`RuleScan::lasts`] asks, and the TCP at those where the
/// bound from the last one computed before ([`tcp_moved`]) does not tell.
struct RuleScan<'s> {
    section: &'s Section,
    from_end: bool,
    /// The last step (the section's end or start).
    last: usize,
    reach: Option<Joints>,
    steps: Vec<(Joints, Option<Vector3<f64>>)>,
}

impl<'s> RuleScan<'s> {
    fn new(section: &'s Section, from_end: bool, reach: Option<Joints>) -> Self {
        Self {
            section,
            from_end,
            last: (section.duration() / RULE_BOUND_STEP).ceil() as usize,
            reach,
            steps: Vec::new(),
        }
    }

    /// How long \[s\] the TCP keeps no lower than `rule`'s drop below `top` (`high`) or
    /// within its lateral distance of the vertical (else), looking at most `cap` steps on, and
    /// whether that is all (else it keeps it at least that long).
    fn lasts(
        &mut self,
        robot: &Robot,
        rule: &TopCorner,
        top: &Vector3<f64>,
        high: bool,
        cap: usize,
    ) -> (f64, bool) {
        let d = self.section.duration();
        let until = cap.min(self.last);
        let keeps = |tcp: &Vector3<f64>| match high {
            true => tcp.z >= top.z - rule.drop,
            false => (tcp.x - top.x).hypot(tcp.y - top.y) <= rule.lateral,
        };
        let mut computed: Option<usize> = None;
        for k in 0..=until {
            if k == self.steps.len() {
                let t = (k as f64 * RULE_BOUND_STEP).min(d);
                let q = self.section.position(if self.from_end { d - t } else { t });
                self.steps.push((q, None));
            }
            let bound = match (&self.reach, computed, self.steps[k].1) {
                (_, _, Some(_)) | (None, _, _) | (_, None, _) => None,
                (Some(reach), Some(c), None) => {
                    let (q, tcp) = (&self.steps[c].0, self.steps[c].1.as_ref());
                    let moved = tcp_moved(reach, q, &self.steps[k].0);
                    tcp.and_then(|tcp| match high {
                        true => rule.high_within(top, tcp, moved),
                        false => rule.near_within(top, tcp, moved),
                    })
                }
            };
            let keep = match bound {
                Some(keep) => keep,
                None => {
                    let tcp = match self.steps[k].1 {
                        Some(tcp) => tcp,
                        None => robot.tcp_pose(&self.steps[k].0).translation.vector,
                    };
                    self.steps[k].1 = Some(tcp);
                    computed = Some(k);
                    keeps(&tcp)
                }
            };
            if !keep {
                return (k as f64 * RULE_BOUND_STEP, true);
            }
        }
        ((until + 1) as f64 * RULE_BOUND_STEP, until == self.last)
    }
}

/// The share of the time before the end of the first line (of the piece's first raised top's
/// section) that the overlap at the second raised top may reach back: the approach line
/// begins before the retreat line has risen to its raised top, so the vertical motion turns
/// over high above the bars without stopping (the two lines' decelerations and accelerations
/// add), rather than coming to rest at the raised height. Default cell, dwell 0, n = 3, each
/// piece's best height: 13.199 s without, 12.995 s with 0.3 (0.5 and 0.8 the same).
pub(crate) const APEX_REACH: f64 = 0.3;

/// The largest overlap \[s\] [`super::timing::corner_at`] searches at a raised top at `top`
/// where `next` begins before `first` ends (`own`: the time of `first` since its earlier
/// overlap ended): [`OVERLAP_SHARE`] of each, up to [`APEX_REACH`] of the time before into an
/// earlier part of `first`, and [`rule_bound`].
pub(crate) fn most_overlap(
    robot: &Robot,
    rule: &TopCorner,
    top: &Vector3<f64>,
    (first, next): (&Section, &Section),
    own: f64,
) -> f64 {
    let f = OVERLAP_SHARE;
    let wide = (f * next.duration()).min(match first.parts().last() {
        Some(_) => own + APEX_REACH * (first.duration() - own),
        None => f * own,
    });
    wide.min(rule_bound(robot, rule, top, first, next))
}

/// The height of [`RAISES`] for a piece whose transfer takes `transfer` \[s\] from rest to
/// rest: the higher one from [`HIGH_RAISE_TRANSFER`] on (a longer transfer leaves the lines
/// more time to turn above the bars), else the lower (one blended timing per piece).
fn raise_for(transfer: f64) -> f64 {
    if transfer >= HIGH_RAISE_TRANSFER {
        RAISES[1]
    } else {
        RAISES[0]
    }
}

/// The transfer time \[s\] from which [`raise_for`] raises the lines higher: on the default
/// cell the transfers between neighbouring bars take 0.462 s, from bar 1 to bar 3 0.603 s.
pub(crate) const HIGH_RAISE_TRANSFER: f64 = 0.53;

/// The blended timing of `piece` with its lines raised by [`raise_for`] its transfer (the
/// other height of [`RAISES`] where that gives none), slowed down for the speed `zones` as
/// the blended timing is, where both raised tops are passed: the timed piece (its `rounded`
/// per waypoint of `piece`, the two real tops passed) and the height; `None` when neither
/// raise gives one.
pub(crate) fn raised_timing(
    robot: &Robot,
    zones: &[SpeedZone],
    rule: &TopCorner,
    piece: &Piece,
) -> Option<(TimedPiece, f64)> {
    let (pts, _, owners) = kept_points(piece);
    let tops = interior_tops(piece, &owners);
    let [ta, tb] = tops[..] else {
        return None;
    };
    let transfer = super::joint_s_curve(&pts[ta], &pts[tb], &robot.limits).duration;
    let first = raise_for(transfer);
    let other = if first == RAISES[0] {
        RAISES[1]
    } else {
        RAISES[0]
    };
    let timed = |h: f64| -> Option<(motion::timing::TimedPath, f64)> {
        let (raised, [a, b]) = raised_piece(robot, piece, h)?;
        let moved = TopCorner {
            drop: rule.drop + h,
            raise: None,
            ..*rule
        };
        let t = time_piece_scanned(robot, zones, Some(&moved), &raised, true).ok()??;
        (t.rounded[a] && t.rounded[b]).then_some((t.timed, h))
    };
    let (timed, h) = timed(first).or_else(|| timed(other))?;
    let mut rounded = vec![false; piece.path.waypoints.len()];
    for &k in &tops {
        for &i in &owners[k] {
            rounded[i] = true;
        }
    }
    Some((TimedPiece { timed, rounded }, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::export::KrlStep;
    use crate::pipeline::timing::tests::{jerk_ratios, off_the_line};
    use crate::pipeline::{plan, robot_for, PlanOptions, TimingMode};

    #[test]
    fn raised_lines_beat_blended_and_keep_the_vertical_lines_until_the_disc_clears() {
        let cell = Cell::default().with_discs(2);
        let robot = robot_for(&cell).unwrap();
        let with = |timing| {
            let options = PlanOptions {
                timing,
                ..PlanOptions::default()
            };
            plan(&cell, &options).unwrap()
        };
        let optimised_plan = with(TimingMode::Optimised);
        let (blended, optimised) = (with(TimingMode::Blended).output, &optimised_plan.output);
        let (b, o) = (&blended.summary, &optimised.summary);
        // every direct piece raised, none refused by the validation, faster than blended
        let raised = o
            .pieces
            .iter()
            .filter(|p| p.timing == "blended, lines raised")
            .count();
        assert_eq!(raised, 5, "{:?}", o.pieces);
        assert!(!o.line_tops_fallback && !o.stops_fallback);
        assert!(
            o.cycle_time < b.cycle_time - 0.3,
            "{} {}",
            o.cycle_time,
            b.cycle_time
        );
        // the lines go higher than the tops ...
        let top = cell.transfer_height();
        let highest = |out: &crate::export::PlanOutput| {
            out.points
                .iter()
                .map(|p| robot.tcp_pose(&p.positions).translation.vector.z)
                .fold(f64::MIN, f64::max)
        };
        assert!(highest(optimised) > highest(&blended) + 0.01);
        assert!(highest(&blended) < top + 1e-3);
        // ... and keep to the vertical until the carried disc clears the bars, the rule's
        // drop below the top, which is more than the blended timing's and less than the gap
        let drop = TopCorner::cleared(&cell).drop;
        let plain = TopCorner::for_cell(&cell).drop;
        assert!(drop > plain + 1e-3 && drop < cell.motion.approach_height);
        let off = off_the_line(optimised, &robot, drop);
        assert!(off < 5e-4, "{off} m off the vertical line near a bar");
        assert!(off_the_line(optimised, &robot, plain - 2e-3) > 1e-3);
        // the jerk as written and as sampled within the limits
        let (reported, between) = jerk_ratios(&optimised_plan, &robot);
        assert!(
            reported <= 1.0 + 1e-9 && between <= 1.0 + 1e-6,
            "{reported} {between}"
        );
        // the KRL program approximates the same tops
        let approximated = |out: &crate::export::PlanOutput| {
            out.krl
                .iter()
                .map(|s| {
                    matches!(
                        s,
                        KrlStep::Ptp {
                            approximate: true,
                            ..
                        }
                    )
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(approximated(optimised), approximated(&blended));
    }

    #[test]
    fn without_the_dwell_three_discs_take_at_most_issue_15s_bar_and_keep_the_lines() {
        // mplib's 13.41 s of motion on this cell (TOPP-RA, no jerk limit), 0.97 of it
        let mut cell = Cell::default().with_discs(3);
        cell.motion.gripper_dwell = 0.0;
        let robot = robot_for(&cell).unwrap();
        let options = PlanOptions {
            timing: TimingMode::Optimised,
            ..PlanOptions::default()
        };
        let out = plan(&cell, &options).unwrap().output;
        let s = &out.summary;
        assert!(s.cycle_time <= 0.97 * 13.41, "{}", s.cycle_time);
        // without the turn over the top joined and the height per transfer: 13.222 s
        assert!(s.cycle_time < 13.1, "{}", s.cycle_time);
        let raised = s
            .pieces
            .iter()
            .filter(|p| p.timing == "blended, lines raised")
            .count();
        assert_eq!(raised, 13, "{:?}", s.pieces);
        assert!(!s.line_tops_fallback && !s.stops_fallback);
        // the lines go up to 100 mm above the tops (bar 1 to bar 3), and keep to the
        // vertical until the carried disc clears the bars
        let top = cell.transfer_height();
        let highest = out
            .points
            .iter()
            .map(|p| robot.tcp_pose(&p.positions).translation.vector.z)
            .fold(f64::MIN, f64::max);
        assert!(
            highest > top + 0.07 && highest < top + RAISES[1] + 1e-3,
            "{highest}"
        );
        let off = off_the_line(&out, &robot, TopCorner::cleared(&cell).drop);
        assert!(off < 5e-4, "{off} m off the vertical line near a bar");
    }

    /// [`rule_bound`] scanning every span to its end, every TCP through the forward
    /// kinematics (as it was before the caps and the reach bound).
    fn rule_bound_in_full(
        robot: &Robot,
        rule: &TopCorner,
        top: &Vector3<f64>,
        first: &Section,
        next: &Section,
    ) -> f64 {
        let tcp = |q: &Joints| robot.tcp_pose(q).translation.vector;
        let high = |q: &Joints| tcp(q).z >= top.z - rule.drop;
        let near = |q: &Joints| {
            let p = tcp(q);
            (p.x - top.x).hypot(p.y - top.y) <= rule.lateral
        };
        let lasts = |section: &Section, from_end: bool, keep: &dyn Fn(&Joints) -> bool| {
            let d = section.duration();
            let n = (d / RULE_BOUND_STEP).ceil() as usize;
            let at = |k: usize| {
                let t = (k as f64 * RULE_BOUND_STEP).min(d);
                section.position(if from_end { d - t } else { t })
            };
            let k = (0..=n).find(|&k| !keep(&at(k))).unwrap_or(n + 1);
            k as f64 * RULE_BOUND_STEP
        };
        let a = lasts(first, true, &high) + lasts(next, false, &near);
        let b = lasts(first, true, &near) + lasts(next, false, &high);
        a.min(b) + 0.01
    }

    #[test]
    fn the_rule_bound_is_the_one_of_the_full_scans() {
        // a line up to a top, a transfer (and back: the transfer, the line down), timed
        let robot = robot_for(&Cell::default()).unwrap();
        let near = [0.4, -0.6, 1.6, 0.0, 0.6, 0.0];
        let at = robot.tcp_pose(&near);
        let ik = |dz: f64, from: &Joints| {
            let mut p = at;
            p.translation.z += dz;
            robot.inverse_near(&p, from).solutions[0].joints
        };
        let line: Vec<Joints> = (0..=12)
            .map(|k| ik(-0.12 + 0.01 * k as f64, &near))
            .collect();
        let mut far = near;
        far[0] += 0.6;
        let options = motion::timing::TimingOptions::default();
        for raise in [0.0, 0.06, 0.10] {
            let rule = TopCorner {
                drop: TopCorner::cleared(&Cell::default()).drop + raise,
                ..TopCorner::for_cell(&Cell::default())
            };
            let peak = line[12];
            let top = robot.tcp_pose(&peak).translation.vector;
            let mut up = line.clone();
            up.push(far);
            let stops = (0..up.len())
                .map(|i| i == 12 || i == 0 || i == 13)
                .collect();
            let mut down = up.clone();
            down.reverse();
            let back = down
                .iter()
                .map(|q| q == &peak || q == &far || q == &line[0]);
            let back = JointPath::with_stops(down.clone(), back.collect());
            for path in [JointPath::with_stops(up, stops), back] {
                let timed = motion::timing::retime(&path, &robot.limits, &options).unwrap();
                let s = &timed.trajectory.sections;
                // the sections before and after the top
                let k = s
                    .iter()
                    .position(|x| joint_gap(&x.position(0.0), &peak) < 1e-9)
                    .unwrap();
                assert!(k > 0, "{}", s.len());
                let full = rule_bound_in_full(&robot, &rule, &top, &s[k - 1], &s[k]);
                let bound = rule_bound(&robot, &rule, &top, &s[k - 1], &s[k]);
                assert_eq!(bound.to_bits(), full.to_bits(), "{bound} {full}");
                // the spans go beyond the first cap (the caps grow)
                let first_cap = RULE_BOUND_CAP as f64 * RULE_BOUND_STEP;
                assert!(full > first_cap + 0.1, "{full}");
            }
        }
    }

    #[test]
    fn a_piece_that_is_not_direct_is_not_raised() {
        let robot = Robot::agilus();
        let q = crate::pipeline::HOME;
        let piece = Piece::start(q);
        assert!(raised_piece(&robot, &piece, 0.02).is_none());
    }
}

//! The smooth timings of a piece whose transfer is a planned detour, each certified
//! collision-free, the fastest kept:
//!
//! - the retreat line, the detour's waypoints and the approach line as one path, a C² spline
//!   exactly through them, timed time-optimally from rest to rest by the convex program of
//!   `motion::timing` ([`retime_checked`], jerk-limited, checked as sampled), the lines kept
//!   vertical up to half the top rule's drop as in [`super::optimised`], the tops kept by the
//!   rule ([`smooth_detour`]); or the same through one waypoint of its own instead, lifted
//!   high above the bars midway ([`LIFT`]), where the planner's waypoint is much higher than
//!   it needs to be (over the tall post of tests/cells/detours_tall_post.toml);
//! - the piece blended ([`time_piece`]) with the detour's waypoints passed without stopping
//!   (blended within [`super::timing::VIA_TOLERANCE`]) and its tops passed by the top rule
//!   (also [`smooth_detour`]): where the convex program's path cannot follow the waypoints
//!   closely enough near an obstacle (the empty transfers back over the box of
//!   tests/cells/detours_box.toml) this path stays close to the planner's;
//! - with the optimised timing's raised lines ([`raised_detour`], [`super::raised`]): the
//!   piece's lines run on above their tops by one of [`DETOUR_RAISES`] and the transfer
//!   joins the raised tops directly, the detour's waypoints dropped, blended with the top rule
//!   moved up with the tops. High above the bars the direct transfer passes over or in front
//!   of the obstacles of the detour cells, so the detour piece is as fast as the same piece
//!   without the obstacle.
//!
//! Through the planner's waypoints, each is dropped where the piece is then still certified
//! and faster ([`fewest`]). The
//! planner checked the straight joint segments between the detour's waypoints; these paths
//! leave them. So each trajectory is certified here, in the world of the piece (the cell's
//! collision world as the validation builds it, the carried disc attached): every chord
//! between its samples [`CERTIFY_STEP`] apart proven free or checked at a quarter of the
//! cell's check resolution. A piece with none certified, or that the timing cannot time,
//! keeps the timing of today (a stop at every detour waypoint); the validation checks the
//! plan all the same, and a raised detour it refuses stops at its waypoints
//! ([`super::timing::PieceTimer::demote`]; the smooth timing is not made where the raised one
//! is certified: it costs more than the rest of the plan). The KRL program is left as today's.

use kinematics::Joints;
use motion::sample::Timed;
use motion::timing::{retime_checked, JointPath};
use motion::world::CollisionWorld;
use motion::zone::SpeedZone;
use robots::Robot;

use super::optimised::Shape;
use super::optimised::{interior_tops, keeps_rule, kept_points, optimal_options, shaped_path};
use super::raised::raised_through;
use super::timing::TopCorner;
use super::timing::{time_piece, time_piece_scanned, Piece, PieceMotion, PieceRun, PieceTiming};

/// The shape of a detour piece's lines: knots every 6 walked points, the lines' knots ending
/// half the top rule's drop below the tops, the tops themselves knots (the fastest shape of
/// the direct pieces, [`super::optimised::SHAPES`]).
const DETOUR_SHAPE: Shape = Shape {
    knot_every: 6,
    cut: 0.5,
    lead: Some(0.0),
};

/// At most this many paths with a waypoint fewer are tried per piece and timing.
const MAX_TRIES: usize = 12;

/// The time step \[s\] between the states whose chords are checked.
pub(crate) const CERTIFY_STEP: f64 = 1e-3;

/// How high \[m\] above the tops the lifted waypoint of [`smooth_detour`] is (the joint
/// midpoint of the tops raised by this much): over the tall post of
/// tests/cells/detours_tall_post.toml from bar 1 to bar 3 with a disc, 1.186 s against the
/// planner's waypoint's 1.350 s (60 mm: not certified; 150 mm: 1.209 s).
pub(crate) const LIFT: f64 = 0.10;

/// The heights \[m\] a detour piece's lines are raised by ([`raised_detour`]), the fastest
/// certified kept: those of the direct pieces ([`super::raised::RAISES`]) and 150 mm, above
/// which the direct transfer passes over the tall post of tests/cells/detours_tall_post.toml
/// from bar 1 to bar 3 with disc 1 (the third such transfer: 60 and 100 mm are not certified
/// there).
pub(crate) const DETOUR_RAISES: [f64; 3] = [0.06, 0.10, 0.15];

/// A detour piece: its kept points, their stops and the indices of its two interior tops, the
/// detour's waypoints between them; `None` when the piece is not a detour.
fn detour_points(piece: &Piece) -> Option<(Vec<Joints>, Vec<bool>, usize, usize)> {
    let (pts, stops, owners) = kept_points(piece);
    let tops = interior_tops(piece, &owners);
    match tops[..] {
        [ta, tb] if tb > ta + 1 => Some((pts, stops, ta, tb)),
        _ => None,
    }
}

/// The fastest of `attempt` with the detour's waypoints `inner` and with fewer of them: each
/// dropped where the path without it is timed (and certified) and faster, the first such one
/// first, until none is (at most [`MAX_TRIES`] tries). `None` when `attempt` gives nothing
/// for `inner`.
fn fewest<T: Timed>(inner: &[Joints], attempt: impl Fn(&[Joints]) -> Option<T>) -> Option<T> {
    let (mut inner, mut best) = (inner.to_vec(), attempt(inner)?);
    let mut tries = 0;
    'fewer: while tries < MAX_TRIES {
        for k in 0..inner.len() {
            if tries == MAX_TRIES {
                break 'fewer;
            }
            tries += 1;
            let mut fewer = inner.clone();
            fewer.remove(k);
            if let Some(t) = attempt(&fewer) {
                if t.duration() < best.duration() {
                    (inner, best) = (fewer, t);
                    continue 'fewer;
                }
            }
        }
        break;
    }
    Some(best)
}

/// The smooth timing of a detour piece (two interior line tops with the detour's waypoints
/// between them) in `world`, certified collision-free with `resolution` \[m\]: the fastest of
/// the convex program's path through the waypoints, the blended timing passing them (each
/// with as few of them as [`fewest`] finds) and the convex program's path through one lifted
/// waypoint instead ([`LIFT`]), with the top rule `rule`; with speed `zones`, only the
/// blended timing, slowed down for them as the blended pieces are (the convex program's
/// timing has no zones); `None` when the piece is not a detour, or none is timed, keeps the
/// rule and is certified.
pub(crate) fn smooth_detour(
    robot: &Robot,
    zones: &[SpeedZone],
    rule: &TopCorner,
    piece: &Piece,
    (period, resolution): (f64, f64),
    world: &CollisionWorld,
) -> Option<PieceRun> {
    let (pts, kept_stops, ta, tb) = detour_points(piece)?;
    let with = |inner: &[Joints]| -> Vec<Joints> {
        let mut with: Vec<Joints> = pts[..=ta].to_vec();
        with.extend_from_slice(inner);
        with.extend_from_slice(&pts[tb..]);
        with
    };
    let convex_at = |inner: &[Joints]| {
        if !zones.is_empty() {
            return None;
        }
        let with = with(inner);
        let tb = ta + 1 + inner.len();
        let path = shaped_path(robot, rule, &with, (ta, tb), &DETOUR_SHAPE)?;
        let n = path.len();
        let stops = (0..n).map(|i| i == 0 || i + 1 == n).collect();
        let timing = retime_checked(
            &JointPath::with_stops(path, stops),
            &robot.limits,
            &optimal_options(period),
        )
        .ok()?
        .trajectory;
        let at = |k: usize| robot.tcp_pose(&with[k]).translation.vector;
        (keeps_rule(robot, rule, &timing, &[at(ta), at(tb)])
            && certified(world, &timing, resolution / 4.0))
        .then_some(PieceMotion::Optimal(timing))
    };
    let blended_at = |inner: &[Joints]| {
        let with = with(inner);
        let tb = ta + 1 + inner.len();
        let n = with.len();
        let mut stops: Vec<bool> = kept_stops[..=ta].to_vec();
        stops.extend(inner.iter().map(|_| false));
        stops.extend_from_slice(&kept_stops[pts.len() - (n - tb)..]);
        let tops = (0..n).map(|i| i == ta || i == tb).collect();
        let passing = Piece {
            path: JointPath::with_stops(with, stops),
            tops,
            smooth: None,
            raised: None,
        };
        let t = time_piece(robot, zones, Some(rule), &passing).ok()??;
        certified(world, &t.timed.trajectory, resolution / 4.0)
            .then_some(PieceMotion::Blended(t.timed.trajectory))
    };
    // the detour's waypoints, and one lifted waypoint instead of them: the joint midpoint of
    // the tops raised by `LIFT`
    let inner = &pts[ta + 1..tb];
    let lifted = raised_through(robot, piece, LIFT, &[]).and_then(|(raised, [a, b])| {
        let (qa, qb) = (raised.path.waypoints[a], raised.path.waypoints[b]);
        convex_at(&[std::array::from_fn(|j| 0.5 * (qa[j] + qb[j]))])
    });
    let motion = [fewest(inner, convex_at), fewest(inner, blended_at), lifted]
        .into_iter()
        .flatten()
        .reduce(|best, m| {
            if m.duration() < best.duration() {
                m
            } else {
                best
            }
        })?;
    // The KRL program keeps today's stops at the tops of a detour piece: its own motion (PTP
    // and LIN, approximated) is checked by itself, and approximated tops there would round the
    // corner towards the obstacle.
    Some(PieceRun {
        motion,
        rounded: vec![false; piece.path.waypoints.len()],
        how: PieceTiming::Detour,
    })
}

/// A detour piece's certified timings as a plan keeps them ([`super::builder::Builder::smooth_detours`],
/// and the loop's time model alike): with `raised` (the optimised timing's rule of the raised
/// tops) its raised detour ([`raised_detour`]); where there is none, its smooth detour with
/// the top rule `rule` ([`smooth_detour`]: it costs several convex retimings, on
/// detours_post.toml 8.6 of the plan's 10.9 G instructions, and should the validation refuse
/// the raised detour, the piece stops at its waypoints instead). `(raised, smooth)`, at most
/// one of them `Some`.
pub(crate) fn detour_timings(
    robot: &Robot,
    zones: &[SpeedZone],
    (raised, rule): (Option<&TopCorner>, &TopCorner),
    piece: &Piece,
    (period, resolution): (f64, f64),
    world: &CollisionWorld,
) -> (Option<PieceRun>, Option<PieceRun>) {
    let lifted = raised.and_then(|r| raised_detour(robot, zones, r, piece, world, resolution));
    let smooth = match lifted {
        Some(_) => None,
        None => smooth_detour(robot, zones, rule, piece, (period, resolution), world),
    };
    (lifted, smooth)
}

/// The timing of a detour piece with its lines raised ([`raised_through`]) by the fastest of
/// [`DETOUR_RAISES`] that is certified collision-free in `world` with `resolution` \[m\],
/// the detour's waypoints dropped: blended with `rule` ([`TopCorner::cleared`]) moved up with
/// the tops, both raised tops passed, slowed down for the speed `zones` as the blended pieces
/// are. `None` when the piece is not a detour or no height gives one.
pub(crate) fn raised_detour(
    robot: &Robot,
    zones: &[SpeedZone],
    rule: &TopCorner,
    piece: &Piece,
    world: &CollisionWorld,
    resolution: f64,
) -> Option<PieceRun> {
    detour_points(piece)?;
    let mut timed: Vec<motion::timing::Trajectory> = DETOUR_RAISES
        .iter()
        .filter_map(|&h| {
            let (raised, [a, b]) = raised_through(robot, piece, h, &[])?;
            let moved = TopCorner {
                drop: rule.drop + h,
                raise: None,
                ..*rule
            };
            let t = time_piece_scanned(robot, zones, Some(&moved), &raised, true).ok()??;
            (t.rounded[a] && t.rounded[b]).then_some(t.timed.trajectory)
        })
        .collect();
    // certified from the fastest on: the first certified is the one
    timed.sort_by(|x, y| x.duration().total_cmp(&y.duration()));
    let fastest = timed
        .into_iter()
        .find(|t| certified(world, t, resolution / 4.0))?;
    Some(PieceRun {
        motion: PieceMotion::Blended(fastest),
        rounded: vec![false; piece.path.waypoints.len()],
        how: PieceTiming::RaisedDetour,
    })
}

/// Whether every chord between the states of `timing` [`CERTIFY_STEP`] apart is free in
/// `world`: proven by the world's path certificate (as the validation proves its samples) or,
/// where that proves nothing, checked with `resolution` \[m\].
fn certified(world: &CollisionWorld, timing: &impl Timed, resolution: f64) -> bool {
    let d = timing.duration();
    let n = (d / CERTIFY_STEP).ceil().max(1.0) as usize;
    let states: Vec<Joints> = (0..=n)
        .map(|k| timing.sample_at(d * k as f64 / n as f64).positions)
        .collect();
    let mut certificates = motion::world::PairCertificates::default();
    (0..n).all(|k| {
        matches!(world.certify_path(&mut certificates, &states, k), Ok(true))
            || matches!(
                world.check_motion(&states[k], &states[k + 1], resolution),
                Ok(c) if c.collision.is_none()
            )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::pipeline::builder::Builder;
    use crate::pipeline::timing::PieceTimer;
    use crate::pipeline::{approach_joints, robot_for, task_spec};

    /// `f` of tests/cells/`name`, its robot and its builder, the detours timed with the raised
    /// lines' rule where `raised` ([`Builder::smooth_detours`]).
    fn with_built(name: &str, raised: bool, f: impl FnOnce(&Cell, &Robot, &Builder)) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../tests/cells")
            .join(name);
        let cell = Cell::load(&path).unwrap();
        let robot = robot_for(&cell).unwrap();
        let above = approach_joints(&cell, &robot);
        let (spec, learn) = task_spec(&cell);
        let sequence = task::solve(&spec, &learn).unwrap().optimised;
        let program = task::TaskProgram::from_sequence(3, &sequence);
        let (mut b, _) = Builder::for_program(&cell, &robot, &above, &program).unwrap();
        let rule = raised.then(|| TopCorner::cleared(&cell));
        b.smooth_detours(rule.as_ref()).unwrap();
        f(&cell, &robot, &b);
    }

    /// A timer of `cell`'s pieces, every one timed as `first` says at first.
    fn timer<'a>(
        cell: &Cell,
        robot: &'a Robot,
        b: &'a Builder,
        first: PieceTiming,
    ) -> PieceTimer<'a> {
        PieceTimer::new(
            robot,
            &b.zones,
            TopCorner::for_cell(cell),
            cell.motion.sample_period,
            first,
        )
    }

    #[test]
    fn a_raised_detour_goes_over_the_post_and_a_refused_one_stops_at_its_waypoint() {
        with_built("detours_post.toml", true, |cell, robot, b| {
            let i = (0..b.pieces.len()).find(|&i| b.detours[i]).unwrap();
            let piece = &b.pieces[i];
            let mut optimised = timer(cell, robot, b, PieceTiming::Optimised)
                .with_raised_rule(TopCorner::cleared(cell));
            let raised = optimised.run(piece).unwrap().unwrap();
            assert_eq!(raised.how, PieceTiming::RaisedDetour);
            // the lines run on above the tops: the TCP goes at least 50 mm higher
            let top = cell.transfer_height();
            let d = raised.motion.duration();
            let highest = (0..=100)
                .map(|k| {
                    let q = raised.motion.sample_at(d * f64::from(k) / 100.0).positions;
                    robot.tcp_pose(&q).translation.vector.z
                })
                .fold(f64::MIN, f64::max);
            assert!(highest > top + 0.05, "{highest} {top}");
            // refused by the validation: blended, stopping at the detour's waypoint (no smooth
            // detour is timed where the raised one is certified)
            assert!(piece.smooth.is_none());
            assert!(optimised.demote(piece));
            let stops = optimised.run(piece).unwrap().unwrap();
            assert_eq!(stops.how, PieceTiming::Blended);
            assert!(
                d < stops.motion.duration(),
                "{d} {}",
                stops.motion.duration()
            );
        });
        // the blended timing has no raised detours: the smooth one
        with_built("detours_post.toml", false, |cell, robot, b| {
            let i = (0..b.pieces.len()).find(|&i| b.detours[i]).unwrap();
            let piece = &b.pieces[i];
            assert!(piece.raised.is_none());
            let smooth = timer(cell, robot, b, PieceTiming::Blended)
                .run(piece)
                .unwrap()
                .unwrap();
            assert_eq!(smooth.how, PieceTiming::Detour);
        });
    }

    /// Figures: `cargo test -p tamp-planner --lib -- --ignored detour_figures --nocapture`
    /// (per detour piece of the detour cells: its detour, the smooth timing and the raised
    /// one).
    #[test]
    #[ignore]
    fn detour_figures() {
        for name in [
            "detours_post.toml",
            "detours_tall_post.toml",
            "detours_box.toml",
        ] {
            with_built(name, true, |_, robot, b| {
                for (i, piece) in b.pieces.iter().enumerate() {
                    let Some((pts, _, ta, tb)) = detour_points(piece) else {
                        continue;
                    };
                    let tcp: Vec<String> = pts[ta..=tb]
                        .iter()
                        .map(|q| {
                            let p = robot.tcp_pose(q).translation.vector;
                            format!("({:.3} {:.3} {:.3})", p.x, p.y, p.z)
                        })
                        .collect();
                    let run = |r: &Option<Box<PieceRun>>| {
                        r.as_ref().map(|r| {
                            let kind = match r.motion {
                                PieceMotion::Optimal(_) => "convex",
                                PieceMotion::Blended(_) => "blended",
                            };
                            format!("{:.4} s {kind}", r.motion.duration())
                        })
                    };
                    println!(
                        "{name} piece {i}: {}; smooth {:?}, raised {:?}",
                        tcp.join(" "),
                        run(&piece.smooth),
                        run(&piece.raised)
                    );
                }
            });
        }
    }
}

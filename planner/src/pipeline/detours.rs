//! The smooth timing of a piece whose transfer is a planned detour: the retreat line, the
//! detour's waypoints and the approach line as one path, a C² spline exactly through them,
//! timed time-optimally from rest to rest by the convex program of `motion::timing`
//! ([`retime_checked`], jerk-limited, checked as sampled), the lines kept vertical up to half
//! the top rule's drop as in [`super::optimised`], the tops kept by the rule.
//!
//! The planner checked the straight joint segments between the detour's waypoints; the
//! spline leaves them. So the trajectory is certified here, in the world of the piece (the
//! cell's collision world as the validation builds it, the carried disc attached): every
//! chord between its samples [`CERTIFY_STEP`] apart checked at a quarter of the cell's check
//! resolution. A piece that is not certified, or that the timing cannot time, keeps the
//! timing of today (a stop at every detour waypoint). The KRL program is left as today's.

use kinematics::Joints;
use motion::sample::Timed as _;
use motion::timing::optimal::Timing;
use motion::timing::{retime_checked, JointPath};
use motion::world::CollisionWorld;
use robots::Robot;

use super::optimised::{interior_tops, keeps_rule, kept_points, optimal_options, shaped_path};
use super::optimised::{OptimisedPiece, Shape};
use super::timing::{Piece, TopCorner};

/// The shape of a detour piece's lines: knots every 6 walked points, the lines' knots ending
/// half the top rule's drop below the tops, the tops themselves knots (the fastest shape of
/// the direct pieces, [`super::optimised::SHAPES`]).
const DETOUR_SHAPE: Shape = Shape {
    knot_every: 6,
    cut: 0.5,
    lead: Some(0.0),
};

/// At most this many paths with a waypoint fewer are tried per piece.
const MAX_TRIES: usize = 12;

/// The time step \[s\] between the states whose chords are checked.
pub(crate) const CERTIFY_STEP: f64 = 1e-3;

/// The smooth timing of a detour piece (two interior line tops with the detour's waypoints
/// between them) in `world`, certified collision-free with `resolution` \[m\]: `None` when
/// the piece is not a detour, or its path cannot be timed, breaks the top rule or is not
/// certified.
pub(crate) fn smooth_detour(
    robot: &Robot,
    rule: &TopCorner,
    piece: &Piece,
    period: f64,
    world: &CollisionWorld,
    resolution: f64,
) -> Option<OptimisedPiece> {
    let (pts, _, owners) = kept_points(piece);
    let tops = interior_tops(piece, &owners);
    let [ta, tb] = tops[..] else {
        return None;
    };
    if tb <= ta + 1 {
        return None;
    }
    let inner = pts[ta + 1..tb].to_vec();
    let attempt = |inner: &[Joints]| -> Option<Timing> {
        let mut with: Vec<Joints> = pts[..=ta].to_vec();
        with.extend_from_slice(inner);
        with.extend_from_slice(&pts[tb..]);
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
        .then_some(timing)
    };
    let (mut inner, mut timing) = (inner.clone(), attempt(&inner)?);
    // Fewer waypoints, a smoother and often shorter path: each dropped where the path without
    // it is certified and faster, the first such one first, until none is (bounded work).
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
                if t.duration() < timing.duration() {
                    (inner, timing) = (fewer, t);
                    continue 'fewer;
                }
            }
        }
        break;
    }
    // The KRL program keeps today's stops at the tops of a detour piece: its own motion (PTP
    // and LIN, approximated) is checked by itself, and approximated tops there would round the
    // corner towards the obstacle.
    let rounded = vec![false; piece.path.waypoints.len()];
    Some(OptimisedPiece { timing, rounded })
}

/// Whether every chord between the states of `timing` [`CERTIFY_STEP`] apart is free in
/// `world`: proven by the world's path certificate (as the validation proves its samples) or,
/// where that proves nothing, checked with `resolution` \[m\].
fn certified(world: &CollisionWorld, timing: &Timing, resolution: f64) -> bool {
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

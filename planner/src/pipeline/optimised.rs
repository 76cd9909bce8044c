//! The optimised timing of a gripper-to-gripper piece: the retreat line, the transfer and the
//! approach line as one path through their waypoints, timed time-optimally by the convex
//! program of `motion::timing` ([`motion::timing::retime_checked`], a C² spline exactly through
//! the path's points, jerk-limited, checked as sampled), from rest to rest.
//!
//! The path keeps the vertical lines: each line is its IK points (walked again as the builder
//! walked it, [`LINE_WALK`]) every [`Shape::knot_every`] steps of 2 mm, so the spline follows
//! the Cartesian line within far less than a millimetre, up to a cut below the line's top
//! ([`Shape::cut`], a fraction of the top rule's drop, [`TopCorner::drop`]); from there the
//! spline turns through a corner knot on the transfer ([`Shape::lead`]) into the transfer and
//! down the other line. The TCP is checked against the top rule on a 1 ms grid (below the drop,
//! within 5 cm of a bar's axis: within [`TopCorner::lateral`] of it); a path that breaks it, or
//! that the timing cannot time, is not used (the caller falls back to the blended timing).

use kinematics::Joints;
use motion::sample::Timed;
use motion::timing::optimal::Timing;
use motion::timing::{retime_checked, JointPath, OptimalOptions};
use nalgebra::Vector3;
use robots::Robot;

use super::corner::RULE_RADIUS;
use super::lines::LINE_WALK;
use super::sample::joint_gap;
use super::timing::{Piece, TopCorner};

/// How a piece's path is shaped around the line tops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Shape {
    /// Keep every this many walked IK points of a line as knots (2 mm steps).
    pub(crate) knot_every: usize,
    /// How far below the top the line's knots end, as a fraction of the top rule's drop.
    pub(crate) cut: f64,
    /// The corner knot: this fraction of the transfer past the line top (joint space), or
    /// `None` for no corner knot.
    pub(crate) lead: Option<f64>,
}

/// The shapes tried, in order; the fastest that passes is kept. Of the 30 shapes of
/// `shape_figures` (knots every 1, 3 or 6 walked points; cut 0.5 or 0.9; corner knot none, at
/// the top or 5, 10, 20 % along the transfer) this one was the fastest on the default cell;
/// each costs one convex retiming of the piece.
pub(crate) const SHAPES: [Shape; 1] = [Shape {
    knot_every: 6,
    cut: 0.5,
    lead: Some(0.0),
}];

/// An optimised piece: its timing and, per waypoint of the piece, whether it is a line top
/// passed without stopping.
#[derive(Debug, Clone)]
pub(crate) struct OptimisedPiece {
    /// The trajectory (rest to rest).
    pub(crate) timing: Timing,
    /// Per waypoint of the piece: a top passed without stopping.
    pub(crate) rounded: Vec<bool>,
}

/// The piece's points with repeats dropped: the kept points, their stops and, per kept
/// point, the waypoints of the piece it stands for.
pub(crate) fn kept_points(piece: &Piece) -> (Vec<Joints>, Vec<bool>, Vec<Vec<usize>>) {
    let n = piece.path.waypoints.len();
    let mut pts: Vec<Joints> = Vec::with_capacity(n);
    let mut stops: Vec<bool> = Vec::with_capacity(n);
    let mut owners: Vec<Vec<usize>> = Vec::with_capacity(n);
    for (i, q) in piece.path.waypoints.iter().enumerate() {
        let stop = piece.path.stops.get(i).copied().unwrap_or(false);
        match (pts.last(), stops.last_mut(), owners.last_mut()) {
            (Some(p), Some(s), Some(o)) if joint_gap(p, q) <= 1e-9 => {
                *s |= stop;
                o.push(i);
            }
            _ => {
                pts.push(*q);
                stops.push(stop);
                owners.push(vec![i]);
            }
        }
    }
    (pts, stops, owners)
}

/// The kept points of a piece that are interior line tops.
pub(crate) fn interior_tops(piece: &Piece, owners: &[Vec<usize>]) -> Vec<usize> {
    (1..owners.len().saturating_sub(1))
        .filter(|&k| {
            owners[k]
                .iter()
                .any(|&i| piece.tops.get(i).copied().unwrap_or(false))
        })
        .collect()
}

/// The IK points of the straight line from the TCP at `from` to the TCP at `to` (the robot at
/// `from` first), walked as the builder walks its lines; `None` when the walk fails or does
/// not end at `to`.
fn walked(robot: &Robot, from: &Joints, to: &Joints) -> Option<Vec<Joints>> {
    let line = motion::cartesian::walk(
        robot,
        &robot.tcp_pose(from),
        &robot.tcp_pose(to),
        *from,
        &LINE_WALK,
    )
    .ok()?;
    let end = line.joints.last()?;
    (joint_gap(end, to) < 1e-6).then_some(line.joints)
}

/// The knots of a line walked from its top down (`down`, the top first): every
/// `knot_every`-th point at least `depth` \[m\] below the top, the bottom always; bottom last.
fn line_knots(robot: &Robot, down: &[Joints], knot_every: usize, depth: f64) -> Vec<Joints> {
    let Some(top) = down.first() else {
        return Vec::new();
    };
    let z_top = robot.tcp_pose(top).translation.vector.z;
    let last = down.len() - 1;
    let mut out: Vec<Joints> = (0..=last)
        .rev()
        .filter(|&k| k == last || (last - k).is_multiple_of(knot_every.max(1)))
        .map(|k| down[k])
        .take_while(|q| robot.tcp_pose(q).translation.vector.z <= z_top - depth + 1e-9)
        .collect();
    out.reverse();
    out
}

/// The path of a piece (grasp, retreat line, top A, the detour's waypoints if any, top B,
/// approach line, grasp) shaped by `shape`, or `None` when a line does not walk as the
/// builder's did.
pub(crate) fn shaped_path(
    robot: &Robot,
    rule: &TopCorner,
    pts: &[Joints],
    (ta, tb): (usize, usize),
    shape: &Shape,
) -> Option<Vec<Joints>> {
    let (top_a, top_b) = (pts[ta], pts[tb]);
    // walked from the top down, so that both lines' knots are counted from their bottoms alike
    let up = walked(robot, &top_a, &pts[0])?;
    let down = walked(robot, &top_b, &pts[pts.len() - 1])?;
    let depth = shape.cut * rule.drop;
    let mut path = line_knots(robot, &up, shape.knot_every, depth);
    path.reverse();
    path[0] = pts[0];
    // a detour's waypoints: none for a direct piece; a detour's corner knots are its tops
    let inner = &pts[ta + 1..tb];
    if let Some(lead) = shape.lead {
        let (next, before) = match (inner.first(), inner.last()) {
            (Some(f), Some(l)) => (*f, *l),
            _ => (top_b, top_a),
        };
        let a: Joints = std::array::from_fn(|j| top_a[j] + lead * (next[j] - top_a[j]));
        let b: Joints = std::array::from_fn(|j| top_b[j] + lead * (before[j] - top_b[j]));
        path.push(a);
        path.extend_from_slice(inner);
        path.push(b);
    } else {
        path.extend_from_slice(inner);
    }
    let mut tail = line_knots(robot, &down, shape.knot_every, depth);
    if let Some(last) = tail.last_mut() {
        *last = pts[pts.len() - 1];
    }
    path.extend(tail);
    path.dedup_by(|a, b| joint_gap(a, b) < 1e-9);
    Some(path)
}

/// Whether the TCP along `timing` keeps the top rule at both tops (every 1 ms).
pub(crate) fn keeps_rule(
    robot: &Robot,
    rule: &TopCorner,
    timing: &Timing,
    tops: &[Vector3<f64>],
) -> bool {
    let n = (timing.duration() / 1e-3).ceil() as usize;
    (0..=n).all(|k| {
        let q = timing
            .sample_at(timing.duration() * k as f64 / n.max(1) as f64)
            .positions;
        let tcp = robot.tcp_pose(&q).translation.vector;
        tops.iter()
            .all(|top| (tcp.x - top.x).hypot(tcp.y - top.y) >= RULE_RADIUS || rule.keeps(top, &tcp))
    })
}

/// The options of the convex retiming of a piece sampled at `period`.
pub(crate) fn optimal_options(period: f64) -> OptimalOptions {
    OptimalOptions {
        limit_jerk: true,
        via_tolerance: 0.0,
        period,
        ..OptimalOptions::default()
    }
}

/// The optimised timing of a direct piece with `shape`: `None` when the piece is not a direct
/// one (two interior line tops, nothing between them), or its path cannot be timed or breaks
/// the top rule.
pub(crate) fn optimised_shape(
    robot: &Robot,
    rule: &TopCorner,
    piece: &Piece,
    period: f64,
    shape: &Shape,
) -> Option<OptimisedPiece> {
    let (pts, _, owners) = kept_points(piece);
    let tops = interior_tops(piece, &owners);
    let [ta, tb] = tops[..] else {
        return None;
    };
    if tb != ta + 1 {
        return None;
    }
    let path = shaped_path(robot, rule, &pts, (ta, tb), shape)?;
    let n = path.len();
    let stops = (0..n).map(|i| i == 0 || i + 1 == n).collect();
    let retimed = retime_checked(
        &JointPath::with_stops(path, stops),
        &robot.limits,
        &optimal_options(period),
    )
    .ok()?;
    let at = |k: usize| robot.tcp_pose(&pts[k]).translation.vector;
    if !keeps_rule(robot, rule, &retimed.trajectory, &[at(ta), at(tb)]) {
        return None;
    }
    let mut rounded = vec![false; piece.path.waypoints.len()];
    for &k in &tops {
        for &i in &owners[k] {
            rounded[i] = true;
        }
    }
    Some(OptimisedPiece {
        timing: retimed.trajectory,
        rounded,
    })
}

/// The optimised timing of a direct piece: the fastest of [`SHAPES`] that passes
/// ([`optimised_shape`]).
pub(crate) fn optimised_piece(
    robot: &Robot,
    rule: &TopCorner,
    piece: &Piece,
    period: f64,
) -> Option<OptimisedPiece> {
    let mut best: Option<OptimisedPiece> = None;
    for shape in &SHAPES {
        if let Some(p) = optimised_shape(robot, rule, piece, period, shape) {
            if best
                .as_ref()
                .is_none_or(|b| p.timing.duration() < b.timing.duration())
            {
                best = Some(p);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::pipeline::builder::Builder;
    use crate::pipeline::timing::time_piece;
    use crate::pipeline::{approach_joints, robot_for, task_spec};

    /// Figures: `cargo test --release -p tamp-planner --lib -- --ignored shape_figures
    /// --nocapture`.
    #[test]
    #[ignore]
    fn shape_figures() {
        let cell = Cell::default().with_discs(3);
        let robot = robot_for(&cell).unwrap();
        let above = approach_joints(&cell, &robot);
        let (spec, learn) = task_spec(&cell);
        let sequence = task::solve(&spec, &learn).unwrap().optimised;
        let program = task::TaskProgram::from_sequence(3, &sequence);
        let (b, _) = Builder::for_program(&cell, &robot, &above, &program).unwrap();
        let rule = TopCorner::for_cell(&cell);
        let mut pieces = b.pieces.clone();
        pieces.push(b.current.clone());
        let mut shapes = Vec::new();
        for knot_every in [1, 3, 6] {
            for cut in [0.5, 0.9] {
                for lead in [None, Some(0.0), Some(0.05), Some(0.1), Some(0.2)] {
                    shapes.push(Shape {
                        knot_every,
                        cut,
                        lead,
                    });
                }
            }
        }
        let (mut sum_b, mut sum_o) = (0.0, 0.0);
        for (i, piece) in pieces.iter().enumerate() {
            let blended = time_piece(&robot, &[], Some(&rule), piece)
                .unwrap()
                .map_or(0.0, |t| t.timed.trajectory.duration());
            let mut best = blended;
            for s in &shapes {
                let clock = std::time::Instant::now();
                let o = optimised_shape(&robot, &rule, piece, 0.004, s);
                let ms = clock.elapsed().as_secs_f64() * 1e3;
                if let Some(o) = o {
                    let d = o.timing.duration();
                    best = best.min(d);
                    println!(
                        "piece {i}: {s:?}: {d:.4} s ({:.3}× blended), {ms:.1} ms",
                        d / blended
                    );
                }
            }
            println!("piece {i}: blended {blended:.4} s, best {best:.4} s");
            sum_b += blended;
            sum_o += best;
        }
        println!("total motion: blended {sum_b:.3} s, best {sum_o:.3} s");
    }
}

//! Figures of where a plan's motion time goes, piece by piece (tests only): the blended
//! timing's sections stopped at the tops (lines, transfers), what passing the tops gains, the
//! optimised timing and why it is not used, and bounds of each piece's path.
//!
//! `cargo test -p tamp-planner --lib -- --ignored cycle_split --nocapture` (set
//! `TAMP_FIGURES_DISCS=4` for another size, `TAMP_FIGURES_DWELL=0.3` for another dwell).

use motion::sample::Timed as _;
use motion::timing::{retime_checked, JointPath};

use super::builder::Builder;
use super::optimised::{interior_tops, keeps_rule, kept_points, optimal_options, shaped_path};
use super::optimised::{optimised_piece, SHAPES};
use super::timing::{time_piece, Piece, TopCorner};
use super::{approach_joints, joint_s_curve, robot_for, task_spec};
use crate::cell::Cell;

/// The pieces of the default cell's plan with `n` discs and their builder.
fn pieces(n: usize, dwell: f64) -> (Cell, robots::Robot, Vec<Piece>) {
    let mut cell = Cell::default().with_discs(n);
    cell.motion.gripper_dwell = dwell;
    let robot = robot_for(&cell).unwrap();
    let above = approach_joints(&cell, &robot);
    let (spec, learn) = task_spec(&cell);
    let sequence = task::solve(&spec, &learn).unwrap().optimised;
    let program = task::TaskProgram::from_sequence(n, &sequence);
    let (b, _) = Builder::for_program(&cell, &robot, &above, &program).unwrap();
    let mut pieces = b.pieces.clone();
    pieces.push(b.current.clone());
    (cell, robot, pieces)
}

/// Why the optimised timing of `piece` is `None` or what it gives: a short text.
fn optimised_verdict(robot: &robots::Robot, rule: &TopCorner, piece: &Piece) -> String {
    let (pts, _, owners) = kept_points(piece);
    let tops = interior_tops(piece, &owners);
    let [ta, tb] = tops[..] else {
        return format!("not direct: {} interior tops", tops.len());
    };
    if tb != ta + 1 {
        return "a detour".into();
    }
    let Some(path) = shaped_path(robot, rule, &pts, (ta, tb), &SHAPES[0]) else {
        return "a line does not walk".into();
    };
    let n = path.len();
    let stops: Vec<bool> = (0..n).map(|i| i == 0 || i + 1 == n).collect();
    let jp = JointPath::with_stops(path, stops);
    let mut nojerk = optimal_options(0.004);
    nojerk.limit_jerk = false;
    let free = retime_checked(&jp, &robot.limits, &nojerk)
        .map(|r| format!("{:.4}", r.trajectory.duration()))
        .unwrap_or_else(|e| format!("error {e}"));
    match retime_checked(&jp, &robot.limits, &optimal_options(0.004)) {
        Err(e) => format!("{n} knots: retime error: {e}; no jerk {free}"),
        Ok(r) => {
            let at = |k: usize| robot.tcp_pose(&pts[k]).translation.vector;
            let keeps = keeps_rule(robot, rule, &r.trajectory, &[at(ta), at(tb)]);
            format!(
                "{n} knots: {:.4} s, rule {}, no jerk {free} s",
                r.trajectory.duration(),
                if keeps { "kept" } else { "BROKEN" }
            )
        }
    }
}

/// A bound from below of the motion time of a direct piece that keeps the top rule with
/// `drop`: its first joint's transfer may only start once the TCP is within `drop` of the top
/// A (less the time it keeps the TCP within the rule's lateral distance) and must end before
/// it leaves it near top B, so the piece takes at least the time to climb from rest to
/// `drop` below top A (the line run on far above, still accelerating there), the transfer's
/// rest-to-rest time and the time to descend from `drop` above top B to rest, less twice the
/// lateral allowance. `None` for a piece that is not direct.
fn rule_bound(robot: &robots::Robot, rule: &TopCorner, piece: &Piece, drop: f64) -> Option<f64> {
    let (pts, _, owners) = kept_points(piece);
    let [ta, tb] = interior_tops(piece, &owners)[..] else {
        return None;
    };
    let (far, _) = super::raised::raised_piece(robot, piece, 0.2)?;
    let t = time_piece(robot, &[], None, &far).ok()??.timed.trajectory;
    let [up, _, down] = &t.sections[..] else {
        return None;
    };
    let z = |q: &kinematics::Joints| robot.tcp_pose(q).translation.vector.z;
    let (za, zb) = (z(&pts[ta]) - drop, z(&pts[tb]) - drop);
    let step = 1e-4;
    let climb = (0..)
        .map(|k| k as f64 * step)
        .find(|&s| s >= up.duration() || z(&up.position(s)) >= za)?;
    let d = down.duration();
    let descend = (0..)
        .map(|k| k as f64 * step)
        .find(|&s| s >= d || z(&down.position(d - s)) >= zb)?;
    let transfer = joint_s_curve(&pts[ta], &pts[tb], &robot.limits);
    // the time the transfer keeps the TCP within the lateral distance, from rest at its start
    let start = robot.tcp_pose(&pts[ta]).translation.vector;
    let lateral = (0..).map(|k| k as f64 * step).find(|&s| {
        let f = transfer.at(s.min(transfer.duration)).0 / transfer.length.max(1e-12);
        let q: kinematics::Joints =
            std::array::from_fn(|j| pts[ta][j] + f * (pts[tb][j] - pts[ta][j]));
        let p = robot.tcp_pose(&q).translation.vector;
        s >= transfer.duration || (p.x - start.x).hypot(p.y - start.y) > rule.lateral
    })?;
    Some(climb + transfer.duration + descend - 2.0 * lateral)
}

#[test]
#[ignore]
fn cycle_split() {
    let n: usize = std::env::var("TAMP_FIGURES_DISCS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let dwell: f64 = std::env::var("TAMP_FIGURES_DWELL")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0);
    let (cell, robot, pieces) = pieces(n, dwell);
    let mut rule = TopCorner::for_cell(&cell);
    if let Some(d) = std::env::var("TAMP_FIGURES_DROP")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        rule.drop = d;
    }
    let mut raised_sum = 0.0;
    let (mut bound_plain, mut bound_cleared) = (0.0, 0.0);
    let (mut lines, mut transfers, mut saved, mut total, mut opt, mut bound) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, piece) in pieces.iter().enumerate() {
        let Some(stopped) = time_piece(&robot, &[], None, piece).unwrap() else {
            continue;
        };
        let clock = std::time::Instant::now();
        let blended = time_piece(&robot, &[], Some(&rule), piece)
            .unwrap()
            .unwrap()
            .timed
            .trajectory
            .duration();
        println!(
            "piece {i}: blended in {:.1} ms",
            clock.elapsed().as_secs_f64() * 1e3
        );
        let t = &stopped.timed.trajectory;
        let secs: Vec<f64> = t.sections.iter().map(|s| s.duration()).collect();
        // a section is a line when its TCP moves (nearly) vertically end to end
        let (pts, _, _) = kept_points(piece);
        let mut kinds = Vec::new();
        let mut at = 0;
        for (s, d) in secs.iter().enumerate() {
            let end = t
                .waypoint_times
                .iter()
                .position(|&w| (w - t.starts[s] - d).abs() < 1e-9);
            let to = end.unwrap_or(pts.len() - 1);
            let a = robot.tcp_pose(&pts[at]).translation.vector;
            let b = robot.tcp_pose(&pts[to]).translation.vector;
            let vertical = (a.x - b.x).hypot(a.y - b.y) < 1e-4;
            kinds.push(if vertical {
                lines += d;
                format!("line {:.1} mm {d:.3}", (a.z - b.z).abs() * 1e3)
            } else {
                transfers += d;
                format!("transfer {d:.3}")
            });
            at = to;
        }
        let first = pts[0];
        let last = pts[pts.len() - 1];
        let r2r = joint_s_curve(&first, &last, &robot.limits).duration;
        let o = if std::env::var("TAMP_FIGURES_QUICK").is_ok() {
            None
        } else {
            optimised_piece(&robot, &rule, piece, 0.004).map(|o| o.timing.duration())
        };
        let stopped_total: f64 = secs.iter().sum();
        let heights: Vec<f64> = std::env::var("TAMP_FIGURES_RAISES")
            .ok()
            .map(|s| s.split(',').filter_map(|x| x.parse().ok()).collect())
            .unwrap_or_default();
        let mut best_raised = blended;
        let mut raised_text = Vec::new();
        for &h in &heights {
            let clock = std::time::Instant::now();
            let d = super::raised::raised_piece(&robot, piece, h).and_then(|(rp, [a, b])| {
                let moved = TopCorner {
                    drop: rule.drop + h,
                    raise: None,
                    ..rule
                };
                let t = super::timing::time_piece_scanned(&robot, &[], Some(&moved), &rp, true)
                    .ok()??;
                Some((t.timed.trajectory.duration(), t.rounded[a] && t.rounded[b]))
            });
            if let Some((d, true)) = d {
                best_raised = best_raised.min(d);
            }
            let ms = clock.elapsed().as_secs_f64() * 1e3;
            raised_text.push(format!(
                "{h}: {:.4} {ms:.1} ms",
                d.map_or(f64::NAN, |d| d.0)
            ));
        }
        raised_sum += best_raised;
        println!("piece {i} raised: {}", raised_text.join(", "));
        println!(
            "piece {i}: [{}] stopped {stopped_total:.3}, blended {blended:.3} (tops gain {:.3}), \
             rest-to-rest {r2r:.3}, optimised {o:?}: {}",
            kinds.join(", "),
            stopped_total - blended,
            if o.is_some() {
                optimised_verdict(&robot, &rule, piece)
            } else {
                String::new()
            }
        );
        let bounds: Vec<f64> = [rule.drop, TopCorner::cleared(&cell).drop]
            .iter()
            .filter_map(|&d| rule_bound(&robot, &rule, piece, d))
            .collect();
        if let [a, b] = bounds[..] {
            println!(
                "piece {i}: rule bound {a:.3} s (drop {:.0} mm), {b:.3} s (drop {:.0} mm)",
                rule.drop * 1e3,
                TopCorner::cleared(&cell).drop * 1e3
            );
            bound_plain += a;
            bound_cleared += b;
        } else {
            bound_plain += blended;
            bound_cleared += blended;
        }
        saved += stopped_total - blended;
        total += blended;
        opt += o.map_or(blended, |o| o.min(blended));
        bound += r2r;
    }
    println!(
        "n = {n}: motion {total:.3} s = lines {lines:.3} + transfers {transfers:.3} − tops \
         passed {saved:.3}; optimised where faster {opt:.3}; per-joint rest-to-rest {bound:.3}; raised {raised_sum:.3}; rule bounds (drop \
         {:.0} / {:.0} mm, single-line pieces as blended) {bound_plain:.3} / {bound_cleared:.3}",
        rule.drop * 1e3,
        TopCorner::cleared(&cell).drop * 1e3
    );
}

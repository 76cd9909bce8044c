//! Reach over a stacking cell's places: for each place, the pose above it (the joints `tamp
//! plan` stands at, [`crate::pipeline::approach_joints`]), the grasp of the thinnest part on its
//! bare surface and the grasp on top of the tallest stack it can hold, and the vertical line
//! from above down to each grasp walked as `tamp plan` walks it (a change of configuration or a
//! pose out of reach half-way shows). Collisions and transfers are left to `tamp plan`, which
//! checks every motion it writes.

use nalgebra::Isometry3;
use robots::Robot;
use serde::Serialize;

use super::SweepReason;
use crate::cell::Cell;
use crate::pipeline::lines::{walk_line, MAX_LINE_JUMP};

/// One pose checked at a place.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlacePose {
    /// `above`, `lowest grasp` or `highest grasp`.
    pub pose: &'static str,
    /// TCP height \[m\].
    pub z: f64,
    /// IK solutions of the pose.
    pub solutions: usize,
    /// Why the pose or the line down to it fails, if it does.
    pub failure: Option<String>,
}

/// The verdict on one place.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlaceVerdict {
    /// The place's name.
    pub place: String,
    /// Its position \[m\].
    pub position: [f64; 3],
    /// Every pose reachable and every line continuous.
    pub workable: bool,
    /// The least margin to a joint limit over the joints above the place and at the ends of
    /// its lines \[rad\] (none when no pose was solved).
    pub worst_limit_margin: Option<f64>,
    /// The poses, above first.
    pub poses: Vec<PlacePose>,
}

/// The verdict on a whole stacking layout, one point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlaceLayout {
    /// The layout is valid and every place workable.
    pub workable: bool,
    /// The least joint-limit margin over every place \[rad\].
    pub worst_limit_margin: Option<f64>,
    /// The first failure: the invalid layout, or the place, pose and why.
    pub reason: Option<SweepReason>,
}

/// Checks a stacking layout: valid ([`Cell::validate`]: places overlapping, outside the table,
/// … make it invalid), then every place ([`check_places`]).
pub fn check_place_layout(cell: &Cell, robot: &Robot) -> PlaceLayout {
    if let Err(e) = cell.validate() {
        return PlaceLayout {
            workable: false,
            worst_limit_margin: None,
            reason: Some(SweepReason::InvalidLayout(format!("invalid layout: {e}"))),
        };
    }
    let verdicts = check_places(cell, robot);
    let reason = verdicts.iter().find_map(|v| {
        v.poses.iter().find_map(|p| {
            p.failure
                .as_ref()
                .map(|f| format!("place {}: {} (z {:.3} m): {f}", v.place, p.pose, p.z))
                .map(SweepReason::Unworkable)
        })
    });
    PlaceLayout {
        workable: reason.is_none(),
        worst_limit_margin: verdicts
            .iter()
            .filter_map(|v| v.worst_limit_margin)
            .min_by(f64::total_cmp),
        reason,
    }
}

/// The predicted cycle time of a stacking layout whose verdict is `workable` (none for an
/// unworkable one), for the plan `tamp plan` makes of it with task costs `costs`
/// ([`crate::feasibility::predicted_stacking_cycle_time`]), as a Hanoi layout's
/// [`super::CycleTimeCheck`].
pub fn place_cycle_time(
    cell: &Cell,
    robot: &Robot,
    costs: crate::feasibility::TaskCosts,
    workable: bool,
) -> super::CycleTimeCheck {
    let mut c = super::CycleTimeCheck {
        task_costs: costs,
        predicted: None,
        error: None,
    };
    if workable {
        match crate::feasibility::predicted_stacking_cycle_time(cell, robot, costs, None) {
            Ok(p) => c.predicted = Some(p),
            Err(e) => c.error = Some(crate::error_chain(&e)),
        }
    }
    c
}

/// The least margin of `q` to the robot's joint limits \[rad\].
fn limit_margin(robot: &Robot, q: &kinematics::Joints) -> f64 {
    let l = &robot.limits;
    (0..6)
        .map(|i| (q[i] - l.lower[i]).min(l.upper[i] - q[i]))
        .fold(f64::INFINITY, f64::min)
}

/// Checks every place of a stacking cell (see the module docs); none for a Hanoi cell.
pub fn check_places(cell: &Cell, robot: &Robot) -> Vec<PlaceVerdict> {
    if !cell.is_stacking() {
        return Vec::new();
    }
    let above = crate::pipeline::approach_joints(cell, robot);
    let n = cell.part_count();
    let by_height = |pick: fn(f64, f64) -> bool| {
        (1..=n)
            .reduce(|a, b| {
                if pick(cell.parts[b - 1].height(), cell.parts[a - 1].height()) {
                    b
                } else {
                    a
                }
            })
            .unwrap_or(1)
    };
    let (thinnest, tallest) = (by_height(|b, a| b < a), by_height(|b, a| b > a));
    (1..=cell.place_count())
        .map(|place| {
            let top = cell.place_approach(place);
            let mut margin = above[place - 1].ok().map(|q| limit_margin(robot, &q));
            let mut poses = vec![PlacePose {
                pose: "above",
                z: top.translation.vector.z,
                solutions: robot.inverse(&top).len(),
                failure: above[place - 1]
                    .err()
                    .map(|why| why.map_or("no IK solution".into(), |u| u.to_string())),
            }];
            let mut lowest = cell.part_grasp(place, &[], thinnest);
            let mut highest = lowest;
            highest.translation.vector.z = cell.place_base(place)
                + cell.tallest_stack(place)
                + 0.5 * cell.parts[tallest - 1].height();
            if highest.translation.vector.z < lowest.translation.vector.z {
                std::mem::swap(&mut lowest, &mut highest);
            }
            for (name, grasp) in [("lowest grasp", lowest), ("highest grasp", highest)] {
                let (pose, end) = grasp_check(robot, name, &top, &grasp, above[place - 1].ok());
                if let Some(q) = end {
                    let m = limit_margin(robot, &q);
                    margin = Some(margin.map_or(m, |n| n.min(m)));
                }
                poses.push(pose);
            }
            PlaceVerdict {
                place: cell.place_name(place),
                position: cell.places[place - 1].position,
                workable: poses.iter().all(|p| p.failure.is_none()),
                worst_limit_margin: margin,
                poses,
            }
        })
        .collect()
}

/// The grasp `grasp` and the line down to it from `top` (the robot at `start` above), and the
/// joints at the end of the line when it walks.
fn grasp_check(
    robot: &Robot,
    name: &'static str,
    top: &Isometry3<f64>,
    grasp: &Isometry3<f64>,
    start: Option<kinematics::Joints>,
) -> (PlacePose, Option<kinematics::Joints>) {
    let solutions = robot.inverse(grasp).len();
    let (failure, end) = match start {
        None => (
            Some("not checked: the pose above is out of reach".to_owned()),
            None,
        ),
        Some(q) => match walk_line(robot, top, grasp, q) {
            Ok(line) => (None, line.last().copied()),
            Err(e) => (
                Some(match e.first_jump(MAX_LINE_JUMP) {
                    Some((j, jump)) => format!(
                        "the line down crosses a singularity: joint A{} jumps by {jump:.3} rad",
                        j + 1
                    ),
                    None => "the line down leaves the robot's reach".to_owned(),
                }),
                None,
            ),
        },
    };
    let pose = PlacePose {
        pose: name,
        z: grasp.translation.vector.z,
        solutions,
        failure,
    };
    (pose, end)
}

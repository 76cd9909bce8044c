//! Reach over a stacking cell's places: for each place, the pose above it (the joints `tamp
//! plan` stands at, [`crate::pipeline::approach_joints`]), the grasp of the thinnest part on its
//! bare surface and the grasp on top of the tallest stack it can hold, and the vertical line
//! from above down to each grasp walked as `tamp plan` walks it (a change of configuration or a
//! pose out of reach half-way shows). Collisions and transfers are left to `tamp plan`, which
//! checks every motion it writes.

use nalgebra::Isometry3;
use robots::Robot;
use serde::Serialize;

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
    /// The poses, above first.
    pub poses: Vec<PlacePose>,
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
                poses.push(grasp_check(
                    robot,
                    name,
                    &top,
                    &grasp,
                    above[place - 1].ok(),
                ));
            }
            PlaceVerdict {
                place: cell.place_name(place),
                position: cell.places[place - 1].position,
                workable: poses.iter().all(|p| p.failure.is_none()),
                poses,
            }
        })
        .collect()
}

/// The grasp `grasp` and the line down to it from `top` (the robot at `start` above).
fn grasp_check(
    robot: &Robot,
    name: &'static str,
    top: &Isometry3<f64>,
    grasp: &Isometry3<f64>,
    start: Option<kinematics::Joints>,
) -> PlacePose {
    let solutions = robot.inverse(grasp).len();
    let failure = match start {
        None => Some("not checked: the pose above is out of reach".to_owned()),
        Some(q) => {
            walk_line(robot, top, grasp, q)
                .err()
                .map(|e| match e.first_jump(MAX_LINE_JUMP) {
                    Some((j, jump)) => format!(
                        "the line down crosses a singularity: joint A{} jumps by {jump:.3} rad",
                        j + 1
                    ),
                    None => "the line down leaves the robot's reach".to_owned(),
                })
        }
    };
    PlacePose {
        pose: name,
        z: grasp.translation.vector.z,
        solutions,
        failure,
    }
}

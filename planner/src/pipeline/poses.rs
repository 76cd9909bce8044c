//! The poses stage: the joints above each bar (approach IK), solved once per run.

use kinematics::Joints;
use robots::Robot;

use super::error::PoseKind;
use super::{PlanError, HOME};
use crate::cell::{Cell, CellError};

/// The IK answer for one approach pose: the joints, or why there are none.
pub type ApproachSolution = Result<Joints, Option<kinematics::Unreachable>>;

/// The joints the robot stands at above each bar ([`Cell::approach_pose`]), as `tamp plan`,
/// `tamp reach` and the in-the-loop model all take them: above bar 1 the IK solution nearest
/// [`HOME`] (every plan starts there), above the other bars the solution nearest bar 1's
/// (nearest [`HOME`] when bar 1 is out of reach). One choice per bar whatever the order of the
/// moves, so every line of a bar is walked from the same configuration and a check of a bar
/// holds for every visit. One entry per bar, bar 1 first.
pub fn approach_joints(cell: &Cell, robot: &Robot) -> Vec<ApproachSolution> {
    let solve = |bar: usize, near: &Joints| {
        let sols = robot.inverse_near(&cell.place_approach(bar), near);
        sols.solutions
            .first()
            .map(|s| s.joints)
            .ok_or(sols.unreachable)
    };
    let first = solve(1, &HOME);
    let near = first.unwrap_or(HOME);
    (1..=cell.place_count())
        .map(|bar| if bar == 1 { first } else { solve(bar, &near) })
        .collect()
}

/// A [`PlanError::Unreachable`] for the approach pose above `bar`.
pub(crate) fn approach_error(
    above: &[ApproachSolution],
    bar: u8,
    disc: usize,
    level: usize,
) -> Result<Joints, PlanError> {
    above[usize::from(bar) - 1].map_err(|why| PlanError::Unreachable {
        pose: PoseKind::ApproachAbove,
        disc,
        bar,
        level,
        why,
        names: None,
    })
}

/// A stacking cell's places within reach: the pose above each place ([`approach_joints`]'s
/// answer) and the grasp of the thinnest part on its bare surface have IK solutions; else the
/// place named, with the pose and the IK's reason.
pub(crate) fn places_in_reach(
    cell: &Cell,
    robot: &Robot,
    above: &[ApproachSolution],
) -> Result<(), CellError> {
    if !cell.is_stacking() {
        return Ok(());
    }
    let thinnest = (1..=cell.part_count())
        .min_by(|&a, &b| {
            cell.parts[a - 1]
                .height()
                .total_cmp(&cell.parts[b - 1].height())
        })
        .unwrap_or(1);
    for (i, answer) in above.iter().enumerate() {
        let place = i + 1;
        let grasp = cell.part_grasp(place, &[], thinnest);
        let (pose, why) = match answer {
            Err(why) => ("the pose above it", *why),
            Ok(q) => match robot.inverse_near(&grasp, q).solutions.first() {
                Some(_) => continue,
                None => (
                    "the grasp on its surface",
                    robot.inverse_near(&grasp, q).unreachable,
                ),
            },
        };
        let p = &cell.places[i].position;
        return Err(CellError::Stacking {
            subject: format!("place {}", cell.place_name(place)),
            message: format!(
                "out of reach at ({:.3}, {:.3}, {:.3}) m: {pose} has no IK solution ({}); move the place nearer the robot",
                p[0],
                p[1],
                p[2],
                why.map_or_else(|| "no reason given".into(), |u| u.to_string())
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::cell::Cell;
    use crate::pipeline::*;

    #[test]
    fn unreachable_bar_names_disc_bar_and_level() {
        let mut cell = Cell::default();
        cell.table.center = [0.9, 0.0];
        cell.table.size = [1.2, 1.2, 0.04];
        cell.bars[2].position = [1.3, 0.2, 0.0];
        let e = plan(&cell, &PlanOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("bar 3") && e.contains("out of reach"), "{e}");
    }
}

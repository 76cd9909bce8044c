//! The cell stage's robot: the cell's robot model with its tool and limit overrides, and
//! where every plan starts.

use kinematics::Joints;
use robots::{Gripper, Robot, Tool};

use super::PlanError;
use crate::cell::{Cell, CellError};

/// The robot of a cell, with its tool and the cell's limit overrides.
pub fn robot_for(cell: &Cell) -> Result<Robot, PlanError> {
    let mut robot = match (&cell.robot.urdf, &cell.robot.sidecar) {
        (Some(u), Some(s)) => Robot::from_files(u, s)?,
        _ => Robot::agilus(),
    };
    let g = &cell.tool.gripper;
    robot = robot.with_tool(Tool {
        tcp: cell.tool.tcp.to_isometry(),
        gripper: Gripper {
            body_length: g.body[2],
            body_half_x: g.body[0] / 2.0,
            body_half_y: g.body[1] / 2.0,
            finger_length: g.finger_length,
            finger_thickness: g.finger_thickness,
            finger_width: g.finger_width,
            max_opening: g.max_opening,
        },
    });
    let l = &cell.limits;
    let lim = &mut robot.limits;
    if let Some(v) = l.lower {
        lim.lower = v;
    }
    if let Some(v) = l.upper {
        lim.upper = v;
    }
    if let Some(v) = l.max_velocity {
        lim.max_velocity = v;
    }
    if let Some(v) = l.max_acceleration {
        lim.max_acceleration = v;
    }
    if let Some(v) = l.max_jerk {
        lim.max_jerk = v;
    }
    lim.max_velocity = lim.max_velocity.map(|v| v * l.velocity_scale);
    lim.max_acceleration = lim.max_acceleration.map(|v| v * l.acceleration_scale);
    lim.max_jerk = lim.max_jerk.map(|v| v * l.jerk_scale);
    let names = robot.chain.joint_names().to_vec();
    check_overrides(cell, &robot.limits, &names)?;
    robot.limits.validate_named(&names)?;
    Ok(robot)
}

/// The limits composed from the cell's overrides and the robot's own, checked with the blame
/// on the cell's field: a range given on one side only that crosses the robot's other side,
/// a rate that its scale takes out of range.
fn check_overrides(
    cell: &Cell,
    lim: &robots::JointLimits,
    names: &[String],
) -> Result<(), CellError> {
    let l = &cell.limits;
    for i in 0..6 {
        if lim.lower[i] < lim.upper[i] {
            continue;
        }
        let name = names.get(i).map_or("", String::as_str);
        let (field, value, expected) = match (l.lower, l.upper) {
            (Some(lo), None) => (
                "lower",
                lo[i],
                format!(
                    "less than the robot's upper limit of {name} (A{}), {} rad: limits.upper is \
                     not given",
                    i + 1,
                    kinematics::Readable(lim.upper[i])
                ),
            ),
            (None, Some(hi)) => (
                "upper",
                hi[i],
                format!(
                    "more than the robot's lower limit of {name} (A{}), {} rad: limits.lower is \
                     not given",
                    i + 1,
                    kinematics::Readable(lim.lower[i])
                ),
            ),
            _ => continue,
        };
        return Err(CellError::OutOfRange {
            field: format!("limits.{field}[{i}]"),
            value,
            expected,
        });
    }
    let [speed, acceleration, jerk] = robots::limits::RANGES;
    for (field, scale, given, values, (lo, hi, range)) in [
        (
            "max_velocity",
            ("velocity_scale", l.velocity_scale),
            l.max_velocity.is_some(),
            lim.max_velocity,
            speed,
        ),
        (
            "max_acceleration",
            ("acceleration_scale", l.acceleration_scale),
            l.max_acceleration.is_some(),
            lim.max_acceleration,
            acceleration,
        ),
        (
            "max_jerk",
            ("jerk_scale", l.jerk_scale),
            l.max_jerk.is_some(),
            lim.max_jerk,
            jerk,
        ),
    ] {
        for (i, &v) in values.iter().enumerate() {
            if (lo..=hi).contains(&v) {
                continue;
            }
            let name = names.get(i).map_or("", String::as_str);
            let source = if given {
                format!("limits.{field}[{i}]")
            } else {
                format!("the robot's {field} of {name} (A{})", i + 1)
            };
            return Err(CellError::OutOfRange {
                field: format!("limits.{} × {source}", scale.0),
                value: v,
                expected: format!(
                    "{range}: limits.{} = {} takes it out of range",
                    scale.0,
                    kinematics::Readable(scale.1)
                ),
            });
        }
    }
    Ok(())
}

/// The joints the plan starts near: lower arm up, upper arm forward, wrist pointing down.
pub const HOME: Joints = [
    0.0,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
    0.0,
    std::f64::consts::FRAC_PI_2,
    0.0,
];

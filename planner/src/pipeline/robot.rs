//! The cell stage's robot: the cell's robot model with its tool and limit overrides, and
//! where every plan starts.

use kinematics::Joints;
use robots::{Gripper, Robot, Tool};

use super::PlanError;
use crate::cell::Cell;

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
    lim.validate()?;
    Ok(robot)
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

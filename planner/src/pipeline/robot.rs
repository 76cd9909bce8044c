//! The cell stage's robot: the cell's robot model with its tool and limit overrides, and
//! where every plan starts.

use kinematics::Joints;
use robots::{Gripper, JointLimits, Robot, RobotError, Tool};

use super::PlanError;
use crate::cell::{Cell, LimitOverrides};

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
    LimitOverride::of_cell(&cell.limits).apply(&mut robot.limits)?;
    Ok(robot)
}

/// Per-axis values (A1 … A6), `None` where an override leaves the axis alone.
pub type Axes = [Option<f64>; 6];

/// Overrides of a robot's joint limits — the cell's `limits` table, or the command line's
/// `--max-velocity` … — and the one place they are merged: values replace axis by axis, then the
/// scales multiply.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LimitOverride {
    /// Lower position limits \[rad\].
    pub lower: Axes,
    /// Upper position limits \[rad\].
    pub upper: Axes,
    /// Maximum speeds [rad/s].
    pub max_velocity: Axes,
    /// Maximum accelerations [rad/s²].
    pub max_acceleration: Axes,
    /// Maximum jerks [rad/s³].
    pub max_jerk: Axes,
    /// Fraction of the maximum speeds used, `None` for 1.
    pub velocity_scale: Option<f64>,
    /// Fraction of the maximum accelerations used, `None` for 1.
    pub acceleration_scale: Option<f64>,
    /// Fraction of the maximum jerks used, `None` for 1.
    pub jerk_scale: Option<f64>,
}

impl LimitOverride {
    /// The cell's limit overrides: every axis of a given value, and the cell's scales.
    pub fn of_cell(l: &LimitOverrides) -> LimitOverride {
        let axes = |v: Option<[f64; 6]>| v.map(|v| v.map(Some)).unwrap_or_default();
        LimitOverride {
            lower: axes(l.lower),
            upper: axes(l.upper),
            max_velocity: axes(l.max_velocity),
            max_acceleration: axes(l.max_acceleration),
            max_jerk: axes(l.max_jerk),
            velocity_scale: Some(l.velocity_scale),
            acceleration_scale: Some(l.acceleration_scale),
            jerk_scale: Some(l.jerk_scale),
        }
    }

    /// Whether it overrides nothing.
    pub fn is_empty(&self) -> bool {
        *self == LimitOverride::default()
    }

    /// Applies the overrides to `limits` (a robot file's, or a retime input's): the values
    /// replace, then the scales multiply.
    ///
    /// # Errors
    /// [`RobotError::InvalidLimit`] when the limits are no longer valid (a narrowed range that
    /// leaves a lower limit at or above the upper one).
    pub fn apply(&self, limits: &mut JointLimits) -> Result<(), RobotError> {
        replace(&mut limits.lower, &self.lower);
        replace(&mut limits.upper, &self.upper);
        replace(&mut limits.max_velocity, &self.max_velocity);
        replace(&mut limits.max_acceleration, &self.max_acceleration);
        replace(&mut limits.max_jerk, &self.max_jerk);
        let scale = |v: &mut [f64; 6], s: Option<f64>| {
            v.iter_mut().for_each(|x| *x *= s.unwrap_or(1.0));
        };
        scale(&mut limits.max_velocity, self.velocity_scale);
        scale(&mut limits.max_acceleration, self.acceleration_scale);
        scale(&mut limits.max_jerk, self.jerk_scale);
        limits.validate()
    }

    /// Writes the overrides into the cell's own (`cell.limits`), above the cell's values, which
    /// are above the robot file's: an axis the cell does not override starts from the robot
    /// file's value; a scale replaces the cell's.
    ///
    /// # Errors
    /// [`PlanError::Robot`] when the cell's robot does not load, [`PlanError::Cell`] when the
    /// cell's limits are no longer valid.
    pub fn apply_to_cell(&self, cell: &mut Cell) -> Result<(), PlanError> {
        if self.is_empty() {
            return Ok(());
        }
        let mut bare = cell.clone();
        bare.limits = LimitOverrides::default();
        let file = robot_for(&bare)?.limits;
        self.merge_into(&mut cell.limits, &file);
        Ok(cell.validate()?)
    }

    fn merge_into(&self, l: &mut LimitOverrides, file: &JointLimits) {
        let merge = |cell_value: &mut Option<[f64; 6]>, file_value: &[f64; 6], given: &Axes| {
            if given.iter().any(Option::is_some) {
                let mut v = cell_value.unwrap_or(*file_value);
                replace(&mut v, given);
                *cell_value = Some(v);
            }
        };
        merge(&mut l.lower, &file.lower, &self.lower);
        merge(&mut l.upper, &file.upper, &self.upper);
        merge(&mut l.max_velocity, &file.max_velocity, &self.max_velocity);
        merge(
            &mut l.max_acceleration,
            &file.max_acceleration,
            &self.max_acceleration,
        );
        merge(&mut l.max_jerk, &file.max_jerk, &self.max_jerk);
        l.velocity_scale = self.velocity_scale.unwrap_or(l.velocity_scale);
        l.acceleration_scale = self.acceleration_scale.unwrap_or(l.acceleration_scale);
        l.jerk_scale = self.jerk_scale.unwrap_or(l.jerk_scale);
    }
}

fn replace(values: &mut [f64; 6], with: &Axes) {
    for (v, w) in values.iter_mut().zip(with) {
        if let Some(w) = w {
            *v = *w;
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_replace_then_scales_multiply() {
        let mut limits = Robot::agilus().limits;
        let before = limits;
        let mut o = LimitOverride {
            velocity_scale: Some(0.5),
            ..LimitOverride::default()
        };
        o.max_velocity[0] = Some(2.0);
        o.lower[1] = Some(-2.0);
        o.upper[1] = Some(0.0);
        o.apply(&mut limits).unwrap();
        assert_eq!(limits.max_velocity[0], 1.0);
        assert_eq!(limits.max_velocity[1], before.max_velocity[1] * 0.5);
        assert_eq!((limits.lower[1], limits.upper[1]), (-2.0, 0.0));
        assert_eq!(limits.max_acceleration, before.max_acceleration);
        // a range turned round is refused
        o.lower[1] = Some(1.0);
        assert!(matches!(
            o.apply(&mut Robot::agilus().limits),
            Err(RobotError::InvalidLimit { joint: 1, .. })
        ));
    }

    #[test]
    fn an_override_goes_above_the_cell_and_the_robot_file() {
        let file = Robot::agilus().limits;
        let mut cell = Cell::default();
        cell.limits.max_velocity = Some([1.0; 6]);
        cell.limits.velocity_scale = 0.8;
        let mut o = LimitOverride {
            acceleration_scale: Some(0.25),
            ..LimitOverride::default()
        };
        o.max_velocity[2] = Some(2.0);
        o.max_jerk[4] = Some(50.0);
        o.apply_to_cell(&mut cell).unwrap();
        let l = &cell.limits;
        assert_eq!(l.max_velocity, Some([1.0, 1.0, 2.0, 1.0, 1.0, 1.0]));
        assert_eq!(l.velocity_scale, 0.8);
        assert_eq!(l.acceleration_scale, 0.25);
        let mut jerk = file.max_jerk;
        jerk[4] = 50.0;
        assert_eq!(l.max_jerk, Some(jerk));
        assert_eq!(l.max_acceleration, None);
        // and the robot of the cell has them, scaled
        let robot = robot_for(&cell).unwrap();
        assert_eq!(robot.limits.max_velocity[2], 2.0 * 0.8);
        assert_eq!(robot.limits.max_jerk[4], 50.0);
        assert_eq!(
            robot.limits.max_acceleration[0],
            file.max_acceleration[0] * 0.25
        );
    }
}

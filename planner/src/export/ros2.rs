//! The ROS 2 goal of `tamp plan --ros2 FILE`: a `control_msgs/action/FollowJointTrajectory`
//! goal in the YAML that `ros2 action send_goal` reads (its `trajectory`, a
//! `trajectory_msgs/msg/JointTrajectory`).
//!
//! Every point carries positions \[rad\], velocities [rad/s] and accelerations [rad/s²] as
//! `trajectory.json` writes them (rounded to 1e-9) and `time_from_start` as a
//! `builtin_interfaces/msg/Duration` (`sec`, `nanosec` < 10⁹), strictly increasing. Floats are
//! always written with a decimal point (`0.0`, not `0`) so that a YAML 1.1 reader such as the
//! one of `ros2 action send_goal` reads them as floats, never as integers or strings. The
//! header is optional: without a frame, the goal has none (stamp zero: start at once).
//!
//! ```no_run
//! # let plan = planner::pipeline::plan(&planner::cell::Cell::default(), &Default::default()).unwrap();
//! let yaml = planner::export::ros2::render(&plan.output, &planner::export::ros2::Ros2Options::default());
//! std::fs::write("goal.yaml", &yaml).unwrap();
//! // ros2 action send_goal /joint_trajectory_controller/follow_joint_trajectory \
//! //     control_msgs/action/FollowJointTrajectory "$(cat goal.yaml)"
//! ```

use std::fmt::Write as _;
use std::path::Path;

use super::{round9, ExportError, Joints, PlanOutput};

/// Options of [`render`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Ros2Options {
    /// `trajectory.header.frame_id`; `None`: no header (ROS fills in a zero stamp: start at
    /// once).
    pub frame_id: Option<String>,
    /// Joint names to write instead of [`joint_names`] (e.g. a controller's own names).
    pub joint_names: Option<Vec<String>>,
}

/// The names of the joints as a ROS 2 controller of this robot knows them: for the built-in
/// Agilus the ROS-Industrial description's (`kuka_kr6_support`, `kr6r900sixx.urdf`:
/// `joint_a1` … `joint_a6`, the same axes and zero positions as the built-in URDF, so the joint
/// values carry over unchanged); for a robot from a URDF, that URDF's joint names.
pub fn joint_names(plan: &PlanOutput) -> Vec<String> {
    if plan.cell.robot.urdf.is_none() {
        plan.joint_names
            .iter()
            .map(|n| format!("joint_{n}"))
            .collect()
    } else {
        plan.joint_names.clone()
    }
}

/// A YAML float that every YAML reader reads as a float: rounded to 1e-9, always with a
/// decimal point, never in exponent form.
fn float(x: f64) -> String {
    let s = format!("{}", round9(x));
    if s.contains('.') {
        s
    } else {
        format!("{s}.0")
    }
}

fn list(q: &Joints) -> String {
    let items: Vec<String> = q.iter().map(|v| float(*v)).collect();
    format!("[{}]", items.join(", "))
}

/// A YAML string in double quotes (JSON escaping is valid YAML).
fn quoted(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// `time` \[s\] as whole seconds and nanoseconds (`nanosec` < 10⁹), rounded to the nanosecond.
pub fn duration(time: f64) -> (i64, u32) {
    let ns = (time * 1e9).round() as i64;
    (
        ns.div_euclid(1_000_000_000),
        ns.rem_euclid(1_000_000_000) as u32,
    )
}

/// The text of the goal YAML.
pub fn render(plan: &PlanOutput, options: &Ros2Options) -> String {
    let names = options
        .joint_names
        .clone()
        .unwrap_or_else(|| joint_names(plan));
    let mut out = String::with_capacity(220 * plan.points.len() + 500);
    out.push_str(
        "# control_msgs/action/FollowJointTrajectory goal written by tamp plan: positions [rad],\n\
         # velocities [rad/s], accelerations [rad/s^2]; ros2 action send_goal ACTION \\\n\
         #   control_msgs/action/FollowJointTrajectory \"$(cat FILE)\"\n",
    );
    out.push_str("trajectory:\n");
    if let Some(frame) = &options.frame_id {
        let _ = writeln!(
            out,
            "  header:\n    stamp: {{sec: 0, nanosec: 0}}\n    frame_id: {}",
            quoted(frame)
        );
    }
    let quoted_names: Vec<String> = names.iter().map(|n| quoted(n)).collect();
    let _ = writeln!(out, "  joint_names: [{}]", quoted_names.join(", "));
    out.push_str("  points:\n");
    for p in &plan.points {
        let (sec, nanosec) = duration(round9(p.time));
        let _ = writeln!(
            out,
            "    - {{positions: {}, velocities: {}, accelerations: {}, time_from_start: {{sec: {sec}, nanosec: {nanosec}}}}}",
            list(&p.positions),
            list(&p.velocities),
            list(&p.accelerations),
        );
    }
    out
}

/// Writes the goal to `path`: into a temporary file beside it, then renamed into place, so
/// that nothing half-written is ever left.
///
/// # Errors
/// [`ExportError::File`] when the file cannot be written (through [`super::file::write`]: a
/// temporary file renamed into place).
pub fn write(path: &Path, plan: &PlanOutput, options: &Ros2Options) -> Result<(), ExportError> {
    super::file::write(path, render(plan, options).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::tests::sample_plan;

    #[test]
    fn floats_always_have_a_point_and_no_exponent() {
        assert_eq!(float(0.0), "0.0");
        assert_eq!(float(-0.0), "0.0");
        assert_eq!(float(2.0), "2.0");
        assert_eq!(float(-1.5), "-1.5");
        assert_eq!(float(1e-9), "0.000000001");
        assert_eq!(float(1234567.25), "1234567.25");
    }

    #[test]
    fn durations_split_into_seconds_and_nanoseconds_below_one_second() {
        assert_eq!(duration(0.0), (0, 0));
        assert_eq!(duration(0.004), (0, 4_000_000));
        assert_eq!(duration(1.0), (1, 0));
        assert_eq!(duration(18.625335), (18, 625_335_000));
        assert_eq!(duration(2.9999999999), (3, 0));
    }

    #[test]
    fn goal_has_one_point_per_sample_with_increasing_times_and_ros_names() {
        let plan = sample_plan();
        let text = render(&plan, &Ros2Options::default());
        assert!(text.contains(
            "joint_names: [\"joint_a1\", \"joint_a2\", \"joint_a3\", \"joint_a4\", \"joint_a5\", \"joint_a6\"]"
        ));
        assert!(!text.contains("header"));
        let points: Vec<&str> = text.lines().filter(|l| l.starts_with("    - ")).collect();
        assert_eq!(points.len(), plan.points.len());
        let mut last = None;
        for line in points {
            let t = line.split("time_from_start: {sec: ").nth(1).unwrap();
            let (sec, rest) = t.split_once(", nanosec: ").unwrap();
            let nanosec: u64 = rest.trim_end_matches("}}").parse().unwrap();
            assert!(nanosec < 1_000_000_000);
            let ns = sec.parse::<u64>().unwrap() * 1_000_000_000 + nanosec;
            assert!(last.is_none_or(|l| ns > l), "times strictly increase");
            last = Some(ns);
        }
        assert_eq!(last, Some(1_000_000_000));
        let with_header = render(
            &plan,
            &Ros2Options {
                frame_id: Some("base_link".into()),
                joint_names: Some((1..=6).map(|i| format!("j{i}")).collect()),
            },
        );
        assert!(with_header
            .contains("  header:\n    stamp: {sec: 0, nanosec: 0}\n    frame_id: \"base_link\"\n"));
        assert!(with_header.contains("joint_names: [\"j1\""));
    }
}

//! Robot descriptions as data: a [`Robot`] is a kinematic chain (from URDF) plus joint limits
//! (position, velocity, acceleration, jerk), collision geometry per link as convex primitives,
//! OPW parameters for the analytic IK, and a tool (TCP and gripper).
//!
//! The KUKA KR 6 R900 sixx (Agilus) is built in:
//! ```
//! let robot = robots::Robot::agilus();
//! let q = [0.0, -std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, 0.0, 0.5, 0.0];
//! let tcp = robot.tcp_pose(&q);
//! let all = robot.inverse(&tcp);
//! assert!(all.solutions.iter().any(|s| (s.joints[4] - 0.5).abs() < 1e-9));
//! ```
#![warn(missing_docs)]

mod consistency;
mod error;
pub mod geometry;
pub mod kuka;
pub mod kuka_status;
pub mod limits;
pub mod numeric_ik;
pub mod sidecar;
pub mod tool;

use std::path::{Path, PathBuf};

use kinematics::{Chain, IkSolutions, Joints, Opw};
use nalgebra::Isometry3;

pub use error::RobotError;
pub use geometry::{LinkGeometry, Primitive, Shape};
pub use kuka::KukaAxisMap;
pub use kuka_status::KukaStatus;
pub use limits::JointLimits;
pub use sidecar::SidecarFile;
pub use tool::{Gripper, Tool, GRIPPER_PARTS};

/// The URDF of the built-in Agilus.
pub const AGILUS_URDF: &str = include_str!("agilus/agilus.urdf");
/// The sidecar of the built-in Agilus.
pub const AGILUS_SIDECAR: &str = include_str!("agilus/agilus.toml");

/// A six-axis robot: chain, limits, collision geometry, analytic IK parameters and tool.
#[derive(Debug, Clone)]
pub struct Robot {
    /// Display name.
    pub name: String,
    /// The chain from the base link to tool0.
    pub chain: Chain,
    /// Joint limits.
    pub limits: JointLimits,
    /// Collision geometry of each link that has some.
    pub links: Vec<LinkGeometry>,
    /// OPW parameters (output frame tool0), if the arm is ortho-parallel.
    pub opw: Option<Opw>,
    /// The tool mounted on tool0.
    pub tool: Tool,
    /// The map between joint values and the controller's axis values A1…A6.
    pub kuka_axes: KukaAxisMap,
}

impl Robot {
    /// The built-in KUKA KR 6 R900 sixx (Agilus) with the default tool.
    pub fn agilus() -> Robot {
        Robot::from_strs(
            AGILUS_URDF,
            "<built-in agilus.urdf>",
            AGILUS_SIDECAR,
            "<built-in agilus.toml>",
        )
        .expect("the built-in Agilus description is valid (tested)")
    }

    /// The sidecar path that goes with a URDF path: the same name with extension `.toml`
    /// (`robot.urdf` → `robot.toml`).
    pub fn sidecar_path_for(urdf: impl AsRef<Path>) -> PathBuf {
        urdf.as_ref().with_extension("toml")
    }

    /// Loads a robot from a URDF file and its sidecar TOML file.
    ///
    /// # Errors
    /// [`RobotError::Io`] when a file cannot be read, and every error of [`Robot::from_strs`].
    pub fn from_files(
        urdf: impl AsRef<Path>,
        sidecar: impl AsRef<Path>,
    ) -> Result<Robot, RobotError> {
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|source| RobotError::Io {
                path: p.display().to_string(),
                source,
            })
        };
        let (u, s) = (urdf.as_ref(), sidecar.as_ref());
        Robot::from_strs(
            &read(u)?,
            &u.display().to_string(),
            &read(s)?,
            &s.display().to_string(),
        )
    }

    /// Builds a robot from URDF and sidecar texts; the names are used in errors.
    ///
    /// # Errors
    /// [`RobotError::Kinematics`] for a bad URDF or chain, [`RobotError::Sidecar`] for a sidecar
    /// that does not parse, [`RobotError::NotSixAxes`], [`RobotError::InvalidLimit`],
    /// [`RobotError::InvalidField`] and [`RobotError::UnknownLink`] for bad values.
    pub fn from_strs(
        urdf: &str,
        urdf_name: &str,
        sidecar: &str,
        sidecar_name: &str,
    ) -> Result<Robot, RobotError> {
        let spec: SidecarFile = toml::from_str(sidecar).map_err(|e| RobotError::Sidecar {
            path: sidecar_name.to_string(),
            message: e.to_string(),
        })?;
        let chain =
            Chain::from_urdf_str(urdf, &spec.base_link, &spec.tip_link).map_err(|e| match e {
                kinematics::KinematicsError::MalformedUrdf { message, .. } => {
                    kinematics::KinematicsError::MalformedUrdf {
                        source_name: Some(urdf_name.to_string()),
                        message,
                    }
                }
                other => other,
            })?;
        if chain.dof() != 6 {
            return Err(RobotError::NotSixAxes {
                base: spec.base_link.clone(),
                tip: spec.tip_link.clone(),
                dof: chain.dof(),
            });
        }
        let six = |v: &[f64]| -> Joints { [v[0], v[1], v[2], v[3], v[4], v[5]] };
        let l = &spec.limits;
        let acc_factor = l.acceleration_per_velocity.unwrap_or(2.0);
        let jerk_factor = l.jerk_per_acceleration.unwrap_or(10.0);
        for (field, v) in [
            ("limits.acceleration_per_velocity", acc_factor),
            ("limits.jerk_per_acceleration", jerk_factor),
        ] {
            if !(0.01..=1000.0).contains(&v) {
                return Err(RobotError::InvalidField {
                    field: field.to_string(),
                    value: v,
                    expected: "a factor of 0.01 … 1000 [1/s]",
                });
            }
        }
        let mut limits = JointLimits::from_velocity(
            l.lower.unwrap_or(six(chain.lower_limits())),
            l.upper.unwrap_or(six(chain.upper_limits())),
            l.max_velocity.unwrap_or(six(chain.velocity_limits())),
            acc_factor,
            jerk_factor,
        );
        if let Some(a) = l.max_acceleration {
            limits.max_acceleration = a;
            limits.max_jerk = a.map(|v| v * jerk_factor);
        }
        if let Some(j) = l.max_jerk {
            limits.max_jerk = j;
        }
        limits.validate_named(chain.joint_names())?;

        let opw = match &spec.opw {
            None => None,
            Some(o) => {
                let mut opw = o.clone();
                opw.lower = limits.lower;
                opw.upper = limits.upper;
                opw.validate()?;
                consistency::opw_matches_chain(&opw, &chain)?;
                Some(opw)
            }
        };
        let tool = match &spec.tool {
            None => Tool::default(),
            Some(t) => t.to_tool()?,
        };
        let mut links = Vec::with_capacity(spec.links.len());
        for (i, ls) in spec.links.iter().enumerate() {
            let Some(frame) = chain.frame_index(&ls.link) else {
                return Err(RobotError::UnknownLink {
                    link: ls.link.clone(),
                    known: chain.frame_names().join(", "),
                });
            };
            let shapes = ls
                .shapes
                .iter()
                .enumerate()
                .map(|(k, s)| s.to_shape(&format!("links[{i}].shapes[{k}]")))
                .collect::<Result<Vec<_>, _>>()?;
            links.push(LinkGeometry {
                link: ls.link.clone(),
                frame,
                shapes,
            });
        }
        let name = spec.name.clone().unwrap_or_else(|| urdf_name.to_string());
        Ok(Robot {
            name,
            chain,
            limits,
            links,
            opw,
            tool,
            kuka_axes: spec.kuka_axes.unwrap_or_default(),
        })
    }

    /// The same robot with another tool.
    #[must_use]
    pub fn with_tool(mut self, tool: Tool) -> Robot {
        self.tool = tool;
        self
    }

    /// The pose of tool0 (the flange output frame) in the base frame.
    pub fn tool0_pose(&self, q: &Joints) -> Isometry3<f64> {
        self.chain.forward(q)
    }

    /// The pose of the TCP in the base frame.
    pub fn tcp_pose(&self, q: &Joints) -> Isometry3<f64> {
        self.chain.forward(q) * self.tool.tcp
    }

    /// The pose of every chain frame in the base frame (see `Chain::frames`).
    pub fn frames(&self, q: &Joints, out: &mut Vec<Isometry3<f64>>) {
        self.chain.frames(q, out)
    }

    /// Every IK solution within the limits for a TCP pose in the base frame (the tool accounted
    /// for): analytic with OPW parameters, else numeric over every branch (see [`numeric_ik`]).
    pub fn inverse(&self, tcp: &Isometry3<f64>) -> IkSolutions {
        self.inverse_tool0(&(tcp * self.tool.tcp.inverse()))
    }

    /// As [`Robot::inverse`], sorted nearest to `near` first; at a wrist singularity A4 keeps
    /// `near`'s value. Without OPW parameters a solution found from `near` itself within
    /// [`numeric_ik::NEAR_SHORTCUT_RAD`] is the only one given.
    pub fn inverse_near(&self, tcp: &Isometry3<f64>, near: &Joints) -> IkSolutions {
        let tool0 = tcp * self.tool.tcp.inverse();
        match self.opw_with_limits() {
            Some(opw) => opw.inverse_near(&tool0, near),
            None => self.numeric_inverse(&tool0, Some(near)),
        }
    }

    /// For each axis, the length of the chain from it to the point `tcp` (a pose in tool0)
    /// \[m\]: an upper bound on that point's distance from the axis in any configuration, so
    /// the most it moves per radian of the axis.
    pub fn axis_reach(&self, tcp: &Isometry3<f64>) -> Joints {
        let joints = self.chain.joints();
        let mut out = [0.0; 6];
        let mut k = 6;
        let mut tail = tcp.translation.vector.norm();
        // from the tip back: a moving joint's frame origin is on its axis
        for j in joints.iter().rev() {
            if j.kind != kinematics::JointKind::Fixed && k > 0 {
                k -= 1;
                out[k] = tail;
            }
            tail += j.origin.translation.vector.norm();
        }
        out
    }

    /// The first solution of [`Robot::inverse_near`] only, the nearest to `near` (analytic:
    /// [`kinematics::Opw::inverse_nearest`], a few times cheaper; numeric: the nearest of
    /// [`Robot::inverse_near`]'s).
    pub fn inverse_nearest(&self, tcp: &Isometry3<f64>, near: &Joints) -> IkSolutions {
        match self.opw_with_limits() {
            Some(opw) => opw.inverse_nearest(&(tcp * self.tool.tcp.inverse()), near),
            None => {
                let mut all = self.inverse_near(tcp, near);
                all.solutions.truncate(1);
                all
            }
        }
    }

    /// Every IK solution within the limits for a tool0 pose (analytic or numeric as
    /// [`Robot::inverse`]).
    pub fn inverse_tool0(&self, tool0: &Isometry3<f64>) -> IkSolutions {
        match self.opw_with_limits() {
            Some(opw) => opw.inverse(tool0),
            None => self.numeric_inverse(tool0, None),
        }
    }

    fn opw_with_limits(&self) -> Option<Opw> {
        self.opw.as_ref().map(|o| {
            let mut o = o.clone();
            o.lower = self.limits.lower;
            o.upper = self.limits.upper;
            o
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_agilus_loads_with_limits_geometry_and_tool() {
        let r = Robot::agilus();
        assert_eq!(r.chain.dof(), 6);
        assert_eq!(
            r.chain.frame_names(),
            [
                "base_link",
                "link_1",
                "link_2",
                "link_3",
                "link_4",
                "link_5",
                "link_6",
                "flange",
                "tool0"
            ]
        );
        for i in 0..6 {
            let v = r.limits.max_velocity[i];
            assert!((r.limits.max_acceleration[i] - 2.0 * v).abs() < 1e-12);
            assert!((r.limits.max_jerk[i] - 20.0 * v).abs() < 1e-9);
        }
        assert!((r.limits.max_velocity[0] - 360f64.to_radians()).abs() < 1e-12);
        assert!((r.limits.lower[1] + 190f64.to_radians()).abs() < 1e-12);
        assert_eq!(r.links.len(), 7);
        for l in &r.links {
            assert_eq!(r.chain.frame_names()[l.frame], l.link);
            assert!(!l.shapes.is_empty());
        }
        assert!((r.tool.tcp.translation.z - 0.11).abs() < 1e-12);
        // At zero, tool0 is at (0.980, 0, 0.435) with z along +x; the TCP 0.11 further along x.
        let tcp = r.tcp_pose(&[0.0; 6]);
        assert!((tcp.translation.vector - nalgebra::Vector3::new(1.09, 0.0, 0.435)).norm() < 1e-12);
    }

    #[test]
    fn robot_inverse_accounts_for_the_tool() {
        let r = Robot::agilus();
        let q = [0.3, -1.2, 1.1, 0.4, -0.7, 1.0];
        let tcp = r.tcp_pose(&q);
        let all = r.inverse(&tcp);
        assert!(all.solutions.iter().any(|s| s
            .joints
            .iter()
            .zip(&q)
            .all(|(a, b)| (a - b).abs() < 1e-9)));
        for s in &all.solutions {
            let p = r.tcp_pose(&s.joints);
            assert!((p.translation.vector - tcp.translation.vector).norm() < 1e-9);
        }
    }

    #[test]
    fn the_wrist_clears_a_top_down_grasp_by_about_a_tenth_of_a_metre() {
        // TCP pointing straight down at (0.5, 0, 0.1): how far above the TCP is the lowest point of
        // the wrist (link_5, link_6)? A bar standing up to that height above the grasp fits.
        let r = Robot::agilus();
        let down = nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
        let tcp = Isometry3::from_parts(nalgebra::Translation3::new(0.5, 0.0, 0.1), down);
        let sol = r.inverse(&tcp);
        assert!(!sol.is_empty());
        let mut frames = Vec::new();
        r.frames(&sol.solutions[0].joints, &mut frames);
        let mut lowest = f64::INFINITY;
        for g in r
            .links
            .iter()
            .filter(|g| g.link == "link_5" || g.link == "link_6")
        {
            for s in &g.shapes {
                lowest = lowest.min(s.aabb(&frames[g.frame]).0.z);
            }
        }
        let clearance = lowest - 0.1;
        assert!(clearance > 0.10 && clearance < 0.11, "{clearance}");
        // The gripper body sits lower: 0.09 m above the TCP with the default tool.
        let body = r.tool.gripper.shapes(0.05)[0];
        let low = body.aabb(&(frames[8])).0.z - 0.1;
        assert!((low - 0.09).abs() < 1e-9, "{low}");
    }

    #[test]
    fn bad_sidecars_are_refused_with_the_field_named() {
        let cases = [
            ("base_link = \"base_link\"\ntip_link = \"nope\"\n", "nope"),
            ("base_link = \"base_link\"\ntip_link = \"tool0\"\nfoo = 1\n", "foo"),
            (
                "base_link = \"base_link\"\ntip_link = \"tool0\"\n[limits]\nmax_jerk = [1, 1, 1, 1, -1, 1]\n",
                "max_jerk",
            ),
            (
                "base_link = \"base_link\"\ntip_link = \"tool0\"\n[[links]]\nlink = \"link_9\"\nshapes = []\n",
                "link_9",
            ),
            (
                "base_link = \"base_link\"\ntip_link = \"tool0\"\n[[links]]\nlink = \"link_1\"\n[[links.shapes]]\ntype = \"cuboid\"\n",
                "half_extents",
            ),
            (
                "base_link = \"base_link\"\ntip_link = \"link_3\"\n",
                "moving joints",
            ),
        ];
        for (toml, needle) in cases {
            let e = Robot::from_strs(AGILUS_URDF, "a.urdf", toml, "a.toml").unwrap_err();
            assert!(e.to_string().contains(needle), "{e}");
        }
    }
}

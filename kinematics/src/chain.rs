//! Serial kinematic chains loaded from URDF: forward kinematics to every frame and the geometric
//! Jacobian.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Matrix6xX, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::trig::sin_cos;
use crate::KinematicsError;

/// The kind of motion a joint of a [`Chain`] allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` or `continuous`) [rad].
    Revolute,
    /// Translation along the axis (URDF `prismatic`) [m].
    Prismatic,
    /// No motion (URDF `fixed`); it still makes a frame.
    Fixed,
}

/// How a joint axis is stored, for fast forward kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
enum AxisKind {
    /// Along ±x, ±y or ±z: index 0..3 and sign.
    Principal(usize, f64),
    /// Any other unit axis.
    General,
}

/// One joint of a chain (fixed ones included) with its fixed origin transform.
#[derive(Debug, Clone)]
pub struct ChainJoint {
    /// The URDF joint name.
    pub name: String,
    /// The child link (the frame this joint makes).
    pub child: String,
    /// The kind of joint.
    pub kind: JointKind,
    /// The origin of the joint in the parent link frame.
    pub origin: Isometry3<f64>,
    /// The unit axis in the joint frame.
    pub axis: Vector3<f64>,
    origin_p: Vector3<f64>,
    /// The single non-zero component of `origin_p` (index, value), or `None`.
    origin_p_axis: Option<(usize, f64)>,
    origin_p_zero: bool,
    origin_r: Matrix3<f64>,
    origin_r_identity: bool,
    axis_kind: AxisKind,
}

/// A serial chain of joints from a base link to a tip link, loaded from URDF.
///
/// Joint values are in the URDF's convention (radians for revolute joints, metres for prismatic
/// ones), in chain order, fixed joints left out.
///
/// # Example
/// ```
/// let urdf = r#"<robot name="r">
///   <link name="a"/><link name="b"/>
///   <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
///     <origin xyz="0 0 1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="0"/>
///   </joint></robot>"#;
/// let chain = kinematics::Chain::from_urdf_str(urdf, "a", "b").unwrap();
/// assert_eq!(chain.dof(), 1);
/// assert!((chain.forward(&[0.3]).translation.z - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct Chain {
    joints: Vec<ChainJoint>,
    joint_names: Vec<String>,
    /// Per moving joint: the sign applied to q before the sine and cosine (−1 for axes along
    /// −x, −y, −z, whose rotation is applied about the positive axis).
    angle_sign: Vec<f64>,
    frame_names: Vec<String>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
}

fn finite3(joint: &str, field: &'static str, v: [f64; 3]) -> Result<(), KinematicsError> {
    for x in v {
        if !x.is_finite() {
            return Err(KinematicsError::NonFiniteUrdfValue {
                joint: joint.to_string(),
                field,
                value: x,
            });
        }
    }
    Ok(())
}

/// Rotation of URDF roll-pitch-yaw (fixed axes x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll)).
fn rpy_rotation(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

impl Chain {
    /// Loads the chain from `base_link` to `tip_link` out of a URDF text.
    ///
    /// # Errors
    /// [`KinematicsError::MalformedUrdf`] when the text does not parse,
    /// [`KinematicsError::UnknownLink`] when a link is not in the URDF,
    /// [`KinematicsError::Loop`] when a link has several parents,
    /// [`KinematicsError::NotSerial`] when the tip is not below the base,
    /// [`KinematicsError::MimicJoint`] / [`KinematicsError::UnsupportedJoint`] for joints of the
    /// chain that a serial chain cannot hold, and errors for invalid numbers.
    /// Branches of the URDF tree off the path from base to tip are ignored.
    pub fn from_urdf_str(
        xml: &str,
        base_link: &str,
        tip_link: &str,
    ) -> Result<Chain, KinematicsError> {
        Self::from_urdf_named(xml, None, base_link, tip_link)
    }

    /// Loads the chain from `base_link` to `tip_link` out of a URDF file.
    ///
    /// # Errors
    /// As [`Chain::from_urdf_str`], plus [`KinematicsError::MalformedUrdf`] when the file cannot be
    /// read.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base_link: &str,
        tip_link: &str,
    ) -> Result<Chain, KinematicsError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|e| KinematicsError::MalformedUrdf {
            source_name: Some(path.display().to_string()),
            message: format!("cannot read the file: {e}"),
        })?;
        Self::from_urdf_named(&xml, Some(path.display().to_string()), base_link, tip_link)
    }

    fn from_urdf_named(
        xml: &str,
        source_name: Option<String>,
        base_link: &str,
        tip_link: &str,
    ) -> Result<Chain, KinematicsError> {
        let robot = urdf_rs::read_from_string(xml).map_err(|e| KinematicsError::MalformedUrdf {
            source_name: source_name.clone(),
            message: e.to_string(),
        })?;
        let links: BTreeMap<&str, ()> = robot.links.iter().map(|l| (l.name.as_str(), ())).collect();
        let known = || {
            robot
                .links
                .iter()
                .map(|l| l.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        for link in [base_link, tip_link] {
            if !links.contains_key(link) {
                return Err(KinematicsError::UnknownLink {
                    link: link.to_string(),
                    known: known(),
                });
            }
        }
        // Parent joint of every link; refuse loops.
        let mut parent_of: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for (i, j) in robot.joints.iter().enumerate() {
            for link in [&j.parent.link, &j.child.link] {
                if !links.contains_key(link.as_str()) {
                    return Err(KinematicsError::DanglingJoint {
                        joint: j.name.clone(),
                        link: link.clone(),
                    });
                }
            }
            parent_of.entry(j.child.link.as_str()).or_default().push(i);
        }
        for (link, js) in &parent_of {
            if js.len() > 1 {
                return Err(KinematicsError::Loop {
                    link: link.to_string(),
                    parents: js.len(),
                    joints: js
                        .iter()
                        .map(|&i| robot.joints[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
        }
        // Walk up from the tip to the base.
        let mut path = Vec::new();
        let mut link = tip_link;
        let mut steps = 0;
        while link != base_link {
            let Some(js) = parent_of.get(link) else {
                return Err(KinematicsError::NotSerial {
                    base: base_link.to_string(),
                    tip: tip_link.to_string(),
                });
            };
            let j = js[0];
            path.push(j);
            link = robot.joints[j].parent.link.as_str();
            steps += 1;
            if steps > robot.joints.len() {
                // A cycle through parents: only possible without a root.
                return Err(KinematicsError::Loop {
                    link: link.to_string(),
                    parents: 1,
                    joints: robot.joints[j].name.clone(),
                });
            }
        }
        path.reverse();

        let mut joints = Vec::with_capacity(path.len());
        let mut joint_names = Vec::new();
        let mut angle_sign = Vec::new();
        let mut frame_names = vec![base_link.to_string()];
        let (mut lower, mut upper, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
        for &i in &path {
            let j = &robot.joints[i];
            if let Some(m) = &j.mimic {
                return Err(KinematicsError::MimicJoint {
                    joint: j.name.clone(),
                    mimicked: m.joint.clone(),
                });
            }
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    JointKind::Revolute
                }
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                ref other => {
                    return Err(KinematicsError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    })
                }
            };
            finite3(&j.name, "origin xyz", j.origin.xyz.0)?;
            finite3(&j.name, "origin rpy", j.origin.rpy.0)?;
            let rot = rpy_rotation(j.origin.rpy.0);
            let origin =
                Isometry3::from_parts(Translation3::from(Vector3::from(j.origin.xyz.0)), rot);
            let mut axis = Vector3::from(j.axis.xyz.0);
            let mut axis_kind = AxisKind::General;
            if kind != JointKind::Fixed {
                let n = axis.norm();
                if !n.is_finite() || n < 1e-12 {
                    return Err(KinematicsError::InvalidAxis {
                        joint: j.name.clone(),
                        axis: j.axis.xyz.0,
                    });
                }
                axis /= n;
                for k in 0..3 {
                    if (axis[k].abs() - 1.0).abs() < 1e-15 {
                        let sign = axis[k].signum();
                        axis = Vector3::zeros();
                        axis[k] = sign;
                        axis_kind = AxisKind::Principal(k, sign);
                        break;
                    }
                }
                let continuous = j.joint_type == urdf_rs::JointType::Continuous;
                let (lo, hi) = if continuous {
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else {
                    (j.limit.lower, j.limit.upper)
                };
                if lo.is_nan() || hi.is_nan() {
                    return Err(KinematicsError::NonFiniteUrdfValue {
                        joint: j.name.clone(),
                        field: "limit",
                        value: f64::NAN,
                    });
                }
                if lo > hi {
                    return Err(KinematicsError::InvertedLimits {
                        joint: j.name.clone(),
                        lower: lo,
                        upper: hi,
                    });
                }
                joint_names.push(j.name.clone());
                angle_sign.push(match axis_kind {
                    AxisKind::Principal(_, sign) => sign,
                    AxisKind::General => 1.0,
                });
                lower.push(lo);
                upper.push(hi);
                velocity.push(if j.limit.velocity.is_nan() {
                    f64::INFINITY
                } else {
                    j.limit.velocity
                });
            }
            let origin_r = *rot.to_rotation_matrix().matrix();
            let origin_r_identity = j.origin.rpy.0 == [0.0; 3];
            frame_names.push(j.child.link.clone());
            joints.push(ChainJoint {
                name: j.name.clone(),
                child: j.child.link.clone(),
                kind,
                origin,
                axis,
                origin_p: Vector3::from(j.origin.xyz.0),
                origin_p_axis: {
                    let v = j.origin.xyz.0;
                    let nz: Vec<usize> = (0..3).filter(|&k| v[k] != 0.0).collect();
                    (nz.len() == 1).then(|| (nz[0], v[nz[0]]))
                },
                origin_p_zero: j.origin.xyz.0 == [0.0; 3],
                origin_r,
                origin_r_identity,
                axis_kind,
            });
        }
        Ok(Chain {
            joints,
            joint_names,
            angle_sign,
            frame_names,
            lower,
            upper,
            velocity,
        })
    }

    /// The number of moving joints.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// The names of the moving joints, in chain order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The names of the frames [`Chain::frames`] gives: the base link, then the child link of each
    /// joint (fixed ones included).
    pub fn frame_names(&self) -> &[String] {
        &self.frame_names
    }

    /// Every joint of the chain, fixed ones included, in order.
    pub fn joints(&self) -> &[ChainJoint] {
        &self.joints
    }

    /// The index into [`Chain::frames`] of the frame named `link`, if it is on the chain.
    pub fn frame_index(&self, link: &str) -> Option<usize> {
        self.frame_names.iter().position(|n| n == link)
    }

    /// Lower position limits [rad or m] (−∞ for continuous joints).
    pub fn lower_limits(&self) -> &[f64] {
        &self.lower
    }

    /// Upper position limits [rad or m] (+∞ for continuous joints).
    pub fn upper_limits(&self) -> &[f64] {
        &self.upper
    }

    /// Velocity limits [rad/s or m/s] from the URDF.
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity
    }

    /// Checks that `q` has one finite value per joint.
    ///
    /// # Errors
    /// [`KinematicsError::WrongDof`] or [`KinematicsError::NonFiniteJoint`].
    pub fn check_finite(&self, q: &[f64]) -> Result<(), KinematicsError> {
        if q.len() != self.dof() {
            return Err(KinematicsError::WrongDof {
                expected: self.dof(),
                got: q.len(),
            });
        }
        for (i, &v) in q.iter().enumerate() {
            if !v.is_finite() {
                return Err(KinematicsError::NonFiniteJoint {
                    index: i,
                    joint: self.joint_names[i].clone(),
                    value: v,
                });
            }
        }
        Ok(())
    }

    /// Checks that `q` has one finite value per joint, each within its limits.
    ///
    /// # Errors
    /// As [`Chain::check_finite`], plus [`KinematicsError::OutsideLimits`].
    pub fn check_joints(&self, q: &[f64]) -> Result<(), KinematicsError> {
        self.check_finite(q)?;
        for (i, &v) in q.iter().enumerate() {
            if v < self.lower[i] || v > self.upper[i] {
                return Err(KinematicsError::OutsideLimits {
                    index: i,
                    joint: self.joint_names[i].clone(),
                    value: v,
                    lower: self.lower[i],
                    upper: self.upper[i],
                });
            }
        }
        Ok(())
    }

    /// Applies joint `j` with value `q` (ignored for fixed joints) to the frame (r, p); `sc` is
    /// the sine and cosine of the rotation angle of a revolute joint (see [`Chain::trig`]).
    #[inline(always)]
    fn step(j: &ChainJoint, q: f64, sc: (f64, f64), r: &mut Matrix3<f64>, p: &mut Vector3<f64>) {
        if let Some((k, v)) = j.origin_p_axis {
            *p += r.column(k) * v;
        } else if !j.origin_p_zero {
            *p += *r * j.origin_p;
        }
        if !j.origin_r_identity {
            *r *= j.origin_r;
        }
        match j.kind {
            JointKind::Fixed => {}
            JointKind::Prismatic => *p += *r * (j.axis * q),
            JointKind::Revolute => {
                let (s, c) = sc;
                match j.axis_kind {
                    AxisKind::Principal(k, _) => {
                        let (a, b) = match k {
                            0 => (1, 2),
                            1 => (2, 0),
                            _ => (0, 1),
                        };
                        let ca = r.column(a).into_owned();
                        let cb = r.column(b).into_owned();
                        r.set_column(a, &(ca * c + cb * s));
                        r.set_column(b, &(cb * c - ca * s));
                    }
                    AxisKind::General => {
                        // Rodrigues: c I + (1 − c) a aᵀ + s [a]×.
                        let a = j.axis;
                        let rot = Matrix3::identity() * c
                            + a * a.transpose() * (1.0 - c)
                            + a.cross_matrix() * s;
                        *r *= rot;
                    }
                }
            }
        }
    }

    /// Sine and cosine of the rotation angle of every moving joint (for prismatic ones unused),
    /// computed in one pass so that the processor overlaps them.
    #[inline(always)]
    fn trig(&self, q: &[f64], out: &mut [(f64, f64)]) {
        for (k, (o, v)) in out.iter_mut().zip(q).enumerate() {
            *o = sin_cos(self.angle_sign[k] * v);
        }
    }

    /// Runs `f` with the sines and cosines of `q` in a buffer on the stack when the chain is small.
    #[inline(always)]
    fn with_trig<R>(&self, q: &[f64], f: impl FnOnce(&[(f64, f64)]) -> R) -> R {
        const SMALL: usize = 12;
        if q.len() <= SMALL {
            let mut buf = [(0.0, 1.0); SMALL];
            self.trig(q, &mut buf[..q.len()]);
            f(&buf[..q.len()])
        } else {
            let mut buf = vec![(0.0, 1.0); q.len()];
            self.trig(q, &mut buf);
            f(&buf)
        }
    }

    fn to_isometry(r: &Matrix3<f64>, p: &Vector3<f64>) -> Isometry3<f64> {
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
        Isometry3::from_parts(Translation3::from(*p), q)
    }

    /// The pose of the tip frame in the base frame for joint values `q`.
    ///
    /// # Panics
    /// When `q.len() != self.dof()` (a programming error; check user input with
    /// [`Chain::check_finite`] or use [`Chain::try_forward`]).
    pub fn forward(&self, q: &[f64]) -> Isometry3<f64> {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        self.with_trig(q, |sc| {
            let (r, p) = self.walk(q, sc, |_, _| {});
            Self::to_isometry(&r, &p)
        })
    }

    /// Composes the joints from the base to the tip with the joint values `q` and their sines and
    /// cosines `sc`, calling `visit` with the rotation and position after every joint; returns
    /// the tip's.
    #[inline(always)]
    fn walk(
        &self,
        q: &[f64],
        sc: &[(f64, f64)],
        mut visit: impl FnMut(&Matrix3<f64>, &Vector3<f64>),
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        let mut k = 0;
        for j in &self.joints {
            if j.kind == JointKind::Fixed {
                Self::step(j, 0.0, (0.0, 1.0), &mut r, &mut p);
            } else {
                Self::step(j, q[k], sc[k], &mut r, &mut p);
                k += 1;
            }
            visit(&r, &p);
        }
        (r, p)
    }

    /// As [`Chain::forward`], but checks the length and finiteness of `q` first.
    ///
    /// # Errors
    /// [`KinematicsError::WrongDof`] or [`KinematicsError::NonFiniteJoint`].
    pub fn try_forward(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        self.check_finite(q)?;
        Ok(self.forward(q))
    }

    /// Writes the pose of every frame in the base frame into `out` (cleared first), in the order
    /// of [`Chain::frame_names`]: the base link (identity), then the child link of each joint.
    ///
    /// # Panics
    /// When `q.len() != self.dof()`.
    pub fn frames(&self, q: &[f64], out: &mut Vec<Isometry3<f64>>) {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        out.clear();
        out.push(Isometry3::identity());
        self.with_trig(q, |sc| {
            self.walk(q, sc, |r, p| out.push(Self::to_isometry(r, p)));
        })
    }

    /// The geometric Jacobian of the tip frame in the base frame: 6 × dof, rows
    /// [linear velocity; angular velocity], so that `[v; ω] = J q̇`.
    ///
    /// # Panics
    /// When `q.len() != self.dof()`.
    pub fn jacobian(&self, q: &[f64]) -> Matrix6xX<f64> {
        let mut jac = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, &mut jac);
        jac
    }

    /// As [`Chain::jacobian`], writing into `jac` (resized if needed), and returning the tip pose.
    ///
    /// # Panics
    /// When `q.len() != self.dof()`.
    pub fn jacobian_into(&self, q: &[f64], jac: &mut Matrix6xX<f64>) -> Isometry3<f64> {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        if jac.ncols() != self.dof() {
            *jac = Matrix6xX::zeros(self.dof());
        }
        self.with_trig(q, |sc| {
            let mut r = Matrix3::identity();
            let mut p = Vector3::zeros();
            let mut k = 0;
            for j in &self.joints {
                if j.kind == JointKind::Fixed {
                    Self::step(j, 0.0, (0.0, 1.0), &mut r, &mut p);
                    continue;
                }
                // Axis and origin in the base frame, after the fixed origin transform.
                let mut r0 = r;
                let p0 = p + r * j.origin_p;
                if !j.origin_r_identity {
                    r0 *= j.origin_r;
                }
                let z = r0 * j.axis;
                // The linear part needs the tip: store the point for now.
                if j.kind == JointKind::Prismatic {
                    jac.fixed_view_mut::<3, 1>(0, k).copy_from(&z);
                    jac.fixed_view_mut::<3, 1>(3, k).fill(0.0);
                } else {
                    jac.fixed_view_mut::<3, 1>(0, k).copy_from(&p0);
                    jac.fixed_view_mut::<3, 1>(3, k).copy_from(&z);
                }
                Self::step(j, q[k], sc[k], &mut r, &mut p);
                k += 1;
            }
            let mut k = 0;
            for j in &self.joints {
                match j.kind {
                    JointKind::Fixed => continue,
                    JointKind::Prismatic => {}
                    JointKind::Revolute => {
                        let p0: Vector3<f64> = jac.fixed_view::<3, 1>(0, k).into_owned();
                        let z: Vector3<f64> = jac.fixed_view::<3, 1>(3, k).into_owned();
                        jac.fixed_view_mut::<3, 1>(0, k)
                            .copy_from(&z.cross(&(p - p0)));
                    }
                }
                k += 1;
            }
            Self::to_isometry(&r, &p)
        })
    }
}

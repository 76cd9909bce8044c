//! Serial kinematic chains loaded from URDF: forward kinematics to every frame and the geometric
//! Jacobian.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix6xX, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::trig::{sin_cos, sin_cos2};
use crate::KinematicsError;

/// The kind of motion a joint of a [`Chain`] allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation about the axis (URDF `revolute` or `continuous`) \[rad\].
    Revolute,
    /// Translation along the axis (URDF `prismatic`) \[m\].
    Prismatic,
    /// No motion (URDF `fixed`); it still makes a frame.
    Fixed,
}

/// One step of the compiled forward kinematics: the joints of a chain become a short program
/// over a rotation (a unit quaternion) and a position, each step specialised to its joint (a
/// shift along one axis, a turn about a principal axis with one half-angle sine and cosine), so
/// that no rotation matrix is formed and none is converted to a quaternion at the end.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    /// p += v · (column k of R): an origin along one axis of the parent frame.
    Shift(usize, f64),
    /// p += R · v: any other origin.
    Translate(Vector3<f64>),
    /// R ← R · Q: a fixed origin rotation.
    Rotate(Quaternion<f64>),
    /// R ← R · rot(e_k, ±q) of the next moving joint (the sign is in the joint's angle sign).
    Turn(usize),
    /// R ← R · rot(axis, q) of the next moving joint, any unit axis.
    TurnGeneral(Vector3<f64>),
    /// p += R · axis · q of the next moving joint (prismatic).
    Slide(Vector3<f64>),
    /// The end of a joint: its child frame is complete.
    Frame,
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
    /// The compiled forward kinematics (see [`Op`]).
    ops: Vec<Op>,
    joint_names: Vec<String>,
    /// Per moving joint: the factor applied to q before the sine and cosine: ½ for the
    /// half-angle of the quaternion, negative for axes along −x, −y, −z (whose rotation is
    /// applied about the positive axis).
    angle_sign: Vec<f64>,
    frame_names: Vec<String>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
}

/// Rotation of URDF roll-pitch-yaw (fixed axes x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll)).
fn rpy_rotation(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// The indices of the URDF joints from `base_link` down to `tip_link`, in that order; refuses
/// unknown links, dangling joints, links with several parents, cycles, and a tip not below the
/// base.
fn serial_path(
    robot: &urdf_rs::Robot,
    base_link: &str,
    tip_link: &str,
) -> Result<Vec<usize>, KinematicsError> {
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
    crate::urdf_checks::no_cycles(robot)?;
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
    Ok(path)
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
        crate::urdf_checks::unique_names(&robot)?;
        let path = serial_path(&robot, base_link, tip_link)?;
        let mut chain = Chain {
            joints: Vec::with_capacity(path.len()),
            ops: Vec::new(),
            joint_names: Vec::new(),
            angle_sign: Vec::new(),
            frame_names: vec![base_link.to_string()],
            lower: Vec::new(),
            upper: Vec::new(),
            velocity: Vec::new(),
        };
        for &i in &path {
            chain.push_joint(&robot.joints[i])?;
        }
        Ok(chain)
    }

    /// Appends URDF joint `j` (the next one from the base) to the chain: its kind, origin,
    /// axis and limits checked, its forward-kinematics ops compiled.
    fn push_joint(&mut self, j: &urdf_rs::Joint) -> Result<(), KinematicsError> {
        if let Some(m) = &j.mimic {
            return Err(KinematicsError::MimicJoint {
                joint: j.name.clone(),
                mimicked: m.joint.clone(),
            });
        }
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(KinematicsError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                })
            }
        };
        crate::urdf_checks::origin_in_range(j)?;
        let rot = rpy_rotation(j.origin.rpy.0);
        let origin = Isometry3::from_parts(Translation3::from(Vector3::from(j.origin.xyz.0)), rot);
        let (axis, principal) = match kind {
            JointKind::Fixed => (Vector3::from(j.axis.xyz.0), None),
            _ => self.push_moving(j, kind)?,
        };
        let v = j.origin.xyz.0;
        let nonzero: Vec<usize> = (0..3).filter(|&k| v[k] != 0.0).collect();
        match nonzero[..] {
            [] => {}
            [k] => self.ops.push(Op::Shift(k, v[k])),
            _ => self.ops.push(Op::Translate(Vector3::from(v))),
        }
        if j.origin.rpy.0 != [0.0; 3] {
            self.ops.push(Op::Rotate(rot.into_inner()));
        }
        match (kind, principal) {
            (JointKind::Fixed, _) => {}
            (JointKind::Prismatic, _) => self.ops.push(Op::Slide(axis)),
            (JointKind::Revolute, Some((k, _))) => self.ops.push(Op::Turn(k)),
            (JointKind::Revolute, None) => self.ops.push(Op::TurnGeneral(axis)),
        }
        self.ops.push(Op::Frame);
        self.frame_names.push(j.child.link.clone());
        self.joints.push(ChainJoint {
            name: j.name.clone(),
            child: j.child.link.clone(),
            kind,
            origin,
            axis,
        });
        Ok(())
    }

    /// Records moving joint `j`'s name, angle sign and limits; returns its unit axis and, for
    /// an axis along ±x, ±y or ±z, which one and its sign.
    #[allow(clippy::type_complexity)]
    fn push_moving(
        &mut self,
        j: &urdf_rs::Joint,
        kind: JointKind,
    ) -> Result<(Vector3<f64>, Option<(usize, f64)>), KinematicsError> {
        let mut axis = Vector3::from(j.axis.xyz.0);
        let mut principal = None;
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
                principal = Some((k, sign));
                break;
            }
        }
        let continuous = j.joint_type == urdf_rs::JointType::Continuous;
        if !continuous {
            crate::urdf_checks::limit_in_range(j, kind == JointKind::Prismatic)?;
        }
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
        if lo >= hi {
            return Err(KinematicsError::InvertedLimits {
                joint: j.name.clone(),
                lower: lo,
                upper: hi,
            });
        }
        self.joint_names.push(j.name.clone());
        self.angle_sign.push(match (kind, principal) {
            (JointKind::Prismatic, _) => 1.0,
            (_, Some((_, sign))) => 0.5 * sign,
            (_, None) => 0.5,
        });
        self.lower.push(lo);
        self.upper.push(hi);
        self.velocity.push(
            if continuous && j.limit.velocity.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
            {
                // A continuous joint's tag may be missing: no URDF speed (the sidecar gives
                // one or the robot is refused).
                f64::INFINITY
            } else {
                j.limit.velocity
            },
        );
        Ok((axis, principal))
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

    /// Sine and cosine of the scaled value of every moving joint (the half-angle of a revolute
    /// joint; unused for prismatic ones), computed in one pass so that the processor overlaps
    /// them.
    #[inline(always)]
    fn trig(&self, q: &[f64], out: &mut [(f64, f64)]) {
        let f = &self.angle_sign;
        let mut k = 0;
        while k + 1 < out.len() {
            let [a, b] = sin_cos2(f[k] * q[k], f[k + 1] * q[k + 1]);
            out[k] = a;
            out[k + 1] = b;
            k += 2;
        }
        if k < out.len() {
            out[k] = sin_cos(f[k] * q[k]);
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

    fn to_isometry(r: &Quaternion<f64>, p: &Vector3<f64>) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(*p), UnitQuaternion::new_unchecked(*r))
    }

    /// The pose of the tip frame in the base frame for joint values `q`.
    ///
    /// Runs the chain's compiled program (see the type `Op` in the source): per joint one
    /// sine and cosine of the half-angle, a quaternion product specialised to the axis and a
    /// shift along the origin's axis, with no rotation matrix and no matrix-to-quaternion
    /// conversion.
    ///
    /// # Panics
    /// When `q.len() != self.dof()` (a programming error; check user input with
    /// [`Chain::check_finite`] or use [`Chain::try_forward`]).
    pub fn forward(&self, q: &[f64]) -> Isometry3<f64> {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        self.with_trig(q, |sc| {
            let (r, p) = self.walk(q, sc, |_, _, _| {});
            Self::to_isometry(&r, &p)
        })
    }

    /// Runs the compiled program with the joint values `q` and the sines and cosines `sc` of
    /// their scaled values, calling `visit` with the index of the joint, the rotation and the
    /// position after every joint; returns the tip's.
    #[inline(always)]
    fn walk(
        &self,
        q: &[f64],
        sc: &[(f64, f64)],
        mut visit: impl FnMut(usize, &Quaternion<f64>, &Vector3<f64>),
    ) -> (Quaternion<f64>, Vector3<f64>) {
        // The rotation as a unit quaternion (w; x, y, z).
        let (mut w, mut x, mut y, mut z) = (1.0, 0.0, 0.0, 0.0);
        let mut p = Vector3::zeros();
        let mut k = 0;
        let mut joint = 0;
        for op in &self.ops {
            match *op {
                Op::Shift(axis, v) => {
                    // v times column `axis` of the rotation matrix of the quaternion.
                    let v2 = v + v;
                    match axis {
                        0 => {
                            p.x += v - v2 * (y * y + z * z);
                            p.y += v2 * (x * y + w * z);
                            p.z += v2 * (x * z - w * y);
                        }
                        1 => {
                            p.x += v2 * (x * y - w * z);
                            p.y += v - v2 * (x * x + z * z);
                            p.z += v2 * (y * z + w * x);
                        }
                        _ => {
                            p.x += v2 * (x * z + w * y);
                            p.y += v2 * (y * z - w * x);
                            p.z += v - v2 * (x * x + y * y);
                        }
                    }
                }
                Op::Translate(v) => p += rotate(w, x, y, z, &v),
                Op::Rotate(r) => {
                    (w, x, y, z) = (
                        w * r.w - x * r.i - y * r.j - z * r.k,
                        w * r.i + x * r.w + y * r.k - z * r.j,
                        w * r.j - x * r.k + y * r.w + z * r.i,
                        w * r.k + x * r.j - y * r.i + z * r.w,
                    );
                }
                Op::Turn(axis) => {
                    // Right product with (cos h; sin h e_axis).
                    let (s, c) = sc[k];
                    k += 1;
                    (w, x, y, z) = match axis {
                        0 => (c * w - s * x, c * x + s * w, c * y + s * z, c * z - s * y),
                        1 => (c * w - s * y, c * x - s * z, c * y + s * w, c * z + s * x),
                        _ => (c * w - s * z, c * x + s * y, c * y - s * x, c * z + s * w),
                    };
                }
                Op::TurnGeneral(a) => {
                    let (s, c) = sc[k];
                    k += 1;
                    let (ax, ay, az) = (s * a.x, s * a.y, s * a.z);
                    (w, x, y, z) = (
                        w * c - x * ax - y * ay - z * az,
                        w * ax + x * c + y * az - z * ay,
                        w * ay - x * az + y * c + z * ax,
                        w * az + x * ay - y * ax + z * c,
                    );
                }
                Op::Slide(a) => {
                    p += rotate(w, x, y, z, &(a * q[k]));
                    k += 1;
                }
                Op::Frame => {
                    visit(joint, &Quaternion::new(w, x, y, z), &p);
                    joint += 1;
                }
            }
        }
        (Quaternion::new(w, x, y, z), p)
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
            self.walk(q, sc, |_, r, p| out.push(Self::to_isometry(r, p)));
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
            let mut k = 0;
            // The frame after a joint has the joint's axis (a turn about an axis keeps it) and,
            // for a revolute joint, its origin: store axis and origin, the tip comes last.
            let (r, p) = self.walk(q, sc, |joint, r, p| {
                let j = &self.joints[joint];
                if j.kind == JointKind::Fixed {
                    return;
                }
                let z = rotate(r.w, r.i, r.j, r.k, &j.axis);
                if j.kind == JointKind::Prismatic {
                    jac.fixed_view_mut::<3, 1>(0, k).copy_from(&z);
                    jac.fixed_view_mut::<3, 1>(3, k).fill(0.0);
                } else {
                    jac.fixed_view_mut::<3, 1>(0, k).copy_from(p);
                    jac.fixed_view_mut::<3, 1>(3, k).copy_from(&z);
                }
                k += 1;
            });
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

/// The vector `v` rotated by the unit quaternion (w; x, y, z): v + 2w (u × v) + 2 u × (u × v).
#[inline(always)]
fn rotate(w: f64, x: f64, y: f64, z: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let u = Vector3::new(x, y, z);
    let t = u.cross(v) * 2.0;
    v + t * w + u.cross(&t)
}

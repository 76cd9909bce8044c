//! Analytic inverse kinematics of ortho-parallel 6R arms with a spherical wrist (OPW: Brandstötter,
//! Angerer and Hofbaur, "An analytical solution of the inverse kinematics problem of industrial
//! serial manipulators with an ortho-parallel basis and a spherical wrist", 2014).
//!
//! Every branch is returned (up to 8: front/back, elbow up/down, wrist flip), plus the copies of
//! each joint shifted by ±2π that stay within the limits (for the Agilus: A4 and A6). Each solution
//! is checked by forward kinematics and carries KUKA's Status and Turn.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::trig::{atan2, sin_cos, sin_cos2};
use crate::{Joints, KinematicsError};

/// OPW parameters of a robot, with its joint limits.
///
/// The joint values are `q[i] = (θ[i] + offsets[i]) · sign_corrections[i]` where θ are the
/// angles of the OPW model. Lengths \[m\], angles \[rad\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Opw {
    /// Offset along x from the A1 axis to the A2 axis \[m\].
    pub a1: f64,
    /// Offset from the A3 axis to the forearm line (A4 axis) \[m\].
    pub a2: f64,
    /// Lateral offset (along y) of the arm plane \[m\].
    pub b: f64,
    /// Height of the A2 axis above the base \[m\].
    pub c1: f64,
    /// Length of the lower arm, A2 to A3 \[m\].
    pub c2: f64,
    /// Length of the forearm, A3 to the wrist centre \[m\].
    pub c3: f64,
    /// Wrist centre to the output frame (tool0) \[m\].
    pub c4: f64,
    /// Offsets θ → joint \[rad\].
    pub offsets: Joints,
    /// Sign corrections θ → joint (each +1 or −1).
    pub sign_corrections: [i8; 6],
    /// Lower joint limits \[rad\] (−∞ when not given).
    #[serde(default = "unbounded_lower")]
    pub lower: Joints,
    /// Upper joint limits \[rad\] (+∞ when not given).
    #[serde(default = "unbounded_upper")]
    pub upper: Joints,
}

fn unbounded_lower() -> Joints {
    [f64::NEG_INFINITY; 6]
}

fn unbounded_upper() -> Joints {
    [f64::INFINITY; 6]
}

pub use crate::solutions::{
    joint_distance, IkSolution, IkSolutions, Singularities, Unreachable, SINGULARITY_TOLERANCE,
};

/// Wraps an angle into (−π, π].
#[inline]
fn wrap(a: f64) -> f64 {
    let mut a = a;
    if a.abs() < 1e5 {
        // The nearest multiple of 2π without a libm call or a loop: adding 1.5 · 2⁵² rounds to
        // an integer.
        const SHIFTER: f64 = 6_755_399_441_055_744.0;
        let n = (a * (0.5 / PI) + SHIFTER) - SHIFTER;
        a -= n * (2.0 * PI);
    } else {
        // NaN and ±∞ become NaN here, and leave the loops below at once.
        a %= 2.0 * PI;
    }
    while a > PI {
        a -= 2.0 * PI;
    }
    while a <= -PI {
        a += 2.0 * PI;
    }
    // Rounding leaves ±1e-16 where the exact value is 0: snap it, so that Turn is stable.
    if a.abs() < 1e-13 {
        0.0
    } else {
        a
    }
}

/// acos(c) for −1 ≤ c ≤ 1 as atan2(√((1 − c)(1 + c)), c): the factors are exact near ±1
/// (Sterbenz), so the result keeps the accuracy of [`atan2`].
#[inline]
fn acos(c: f64) -> f64 {
    atan2(((1.0 - c) * (1.0 + c)).sqrt(), c)
}

/// Largest |cos| argument beyond 1 that is clamped rather than called unreachable.
const ACOS_SLACK: f64 = 1e-10;
/// FK-check threshold: a branch whose forward kinematics misses by more is dropped.
const FK_CHECK: f64 = 1e-6;

/// The arm's candidates for one wrist centre ([`Opw::arms`]).
struct Arms {
    /// θ1 for the front and the back branch.
    theta1: [f64; 2],
    /// The wrist centre is on the A1 axis.
    shoulder: bool,
    /// A3 with the arm stretched, for Status bit 1.
    phi3: f64,
    /// Candidate (θ1, θ2, θ3, branch bits, elbow singular).
    arms: [(f64, f64, f64, u8, bool); 4],
    /// How many of `arms` hold.
    n_arms: usize,
    /// When none: how far the wrist centre is out of reach \[m\].
    best_miss: f64,
}

/// The wrist of one arm candidate ([`Opw::wrist`]).
struct Wrist {
    t4: f64,
    t5: f64,
    t6: f64,
    /// θ5 is near 0.
    wrist: bool,
    /// The wrist centre is behind A1.
    overhead: bool,
    /// Position error of the forward kinematics \[m\].
    error_m: f64,
    /// Rotation error of the forward kinematics \[rad\].
    error_rad: f64,
}

impl Opw {
    /// The OPW parameters of the KUKA KR 6 R900 sixx (Agilus), output frame tool0, with its
    /// joint limits.
    pub fn kuka_kr6_r900_sixx() -> Opw {
        let d = f64::to_radians;
        Opw {
            a1: 0.025,
            a2: -0.035,
            b: 0.0,
            c1: 0.400,
            c2: 0.455,
            c3: 0.420,
            c4: 0.080,
            offsets: [0.0, -PI / 2.0, 0.0, 0.0, 0.0, 0.0],
            sign_corrections: [-1, 1, 1, -1, 1, -1],
            lower: [
                d(-170.0),
                d(-190.0),
                d(-120.0),
                d(-185.0),
                d(-120.0),
                d(-350.0),
            ],
            upper: [d(170.0), d(45.0), d(156.0), d(185.0), d(120.0), d(350.0)],
        }
    }

    /// Checks the parameters: finite, c2 and c3 positive, signs ±1, lower ≤ upper.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidOption`] naming the field.
    pub fn validate(&self) -> Result<(), KinematicsError> {
        let lengths = [
            ("a1", self.a1),
            ("a2", self.a2),
            ("b", self.b),
            ("c1", self.c1),
            ("c2", self.c2),
            ("c3", self.c3),
            ("c4", self.c4),
        ];
        for (name, v) in lengths {
            if !v.is_finite() {
                return Err(KinematicsError::InvalidOption {
                    field: name,
                    value: v,
                    expected: "a finite length [m]",
                });
            }
        }
        if self.c2 <= 0.0 || (self.a2 * self.a2 + self.c3 * self.c3) <= 0.0 {
            return Err(KinematicsError::InvalidOption {
                field: "c2",
                value: self.c2,
                expected: "positive arm lengths",
            });
        }
        for i in 0..6 {
            if !self.offsets[i].is_finite() {
                return Err(KinematicsError::InvalidOption {
                    field: "offsets",
                    value: self.offsets[i],
                    expected: "finite angles [rad]",
                });
            }
            if self.sign_corrections[i].abs() != 1 {
                return Err(KinematicsError::InvalidOption {
                    field: "sign_corrections",
                    value: self.sign_corrections[i] as f64,
                    expected: "+1 or -1",
                });
            }
            if self.lower[i].is_nan() || self.upper[i].is_nan() || self.lower[i] > self.upper[i] {
                return Err(KinematicsError::InvalidOption {
                    field: "limits",
                    value: self.lower[i],
                    expected: "lower <= upper, not NaN",
                });
            }
        }
        Ok(())
    }

    fn theta(&self, q: &Joints) -> Joints {
        let mut t = [0.0; 6];
        for i in 0..6 {
            t[i] = q[i] * self.sign_corrections[i] as f64 - self.offsets[i];
        }
        t
    }

    /// Forward kinematics of the OPW model: the output frame (tool0) in the base frame.
    pub fn forward(&self, q: &Joints) -> Isometry3<f64> {
        let (r, p) = self.forward_rp(q);
        Isometry3::from_parts(
            Translation3::from(p),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
        )
    }

    #[inline]
    fn forward_rp(&self, q: &Joints) -> (Matrix3<f64>, Vector3<f64>) {
        let t = self.theta(q);
        let psi3 = self.a2.atan2(self.c3);
        let k = (self.a2 * self.a2 + self.c3 * self.c3).sqrt();
        let (s1, c1) = sin_cos(t[0]);
        let (s2, c2) = sin_cos(t[1]);
        let (s23p, c23p) = sin_cos(t[1] + t[2] + psi3);
        let cx1 = self.c2 * s2 + k * s23p + self.a1;
        let cy1 = self.b;
        let cz1 = self.c2 * c2 + k * c23p;
        let c0 = Vector3::new(cx1 * c1 - cy1 * s1, cx1 * s1 + cy1 * c1, cz1 + self.c1);
        let (s23, c23) = sin_cos(t[1] + t[2]);
        let (s4, c4) = sin_cos(t[3]);
        let (s5, c5) = sin_cos(t[4]);
        let (s6, c6) = sin_cos(t[5]);
        let r0c = arm_rotation(s1, c1, s23, c23);
        let rce = zyz(s4, c4, s5, c5, s6, c6);
        let r = r0c * rce;
        let p = c0 + r.column(2) * self.c4;
        (r, p)
    }

    /// Every inverse-kinematics solution of `pose` (tool0 in the base frame) within the limits.
    /// At a wrist singularity A4 is set to 0.
    pub fn inverse(&self, pose: &Isometry3<f64>) -> IkSolutions {
        self.inverse_impl(pose, None, false)
    }

    /// As [`Opw::inverse`], but at a wrist singularity A4 keeps the value of `near` (and A6 takes
    /// the rest), and the solutions are sorted nearest to `near` first.
    pub fn inverse_near(&self, pose: &Isometry3<f64>, near: &Joints) -> IkSolutions {
        let mut s = self.inverse_impl(pose, Some(near), false);
        s.sort_closest_to(near);
        s
    }

    /// The first solution of [`Opw::inverse_near`] only, the nearest to `near` (or why there
    /// is none), without the others: of each branch only its copy (`± 2π` per joint within
    /// the limits) nearest to `near`. For walks along a path, a few times cheaper.
    pub fn inverse_nearest(&self, pose: &Isometry3<f64>, near: &Joints) -> IkSolutions {
        self.inverse_impl(pose, Some(near), true)
    }

    /// The solutions of `pose`; with `nearest_only`, only the one nearest to `near`.
    fn inverse_impl(
        &self,
        pose: &Isometry3<f64>,
        near: Option<&Joints>,
        nearest_only: bool,
    ) -> IkSolutions {
        let nearest = near.filter(|_| nearest_only);
        let mut out = IkSolutions {
            solutions: Vec::with_capacity(if nearest.is_some() { 1 } else { 16 }),
            unreachable: None,
        };
        let t = pose.translation.vector;
        let q = pose.rotation.coords;
        if !(t.iter().all(|v| v.is_finite()) && q.iter().all(|v| v.is_finite())) {
            out.unreachable = Some(Unreachable::OutOfReach {
                by_m: f64::INFINITY,
            });
            return out;
        }
        let r: Matrix3<f64> = *pose.rotation.to_rotation_matrix().matrix();
        let zt = r.column(2).into_owned();
        let c = t - zt * self.c4;
        let Arms {
            theta1,
            shoulder,
            phi3,
            arms,
            n_arms,
            best_miss,
        } = self.arms(&c);
        if n_arms == 0 {
            out.unreachable = Some(Unreachable::OutOfReach { by_m: best_miss });
            return out;
        }

        let mut nearest_violation: Option<(f64, Unreachable)> = None;
        // θ1 takes one value per front/back pair of arms: its sine and cosine once each.
        let sc1 = sin_cos2(theta1[0], theta1[1]);
        for &(t1, t2, t3, branch, elbow) in &arms[..n_arms] {
            let (s1, c1) = sc1[usize::from(branch >> 2)];
            let Some(Wrist {
                t4,
                t5,
                t6,
                wrist,
                overhead,
                error_m,
                error_rad,
            }) = self.wrist(t2, t3, s1, c1, &r, &t, &c, near)
            else {
                continue;
            };
            let sing = Singularities {
                wrist,
                shoulder,
                elbow,
            };
            // The wrist flip (θ4 + π, −θ5, θ6 + π) is the same rotation: Rz(θ4 + π) Ry(−θ5)
            // Rz(θ6 + π) has the sines and cosines (−s4, −c4), (−s5, c5), (−s6, −c6), whose
            // products in zyz are those above, bit for bit, so its forward kinematics and errors
            // are those of the unflipped solution.
            for flip in 0..2u8 {
                let theta = if flip == 0 {
                    [t1, t2, t3, t4, t5, t6]
                } else {
                    [t1, t2, t3, t4 + PI, -t5, t6 + PI]
                };
                let mut joints = [0.0; 6];
                for i in 0..6 {
                    joints[i] =
                        wrap((theta[i] + self.offsets[i]) * self.sign_corrections[i] as f64);
                }
                self.push_copies(
                    &joints,
                    branch | flip,
                    sing,
                    (error_m, error_rad),
                    (overhead, phi3),
                    nearest,
                    &mut out,
                    &mut nearest_violation,
                );
            }
        }
        if out.solutions.is_empty() {
            out.unreachable = nearest_violation.map(|(_, u)| u);
        }
        out
    }

    /// The arm's candidate (θ1, θ2, θ3) triples for wrist centre `c`: up to four, with their
    /// branch bits and elbow flag, or none and how far out of reach `c` is.
    #[inline(always)]
    fn arms(&self, c: &Vector3<f64>) -> Arms {
        let (cx, cy, cz) = (c.x, c.y, c.z);
        let rxy2 = cx * cx + cy * cy;
        let nx1 = (rxy2 - self.b * self.b).max(0.0).sqrt() - self.a1;
        let tmp1 = atan2(cy, cx);
        let tmp2 = atan2(self.b, nx1 + self.a1);
        let theta1 = [tmp1 - tmp2, tmp1 + tmp2 - PI];
        let shoulder = rxy2.sqrt() < SINGULARITY_TOLERANCE;

        let tmp3 = cz - self.c1;
        let kappa2 = self.a2 * self.a2 + self.c3 * self.c3;
        let kappa = kappa2.sqrt();
        let c2sq = self.c2 * self.c2;
        let psi3 = atan2(self.a2, self.c3);
        // The value of A3 with the arm stretched, for Status bit 1.
        let phi3 = self.stretched_a3(psi3);
        // s: distance from the A2 axis to the wrist centre for the front and the back branch.
        let horiz = [nx1, nx1 + 2.0 * self.a1];
        let mut best_miss = f64::INFINITY;
        // Candidate θ triples (θ1, θ2, θ3) with their branch bits and elbow flag.
        let mut arms: [(f64, f64, f64, u8, bool); 4] = [(0.0, 0.0, 0.0, 0, false); 4];
        let mut n_arms = 0;
        for (back, &h) in horiz.iter().enumerate() {
            let s2 = h * h + tmp3 * tmp3;
            let s = s2.sqrt();
            let cos_a = (s2 + c2sq - kappa2) / (2.0 * s * self.c2);
            let cos_b = (s2 - c2sq - kappa2) / (2.0 * self.c2 * kappa);
            let miss = (s - (self.c2 + kappa)).max((self.c2 - kappa).abs() - s);
            if !(cos_a.is_finite() && cos_b.is_finite())
                || cos_a.abs() > 1.0 + ACOS_SLACK
                || cos_b.abs() > 1.0 + ACOS_SLACK
            {
                best_miss = best_miss.min(miss.max(0.0));
                continue;
            }
            let elbow = 1.0 - cos_b.abs() < SINGULARITY_TOLERANCE;
            let a = acos(cos_a.clamp(-1.0, 1.0));
            let bb = acos(cos_b.clamp(-1.0, 1.0));
            if back == 0 {
                let phi = atan2(h, tmp3);
                arms[n_arms] = (theta1[0], -a + phi, bb - psi3, 0, elbow);
                arms[n_arms + 1] = (theta1[0], a + phi, -bb - psi3, 2, elbow);
            } else {
                let phi = atan2(h, tmp3);
                arms[n_arms] = (theta1[1], -a - phi, bb - psi3, 4, elbow);
                arms[n_arms + 1] = (theta1[1], a - phi, -bb - psi3, 6, elbow);
            }
            n_arms += 2;
        }
        Arms {
            theta1,
            shoulder,
            phi3,
            arms,
            n_arms,
            best_miss,
        }
    }

    /// The wrist angles θ4, θ5, θ6 of arm (θ1 from `s1`, `c1`; θ2, θ3) for rotation `r`, and
    /// the forward-kinematics check of the whole solution against pose (`r`, `t`); `None`
    /// when the check fails.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn wrist(
        &self,
        t2: f64,
        t3: f64,
        s1: f64,
        c1: f64,
        r: &Matrix3<f64>,
        t: &Vector3<f64>,
        c: &Vector3<f64>,
        near: Option<&Joints>,
    ) -> Option<Wrist> {
        let [(s23, c23), (s2, c2)] = sin_cos2(t2 + t3, t2);
        let r0c = arm_rotation(s1, c1, s23, c23);
        let rce = r0c.transpose() * r;
        // Forward kinematics of the arm part: the wrist centre from θ1, θ2, θ3.
        // κ sin(θ2 + θ3 + ψ3) = c3 sin(θ2 + θ3) + a2 cos(θ2 + θ3), likewise for the cosine.
        let cx1 = self.c2 * s2 + (self.c3 * s23 + self.a2 * c23) + self.a1;
        let cz1 = self.c2 * c2 + (self.c3 * c23 - self.a2 * s23);
        let c_fk = Vector3::new(
            cx1 * c1 - self.b * s1,
            cx1 * s1 + self.b * c1,
            cz1 + self.c1,
        );
        let overhead = c.x * c1 + c.y * s1 < 0.0;
        let s5 = (rce[(0, 2)].powi(2) + rce[(1, 2)].powi(2)).sqrt();
        let t5 = atan2(s5, rce[(2, 2)]);
        let wrist = s5 < SINGULARITY_TOLERANCE;
        let t4 = if s5 < 1e-9 {
            // Exactly singular: only θ4 + θ6 matters; keep A4 at the hint or 0.
            let q4 = near.map_or(0.0, |n| n[3]);
            q4 * self.sign_corrections[3] as f64 - self.offsets[3]
        } else {
            atan2(rce[(1, 2)], rce[(0, 2)])
        };
        // θ6 from the remaining rotation Rz(θ6) = (Rz(θ4) Ry(θ5))ᵀ rce: exact even where θ4
        // is poorly conditioned.
        let [(s4, c4), (s5, c5)] = sin_cos2(t4, t5);
        // Row 0 and 1 of (Rz(θ4) Ry(θ5))ᵀ applied to rce, column 0.
        let m00 = c4 * c5 * rce[(0, 0)] + s4 * c5 * rce[(1, 0)] - s5 * rce[(2, 0)];
        let m10 = -s4 * rce[(0, 0)] + c4 * rce[(1, 0)];
        let t6 = atan2(m10, m00);
        // Forward kinematics of the whole solution: R = R0c · Rz(θ4) Ry(θ5) Rz(θ6).
        let (s6, c6) = sin_cos(t6);
        let fr = r0c * zyz(s4, c4, s5, c5, s6, c6);
        let fp = c_fk + fr.column(2) * self.c4;
        let error_m = (fp - t).norm();
        let error_rad = rotation_error(&fr, r);
        if !(error_m < FK_CHECK && error_rad < FK_CHECK) {
            return None;
        }
        Some(Wrist {
            t4,
            t5,
            t6,
            wrist,
            overhead,
            error_m,
            error_rad,
        })
    }

    /// Pushes the copies of `joints` (`± 2π` per joint) within the limits; with `nearest`,
    /// only the copy nearest to it, in place of the one in `out` when nearer.
    #[allow(clippy::too_many_arguments)]
    fn push_copies(
        &self,
        joints: &Joints,
        branch: u8,
        singularities: Singularities,
        (error_m, error_rad): (f64, f64),
        (overhead, phi3): (bool, f64),
        nearest: Option<&Joints>,
        out: &mut IkSolutions,
        nearest_violation: &mut Option<(f64, Unreachable)>,
    ) {
        // The values of each joint within limits among q, q ± 2π, q ± 4π.
        let mut options: [[f64; 5]; 6] = [[0.0; 5]; 6];
        let mut counts = [0usize; 6];
        for i in 0..6 {
            for k in [0.0, -1.0, 1.0, -2.0, 2.0] {
                let v = joints[i] + k * 2.0 * PI;
                if v >= self.lower[i] && v <= self.upper[i] {
                    options[i][counts[i]] = v;
                    counts[i] += 1;
                }
            }
            if counts[i] == 0 {
                let v = joints[i];
                let excess = (self.lower[i] - v).max(v - self.upper[i]);
                if nearest_violation.as_ref().is_none_or(|(e, _)| excess < *e) {
                    *nearest_violation = Some((
                        excess,
                        Unreachable::JointLimits {
                            joint: i,
                            value: v,
                            lower: self.lower[i],
                            upper: self.upper[i],
                        },
                    ));
                }
                return;
            }
        }
        let solution = |joints: Joints| {
            let (status, turn) = status_turn_with(&joints, overhead, phi3);
            IkSolution {
                joints,
                status,
                turn,
                error_m,
                error_rad,
                branch,
                singularities,
            }
        };
        let mut idx = [0usize; 6];
        if let Some(n) = nearest {
            // the squared joint distance is a sum over the joints: the nearest copy takes
            // each joint's nearest value (the first of equals, as the combinations' order)
            for i in 0..6 {
                for c in 1..counts[i] {
                    if (options[i][c] - n[i]).abs() < (options[i][idx[i]] - n[i]).abs() {
                        idx[i] = c;
                    }
                }
            }
            let q: Joints = std::array::from_fn(|i| options[i][idx[i]]);
            let nearer = out
                .solutions
                .first()
                .is_none_or(|s| joint_distance(&q, n) < joint_distance(&s.joints, n));
            if nearer {
                out.solutions.clear();
                out.solutions.push(solution(q));
            }
            return;
        }
        loop {
            let mut q = [0.0; 6];
            for i in 0..6 {
                q[i] = options[i][idx[i]];
            }
            // Branches coincide only at singularities: look for duplicates there only.
            let dup = singularities.any()
                && out
                    .solutions
                    .iter()
                    .any(|s| s.joints.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9));
            if !dup {
                out.solutions.push(solution(q));
            }
            // Next combination.
            let mut i = 0;
            loop {
                if i == 6 {
                    return;
                }
                idx[i] += 1;
                if idx[i] < counts[i] {
                    break;
                }
                idx[i] = 0;
                i += 1;
            }
        }
    }
}

impl Opw {
    fn is_overhead(&self, wrist_centre: &Vector3<f64>, theta1: f64) -> bool {
        let (s1, c1) = sin_cos(theta1);
        wrist_centre.x * c1 + wrist_centre.y * s1 < 0.0
    }

    /// The value of A3 with the arm stretched (φ of Status bit 1), from ψ3 = atan2(a2, c3).
    fn stretched_a3(&self, psi3: f64) -> f64 {
        (-psi3 + self.offsets[2]) * self.sign_corrections[2] as f64
    }

    /// KUKA Status and Turn of a configuration (see [`IkSolution::status`] and
    /// [`IkSolution::turn`]).
    pub fn status_turn(&self, q: &Joints) -> (u8, u8) {
        let pose = self.forward(q);
        let wrist = pose.translation.vector - pose.rotation * Vector3::z() * self.c4;
        let theta1 = q[0] * self.sign_corrections[0] as f64 - self.offsets[0];
        let phi3 = self.stretched_a3(atan2(self.a2, self.c3));
        status_turn_with(q, self.is_overhead(&wrist, theta1), phi3)
    }
}

/// KUKA Status and Turn of `q`, given whether the wrist centre is overhead and the value φ3 of
/// A3 with the arm stretched.
fn status_turn_with(q: &Joints, overhead: bool, phi3: f64) -> (u8, u8) {
    let mut status = 0u8;
    if overhead {
        status |= 1;
    }
    if q[2] >= phi3 {
        status |= 2;
    }
    if q[4] <= 0.0 {
        status |= 4;
    }
    let mut turn = 0u8;
    for (i, v) in q.iter().enumerate() {
        if *v < 0.0 {
            turn |= 1 << i;
        }
    }
    (status, turn)
}

/// The rotation of the arm up to the wrist, Rz(θ1) · Ry(θ2 + θ3), from the sines and cosines.
#[inline(always)]
fn arm_rotation(s1: f64, c1: f64, s23: f64, c23: f64) -> Matrix3<f64> {
    Matrix3::new(
        c1 * c23,
        -s1,
        c1 * s23,
        s1 * c23,
        c1,
        s1 * s23,
        -s23,
        0.0,
        c23,
    )
}

/// Rz(θ4) · Ry(θ5) · Rz(θ6) from the sines and cosines.
#[inline(always)]
fn zyz(s4: f64, c4: f64, s5: f64, c5: f64, s6: f64, c6: f64) -> Matrix3<f64> {
    Matrix3::new(
        c4 * c5 * c6 - s4 * s6,
        -c4 * c5 * s6 - s4 * c6,
        c4 * s5,
        s4 * c5 * c6 + c4 * s6,
        -s4 * c5 * s6 + c4 * c6,
        s4 * s5,
        -s5 * c6,
        s5 * s6,
        c5,
    )
}

/// The angle of the rotation between two rotation matrices \[rad\], from the Frobenius norm of
/// their difference (‖A − B‖ = 2√2 · sin(θ/2)), accurate for small angles.
pub(crate) fn rotation_error(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let f = (a - b).norm() / (2.0 * std::f64::consts::SQRT_2);
    if f < 1e-4 {
        2.0 * f
    } else {
        2.0 * f.min(1.0).asin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acos_by_atan2_matches_the_standard_library() {
        let mut worst: f64 = 0.0;
        for k in 0..=200_000 {
            let c = -1.0 + 2.0 * f64::from(k) / 200_000.0;
            for c in [c, c.next_up().min(1.0), c.next_down().max(-1.0)] {
                worst = worst.max((acos(c) - c.acos()).abs());
            }
        }
        assert!(worst <= 4.0 * f64::EPSILON, "worst {worst:e} rad");
        assert_eq!(acos(1.0), 0.0);
        assert_eq!(acos(-1.0), PI);
        assert_eq!(acos(0.0), std::f64::consts::FRAC_PI_2);
    }
}

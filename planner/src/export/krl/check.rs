//! A model of the controller's motion for a [`Program`] read back from its files, checked
//! against the cell's collision world.
//!
//! - `PTP` is joint-linear (a KR C4 synchronises the axes of a PTP motion: every axis starts and
//!   stops together along the straight line in joint space).
//! - `LIN` is Cartesian-linear with the start's orientation (`$ORI_TYPE = #CONSTANT`), walked
//!   through the inverse kinematics every millimetre from the configuration the robot is in;
//!   the configuration must stay the one of the target's Status (no jump of an axis; the
//!   Turn may change where an axis passes 0, as the controller's does), the line must end in
//!   the IK solution of the target's Status and Turn, and the target's orientation must be
//!   the start's.
//! - An approximated corner at `P` (the end of one motion, the start of the next) is the
//!   region `{a + b − P}` for every `a` on the incoming motion from where blending may begin
//!   to `P`, and every `b` on the outgoing one from `P` to where blending may end: whatever
//!   mix of the two motions the controller runs, each axis between its values on the two
//!   motions, is in it. Blending may begin, with `C_PTP`, no earlier than `$APO.CPTP` % of
//!   half of the longer of the two PTP motions (in the largest axis) before `P`, and, with
//!   `C_DIS`, `$APO.CDIS` before `P` along the line; it ends as far after `P`; and never
//!   beyond half of either motion (the controller's own limit), which is also what is taken
//!   for the other motion of a corner between a `LIN` and a `PTP`.
//!
//! What is checked: every PTP in the world with the cell's clearances; every LIN in the world
//! the plan's own validation uses (no clearances: the fingers reach around the disc at the
//! grasp); each segment of a motion as the plan's validation does (`certify_path`: pair by
//! pair every state proven free by a margin measured at an earlier point of the same motion
//! or by a swept proof, else `check_motion` at `motion.check_resolution`; a LIN first along a
//! coarser polyline through some of its 1 mm points, every point within 6e-5 rad per joint
//! of it, each pair's clearance raised by how far its bodies can approach within that, and
//! each margin carried as far as its robot body's own travel since the margin allows
//! (`PairCertificates::by_travel`): what that proves needs no certificate of its own), a PTP
//! transfer (one
//! long joint-space segment, which margins and swept hulls seldom prove) by `check_motion`
//! directly; every corner
//! region with the clearances, the carried disc attached (the carried disc with
//! `clearances.carried`). A region is proven free by subdivision: a part of it lies within a
//! box of joint values around its centre (per axis, the spread of the two motions over the
//! part), and the part is proven when, at the centre, every pair is further apart than its
//! clearance plus the bound on how far its bodies can approach within that box
//! (`CollisionWorld::box_free`: each axis' spread times the reach of the body from it, only
//! the axes between the two bodies for a robot–robot pair), or when the part is small enough
//! that no point moves more than `motion.check_resolution` and its centre is free (the
//! guarantee of `check_motion`).
//!
//! A Hanoi program runs the same lines, transfers and corners many times, past the same table,
//! bars and often the same resting discs: each world keeps the proofs of single pairs by
//! segment or box, bit for bit ([`motion::world::ProofCache`]), and a pair proven on a segment
//! is not proven there again; a hit is a proof of the same statement (a disc put down a bit
//! elsewhere, another clearance, another segment is another key).

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use robots::Robot;

use super::program::{Approx, Program, Step, Target};
use super::region::{at, region_free};
use super::segments;
use crate::cell::Cell;
use crate::export::Joints;

/// Largest joint step between two IK points of a LIN \[rad\]; more is a change of
/// configuration.
const MAX_LIN_JUMP: f64 = 0.1;

/// Largest joint gap between the end of a walked LIN and its target's IK solution \[rad\]
/// (the start's orientation is kept and the points are rounded to 1e-4°).
const END_GAP: f64 = 1e-4;

/// Step along a LIN when it is walked \[m\].
const LIN_STEP: f64 = 0.001;

/// How far \[rad\] (per joint) a LIN's 1 mm points may be from the coarser polyline its
/// collision proof is made along (each pair's clearance is raised by what that allows: some
/// tens of µm). A larger slack keeps fewer points but leaves more pairs unproven near the
/// grasp (their 1 mm certificates are made then), a smaller one keeps more points. On 6 discs
/// (callgrind, `krl::from_plan`), margins carried by the joint variation: 1e-5 kept 6,998
/// segments of the 252 lines, 421 M instructions; 3e-5 3,540, 409 M, every line still proven
/// along its coarse polyline; 5e-5 431 M; 1e-4 leaves 812 segments to their 1 mm
/// certificates. Margins also carried by the bodies' travel (`PairCertificates::by_travel`,
/// session 11): 1e-5 354 M, 3e-5 317 M, 6e-5 313 M, 1e-4 380 M.
const LIN_COARSE_TOLERANCE: f64 = 6e-5;

/// Most 1 mm segments of a LIN one segment of that coarser polyline spans.
const LIN_COARSE_RUN: usize = 16;

/// The step \[m\] a disc's pose is rounded to where the gripper picks it up (relative to the
/// tool, `attach_obstacle_rounded`) and puts it down (`detach_to_world_rounded`): carried
/// or put down as before, a few floating-point errors apart, it has the same pose bit for
/// bit, so the proofs of its pairs recur (on 6 discs 83 body signatures, 146 without;
/// `krl::from_plan` 476 M → 360 M instructions with the other changes of session 10). The
/// program's points are written to 1e-4 mm and 1e-4°, a hundred thousand times coarser.
const PUT_DOWN_STEP: f64 = 1e-9;

/// How far \[m\] a point of a disc (a part) can be from the origin of any of its shapes:
/// at most its whole extent (the diagonal of a part's dimensions; a disc's diameter and
/// thickness), the largest over the cell's parts.
fn part_extent(cell: &Cell) -> f64 {
    match cell.is_stacking() {
        true => cell
            .parts
            .iter()
            .map(|p| nalgebra::Vector3::from(p.dimensions).norm())
            .fold(0.0, f64::max),
        false => cell
            .disc_diameters()
            .iter()
            .map(|d| d.hypot(cell.discs.thickness))
            .fold(0.0, f64::max),
    }
}

/// What every pair of a disc keeps beyond its clearance \[m\] in a program whose gripper
/// closes or opens `roundings` times: how far the roundings of its pose can have moved it
/// from where the controller puts it ([`PUT_DOWN_STEP`], [`part_extent`]). Each pick-up
/// rounds the pose relative to the tool, each put-down the pose in the cell, each from the
/// last rounded one, so the roundings may add up: at most one bound per gripper step (6
/// discs: 252 steps, about 0.4 µm on the default cell). What is proven of the rounded discs
/// then holds of the discs where the controller puts them.
fn put_down_margin(cell: &Cell, roundings: usize) -> f64 {
    roundings.max(1) as f64
        * motion::world::CollisionWorld::rounding_bound(PUT_DOWN_STEP, part_extent(cell))
}

/// The flange frame of KUKA (x out of the flange) in tool0 (z out of the flange): tool0 =
/// FLANGE · Ry(90°).
pub fn flange_to_tool0() -> Isometry3<f64> {
    Isometry3::from_parts(
        nalgebra::Translation3::identity(),
        UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, 0.0),
    )
}

/// Why the program's motion is not safe, or cannot be modelled.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckError {
    /// A motion's path touches something.
    #[error("{module} XP{point}: the {kind} motion's path brings {a} within its clearance of {b}")]
    Collision {
        /// The module.
        module: String,
        /// The point (XPn) the motion goes to.
        point: usize,
        /// `PTP` or `LIN`.
        kind: &'static str,
        /// One body.
        a: String,
        /// The other.
        b: String,
    },
    /// A LIN the controller cannot run: a point of it out of reach, a change of the
    /// configuration along it, an end that is not its target's configuration.
    #[error("{module} XP{point}: {reason}")]
    Line {
        /// The module.
        module: String,
        /// The point.
        point: usize,
        /// Why.
        reason: String,
    },
    /// A target, a gripper step or a line's PTP segment the model refuses.
    #[error("{module} XP{point}: {reason}")]
    Kinematics {
        /// The module.
        module: String,
        /// The point.
        point: usize,
        /// Why.
        reason: String,
    },
    /// The robot's geometry does not define KUKA's Status and Turn.
    #[error("the robot's Status and Turn")]
    Robot(#[from] robots::RobotError),
    /// The collision world refused a state.
    #[error("collision world")]
    World(#[from] motion::world::WorldError),
}

/// What the check found.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// The least distance along the motions (every PTP end and every tenth LIN point) and at
    /// the corner regions' parts, between the robot (links, gripper) and anything else, the
    /// carried disc's own pairs not counted (as the plan's validation) \[m\].
    pub least_clearance: f64,
    /// The two bodies of it.
    pub least_pair: (String, String),
    /// Corners written approximated and followed by a motion.
    pub approximated: usize,
    /// The approximated corners checked and not proven free: (module, step, whether a
    /// smaller approximation gives the same region: go straight to an exact stop).
    pub failed: Vec<(usize, usize, bool)>,
    /// The largest horizontal distance of a LIN's TCP from the vertical through its target
    /// \[m\] (every approach and retreat line is vertical).
    pub max_line_deviation: f64,
}

/// A motion of the model: the joint path from the previous configuration, as a polyline.
#[derive(Clone)]
struct Path {
    joints: Vec<Joints>,
    /// Checked as a line (a LIN, or a PTP segment of one): in the world without clearances.
    lin: bool,
    /// `LIN`, `PTP`, or `PTP (line segment)`.
    kind: &'static str,
    tcp: Vec<Vector3<f64>>,
    /// A walked LIN's coarser polyline for its proof (the indices of the points kept, and the
    /// slack per joint of [`motion::world::coarse_polyline`]), made once per walked line.
    coarse: Option<(Vec<usize>, Joints)>,
}

/// The two worlds of the check, kept in step at the gripper: `exact` (no clearances) for the
/// lines, `clear` (the planning world's) for the PTP motions and the corners.
struct Worlds<'a> {
    exact: motion::world::CollisionWorld,
    clear: motion::world::CollisionWorld,
    cell: &'a Cell,
    discs: Vec<(String, Isometry3<f64>)>,
    held: Option<usize>,
    /// Where the held disc's centre is from the TCP.
    offset: Vector3<f64>,
    /// The pairs proven on each segment, per world (a Hanoi program runs the same lines and
    /// transfers many times, past the same table, bars and mostly the same resting discs).
    exact_proofs: motion::world::ProofCache,
    clear_proofs: motion::world::ProofCache,
}

impl<'a> Worlds<'a> {
    fn new(cell: &'a Cell, robot: &Robot, roundings: usize) -> Result<Self, CheckError> {
        let mut exact = crate::pipeline::collision_world(cell, robot).map_err(world_err)?;
        let mut clear = crate::pipeline::planning_world(cell, robot).map_err(world_err)?;
        let names: Vec<String> = exact.body_names().iter().map(|s| s.to_string()).collect();
        // every disc (a stacking cell's part) where it starts, by number
        let stacks = cell.initial_stacks();
        let discs: Vec<(String, Isometry3<f64>)> = (1..=cell.part_count())
            .filter_map(|d| {
                let (i, k) = stacks
                    .iter()
                    .enumerate()
                    .find_map(|(i, s)| s.iter().position(|&p| p == d).map(|k| (i, k)))?;
                let c = cell.part_center(i + 1, &stacks[i][..k], d);
                Some((cell.part_name(d), Isometry3::translation(c.x, c.y, c.z)))
            })
            .collect();
        // every pair of a disc keeps its clearance (none in `exact`; in `clear` the planning
        // world's: `carried` from everything fixed and the other discs while it is carried,
        // `robot` from the robot while it rests) and the margin of its rounded poses
        let margin = put_down_margin(cell, roundings);
        for world in [&mut exact, &mut clear] {
            let raised: Vec<(&str, &str, f64)> = discs
                .iter()
                .flat_map(|(disc, _)| {
                    let world = &*world;
                    names.iter().filter(move |n| *n != disc).map(move |n| {
                        (disc.as_str(), n.as_str(), world.clearance(disc, n) + margin)
                    })
                })
                .collect();
            world.set_clearances(raised).map_err(CheckError::World)?;
        }
        Ok(Self {
            exact,
            clear,
            cell,
            discs,
            held: None,
            offset: Vector3::zeros(),
            exact_proofs: Default::default(),
            clear_proofs: Default::default(),
        })
    }

    /// The gripper closes (picks the disc whose centre is nearest the TCP) or opens.
    fn gripper(&mut self, close: bool, q: &Joints, tcp: &Vector3<f64>) -> Result<(), String> {
        if close {
            let (k, d) = self
                .discs
                .iter()
                .enumerate()
                .filter(|(k, _)| Some(*k) != self.held)
                .map(|(k, (_, p))| (k, (p.translation.vector - tcp).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .ok_or("the gripper closes with no disc in the cell")?;
            let reach = match self.cell.is_stacking() {
                true => 0.5 * self.cell.parts[k].height(),
                false => self.cell.discs.thickness,
            };
            if d > reach {
                return Err(format!("the gripper closes {d:.4} m from the nearest disc"));
            }
            let name = self.discs[k].0.clone();
            self.exact
                .attach_obstacle_rounded(&name, q, PUT_DOWN_STEP)
                .map_err(|e| e.to_string())?;
            self.clear
                .attach_obstacle_rounded(&name, q, PUT_DOWN_STEP)
                .map_err(|e| e.to_string())?;
            self.held = Some(k);
            self.offset = self.discs[k].1.translation.vector - tcp;
        } else {
            let k = self
                .held
                .take()
                .ok_or("the gripper opens holding nothing")?;
            self.exact
                .detach_to_world_rounded(q, PUT_DOWN_STEP)
                .map_err(|e| e.to_string())?;
            self.clear
                .detach_to_world_rounded(q, PUT_DOWN_STEP)
                .map_err(|e| e.to_string())?;
            let c = tcp + self.offset;
            self.discs[k].1 = Isometry3::translation(c.x, c.y, c.z);
        }
        Ok(())
    }

    /// Checks a motion's path: a PTP with the clearances, a LIN as the plan's validation does;
    /// and the least distance along it.
    fn check_path(
        &mut self,
        path: &Path,
        module: &str,
        point: usize,
        resolution: f64,
        least: &mut (f64, (String, String)),
    ) -> Result<(), CheckError> {
        let (world, cache) = match path.lin {
            true => (&self.exact, &mut self.exact_proofs),
            false => (&self.clear, &mut self.clear_proofs),
        };
        let proven = coarse_proof(world, cache, path)?;
        // the world stays the same along one motion: the certificates of its earlier
        // segments carry over (the plan's validation does the same)
        let mut certificates = motion::world::PairCertificates::default();
        // a PTP transfer is one long joint-space segment: a margin or a swept hull over it
        // proves it seldom (2 of 127 transfers of 6 discs) and costs more than its check
        let transfer = !path.lin && path.joints.len() == 2;
        for (i, pair) in path.joints.windows(2).enumerate() {
            if proven[i]
                || (!transfer
                    && world.certify_path_cached(
                        cache,
                        &mut certificates,
                        &path.joints,
                        i,
                        &[0.0; 6],
                    )?)
            {
                // every state of the segment proven free, pair by pair
            } else if let Some(c) = world
                .check_motion_cached(cache, &pair[0], &pair[1], resolution)?
                .collision
            {
                return Err(CheckError::Collision {
                    module: module.to_string(),
                    point,
                    kind: path.kind,
                    a: c.contact.a,
                    b: c.contact.b,
                });
            }
        }
        // the least distance at every tenth state and the end, in that order
        let n = path.joints.len();
        let at = (0..n - 1).step_by(10).chain([n - 1]);
        for q in at.map(|i| &path.joints[i]) {
            least_at(&self.exact, &mut self.exact_proofs, q, least)?;
        }
        Ok(())
    }
}

/// The least distance of the robot to anything but the carried disc's pairs in `exact`, at
/// `q`, into `best` when it is less (a pair asked for at `q` before, further apart than the
/// least then, is not asked for again: `closest_excluding_cached`).
fn least_at(
    exact: &motion::world::CollisionWorld,
    cache: &mut motion::world::ProofCache,
    q: &Joints,
    best: &mut (f64, (String, String)),
) -> Result<(), CheckError> {
    let carried = exact.attached();
    if let Some(d) = exact.closest_excluding_cached(cache, q, best.0.min(0.1), carried)? {
        if d.distance < best.0 {
            *best = (d.distance, (d.body_a, d.body_b));
        }
    }
    Ok(())
}

/// Which segments of a LIN's 1 mm polyline are proven along its coarser polyline
/// ([`Path::coarse`]: each 1 mm point within [`LIN_COARSE_TOLERANCE`] of it in every joint),
/// with each pair's clearance raised by how far its bodies can approach within that slack
/// (`certify_path_within`): every state of those 1 mm segments is proven free, as their own
/// certificates would prove it. All `false` for a PTP, or a line of one segment.
fn coarse_proof(
    world: &motion::world::CollisionWorld,
    cache: &mut motion::world::ProofCache,
    path: &Path,
) -> Result<Vec<bool>, CheckError> {
    let mut proven = vec![false; path.joints.len() - 1];
    let Some((kept, slack)) = &path.coarse else {
        return Ok(proven);
    };
    let coarse: Vec<Joints> = kept.iter().map(|&i| path.joints[i]).collect();
    let mut certificates = motion::world::PairCertificates::by_travel();
    for (s, w) in kept.windows(2).enumerate() {
        if world.certify_path_cached(cache, &mut certificates, &coarse, s, slack)? {
            proven[w[0]..w[1]].fill(true);
        }
    }
    Ok(proven)
}

fn world_err(e: crate::pipeline::PlanError) -> CheckError {
    match e {
        crate::pipeline::PlanError::World(w) => CheckError::World(w),
        other => CheckError::Kinematics {
            module: String::new(),
            point: 0,
            reason: crate::error_chain(&other),
        },
    }
}

/// The model's geometry: where TCP poses in `$BASE` are in the robot's frame, and tool0 → TCP.
struct Geometry<'a> {
    robot: &'a Robot,
    status: &'a robots::KukaStatus,
    base: Isometry3<f64>,
    tcp: Isometry3<f64>,
}

impl Geometry<'_> {
    fn tcp_of(&self, q: &Joints) -> Isometry3<f64> {
        self.robot.tool0_pose(q) * self.tcp
    }

    /// IK of a TCP pose (robot frame) near `near`, with the program's tool.
    fn ik_near(&self, pose: &Isometry3<f64>, near: &Joints) -> Option<Joints> {
        let tool0 = pose * self.tcp.inverse();
        let sols = self
            .robot
            .inverse_nearest(&(tool0 * self.robot.tool.tcp), near);
        sols.solutions.first().map(|s| s.joints)
    }

    /// The joints of an E6POS target: the IK solution of its Status and Turn.
    fn target_joints(&self, pose: &Isometry3<f64>, s: u32, t: u32) -> Option<Joints> {
        let tool0 = pose * self.tcp.inverse();
        self.robot
            .inverse_tool0(&tool0)
            .solutions
            .into_iter()
            .map(|sol| sol.joints)
            .find(|q| {
                let (st, tu) = self.status.status_turn(self.robot, q);
                // a joint at 0 (within rounding) may carry either Turn bit
                let a = self.robot.kuka_axes.to_kuka_deg(q);
                let free: u8 = (0..6).filter(|&j| a[j].abs() < 1e-5).map(|j| 1 << j).sum();
                u32::from(st) == s && (u32::from(tu) ^ t) & !u32::from(free) == 0
            })
    }

    /// The LIN from `q0` to the E6POS target, walked.
    fn lin(&self, q0: &Joints, target: &Target) -> Result<(Path, f64), String> {
        let Target::Pos { frame, s, t } = target else {
            return Err("a LIN to an E6AXIS point".into());
        };
        let goal = self.base * frame.to_isometry();
        let end = self
            .target_joints(&goal, *s, *t)
            .ok_or_else(|| format!("no IK solution with Status {s} and Turn {t}"))?;
        let start = self.tcp_of(q0);
        if start.rotation.angle_to(&goal.rotation) > 1e-3_f64.to_radians().max(2e-5) {
            return Err(
                "the LIN target's orientation is not the start's ($ORI_TYPE #CONSTANT)".into(),
            );
        }
        let delta = goal.translation.vector - start.translation.vector;
        let steps = ((delta.norm() / LIN_STEP).ceil() as usize).max(1);
        let mut q = *q0;
        let mut joints = vec![q];
        let mut tcp = vec![start.translation.vector];
        let vertical = goal.translation.vector;
        let mut deviation: f64 = 0.0;
        for k in 1..=steps {
            let p = Isometry3::from_parts(
                nalgebra::Translation3::from(
                    start.translation.vector + delta * (k as f64 / steps as f64),
                ),
                start.rotation,
            );
            let next = self
                .ik_near(&p, &q)
                .ok_or("a point of the line is out of reach")?;
            if (0..6).any(|j| (next[j] - q[j]).abs() > MAX_LIN_JUMP)
                || u32::from(self.status.status_turn(self.robot, &next).0) != *s
            {
                return Err("the line changes the configuration".into());
            }
            q = next;
            let at = self.tcp_of(&q).translation.vector;
            deviation = deviation.max((at.x - vertical.x).hypot(at.y - vertical.y));
            joints.push(q);
            tcp.push(at);
        }
        let gap = (0..6).map(|j| (q[j] - end[j]).abs()).fold(0.0, f64::max);
        if gap > END_GAP {
            return Err(format!(
                "the line ends {gap:.2e} rad from its target's configuration (Status {s}, Turn {t})"
            ));
        }
        *joints.last_mut().expect("walked") = end;
        let d0 = start.translation.vector;
        deviation = deviation.max((d0.x - vertical.x).hypot(d0.y - vertical.y));
        Ok((
            Path {
                coarse: (joints.len() > 2).then(|| {
                    motion::world::coarse_polyline(&joints, LIN_COARSE_TOLERANCE, LIN_COARSE_RUN)
                }),
                joints,
                lin: true,
                kind: "LIN",
                tcp,
            },
            deviation,
        ))
    }
}

/// A LIN from a configuration to a target, bit for bit.
type LineKey = ([u64; 6], [u64; 6], u32, u32);

fn line_key(q: &Joints, target: &Target) -> Option<LineKey> {
    let Target::Pos { frame, s, t } = target else {
        return None;
    };
    let f = [frame.xyz, frame.abc].concat();
    Some((
        q.map(f64::to_bits),
        std::array::from_fn(|i| f[i].to_bits()),
        *s,
        *t,
    ))
}

/// Where blending may begin on `inc` (ending at the corner) and end on `out` (starting
/// there): the parts of the two paths, as polylines from the begin to the corner and from the
/// corner to the end.
fn blend_parts(inc: &Path, out: &Path, approx: Approx) -> (Vec<Joints>, Vec<Joints>) {
    let axis_len = |p: &Path| {
        let (a, b) = (p.joints[0], p.joints[p.joints.len() - 1]);
        (0..6).map(|j| (b[j] - a[j]).abs()).fold(0.0, f64::max)
    };
    // fraction of each path (from the corner) the blend may use
    let (fi, fo) = match approx {
        Approx::Ptp(c) if !inc.lin && !out.lin => {
            let d = c / 100.0 * 0.5 * axis_len(inc).max(axis_len(out));
            let f = |p: &Path| {
                let l = axis_len(p);
                if l > 0.0 {
                    (d / l).min(0.5)
                } else {
                    0.5
                }
            };
            (f(inc), f(out))
        }
        Approx::Dis(d) if inc.lin => {
            let len = (inc.tcp[inc.tcp.len() - 1] - inc.tcp[0]).norm();
            let f = if len > 0.0 {
                (d * 1e-3 / len).min(0.5)
            } else {
                0.5
            };
            (f, 0.5)
        }
        _ => (0.5, 0.5),
    };
    let cut = |poly: &[Joints], from: f64, to: f64| -> Vec<Joints> {
        let n = poly.len() - 1;
        let mut v = vec![at(poly, from)];
        for (i, q) in poly.iter().enumerate() {
            let u = i as f64 / n.max(1) as f64;
            if u > from && u < to {
                v.push(*q);
            }
        }
        v.push(at(poly, to));
        v
    };
    (cut(&inc.joints, 1.0 - fi, 1.0), cut(&out.joints, 0.0, fo))
}

/// The LINs walked so far, by start and target.
type Walked = std::collections::HashMap<Option<LineKey>, (Path, f64)>;

/// The model's motion from `q` to the target of a step (`lin`, `on_line`, target) of `module`
/// going to its point `point`, and the largest distance of its TCP from the vertical for a
/// line (0 for a PTP transfer).
fn model_motion(
    g: &Geometry,
    reach: &Joints,
    walked: &mut Walked,
    q: &Joints,
    (lin, on_line, target): (bool, bool, &Target),
    module: &str,
    point: usize,
) -> Result<(Path, f64), CheckError> {
    let kin = |reason: String| CheckError::Kinematics {
        module: module.to_string(),
        point,
        reason,
    };
    if lin {
        // the same line from the same configuration walks the same way (a Hanoi program goes
        // down to and up from each level of each bar many times)
        let key = line_key(q, target);
        if let Some(w) = walked.get(&key) {
            return Ok(w.clone());
        }
        let w = g.lin(q, target).map_err(|reason| CheckError::Line {
            module: module.to_string(),
            point,
            reason,
        })?;
        walked.insert(key, w.clone());
        return Ok(w);
    }
    let Target::Axis(t) = target else {
        return Err(kin("a PTP to an E6POS point".into()));
    };
    let q1 = g.robot.kuka_axes.from_kuka_deg(t);
    let (a, b) = (
        g.tcp_of(q).translation.vector,
        g.tcp_of(&q1).translation.vector,
    );
    let mut dev = 0.0;
    if on_line {
        // one segment of a vertical line: joint-linear, proven near the vertical through its
        // end
        if (a.x - b.x).hypot(a.y - b.y) > 1e-4 {
            return Err(kin("a line's PTP segment that is not vertical".into()));
        }
        let tcp_of = |q: &Joints| g.tcp_of(q).translation.vector;
        dev = segments::deviation(&tcp_of, reach, q, &q1, [b.x, b.y]);
    }
    let path = Path {
        joints: vec![*q, q1],
        lin: on_line,
        kind: if on_line { "PTP (line segment)" } else { "PTP" },
        tcp: vec![a, b],
        coarse: None,
    };
    Ok((path, dev))
}

/// What [`check`] checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scope<'a> {
    /// Every motion and every approximated corner.
    All,
    /// Only these approximated corners, (module, step) (an earlier check of the same points
    /// checked the motions and the other corners).
    Corners(&'a [(usize, usize)]),
}

/// Checks `program` (read back from its files) in `cell` with `robot`, in `scope`.
///
/// # Errors
/// [`CheckError`]: a motion that touches something, a LIN the robot cannot follow.
pub fn check(
    program: &Program,
    robot: &Robot,
    cell: &Cell,
    scope: Scope,
) -> Result<CheckReport, CheckError> {
    let corners_only = scope != Scope::All;
    let wanted = |m: usize, k: usize| match scope {
        Scope::All => true,
        Scope::Corners(c) => c.contains(&(m, k)),
    };
    let status = robots::KukaStatus::of(robot)?;
    let g = Geometry {
        robot,
        status: &status,
        base: cell.robot.base_pose.to_isometry().inverse() * program.base.to_isometry(),
        tcp: flange_to_tool0().inverse() * program.tool.to_isometry(),
    };
    let roundings = program
        .modules
        .iter()
        .flat_map(|(_, steps)| steps)
        .filter(|s| matches!(s, Step::Gripper { .. }))
        .count();
    let mut w = Worlds::new(cell, robot, roundings)?;
    let reach = robot.axis_reach(&g.tcp);
    let resolution = cell.motion.check_resolution;
    let mut q = robot.kuka_axes.from_kuka_deg(&program.home);
    let mut least = (f64::INFINITY, (String::new(), String::new()));
    let mut report = CheckReport {
        least_clearance: 0.0,
        least_pair: Default::default(),
        approximated: 0,
        failed: Vec::new(),
        max_line_deviation: 0.0,
    };
    let mut walked = Walked::default();
    for (m, (module, steps)) in program.modules.iter().enumerate() {
        let mut point = 0;
        let mut prev: Option<(Path, Approx, usize)> = None;
        for (k, step) in steps.iter().enumerate() {
            match step {
                Step::Move {
                    lin,
                    on_line,
                    target,
                    approx,
                    ..
                } => {
                    point += 1;
                    let (path, dev) = model_motion(
                        &g,
                        &reach,
                        &mut walked,
                        &q,
                        (*lin, *on_line, target),
                        module,
                        point,
                    )?;
                    report.max_line_deviation = report.max_line_deviation.max(dev);
                    if !corners_only {
                        w.check_path(&path, module, point, resolution, &mut least)?;
                    }
                    if let Some((inc, a, at_step)) = prev.take().filter(|p| wanted(m, p.2)) {
                        let (pa, pb) = blend_parts(&inc, &path, a);
                        let free =
                            region_free(&w.clear, &mut w.clear_proofs, &pa, &pb, &q, resolution)?;
                        if !free {
                            report.failed.push((m, at_step, !inc.lin && path.lin));
                        }
                    }
                    q = path.joints[path.joints.len() - 1];
                    if *approx != Approx::Exact {
                        report.approximated += 1;
                        prev = Some((path, *approx, k));
                    }
                }
                Step::Gripper { close, .. } => {
                    if let Some((_, _, at_step)) = prev.take() {
                        // an approximation before an output: the controller stops there
                        report.failed.push((m, at_step, true));
                        report.approximated -= 1;
                    }
                    let tcp = g.tcp_of(&q).translation.vector;
                    w.gripper(*close, &q, &tcp)
                        .map_err(|reason| CheckError::Kinematics {
                            module: module.clone(),
                            point,
                            reason,
                        })?;
                }
            }
        }
        if let Some((_, _, at_step)) = prev {
            // approximated into the end of a module: not modelled
            report.failed.push((m, at_step, true));
            report.approximated -= 1;
        }
    }
    report.least_clearance = least.0;
    report.least_pair = least.1;
    Ok(report)
}

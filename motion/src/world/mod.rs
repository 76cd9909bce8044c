//! The collision world: the robot's links, its gripper, a carried object and the static
//! obstacles of the cell, with an allowed-collision matrix, a clearance per pair, and the
//! queries a planner and an optimiser need.
//!
//! # Example
//! ```
//! use motion::planner::{plan_path, PlanOptions};
//! use motion::world::{CollisionWorld, Obstacle, WorldOptions};
//! use nalgebra::{Isometry3, Vector3};
//!
//! let robot = robots::Robot::agilus();
//! let mut world = CollisionWorld::new(&robot, 0.1, WorldOptions::default()).unwrap();
//! world.add_obstacle(Obstacle::cuboid("table", Isometry3::translation(0.3, 0.0, -0.02),
//!     Vector3::new(0.6, 0.6, 0.02))).unwrap();
//! world.allow("base_link", "table").unwrap();
//! let (start, goal) = ([0.0, -1.6, 1.6, 0.0, 0.2, 0.0], [0.8, -1.6, 1.6, 0.0, 0.2, 0.0]);
//! assert!(world.in_collision(&start).is_none());
//! let planned = plan_path(&world, &start, &goal, &PlanOptions::default()).unwrap();
//! assert!(planned.is_solved());
//! let closest = world.distance(&start).unwrap().unwrap();
//! assert!(closest.distance > world.clearance(&closest.body_a, &closest.body_b));
//! ```
//!
//! # Why parry3d-f64 0.25 (nalgebra throughout)
//! parry3d 0.26 and later are built on glam and no longer on nalgebra; 0.25 is the last release
//! on nalgebra 0.34, which the whole workspace (kinematics, robots, the QP) already uses for
//! `Isometry3<f64>`. Staying on 0.25 means no conversion layer and no second math library in
//! the hot path. The `-f64` build is chosen because the default crate computes in f32: one
//! grazing capsule–cylinder pair in 10 000 was seen to disagree between its intersection test
//! and its distance query, and clearances of a few millimetres at a metre of reach leave f32
//! with only three to four significant digits.
//!
//! # How a check is made fast
//! * Every body (a link, the gripper parts, the carried object, an obstacle) is a set of convex
//!   parts. Each moving part carries a bounding sphere in its frame; each static part a box in
//!   the base frame, and each body the union of those. A pair of bodies is rejected when the
//!   body-level bound is further apart than its clearance; only then are parts compared and
//!   GJK run (on the part cores — points, segments, boxes, cylinders — with the capsule or
//!   sphere radius as a margin).
//! * The pairs to test are listed once, when the world changes (allowed pairs removed).
//! * A body of many parts (a ring) also carries one box around them all in its frame, which
//!   stands for the body in margin queries while it proves enough.
//! * Along a sampled path, [`CollisionWorld::certify_path`] proves pairs free between samples
//!   by margins or, near contacts, by swept hulls; lower bounds from projections onto a few
//!   axes (face normals, cylinder axes) decide most part pairs before any GJK.
//!
//! # Where things are
//! This file holds the world itself and its construction; [`Obstacle`] is in `obstacle.rs`,
//! the bodies and pair lists in `body.rs`, editing the scene (obstacles, allowed pairs,
//! clearances, attach and detach) in `scene.rs`, the queries at one configuration in
//! `query.rs`, the motion bounds in `bounds.rs`, and the checks along a motion in
//! `motion_check.rs`, `swept.rs`, `travel.rs` (margins carried by a body frame's own motion)
//! and `box_proof.rs`.
//!
//! # Geometry of rings
//! A disc with a hole (threaded on a bar) is a set of boxes around its axis, see
//! [`ring_shapes`]: a superset of the true ring whose hole shrinks by the factor
//! `cos(π/segments)` and whose outside grows by `1/cos(π/segments)`.

mod body;
mod bounds;
mod box_proof;
mod coarse;
mod error;
mod motion_check;
mod obstacle;
mod proof_cache;
mod query;
mod robot_types;
mod scene;
mod shape;
mod swept;
mod travel;

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use nalgebra::{Isometry3, Point3};

use body::{part_to_shape, static_overlap, Body, Pair};
use bounds::analyse_chain;
pub use coarse::coarse_polyline;
pub use error::WorldError;
pub use motion_check::{MotionCheck, MotionCollision, PairCertificates};
pub use obstacle::Obstacle;
pub use proof_cache::ProofCache;
pub use robot_types::{Primitive, Shape};
pub use shape::ring_shapes;
use shape::{sphere_gap, Aabb, Part};

pub use kinematics::Joints;

/// What the world needs of a robot: the pose of every frame of its chain, and its joint limits.
pub trait ArmModel: Send + Sync + std::fmt::Debug {
    /// Number of frames `frames` fills.
    fn frame_count(&self) -> usize;
    /// Pose of every frame in the base frame, in chain order (index 0 = base link).
    fn frames(&self, q: &Joints, out: &mut Vec<Isometry3<f64>>);
    /// Lower joint limits \[rad\].
    fn lower_limits(&self) -> Joints;
    /// Upper joint limits \[rad\].
    fn upper_limits(&self) -> Joints;
}

/// The collision geometry fixed to one frame of the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkBody {
    /// Body name (e.g. `link_3`, `finger_left`).
    pub name: String,
    /// Index of the frame it is fixed to (into [`ArmModel::frames`]).
    pub frame: usize,
    /// Its shapes, posed in that frame.
    pub shapes: Vec<Shape>,
}

/// Options of the collision world.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldOptions {
    /// Clearance of every pair without its own \[m\] (default 0.005).
    pub default_clearance: f64,
}

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            default_clearance: 0.005,
        }
    }
}

/// Two bodies closer than their clearance.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Contact {
    /// First body (a robot body).
    pub a: String,
    /// Second body (a robot body or an obstacle).
    pub b: String,
}

/// Signed distance between two bodies with witness points, for an optimiser.
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceReport {
    /// Signed distance \[m\]; negative = penetration depth.
    pub distance: f64,
    /// Clearance required between the two bodies \[m\].
    pub clearance: f64,
    /// First body (always a robot or carried body).
    pub body_a: String,
    /// Second body.
    pub body_b: String,
    /// Witness point on `body_a`, in the base frame \[m\].
    pub point_a: Point3<f64>,
    /// Witness point on `body_b`, in the base frame \[m\].
    pub point_b: Point3<f64>,
    /// Frame of the chain `body_a` is fixed to (for the Jacobian at `point_a`).
    pub frame_a: usize,
    /// Frame of the chain `body_b` is fixed to, `None` for a static obstacle.
    pub frame_b: Option<usize>,
}

/// The collision world. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct CollisionWorld {
    model: Arc<dyn ArmModel>,
    options: WorldOptions,
    /// Moving bodies: the robot's, then the carried object (if any) last.
    moving: Vec<Body>,
    link_count: usize,
    obstacles: Vec<Body>,
    allowed: BTreeSet<(String, String)>,
    clearances: BTreeMap<(String, String), f64>,
    tool_frame: usize,
    lower: Joints,
    upper: Joints,
    /// Frame whose origin lies on each joint's axis.
    child_frame: [usize; 6],
    /// Each joint's axis in its child frame.
    joint_axes: [nalgebra::Vector3<f64>; 6],
    /// Distance between consecutive frame origins (constant for revolute chains) \[m\].
    link_lengths: Vec<f64>,
    // Derived from the above by `rebuild`.
    static_pairs: Vec<Pair>,
    self_pairs: Vec<Pair>,
    joint_reach: Joints,
    /// Per moving body, its reach from each joint's axis (0 when the joint does not move it).
    body_reach: Vec<Joints>,
    /// Per tested pair (static pairs, then self pairs), how far its bodies can approach per
    /// radian of each joint [m/rad] (the pair rates of a unit step of each joint), made when
    /// first asked for (by the certificates) after each rebuild.
    pair_weights: std::sync::OnceLock<Vec<Joints>>,
    /// Which scene the pair lists are of: a number no other rebuild of any world was given
    /// (a clone keeps it: the same pairs), so a proof cache knows when its pair ids are stale.
    scene: u64,
}

fn key(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.to_string(), b.to_string())
    } else {
        (b.to_string(), a.to_string())
    }
}

/// Checks that joint values are finite.
pub(crate) fn finite_joints(q: &Joints) -> Result<(), WorldError> {
    for (joint, &value) in q.iter().enumerate() {
        if !value.is_finite() {
            return Err(WorldError::NonFiniteJoint { joint, value });
        }
    }
    Ok(())
}

impl CollisionWorld {
    /// Builds a world from a kinematic model and the geometry fixed to its frames. The tool
    /// frame (where [`attach`](Self::attach) fixes a carried object) is the last frame.
    ///
    /// Bodies on the same frame, and bodies on frames up to two apart among the frames that
    /// carry geometry (e.g. `link_4`–`link_6`, `base_link`–`link_2`, the gripper with `link_5`),
    /// are allowed to touch: the convex enclosures of consecutive and next-but-one links
    /// overlap around their shared joints, and the joint limits of a real arm keep those
    /// links apart. [`disallow`](Self::disallow) tests such a pair again.
    ///
    /// # Errors
    /// Bad shapes (sizes, poses), duplicate names, frames out of range, a chain that is not a
    /// revolute serial chain, a negative clearance.
    pub fn from_model(
        model: Arc<dyn ArmModel>,
        links: &[LinkBody],
        options: WorldOptions,
    ) -> Result<CollisionWorld, WorldError> {
        let c = options.default_clearance;
        if !(c.is_finite() && c >= 0.0) {
            return Err(WorldError::InvalidOption {
                option: "default_clearance",
                value: c,
                expected: "finite and ≥ 0 [m]",
            });
        }
        let n = model.frame_count();
        let mut moving = Vec::new();
        let mut names = BTreeSet::new();
        for link in links {
            if link.frame >= n {
                return Err(WorldError::InvalidOption {
                    option: "link frame index",
                    value: link.frame as f64,
                    expected: "an index into the chain's frames",
                });
            }
            if !names.insert(link.name.clone()) {
                return Err(WorldError::DuplicateBody {
                    name: link.name.clone(),
                });
            }
            moving.push(Body::new(&link.name, Some(link.frame), &link.shapes)?);
        }
        let (child_frame, joint_axes, link_lengths) = analyse_chain(model.as_ref())?;
        let mut world = CollisionWorld {
            lower: model.lower_limits(),
            upper: model.upper_limits(),
            tool_frame: n - 1,
            model,
            options,
            link_count: moving.len(),
            moving,
            obstacles: Vec::new(),
            allowed: BTreeSet::new(),
            clearances: BTreeMap::new(),
            child_frame,
            joint_axes,
            link_lengths,
            static_pairs: Vec::new(),
            self_pairs: Vec::new(),
            joint_reach: [0.0; 6],
            body_reach: Vec::new(),
            pair_weights: std::sync::OnceLock::new(),
            scene: 0,
        };
        // Adjacent links: frames at most two apart among those that carry geometry.
        let mut geometric: Vec<usize> = world.moving.iter().filter_map(|b| b.frame).collect();
        geometric.sort_unstable();
        geometric.dedup();
        let rank = |f: usize| geometric.binary_search(&f).unwrap_or(0);
        let mut adjacent = Vec::new();
        for (i, a) in world.moving.iter().enumerate() {
            for b in &world.moving[i + 1..] {
                let (fa, fb) = (a.frame.unwrap_or(0), b.frame.unwrap_or(0));
                if rank(fa).abs_diff(rank(fb)) <= 2 {
                    adjacent.push(key(&a.name, &b.name));
                }
            }
        }
        world.allowed.extend(adjacent);
        world.rebuild();
        Ok(world)
    }

    /// Builds the world of a robot: its links (from its description) and its gripper at the
    /// given opening \[m\] (parts named as `robots::GRIPPER_PARTS`, fixed to tool0).
    ///
    /// # Errors
    /// As [`from_model`](Self::from_model).
    pub fn new(
        robot: &robots::Robot,
        gripper_opening: f64,
        options: WorldOptions,
    ) -> Result<CollisionWorld, WorldError> {
        let mut links: Vec<LinkBody> = robot
            .links
            .iter()
            .filter(|l| !l.shapes.is_empty())
            .map(|l| LinkBody {
                name: l.link.clone(),
                frame: l.frame,
                shapes: l.shapes.clone(),
            })
            .collect();
        let tool0 = robot.chain.frame_names().len() - 1;
        for (name, shape) in robots::GRIPPER_PARTS
            .iter()
            .zip(robot.tool.gripper.shapes(gripper_opening))
        {
            links.push(LinkBody {
                name: name.to_string(),
                frame: tool0,
                shapes: vec![shape],
            });
        }
        CollisionWorld::from_model(Arc::new(robot.clone()), &links, options)
    }

    /// The kinematic model.
    pub fn model(&self) -> &Arc<dyn ArmModel> {
        &self.model
    }

    /// The options the world was built with.
    pub fn options(&self) -> &WorldOptions {
        &self.options
    }

    /// Lower joint limits \[rad\].
    pub fn lower_limits(&self) -> Joints {
        self.lower
    }

    /// Upper joint limits \[rad\].
    pub fn upper_limits(&self) -> Joints {
        self.upper
    }

    /// Names of all bodies: robot bodies, the carried object, then obstacles.
    pub fn body_names(&self) -> Vec<&str> {
        self.moving
            .iter()
            .chain(&self.obstacles)
            .map(|b| b.name.as_str())
            .collect()
    }

    fn has_body(&self, name: &str) -> bool {
        self.moving
            .iter()
            .chain(&self.obstacles)
            .any(|b| b.name == name)
    }

    pub(crate) fn contact_names(&self, c: (usize, usize, bool)) -> Contact {
        Contact {
            a: self.moving[c.0].name.clone(),
            b: if c.2 {
                self.moving[c.1].name.clone()
            } else {
                self.obstacles[c.1].name.clone()
            },
        }
    }

    /// Checks that `q` is finite and within the joint limits.
    ///
    /// # Errors
    /// [`WorldError::NonFiniteJoint`], [`WorldError::JointOutOfLimits`].
    pub fn check_limits(&self, q: &Joints) -> Result<(), WorldError> {
        finite_joints(q)?;
        for (j, &value) in q.iter().enumerate() {
            if value < self.lower[j] - 1e-12 || value > self.upper[j] + 1e-12 {
                return Err(WorldError::JointOutOfLimits {
                    joint: j,
                    value,
                    lower: self.lower[j],
                    upper: self.upper[j],
                });
            }
        }
        Ok(())
    }
}

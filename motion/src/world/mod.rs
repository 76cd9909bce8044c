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
//! # Geometry of rings
//! A disc with a hole (threaded on a bar) is a set of boxes around its axis, see
//! [`ring_shapes`]: a superset of the true ring whose hole shrinks by the factor
//! `cos(π/segments)` and whose outside grows by `1/cos(π/segments)`.

mod box_proof;
mod error;
mod motion_check;
mod robot_types;
mod shape;
mod swept;

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use nalgebra::{Isometry3, Point3};

pub use error::WorldError;
pub use motion_check::{MotionCheck, MotionCollision, PairCertificates};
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

/// A static obstacle: one or more shapes posed in the robot base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Obstacle name (e.g. `table`, `bar 2`, `disc 3`).
    pub name: String,
    /// Its shapes, posed in the robot base frame.
    pub shapes: Vec<Shape>,
}

impl Obstacle {
    /// An obstacle made of one shape.
    pub fn new(name: impl Into<String>, shape: Shape) -> Obstacle {
        Obstacle {
            name: name.into(),
            shapes: vec![shape],
        }
    }

    /// A box of the given half extents \[m\].
    pub fn cuboid(
        name: impl Into<String>,
        pose: Isometry3<f64>,
        half_extents: nalgebra::Vector3<f64>,
    ) -> Obstacle {
        Obstacle::new(
            name,
            Shape {
                pose,
                primitive: Primitive::Cuboid { half_extents },
            },
        )
    }

    /// A cylinder along the pose's z axis \[m\].
    pub fn cylinder(
        name: impl Into<String>,
        pose: Isometry3<f64>,
        half_height: f64,
        radius: f64,
    ) -> Obstacle {
        Obstacle::new(
            name,
            Shape {
                pose,
                primitive: Primitive::Cylinder {
                    half_height,
                    radius,
                },
            },
        )
    }

    /// A ring (disc with a hole) along the pose's z axis, as [`ring_shapes`] with 16 segments.
    ///
    /// # Errors
    /// [`WorldError::InvalidRing`] when the hole is not smaller than the outside, and
    /// [`WorldError::InvalidSize`] for a non-finite or non-positive size.
    pub fn ring(
        name: impl Into<String>,
        pose: Isometry3<f64>,
        half_height: f64,
        inner_radius: f64,
        outer_radius: f64,
    ) -> Result<Obstacle, WorldError> {
        let name = name.into();
        for (what, v) in [
            ("ring half height", half_height),
            ("ring outer radius", outer_radius),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(WorldError::InvalidSize {
                    body: name,
                    what,
                    value: v,
                });
            }
        }
        if !(inner_radius.is_finite() && inner_radius >= 0.0) {
            return Err(WorldError::InvalidSize {
                body: name,
                what: "ring hole radius",
                value: inner_radius,
            });
        }
        if inner_radius >= outer_radius {
            return Err(WorldError::InvalidRing {
                body: name,
                inner: inner_radius,
                outer: outer_radius,
            });
        }
        Ok(Obstacle {
            shapes: ring_shapes(&pose, half_height, inner_radius, outer_radius, 16),
            name,
        })
    }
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

#[derive(Clone, Debug)]
struct Body {
    name: String,
    /// Owning frame; `None` for a static obstacle.
    frame: Option<usize>,
    parts: Vec<Part>,
    /// Bounding sphere of the body in its frame (moving bodies).
    center: Point3<f64>,
    radius: f64,
    /// Boxes in the base frame (static bodies): the body's and each part's.
    aabb: Aabb,
    part_aabbs: Vec<Aabb>,
    /// For a body of many parts (a ring), one box around them all in its frame.
    hull: Option<Part>,
}

impl Body {
    fn new(name: &str, frame: Option<usize>, shapes: &[Shape]) -> Result<Body, WorldError> {
        if shapes.is_empty() {
            return Err(WorldError::InvalidSize {
                body: name.to_string(),
                what: "number of shapes",
                value: 0.0,
            });
        }
        let parts = shapes
            .iter()
            .map(|s| Part::from_shape(name, s))
            .collect::<Result<Vec<_>, _>>()?;
        let part_aabbs: Vec<Aabb> = parts.iter().map(Aabb::of_part).collect();
        let aabb = part_aabbs
            .iter()
            .skip(1)
            .fold(part_aabbs[0], |acc, b| acc.merged(b));
        let center = nalgebra::center(&aabb.mins, &aabb.maxs);
        let radius = parts
            .iter()
            .map(|p| (p.center - center).norm() + p.radius)
            .fold(0.0, f64::max);
        let hull = if parts.len() >= 4 {
            Some(Part::from_shape(
                name,
                &Shape {
                    pose: Isometry3::translation(center.x, center.y, center.z),
                    primitive: Primitive::Cuboid {
                        half_extents: (aabb.maxs - aabb.mins) / 2.0,
                    },
                },
            )?)
        } else {
            None
        };
        Ok(Body {
            name: name.to_string(),
            frame,
            parts,
            center,
            radius,
            aabb,
            part_aabbs,
            hull,
        })
    }

    /// The hull alone when there is one, else the parts.
    fn proxies(&self) -> &[Part] {
        self.hull.as_ref().map_or(&self.parts, std::slice::from_ref)
    }

    /// Largest distance of a point of the body from its frame origin \[m\].
    fn reach(&self) -> f64 {
        self.parts
            .iter()
            .map(|p| p.center.coords.norm() + p.radius)
            .fold(0.0, f64::max)
    }
}

/// A pair to test: a moving body and a static or moving body.
#[derive(Clone, Copy, Debug)]
struct Pair {
    a: usize,
    b: usize,
    clearance: f64,
}

thread_local! {
    /// Frame buffer of the hot checks (no allocation per check).
    static FRAMES: std::cell::RefCell<Vec<Isometry3<f64>>> = const { std::cell::RefCell::new(Vec::new()) };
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

    /// Adds a static obstacle.
    ///
    /// # Errors
    /// Bad sizes or poses, a name already used, or an overlap with another obstacle that is
    /// not allowed (touching is fine): [`WorldError::ObstaclesOverlap`] names both and the depth.
    pub fn add_obstacle(&mut self, obstacle: Obstacle) -> Result<(), WorldError> {
        if self.has_body(&obstacle.name) {
            return Err(WorldError::DuplicateBody {
                name: obstacle.name,
            });
        }
        let body = Body::new(&obstacle.name, None, &obstacle.shapes)?;
        for other in &self.obstacles {
            if self.allowed.contains(&key(&body.name, &other.name)) {
                continue;
            }
            if let Some(depth) = static_overlap(&body, other) {
                return Err(WorldError::ObstaclesOverlap {
                    a: body.name.clone(),
                    b: other.name.clone(),
                    depth,
                });
            }
        }
        self.obstacles.push(body);
        self.rebuild();
        Ok(())
    }

    /// Removes a static obstacle and returns its shapes.
    ///
    /// # Errors
    /// [`WorldError::UnknownBody`] when there is no such obstacle.
    pub fn remove_obstacle(&mut self, name: &str) -> Result<Obstacle, WorldError> {
        let i = self
            .obstacles
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| WorldError::UnknownBody {
                name: name.to_string(),
            })?;
        let body = self.obstacles.remove(i);
        self.rebuild();
        Ok(Obstacle {
            name: body.name,
            shapes: body.parts.iter().map(part_to_shape).collect(),
        })
    }

    /// Allows two bodies to touch (they are no longer tested).
    ///
    /// # Errors
    /// [`WorldError::UnknownBody`] when either is not in the world.
    pub fn allow(&mut self, a: &str, b: &str) -> Result<(), WorldError> {
        for n in [a, b] {
            if !self.has_body(n) {
                return Err(WorldError::UnknownBody {
                    name: n.to_string(),
                });
            }
        }
        self.allowed.insert(key(a, b));
        self.rebuild();
        Ok(())
    }

    /// Tests two bodies again (undoes [`allow`](Self::allow)).
    pub fn disallow(&mut self, a: &str, b: &str) {
        self.allowed.remove(&key(a, b));
        self.rebuild();
    }

    /// Whether the pair is allowed to touch.
    pub fn is_allowed(&self, a: &str, b: &str) -> bool {
        self.allowed.contains(&key(a, b))
    }

    /// Sets the clearance of one pair \[m\].
    ///
    /// # Errors
    /// Unknown bodies, or a negative or non-finite value.
    pub fn set_clearance(&mut self, a: &str, b: &str, value: f64) -> Result<(), WorldError> {
        self.set_clearances([(a, b, value)])
    }

    /// Sets the clearances of several pairs \[m\] at once (one rebuild of the pair lists
    /// instead of one per pair); nothing is changed when one of them is refused.
    ///
    /// # Errors
    /// As [`set_clearance`](Self::set_clearance), for the first pair refused.
    pub fn set_clearances<'a>(
        &mut self,
        pairs: impl IntoIterator<Item = (&'a str, &'a str, f64)>,
    ) -> Result<(), WorldError> {
        let pairs: Vec<(&str, &str, f64)> = pairs.into_iter().collect();
        for &(a, b, value) in &pairs {
            for n in [a, b] {
                if !self.has_body(n) {
                    return Err(WorldError::UnknownBody {
                        name: n.to_string(),
                    });
                }
            }
            if !(value.is_finite() && value >= 0.0) {
                return Err(WorldError::InvalidClearance {
                    a: a.to_string(),
                    b: b.to_string(),
                    value,
                });
            }
        }
        for (a, b, value) in pairs {
            self.clearances.insert(key(a, b), value);
        }
        self.rebuild();
        Ok(())
    }

    /// Clearance of a pair \[m\].
    pub fn clearance(&self, a: &str, b: &str) -> f64 {
        self.clearances
            .get(&key(a, b))
            .copied()
            .unwrap_or(self.options.default_clearance)
    }

    /// Attaches an object to the tool frame (tool0); `shapes` are posed in that frame. It may
    /// touch the bodies fixed to the same frame (gripper body, fingers). Replaces any object
    /// already attached.
    ///
    /// # Errors
    /// Bad shapes, or a name used by another body.
    pub fn attach(&mut self, name: &str, shapes: &[Shape]) -> Result<(), WorldError> {
        self.detach();
        if self.has_body(name) {
            return Err(WorldError::DuplicateBody {
                name: name.to_string(),
            });
        }
        let body = Body::new(name, Some(self.tool_frame), shapes)?;
        let same_frame: Vec<_> = self.moving[..self.link_count]
            .iter()
            .filter(|b| b.frame == Some(self.tool_frame))
            .map(|b| key(name, &b.name))
            .collect();
        self.allowed.extend(same_frame);
        self.moving.push(body);
        self.rebuild();
        Ok(())
    }

    /// Detaches the carried object, if any, and returns its name and shapes (in tool0).
    pub fn detach(&mut self) -> Option<(String, Vec<Shape>)> {
        if self.moving.len() == self.link_count {
            return None;
        }
        let body = self.moving.pop()?;
        let tool = self.tool_frame;
        let same: Vec<_> = self.moving[..self.link_count]
            .iter()
            .filter(|b| b.frame == Some(tool))
            .map(|b| key(&body.name, &b.name))
            .collect();
        for k in same {
            self.allowed.remove(&k);
        }
        self.rebuild();
        Some((
            body.name.clone(),
            body.parts.iter().map(part_to_shape).collect(),
        ))
    }

    /// Picks a static obstacle up: removes it from the world and attaches it to the tool at
    /// the configuration `q` (its pose relative to tool0 is kept).
    ///
    /// # Errors
    /// Unknown obstacle, non-finite joints.
    pub fn attach_obstacle(&mut self, name: &str, q: &Joints) -> Result<(), WorldError> {
        finite_joints(q)?;
        let tool = self.frame_pose(q, self.tool_frame);
        let obstacle = self.remove_obstacle(name)?;
        let shapes: Vec<Shape> = obstacle
            .shapes
            .iter()
            .map(|s| Shape {
                pose: tool.inv_mul(&s.pose),
                primitive: s.primitive,
            })
            .collect();
        self.attach(name, &shapes)
    }

    /// Puts the carried object down: detaches it and adds it as a static obstacle at its pose
    /// at configuration `q`. Returns its name.
    ///
    /// # Errors
    /// Nothing attached ([`WorldError::UnknownBody`] with the name `attached object`),
    /// non-finite joints, or an overlap with another obstacle.
    pub fn detach_to_world(&mut self, q: &Joints) -> Result<String, WorldError> {
        finite_joints(q)?;
        let tool = self.frame_pose(q, self.tool_frame);
        let (name, shapes) = self.detach().ok_or_else(|| WorldError::UnknownBody {
            name: "attached object".to_string(),
        })?;
        let shapes = shapes
            .into_iter()
            .map(|s| Shape {
                pose: tool * s.pose,
                primitive: s.primitive,
            })
            .collect();
        self.add_obstacle(Obstacle {
            name: name.clone(),
            shapes,
        })?;
        Ok(name)
    }

    /// Name of the carried object, if any.
    pub fn attached(&self) -> Option<&str> {
        (self.moving.len() > self.link_count).then(|| self.moving[self.link_count].name.as_str())
    }

    fn frame_pose(&self, q: &Joints, frame: usize) -> Isometry3<f64> {
        let mut frames = Vec::with_capacity(self.model.frame_count());
        self.model.frames(q, &mut frames);
        frames[frame]
    }

    /// Per joint, a bound on the distance of any point of the robot or the carried object
    /// from that joint's axis \[m\] (configuration independent: the sum of the chain's link
    /// lengths out to the body plus the body's reach).
    pub fn joint_reach(&self) -> Joints {
        self.joint_reach
    }

    /// Bound on how far any point of the robot or the carried object can move along the
    /// straight joint-space segment from `q0` to `q1`: `Σ |Δq_j| · reach_j` \[m\].
    pub fn displacement_bound(&self, q0: &Joints, q1: &Joints) -> f64 {
        (0..6)
            .map(|j| (q1[j] - q0[j]).abs() * self.joint_reach[j])
            .sum()
    }

    fn rebuild(&mut self) {
        // The allowed pairs and clearances by body index (moving bodies, then obstacles):
        // entries naming bodies not in the world are kept but do not apply.
        let nm = self.moving.len();
        let n = nm + self.obstacles.len();
        let index: BTreeMap<&str, usize> = self
            .moving
            .iter()
            .chain(&self.obstacles)
            .enumerate()
            .map(|(i, b)| (b.name.as_str(), i))
            .collect();
        let mut allowed = vec![false; n * n];
        let mut clearance = vec![self.options.default_clearance; n * n];
        let slot = |a: &str, b: &str| Some((*index.get(a)?, *index.get(b)?));
        for (a, b) in &self.allowed {
            if let Some((i, j)) = slot(a, b) {
                allowed[i * n + j] = true;
                allowed[j * n + i] = true;
            }
        }
        for ((a, b), v) in &self.clearances {
            if let Some((i, j)) = slot(a, b) {
                clearance[i * n + j] = *v;
                clearance[j * n + i] = *v;
            }
        }
        let mut static_pairs = Vec::new();
        let mut self_pairs = Vec::new();
        for i in 0..nm {
            for j in 0..self.obstacles.len() {
                let k = i * n + nm + j;
                if !allowed[k] {
                    static_pairs.push(Pair {
                        a: i,
                        b: j,
                        clearance: clearance[k],
                    });
                }
            }
            for j in i + 1..nm {
                let k = i * n + j;
                if !allowed[k] {
                    self_pairs.push(Pair {
                        a: i,
                        b: j,
                        clearance: clearance[k],
                    });
                }
            }
        }
        self.static_pairs = static_pairs;
        self.self_pairs = self_pairs;
        self.body_reach = self
            .moving
            .iter()
            .map(|body| {
                let f = body.frame.unwrap_or(0);
                std::array::from_fn(|j| {
                    let child = self.child_frame[j];
                    if f < child {
                        0.0
                    } else {
                        self.link_lengths[child..f].iter().sum::<f64>() + body.reach()
                    }
                })
            })
            .collect();
        self.joint_reach =
            std::array::from_fn(|j| self.body_reach.iter().map(|r| r[j]).fold(0.0, f64::max));
    }

    /// The first pair of bodies closer than their clearance at `q`, or `None` when `q` is
    /// free. Non-finite joint values count as a collision (with both names
    /// `non-finite joints`). Joint limits are not checked here.
    pub fn in_collision(&self, q: &Joints) -> Option<Contact> {
        if finite_joints(q).is_err() {
            return Some(Contact {
                a: "non-finite joints".to_string(),
                b: "non-finite joints".to_string(),
            });
        }
        let mut frames = Vec::with_capacity(16);
        self.model.frames(q, &mut frames);
        self.first_contact(&frames).map(|(a, b, is_self)| Contact {
            a: self.moving[a].name.clone(),
            b: if is_self {
                self.moving[b].name.clone()
            } else {
                self.obstacles[b].name.clone()
            },
        })
    }

    /// Whether `q` is free of collisions (same as `in_collision(q).is_none()`).
    pub fn is_free(&self, q: &Joints) -> bool {
        if finite_joints(q).is_err() {
            return false;
        }
        FRAMES.with(|cell| {
            let mut frames = cell.borrow_mut();
            self.model.frames(q, &mut frames);
            self.first_contact(&frames).is_none()
        })
    }

    /// Core check on precomputed frames: (moving index, other index, other is moving).
    pub(crate) fn first_contact(&self, frames: &[Isometry3<f64>]) -> Option<(usize, usize, bool)> {
        self.first_contact_with(frames, |_| 0.0, |_| 0.0)
    }

    /// [`first_contact`](Self::first_contact) with each pair's clearance grown by `extra`
    /// of the pair (an obstacle pair's, a robot–robot pair's) \[m\].
    fn first_contact_with(
        &self,
        frames: &[Isometry3<f64>],
        static_extra: impl Fn(&Pair) -> f64,
        self_extra: impl Fn(&Pair) -> f64,
    ) -> Option<(usize, usize, bool)> {
        let mut centers = [Point3::origin(); 32];
        let count = self.moving.len().min(32);
        for (c, body) in centers.iter_mut().zip(&self.moving) {
            *c = frames[body.frame.unwrap_or(0)] * body.center;
        }
        let center = |i: usize| {
            if i < count {
                centers[i]
            } else {
                frames[self.moving[i].frame.unwrap_or(0)] * self.moving[i].center
            }
        };
        for p in &self.static_pairs {
            let a = &self.moving[p.a];
            let b = &self.obstacles[p.b];
            let need = p.clearance + static_extra(p);
            if b.aabb.sphere_gap(&center(p.a), a.radius) >= need {
                continue;
            }
            let fa = &frames[a.frame.unwrap_or(0)];
            for pa in &a.parts {
                let ca = fa * pa.center;
                if b.aabb.sphere_gap(&ca, pa.radius) >= need {
                    continue;
                }
                let mut pose_a = None;
                for (pb, bb) in b.parts.iter().zip(&b.part_aabbs) {
                    if bb.sphere_gap(&ca, pa.radius) >= need {
                        continue;
                    }
                    let pose = *pose_a.get_or_insert_with(|| fa * pa.local);
                    if pa.within(&pose, pb, &pb.local, need) {
                        return Some((p.a, p.b, false));
                    }
                }
            }
        }
        for p in &self.self_pairs {
            let a = &self.moving[p.a];
            let b = &self.moving[p.b];
            let need = p.clearance + self_extra(p);
            if sphere_gap(&center(p.a), a.radius, &center(p.b), b.radius) >= need {
                continue;
            }
            let fa = &frames[a.frame.unwrap_or(0)];
            let fb = &frames[b.frame.unwrap_or(0)];
            for pa in &a.parts {
                let ca = fa * pa.center;
                if sphere_gap(&ca, pa.radius, &center(p.b), b.radius) >= need {
                    continue;
                }
                for pb in &b.parts {
                    let cb = fb * pb.center;
                    if sphere_gap(&ca, pa.radius, &cb, pb.radius) >= need {
                        continue;
                    }
                    if pa.within(&(fa * pa.local), pb, &(fb * pb.local), need) {
                        return Some((p.a, p.b, true));
                    }
                }
            }
        }
        None
    }

    /// Minimum signed distance between any pair of bodies that is not allowed to touch, with
    /// its witness points; `None` when no pair is tested. Non-finite joints give an error.
    ///
    /// # Errors
    /// [`WorldError::NonFiniteJoint`].
    pub fn distance(&self, q: &Joints) -> Result<Option<DistanceReport>, WorldError> {
        Ok(self.closest(q, f64::INFINITY, true)?.into_iter().next())
    }

    /// Every pair of bodies (not allowed to touch) whose signed distance is below
    /// `max_distance` \[m\] at `q`, one entry per pair (its closest parts), sorted by distance.
    /// This is the input of linearised distance constraints: the Jacobian of `frame_a` at
    /// `point_a` (and of `frame_b` at `point_b` for a robot–robot pair) gives the constraint
    /// gradient along `point_b - point_a`.
    ///
    /// # Errors
    /// [`WorldError::NonFiniteJoint`].
    pub fn closest_pairs(
        &self,
        q: &Joints,
        max_distance: f64,
    ) -> Result<Vec<DistanceReport>, WorldError> {
        self.closest(q, max_distance, false)
    }

    /// The closest pair of bodies (not allowed to touch) closer than `max_distance` \[m\] at
    /// `q`, the pairs of body `excluded` not counted: the first of the closest in
    /// [`closest_pairs`](Self::closest_pairs)' order that does not name it, or `None`. Cheaper
    /// than `closest_pairs` (each pair's distance is only computed below the least so far).
    ///
    /// # Errors
    /// [`WorldError::NonFiniteJoint`].
    pub fn closest_excluding(
        &self,
        q: &Joints,
        max_distance: f64,
        excluded: Option<&str>,
    ) -> Result<Option<DistanceReport>, WorldError> {
        finite_joints(q)?;
        let mut frames = Vec::with_capacity(16);
        self.model.frames(q, &mut frames);
        let mut best: Option<DistanceReport> = None;
        for (p, is_self) in self.tested_pairs() {
            let a = &self.moving[p.a];
            let b = if is_self {
                &self.moving[p.b]
            } else {
                &self.obstacles[p.b]
            };
            if excluded.is_some_and(|e| a.name == e || b.name == e) {
                continue;
            }
            let cap = best.as_ref().map_or(max_distance, |r| r.distance);
            let ca = frames[a.frame.unwrap_or(0)] * a.center;
            let lb = match b.frame {
                Some(f) => sphere_gap(&ca, a.radius, &(frames[f] * b.center), b.radius),
                None => b.aabb.sphere_gap(&ca, a.radius),
            };
            if lb >= cap {
                continue;
            }
            if let Some(r) = self.pair_distance(&frames, p, is_self, cap) {
                best = Some(r);
            }
        }
        Ok(best)
    }

    fn closest(
        &self,
        q: &Joints,
        max_distance: f64,
        only_min: bool,
    ) -> Result<Vec<DistanceReport>, WorldError> {
        finite_joints(q)?;
        let mut frames = Vec::with_capacity(16);
        self.model.frames(q, &mut frames);
        // Candidate pairs with a lower bound from the body-level volumes.
        let pairs = self.tested_pairs();
        let mut bounds: Vec<(f64, &Pair, bool)> =
            Vec::with_capacity(self.static_pairs.len() + self.self_pairs.len());
        for (p, is_self) in pairs {
            let a = &self.moving[p.a];
            let ca = frames[a.frame.unwrap_or(0)] * a.center;
            let lb = if is_self {
                let b = &self.moving[p.b];
                sphere_gap(
                    &ca,
                    a.radius,
                    &(frames[b.frame.unwrap_or(0)] * b.center),
                    b.radius,
                )
            } else {
                self.obstacles[p.b].aabb.sphere_gap(&ca, a.radius)
            };
            if lb < max_distance {
                bounds.push((lb, p, is_self));
            }
        }
        let mut out: Vec<DistanceReport> = Vec::new();
        if only_min {
            // Closest bound first, so that its exact distance prunes most of the others.
            if let Some(k) = (0..bounds.len()).min_by(|&i, &j| bounds[i].0.total_cmp(&bounds[j].0))
            {
                bounds.swap(0, k);
            }
        }
        let mut best = max_distance;
        for &(lb, p, is_self) in &bounds {
            let cap = if only_min { best } else { max_distance };
            if lb >= cap {
                continue;
            }
            if let Some(r) = self.pair_distance(&frames, p, is_self, cap) {
                if only_min {
                    best = r.distance;
                    out.clear();
                }
                out.push(r);
            }
        }
        out.sort_by(|x, y| x.distance.total_cmp(&y.distance));
        Ok(out)
    }

    /// Exact signed distance of one pair (its closest parts), if below `cap`.
    fn pair_distance(
        &self,
        frames: &[Isometry3<f64>],
        p: &Pair,
        is_self: bool,
        cap: f64,
    ) -> Option<DistanceReport> {
        let a = &self.moving[p.a];
        let fa = &frames[a.frame.unwrap_or(0)];
        let b = if is_self {
            &self.moving[p.b]
        } else {
            &self.obstacles[p.b]
        };
        let fb = b
            .frame
            .map(|f| frames[f])
            .unwrap_or_else(Isometry3::identity);
        let mut best: Option<(f64, Point3<f64>, Point3<f64>)> = None;
        for pa in &a.parts {
            let ca = fa * pa.center;
            for (k, pb) in b.parts.iter().enumerate() {
                let limit = best.map_or(cap, |b| b.0);
                let lb = if is_self {
                    sphere_gap(&ca, pa.radius, &(fb * pb.center), pb.radius)
                } else {
                    b.part_aabbs[k].sphere_gap(&ca, pa.radius)
                };
                if lb >= limit {
                    continue;
                }
                if let Some(r) = pa.signed_distance(&(fa * pa.local), pb, &(fb * pb.local), limit) {
                    if r.0 < limit {
                        best = Some(r);
                    }
                }
            }
        }
        best.map(|(distance, point_a, point_b)| DistanceReport {
            distance,
            clearance: p.clearance,
            body_a: a.name.clone(),
            body_b: b.name.clone(),
            point_a,
            point_b,
            frame_a: a.frame.unwrap_or(0),
            frame_b: b.frame,
        })
    }

    /// The Jacobian of a point fixed to chain frame `frame` at configuration `q`: column `j`
    /// is the velocity of `point` (base frame \[m\]) per unit velocity of joint `j` [m/rad];
    /// zero for the joints that do not move that frame. With a [`DistanceReport`], the
    /// gradient of its distance is `nᵀ (J_b − J_a)` with `n = (point_b − point_a)/|…|`
    /// (`J_b = 0` for an obstacle), which linearises `distance ≥ clearance` for an optimiser.
    pub fn point_jacobian(
        &self,
        q: &Joints,
        frame: usize,
        point: &Point3<f64>,
    ) -> nalgebra::Matrix3x6<f64> {
        let mut frames = Vec::with_capacity(16);
        self.model.frames(q, &mut frames);
        let mut jac = nalgebra::Matrix3x6::zeros();
        for j in 0..6 {
            let c = self.child_frame[j];
            if c > frame || c >= frames.len() {
                continue;
            }
            let axis = frames[c].rotation * self.joint_axes[j];
            let origin = Point3::from(frames[c].translation.vector);
            jac.set_column(j, &axis.cross(&(point - origin)));
        }
        jac
    }

    /// Every tested body pair: the robot against the world (`false`), then the robot's self
    /// pairs (`true`).
    fn tested_pairs(&self) -> impl Iterator<Item = (&Pair, bool)> {
        self.static_pairs
            .iter()
            .map(|p| (p, false))
            .chain(self.self_pairs.iter().map(|p| (p, true)))
    }

    /// Visits every part pair of every tested body pair with its exact signed distance, no
    /// bounding volumes, until `visit` returns `true`.
    fn brute_force(&self, q: &Joints, mut visit: impl FnMut(f64, &Pair, &Body, &Body) -> bool) {
        let mut frames = Vec::with_capacity(16);
        self.model.frames(q, &mut frames);
        let pairs = self.tested_pairs();
        for (p, is_self) in pairs {
            let a = &self.moving[p.a];
            let b = if is_self {
                &self.moving[p.b]
            } else {
                &self.obstacles[p.b]
            };
            let fa = frames[a.frame.unwrap_or(0)];
            let fb = b
                .frame
                .map(|f| frames[f])
                .unwrap_or_else(Isometry3::identity);
            for pa in &a.parts {
                for pb in &b.parts {
                    let d = pa
                        .signed_distance(&(fa * pa.local), pb, &(fb * pb.local), 1e9)
                        .map_or(f64::INFINITY, |r| r.0);
                    if visit(d, p, a, b) {
                        return;
                    }
                }
            }
        }
    }

    /// A brute-force reference for [`in_collision`](Self::in_collision): exact distances of
    /// every part pair of every tested body pair, no bounding volumes. For tests and benches.
    pub fn in_collision_brute_force(&self, q: &Joints) -> Option<Contact> {
        let mut found = None;
        self.brute_force(q, |d, p, a, b| {
            if d < p.clearance {
                found = Some(Contact {
                    a: a.name.clone(),
                    b: b.name.clone(),
                });
            }
            found.is_some()
        });
        found
    }

    /// A brute-force reference for [`distance`](Self::distance): the minimum signed distance
    /// over every part pair of every tested body pair, with the two bodies. For tests and
    /// benches.
    pub fn distance_brute_force(&self, q: &Joints) -> Option<(f64, String, String)> {
        let mut best: Option<(f64, String, String)> = None;
        self.brute_force(q, |d, _, a, b| {
            if best.as_ref().is_none_or(|x| d < x.0) {
                best = Some((d, a.name.clone(), b.name.clone()));
            }
            false
        });
        best
    }

    /// Per tested pair, how fast its bodies can approach each other along the segment
    /// `q0 → q1` [m per unit of the segment parameter]: for an obstacle pair, the
    /// displacement bound of the robot body; for a robot–robot pair, that of the outer body
    /// relative to the inner one (only the joints between their frames count).
    pub(crate) fn pair_rates(&self, q0: &Joints, q1: &Joints) -> (Vec<f64>, Vec<f64>) {
        let dq: Joints = std::array::from_fn(|j| (q1[j] - q0[j]).abs());
        let static_rates = self
            .static_pairs
            .iter()
            .map(|p| self.pair_rate(p, false, &dq))
            .collect();
        let self_rates = self
            .self_pairs
            .iter()
            .map(|p| self.pair_rate(p, true, &dq))
            .collect();
        (static_rates, self_rates)
    }

    /// How far the two bodies of pair `p` (a robot–robot pair when `is_self`) can approach
    /// each other when each joint `j` moves by at most `dq[j]` \[m\] (see
    /// [`pair_rates`](Self::pair_rates)).
    fn pair_rate(&self, p: &Pair, is_self: bool, dq: &Joints) -> f64 {
        let rate = |m: usize, after: usize| -> f64 {
            (0..6)
                .filter(|&j| self.child_frame[j] > after || after == usize::MAX)
                .map(|j| dq[j] * self.body_reach[m][j])
                .sum()
        };
        if !is_self {
            return rate(p.a, usize::MAX);
        }
        let (fa, fb) = (
            self.moving[p.a].frame.unwrap_or(0),
            self.moving[p.b].frame.unwrap_or(0),
        );
        if fa <= fb {
            rate(p.b, fa)
        } else {
            rate(p.a, fb)
        }
    }

    /// How far (in the segment parameter, at most `dt_cap`) the motion can go on from this
    /// state with every pair keeping its clearance, given each pair's approach rate; `Err`
    /// with the pair when the state itself is in collision.
    pub(crate) fn free_step(
        &self,
        frames: &[Isometry3<f64>],
        static_rates: &[f64],
        self_rates: &[f64],
        dt_cap: f64,
    ) -> Result<f64, (usize, usize, bool)> {
        let mut best = dt_cap;
        for (p, &rate) in self.static_pairs.iter().zip(static_rates) {
            let a = &self.moving[p.a];
            let b = &self.obstacles[p.b];
            let fa = &frames[a.frame.unwrap_or(0)];
            let need = p.clearance + rate * best;
            if b.aabb.sphere_gap(&(fa * a.center), a.radius) >= need {
                continue;
            }
            for pa in &a.parts {
                let ca = fa * pa.center;
                let need = p.clearance + rate * best;
                if b.aabb.sphere_gap(&ca, pa.radius) >= need {
                    continue;
                }
                let pose_a = fa * pa.local;
                for (pb, bb) in b.parts.iter().zip(&b.part_aabbs) {
                    let need = p.clearance + rate * best;
                    if bb.sphere_gap(&ca, pa.radius) >= need {
                        continue;
                    }
                    // A boolean GJK proves most pairs clear of the whole look-ahead cheaply.
                    if !pa.within(&pose_a, pb, &pb.local, need) {
                        continue;
                    }
                    match pa.signed_distance(&pose_a, pb, &pb.local, need) {
                        Some((d, _, _)) if d < p.clearance => return Err((p.a, p.b, false)),
                        Some((d, _, _)) if rate > 0.0 => best = best.min((d - p.clearance) / rate),
                        _ => {}
                    }
                }
            }
        }
        for (p, &rate) in self.self_pairs.iter().zip(self_rates) {
            let a = &self.moving[p.a];
            let b = &self.moving[p.b];
            let fa = &frames[a.frame.unwrap_or(0)];
            let fb = &frames[b.frame.unwrap_or(0)];
            let need = p.clearance + rate * best;
            if sphere_gap(&(fa * a.center), a.radius, &(fb * b.center), b.radius) >= need {
                continue;
            }
            for pa in &a.parts {
                let ca = fa * pa.center;
                for pb in &b.parts {
                    let need = p.clearance + rate * best;
                    if sphere_gap(&ca, pa.radius, &(fb * pb.center), pb.radius) >= need {
                        continue;
                    }
                    let (pose_a, pose_b) = (fa * pa.local, fb * pb.local);
                    if !pa.within(&pose_a, pb, &pose_b, need) {
                        continue;
                    }
                    match pa.signed_distance(&pose_a, pb, &pose_b, need) {
                        Some((d, _, _)) if d < p.clearance => return Err((p.a, p.b, true)),
                        Some((d, _, _)) if rate > 0.0 => best = best.min((d - p.clearance) / rate),
                        _ => {}
                    }
                }
            }
        }
        Ok(best.max(0.0))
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

fn part_to_shape(p: &Part) -> Shape {
    use parry3d_f64::shape::Segment;
    use shape::Core;
    match &p.core {
        Core::Segment(Segment { a, b }) if a == b => Shape {
            pose: p.local * Isometry3::translation(a.x, a.y, a.z),
            primitive: Primitive::Sphere { radius: p.margin },
        },
        Core::Segment(s) => Shape {
            pose: p.local,
            primitive: Primitive::Capsule {
                a: s.a,
                b: s.b,
                radius: p.margin,
            },
        },
        Core::Cuboid(c) => Shape {
            pose: p.local,
            primitive: Primitive::Cuboid {
                half_extents: c.half_extents,
            },
        },
        Core::Cylinder(c) => Shape {
            // Back from parry's y axis to the description's z axis.
            pose: p.local
                * Isometry3::rotation(nalgebra::Vector3::x() * -std::f64::consts::FRAC_PI_2),
            primitive: Primitive::Cylinder {
                half_height: c.half_height,
                radius: c.radius,
            },
        },
    }
}

/// Penetration depth of two static bodies beyond a touching tolerance of 1 µm.
fn static_overlap(a: &Body, b: &Body) -> Option<f64> {
    if a.aabb
        .sphere_gap(&nalgebra::center(&b.aabb.mins, &b.aabb.maxs), 0.0)
        > (b.aabb.maxs - b.aabb.mins).norm() / 2.0
    {
        return None;
    }
    let mut deepest: Option<f64> = None;
    for pa in &a.parts {
        for pb in &b.parts {
            // a lower bound on the signed distance (also below zero: the overlap along an
            // axis is at least the penetration depth) that rules out an overlap deeper than
            // the tolerance saves the exact query (stacked rings: their faces touch)
            if shape::projected_gap(pa, &pa.local, pb, &pb.local, -1e-6) >= -1e-6 {
                continue;
            }
            if let Some((d, _, _)) = pa.signed_distance(&pa.local, pb, &pb.local, 0.0) {
                if d < -1e-6 {
                    deepest = Some(deepest.map_or(-d, |x: f64| x.max(-d)));
                }
            }
        }
    }
    deepest
}

/// Finds the frame on each joint's axis and the (constant) distances between frame origins.
#[allow(clippy::type_complexity)]
fn analyse_chain(
    model: &dyn ArmModel,
) -> Result<([usize; 6], [nalgebra::Vector3<f64>; 6], Vec<f64>), WorldError> {
    let n = model.frame_count();
    let lower = model.lower_limits();
    let upper = model.upper_limits();
    let mid: Joints = std::array::from_fn(|j| 0.5 * (lower[j] + upper[j]));
    let mut base = Vec::new();
    model.frames(&mid, &mut base);
    let mut child = [0usize; 6];
    let mut axes = [nalgebra::Vector3::z(); 6];
    let mut moved = Vec::new();
    for (j, c) in child.iter_mut().enumerate() {
        let mut q = mid;
        q[j] += 0.3;
        model.frames(&q, &mut moved);
        let first = (0..n).find(|&f| {
            let d = base[f].inv_mul(&moved[f]);
            d.rotation.angle() > 1e-9 || d.translation.vector.norm() > 1e-9
        });
        *c = first.unwrap_or(n - 1);
        // The rotation of the child frame, seen in itself, is about the joint axis.
        let rel = base[*c].rotation.inverse() * moved[*c].rotation;
        axes[j] = rel
            .axis()
            .map(|a| a.into_inner() * rel.angle().signum())
            .unwrap_or_else(nalgebra::Vector3::z);
    }
    // Distances between consecutive origins, checked constant over a few configurations.
    let lengths = |frames: &[Isometry3<f64>]| -> Vec<f64> {
        (0..n.saturating_sub(1))
            .map(|k| (frames[k + 1].translation.vector - frames[k].translation.vector).norm())
            .collect()
    };
    let reference = lengths(&base);
    let mut min = reference.clone();
    let mut max = reference.clone();
    for s in 1..6 {
        let q: Joints = std::array::from_fn(|j| {
            let t = ((s * 7 + j * 3) % 11) as f64 / 10.0;
            lower[j] + t * (upper[j] - lower[j])
        });
        model.frames(&q, &mut moved);
        for (k, l) in lengths(&moved).into_iter().enumerate() {
            min[k] = min[k].min(l);
            max[k] = max[k].max(l);
        }
    }
    for k in 0..reference.len() {
        if max[k] - min[k] > 1e-9 {
            return Err(WorldError::UnsupportedChain {
                frame: k + 1,
                min: min[k],
                max: max[k],
            });
        }
    }
    Ok((child, axes, max))
}

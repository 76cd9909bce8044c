//! Editing the scene: obstacles, allowed pairs, clearances, the carried object, and the
//! pair lists derived from them.

use nalgebra::Isometry3;

use super::{
    finite_joints, key, part_to_shape, static_overlap, Body, CollisionWorld, Joints, Obstacle,
    Pair, Shape, WorldError,
};

/// `pose` with its translation's and its quaternion's coordinates rounded to multiples of
/// `step` (the quaternion then normalised), zeros as +0.
fn rounded(pose: &Isometry3<f64>, step: f64) -> Isometry3<f64> {
    // `+ 0.0`: a coordinate rounded to zero is +0 whatever its sign was (the same bits)
    let r = |x: f64| (x / step).round() * step + 0.0;
    let t = pose.translation.vector.map(r);
    let c = pose.rotation.coords.map(r);
    Isometry3::from_parts(
        t.into(),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(c)),
    )
}

/// `pose` rounded to `step` when there is one ([`rounded`]).
fn rounded_to(pose: Isometry3<f64>, step: Option<f64>) -> Isometry3<f64> {
    step.map_or(pose, |step| rounded(&pose, step))
}

/// `step` when it is a rounding step of [`rounded`]: finite and in `(0, 1e-3]` \[m\].
fn rounding_step(step: f64) -> Result<(), WorldError> {
    match step > 0.0 && step <= 1e-3 {
        true => Ok(()),
        false => Err(WorldError::InvalidSize {
            body: "the rounding of a carried or put-down object".to_string(),
            what: "step (expected in (0, 1e-3] m)",
            value: step,
        }),
    }
}

impl CollisionWorld {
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
        let obstacle = self.take_obstacle(name)?;
        self.rebuild();
        Ok(obstacle)
    }

    /// [`remove_obstacle`](Self::remove_obstacle) without the rebuild of the pair lists: the
    /// caller rebuilds them before any query.
    fn take_obstacle(&mut self, name: &str) -> Result<Obstacle, WorldError> {
        let i = self
            .obstacles
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| WorldError::UnknownBody {
                name: name.to_string(),
            })?;
        let body = self.obstacles.remove(i);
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
        let mut changed = false;
        for (a, b, value) in pairs {
            let old = self.clearances.insert(key(a, b), value);
            changed |= old.is_none_or(|v| v.to_bits() != value.to_bits());
        }
        // the pair lists hold the clearances: unchanged when no clearance changed
        if changed {
            self.rebuild();
        }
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
        let taken = self.take_attached()?;
        self.rebuild();
        Some(taken)
    }

    /// [`detach`](Self::detach) without the rebuild of the pair lists: the caller rebuilds
    /// them before any query.
    fn take_attached(&mut self) -> Option<(String, Vec<Shape>)> {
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
        self.pick_up(name, q, None)
    }

    /// [`attach_obstacle`](Self::attach_obstacle), each shape's pose relative to tool0
    /// rounded to `step` as [`detach_to_world_rounded`](Self::detach_to_world_rounded) rounds
    /// (each point within [`rounding_bound`](Self::rounding_bound) of where it would be): an
    /// object picked up again where it was put down, a few rounding errors apart, is then
    /// carried at the same pose bit for bit.
    ///
    /// # Errors
    /// As [`attach_obstacle`](Self::attach_obstacle), and a `step` that is not finite and in
    /// `(0, 1e-3]` ([`WorldError::InvalidSize`]).
    pub fn attach_obstacle_rounded(
        &mut self,
        name: &str,
        q: &Joints,
        step: f64,
    ) -> Result<(), WorldError> {
        rounding_step(step)?;
        self.pick_up(name, q, Some(step))
    }

    /// Picks obstacle `name` up at configuration `q`, its poses relative to tool0 rounded to
    /// `step`.
    fn pick_up(&mut self, name: &str, q: &Joints, step: Option<f64>) -> Result<(), WorldError> {
        finite_joints(q)?;
        let tool = self.frame_pose(q, self.tool_frame);
        // one rebuild of the pair lists, by `attach` (or here when it fails)
        let obstacle = self.take_obstacle(name)?;
        let shapes: Vec<Shape> = obstacle
            .shapes
            .iter()
            .map(|s| Shape {
                pose: rounded_to(tool.inv_mul(&s.pose), step),
                primitive: s.primitive,
            })
            .collect();
        let attached = self.attach(name, &shapes);
        if attached.is_err() {
            self.rebuild();
        }
        attached
    }

    /// Puts the carried object down: detaches it and adds it as a static obstacle at its pose
    /// at configuration `q`. Returns its name.
    ///
    /// # Errors
    /// Nothing attached ([`WorldError::UnknownBody`] with the name `attached object`),
    /// non-finite joints, or an overlap with another obstacle.
    pub fn detach_to_world(&mut self, q: &Joints) -> Result<String, WorldError> {
        self.put_down(q, None)
    }

    /// [`detach_to_world`](Self::detach_to_world), each shape's pose rounded to a multiple of
    /// `step`: the translation's coordinates \[m\] and the rotation's quaternion coordinates
    /// (then normalised). An object put down at the same place twice, a few rounding errors
    /// apart, then has the same pose bit for bit (so its proofs recur: see
    /// [`ProofCache`](super::ProofCache)); a shape's point moves by at most
    /// [`rounding_bound`](Self::rounding_bound) from where it would be unrounded.
    ///
    /// # Errors
    /// As [`detach_to_world`](Self::detach_to_world), and a `step` that is not finite and in
    /// `(0, 1e-3]` ([`WorldError::InvalidSize`]).
    pub fn detach_to_world_rounded(&mut self, q: &Joints, step: f64) -> Result<String, WorldError> {
        rounding_step(step)?;
        self.put_down(q, Some(step))
    }

    /// How far \[m\] a point within `radius` \[m\] of a shape's origin can move when its
    /// pose is rounded to `step` by [`detach_to_world_rounded`](Self::detach_to_world_rounded):
    /// the translation by `√3 · step / 2`, the rotation's quaternion by at most `2 · step`
    /// (rounding its four coordinates, `step` each, then normalising), so its angle by at most
    /// `4 · step` and the point by `radius` times that (twice it, with room for the floating
    /// point).
    pub fn rounding_bound(step: f64, radius: f64) -> f64 {
        0.5 * 3f64.sqrt() * step + 8.0 * step * radius
    }

    /// Puts the carried object down at configuration `q`, its poses rounded to `step`.
    fn put_down(&mut self, q: &Joints, step: Option<f64>) -> Result<String, WorldError> {
        finite_joints(q)?;
        let tool = self.frame_pose(q, self.tool_frame);
        // one rebuild of the pair lists, by `add_obstacle` (or here when it fails)
        let (name, shapes) = self
            .take_attached()
            .ok_or_else(|| WorldError::UnknownBody {
                name: "attached object".to_string(),
            })?;
        let shapes = shapes
            .into_iter()
            .map(|s| Shape {
                pose: rounded_to(tool * s.pose, step),
                primitive: s.primitive,
            })
            .collect();
        let added = self.add_obstacle(Obstacle {
            name: name.clone(),
            shapes,
        });
        if added.is_err() {
            self.rebuild();
        }
        added.map(|()| name)
    }

    /// Name of the carried object, if any.
    pub fn attached(&self) -> Option<&str> {
        (self.moving.len() > self.link_count).then(|| self.moving[self.link_count].name.as_str())
    }

    pub(super) fn frame_pose(&self, q: &Joints, frame: usize) -> Isometry3<f64> {
        let mut frames = Vec::with_capacity(self.model.frame_count());
        self.model.frames(q, &mut frames);
        frames[frame]
    }

    pub(super) fn rebuild(&mut self) {
        // The allowed pairs and clearances by body index (moving bodies, then obstacles):
        // entries naming bodies not in the world are kept but do not apply.
        let nm = self.moving.len();
        let n = nm + self.obstacles.len();
        let index: super::proof_cache::Map<&str, usize> = self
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
        self.pair_weights = std::sync::OnceLock::new();
        static SCENES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        self.scene = SCENES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
}

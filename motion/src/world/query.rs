//! Queries at one configuration: collision, distance with witness points, point Jacobians,
//! and the brute-force references of the tests.

use nalgebra::{Isometry3, Point3};

use super::{
    finite_joints, sphere_gap, Body, CollisionWorld, Contact, DistanceReport, Joints, Pair,
    WorldError,
};

thread_local! {
    /// Frame buffer of the hot checks (no allocation per check).
    static FRAMES: std::cell::RefCell<Vec<Isometry3<f64>>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl CollisionWorld {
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
        self.first_contact_with(frames, |_| 0.0, |_| 0.0, |_| false)
            .map(|(_, c)| c)
    }

    /// [`first_contact`](Self::first_contact) with each pair's clearance grown by `extra`
    /// of the pair (an obstacle pair's, a robot–robot pair's) \[m\], the pairs `p` that are
    /// `skip(p)` (static pairs, then self pairs) left out; with the pair's number `p`.
    pub(super) fn first_contact_with(
        &self,
        frames: &[Isometry3<f64>],
        static_extra: impl Fn(&Pair) -> f64,
        self_extra: impl Fn(&Pair) -> f64,
        skip: impl Fn(usize) -> bool,
    ) -> Option<(usize, (usize, usize, bool))> {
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
        for (i, p) in self.static_pairs.iter().enumerate() {
            if skip(i) {
                continue;
            }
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
                        return Some((i, (p.a, p.b, false)));
                    }
                }
            }
        }
        let ns = self.static_pairs.len();
        for (i, p) in self.self_pairs.iter().enumerate() {
            if skip(ns + i) {
                continue;
            }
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
                        return Some((ns + i, (p.a, p.b, true)));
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
        self.closest_skipping(q, max_distance, excluded, |_| false, None)
    }

    /// [`closest_excluding`](Self::closest_excluding) of the pairs `p` (static pairs, then
    /// self pairs) not `skip(p)`; every pair asked for (not skipped, not of the excluded body)
    /// pushed to `asked` when given.
    pub(super) fn closest_skipping(
        &self,
        q: &Joints,
        max_distance: f64,
        excluded: Option<&str>,
        skip: impl Fn(usize) -> bool,
        mut asked: Option<&mut Vec<usize>>,
    ) -> Result<Option<DistanceReport>, WorldError> {
        finite_joints(q)?;
        let mut frames = Vec::with_capacity(16);
        self.model.frames(q, &mut frames);
        // the excluded body by index (names are unique): a moving body, or an obstacle
        let named =
            |bodies: &[Body]| excluded.and_then(|e| bodies.iter().position(|b| b.name == e));
        let (ex_moving, ex_obstacle) = (named(&self.moving), named(&self.obstacles));
        // each moving body's bounding-sphere centre, once
        let centers: Vec<Point3<f64>> = self
            .moving
            .iter()
            .map(|b| frames[b.frame.unwrap_or(0)] * b.center)
            .collect();
        let mut best: Option<DistanceReport> = None;
        for (i, (p, is_self)) in self.tested_pairs().enumerate() {
            let skip_b = match is_self {
                true => ex_moving == Some(p.b),
                false => ex_obstacle == Some(p.b),
            };
            if ex_moving == Some(p.a) || skip_b {
                continue;
            }
            if skip(i) {
                continue;
            }
            if let Some(asked) = asked.as_deref_mut() {
                asked.push(i);
            }
            let a = &self.moving[p.a];
            let cap = best.as_ref().map_or(max_distance, |r| r.distance);
            let ca = centers[p.a];
            let lb = match is_self {
                true => sphere_gap(&ca, a.radius, &centers[p.b], self.moving[p.b].radius),
                false => self.obstacles[p.b].aabb.sphere_gap(&ca, a.radius),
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

    pub(super) fn closest(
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
    pub(super) fn pair_distance(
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
                let (pose_a, pose_b) = (fa * pa.local, fb * pb.local);
                // a lower bound from projections decides most part pairs before GJK
                if super::shape::projected_gap(pa, &pose_a, pb, &pose_b, limit) >= limit {
                    continue;
                }
                if let Some(r) = pa.signed_distance(&pose_a, pb, &pose_b, limit) {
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
    pub(super) fn tested_pairs(&self) -> impl Iterator<Item = (&Pair, bool)> {
        self.static_pairs
            .iter()
            .map(|p| (p, false))
            .chain(self.self_pairs.iter().map(|p| (p, true)))
    }

    /// Visits every part pair of every tested body pair with its exact signed distance, no
    /// bounding volumes, until `visit` returns `true`.
    pub(super) fn brute_force(
        &self,
        q: &Joints,
        mut visit: impl FnMut(f64, &Pair, &Body, &Body) -> bool,
    ) {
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
}

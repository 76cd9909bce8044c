//! Proofs of single pairs kept across the paths of one world, so that a motion that recurs
//! past bodies that did not change is not proven again.
//!
//! What a proof is of: pair `(A, B)` with clearance `c` keeps `c` over the segment from `q0`
//! to `q1` (within a slack, for [`CollisionWorld::certify_path_cached`]; at a resolution, for
//! [`CollisionWorld::check_motion_cached`]). That statement depends only on the two bodies'
//! geometry in their frames, the clearance, the kinematic model and the segment, not on the
//! other bodies of the world (a pair's proof never uses another pair). So a proof is kept
//! under
//! - the segment: both ends and the slack or resolution, bit for bit;
//! - the pair: the signature of each body (its frame and every part's core, margin and pose,
//!   bit for bit) and the clearance's bits;
//! - the model: the cache is bound to one kinematic model (the `Arc` of the world it is first
//!   used with; a world of another model empties it).
//!
//! A hit is a proof of the same statement, never an approximation: a body moved by a bit, a
//! changed clearance, another segment or slack is another key. A world's pairs are matched to
//! the cache's once per scene (every edit of the world gives it a new scene number).

use std::collections::HashMap;
use std::sync::Arc;

use super::{finite_joints, ArmModel, CollisionWorld, Joints, MotionCheck, MotionCollision};
use super::{DistanceReport, PairCertificates, WorldError};

/// What the proofs of a segment are proofs of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Kind {
    /// [`CollisionWorld::certify_path_within`]: every state within the slack.
    Certified,
    /// [`CollisionWorld::check_motion`]: the motion check at the resolution.
    Checked,
    /// [`CollisionWorld::box_free`]: every state of a box of joint values.
    Box,
}

/// A segment, bit for bit: what is proven, its two ends, and the slack (or the resolution in
/// the first element); for a box, its centre and spread (and zeros).
type SegmentKey = (Kind, [[u64; 6]; 2], [u64; 6]);

/// The hasher of the cache's maps: keys are words of bits, hashed word by word
/// (multiply–rotate, as FxHash) and mixed at the end (the finaliser of MurmurHash3), much
/// cheaper than the default SipHash on keys of 19 words. Not resistant to chosen keys, which
/// only slows a map down.
#[derive(Debug, Default, Clone, Copy)]
pub(super) struct WordHasher(u64);

impl WordHasher {
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

impl std::hash::Hasher for WordHasher {
    fn finish(&self) -> u64 {
        let mut h = self.0;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^ (h >> 33)
    }

    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.add(u64::from_le_bytes(c.try_into().expect("8 bytes")));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut w = [0u8; 8];
            w[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(w) ^ (rest.len() as u64) << 56);
        }
    }

    fn write_u8(&mut self, x: u8) {
        self.add(u64::from(x));
    }

    fn write_u32(&mut self, x: u32) {
        self.add(u64::from(x));
    }

    fn write_u64(&mut self, x: u64) {
        self.add(x);
    }

    fn write_usize(&mut self, x: usize) {
        self.add(x as u64);
    }

    fn write_isize(&mut self, x: isize) {
        self.add(x as u64);
    }
}

/// A map of the cache, with [`WordHasher`].
pub(super) type Map<K, V> = HashMap<K, V, std::hash::BuildHasherDefault<WordHasher>>;

/// The proofs of pairs by segment; see the [module docs](self).
#[derive(Debug, Default)]
pub struct ProofCache {
    model: Option<Arc<dyn ArmModel>>,
    /// Body signatures, numbered.
    bodies: Map<super::body::Signature, u32>,
    /// Pairs (body, body, clearance bits), numbered.
    pairs: Map<(u32, u32, u64), u32>,
    /// Per segment, the pairs proven on it (a bit per pair number).
    segments: Map<SegmentKey, Vec<u64>>,
    /// The scene `ids` are of.
    scene: u64,
    /// Per tested pair of that scene (static pairs, then self pairs), its number.
    ids: Vec<u32>,
    /// Scratch: per tested pair, whether it is proven on the segment at hand.
    known: Vec<bool>,
    /// Per configuration (bit for bit), a distance and the pairs (a bit per pair number)
    /// asked for there by [`CollisionWorld::closest_excluding_cached`]: each at least that
    /// far apart there.
    asked: Map<[u64; 6], (f64, Vec<u64>)>,
    /// Scratch: the pairs of one such question.
    asking: Vec<usize>,
    /// Pairs found proven here instead of being proven again (figures).
    pub hits: usize,
    /// Pair proofs kept (figures).
    pub kept: usize,
}

/// Whether pair number `id` is in `set` (a bit per pair number).
fn has_pair(set: &[u64], id: u32) -> bool {
    set.get(id as usize / 64)
        .is_some_and(|w| w >> (id % 64) & 1 == 1)
}

/// Puts pair number `id` in `set` (a bit per pair number).
fn add_pair(set: &mut Vec<u64>, id: u32) {
    let w = id as usize / 64;
    if set.len() <= w {
        set.resize(w + 1, 0);
    }
    set[w] |= 1 << (id % 64);
}

fn bits(q: &Joints) -> [u64; 6] {
    q.map(f64::to_bits)
}

impl ProofCache {
    /// Binds the cache to `world`'s model (emptied when it held another model's proofs) and
    /// numbers `world`'s pairs.
    fn prepare(&mut self, world: &CollisionWorld) {
        let same_model = self
            .model
            .as_ref()
            .is_some_and(|m| std::ptr::addr_eq(Arc::as_ptr(m), Arc::as_ptr(world.model())));
        if !same_model {
            *self = ProofCache {
                model: Some(world.model().clone()),
                hits: self.hits,
                kept: self.kept,
                ..ProofCache::default()
            };
        }
        if self.scene == world.scene && !self.ids.is_empty() {
            return;
        }
        // each body's number once (a body is in many pairs)
        let mut body = |b: &super::Body| -> u32 {
            let next = self.bodies.len() as u32;
            *self.bodies.entry(b.signature.clone()).or_insert(next)
        };
        let moving: Vec<u32> = world.moving.iter().map(&mut body).collect();
        let obstacles: Vec<u32> = world.obstacles.iter().map(&mut body).collect();
        let mut keys = Vec::with_capacity(world.static_pairs.len() + world.self_pairs.len());
        for p in &world.static_pairs {
            keys.push((moving[p.a], obstacles[p.b], p.clearance.to_bits()));
        }
        for p in &world.self_pairs {
            keys.push((moving[p.a], moving[p.b], p.clearance.to_bits()));
        }
        self.ids = keys
            .into_iter()
            .map(|k| {
                let next = self.pairs.len() as u32;
                *self.pairs.entry(k).or_insert(next)
            })
            .collect();
        self.scene = world.scene;
    }

    /// Fills `known` with the pairs proven on `key`.
    fn look_up(&mut self, key: &SegmentKey) {
        self.known.clear();
        let Some(set) = self.segments.get(key) else {
            self.known.resize(self.ids.len(), false);
            return;
        };
        let mut hits = 0;
        self.known.extend(self.ids.iter().map(|&id| {
            let hit = has_pair(set, id);
            hits += usize::from(hit);
            hit
        }));
        self.hits += hits;
    }

    /// Keeps the pairs `0..proven` of the scene as proven on `key`.
    fn keep(&mut self, key: SegmentKey, proven: usize) {
        self.keep_range(key, 0, proven);
    }

    /// Keeps the pairs `from..to` of the scene as proven on `key`.
    fn keep_range(&mut self, key: SegmentKey, from: usize, to: usize) {
        let set = self.segments.entry(key).or_default();
        for (&id, known) in self.ids[from..to].iter().zip(&self.known[from..]) {
            if *known {
                continue;
            }
            add_pair(set, id);
            self.kept += 1;
        }
    }
}

impl CollisionWorld {
    /// [`certify_path_within`](Self::certify_path_within), with the pairs `cache` holds as
    /// proven on this segment with this slack skipped, and the pairs proven here kept in it
    /// (see the [`ProofCache`] docs: a kept proof is of the same statement). The same verdict
    /// as without the cache wherever that one proves the segment, and `true` only where
    /// every pair is proven on it.
    ///
    /// # Errors
    /// As [`certify_path_within`](Self::certify_path_within).
    pub fn certify_path_cached(
        &self,
        cache: &mut ProofCache,
        certificates: &mut PairCertificates,
        path: &[Joints],
        k: usize,
        slack: &Joints,
    ) -> Result<bool, WorldError> {
        if k + 1 >= path.len() {
            return self.certify_path_within(certificates, path, k, slack);
        }
        cache.prepare(self);
        let key = (
            Kind::Certified,
            [bits(&path[k]), bits(&path[k + 1])],
            bits(slack),
        );
        cache.look_up(&key);
        let unproven = self.certify_known(certificates, path, k, slack, |p| cache.known[p])?;
        cache.keep(key, unproven.unwrap_or(cache.ids.len()));
        Ok(unproven.is_none())
    }

    /// [`check_motion`](Self::check_motion), with the pairs `cache` holds as checked on this
    /// segment at this resolution left out and, when the others are free, every pair kept as
    /// checked. Each pair then has the guarantee of `check_motion` (the states checked are
    /// chosen by the margins of the pairs checked, and never further apart than the
    /// resolution). A collision is reported as `check_motion` reports it (the check is run
    /// again over every pair).
    ///
    /// # Errors
    /// As [`check_motion`](Self::check_motion).
    pub fn check_motion_cached(
        &self,
        cache: &mut ProofCache,
        q0: &Joints,
        q1: &Joints,
        resolution: f64,
    ) -> Result<MotionCheck, WorldError> {
        let valid = |q: &Joints| finite_joints(q).is_ok();
        if !(valid(q0) && valid(q1) && resolution.is_finite() && resolution > 0.0) {
            // the error of `check_motion`
            return self.check_motion(q0, q1, resolution);
        }
        cache.prepare(self);
        let mut r = [0; 6];
        r[0] = resolution.to_bits();
        let key = (Kind::Checked, [bits(q0), bits(q1)], r);
        cache.look_up(&key);
        let mut checks = 0;
        if self
            .motion_collision(q0, q1, resolution, true, &mut checks, |p| cache.known[p])
            .is_some()
        {
            return self.check_motion(q0, q1, resolution);
        }
        cache.keep(key, cache.ids.len());
        Ok(MotionCheck {
            collision: None::<MotionCollision>,
            states_checked: checks,
            displacement_bound: self.displacement_bound(q0, q1),
        })
    }

    /// [`closest_excluding`](Self::closest_excluding) as a caller sees it who keeps the least
    /// of what it returns and asks with `max_distance` no larger than that: a pair asked for at
    /// `q` (bit for bit, the same two bodies) when `max_distance` was at least the present
    /// one is left out, as it was then at least the smaller of that `max_distance` and the
    /// distance returned apart, which the present `max_distance` is not above (only a pair
    /// closer than it is returned). Otherwise the same answer as `closest_excluding`.
    ///
    /// # Errors
    /// As [`closest_excluding`](Self::closest_excluding).
    pub fn closest_excluding_cached(
        &self,
        cache: &mut ProofCache,
        q: &Joints,
        max_distance: f64,
        excluded: Option<&str>,
    ) -> Result<Option<DistanceReport>, WorldError> {
        finite_joints(q)?;
        cache.prepare(self);
        let key = bits(q);
        let mut asking = std::mem::take(&mut cache.asking);
        asking.clear();
        // the pairs asked for at `q` before are at least that bound apart
        let before = (cache.asked.get(&key)).filter(|(bound, _)| max_distance <= *bound);
        let ids = &cache.ids;
        let far = |p: usize| before.is_some_and(|(_, set)| has_pair(set, ids[p]));
        let found = self.closest_skipping(q, max_distance, excluded, far, Some(&mut asking))?;
        // every pair asked for now is at least this far apart at `q` (only a pair closer than
        // `max_distance` is returned, the closest of those), those before at least their bound
        let now = found
            .as_ref()
            .map_or(max_distance, |r| r.distance.min(max_distance));
        let (bound, set) = cache
            .asked
            .entry(key)
            .or_insert((f64::INFINITY, Vec::new()));
        *bound = bound.min(now);
        for &p in &asking {
            add_pair(set, cache.ids[p]);
        }
        cache.asking = asking;
        Ok(found)
    }

    /// [`box_free`](Self::box_free), with the pairs `cache` holds as proven on this box
    /// (centre and spread, bit for bit) left out and, when the others are proven, every pair
    /// kept as proven on it. The same verdict as `box_free`.
    ///
    /// # Errors
    /// As [`box_free`](Self::box_free).
    pub fn box_free_cached(
        &self,
        cache: &mut ProofCache,
        q: &Joints,
        spread: &Joints,
    ) -> Result<bool, WorldError> {
        Ok(self.box_unproven_cached(cache, q, spread, 0)?.is_none())
    }

    /// [`box_free_cached`](Self::box_free_cached) of the pairs from number `from` on (static
    /// pairs, then self pairs), those before it proven by the caller on every state the box
    /// stands for: the first pair not proven on the box (every pair before it proven on
    /// those states), or `None` when every pair is, and then the pairs from `from` on are
    /// kept as proven on the box (those before it are not: the caller's proof is not of the
    /// box).
    ///
    /// # Errors
    /// As [`box_free`](Self::box_free).
    pub fn box_unproven_cached(
        &self,
        cache: &mut ProofCache,
        q: &Joints,
        spread: &Joints,
        from: usize,
    ) -> Result<Option<usize>, WorldError> {
        finite_joints(q)?;
        super::box_proof::joint_spread("spread", spread)?;
        cache.prepare(self);
        let key = (Kind::Box, [bits(q), bits(spread)], [0; 6]);
        cache.look_up(&key);
        let unproven = self.box_unproven(q, spread, |p| p < from || cache.known[p])?;
        if unproven.is_none() {
            let n = cache.ids.len();
            cache.keep_range(key, from.min(n), n);
        }
        Ok(unproven)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::box_proof::{wall_world, Q};
    use crate::world::Obstacle;
    use nalgebra::{Isometry3, Vector3};

    /// A path of 8 samples from `Q`, joint 0 turning the arm along the wall.
    fn path(towards: f64) -> Vec<Joints> {
        (0..8)
            .map(|i| {
                let mut q = Q;
                q[0] += towards * i as f64 / 7.0;
                q
            })
            .collect()
    }

    /// Per segment, whether it is certified without a cache, and with `cache`.
    fn verdicts(
        w: &CollisionWorld,
        cache: &mut ProofCache,
        path: &[Joints],
        slack: &Joints,
    ) -> (Vec<bool>, Vec<bool>) {
        let (mut plain, mut cached) = (PairCertificates::default(), PairCertificates::default());
        (0..path.len() - 1)
            .map(|k| {
                (
                    w.certify_path_within(&mut plain, path, k, slack).unwrap(),
                    w.certify_path_cached(cache, &mut cached, path, k, slack)
                        .unwrap(),
                )
            })
            .unzip()
    }

    /// The world of the proofs' tests with a post behind the robot (its pairs do not change).
    fn world() -> CollisionWorld {
        let mut w = wall_world();
        w.add_obstacle(Obstacle::cuboid(
            "post",
            Isometry3::translation(-0.4, 0.0, 0.3),
            Vector3::new(0.05, 0.05, 0.3),
        ))
        .unwrap();
        w
    }

    /// `w` (the same model) with its wall moved by `dx` \[m\] along x.
    fn moved_wall(w: &CollisionWorld, dx: f64) -> CollisionWorld {
        let mut w = w.clone();
        let wall = w.remove_obstacle("wall").unwrap();
        let shapes = wall
            .shapes
            .into_iter()
            .map(|mut s| {
                s.pose = Isometry3::translation(dx, 0.0, 0.0) * s.pose;
                s
            })
            .collect();
        w.add_obstacle(Obstacle {
            name: "wall".into(),
            shapes,
        })
        .unwrap();
        w
    }

    #[test]
    fn a_hit_proves_the_same_segments_and_a_moved_wall_is_proven_again() {
        let w = world();
        let mut cache = ProofCache::default();
        let p = path(0.05);
        let slack = [1e-5; 6];
        let (plain, first) = verdicts(&w, &mut cache, &p, &slack);
        assert_eq!(plain, first);
        assert!(plain.iter().all(|v| *v), "{plain:?}");
        assert_eq!(cache.hits, 0);
        let kept = cache.kept;
        assert!(kept > 0);
        // the same path again: every pair of every segment is a hit, nothing new is kept
        let (_, again) = verdicts(&w, &mut cache, &p, &slack);
        assert_eq!(again, plain);
        assert_eq!((cache.hits, cache.kept), (kept, kept));
        // another slack is another statement: no hit
        let hits = cache.hits;
        let (plain, other) = verdicts(&w, &mut cache, &p, &[2e-5; 6]);
        assert_eq!(other, plain);
        assert_eq!(cache.hits, hits);
        // the wall moved by a millimetre: its pairs are proven again, the post's not
        let near = moved_wall(&w, -1e-3);
        let hits = cache.hits;
        let (plain, cached) = verdicts(&near, &mut cache, &p, &slack);
        assert_eq!(cached, plain);
        let pairs = near.static_pairs.len() + near.self_pairs.len();
        let wall = near
            .obstacles
            .iter()
            .position(|b| b.name == "wall")
            .unwrap();
        let wall_pairs = near.static_pairs.iter().filter(|q| q.b == wall).count();
        assert!(wall_pairs > 0 && wall_pairs < pairs);
        assert_eq!(cache.hits - hits, (pairs - wall_pairs) * (p.len() - 1));
        // and by one bit: the same
        let bit = moved_wall(&w, -f64::EPSILON);
        let hits = cache.hits;
        verdicts(&bit, &mut cache, &p, &slack);
        assert_eq!(cache.hits - hits, (pairs - wall_pairs) * (p.len() - 1));
        // a clone of the world is the same scene: its pairs hit
        let hits = cache.hits;
        verdicts(&w.clone(), &mut cache, &p, &slack);
        assert_eq!(cache.hits - hits, pairs * (p.len() - 1));
    }

    #[test]
    fn a_wall_moved_into_the_path_is_refused_after_the_free_path_was_kept() {
        let free = world();
        let mut cache = ProofCache::default();
        let p = path(0.6);
        let (a, b) = (p[0], p[p.len() - 1]);
        assert!(free.check_motion(&a, &b, 0.002).unwrap().is_free());
        assert!(free
            .check_motion_cached(&mut cache, &a, &b, 0.002)
            .unwrap()
            .is_free());
        let (_, kept) = verdicts(&free, &mut cache, &p, &[0.0; 6]);
        let (s, d) = (0.0, 0.05);
        assert_eq!(
            free.box_free_cached(&mut cache, &b, &[d; 6]).unwrap(),
            free.box_free(&b, &[d; 6]).unwrap()
        );
        // the wall moved towards the robot until the motion touches it: a near miss of the
        // kept proofs (the robot's own pairs still hit) is refused as without the cache
        let hit = (1..=40)
            .map(|i| moved_wall(&free, -0.005 * i as f64))
            .find(|w| !w.check_motion(&a, &b, 0.002).unwrap().is_free())
            .expect("a wall the motion reaches");
        let plain = hit.check_motion(&a, &b, 0.002).unwrap();
        let hits = cache.hits;
        let cached = hit.check_motion_cached(&mut cache, &a, &b, 0.002).unwrap();
        assert_eq!(cached, plain);
        assert!(cache.hits > hits, "the post's pairs are hits");
        let (plain, cached) = verdicts(&hit, &mut cache, &p, &[0.0; 6]);
        assert_eq!(cached, plain);
        assert!(
            plain.iter().any(|v| !v) && kept.iter().all(|v| *v),
            "{plain:?}"
        );
        for q in [a, b] {
            assert_eq!(
                hit.box_free_cached(&mut cache, &q, &[s; 6]).unwrap(),
                hit.is_free(&q)
            );
        }
        assert!(!hit.box_free_cached(&mut cache, &b, &[d; 6]).unwrap());
    }

    #[test]
    fn a_box_names_its_first_unproven_pair_and_keeps_no_pair_it_was_told_to_skip() {
        let w = world();
        let mut cache = ProofCache::default();
        let big = [0.3; 6];
        let first = w
            .box_unproven_cached(&mut cache, &Q, &big, 0)
            .unwrap()
            .expect("a box reaching the wall");
        // the pairs before it are proven on the box: starting at it finds it again
        let mut fresh = ProofCache::default();
        assert_eq!(
            w.box_unproven_cached(&mut fresh, &Q, &big, first).unwrap(),
            Some(first)
        );
        // every pair skipped: "proven", and none of them kept as proven on the box
        let n = w.static_pairs.len() + w.self_pairs.len();
        assert!(first < n);
        let kept = fresh.kept;
        assert_eq!(
            w.box_unproven_cached(&mut fresh, &Q, &big, n).unwrap(),
            None
        );
        assert_eq!(fresh.kept, kept);
        assert!(!w.box_free_cached(&mut fresh, &Q, &big).unwrap());
        assert!(!w.box_free(&Q, &big).unwrap());
    }

    #[test]
    fn a_closest_pair_asked_for_again_is_the_one_found_without_the_cache() {
        let w = world();
        let mut cache = ProofCache::default();
        let p = path(0.3);
        // a running least over the path, twice (the second time every pair was asked for)
        let mut least = (1.0, 1.0);
        for _ in 0..2 {
            for q in &p {
                let plain = w.closest_excluding(q, least.0, None).unwrap();
                let cached = w
                    .closest_excluding_cached(&mut cache, q, least.1, None)
                    .unwrap();
                assert_eq!(plain, cached);
                if let Some(r) = plain {
                    least = (r.distance, r.distance);
                }
            }
        }
        // the wall moved towards the robot: its pairs are asked for again, and the first
        // closer than the least before (only a wall pair can be) is found
        let (near, q, r) = (1..=40)
            .map(|i| moved_wall(&w, -0.005 * i as f64))
            .find_map(|near| {
                let (q, r) = p.iter().find_map(|q| {
                    let r = near.closest_excluding(q, least.0, None).unwrap()?;
                    Some((*q, r))
                })?;
                Some((near, q, r))
            })
            .expect("a wall closer than the least");
        assert_eq!(r.body_b, "wall");
        let cached = near
            .closest_excluding_cached(&mut cache, &q, least.0, None)
            .unwrap();
        assert_eq!(cached, Some(r));
        // a larger distance asked for than before: every pair asked for again
        let far = w.closest_excluding(&p[0], 1.0, None).unwrap();
        assert!(far.is_some());
        assert_eq!(
            w.closest_excluding_cached(&mut cache, &p[0], 1.0, None)
                .unwrap(),
            far
        );
    }

    #[test]
    fn another_model_empties_the_cache() {
        let w = world();
        let mut cache = ProofCache::default();
        let p = path(0.05);
        verdicts(&w, &mut cache, &p, &[0.0; 6]);
        assert!(!cache.segments.is_empty());
        // a world built again has its own model: nothing of the first is used
        let other = world();
        let hits = cache.hits;
        cache.prepare(&other);
        assert!(cache.segments.is_empty() && cache.hits == hits);
    }

    /// The post of `base` picked up at `Q` and put down at `q` (its pose rounded to `step`, or
    /// not), in a copy of `base` (the same model): the copy and the post's pose there.
    fn put_post(
        base: &CollisionWorld,
        q: &Joints,
        step: Option<f64>,
    ) -> (CollisionWorld, Isometry3<f64>) {
        let mut w = base.clone();
        w.attach_obstacle("post", &Q).unwrap();
        match step {
            Some(step) => w.detach_to_world_rounded(q, step).unwrap(),
            None => w.detach_to_world(q).unwrap(),
        };
        let post = w.remove_obstacle("post").unwrap();
        let pose = post.shapes[0].pose;
        w.add_obstacle(post).unwrap();
        (w, pose)
    }

    fn pose_bits(p: &Isometry3<f64>) -> Vec<u64> {
        let (t, r) = (p.translation.vector, p.rotation.coords);
        t.iter().chain(r.iter()).map(|x| x.to_bits()).collect()
    }

    #[test]
    fn an_object_put_down_or_picked_up_a_rounding_error_apart_has_the_same_pose_and_its_proofs_recur(
    ) {
        // put down where it was picked up, and a rounding error of joint 0 further
        let mut q = Q;
        q[0] += 1e-13;
        let base = world();
        let (_, unrounded_here) = put_post(&base, &Q, None);
        let (_, unrounded_there) = put_post(&base, &q, None);
        assert_ne!(pose_bits(&unrounded_here), pose_bits(&unrounded_there));
        let (here, a) = put_post(&base, &Q, Some(1e-9));
        let (there, b) = put_post(&base, &q, Some(1e-9));
        assert_eq!(pose_bits(&a), pose_bits(&b));
        // within the stated bound of where it would be (the post's corners within 0.4 m)
        let bound = CollisionWorld::rounding_bound(1e-9, 0.4);
        for corner in [
            Vector3::new(0.05, 0.05, 0.3),
            Vector3::new(-0.05, 0.05, -0.3),
        ] {
            let moved = (b * nalgebra::Point3::from(corner)
                - unrounded_there * nalgebra::Point3::from(corner))
            .norm();
            assert!(moved <= bound, "{moved} > {bound}");
        }
        // the proofs made with the one are found for the other
        let (mut cache, p, slack) = (ProofCache::default(), path(0.05), [1e-5; 6]);
        let (plain, first) = verdicts(&here, &mut cache, &p, &slack);
        assert_eq!(plain, first);
        let kept = cache.kept;
        let (_, again) = verdicts(&there, &mut cache, &p, &slack);
        assert_eq!(again, first);
        assert_eq!(cache.kept, kept, "nothing proven again");
        // picked up a rounding error apart: carried at the same pose (relative to tool0)
        let carried = |q: &Joints, step: Option<f64>| {
            let mut w = base.clone();
            match step {
                Some(step) => w.attach_obstacle_rounded("post", q, step).unwrap(),
                None => w.attach_obstacle("post", q).unwrap(),
            }
            pose_bits(&w.detach().unwrap().1[0].pose)
        };
        assert_ne!(carried(&Q, None), carried(&q, None));
        assert_eq!(carried(&Q, Some(1e-9)), carried(&q, Some(1e-9)));
        assert!(matches!(
            base.clone().attach_obstacle_rounded("post", &Q, 0.0),
            Err(WorldError::InvalidSize { .. })
        ));
        // a step out of its range is refused
        let mut w = world();
        w.attach_obstacle("post", &Q).unwrap();
        for step in [0.0, -1e-9, 2e-3, f64::NAN] {
            assert!(matches!(
                w.detach_to_world_rounded(&Q, step),
                Err(WorldError::InvalidSize { .. })
            ));
        }
        assert_eq!(w.attached(), Some("post"), "nothing put down");
    }
}

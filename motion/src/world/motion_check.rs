//! Validity of a straight joint-space motion, with a guarantee.
//!
//! Along the segment `q(t) = q0 + t (q1 − q0)`, a point of a body beyond joint `j` is at most
//! `reach_j` from that joint's axis, so it moves at most `D = Σ_j |Δq_j| · reach_j` over the
//! whole segment ([`CollisionWorld::displacement_bound`]). States are checked so that between
//! two consecutive checked states no point of the robot or the carried object moves more than
//! the resolution. Where the world is far away the step grows: for each tested pair, a bound
//! on how fast its two bodies can approach along the segment is known (for an obstacle pair
//! the displacement bound of the robot body; for a robot–robot pair only the joints between
//! the two bodies count), so a state whose exact distance leaves a pair a margin `m` above its
//! clearance proves that pair safe for the next `m / rate` of the segment; the next state is
//! checked at the smallest such step over all pairs, and never closer than `resolution` of
//! displacement. Every state between two checked ones is then within half a
//! resolution of a checked one, so with a clearance larger than half the resolution (5 mm
//! against 2 mm by default) the whole motion keeps `clearance − resolution/2` free.

use nalgebra::{Isometry3, Point3};

/// Largest step of a motion check, in resolutions.
const LOOKAHEAD: f64 = 16.0;

use super::shape::sphere_gap;
use super::{finite_joints, CollisionWorld, Contact, Joints, WorldError};

/// Where a motion first collides.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionCollision {
    /// Fraction of the segment, 0 at `q0`, 1 at `q1`.
    pub fraction: f64,
    /// The configuration in collision \[rad\].
    pub joints: Joints,
    /// The bodies in contact.
    pub contact: Contact,
}

/// The result of [`CollisionWorld::check_motion`].
#[derive(Clone, Debug, PartialEq)]
pub struct MotionCheck {
    /// `None` when the whole motion is free.
    pub collision: Option<MotionCollision>,
    /// Number of states checked.
    pub states_checked: usize,
    /// Bound on the displacement of any point over the whole segment \[m\].
    pub displacement_bound: f64,
}

impl MotionCheck {
    /// Whether the motion is free.
    pub fn is_free(&self) -> bool {
        self.collision.is_none()
    }
}

impl CollisionWorld {
    /// Checks the straight joint-space motion from `q0` to `q1` (both ends included) with the
    /// guarantee of the module docs: no point of the robot or the carried
    /// object moves more than `resolution` \[m\] between checked states.
    ///
    /// # Errors
    /// Non-finite joints, or a resolution that is not finite and positive.
    pub fn check_motion(
        &self,
        q0: &Joints,
        q1: &Joints,
        resolution: f64,
    ) -> Result<MotionCheck, WorldError> {
        finite_joints(q0)?;
        finite_joints(q1)?;
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(WorldError::InvalidOption {
                option: "resolution",
                value: resolution,
                expected: "finite and > 0 [m]",
            });
        }
        let mut checks = 0;
        let collision = self.motion_collision(q0, q1, resolution, true, &mut checks, |_| false);
        Ok(MotionCheck {
            collision: collision.map(|(t, q, c)| MotionCollision {
                fraction: t,
                joints: q,
                contact: self.contact_names(c),
            }),
            states_checked: checks,
            displacement_bound: self.displacement_bound(q0, q1),
        })
    }

    /// Whether the motion is free, for planners (inputs already validated). `check_start`
    /// says whether `q0` itself must be checked.
    pub(crate) fn motion_free(
        &self,
        q0: &Joints,
        q1: &Joints,
        resolution: f64,
        check_start: bool,
        checks: &mut usize,
    ) -> bool {
        self.motion_collision(q0, q1, resolution, check_start, checks, |_| false)
            .is_none()
    }

    /// The first collision of the motion check, of the pairs not `known` (see
    /// [`free_step`](Self::free_step)).
    #[allow(clippy::type_complexity)]
    pub(super) fn motion_collision(
        &self,
        q0: &Joints,
        q1: &Joints,
        resolution: f64,
        check_start: bool,
        checks: &mut usize,
        known: impl Fn(usize) -> bool + Copy,
    ) -> Option<(f64, Joints, (usize, usize, bool))> {
        let total = self.displacement_bound(q0, q1);
        let mut frames: Vec<Isometry3<f64>> = Vec::with_capacity(16);
        let at = |t: f64| -> Joints { std::array::from_fn(|j| q0[j] + t * (q1[j] - q0[j])) };
        let (static_rates, self_rates) = self.pair_rates(q0, q1);
        // Smallest step in the segment parameter: `resolution` of displacement.
        let min_dt = if total > 0.0 { resolution / total } else { 1.0 };
        if !check_start && total <= 0.0 {
            return None;
        }
        let mut t: f64 = if check_start { 0.0 } else { min_dt.min(1.0) };
        loop {
            let q = at(t);
            self.model.frames(&q, &mut frames);
            *checks += 1;
            // Look ahead at most `LOOKAHEAD` resolutions: further margins cost exact
            // distances of many more pairs and buy few skipped states.
            let cap = (1.0 - t).min(LOOKAHEAD * min_dt);
            match self.free_step(&frames, (&static_rates, &self_rates), cap, known) {
                Err(c) => return Some((t, q, c)),
                Ok(dt) => {
                    if t >= 1.0 {
                        return None;
                    }
                    t = (t + dt.max(min_dt)).min(1.0);
                }
            }
        }
    }
}

/// Certificates of [`CollisionWorld::certify_segment`] and [`CollisionWorld::certify_path`]:
/// for each tested pair, the total joint variation at the sample where its margin was last
/// measured and that margin, and (along a path) the last sample up to which a swept proof
/// holds. Start with [`PairCertificates::default`] and [`PairCertificates::clear`] it whenever
/// the world changes (attach, detach, obstacles) or a new path begins.
#[derive(Clone, Debug, Default)]
pub struct PairCertificates {
    /// Per pair (static pairs, then self pairs): the running variation at its anchor \[rad\].
    anchor: Vec<Joints>,
    /// Per pair: the proven margin above its clearance at the anchor \[m\].
    margin: Vec<f64>,
    /// Per pair and joint: how far the pair can approach per radian of that joint [m/rad].
    pub(super) weight: Vec<Joints>,
    /// Per pair: the sample of the path up to which a swept proof holds.
    until: Vec<usize>,
    /// Per pair: the first sample of the path whose segment its margin (measured along the
    /// path) no longer proves.
    margin_until: Vec<usize>,
    /// Running total variation `Σ |Δq_j|` of the path at each sample \[rad\].
    pub(super) variation: Vec<Joints>,
    /// Whether margins are also carried by the travel of the pairs' robot bodies (see
    /// [`PairCertificates::by_travel`]).
    by_travel: bool,
    /// Per static pair: how far a point of its robot body can be from the origin of the
    /// body's frame \[m\] (for `travel`).
    pub(super) radius: Vec<f64>,
    /// The frames of the path's samples where `travel` needed them (`frame_count` per sample; `travelled[i]` says whether sample `i`'s are).
    pub(super) sample_frames: Vec<Isometry3<f64>>,
    pub(super) travelled: Vec<bool>,
    /// Scratch: the frames of one sample, for `sample_frames`.
    pub(super) sample_scratch: Vec<Isometry3<f64>>,
    /// Frames of the samples `window_start..` (`frame_count` per sample).
    window: Vec<Isometry3<f64>>,
    window_start: usize,
    window_len: usize,
    /// Scratch: the frames of one sample.
    frames: Vec<Isometry3<f64>>,
    /// Per joint, how far the states to prove may be from the path's \[rad\] (see
    /// [`CollisionWorld::certify_path_within`]).
    slack: Joints,
    /// Scratch: the poses of one swept part, in the base or inner body's frame and in the
    /// other part's frame.
    poses: Vec<Isometry3<f64>>,
    relative: Vec<Isometry3<f64>>,
    /// Margins measured (figures).
    pub measured: usize,
    /// Swept proofs made (figures): pairs proven free over a run of samples by the hull of
    /// their poses.
    pub swept: usize,
}

impl PairCertificates {
    /// Certificates that also carry a static pair's margin along a path by the travel of its
    /// robot body: from the sample where the margin was measured, how far the body's frame
    /// has moved and turned at each later sample (forward kinematics of those samples), and
    /// how far each segment's states stray from its chord. Along a polyline of few, long
    /// segments whose joints move together (a Cartesian line through some of its points:
    /// A2, A3 and A5 turn while the tool only translates) that proves a margin over far more
    /// of the path than the joint variation does: the KRL check's lines of 6 discs measured
    /// 9,133 margins instead of 13,871. Along densely sampled paths, where the variation
    /// already proves long runs of samples, the kinematics of the extra samples cost more
    /// than they save (the plan's validation of 6 discs: 1.21e9 instructions against 6.3e8).
    pub fn by_travel() -> Self {
        Self {
            by_travel: true,
            ..Self::default()
        }
    }

    /// Forgets every certificate (after the world changed, or for a new path).
    pub fn clear(&mut self) {
        self.anchor.clear();
        self.margin.clear();
        self.weight.clear();
        self.until.clear();
        self.margin_until.clear();
        self.variation.clear();
        self.radius.clear();
        self.travelled.clear();
        self.slack = [0.0; 6];
        self.window_len = 0;
    }
}

/// How far ahead (in samples) a pair's margin is asked to last when it is measured along a
/// path.
const MARGIN_LOOKAHEAD: usize = 64;

/// How far the poses skipped by a swept proof may stray from the chords between its key poses
/// \[m\] (the hull is grown by that much).
const SWEPT_CHORD_TOLERANCE: f64 = 5e-5;

/// Runs of samples a swept proof is tried over, longest first.
const SWEPT_RUNS: [usize; 3] = [32, 4, 1];

impl CollisionWorld {
    /// Proves the motion along any path from sample `q` whose total joint variation stays
    /// within `next − here` free, pair by pair, reusing earlier certificates: `here` and `next`
    /// are running totals `Σ |Δq_j|` of the samples \[rad\] at `q` and at the end of the segment.
    /// A pair whose margin, measured at an earlier sample (anchor), exceeds the bound on how far
    /// its bodies can approach over the variation since the anchor is still proven (the
    /// polyline of samples never leaves that variation); otherwise its margin is measured again
    /// at `q`, asking for `lookahead` of variation beyond `here`. `false` means "not proven":
    /// check the segment with [`CollisionWorld::check_motion`].
    ///
    /// # Errors
    /// Non-finite joints.
    pub fn certify_segment(
        &self,
        certificates: &mut PairCertificates,
        q: &Joints,
        here: &Joints,
        next: &Joints,
        lookahead: &Joints,
    ) -> Result<bool, WorldError> {
        finite_joints(q)?;
        let count = self.static_pairs.len() + self.self_pairs.len();
        let c = certificates;
        self.init_certificates(c, here);
        let bound = |w: &Joints, from: &Joints, to: &Joints| -> f64 {
            (0..6).map(|j| w[j] * (to[j] - from[j]).abs()).sum()
        };
        let mut frames: Vec<Isometry3<f64>> = Vec::new();
        for p in 0..count {
            if bound(&c.weight[p], &c.anchor[p], next) < c.margin[p] {
                continue;
            }
            if frames.is_empty() {
                self.model.frames(q, &mut frames);
            }
            let need = bound(&c.weight[p], here, lookahead);
            let m = self.pair_margin(&frames, p, need, bound(&c.weight[p], here, next));
            c.measured += 1;
            c.anchor[p] = *here;
            c.margin[p] = m;
            c.margin_until[p] = 0;
            if bound(&c.weight[p], here, next) >= m {
                return Ok(false);
            }
        }
        Ok(true)
    }

    fn init_certificates(&self, c: &mut PairCertificates, here: &Joints) {
        let count = self.static_pairs.len() + self.self_pairs.len();
        if c.weight.len() == count {
            return;
        }
        c.weight.clone_from(self.pair_weights.get_or_init(|| {
            let statics = self.static_pairs.iter().map(|p| self.pair_weight(p, false));
            let selfs = self.self_pairs.iter().map(|p| self.pair_weight(p, true));
            statics.chain(selfs).collect()
        }));
        c.radius = match c.by_travel {
            true => (self.static_pairs.iter())
                .map(|p| self.moving[p.a].reach())
                .collect(),
            false => Vec::new(),
        };
        c.anchor = vec![*here; count];
        c.margin = vec![f64::NEG_INFINITY; count];
        c.until = vec![0; count];
        c.margin_until = vec![0; count];
    }

    /// Proves the straight joint-space segment from `path[k]` to `path[k + 1]` free, pair by
    /// pair, reusing the certificates made at earlier samples of the same path (call with
    /// `k = 0, 1, 2, …`; [`clear`](PairCertificates::clear) the certificates for a new path or
    /// when the world changes, and end `path` where the world changes).
    ///
    /// Each pair is proven either by a margin, as in [`certify_segment`](Self::certify_segment)
    /// (the variation along the path since the margin was measured cannot close it), or, when
    /// the margin is too small for that, by a swept proof over the next samples: the convex
    /// hull of each part's poses at those samples, grown by the bound on how far the motion
    /// between two samples strays from straight chords, is separated from the other body's
    /// parts (see the `swept` module). Either proof covers every state of the segment, not only
    /// states at some resolution. `false` means "not proven": check the segment with
    /// [`CollisionWorld::check_motion`].
    ///
    /// # Errors
    /// Non-finite joints, or `k + 1` beyond the path.
    pub fn certify_path(
        &self,
        certificates: &mut PairCertificates,
        path: &[Joints],
        k: usize,
    ) -> Result<bool, WorldError> {
        self.certify_path_within(certificates, path, k, &[0.0; 6])
    }

    /// [`certify_path`](Self::certify_path) for every state within `slack` of the segment:
    /// each state `q'` with `|q'_j − q_j| ≤ slack[j]` for a state `q` of the segment from
    /// `path[k]` to `path[k + 1]` is proven free. Each pair is proven on the segment with its
    /// clearance raised by how far its two bodies can approach when the joints move by at most
    /// `slack` (`Σ_j slack_j · reach_j`, over the joints between the two bodies for a
    /// robot–robot pair, as in [`box_free`](Self::box_free)): from the proven state `q` to
    /// `q'` no point of one body moves more than that relative to the other. This is how a
    /// fine polyline is proven along a coarser one through some of its vertices
    /// ([`coarse_polyline`](super::coarse_polyline) gives the slack). One path is certified
    /// with one slack: another slack clears the certificates.
    ///
    /// # Errors
    /// Non-finite joints or slack, a negative slack, or `k + 1` beyond the path.
    pub fn certify_path_within(
        &self,
        certificates: &mut PairCertificates,
        path: &[Joints],
        k: usize,
        slack: &Joints,
    ) -> Result<bool, WorldError> {
        Ok(self
            .certify_known(certificates, path, k, slack, |_| false)?
            .is_none())
    }

    /// [`certify_path_within`](Self::certify_path_within) with the pairs `p` that are
    /// `known(p)` (static pairs, then self pairs) already proven on the segment, skipped.
    /// The first pair not proven (every pair before it is proven on the segment), `None` when
    /// every pair is.
    pub(super) fn certify_known(
        &self,
        certificates: &mut PairCertificates,
        path: &[Joints],
        k: usize,
        slack: &Joints,
        known: impl Fn(usize) -> bool,
    ) -> Result<Option<usize>, WorldError> {
        super::box_proof::joint_spread("slack", slack)?;
        if certificates.slack != *slack {
            certificates.clear();
            certificates.slack = *slack;
        }
        if k + 1 >= path.len() {
            return Err(WorldError::InvalidOption {
                option: "sample index",
                value: k as f64,
                expected: "below the index of the path's last sample",
            });
        }
        finite_joints(&path[k])?;
        finite_joints(&path[k + 1])?;
        let c = certificates;
        if c.variation.len() != path.len() {
            c.variation.clear();
            let mut acc = [0.0; 6];
            let mut prev = path[0];
            for q in path {
                finite_joints(q)?;
                for (a, (x, y)) in acc.iter_mut().zip(q.iter().zip(&prev)) {
                    *a += (x - y).abs();
                }
                prev = *q;
                c.variation.push(acc);
            }
            c.window_len = 0;
            c.travelled.clear();
            c.margin_until.iter_mut().for_each(|u| *u = 0);
        }
        let here = c.variation[k];
        self.init_certificates(c, &here);
        // the frames of `path[k]`, computed when a pair needs them (in the certificates'
        // scratch, given back below)
        let mut frames = std::mem::take(&mut c.frames);
        frames.clear();
        let unproven = self.certify_pairs(c, path, k, &mut frames, known);
        c.frames = frames;
        Ok(unproven)
    }

    /// The pairs of [`certify_path`](Self::certify_path) at segment `k` (inputs checked), but
    /// those `known` to be proven; the first pair not proven. Not inlined: inlined into `certify_path_within`, the validation of 6 discs took 8 %
    /// more instructions (callgrind).
    #[inline(never)]
    fn certify_pairs(
        &self,
        c: &mut PairCertificates,
        path: &[Joints],
        k: usize,
        frames: &mut Vec<Isometry3<f64>>,
        known: impl Fn(usize) -> bool,
    ) -> Option<usize> {
        let last = path.len() - 1;
        let (here, next) = (c.variation[k], c.variation[k + 1]);
        let look = c.variation[(k + MARGIN_LOOKAHEAD).min(last)];
        let count = c.weight.len();
        let bound = |w: &Joints, from: &Joints, to: &Joints| -> f64 {
            (0..6).map(|j| w[j] * (to[j] - from[j]).abs()).sum()
        };
        'pairs: for p in 0..count {
            // a margin measured at an anchor proves the segments up to `margin_until` (the
            // bound grows along the path: the first segment it does not prove, found once)
            if c.until[p] > k || c.margin_until[p] > k || known(p) {
                continue;
            }
            // how far the pair's bodies can approach within the slack (0 without one)
            let extra: f64 = (0..6).map(|j| c.weight[p][j] * c.slack[j]).sum();
            // A pair whose swept proof just ran out is tried that way again first.
            if !(k > 0 && c.until[p] == k) {
                if frames.is_empty() {
                    self.model.frames(&path[k], frames);
                }
                let mut need = bound(&c.weight[p], &here, &look);
                let mut fail = bound(&c.weight[p], &here, &next);
                if p < c.radius.len() {
                    fail = fail.min(self.travel(c, path, frames, p, k));
                    // as far ahead as the variation's lookahead, by the travel there
                    let ahead = (k + MARGIN_LOOKAHEAD).min(last) - 1;
                    need = need.min(self.travel(c, path, frames, p, ahead));
                }
                let (need, fail) = (need + extra, fail + extra);
                let m = self.pair_margin(frames, p, need, fail) - extra;
                c.measured += 1;
                c.anchor[p] = here;
                c.margin[p] = m;
                // the first segment `i ≥ k` the margin does not prove: bound(here, variation
                // at i + 1) ≥ m (the bound never decreases along the path)
                let (mut lo, mut hi) = (k, last);
                while lo < hi {
                    let mid = lo + (hi - lo) / 2;
                    if bound(&c.weight[p], &here, &c.variation[mid + 1]) < m {
                        lo = mid + 1;
                    } else {
                        hi = mid;
                    }
                }
                // beyond: the travel of the pair's robot body since `k`, segment by segment
                if p < c.radius.len() {
                    while lo < last && self.travel(c, path, frames, p, lo) < m {
                        lo += 1;
                    }
                }
                c.margin_until[p] = lo;
                if lo > k {
                    continue;
                }
            }
            let mut tried = usize::MAX;
            for run in SWEPT_RUNS {
                let run = run.min(last - k);
                if run >= tried {
                    continue;
                }
                tried = run;
                if self.swept_free(c, path, p, (k, k + run), extra) {
                    c.until[p] = k + run;
                    c.swept += 1;
                    continue 'pairs;
                }
            }
            return Some(p);
        }
        None
    }

    /// Makes the certificates' window of frames hold the samples `k0..=k1` of `path` (from
    /// `k0` on, as far as the longest swept run, when it does not already).
    fn swept_window(&self, c: &mut PairCertificates, path: &[Joints], k0: usize, k1: usize) {
        if c.window_start <= k0 && k1 < c.window_start + c.window_len {
            return;
        }
        let end = (k0 + SWEPT_RUNS[0]).min(path.len() - 1);
        c.window.clear();
        let mut frames = std::mem::take(&mut c.frames);
        for q in &path[k0..=end] {
            self.model.frames(q, &mut frames);
            c.window.extend_from_slice(&frames);
        }
        c.frames = frames;
        c.window_start = k0;
        c.window_len = end - k0 + 1;
    }

    /// Whether pair `p` is proven free over every state of the polyline `path[k0..=k1]`, with
    /// its clearance raised by `extra` \[m\].
    fn swept_free(
        &self,
        c: &mut PairCertificates,
        path: &[Joints],
        p: usize,
        (k0, k1): (usize, usize),
        extra: f64,
    ) -> bool {
        let nf = self.model.frame_count();
        self.swept_window(c, path, k0, k1);
        let frames_at = |i: usize| &c.window[(i - c.window_start) * nf..][..nf];
        let ns = self.static_pairs.len();
        // The outer body, the inner one (`None`: a static obstacle) and the joints between.
        let (outer, inner, clearance) = if p < ns {
            let pr = &self.static_pairs[p];
            (pr.a, None, pr.clearance)
        } else {
            let pr = &self.self_pairs[p - ns];
            let (fa, fb) = (
                self.moving[pr.a].frame.unwrap_or(0),
                self.moving[pr.b].frame.unwrap_or(0),
            );
            if fa >= fb {
                (pr.a, Some(pr.b), pr.clearance)
            } else {
                (pr.b, Some(pr.a), pr.clearance)
            }
        };
        let clearance = clearance + extra;
        let a = &self.moving[outer];
        let fa = a.frame.unwrap_or(0);
        let (b, fb) = match inner {
            Some(i) => (&self.moving[i], self.moving[i].frame),
            None => (&self.obstacles[self.static_pairs[p].b], None),
        };
        let moving: [bool; 6] = std::array::from_fn(|j| fb.is_none_or(|f| self.child_frame[j] > f));
        let reach = &self.body_reach[outer];
        let mut eps: f64 = 0.0;
        for i in k0..k1 {
            let delta: Joints = std::array::from_fn(|j| path[i + 1][j] - path[i][j]);
            eps = eps.max(super::swept::chord_deviation(&delta, reach, &moving));
        }
        // The outer body's frame seen from the inner body's frame (the base for an obstacle).
        let relative = |i: usize| -> Isometry3<f64> {
            let f = frames_at(i);
            match fb {
                Some(fb) => f[fb].inv_mul(&f[fa]),
                None => f[fa],
            }
        };
        let mut poses = std::mem::take(&mut c.poses);
        let mut rel = std::mem::take(&mut c.relative);
        let mut proven = true;
        let body_gap = |centre: &Point3<f64>, r: f64| match fb {
            None => b.aabb.sphere_gap(centre, r),
            Some(_) => sphere_gap(centre, r, &b.center, b.radius),
        };
        // Key poses of the outer body's frame, within `delta` of every pose in between.
        rel.clear();
        rel.extend((k0..=k1).map(relative));
        let (stride, delta) =
            super::swept::chord_stride(&rel, &a.center, a.radius, SWEPT_CHORD_TOLERANCE);
        let mut keys: Vec<Isometry3<f64>> = rel.iter().step_by(stride).copied().collect();
        if !(rel.len() - 1).is_multiple_of(stride) {
            keys.push(rel[rel.len() - 1]);
        }
        let grow = eps + delta;
        'parts: for pa in &a.parts {
            poses.clear();
            poses.extend(keys.iter().map(|f| f * pa.local));
            let c0 = keys[0] * pa.center;
            let spread = keys
                .iter()
                .map(|f| (f * pa.center - c0).norm())
                .fold(0.0, f64::max);
            let r = pa.radius + spread + grow;
            if body_gap(&c0, r) >= clearance {
                continue;
            }
            for (k, pb) in b.parts.iter().enumerate() {
                let gap = match fb {
                    None => b.part_aabbs[k].sphere_gap(&c0, r),
                    Some(_) => sphere_gap(&c0, r, &pb.center, pb.radius),
                };
                if gap >= clearance {
                    continue;
                }
                let apart = super::swept::swept_projected_gap;
                if apart(pa, &poses, grow, pb, &pb.local, clearance) >= clearance {
                    continue;
                }
                let inverse = pb.local.inverse();
                rel.clear();
                rel.extend(poses.iter().map(|f| inverse * f));
                let hull = super::swept::Swept {
                    core: pa.core.support(),
                    poses: &rel,
                };
                let max_dist = clearance + pa.margin + pb.margin + grow;
                if !super::swept::separated(
                    &Isometry3::identity(),
                    pb.core.support(),
                    &hull,
                    max_dist,
                ) {
                    proven = false;
                    break 'parts;
                }
            }
        }
        c.poses = poses;
        c.relative = rel;
        proven
    }

    /// A lower bound on the distance of pair `p` (static pairs, then self pairs) above its
    /// clearance, exact where it is below `need` \[m\] and above `fail`.
    /// `fail`: a margin at or below it is not enough for the caller (the refinement may stop
    /// there with a smaller bound).
    fn pair_margin(&self, frames: &[Isometry3<f64>], p: usize, need: f64, fail: f64) -> f64 {
        let ns = self.static_pairs.len();
        let (a, b, cl, fb) = if p < ns {
            let pr = &self.static_pairs[p];
            (
                &self.moving[pr.a],
                &self.obstacles[pr.b],
                pr.clearance,
                None,
            )
        } else {
            let pr = &self.self_pairs[p - ns];
            let b = &self.moving[pr.b];
            (
                &self.moving[pr.a],
                b,
                pr.clearance,
                Some(frames[b.frame.unwrap_or(0)]),
            )
        };
        let fa = &frames[a.frame.unwrap_or(0)];
        let want = cl + need;
        let whole = match fb {
            None => b.aabb.sphere_gap(&(fa * a.center), a.radius),
            Some(f) => sphere_gap(&(fa * a.center), a.radius, &(f * b.center), b.radius),
        };
        if whole >= want {
            return whole - cl;
        }
        // Bodies of many parts (rings) first through their hulls: one box each.
        if a.hull.is_some() || b.hull.is_some() {
            let (pa, pb) = (a.proxies(), b.proxies());
            let aabbs = b
                .hull
                .as_ref()
                .map_or(&b.part_aabbs[..], |_| std::slice::from_ref(&b.aabb));
            let m = parts_margin(fa, pa, pb, fb.ok_or(aabbs), cl, want, f64::NEG_INFINITY);
            // Enough for the next segment: a hull is close to its parts except in the hole
            // of a ring (where what is threaded through gets the parts' distance below).
            if m > fail {
                return m;
            }
        }
        parts_margin(
            fa,
            &a.parts,
            &b.parts,
            fb.ok_or(&b.part_aabbs[..]),
            cl,
            want,
            fail,
        )
    }
}

/// The margin of two sets of parts above `cl` (see `pair_margin`): `a`'s parts in frame `fa`;
/// `b`'s in frame `Ok(fb)` (robot) or static with their boxes `Err(aabbs)`.
fn parts_margin(
    fa: &Isometry3<f64>,
    a: &[super::shape::Part],
    b: &[super::shape::Part],
    fb: Result<Isometry3<f64>, &[super::shape::Aabb]>,
    cl: f64,
    want: f64,
    fail: f64,
) -> f64 {
    let gap = |c: &Point3<f64>, r: f64, k: usize, cb: &Point3<f64>, rb: f64| -> f64 {
        match fb {
            Err(aabbs) => aabbs[k].sphere_gap(c, r),
            Ok(_) => sphere_gap(c, r, cb, rb),
        }
    };
    let pose_b = |pb: &super::shape::Part| match fb {
        Ok(f) => f * pb.local,
        Err(_) => pb.local,
    };
    // Part pairs proven further than `want` by bounding volumes count with those bounds; the
    // others are refined closest bound first, until the smallest bound left is no lower than
    // the smallest exact distance found.
    let mut m = f64::INFINITY;
    let mut near: Vec<(f64, usize, usize)> = Vec::new();
    for (i, pa) in a.iter().enumerate() {
        let ca = fa * pa.center;
        let pose_a = fa * pa.local;
        for (k, pb) in b.iter().enumerate() {
            let cb = fb.map_or(pb.center, |f| f * pb.center);
            let g = gap(&ca, pa.radius, k, &cb, pb.radius);
            if g >= want {
                m = m.min(g - cl);
                continue;
            }
            let g = g.max(super::shape::projected_gap(
                pa,
                &pose_a,
                pb,
                &pose_b(pb),
                want,
            ));
            if g >= want {
                m = m.min(g - cl);
                continue;
            }
            near.push((g, i, k));
        }
    }
    near.sort_by(|x, y| x.0.total_cmp(&y.0));
    for &(lower, i, k) in &near {
        if lower - cl >= m {
            break;
        }
        if m <= fail {
            // Not enough for the next segment anyway: the bound left is proof enough.
            return m.min(lower - cl);
        }
        let (pa, pb) = (&a[i], &b[k]);
        let (pose_a, pose_b) = (fa * pa.local, pose_b(pb));
        let cap = (cl + m).min(want);
        // The exact distance, or nothing proven when the distance query gives up (degenerate
        // shapes) on parts that are not proven further than `cap`.
        match pa.signed_distance(&pose_a, pb, &pose_b, cap) {
            Some((d, _, _)) => m = m.min(d - cl),
            None if !pa.within(&pose_a, pb, &pose_b, cap) => m = m.min(cap - cl),
            None => return m.min(0.0),
        }
    }
    m
}

//! The timed trajectory: per stop-to-stop section, a time-optimal profile along the blended
//! path, optionally passed through a moving-average (FIR) filter of window `τ` that bounds the
//! jerk: `q_f(t) = (1/τ)∫_{t−τ}^{t} q(r) dr`, so `q̇_f = (q(t) − q(t−τ))/τ`,
//! `q̈_f = (q̇(t) − q̇(t−τ))/τ` and `q⃛_f = (q̈(t) − q̈(t−τ))/τ`. Averages keep velocity,
//! acceleration and position limits; the window is chosen so that the jerk stays within its limit.

use super::capped::CappedCurve;
use super::path::{BlendedPath, Piece};
use super::spline::JointSpline;
use super::topp::Profile;
use super::SCurve;
use crate::Joints;

/// Gauss–Legendre nodes and weights on [0, 1] (3 points, exact to degree 5).
const GL: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// One section of a trajectory, from one stop to the next.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// The geometric path.
    pub path: BlendedPath,
    /// The time-optimal profile along it (velocity and acceleration limits).
    pub profile: Profile,
    /// Window of the jerk-limiting filter `[s]` (0 = no filter).
    pub window: f64,
    /// When set, the section is one straight segment that follows this jerk-limited profile of
    /// its arc length instead of `profile` and the filter (see [`Section::straight`]).
    pub s_curve: Option<SCurve>,
    /// When set (with `s_curve`), the section follows this spline through its points instead
    /// of the blended path, and `s_curve` is a profile of the spline's parameter.
    pub spline: Option<JointSpline>,
    start: Joints,
    end: Joints,
    /// ∫₀^{t_i} q dt at each grid time of the profile.
    cumulative: Vec<Joints>,
    /// The section runs this many times slower than its profile (≥ 1; see
    /// [`Section::slow_down`]).
    stretch: f64,
    /// When set (a straight section whose speed is capped on part of it, see
    /// [`Section::cap_speed`]), the section follows this profile of its arc length instead of
    /// `s_curve`.
    capped: Option<CappedCurve>,
    /// When not empty, the section is these sections with their start times `[s]` (before any
    /// slow-down of the whole), each begun before the one before it ends: the state is the
    /// first part's start plus every part's displacement since its own start (see
    /// [`Section::overlapped`]). `path`, `profile`, `s_curve` and `spline` are then the first
    /// part's, kept for the figures only.
    parts: Vec<(f64, Section)>,
}

/// Base state (q, q̇, q̈, q⃛) of the unfiltered profile at time `t` (rest outside).
fn base_state(
    path: &BlendedPath,
    profile: &Profile,
    start: &Joints,
    end: &Joints,
    t: f64,
) -> [Joints; 4] {
    if t <= 0.0 {
        return [*start, [0.0; 6], [0.0; 6], [0.0; 6]];
    }
    if t >= profile.duration() {
        return [*end, [0.0; 6], [0.0; 6], [0.0; 6]];
    }
    let (s, sd, sdd, i) = profile.at(t);
    let k = profile.piece[i];
    let (q, d1, d2) = path.eval_in(k, s);
    let curv = match path.pieces[k] {
        Piece::Arc { radius, .. } => 1.0 / (radius * radius),
        Piece::Line { .. } => 0.0,
    };
    let mut out = [q, [0.0; 6], [0.0; 6], [0.0; 6]];
    for j in 0..6 {
        out[1][j] = d1[j] * sd;
        out[2][j] = d1[j] * sdd + d2[j] * sd * sd;
        // d³q/ds³ = −q'/r² on an arc.
        out[3][j] = 3.0 * d2[j] * sd * sdd - curv * d1[j] * sd * sd * sd;
    }
    out
}

impl Section {
    /// Builds a section from its path and profile, with filter window `window` `[s]`.
    pub fn new(path: BlendedPath, profile: Profile, window: f64) -> Self {
        let start = path.eval(0.0).0;
        let end = path.eval(path.length()).0;
        // The running integral is needed only by the filter.
        let mut cumulative = Vec::with_capacity(if window > 0.0 { profile.t.len() } else { 0 });
        let mut acc = [0.0; 6];
        cumulative.push(acc);
        let intervals = if window > 0.0 {
            profile.t.len().saturating_sub(1)
        } else {
            0
        };
        for i in 0..intervals {
            let (t0, t1) = (profile.t[i], profile.t[i + 1]);
            let part = gauss(&path, &profile, &start, &end, t0, t1);
            for j in 0..6 {
                acc[j] += part[j];
            }
            cumulative.push(acc);
        }
        Self {
            path,
            profile,
            window,
            s_curve: None,
            spline: None,
            start,
            end,
            cumulative,
            stretch: 1.0,
            capped: None,
            parts: Vec::new(),
        }
    }

    /// Whether the section is one straight segment following an S-curve (not a spline), the
    /// kind [`Section::cap_speed`] applies to.
    pub fn is_straight(&self) -> bool {
        self.s_curve.is_some()
            && self.spline.is_none()
            && self.parts.is_empty()
            && self.capped.is_none()
            && self.stretch == 1.0
            && self.path.pieces.len() == 1
    }

    /// Makes a straight section follow `curve` (a profile of its arc length from 0 to the
    /// path's length, e.g. with the speed capped where the TCP passes a reduced-speed zone)
    /// instead of its S-curve. Ignored (returning `false`) when the section is not straight or
    /// `curve` does not cover the path's length.
    pub fn cap_speed(&mut self, curve: CappedCurve) -> bool {
        if !self.is_straight() || (curve.length - self.path.length()).abs() > 1e-9 {
            return false;
        }
        self.capped = Some(curve);
        true
    }

    /// The capped profile the section follows, if any.
    pub fn capped(&self) -> Option<&CappedCurve> {
        self.capped.as_ref()
    }

    /// This section with `next` begun `overlap` `[s]` before this one ends (clamped to
    /// `[0, duration]`), as one section: the state is the sum of both motions' displacements,
    /// so positions, velocities, accelerations and jerks add, and a corner between a motion
    /// that ends at rest and one that starts from rest becomes a smooth passage (continuous
    /// velocity and acceleration, the jerks summed). `next` should start where this section
    /// ends. Overlapping an overlapped section adds one more part. Whether the sum keeps the
    /// limits is the caller's to check ([`corner_overlap`](super::corner_overlap) does).
    #[must_use]
    pub fn overlapped(self, next: Section, overlap: f64) -> Section {
        let begin = self.duration() - overlap.clamp(0.0, self.duration());
        let mut parts = if self.parts.is_empty() || self.stretch != 1.0 {
            vec![(0.0, self)]
        } else {
            self.parts
        };
        parts.push((begin, next));
        let first = &parts[0].1;
        let last = &parts[parts.len() - 1].1;
        Section {
            path: first.path.clone(),
            profile: first.profile.clone(),
            window: 0.0,
            s_curve: first.s_curve,
            spline: first.spline.clone(),
            start: first.start,
            end: last.end,
            cumulative: Vec::new(),
            stretch: 1.0,
            capped: None,
            parts,
        }
    }

    /// The parts of an overlapped section with their start times `[s]` (empty otherwise).
    pub fn parts(&self) -> &[(f64, Section)] {
        &self.parts
    }

    /// State of an overlapped section at local time `t` before any slow-down of the whole.
    fn parts_state(&self, t: f64, positions_only: bool) -> [Joints; 4] {
        if t >= self.own_duration() {
            return [self.end, [0.0; 6], [0.0; 6], [0.0; 6]];
        }
        let mut out = [self.start, [0.0; 6], [0.0; 6], [0.0; 6]];
        for (begin, part) in &self.parts {
            let local = t - begin;
            if local <= 0.0 {
                continue;
            }
            let st = if local >= part.duration() {
                [part.end, [0.0; 6], [0.0; 6], [0.0; 6]]
            } else if positions_only {
                [part.position(local), [0.0; 6], [0.0; 6], [0.0; 6]]
            } else {
                part.state(local)
            };
            for j in 0..6 {
                out[0][j] += st[0][j] - part.start[j];
            }
            for k in 1..4 {
                for j in 0..6 {
                    out[k][j] += st[k][j];
                }
            }
        }
        out
    }

    /// Runs the section `factor` (≥ 1) times slower: the same path, every time stretched by
    /// `factor`, so velocities shrink by `factor`, accelerations by its square and jerks by its
    /// cube, and every limit the section kept is still kept. Repeated calls multiply. Factors
    /// below 1 or not finite are ignored.
    pub fn slow_down(&mut self, factor: f64) {
        if factor.is_finite() && factor > 1.0 {
            self.stretch *= factor;
        }
    }

    /// How many times slower than its profile the section runs (1 unless slowed down).
    pub fn time_scale(&self) -> f64 {
        self.stretch
    }

    /// A section along a path of one straight segment that follows `curve` (a profile of the
    /// arc length, from 0 to the segment's length) instead of `profile`, which is kept for the
    /// figures only.
    pub fn straight(path: BlendedPath, profile: Profile, curve: SCurve) -> Self {
        Self {
            s_curve: Some(curve),
            ..Self::new(path, profile, 0.0)
        }
    }

    /// A section through the points of `path` along `spline`, following `curve` (a profile of
    /// the spline's parameter); `profile` is kept for the figures only.
    pub fn along_spline(
        path: BlendedPath,
        profile: Profile,
        spline: JointSpline,
        curve: SCurve,
    ) -> Self {
        Self {
            spline: Some(spline),
            ..Self::straight(path, profile, curve)
        }
    }

    /// Where the section passes its `i`-th point: the spline's knot, or the middle of the
    /// point's blend on the path (of the first part for an overlapped section).
    pub fn mark(&self, i: usize) -> f64 {
        if let Some((_, first)) = self.parts.first() {
            return first.mark(i);
        }
        match &self.spline {
            Some(sp) => sp.knots.get(i).copied().unwrap_or(sp.length()),
            None => self.path.marks[i],
        }
    }

    /// Duration of the section `[s]`.
    pub fn duration(&self) -> f64 {
        self.stretch * self.own_duration()
    }

    /// Duration before any slow-down `[s]`.
    fn own_duration(&self) -> f64 {
        if !self.parts.is_empty() {
            return self
                .parts
                .iter()
                .map(|(begin, part)| begin + part.duration())
                .fold(0.0, f64::max);
        }
        if let Some(c) = &self.capped {
            return c.duration;
        }
        match &self.s_curve {
            Some(c) => c.duration,
            None => self.profile.duration() + self.window,
        }
    }

    /// Time `[s]` at which the section reaches arc length `s` of its path (without the
    /// filter's lag).
    pub fn time_at_s(&self, s: f64) -> f64 {
        self.stretch * self.own_time_at_s(s)
    }

    fn own_time_at_s(&self, s: f64) -> f64 {
        if let Some((_, first)) = self.parts.first() {
            return first.time_at_s(s);
        }
        if let Some(c) = &self.capped {
            return c.time_at(s);
        }
        let Some(c) = &self.s_curve else {
            return self.profile.time_at_s(s);
        };
        // The arc length grows monotonically: bisection.
        let (mut lo, mut hi) = (0.0, c.duration);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if c.at(mid).0 < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    /// State along the straight segment of an S-curve section at local time `t`.
    fn along(&self, curve: &SCurve, t: f64) -> [Joints; 4] {
        self.along_at(curve.at(t), t >= curve.duration)
    }

    /// State along the segment (or spline) at arc length `s` with its derivatives `sd`, `sdd`,
    /// `sddd`; exactly at the end when `done`.
    fn along_at(&self, (s, sd, sdd, sddd): (f64, f64, f64, f64), done: bool) -> [Joints; 4] {
        let [q, d1, d2, d3] = match &self.spline {
            Some(sp) => sp.eval(s),
            None => {
                let (q, d1, _) = self.path.eval(s);
                [q, d1, [0.0; 6], [0.0; 6]]
            }
        };
        let mut out = [q, [0.0; 6], [0.0; 6], [0.0; 6]];
        for j in 0..6 {
            out[1][j] = d1[j] * sd;
            out[2][j] = d1[j] * sdd + d2[j] * sd * sd;
            out[3][j] = d1[j] * sddd + 3.0 * d2[j] * sd * sdd + d3[j] * sd * sd * sd;
        }
        if done {
            out[0] = self.end;
        }
        out
    }

    /// State of the unfiltered profile at `t`.
    pub fn base(&self, t: f64) -> [Joints; 4] {
        base_state(&self.path, &self.profile, &self.start, &self.end, t)
    }

    /// ∫₀^t q dt of the unfiltered profile (rest outside).
    fn integral(&self, t: f64) -> Joints {
        let tb = self.profile.duration();
        if t <= 0.0 {
            return self.start.map(|q| q * t);
        }
        if t >= tb {
            let last = *self.cumulative.last().unwrap_or(&[0.0; 6]);
            return std::array::from_fn(|j| last[j] + self.end[j] * (t - tb));
        }
        let n = self.profile.t.len() - 1;
        let i = self.profile.t[1..n].partition_point(|&ti| ti <= t);
        let part = gauss(
            &self.path,
            &self.profile,
            &self.start,
            &self.end,
            self.profile.t[i],
            t,
        );
        std::array::from_fn(|j| self.cumulative[i][j] + part[j])
    }

    /// State at local time `t` (clamped to the section).
    pub fn state(&self, t: f64) -> [Joints; 4] {
        let k = self.stretch;
        let mut out = self.own_state(t / k);
        if k != 1.0 {
            let mut scale = 1.0;
            for derivative in &mut out[1..] {
                scale /= k;
                for v in derivative.iter_mut() {
                    *v *= scale;
                }
            }
        }
        out
    }

    /// State at local time `t` of the profile before any slow-down.
    fn own_state(&self, t: f64) -> [Joints; 4] {
        if !self.parts.is_empty() {
            return self.parts_state(t, false);
        }
        if let Some(c) = &self.capped {
            return self.along_at(c.at(t), t >= c.duration);
        }
        if let Some(c) = &self.s_curve {
            return self.along(c, t);
        }
        let w = self.window;
        if w <= 0.0 {
            return self.base(t);
        }
        let t = t.clamp(0.0, self.own_duration());
        let a = self.base(t);
        let b = self.base(t - w);
        let (qa, qb) = (self.integral(t), self.integral(t - w));
        let mut out = [[0.0; 6]; 4];
        for j in 0..6 {
            out[0][j] = (qa[j] - qb[j]) / w;
            out[1][j] = (a[0][j] - b[0][j]) / w;
            out[2][j] = (a[1][j] - b[1][j]) / w;
            out[3][j] = (a[2][j] - b[2][j]) / w;
        }
        if t >= self.own_duration() {
            out[0] = self.end;
        }
        out
    }

    /// Positions only at local time `t`.
    pub fn position(&self, t: f64) -> Joints {
        let t = t / self.stretch;
        if !self.parts.is_empty() {
            return self.parts_state(t, true)[0];
        }
        if let Some(c) = &self.capped {
            return self.along_at(c.at(t), t >= c.duration)[0];
        }
        if let Some(c) = &self.s_curve {
            return self.along(c, t)[0];
        }
        let w = self.window;
        if w <= 0.0 {
            return self.base(t)[0];
        }
        let t = t.clamp(0.0, self.own_duration());
        if t >= self.own_duration() {
            return self.end;
        }
        let (qa, qb) = (self.integral(t), self.integral(t - w));
        std::array::from_fn(|j| (qa[j] - qb[j]) / w)
    }
}

fn gauss(
    path: &BlendedPath,
    profile: &Profile,
    start: &Joints,
    end: &Joints,
    t0: f64,
    t1: f64,
) -> Joints {
    let h = t1 - t0;
    let mut out = [0.0; 6];
    if h <= 0.0 {
        return out;
    }
    for (node, weight) in GL {
        let q = base_state(path, profile, start, end, t0 + node * h)[0];
        for j in 0..6 {
            out[j] += weight * h * q[j];
        }
    }
    out
}

/// A timed trajectory: sections from stop to stop, one after the other.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The sections in order.
    pub sections: Vec<Section>,
    /// Start time of each section `[s]`.
    pub starts: Vec<f64>,
    /// Time at which the trajectory passes closest to each waypoint of the path `[s]`.
    pub waypoint_times: Vec<f64>,
}

impl Trajectory {
    fn locate(&self, t: f64) -> usize {
        self.starts.partition_point(|&s| s <= t).saturating_sub(1)
    }

    /// Runs section `i` `factors[i]` times slower ([`Section::slow_down`]; missing factors and
    /// factors ≤ 1 leave a section as it is), and moves the later sections and the waypoint
    /// times to match.
    pub fn slow_down(&mut self, factors: &[f64]) {
        self.change_sections(|i, sec| {
            if let Some(&f) = factors.get(i) {
                sec.slow_down(f);
            }
        });
    }

    /// Changes the sections with `change` (called with each index and section; it may change
    /// their durations, not their paths), then moves the section starts and the waypoint times
    /// to match (a waypoint keeps its share of its section's duration).
    pub fn change_sections(&mut self, mut change: impl FnMut(usize, &mut Section)) {
        let old_starts = self.starts.clone();
        let old_durations: Vec<f64> = self.sections.iter().map(Section::duration).collect();
        for (i, sec) in self.sections.iter_mut().enumerate() {
            change(i, sec);
        }
        let mut acc = 0.0;
        for (start, sec) in self.starts.iter_mut().zip(&self.sections) {
            *start = acc;
            acc += sec.duration();
        }
        for t in &mut self.waypoint_times {
            let k = old_starts.partition_point(|&s| s <= *t).saturating_sub(1);
            if let (Some(&old), Some(&new), Some(sec), Some(&was)) = (
                old_starts.get(k),
                self.starts.get(k),
                self.sections.get(k),
                old_durations.get(k),
            ) {
                let share = if was > 0.0 { (*t - old) / was } else { 0.0 };
                *t = new + share * sec.duration();
            }
        }
    }
}

impl Trajectory {
    /// Begins section `k` `overlap` `[s]` before section `k − 1` ends, the two becoming one
    /// overlapped section ([`Section::overlapped`]); the later sections and the waypoint times
    /// move earlier by the overlap. Nothing happens for `k` = 0 or out of range.
    pub fn overlap_sections(&mut self, k: usize, overlap: f64) {
        if k == 0 || k >= self.sections.len() {
            return;
        }
        let next = self.sections.remove(k);
        let first = self.sections.remove(k - 1);
        let overlap = overlap.clamp(0.0, first.duration());
        let boundary = self.starts[k];
        self.sections.insert(k - 1, first.overlapped(next, overlap));
        self.starts.remove(k);
        for start in &mut self.starts[k..] {
            *start -= overlap;
        }
        for t in &mut self.waypoint_times {
            if *t >= boundary - 1e-12 {
                *t -= overlap;
            }
        }
    }
}

super::sections::timed_by_sections!(Trajectory);

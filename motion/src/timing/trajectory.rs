//! The timed trajectory: per stop-to-stop section, a time-optimal profile along the blended
//! path, optionally passed through a moving-average (FIR) filter of window `τ` that bounds the
//! jerk: `q_f(t) = (1/τ)∫_{t−τ}^{t} q(r) dr`, so `q̇_f = (q(t) − q(t−τ))/τ`,
//! `q̈_f = (q̇(t) − q̇(t−τ))/τ` and `q⃛_f = (q̈(t) − q̈(t−τ))/τ`. Averages keep velocity,
//! acceleration and position limits; the window is chosen so that the jerk stays within its limit.

use super::path::{BlendedPath, Piece};
use super::topp::Profile;
use crate::sample::{Sample, Timed};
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
    start: Joints,
    end: Joints,
    /// ∫₀^{t_i} q dt at each grid time of the profile.
    cumulative: Vec<Joints>,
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
        let mut cumulative = Vec::with_capacity(profile.t.len());
        let mut acc = [0.0; 6];
        cumulative.push(acc);
        for i in 0..profile.t.len().saturating_sub(1) {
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
            start,
            end,
            cumulative,
        }
    }

    /// Duration of the section `[s]`.
    pub fn duration(&self) -> f64 {
        self.profile.duration() + self.window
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
        let w = self.window;
        if w <= 0.0 {
            return self.base(t);
        }
        let t = t.clamp(0.0, self.duration());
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
        if t >= self.duration() {
            out[0] = self.end;
        }
        out
    }

    /// Positions only at local time `t`.
    pub fn position(&self, t: f64) -> Joints {
        self.state(t)[0]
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
}

impl Timed for Trajectory {
    fn duration(&self) -> f64 {
        match (self.starts.last(), self.sections.last()) {
            (Some(s), Some(sec)) => s + sec.duration(),
            _ => 0.0,
        }
    }

    fn sample_at(&self, t: f64) -> Sample {
        let k = self.locate(t);
        let st = match self.sections.get(k) {
            Some(sec) => sec.state(t - self.starts[k]),
            None => [[0.0; 6]; 4],
        };
        Sample {
            time: t,
            positions: st[0],
            velocities: st[1],
            accelerations: st[2],
            jerks: st[3],
        }
    }
}

//! Inverse kinematics of a robot without OPW parameters: numeric IK over every branch the limits
//! allow. Each solve starts from a seed — the neighbouring configuration the caller gives (the
//! previous pose of the task) and a fixed set of configurations spread over the limits — runs
//! the chain's Levenberg–Marquardt solver to 1e-12 m and rad, and the distinct solutions within
//! the limits are kept, each with its copies two turns apart where the limits allow them (as the
//! analytic solver gives them).

use std::f64::consts::PI;

use kinematics::{IkSolution, IkSolutions, Joints, NumericIkOptions, Singularities, Unreachable};
use nalgebra::Isometry3;

use crate::Robot;

/// Tolerance of the numeric solutions \[m\] and \[rad\]: tight, because the planner takes
/// derivatives of IK along lines by finite differences.
pub const NUMERIC_TOLERANCE: f64 = 1e-12;

/// With a neighbouring configuration given, a solution found from it this close (largest joint
/// change \[rad\]) is taken as the nearest without searching the other branches: another branch
/// of a six-axis arm lies at least about π/2 away in some joint except within a hair of a
/// singularity, where the branches meet and either is right.
pub const NEAR_SHORTCUT_RAD: f64 = 0.3;

/// Two solutions closer than this in every joint \[rad\] are the same.
const SAME: f64 = 1e-7;

fn options() -> NumericIkOptions {
    NumericIkOptions {
        max_iterations: 60,
        restarts: 0,
        tolerance_m: NUMERIC_TOLERANCE,
        tolerance_rad: NUMERIC_TOLERANCE,
        ..NumericIkOptions::default()
    }
}

impl Robot {
    /// The fixed seeds of the branch search: A1 over eight directions, A2 and A3 each in the
    /// lower and the upper part of its range, A5 in the upper part, A4 and A6 at zero (each
    /// clamped into the limits). The wrist flip of every solution found is tried as well.
    pub(crate) fn ik_seeds(&self) -> Vec<Joints> {
        let (lo, hi) = (self.limits.lower, self.limits.upper);
        let at = |i: usize, f: f64| {
            let (a, b) = (lo[i].max(-PI), hi[i].min(PI));
            a + (b - a) * f
        };
        let mut seeds = Vec::with_capacity(32);
        for k in 0..8 {
            let a1 = (-PI + PI / 4.0 * (k as f64 + 0.5)).clamp(lo[0], hi[0]);
            for f2 in [0.2, 0.7] {
                for f3 in [0.25, 0.75] {
                    let mut q = [a1, at(1, f2), at(2, f3), 0.0, at(4, 0.75), 0.0];
                    for i in [3, 5] {
                        q[i] = q[i].clamp(lo[i], hi[i]);
                    }
                    seeds.push(q);
                }
            }
        }
        seeds
    }

    /// One numeric solve of tool0 from `seed`: the joints if they converged within the limits.
    fn solve_from(&self, tool0: &Isometry3<f64>, seed: &Joints) -> Result<Joints, f64> {
        let r = match self.chain.inverse_numeric(tool0, seed, &options()) {
            Ok(r) => r,
            Err(_) => return Err(f64::INFINITY),
        };
        let mut q = [0.0; 6];
        q.copy_from_slice(&r.joints);
        if r.converged() && self.limits.contains(&q) {
            Ok(q)
        } else {
            Err(r.error_m)
        }
    }

    /// Every IK solution of a tool0 pose found numerically; nearest to `near` first when given
    /// (see the module docs and [`NEAR_SHORTCUT_RAD`]).
    pub(crate) fn numeric_inverse(
        &self,
        tool0: &Isometry3<f64>,
        near: Option<&Joints>,
    ) -> IkSolutions {
        let mut out = IkSolutions::default();
        let finite = tool0.translation.vector.iter().all(|v| v.is_finite())
            && tool0.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            out.unreachable = Some(Unreachable::OutOfReach {
                by_m: f64::INFINITY,
            });
            return out;
        }
        let mut found: Vec<Joints> = Vec::new();
        let mut best_miss = f64::INFINITY;
        if let Some(n) = near {
            let start = n.map(|v| v.clamp(-4.0 * PI, 4.0 * PI));
            match self.solve_from(tool0, &start) {
                Ok(q) => {
                    if (0..6).all(|i| (q[i] - n[i]).abs() <= NEAR_SHORTCUT_RAD) {
                        out.solutions.push(self.solution(q, 0, tool0));
                        return out;
                    }
                    found.push(q);
                }
                Err(miss) => best_miss = best_miss.min(miss),
            }
        }
        let mut seeds = self.ik_seeds();
        let mut k = 0;
        while k < seeds.len() {
            let seed = seeds[k];
            k += 1;
            match self.solve_from(tool0, &seed) {
                Ok(q) => {
                    if !found.iter().any(|f| same_modulo_turns(f, &q)) {
                        // The wrist flip of a new solution is a seed of its own (bounded: at a
                        // wrist singularity the solutions form a continuum).
                        if seeds.len() < 64 {
                            seeds.push([q[0], q[1], q[2], q[3] + PI, -q[4], q[5] + PI]);
                        }
                        found.push(q);
                    }
                }
                Err(miss) => best_miss = best_miss.min(miss),
            }
        }
        for (branch, q) in found.iter().enumerate() {
            for c in self.copies_within_limits(q) {
                if !out.solutions.iter().any(|s| same(&s.joints, &c)) {
                    out.solutions.push(self.solution(c, branch as u8, tool0));
                }
            }
        }
        if out.solutions.is_empty() {
            out.unreachable = Some(Unreachable::OutOfReach { by_m: best_miss });
        }
        if let Some(n) = near {
            out.sort_closest_to(n);
        }
        out
    }

    /// `q` and its copies with joints moved by whole turns, within the limits.
    fn copies_within_limits(&self, q: &Joints) -> Vec<Joints> {
        let mut out = vec![[0.0; 6]];
        for i in 0..6 {
            let mut next = Vec::new();
            let base = q[i] - (q[i] / (2.0 * PI)).round() * 2.0 * PI;
            for o in &out {
                for k in -2..=2 {
                    let v = base + f64::from(k) * 2.0 * PI;
                    if v >= self.limits.lower[i] && v <= self.limits.upper[i] {
                        let mut c = *o;
                        c[i] = if (v - q[i]).abs() < 1e-9 { q[i] } else { v };
                        next.push(c);
                    }
                }
            }
            out = next;
        }
        out
    }

    fn solution(&self, joints: Joints, branch: u8, tool0: &Isometry3<f64>) -> IkSolution {
        let p = self.chain.forward(&joints);
        let mut turn = 0u8;
        for (i, v) in joints.iter().enumerate() {
            if *v < 0.0 {
                turn |= 1 << i;
            }
        }
        IkSolution {
            joints,
            // Bits 0 and 1 (overhead, elbow) need the OPW geometry; bit 2 is A5 ≤ 0.
            status: if joints[4] <= 0.0 { 4 } else { 0 },
            turn,
            error_m: (p.translation.vector - tool0.translation.vector).norm(),
            error_rad: p.rotation.angle_to(&tool0.rotation),
            branch,
            singularities: Singularities::default(),
        }
    }
}

fn same(a: &Joints, b: &Joints) -> bool {
    (0..6).all(|i| (a[i] - b[i]).abs() < SAME)
}

fn same_modulo_turns(a: &Joints, b: &Joints) -> bool {
    (0..6).all(|i| {
        let d = (a[i] - b[i]).rem_euclid(2.0 * PI);
        d < SAME || 2.0 * PI - d < SAME
    })
}

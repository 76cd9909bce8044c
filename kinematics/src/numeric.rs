//! Numeric inverse kinematics for any chain: Levenberg–Marquardt on the damped least-squares step
//! `Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`, joints clamped to their limits, with seeded random restarts.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Matrix6, Matrix6xX, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Chain, KinematicsError};

/// Weight of the rotation error when ranking restart candidates [m/rad]: the position matters
/// more for which branch a start leads to.
const CANDIDATE_ROTATION_WEIGHT: f64 = 0.2;

/// Options of [`Chain::inverse_numeric`]: plain data with defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NumericIkOptions {
    /// Iterations per attempt and phase (default 100).
    pub max_iterations: usize,
    /// Random restarts after the first attempt from the initial guess (default 8).
    pub restarts: usize,
    /// Position tolerance \[m\] (default 1e-9).
    pub tolerance_m: f64,
    /// Rotation tolerance \[rad\] (default 1e-9).
    pub tolerance_rad: f64,
    /// Initial damping λ \[m\] (default 1e-3); adapted per iteration.
    pub damping: f64,
    /// Length that weighs rotation against position in the error [m/rad] (default 1).
    pub rotation_weight: f64,
    /// Largest change of one joint per iteration [rad or m] (default 0.8); larger steps are
    /// scaled down.
    pub max_step: f64,
    /// Random configurations drawn per restart; the restart starts from the one whose tip is
    /// nearest the target (default 128).
    pub restart_candidates: usize,
    /// Seed of the restarts (default 0).
    pub seed: u64,
}

impl Default for NumericIkOptions {
    fn default() -> Self {
        NumericIkOptions {
            max_iterations: 100,
            restarts: 8,
            tolerance_m: 1e-9,
            tolerance_rad: 1e-9,
            damping: 1e-3,
            rotation_weight: 1.0,
            max_step: 0.8,
            restart_candidates: 128,
            seed: 0,
        }
    }
}

/// Whether the numeric IK reached the tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum NumericIkStatus {
    /// Both tolerances met.
    Converged,
    /// Every attempt ran out of iterations; `joints` is the best found.
    NotConverged,
}

/// The result of a numeric IK call.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NumericIkResult {
    /// Converged or not.
    pub status: NumericIkStatus,
    /// The best joint values found (within the limits) [rad or m].
    pub joints: Vec<f64>,
    /// Position residual of `joints` \[m\].
    pub error_m: f64,
    /// Rotation residual of `joints` \[rad\].
    pub error_rad: f64,
    /// Iterations over all attempts.
    pub iterations: usize,
    /// Random restarts used (0 when the initial guess converged).
    pub restarts: usize,
}

impl NumericIkResult {
    /// True when converged.
    pub fn converged(&self) -> bool {
        self.status == NumericIkStatus::Converged
    }
}

fn error_vector(
    target: &Isometry3<f64>,
    current: &Isometry3<f64>,
    w: f64,
) -> (Vector6<f64>, f64, f64) {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    let e = Vector6::new(dp.x, dp.y, dp.z, dr.x * w, dr.y * w, dr.z * w);
    (e, dp.norm(), dr.norm())
}

impl Chain {
    /// Joint values that put the tip at `target` (in the base frame), starting from `initial`,
    /// then from random configurations within the limits (seeded by `options.seed`).
    ///
    /// # Errors
    /// [`KinematicsError::WrongDof`] / [`KinematicsError::NonFiniteJoint`] for a bad initial
    /// guess, [`KinematicsError::NonFinitePose`] for a bad target,
    /// [`KinematicsError::InvalidOption`] for bad options. Not converging is not an error: see
    /// the result's status.
    pub fn inverse_numeric(
        &self,
        target: &Isometry3<f64>,
        initial: &[f64],
        options: &NumericIkOptions,
    ) -> Result<NumericIkResult, KinematicsError> {
        self.check_finite(initial)?;
        crate::pose::check_finite_pose(target)?;
        for (field, v) in [
            ("tolerance_m", options.tolerance_m),
            ("tolerance_rad", options.tolerance_rad),
            ("damping", options.damping),
            ("rotation_weight", options.rotation_weight),
            ("max_step", options.max_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(KinematicsError::InvalidOption {
                    field,
                    value: v,
                    expected: "a finite positive number",
                });
            }
        }
        let n = self.dof();
        let (lower, upper) = (self.lower_limits(), self.upper_limits());
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
        let mut scratch = Scratch {
            jac: Matrix6xX::zeros(n),
            trial: vec![0.0; n],
        };
        let mut q = initial.to_vec();
        let w = options.rotation_weight;
        let mut best: Option<(f64, Vec<f64>, f64, f64)> = None;
        let mut iterations = 0;
        let converged = |em: f64, er: f64| em < options.tolerance_m && er < options.tolerance_rad;
        for attempt in 0..=options.restarts {
            if attempt > 0 {
                // The restart starts from the best of a few random configurations within the
                // limits: the one whose tip is nearest the target.
                let mut best_seed = f64::INFINITY;
                let candidate = &mut scratch.trial;
                for _ in 0..options.restart_candidates.max(1) {
                    for i in 0..n {
                        let (lo, hi) = (lower[i].max(-PI), upper[i].min(PI));
                        candidate[i] = if lo < hi {
                            rng.gen_range(lo..hi)
                        } else {
                            lower[i]
                        };
                    }
                    let (e, _, _) =
                        error_vector(target, &self.forward(candidate), CANDIDATE_ROTATION_WEIGHT);
                    if e.norm_squared() < best_seed {
                        best_seed = e.norm_squared();
                        q.copy_from_slice(candidate);
                    }
                }
            }
            // Phase 1 without the limits (fewer local minima), then bring the result into the
            // limits by whole turns; phase 2 with the limits from there if that is not enough.
            let start = q.clone();
            let (mut em, mut er) = self.lm(
                &mut q,
                target,
                options,
                false,
                &mut scratch,
                &mut iterations,
            );
            let inside = wrap_into_limits(&mut q, lower, upper);
            if !(inside && converged(em, er)) {
                // Phase 2 from the attempt's start (in the limits), not from the out-of-limits
                // result: that one lies at a limit of a branch that cannot be reached.
                q.copy_from_slice(&start);
                for i in 0..n {
                    q[i] = q[i].clamp(lower[i], upper[i]);
                }
                (em, er) = self.lm(&mut q, target, options, true, &mut scratch, &mut iterations);
            }
            if converged(em, er) {
                return Ok(NumericIkResult {
                    status: NumericIkStatus::Converged,
                    joints: q,
                    error_m: em,
                    error_rad: er,
                    iterations,
                    restarts: attempt,
                });
            }
            let score = em + er * w;
            if best.as_ref().is_none_or(|b| score < b.0) {
                best = Some((score, q.clone(), em, er));
            }
        }
        let (_, joints, error_m, error_rad) = best.expect("at least one attempt");
        Ok(NumericIkResult {
            status: NumericIkStatus::NotConverged,
            joints,
            error_m,
            error_rad,
            iterations,
            restarts: options.restarts,
        })
    }
}

struct Scratch {
    jac: Matrix6xX<f64>,
    trial: Vec<f64>,
}

/// Moves each joint by whole turns into its limits where it can; true if all are then inside.
fn wrap_into_limits(q: &mut [f64], lower: &[f64], upper: &[f64]) -> bool {
    let tau = 2.0 * PI;
    let mut inside = true;
    for i in 0..q.len() {
        if q[i] < lower[i] || q[i] > upper[i] {
            let k = ((lower[i] - q[i]) / tau).ceil();
            let v = q[i] + k * tau;
            if v <= upper[i] {
                q[i] = v;
            } else {
                inside = false;
            }
        }
    }
    inside
}

impl Chain {
    /// Levenberg–Marquardt iterations from `q` (updated in place); with `limits`, a box-constrained
    /// step (joints pushed against a limit are frozen). Returns the residuals \[m\], \[rad\].
    fn lm(
        &self,
        q: &mut [f64],
        target: &Isometry3<f64>,
        options: &NumericIkOptions,
        limits: bool,
        scratch: &mut Scratch,
        iterations: &mut usize,
    ) -> (f64, f64) {
        let n = self.dof();
        let (lower, upper) = (self.lower_limits(), self.upper_limits());
        let w = options.rotation_weight;
        let jac = &mut scratch.jac;
        let trial = &mut scratch.trial;
        let mut lambda = options.damping;
        let pose = self.jacobian_into(q, jac);
        jac.rows_mut(3, 3).scale_mut(w);
        let (mut e, mut em, mut er) = error_vector(target, &pose, w);
        for _ in 0..options.max_iterations {
            if em < options.tolerance_m && er < options.tolerance_rad {
                break;
            }
            *iterations += 1;
            let mut frozen = 0u64;
            let mut dq = None;
            for _ in 0..=n {
                let mut jf = jac.clone();
                for i in 0..n.min(64) {
                    if frozen & (1 << i) != 0 {
                        jf.column_mut(i).fill(0.0);
                    }
                }
                let jjt: Matrix6<f64> =
                    &jf * jf.transpose() + Matrix6::identity() * (lambda * lambda);
                let Some(chol) = jjt.cholesky() else {
                    dq = None;
                    break;
                };
                let step = jf.transpose() * chol.solve(&e);
                let mut more = false;
                if limits {
                    for i in 0..n.min(64) {
                        let out = (q[i] <= lower[i] && step[i] < 0.0)
                            || (q[i] >= upper[i] && step[i] > 0.0);
                        if out && frozen & (1 << i) == 0 {
                            frozen |= 1 << i;
                            more = true;
                        }
                    }
                }
                dq = Some(step);
                if !more {
                    break;
                }
            }
            let Some(dq) = dq else {
                lambda *= 10.0;
                continue;
            };
            let biggest = dq.amax();
            let mut scale = if biggest > options.max_step {
                options.max_step / biggest
            } else {
                1.0
            };
            // Backtracking along the Gauss–Newton direction before raising the damping: near a
            // singularity the damped (gradient-like) direction crawls.
            let mut accepted = false;
            for _ in 0..4 {
                for i in 0..n {
                    let v = q[i] + dq[i] * scale;
                    trial[i] = if limits {
                        v.clamp(lower[i], upper[i])
                    } else {
                        v
                    };
                }
                let trial_pose = self.forward(trial);
                let (te, tem, ter) = error_vector(target, &trial_pose, w);
                if te.norm_squared() < e.norm_squared() {
                    q.copy_from_slice(trial);
                    self.jacobian_into(q, jac);
                    jac.rows_mut(3, 3).scale_mut(w);
                    (e, em, er) = (te, tem, ter);
                    accepted = true;
                    break;
                }
                scale *= 0.5;
            }
            if accepted {
                lambda = (lambda * 0.3).max(1e-9);
            } else {
                lambda *= 8.0;
                if lambda > 1e3 {
                    break;
                }
            }
        }
        (em, er)
    }
}

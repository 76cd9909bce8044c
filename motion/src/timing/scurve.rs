//! The jerk-limited rest-to-rest profile of one scalar (the seven-segment "S-curve"), for a
//! straight joint-space segment: the time-optimal motion under speed, acceleration and jerk
//! limits (Biagiotti & Melchiorri, 2008, § 3.4).
//!
//! ```
//! use motion::timing::SCurve;
//! let c = SCurve::new(3.0, 2.0, 4.0, 40.0);
//! assert!((c.duration - (3.0 / 2.0 + 2.0 / 4.0 + 4.0 / 40.0)).abs() < 1e-12);
//! assert_eq!(c.at(c.duration).0, 3.0);
//! ```

/// A jerk-limited rest-to-rest profile from 0 to `length` (the seven-segment "S-curve"):
/// jerk ±`jerk` while the acceleration ramps, acceleration up to `acceleration`, speed up to
/// `peak`. Phases that the distance does not allow are dropped (no cruise, or the
/// acceleration not reaching its limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SCurve {
    /// Distance [path unit].
    pub length: f64,
    /// Peak speed reached [unit/s].
    pub peak: f64,
    /// Peak acceleration reached [unit/s²].
    pub acceleration: f64,
    /// Jerk of the ramps [unit/s³].
    pub jerk: f64,
    /// Duration of each acceleration ramp \[s\].
    pub ramp: f64,
    /// Duration of the whole acceleration phase (ramp up, constant, ramp down) \[s\].
    pub accelerating: f64,
    /// Total duration \[s\].
    pub duration: f64,
}

impl SCurve {
    /// The fastest rest-to-rest profile over `length` within `max_speed`, `max_acceleration` and
    /// `max_jerk` (all > 0).
    pub fn new(length: f64, max_speed: f64, max_acceleration: f64, max_jerk: f64) -> SCurve {
        let length = length.max(0.0);
        let (v, a, j) = (max_speed, max_acceleration, max_jerk);
        // The acceleration phase up to speed `vp`: its ramp, its duration, its distance.
        let phase = |vp: f64| -> (f64, f64, f64) {
            let (ramp, accelerating) = if vp * j >= a * a {
                (a / j, vp / a + a / j)
            } else {
                let r = (vp / j).sqrt();
                (r, 2.0 * r)
            };
            (ramp, accelerating, 0.5 * vp * accelerating)
        };
        let (ramp, accelerating, distance) = phase(v);
        let (peak, ramp, accelerating, cruise) = if 2.0 * distance <= length {
            (v, ramp, accelerating, (length - 2.0 * distance) / v)
        } else {
            // The speed reached when the two acceleration phases cover the whole length.
            let with_full = 0.5 * a * (-a / j + (a * a / (j * j) + 4.0 * length / a).sqrt());
            let vp = if with_full * j >= a * a {
                with_full
            } else {
                (0.5 * length * j.sqrt()).powf(2.0 / 3.0)
            };
            let (r, acc, _) = phase(vp);
            (vp, r, acc, 0.0)
        };
        let duration = if length == 0.0 {
            0.0
        } else {
            2.0 * accelerating + cruise
        };
        SCurve {
            length,
            peak,
            acceleration: j * ramp,
            jerk: j,
            ramp,
            accelerating,
            duration,
        }
    }

    /// The same profile run `factor` (≥ 1) times slower: every duration times `factor`, the
    /// speed divided by it, the acceleration by its square and the jerk by its cube (so
    /// `stretched(k).at(k t)` is `at(t)` with the derivatives scaled). Factors ≤ 1 or not finite
    /// return the profile unchanged.
    #[must_use]
    pub fn stretched(&self, factor: f64) -> SCurve {
        if !(factor.is_finite() && factor > 1.0) {
            return *self;
        }
        SCurve {
            length: self.length,
            peak: self.peak / factor,
            acceleration: self.acceleration / (factor * factor),
            jerk: self.jerk / (factor * factor * factor),
            ramp: self.ramp * factor,
            accelerating: self.accelerating * factor,
            duration: self.duration * factor,
        }
    }

    /// Position, speed, acceleration and jerk at `t` (clamped to the profile).
    pub fn at(&self, t: f64) -> (f64, f64, f64, f64) {
        if self.duration == 0.0 {
            return (self.length, 0.0, 0.0, 0.0);
        }
        let t = t.clamp(0.0, self.duration);
        if t > 0.5 * self.duration {
            // The deceleration mirrors the acceleration.
            let (s, v, a, j) = self.accelerate(self.duration - t);
            return (self.length - s, v, -a, j);
        }
        self.accelerate(t)
    }

    /// The state at `t` from the start, up to the middle of the profile.
    fn accelerate(&self, t: f64) -> (f64, f64, f64, f64) {
        let (j, r, ta, a) = (self.jerk, self.ramp, self.accelerating, self.acceleration);
        // State at the end of the first ramp and of the constant acceleration.
        let (v1, s1) = (0.5 * j * r * r, j * r * r * r / 6.0);
        let hold = ta - 2.0 * r;
        let (v2, s2) = (v1 + a * hold, s1 + v1 * hold + 0.5 * a * hold * hold);
        if t <= r {
            (j * t * t * t / 6.0, 0.5 * j * t * t, j * t, j)
        } else if t <= ta - r {
            let u = t - r;
            (s1 + v1 * u + 0.5 * a * u * u, v1 + a * u, a, 0.0)
        } else if t <= ta {
            let u = t - (ta - r);
            (
                s2 + v2 * u + 0.5 * a * u * u - j * u * u * u / 6.0,
                v2 + a * u - 0.5 * j * u * u,
                a - j * u,
                -j,
            )
        } else {
            let (s3, v3) = (
                s2 + v2 * r + 0.5 * a * r * r - j * r * r * r / 6.0,
                self.peak,
            );
            (s3 + v3 * (t - ta), v3, 0.0, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stretched_profile_is_the_same_motion_slower() {
        for c in [
            SCurve::new(3.0, 2.0, 4.0, 40.0),
            SCurve::new(0.01, 2.0, 4.0, 40.0),
            SCurve::new(0.3, 2.0, 4.0, 400.0),
        ] {
            let k = 2.5;
            let slow = c.stretched(k);
            assert!((slow.duration - k * c.duration).abs() < 1e-12);
            for i in 0..=50 {
                let t = c.duration * i as f64 / 50.0;
                let (s, v, a, j) = c.at(t);
                let (s2, v2, a2, j2) = slow.at(k * t);
                assert!((s - s2).abs() < 1e-12, "{s} {s2}");
                assert!((v / k - v2).abs() < 1e-12);
                assert!((a / (k * k) - a2).abs() < 1e-12);
                assert!((j / (k * k * k) - j2).abs() < 1e-12);
            }
            assert_eq!(c.stretched(0.5), c);
        }
    }

    /// Samples `c` on a fine grid: the largest |speed|, |acceleration| and |jerk| seen, and
    /// the largest disagreement of each with the finite difference of the one below.
    fn s_curve_extremes(c: &SCurve) -> ([f64; 3], [f64; 3]) {
        let n = 20_000;
        let dt = c.duration / n as f64;
        let mut peak = [0.0f64; 3];
        let mut misfit = [0.0f64; 3];
        let mut prev = c.at(0.0);
        for k in 1..=n {
            let now = c.at(k as f64 * dt);
            let values = [now.1, now.2, now.3];
            let slopes = [
                (now.0 - prev.0) / dt,
                (now.1 - prev.1) / dt,
                (now.2 - prev.2) / dt,
            ];
            let means = [
                0.5 * (now.1 + prev.1),
                0.5 * (now.2 + prev.2),
                0.5 * (now.3 + prev.3),
            ];
            for i in 0..3 {
                peak[i] = peak[i].max(values[i].abs());
                // the jerk jumps at phase boundaries: compare the acceleration's slope with
                // the larger of the two jerks there
                let tol = if i == 2 { c.jerk * 2.0 } else { 0.0 };
                misfit[i] = misfit[i].max(((slopes[i] - means[i]).abs() - tol).max(0.0));
            }
            prev = now;
        }
        (peak, misfit)
    }

    #[test]
    fn s_curve_keeps_every_limit_and_reaches_the_end_at_rest() {
        // (length, speed, acceleration, jerk): cruise; no cruise but full acceleration; jerk
        // only; and the robot's own ratio (jerk = 10 × acceleration) on a short move
        let cases = [
            (3.0, 2.0, 4.0, 40.0),
            (1.0, 2.0, 4.0, 40.0),
            (0.01, 2.0, 4.0, 40.0),
            (0.088, 0.25, 2.0, 20.0),
        ];
        for (l, v, a, j) in cases {
            let c = SCurve::new(l, v, a, j);
            let (end, v_end, a_end, _) = c.at(c.duration);
            assert!((end - l).abs() < 1e-12 && v_end.abs() < 1e-12 && a_end.abs() < 1e-9);
            let (peak, misfit) = s_curve_extremes(&c);
            assert!(peak[0] <= v * (1.0 + 1e-12), "{l}: speed {}", peak[0]);
            assert!(
                peak[1] <= a * (1.0 + 1e-12),
                "{l}: acceleration {}",
                peak[1]
            );
            assert!(peak[2] <= j * (1.0 + 1e-12), "{l}: jerk {}", peak[2]);
            // continuous position, speed and acceleration: each is the integral of the next
            assert!(
                misfit[0] < 1e-6 * v && misfit[1] < 1e-3 * a,
                "{l}: {misfit:?}"
            );
        }
        // The classic closed form when every phase is there: L/v + v/a + a/j.
        let long = SCurve::new(3.0, 2.0, 4.0, 40.0);
        assert!((long.duration - (1.5 + 0.5 + 0.1)).abs() < 1e-12);
        assert!((long.peak - 2.0).abs() < 1e-12 && (long.acceleration - 4.0).abs() < 1e-12);
        // Jerk only (the acceleration never saturates): duration (32 L / j)^(1/3).
        let short = SCurve::new(0.01, 2.0, 4.0, 40.0);
        assert!((short.duration - (32.0 * 0.01 / 40.0f64).cbrt()).abs() < 1e-12);
        assert!(short.acceleration < 4.0);
        // Without a jerk limit it is the trapezoid (1 m at 2 m/s and 4 m/s²: 1 s, exactly
        // full); the jerk limit costs time.
        let unlimited = SCurve::new(1.0, 2.0, 4.0, 1e9).duration;
        assert!((unlimited - 1.0).abs() < 1e-3, "{unlimited}");
        assert!(SCurve::new(1.0, 2.0, 4.0, 40.0).duration > unlimited + 0.05);
    }
}

//! A rest-to-rest jerk-limited profile of a path parameter whose speed is capped on an interval
//! of the path: full speed up to the interval, at most the cap inside it, full speed after it.
//! Used where a reduced-speed zone covers part of a straight section ([`crate::zone`]).
//!
//! The profile is built of constant-jerk pieces: every speed change is the jerk-limited
//! trapezoid (or triangle) of acceleration, the time-optimal change between two speeds at rest
//! acceleration, and the speed before and after the interval rises as high as the distance
//! allows (found by bisection, the rest of the distance cruised).
//!
//! ```
//! use motion::timing::capped::CappedCurve;
//! let c = CappedCurve::new(1.0, 2.0, 4.0, 40.0, 0.4, 0.6, 0.1).unwrap();
//! let (s, v, _, _) = c.at(c.time_at(0.5));
//! assert!((s - 0.5).abs() < 1e-9 && v <= 0.1 + 1e-12);
//! assert!((c.at(c.duration).0 - 1.0).abs() < 1e-12);
//! ```

/// The profile: constant-jerk pieces, each with its start time and the state there.
#[derive(Debug, Clone, PartialEq)]
pub struct CappedCurve {
    /// Distance [path unit].
    pub length: f64,
    /// Start of the capped interval [path unit].
    pub from: f64,
    /// End of the capped interval [path unit].
    pub to: f64,
    /// Highest speed on the interval [unit/s].
    pub cap: f64,
    /// Total duration \[s\].
    pub duration: f64,
    /// Per piece: start time, position, speed, acceleration there, and its jerk.
    pieces: Vec<[f64; 5]>,
}

/// Duration of a jerk-limited speed change by `dv` ≥ 0 from and to zero acceleration.
fn change_time(dv: f64, a: f64, j: f64) -> f64 {
    if dv <= 0.0 {
        0.0
    } else if dv * j >= a * a {
        dv / a + a / j
    } else {
        2.0 * (dv / j).sqrt()
    }
}

/// Distance covered by the speed change from `v1` to `v2` (the acceleration is symmetric, so
/// the mean speed is the mean of the two).
fn change_distance(v1: f64, v2: f64, a: f64, j: f64) -> f64 {
    0.5 * (v1 + v2) * change_time((v2 - v1).abs(), a, j)
}

struct Builder {
    state: [f64; 4],
    pieces: Vec<[f64; 5]>,
    a: f64,
    j: f64,
}

impl Builder {
    fn piece(&mut self, duration: f64, jerk: f64) {
        if duration <= 0.0 {
            return;
        }
        let [t, s, v, a] = self.state;
        self.pieces.push([t, s, v, a, jerk]);
        let d = duration;
        self.state = [
            t + d,
            s + v * d + a * d * d / 2.0 + jerk * d * d * d / 6.0,
            v + a * d + jerk * d * d / 2.0,
            a + jerk * d,
        ];
    }

    /// The jerk-limited change to speed `target`, ending at zero acceleration.
    fn change(&mut self, target: f64) {
        let dv = target - self.state[2];
        let (a, j) = (self.a, self.j);
        let sign = dv.signum();
        let dv = dv.abs();
        if dv <= 0.0 {
            return;
        }
        if dv * j >= a * a {
            let ramp = a / j;
            self.piece(ramp, sign * j);
            self.piece(dv / a - ramp, 0.0);
            self.piece(ramp, -sign * j);
        } else {
            let ramp = (dv / j).sqrt();
            self.piece(ramp, sign * j);
            self.piece(ramp, -sign * j);
        }
        // the ramps end at the speed and zero acceleration up to rounding
        self.state[2] = target;
        self.state[3] = 0.0;
    }

    /// From the present speed to `end` over `distance`, as fast as `vmax` allows; `false` if
    /// even the direct change needs more distance.
    fn travel(&mut self, end: f64, distance: f64, vmax: f64) -> bool {
        let start = self.state[2];
        let (a, j) = (self.a, self.j);
        let need = |vp: f64| change_distance(start, vp, a, j) + change_distance(vp, end, a, j);
        let low = start.max(end);
        if need(low) > distance * (1.0 + 1e-12) {
            return false;
        }
        let peak = if need(vmax) <= distance {
            vmax
        } else {
            let (mut lo, mut hi) = (low, vmax);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if need(mid) <= distance {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let cruise = (distance - need(peak)).max(0.0);
        self.change(peak);
        if peak > 0.0 {
            self.piece(cruise / peak, 0.0);
        }
        self.change(end);
        true
    }
}

impl CappedCurve {
    /// The fastest profile from rest at 0 to rest at `length` within `max_speed`,
    /// `max_acceleration` and `max_jerk` (all > 0) whose speed stays at most `cap` on
    /// [`from`, `to`]. `None` when there is nothing to gain over running the whole length at
    /// the cap: the interval covers the whole length, or the profile cannot reach the cap's
    /// speed before the interval or stop after it, or the arguments are not finite and
    /// positive.
    pub fn new(
        length: f64,
        max_speed: f64,
        max_acceleration: f64,
        max_jerk: f64,
        from: f64,
        to: f64,
        cap: f64,
    ) -> Option<CappedCurve> {
        let positive = [length, max_speed, max_acceleration, max_jerk, cap]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0);
        if !(positive && from.is_finite() && to.is_finite()) || from > to {
            return None;
        }
        let (from, to) = (from.max(0.0), to.min(length));
        if from <= 0.0 && to >= length {
            return None;
        }
        let cap = cap.min(max_speed);
        let mut b = Builder {
            state: [0.0; 4],
            pieces: Vec::new(),
            a: max_acceleration,
            j: max_jerk,
        };
        let (a, j) = (max_acceleration, max_jerk);
        // up to the interval at full speed and into it at the cap, or, starting inside it,
        // up to the cap within it
        let start_inside = change_distance(0.0, cap, a, j);
        let end_inside = change_distance(cap, 0.0, a, j);
        let mut inside = to - from;
        if from > 0.0 {
            if !b.travel(cap, from, max_speed) {
                return None;
            }
        } else {
            b.change(cap);
            inside -= start_inside;
        }
        if to >= length {
            inside -= end_inside;
        }
        if inside < 0.0 {
            return None;
        }
        b.piece(inside / cap, 0.0);
        if to < length {
            if !b.travel(0.0, length - to, max_speed) {
                return None;
            }
        } else {
            b.change(0.0);
        }
        Some(CappedCurve {
            length,
            from,
            to,
            cap,
            duration: b.state[0],
            pieces: b.pieces,
        })
    }

    /// Position, speed, acceleration and jerk at `t` (clamped to the profile; rest at the
    /// end, exactly at `length`).
    pub fn at(&self, t: f64) -> (f64, f64, f64, f64) {
        if t >= self.duration {
            return (self.length, 0.0, 0.0, 0.0);
        }
        let t = t.max(0.0);
        let k = self.pieces.partition_point(|p| p[0] <= t).saturating_sub(1);
        let Some(&[t0, s, v, a, j]) = self.pieces.get(k) else {
            return (0.0, 0.0, 0.0, 0.0);
        };
        let d = t - t0;
        (
            (s + v * d + a * d * d / 2.0 + j * d * d * d / 6.0).min(self.length),
            v + a * d + j * d * d / 2.0,
            a + j * d,
            j,
        )
    }

    /// The time at which the profile reaches position `s` (bisection; the position grows
    /// monotonically).
    pub fn time_at(&self, s: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, self.duration);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.at(mid).0 < s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::SCurve;

    /// Samples `c` every 10 µs: the largest |speed|, |acceleration|, |jerk|, the largest speed on
    /// the capped interval, and the largest step of position, speed and acceleration against
    /// the integral of the one below (continuity).
    fn sweep(c: &CappedCurve) -> ([f64; 3], f64, f64) {
        let dt = 1e-5;
        let n = (c.duration / dt).ceil() as usize;
        let (mut peak, mut capped, mut misfit) = ([0.0f64; 3], 0.0f64, 0.0f64);
        let mut prev = c.at(0.0);
        for k in 1..=n {
            let now = c.at((k as f64 * dt).min(c.duration));
            for (i, v) in [now.1, now.2, now.3].into_iter().enumerate() {
                peak[i] = peak[i].max(v.abs());
            }
            if (c.from..=c.to).contains(&now.0) {
                capped = capped.max(now.1);
            }
            // position from the mean speed, speed from the mean acceleration
            misfit = misfit
                .max((now.0 - prev.0 - 0.5 * (now.1 + prev.1) * dt).abs() / dt)
                .max((now.1 - prev.1 - 0.5 * (now.2 + prev.2) * dt).abs() / dt);
            assert!(now.1 >= -1e-9, "the profile never goes back");
            prev = now;
        }
        (peak, capped, misfit)
    }

    #[test]
    fn the_cap_holds_on_its_interval_and_the_limits_everywhere() {
        let (v, a, j) = (2.0, 4.0, 40.0);
        for (length, from, to, cap) in [
            (1.0, 0.4, 0.6, 0.1),
            (1.0, 0.05, 0.9, 0.3),
            (3.0, 1.0, 1.2, 1.5),
            (1.0, 0.0, 0.3, 0.2),
            (1.0, 0.7, 1.0, 0.2),
            (0.2, 0.09, 0.11, 0.05),
        ] {
            let c = CappedCurve::new(length, v, a, j, from, to, cap).unwrap();
            let (peak, capped, misfit) = sweep(&c);
            assert!(
                peak[0] <= v * (1.0 + 1e-9),
                "{length} {from}: speed {}",
                peak[0]
            );
            assert!(peak[1] <= a * (1.0 + 1e-9), "acceleration {}", peak[1]);
            assert!(peak[2] <= j * (1.0 + 1e-9), "jerk {}", peak[2]);
            assert!(capped <= cap * (1.0 + 1e-9), "{capped} > {cap}");
            assert!(misfit < 1e-3, "not continuous: {misfit}");
            assert!((c.at(c.duration).0 - length).abs() < 1e-12);
            // faster than the whole length at the cap, slower than no cap at all
            let whole_slow = SCurve::new(length, cap, a, j).duration;
            let free = SCurve::new(length, v, a, j).duration;
            assert!(
                c.duration < whole_slow && c.duration > free,
                "{length} {from} {to}"
            );
            // it reaches the full speed before the interval when there is room, e.g. here
            if (length, from) == (3.0, 1.0) {
                assert!((peak[0] - v).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn nothing_to_gain_or_no_room_gives_none() {
        let c = |from, to, cap| CappedCurve::new(1.0, 2.0, 4.0, 40.0, from, to, cap);
        assert!(c(0.0, 1.0, 0.1).is_none(), "the whole length is capped");
        assert!(c(-0.5, 1.5, 0.1).is_none());
        // a cap of 1.9 needs more than 1 mm to reach from rest
        assert!(c(0.001, 0.5, 1.9).is_none());
        assert!(c(0.6, 0.4, 0.1).is_none(), "from after to");
        assert!(c(0.4, 0.6, f64::NAN).is_none());
    }
}

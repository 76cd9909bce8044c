//! A float with a wide exponent, for the fast post-optimisation: γ^k underflows f64 for
//! k > ~3300 at γ = 0.8 (n = 12 has distances up to 4095), which would make far states look
//! alike. `Wide` keeps a mantissa in [0.5, 1) and an i64 binary exponent, and gives exactly the
//! f64 result whenever that result is a normal f64.

use std::cmp::Ordering;

/// m · 2^e with |m| in [0.5, 1), or m ∈ {0, −∞} with e = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wide {
    m: f64,
    e: i64,
}

/// Exponents beyond this magnitude are not converted back to f64 arithmetic.
const SAFE: i64 = 1000;

/// 2^`n`, exactly what `2f64.powi(n)` gives: built from its bits for the normal range (where
/// `powi` is exact as well), `powi` beyond.
fn pow2(n: i32) -> f64 {
    if (-1022..=1023).contains(&n) {
        f64::from_bits(((n + 1023) as u64) << 52)
    } else {
        2f64.powi(n)
    }
}

impl Wide {
    pub(crate) const ZERO: Wide = Wide { m: 0.0, e: 0 };
    pub(crate) const NEG_INFINITY: Wide = Wide {
        m: f64::NEG_INFINITY,
        e: 0,
    };

    /// From a finite or −∞ f64 (normal or zero; subnormals are rescaled exactly).
    pub(crate) fn from_f64(x: f64) -> Wide {
        if x == 0.0 || !x.is_finite() {
            return Wide { m: x, e: 0 };
        }
        let mut m = x;
        let mut e = 0i64;
        if m.abs() < f64::MIN_POSITIVE {
            m *= pow2(600);
            e -= 600;
        }
        let exp = ((m.to_bits() >> 52) & 0x7ff) as i64 - 1022;
        // Scale by 2^-exp in two exact steps (|exp| ≤ 1024).
        let half = exp / 2;
        m = m * pow2(-half as i32) * pow2(-(exp - half) as i32);
        Wide { m, e: e + exp }
    }

    /// The nearest f64 (0 when it underflows).
    pub(crate) fn to_f64(self) -> f64 {
        if self.m == 0.0 || !self.m.is_finite() {
            return self.m;
        }
        if self.e < -1100 {
            return 0.0 * self.m.signum();
        }
        if self.e <= 1023 && self.e >= -1021 {
            return self.m * pow2(self.e as i32);
        }
        // Two steps so that the intermediate stays normal.
        let half = self.e / 2;
        self.m * pow2(half as i32) * pow2((self.e - half) as i32)
    }

    /// `r + g · self`, for a finite or −∞ reward `r` and a discount 0 < g < 1.
    pub(crate) fn backup(self, r: f64, g: f64) -> Wide {
        if r == f64::NEG_INFINITY || self.m == f64::NEG_INFINITY {
            return Wide::NEG_INFINITY;
        }
        if self.m == 0.0 {
            return Wide::from_f64(r + g * 0.0);
        }
        let scaled = Wide::from_f64(self.m * g);
        let v = Wide {
            m: scaled.m,
            e: scaled.e + self.e,
        };
        if r == 0.0 {
            // 0 + g · x: exactly the f64 product when that is normal.
            return v;
        }
        if v.e.abs() <= SAFE {
            Wide::from_f64(r + v.to_f64())
        } else {
            // |g · x| < 2^-1000: below half an ulp of any reward that is not itself tiny.
            Wide::from_f64(r)
        }
    }

    /// The total order of the represented values.
    pub(crate) fn cmp(&self, other: &Wide) -> Ordering {
        let sign = |w: &Wide| {
            if w.m > 0.0 {
                1
            } else if w.m < 0.0 {
                -1
            } else {
                0
            }
        };
        let (sa, sb) = (sign(self), sign(other));
        if sa != sb {
            return sa.cmp(&sb);
        }
        if self.m == f64::NEG_INFINITY || other.m == f64::NEG_INFINITY {
            return self.m.partial_cmp(&other.m).expect("no NaN");
        }
        match sa {
            0 => Ordering::Equal,
            1 => (self.e, self.m)
                .partial_cmp(&(other.e, other.m))
                .expect("no NaN"),
            _ => (other.e, -other.m)
                .partial_cmp(&(self.e, -self.m))
                .expect("no NaN"),
        }
    }

    /// The larger of two values.
    pub(crate) fn max(self, other: Wide) -> Wide {
        if other.cmp(&self) == Ordering::Greater {
            other
        } else {
            self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_f64_in_the_normal_range() {
        for &x in &[1.0, 0.8, -0.3, 1e-300, -7.5e12, 0.512] {
            assert_eq!(Wide::from_f64(x).to_f64().to_bits(), f64::to_bits(x), "{x}");
            for &r in &[0.0, 1.0, -0.01, -0.3] {
                let w = Wide::from_f64(x).backup(r, 0.8);
                assert_eq!(
                    w.to_f64().to_bits(),
                    (r + 0.8 * x).to_bits(),
                    "{r} + 0.8·{x}"
                );
            }
        }
        assert_eq!(
            Wide::from_f64(-1.0).backup(f64::NEG_INFINITY, 0.8),
            Wide::NEG_INFINITY
        );
    }

    #[test]
    fn pow2_is_powi() {
        for n in -1100..=1100 {
            assert_eq!(pow2(n).to_bits(), 2f64.powi(n).to_bits(), "2^{n}");
        }
    }

    #[test]
    fn keeps_powers_of_gamma_apart_far_below_f64() {
        let mut v = Wide::from_f64(1.0);
        let mut previous = v;
        for _ in 0..5000 {
            v = v.backup(0.0, 0.8);
            assert_eq!(previous.cmp(&v), Ordering::Greater);
            assert_eq!(v.cmp(&Wide::ZERO), Ordering::Greater);
            previous = v;
        }
        assert_eq!(v.to_f64(), 0.0);
        let neg = Wide::from_f64(-1.0);
        assert_eq!(neg.cmp(&Wide::from_f64(-0.5)), Ordering::Less);
        assert_eq!(Wide::NEG_INFINITY.cmp(&neg), Ordering::Less);
        assert_eq!(neg.max(Wide::ZERO), Wide::ZERO);
    }
}

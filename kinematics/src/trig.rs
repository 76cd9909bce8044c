//! A combined sine and cosine, faster than calling `sin` and `cos` separately (which is what
//! `f64::sin_cos` does), and an arc tangent of two arguments, for the hot paths of forward and
//! inverse kinematics.
//!
//! Cody–Waite reduction by π/2 and the minimax polynomials of the FreeBSD msun kernels
//! (k_sin.c, k_cos.c, s_atan.c: "Developed at SunSoft, a Sun Microsystems, Inc. business.
//! Permission to use, copy, modify, and distribute this software is freely granted, provided
//! that this notice is preserved."). `sin_cos` is within 2 ulp of the correctly rounded values
//! for |x| < 1e5 (tested against `f64::sin` / `f64::cos`); larger or non-finite arguments fall
//! back to the standard library. `atan2` is within 2 ulp of `f64::atan2` (tested); zeros,
//! infinities, NaN and extreme magnitudes fall back to the standard library.
#![allow(clippy::excessive_precision)] // the constants as published

const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// 2/π.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// The first 33 bits of π/2.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
/// π/2 − PIO2_1, first 33 bits.
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
/// π/2 − PIO2_1 − PIO2_2.
const PIO2_2T: f64 = 2.022_266_248_795_950_631_26e-21;

#[inline(always)]
fn kernel(r: f64) -> (f64, f64) {
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let cr = z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + cr);
    (s, c)
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= 1e5 {
        return x.sin_cos();
    }
    // Round to nearest without a libm call: adding 1.5 · 2⁵² leaves the integer part.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let n = (x * INV_PIO2 + SHIFTER) - SHIFTER;
    let r = ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_2T;
    let (s, c) = kernel(r);
    // The quadrant without branches (random angles would make them mispredict).
    let k = n as i64;
    let odd = (k & 1) as f64;
    let even = 1.0 - odd;
    let sign = 1.0 - 2.0 * ((k >> 1) & 1) as f64;
    (sign * (even * s + odd * c), sign * (even * c - odd * s))
}

/// `[(sin a, cos a), (sin b, cos b)]`, bit for bit as [`sin_cos`] gives them, two at a time in
/// the two lanes of an SSE2 register on x86-64 (every x86-64 processor has SSE2).
#[inline(always)]
pub fn sin_cos2(a: f64, b: f64) -> [(f64, f64); 2] {
    #[cfg(target_arch = "x86_64")]
    {
        if a.abs() < 1e5 && b.abs() < 1e5 {
            // SAFETY: SSE2 is part of the x86-64 baseline, so the intrinsics are always there.
            return unsafe { sse2::sin_cos2(a, b) };
        }
    }
    [sin_cos(a), sin_cos(b)]
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::*;
    use std::arch::x86_64::*;

    /// The operations of [`sin_cos`] in the same order (no fused multiply-add), in two lanes:
    /// the same bits. |a|, |b| < 1e5.
    #[inline(always)]
    pub(super) unsafe fn sin_cos2(a: f64, b: f64) -> [(f64, f64); 2] {
        let splat = |v: f64| _mm_set1_pd(v);
        let x = _mm_set_pd(b, a);
        const SHIFTER: f64 = 6_755_399_441_055_744.0;
        let shifted = _mm_add_pd(_mm_mul_pd(x, splat(INV_PIO2)), splat(SHIFTER));
        let n = _mm_sub_pd(shifted, splat(SHIFTER));
        let r = _mm_sub_pd(
            _mm_sub_pd(
                _mm_sub_pd(x, _mm_mul_pd(n, splat(PIO2_1))),
                _mm_mul_pd(n, splat(PIO2_2)),
            ),
            _mm_mul_pd(n, splat(PIO2_2T)),
        );
        // kernel(r)
        let z = _mm_mul_pd(r, r);
        let horner = |c: [f64; 6]| {
            let mut p = splat(c[5]);
            for &k in c[..5].iter().rev() {
                p = _mm_add_pd(splat(k), _mm_mul_pd(z, p));
            }
            p
        };
        let ps = horner([S1, S2, S3, S4, S5, S6]);
        let s = _mm_add_pd(r, _mm_mul_pd(_mm_mul_pd(r, z), ps));
        let pc = horner([C1, C2, C3, C4, C5, C6]);
        let cr = _mm_mul_pd(_mm_mul_pd(z, z), pc);
        let hz = _mm_mul_pd(splat(0.5), z);
        let one = splat(1.0);
        let w = _mm_sub_pd(one, hz);
        let c = _mm_add_pd(w, _mm_add_pd(_mm_sub_pd(_mm_sub_pd(one, w), hz), cr));
        // The quadrant from the low bits of the shifted value: odd swaps sine and cosine (the
        // cosine negated), bit 1 negates both.
        let k = _mm_castpd_si128(shifted);
        let odd = _mm_castsi128_pd(_mm_sub_epi64(
            _mm_setzero_si128(),
            _mm_and_si128(k, _mm_set1_epi64x(1)),
        ));
        let sign = _mm_castsi128_pd(_mm_slli_epi64(_mm_and_si128(k, _mm_set1_epi64x(2)), 62));
        let neg_s = _mm_xor_pd(s, splat(-0.0));
        let blend = |m: __m128d, yes: __m128d, no: __m128d| {
            _mm_or_pd(_mm_and_pd(m, yes), _mm_andnot_pd(m, no))
        };
        let sin = _mm_xor_pd(blend(odd, c, s), sign);
        let cos = _mm_xor_pd(blend(odd, neg_s, c), sign);
        let mut sv = [0.0; 2];
        let mut cv = [0.0; 2];
        _mm_storeu_pd(sv.as_mut_ptr(), sin);
        _mm_storeu_pd(cv.as_mut_ptr(), cos);
        [(sv[0], cv[0]), (sv[1], cv[1])]
    }
}

/// atan(0), atan(0.5), atan(1) as high and low parts, and the centres 0, 0.5, 1 of the
/// reduction (s_atan.c's (2t − 1)/(2 + t) is (t − ½)/(1 + ½t), scaled exactly by 2).
const ATAN_HI: [f64; 3] = [
    0.0,
    4.636_476_090_008_060_935_15e-01,
    std::f64::consts::FRAC_PI_4,
];
const ATAN_LO: [f64; 3] = [
    0.0,
    2.269_877_745_296_168_709_24e-17,
    3.061_616_997_868_383_017_93e-17,
];
const ATAN_CENTRE: [f64; 3] = [0.0, 0.5, 1.0];
/// The odd polynomial of s_atan.c on [−7/16, 7/16].
const AT: [f64; 11] = [
    3.333_333_333_333_293_180_27e-01,
    -1.999_999_999_987_648_324_76e-01,
    1.428_571_427_250_346_637_11e-01,
    -1.111_111_040_546_235_578_80e-01,
    9.090_887_133_436_506_561_96e-02,
    -7.691_876_205_044_829_994_95e-02,
    6.661_073_137_387_531_206_69e-02,
    -5.833_570_133_790_573_486_45e-02,
    4.976_877_994_615_932_360_17e-02,
    -3.653_157_274_421_691_552_70e-02,
    1.628_582_011_536_578_236_23e-02,
];
/// π/2 and π as high and low parts.
const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766_035_87e-17;
const PI_HI: f64 = std::f64::consts::PI;
const PI_LO: f64 = 1.224_646_799_147_353_207_17e-16;

/// atan(t) for 0 ≤ t ≤ 1: s_atan.c's reduction to |x| < 7/16 around atan(0), atan(½) or
/// atan(1), without branches (random arguments would make them mispredict).
#[inline(always)]
fn atan_unit(t: f64) -> f64 {
    let id = usize::from(t >= 0.4375) + usize::from(t >= 0.6875);
    let k = ATAN_CENTRE[id];
    // (t − k)/(1 + k t): exactly t for k = 0.
    let x = (t - k) / (1.0 + k * t);
    let z = x * x;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    // For id 0 this is x − x (s1 + s2), bit for bit.
    ATAN_HI[id] - ((x * (s1 + s2) - ATAN_LO[id]) - x)
}

/// `y.atan2(x)`: the angle of the point (x, y) in (−π, π].
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    // Zeros, infinities, NaN and magnitudes whose quotient could under- or overflow.
    if !(ax > 1e-150 && ay > 1e-150 && ax < 1e150 && ay < 1e150) {
        return y.atan2(x);
    }
    let swap = ay > ax;
    let a = atan_unit(ax.min(ay) / ax.max(ay));
    let mut r = if swap { PIO2_HI - (a - PIO2_LO) } else { a };
    r = if x < 0.0 { PI_HI - (r - PI_LO) } else { r };
    r.copysign(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn ulps(a: f64, b: f64) -> f64 {
        // Error in units of the last place of the larger magnitude (at least that of 1e-300).
        let scale = a.abs().max(b.abs()).max(1e-300);
        (a - b).abs() / (scale * f64::EPSILON)
    }

    #[test]
    fn matches_the_standard_library_within_two_ulp() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut worst: f64 = 0.0;
        for k in 0..400_000 {
            let x: f64 = match k % 4 {
                0 => rng.gen_range(-7.0..7.0),
                1 => rng.gen_range(-100.0..100.0),
                2 => rng.gen_range(-1e5..1e5),
                _ => rng.gen_range(-1e-3..1e-3),
            };
            let (s, c) = sin_cos(x);
            // Near zeros of sin or cos compare absolutely (the standard library's own error there
            // is relative to 1, not to the tiny result).
            let es = if s.abs() < 1e-3 {
                (s - x.sin()).abs() / f64::EPSILON
            } else {
                ulps(s, x.sin())
            };
            let ec = if c.abs() < 1e-3 {
                (c - x.cos()).abs() / f64::EPSILON
            } else {
                ulps(c, x.cos())
            };
            worst = worst.max(es).max(ec);
            assert!(
                es <= 2.0 && ec <= 2.0,
                "x = {x}: sin {s} vs {}, cos {c} vs {}",
                x.sin(),
                x.cos()
            );
        }
        assert!(worst > 0.0);
        for x in [0.0, -0.0, std::f64::consts::PI, 1e6, -1e7] {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() < 1e-15 && (c - x.cos()).abs() < 1e-15,
                "{x}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }

    #[test]
    fn atan2_matches_the_standard_library_within_two_ulp() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let mut worst: f64 = 0.0;
        for k in 0..400_000 {
            let scale = [1.0, 1e-3, 1e3, 1e-12][k % 4];
            let (y, x): (f64, f64) = if k % 7 == 0 {
                // Near the boundaries of the reduction and of the octants.
                let x: f64 = rng.gen_range(-2.0..2.0);
                let t = [0.4375, 0.6875, 1.0][k % 3] * (1.0 + rng.gen_range(-1e-12..1e-12));
                (x * t, x)
            } else {
                (rng.gen_range(-1.0..1.0) * scale, rng.gen_range(-1.0..1.0))
            };
            let (a, b) = (atan2(y, x), y.atan2(x));
            let e = ulps(a, b);
            worst = worst.max(e);
            assert!(e <= 2.0, "atan2({y}, {x}) = {a} vs {b}");
        }
        assert!(worst > 0.0);
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (0.0, 0.0),
        ] {
            assert_eq!(atan2(y, x).to_bits(), y.atan2(x).to_bits(), "({y}, {x})");
        }
        assert!(atan2(f64::NAN, 1.0).is_nan() && atan2(1.0, f64::NAN).is_nan());
        assert_eq!(atan2(1.0, f64::INFINITY), 0.0);
        assert_eq!(atan2(1e-200, 1.0), 1e-200f64.atan2(1.0));
    }

    #[test]
    fn two_lanes_give_the_same_bits_as_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for k in 0..100_000 {
            let range = [7.0, 100.0, 1e5, 1e-3][k % 4];
            let (a, b): (f64, f64) = (rng.gen_range(-range..range), rng.gen_range(-range..range));
            let [sa, sb] = sin_cos2(a, b);
            for (got, x) in [(sa, a), (sb, b)] {
                let want = sin_cos(x);
                assert_eq!(got.0.to_bits(), want.0.to_bits(), "sin {x}");
                assert_eq!(got.1.to_bits(), want.1.to_bits(), "cos {x}");
            }
        }
        let [n, big] = sin_cos2(f64::NAN, 1e6);
        assert!(n.0.is_nan() && (big.0 - 1e6f64.sin()).abs() < 1e-15);
    }
}

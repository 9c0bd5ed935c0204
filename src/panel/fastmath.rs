//! Branch-free `ln` and `atan2` that the compiler can vectorise.
//!
//! Plain multiply-adds rather than `mul_add`: without a hardware FMA (the baseline x86-64
//! target, wasm) `mul_add` is a slow library call that also stops vectorisation.
//!
//! The influence matrix needs one `ln r^2` and one angle per (control point, vertex) pair,
//! a million of each at N = 1000. `f64::ln` and `f64::atan2` are calls into libm that keep a
//! loop scalar; these versions use only arithmetic, bit operations and selects, so a loop over
//! slices of them compiles to AVX2 natively (under [`vectorized`], a run-time CPU check) and to
//! `simd128` in the browser build.
//!
//! Accuracy, tested against `std` over many decades and all quadrants: `ln` within 2e-16
//! absolute plus 1 ulp relative; `atan2` within 2e-15 absolute (the angles are at most pi).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// `(atanh s - s) / s^3` as a polynomial in `s^2` on `s^2 <= (3 - 2 sqrt 2)^2` (the reduced
/// mantissa's range), highest power first: a Chebyshev fit of degree 7, within 1.1e-18 of
/// the function there, so `ln` is within 2e-20 before rounding (the Taylor series needs 10
/// terms for the same).
const ATANH_TAIL: [f64; 8] = [
    0.065_433_130_739_200_51,
    0.066_343_865_693_284_43,
    0.076_931_198_514_073_29,
    0.090_908_978_200_664_53,
    0.111_111_111_958_569_58,
    0.142_857_142_854_018_07,
    0.200_000_000_000_004_4,
    0.333_333_333_333_333_3,
];

/// `(atan t - t) / t^3` as a polynomial in `t^2` on `t <= tan(pi/8)`, highest power first: a
/// Chebyshev fit of degree 10, within 3.2e-17 of the function there, so `atan` is within
/// 2.3e-18 before rounding (the Taylor series needs 21 terms for the same).
const ATAN_TAIL: [f64; 11] = [
    -0.019_176_887_119_062_26,
    0.039_231_658_295_587_19,
    -0.050_854_497_379_402_6,
    0.058_581_489_128_022_1,
    -0.066_645_114_473_819_48,
    0.076_921_831_908_260_87,
    -0.090_909_045_781_239_03,
    0.111_111_110_152_563_61,
    -0.142_857_142_846_665_42,
    0.199_999_999_999_955_2,
    -0.333_333_333_333_333_3,
];

/// Horner's rule over `coefficients`, highest power first (plain multiply-adds, see above).
#[inline(always)]
fn horner<const N: usize>(coefficients: &[f64; N], x: f64) -> f64 {
    let mut p = coefficients[0];
    for &c in &coefficients[1..] {
        p = p * x + c;
    }
    p
}

/// `ln 2` split so that `k * LN2_HI` is exact for every binary exponent `k`.
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
/// `ln 2 - LN2_HI`.
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// `tan(pi / 8)`: above it the argument is reduced with `atan a = pi/4 + atan((a-1)/(a+1))`.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;
/// `2^52` as a float: adding it to an integer below it in the mantissa bits converts exactly.
const TWO_52: f64 = 4_503_599_627_370_496.0;

/// Natural logarithm of a positive, normal, finite `x` (the callers clamp `r^2` from below).
///
/// `x = 2^k m` with `m` in `[sqrt(1/2), sqrt 2)`; `ln m = 2 atanh s` with `s = (m-1)/(m+1)`,
/// `|s| < 0.172`, and `2 atanh s = 2 s + 2 s^3 P(s^2)` with `P` the fit [`ATANH_TAIL`].
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    let bits = x.to_bits();
    let exponent_field = bits >> 52;
    let mantissa = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let high = mantissa > std::f64::consts::SQRT_2;
    let m = if high { 0.5 * mantissa } else { mantissa };
    // Exact integer-to-float conversion without a conversion instruction (AVX2 has none for i64).
    let field = f64::from_bits(exponent_field | 0x4330_0000_0000_0000) - TWO_52;
    let k = field - 1023.0 + if high { 1.0 } else { 0.0 };
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let s2 = s * s;
    let p = horner(&ATANH_TAIL, s2);
    // The leading term apart keeps the rounding of the small tail out of it.
    let ln_m = 2.0 * s + 2.0 * s * s2 * p;
    k * LN2_HI + (k * LN2_LO + ln_m)
}

/// `atan2(y, x)` in `(-pi, pi]`, with `atan2(0, 0) = 0`, branch-free.
///
/// The ratio `a = min(|x|,|y|) / max(|x|,|y|)` lies in `[0, 1]`; above `tan(pi/8)` it is mapped
/// to `(a-1)/(a+1)`, so `atan t = t + t^3 P(t^2)` runs on `|t| <= 0.4143`, with `P` the fit
/// [`ATAN_TAIL`].
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    let ax = x.abs();
    let ay = y.abs();
    let big = ax.max(ay);
    let small = ax.min(ay);
    // One division: above tan(pi/8), `(a-1)/(a+1)` of `a = small/big` is
    // `(small-big)/(small+big)`.
    let reduce = small > TAN_PI_8 * big;
    let (num, den) = if reduce {
        (small - big, small + big)
    } else {
        (small, big)
    };
    let t = if big > 0.0 { num / den } else { 0.0 };
    let t2 = t * t;
    let p = horner(&ATAN_TAIL, t2);
    let atan_t = t + t * t2 * p;
    let atan_a = if reduce { FRAC_PI_4 + atan_t } else { atan_t };
    let first_octant = if ay > ax { FRAC_PI_2 - atan_a } else { atan_a };
    let half = if x < 0.0 {
        PI - first_octant
    } else {
        first_octant
    };
    half.copysign(y)
}

/// Run `f` compiled for AVX2 where the CPU has it (x86-64), as it is elsewhere.
///
/// The portable x86-64 target stops at SSE2; loops over [`ln`] and [`atan2`] run about twice as
/// fast with AVX2. The kernels use no fused multiply-adds and no reassociation, so both paths
/// give bit-identical results.
#[inline(always)]
pub fn vectorized<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { with_avx2(f) };
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic spread of test values (no RNG dependency in the core).
    fn spread(count: usize, seed: u64) -> impl Iterator<Item = f64> {
        let mut state = seed;
        (0..count).map(move |_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        })
    }

    #[test]
    fn ln_matches_std_over_many_decades() {
        let mut worst: f64 = 0.0;
        for u in spread(200_000, 7) {
            // 1e-20 (the core radius squared) up to 1e8.
            let x = 10f64.powf(-20.0 + 28.0 * u);
            let err = (ln(x) - x.ln()).abs();
            let bound = 2e-16 + 2.3e-16 * x.ln().abs();
            assert!(err <= bound, "ln({x:e}) off by {err:e}");
            worst = worst.max(err / bound);
        }
        for x in [
            1.0,
            2.0,
            0.5,
            std::f64::consts::SQRT_2,
            1e-20,
            1.0 + 1e-12,
            1.0 - 1e-12,
        ] {
            assert!(
                (ln(x) - x.ln()).abs() <= 2e-16 + 2.3e-16 * x.ln().abs(),
                "ln({x})"
            );
        }
        assert!(worst <= 1.0);
    }

    #[test]
    fn atan2_matches_std_in_every_quadrant() {
        let values: Vec<f64> = spread(400_000, 11).collect();
        for pair in values.chunks(2) {
            let scale = 10f64.powf(-6.0 + 12.0 * pair[0]);
            let angle = (pair[1] - 0.5) * 2.0 * PI;
            let (y, x) = (scale * angle.sin(), scale * angle.cos());
            let err = (atan2(y, x) - y.atan2(x)).abs();
            assert!(err <= 2e-15, "atan2({y:e}, {x:e}) off by {err:e}");
        }
        for (y, x) in [
            (0.0, 1.0),
            (0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (0.0, 0.0),
            (-0.0, -1.0),
            (1e-300, 1.0),
            (TAN_PI_8, 1.0),
        ] {
            let err = (atan2(y, x) - f64::atan2(y, x)).abs();
            assert!(err <= 2e-15, "atan2({y}, {x}) off by {err:e}");
        }
    }
}

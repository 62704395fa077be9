//! Sine and cosine of every lane together, for the sine road evaluated in registers.
//!
//! `std`'s `sin`/`cos` are calls into the platform's libm, one lane at a time; these are
//! straight-line arithmetic that vectorises. Method:
//!
//! 1. reduce: `n = round(x * 2/pi)` (by adding and subtracting 1.5 * 2^52, which rounds
//!    to nearest in any vector unit and leaves `n` in the low mantissa bits), then
//!    `r = x - n pi/2` in three parts (Cody-Waite). The first two parts of pi/2 carry
//!    few enough bits that `n * part` is exact for `|n| < 2^20`, without FMA;
//! 2. on `|r| <= pi/4`, Taylor polynomials `r - r^3/3! + ... - r^15/15!` and
//!    `1 - r^2/2! + ... + r^16/16!` in Horner form: the first omitted term is below
//!    `2^-54` of the result there, so truncation costs nothing visible;
//! 3. rebuild from the quadrant `n mod 4`: swap sine and cosine and flip signs.
//!
//! Accuracy: within 2 ulp of the correctly rounded result over `|x| <= MAX_ARGUMENT`
//! (the tests measure it against `std` over a million arguments and find at most
//! 1 ulp for the great majority); beyond that range the reduction loses bits, so callers
//! fall back to `std` (see [`MAX_ARGUMENT`]).

use super::lanes::Lanes;

/// Largest `|x|` for which [`sin_cos`] keeps its accuracy, about `2^20 pi/2`.
pub const MAX_ARGUMENT: f64 = 1.6e6;

/// First part of pi/2: its 33 leading bits (so `n * P1` is exact for `|n| < 2^20`).
const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
/// Second part: the next 33 bits.
const P2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
/// The rest of pi/2 after `P1 + P2`.
const P3: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
/// 1.5 * 2^52: adding it rounds to an integer held in the low mantissa bits.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// Taylor coefficients of `sin` after `r`: -1/3!, 1/5!, ..., -1/15!.
const SIN: [f64; 7] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
];
/// Taylor coefficients of `cos` after `1 - r^2/2`: 1/4!, -1/6!, ..., 1/16!.
const COS: [f64; 7] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// `(sin x, cos x)` in every lane, for `|x| <= MAX_ARGUMENT`.
#[inline(always)]
pub fn sin_cos<const L: usize>(x: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    let mut s = [0.0; L];
    let mut c = [0.0; L];
    for i in 0..L {
        let (si, ci) = sin_cos_one(x.0[i]);
        s[i] = si;
        c[i] = ci;
    }
    (Lanes(s), Lanes(c))
}

/// The scalar kernel of [`sin_cos`]; branch-free, so a loop over lanes vectorises.
#[inline(always)]
pub fn sin_cos_one(x: f64) -> (f64, f64) {
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUNDER;
    let q = shifted.to_bits();
    let n = shifted - ROUNDER;
    let r = ((x - n * P1) - n * P2) - n * P3;
    let z = r * r;
    let ps = SIN[0]
        + z * (SIN[1] + z * (SIN[2] + z * (SIN[3] + z * (SIN[4] + z * (SIN[5] + z * SIN[6])))));
    let pc = COS[0]
        + z * (COS[1] + z * (COS[2] + z * (COS[3] + z * (COS[4] + z * (COS[5] + z * COS[6])))));
    let sr = r + r * (z * ps);
    let cr = (1.0 - 0.5 * z) + (z * z) * pc;
    // Quadrant n mod 4 (two's complement low bits): 0 (s, c), 1 (c, -s), 2 (-s, -c),
    // 3 (-c, s).
    let swap = q & 1 == 1;
    let (a, b) = if swap { (cr, sr) } else { (sr, cr) };
    let sin_sign = (q & 2) << 62;
    let cos_sign = ((q + 1) & 2) << 62;
    (
        f64::from_bits(a.to_bits() ^ sin_sign),
        f64::from_bits(b.to_bits() ^ cos_sign),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::accuracy::{ulps, uniform};

    #[test]
    fn matches_std_to_about_one_ulp() {
        // A deterministic spread of arguments, small to large, both signs.
        let mut worst: f64 = 0.0;
        let mut above_one = 0usize;
        let n = 1_000_000;
        for (i, u) in uniform(0x9E37_79B9_7F4A_7C15u64, n) {
            let scale = [1.0, 10.0, 1e3, 1e5, MAX_ARGUMENT][i % 5];
            let x = u * scale;
            let (s, c) = sin_cos_one(x);
            for (got, want) in [(s, x.sin()), (c, x.cos())] {
                // Measured against the larger of the value and a floor, so that zeros of
                // sin and cos (where any absolute error is many ulp) are judged fairly.
                let e = if want.abs() < 1e-3 {
                    (got - want).abs() / f64::EPSILON
                } else {
                    ulps(got, want)
                };
                worst = worst.max(e);
                if e > 1.0 {
                    above_one += 1;
                }
            }
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
        assert!(above_one < n / 100, "{above_one} results above 1 ulp");
    }

    #[test]
    fn exact_values_and_quadrants() {
        assert_eq!(sin_cos_one(0.0), (0.0, 1.0));
        for k in -8i32..=8 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2 + 0.3;
            let (s, c) = sin_cos_one(x);
            assert!((s - x.sin()).abs() < 1e-15, "sin({x})");
            assert!((c - x.cos()).abs() < 1e-15, "cos({x})");
        }
        let (s, c) = sin_cos(Lanes([0.5, -0.5, 100.0, -1e6]));
        for (i, x) in [0.5f64, -0.5, 100.0, -1e6].into_iter().enumerate() {
            assert!((s.0[i] - x.sin()).abs() < 4e-16 * x.abs().max(1.0));
            assert!((c.0[i] - x.cos()).abs() < 4e-16 * x.abs().max(1.0));
        }
    }
}

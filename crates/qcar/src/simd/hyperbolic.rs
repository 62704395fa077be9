//! The hyperbolic tangent of every lane together, for the strut's smoothed friction.
//!
//! `std`'s `tanh` is a call into the platform's libm, one lane at a time: in a sweep of
//! struts with friction those calls and the lane-by-lane code around them halved the
//! rate. This is straight-line arithmetic that vectorises, and single runs call the same
//! function, so a lane and its single run agree bit for bit. Method, for `a = |x|`:
//!
//! 1. clamp `a` to [`SATURATION`], beyond which `tanh` rounds to 1 (NaN passes through);
//! 2. `e = expm1(2a)`: reduce `2a = k ln 2 + r` with `k = round(2a / ln 2)` (by adding and
//!    subtracting 1.5 * 2^52, as [`super::trig`] does) and `r` in two parts of `ln 2`
//!    (Cody-Waite; the first part's trailing zeros make `k` times it exact), so
//!    `|r| <= ln 2 / 2`; then `expm1(r)` by its Taylor polynomial to `r^13 / 13!` (the
//!    first omitted term is about `2^-56` of the result there, at most), and
//!    `e = 2^k expm1(r) + (2^k - 1)`, where `2^k` is built from its bits and `2^k - 1` is
//!    exact up to `k = 53` (beyond, from `a` of about 18.5 on, the result rounds to
//!    within an ulp of 1 anyway);
//! 3. `tanh a = e / (e + 2)`, which loses nothing near 0 (no `1 - ...` to cancel), and
//!    the sign of `x` copied on.
//!
//! Beyond the clamp [`tanh_one`] returns `±1` at once, and [`tanh`] does when every lane
//! is beyond it: the same bits, without the work.
//!
//! Accuracy: within 2.5 ulp of the exact value, the largest error found in half a
//! million arguments judged against a 200-bit reference (the platform's libm: 2.0). The
//! worst lie near `|x| = 0.21`, where `k = 1` and `e = 2 expm1(r) + 1` loses a bit to
//! cancellation. The tests hold it within 5 ulp of `std` over a million arguments, as
//! the two errors may add; `tanh(±0) = ±0`, `tanh(±inf) = ±1`, NaN gives NaN.

use super::lanes::Lanes;

/// `|x|` beyond which `tanh x` rounds to `±1` (it does from about 19.06 on).
pub const SATURATION: f64 = 20.0;

/// The leading 32 bits of ln 2 (21 trailing zero bits): `k * LN2_HI` is exact for
/// every `k` that `2 SATURATION` reaches (`k <= 58`).
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
/// ln 2 - [`LN2_HI`].
const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
/// 1.5 * 2^52: adding it rounds to an integer held in the low mantissa bits.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// Taylor coefficients of `expm1` after `r`: 1/2!, 1/3!, ..., 1/13!.
const EXPM1: [f64; 12] = [
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// `tanh x` in every lane: `±1` at once when every lane is saturated, as
/// [`tanh_one`] gives it, else [`branch_free`] in every lane.
#[inline(always)]
pub fn tanh<const L: usize>(x: Lanes<L>) -> Lanes<L> {
    // A fold, not `all`: one vector compare, without a branch per lane.
    let a = x.abs();
    if a.0.iter().fold(true, |all, &v| all & (v > SATURATION)) {
        return x.map(|v| 1.0f64.copysign(v));
    }
    x.map(branch_free)
}

/// `tanh x`. Beyond [`SATURATION`] it returns `±1` without computing: in a strut whose
/// friction velocity scale is small that is most evaluations, and [`branch_free`] gives
/// the same bits there.
#[inline(always)]
pub fn tanh_one(x: f64) -> f64 {
    if x.abs() > SATURATION {
        return 1.0f64.copysign(x);
    }
    branch_free(x)
}

/// The kernel of [`tanh`] and [`tanh_one`], for every `x` (beyond [`SATURATION`] it
/// computes there, and rounds to `±1`); branch-free, so a loop over lanes vectorises.
#[inline(always)]
pub fn branch_free(x: f64) -> f64 {
    let a = x.abs();
    // A select, not `f64::min`: NaN must pass through, not become the bound.
    let a = if a > SATURATION { SATURATION } else { a };
    let y = 2.0 * a;
    let shifted = y * std::f64::consts::LOG2_E + ROUNDER;
    let k = shifted - ROUNDER;
    let r = (y - k * LN2_HI) - k * LN2_LO;
    // Estrin's scheme over r^2, r^4 and r^8: shorter chains than Horner's, for single
    // runs, where each stage waits for the friction force.
    let r2 = r * r;
    let r4 = r2 * r2;
    let pair = |i: usize| EXPM1[i] + r * EXPM1[i + 1];
    let low = (pair(0) + r2 * pair(2)) + r4 * (pair(4) + r2 * pair(6));
    let high = pair(8) + r2 * pair(10);
    let q = low + (r4 * r4) * high;
    let em = r + r2 * q;
    // 2^k from its bits: the low bits of `shifted` hold k (0 <= k <= 58 here).
    let scale = f64::from_bits(shifted.to_bits().wrapping_add(1023) << 52);
    let e = scale * em + (scale - 1.0);
    (e / (e + 2.0)).copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::accuracy::{ulps, uniform};

    #[test]
    fn is_within_five_ulp_of_std() {
        let mut worst: f64 = 0.0;
        let mut above_one = 0usize;
        let n = 1_000_000;
        for (i, u) in uniform(0x2545_F491_4F6C_DD1Du64, n) {
            // Tiny to saturated arguments, both signs, and the reduction's seams.
            let scale = [1e-300, 1e-8, 0.2, 0.6, 1.0, 3.0, 10.0, 25.0][i % 8];
            let x = u * scale;
            let e = ulps(tanh_one(x), x.tanh());
            worst = worst.max(e);
            above_one += usize::from(e > 1.0);
        }
        // Each within 2.5 ulp of the exact value (libm's about 2), so within 5 of each
        // other, whichever libm this is.
        assert!(worst <= 5.0, "worst difference {worst} ulp");
        assert!(above_one < n / 20, "{above_one} results above 1 ulp");
    }

    #[test]
    fn exact_values_signs_and_limits() {
        assert_eq!(tanh_one(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(tanh_one(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(tanh_one(f64::INFINITY), 1.0);
        assert_eq!(tanh_one(f64::NEG_INFINITY), -1.0);
        assert_eq!(tanh_one(19.5), 1.0);
        assert_eq!(tanh_one(-1e300), -1.0);
        assert!(tanh_one(f64::NAN).is_nan());
        assert_eq!(tanh_one(1e-310), 1e-310);
        // Odd, and the lanes are the scalar function, saturated or not.
        let xs = [0.3, -0.3, 1.7, -19.0, 5e-5, 0.011, -2.5, 40.0];
        let t = tanh(Lanes(xs));
        for (i, &x) in xs.iter().enumerate() {
            assert_eq!(tanh_one(-x).to_bits(), (-tanh_one(x)).to_bits());
            assert_eq!(t.0[i].to_bits(), tanh_one(x).to_bits());
        }
        let far = [20.5, -21.0, f64::INFINITY, -1e10];
        for (i, v) in tanh(Lanes(far)).0.into_iter().enumerate() {
            assert_eq!(v.to_bits(), tanh_one(far[i]).to_bits());
        }
        // The shortcut gives what the kernel computes beyond saturation.
        for x in [20.0, 20.000001, 25.0, 1e300, f64::INFINITY] {
            for x in [x, -x] {
                assert_eq!(tanh_one(x).to_bits(), branch_free(x).to_bits(), "{x}");
            }
        }
    }
}

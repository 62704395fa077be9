//! Lanes of `f64` that the compiler keeps in SIMD registers, and the vector sine, cosine
//! and hyperbolic tangent built on them.
//!
//! They sit at the bottom of the library because single runs and the batch engine
//! share them: the sine road, the exact propagator and the strut's friction evaluate one
//! case with the very operations the batch engine applies to many, so a case gives the
//! same bits either way.

pub mod hyperbolic;
pub mod lanes;
pub mod trig;

/// What the accuracy tests of the vector functions share.
#[cfg(test)]
pub(crate) mod accuracy {
    /// Distance in units in the last place between `a` and the reference `b`.
    pub fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / ulp
    }

    /// `n` deterministic numbers uniform in [-1, 1), from `seed` (a 64-bit LCG's top
    /// 53 bits), each with its index.
    pub fn uniform(seed: u64, n: usize) -> impl Iterator<Item = (usize, f64)> {
        let mut state = seed;
        (0..n).map(move |i| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            (i, 2.0 * u - 1.0)
        })
    }
}

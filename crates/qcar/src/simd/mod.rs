//! Lanes of `f64` that the compiler keeps in SIMD registers, and the vector sine and
//! cosine built on them.
//!
//! They sit at the bottom of the library because single runs and the batch engine
//! share them: the sine road and the exact propagator evaluate one case with the very
//! operations the batch engine applies to many, so a case gives the same bits either way.

pub mod lanes;
pub mod trig;

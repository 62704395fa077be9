//! How each instruction set's RK4 kernels are compiled: where a kernel (one force law,
//! tyre contact and road kind at one lane count) goes, and where its loop keeps the
//! values it carries from step to step ([`Carry`]).
//!
//! Both are chosen by measurement (`qcar bench-batch` on each instruction set and
//! model; see docs/performance.md), because LLVM's register allocation of these
//! loops moves their speed by tens of per cent either way:
//! - [`Avx512`]: each RK4 kernel is a function of its own. Inlined together into the
//!   entry point (some thirty kernels in one function), a change to one kernel moved
//!   the speed of unrelated ones, and the linear kernel ran about a tenth slower.
//! - [`Avx2`] and [`Baseline`]: the kernels are inlined into the entry point, which is
//!   compiled for the instruction set. As functions of their own, the AVX2 kernels
//!   spilled more and ran about a third slower.
//!
//! The exact propagator's kernels are inlined into the entry points everywhere: as
//! functions of their own they ran at half the speed.

use crate::forces::LaneForces;
use crate::metrics::{Outcome, Weighting};
use crate::rk4::{self, Carry, System};
use crate::road::LaneRoad;
use qcar::solver::OutputGrid;

/// An instruction set the RK4 kernels are compiled for: a value of the type stands for
/// the right to run them (see [`Avx512`]).
pub(super) trait Target: Copy {
    /// Where its RK4 kernels keep their carried values.
    const CARRY: Carry;

    /// The lock-step RK4 kernel ([`rk4::run`]); by default inlined into the caller.
    #[inline(always)]
    fn rk4<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
        self,
        sys: &System<'_, L, F, R>,
        steps: &OutputGrid,
        weighting: Option<&Weighting>,
        static_load: &[f64; L],
    ) -> Outcome<L> {
        rk4::run(sys, steps, weighting, static_load, Self::CARRY)
    }
}

/// Where the kernels inlined into their entry points (AVX2, baseline) keep their
/// carried values: measured for each, the same choice for both.
const INLINED: Carry = Carry {
    linear_state: true,
    forcing: false,
    polynomial_state: false,
};

/// The target's baseline instruction set (SSE2 on x86-64).
#[derive(Debug, Clone, Copy)]
pub(super) struct Baseline;

impl Target for Baseline {
    const CARRY: Carry = INLINED;
}

/// AVX2 with FMA, for the entry points built with them (their kernels are inlined
/// there, so running them is the entry point's own precondition).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(super) struct Avx2;

#[cfg(target_arch = "x86_64")]
impl Target for Avx2 {
    const CARRY: Carry = INLINED;
}

/// AVX-512F with FMA: each RK4 kernel a function of its own, built with them. A value is
/// the proof that this CPU has both: only [`Avx512::detect`] makes one.
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(super) struct Avx512(());

#[cfg(target_arch = "x86_64")]
impl Avx512 {
    /// The target, when this CPU has avx512f and fma.
    pub(super) fn detect() -> Option<Self> {
        crate::Isa::Avx512.available().then_some(Self(()))
    }
}

#[cfg(target_arch = "x86_64")]
impl Target for Avx512 {
    const CARRY: Carry = Carry {
        linear_state: true,
        forcing: true,
        polynomial_state: false,
    };

    #[inline(always)]
    fn rk4<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
        self,
        sys: &System<'_, L, F, R>,
        steps: &OutputGrid,
        weighting: Option<&Weighting>,
        static_load: &[f64; L],
    ) -> Outcome<L> {
        // SAFETY: `self` exists, so `detect` found avx512f and fma on this CPU.
        unsafe { rk4_avx512(sys, steps, weighting, static_load) }
    }
}

/// [`rk4::run`] built for AVX-512F with FMA.
///
/// # Safety
/// The CPU must have avx512f and fma.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
#[inline(never)]
unsafe fn rk4_avx512<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
    sys: &System<'_, L, F, R>,
    steps: &OutputGrid,
    weighting: Option<&Weighting>,
    static_load: &[f64; L],
) -> Outcome<L> {
    // The constant itself, not an argument: the kernel is compiled for it.
    rk4::run(sys, steps, weighting, static_load, Avx512::CARRY)
}

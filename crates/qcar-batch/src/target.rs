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
//!
//! Test builds trade that speed for build time. With debug assertions on (the `dev` and
//! `test` profiles), the AVX2 and baseline RK4 kernels are functions of their own too:
//! they perform the same operations (inlining changes no rounding), and compile in
//! parallel and much sooner than the one huge entry point of the release build. The
//! crate's own unit tests, which test planning and road tables, not kernels, are built
//! with the baseline kernels alone; `tests/batch.rs` runs every instruction set's kernels
//! against single runs through the library as other crates use it.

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
    /// The instruction set of the code out of line that has builds of its own (the
    /// struts' laws): the widest this target's kernels can call.
    const LAWS: crate::Isa = crate::Isa::Portable;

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
    unilateral_state: false,
    forcing: false,
    polynomial_state: false,
};

/// The target's baseline instruction set (SSE2 on x86-64).
#[derive(Debug, Clone, Copy)]
pub(super) struct Baseline;

impl Target for Baseline {
    const CARRY: Carry = INLINED;

    // Out of line in builds with debug assertions (tests): see `rk4_avx2_apart`.
    #[cfg(debug_assertions)]
    #[inline(always)]
    fn rk4<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
        self,
        sys: &System<'_, L, F, R>,
        steps: &OutputGrid,
        weighting: Option<&Weighting>,
        static_load: &[f64; L],
    ) -> Outcome<L> {
        rk4_baseline_apart(sys, steps, weighting, static_load)
    }
}

/// [`rk4::run`] for the baseline, as a function of its own.
#[cfg(debug_assertions)]
#[inline(never)]
fn rk4_baseline_apart<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
    sys: &System<'_, L, F, R>,
    steps: &OutputGrid,
    weighting: Option<&Weighting>,
    static_load: &[f64; L],
) -> Outcome<L> {
    rk4::run(sys, steps, weighting, static_load, Baseline::CARRY)
}

/// AVX2 with FMA, for the entry points built with them (their kernels are inlined
/// there, so running them is the entry point's own precondition).
#[cfg(all(target_arch = "x86_64", not(test)))]
#[derive(Debug, Clone, Copy)]
pub(super) struct Avx2;

#[cfg(all(target_arch = "x86_64", not(test)))]
impl Target for Avx2 {
    const CARRY: Carry = INLINED;
    const LAWS: crate::Isa = crate::Isa::Avx2;

    #[cfg(debug_assertions)]
    #[inline(always)]
    fn rk4<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
        self,
        sys: &System<'_, L, F, R>,
        steps: &OutputGrid,
        weighting: Option<&Weighting>,
        static_load: &[f64; L],
    ) -> Outcome<L> {
        // SAFETY: an `Avx2` is made only inside the entry points built for avx2 and fma,
        // which run only where the CPU has both.
        unsafe { rk4_avx2_apart(sys, steps, weighting, static_load) }
    }
}

/// [`rk4::run`] built for AVX2 with FMA as a function of its own, in builds with debug
/// assertions (the test builds). Inlined together into their entry point, as release
/// builds have them for speed, some thirty kernels make one function whose optimisation
/// takes most of the workspace's build time; apart, they compile in parallel and far
/// sooner, with the same operations (inlining changes no rounding).
///
/// # Safety
/// The CPU must have avx2 and fma.
#[cfg(all(target_arch = "x86_64", debug_assertions, not(test)))]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn rk4_avx2_apart<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
    sys: &System<'_, L, F, R>,
    steps: &OutputGrid,
    weighting: Option<&Weighting>,
    static_load: &[f64; L],
) -> Outcome<L> {
    rk4::run(sys, steps, weighting, static_load, Avx2::CARRY)
}

/// AVX-512F with FMA: each RK4 kernel a function of its own, built with them. A value is
/// the proof that this CPU has both: only [`Avx512::detect`] makes one.
#[cfg(all(target_arch = "x86_64", not(test)))]
#[derive(Debug, Clone, Copy)]
pub(super) struct Avx512(());

#[cfg(all(target_arch = "x86_64", not(test)))]
impl Avx512 {
    /// The target, when this CPU has avx512f and fma.
    pub(super) fn detect() -> Option<Self> {
        crate::Isa::Avx512.available().then_some(Self(()))
    }
}

#[cfg(all(target_arch = "x86_64", not(test)))]
impl Target for Avx512 {
    const CARRY: Carry = Carry {
        linear_state: true,
        unilateral_state: true,
        forcing: true,
        polynomial_state: false,
    };
    const LAWS: crate::Isa = crate::Isa::Avx512;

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
#[cfg(all(target_arch = "x86_64", not(test)))]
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

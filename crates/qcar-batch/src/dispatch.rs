//! Choosing the instruction set at run time and packing cases into lane groups.

use crate::exact;
use crate::forces::{
    FromCars, LaneForces, LinearLanes, PolynomialLanes, StrutLanes, UnilateralLanes,
};
use crate::metrics::Metrics;
use crate::rk4::System;
use crate::road::{LaneRoad, RoadTable, ScalarLanes, SineLanes, StepLanes, TableLanes};
use crate::target::{self, Target};
use crate::{Batch, BatchMethod, Case};
use qcar::error::Error;
use qcar::model::Model;
use qcar::model::{
    Damped, Literal, ModelKind, PolynomialForm, QuarterCar, SignPreserving, TyreContact, Undamped,
};
use qcar::propagator::Exact;
use qcar::road::{BuiltRoad, Road, Sine, Step};
#[cfg(all(target_arch = "x86_64", not(test)))]
use qcar::simd::lanes::Fused;
use qcar::simd::lanes::{Lanes, MulAdd, Separate};
use qcar::simulation::{Method, Simulation};
use qcar::solver::{Rk4, SolveError};
use qcar::strut::Strut;

/// An instruction set the batch kernel is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Isa {
    /// AVX-512F with FMA: 8 lanes of `f64` per register; 16 cases per group (two
    /// registers) for RK4 and the exact propagator alike. Without a_w and VDV, RK4's
    /// products-plus-sums are fused ([`qcar::simd::lanes::Fused`]).
    Avx512,
    /// AVX2 with FMA: 4 lanes per register; 4 cases per group (one register) for the
    /// linear laws' RK4 and the exact propagator, 16 (four) for the polynomial laws' RK4.
    /// Without a_w and VDV, RK4's products-plus-sums are fused.
    Avx2,
    /// The target's baseline (SSE2 on x86-64): 4 cases per group, always the scalar
    /// solver's operations bit for bit ([`qcar::simd::lanes::Separate`]).
    Portable,
}

impl Isa {
    /// Every instruction set, widest first.
    pub const ALL: [Isa; 3] = [Isa::Avx512, Isa::Avx2, Isa::Portable];

    /// Name used in flags and reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Avx512 => "avx512",
            Self::Avx2 => "avx2",
            Self::Portable => "portable",
        }
    }

    /// Look an instruction set up by name.
    pub fn from_name(s: &str) -> Option<Isa> {
        Self::ALL.into_iter().find(|i| i.name() == s)
    }

    /// `true` when this CPU can run it.
    pub fn available(self) -> bool {
        match self {
            Self::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest instruction set this CPU has.
    pub fn detect() -> Isa {
        Self::ALL
            .into_iter()
            .find(|i| i.available())
            .unwrap_or(Isa::Portable)
    }

    /// Names of the instruction sets this CPU has.
    pub fn supported_names() -> Vec<&'static str> {
        Self::ALL
            .into_iter()
            .filter(|i| i.available())
            .map(Isa::name)
            .collect()
    }
}

/// A group of lanes of one road kind: indices into the batch's cases.
struct Groups<'a> {
    /// Roads shared by enough cases to be tabulated once, each with its cases.
    shared: Vec<(RoadTable<'a>, Vec<usize>)>,
    sine: Vec<usize>,
    step: Vec<usize>,
    /// Roads without a vector form (or beyond its range), served lane by lane.
    other: Vec<usize>,
    /// Roads with several jumps: one case at a time through the scalar solver.
    scalar: Vec<usize>,
}

/// Work for one instruction set: everything below is generic over the lane count and
/// the [`Target`], and inlined into the instruction-set-specific entry points.
struct Job<'a> {
    batch: &'a Batch,
    cases: &'a [Case],
    groups: &'a Groups<'a>,
}

/// The cases of `cases` that `pick` takes, grouped by road.
fn groups<'a>(batch: &'a Batch, cases: &'a [Case], pick: impl Fn(&Case) -> bool) -> Groups<'a> {
    let t_end = batch.spec.duration;
    let mut groups = Groups {
        shared: Vec::new(),
        sine: Vec::new(),
        step: Vec::new(),
        other: Vec::new(),
        scalar: Vec::new(),
    };
    let shared = shared_roads(cases.iter().filter(|c| pick(c)), t_end, batch.steps.len());
    let mut shared_cases = vec![Vec::new(); shared.len()];
    let mut last = 0;
    let unilateral = batch.spec.tyre == TyreContact::Unilateral;
    for (i, c) in cases.iter().enumerate().filter(|(_, c)| pick(c)) {
        // Under a unilateral tyre with damping, the single-run analysis judges lift-off
        // with the road's rate estimated from its samples, which the lanes do not
        // reproduce: such cases run through the scalar solver and its metrics.
        if unilateral && c.car.ct != 0.0 {
            groups.scalar.push(i);
            continue;
        }
        if let Some(j) = find(&shared, &c.road, &mut last) {
            shared_cases[j].push(i);
            continue;
        }
        match &c.road {
            BuiltRoad::Sine(s) if SineLanes::<1>::fits(s, t_end) => groups.sine.push(i),
            BuiltRoad::Step(_) => groups.step.push(i),
            // The lane kernels follow one jump per case; roads with more (bumps, ramps,
            // measured profiles) run through the scalar solver.
            r if r.discontinuities(0.0, t_end).len() > 1 => groups.scalar.push(i),
            _ => groups.other.push(i),
        }
    }
    groups.shared = shared
        .into_iter()
        .zip(shared_cases)
        .map(|(road, idx)| (batch.tables.get(road, &batch.steps), idx))
        .collect();
    groups
}

pub(super) fn run(batch: &Batch, cases: &[Case], out: &mut [Result<Metrics, SolveError>]) {
    if cases.iter().any(|c| c.strut.is_some()) {
        run_struts(batch, cases, out);
    }
    let damped = |c: &Case| c.strut.is_none() && damped_polynomial(batch, c);
    if cases.iter().any(damped) {
        run_damped(batch, cases, out);
    }
    let groups = groups(batch, cases, |c| c.strut.is_none() && !damped(c));
    let job = Job::new(batch, cases, &groups, out);
    if batch.spec.tyre == TyreContact::Unilateral {
        // The unilateral kernels have entry points of their own, so the bilateral ones
        // compile as they would alone; they are built for AVX2 and the baseline only
        // (`Batch::kernel_isa` says which runs), which keeps the build time down.
        match batch.kernel_isa() {
            #[cfg(all(target_arch = "x86_64", not(test)))]
            // SAFETY: `kernel_isa` gives `Isa::Avx2` only when the CPU reports avx2 and
            // fma.
            crate::Isa::Avx2 => unsafe { run_avx2_unilateral(&job, out) },
            _ => job.run::<4, false, true, Separate, _, AnyLaws>(out, target::Baseline),
        }
        return;
    }
    #[cfg(all(target_arch = "x86_64", not(test)))]
    if batch.isa == crate::Isa::Avx512 {
        if let Some(t) = target::Avx512::detect() {
            // SAFETY: `t` exists, so the CPU has avx512f and fma.
            return unsafe { run_avx512(&job, out, t) };
        }
    }
    match batch.isa {
        #[cfg(all(target_arch = "x86_64", not(test)))]
        // SAFETY: `Isa::Avx2` is only chosen when the CPU reports avx2 and fma.
        crate::Isa::Avx2 => unsafe { run_avx2(&job, out) },
        // The baseline, and AVX-512 should its detection ever fail.
        _ => match batch.spec.method {
            BatchMethod::Rk4 => {
                job.run::<4, false, false, Separate, _, AnyLaws>(out, target::Baseline)
            }
            BatchMethod::Exact => {
                job.run::<4, true, false, Separate, _, AnyLaws>(out, target::Baseline)
            }
        },
    }
}

/// Whether `case` runs the polynomial laws with a damped tyre on the bilateral contact:
/// such cases have kernels of their own ([`run_damped`]). (Under the unilateral tyre a
/// damped case runs through the scalar solver, see [`groups`].)
fn damped_polynomial(batch: &Batch, case: &Case) -> bool {
    let spec = &batch.spec;
    spec.kind != ModelKind::Linear
        && spec.method == BatchMethod::Rk4
        && spec.tyre == TyreContact::Bilateral
        && case.car.ct != 0.0
}

/// The cases of [`damped_polynomial`], grouped by road as the others are, in kernels
/// and entry points apart from the undamped ones (which form no damping force: the
/// study's tyres and the presets' are undamped). Compiled into the same entry points, they
/// nearly doubled the crate's release build (docs/performance.md). Built for AVX2, which
/// an AVX-512 CPU runs, and the baseline.
fn run_damped(batch: &Batch, cases: &[Case], out: &mut [Result<Metrics, SolveError>]) {
    let groups = groups(batch, cases, |c| {
        c.strut.is_none() && damped_polynomial(batch, c)
    });
    let job = Job::new(batch, cases, &groups, out);
    #[cfg(all(target_arch = "x86_64", not(test)))]
    if batch.isa != crate::Isa::Portable && crate::Isa::Avx2.available() {
        // SAFETY: the CPU reports avx2 and fma.
        return unsafe { run_avx2_damped(&job, out) };
    }
    job.run::<4, false, false, Separate, _, DampedPolynomial>(out, target::Baseline)
}

/// The polynomial laws' kernels with a damped tyre, built for AVX2 with FMA (unused:
/// the polynomial laws are never fused), at the lanes of the undamped ones.
///
/// # Safety
/// The CPU must have avx2 and fma.
#[cfg(all(target_arch = "x86_64", not(test)))]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2_damped(job: &Job<'_>, out: &mut [Result<Metrics, SolveError>]) {
    job.run::<16, false, false, Separate, _, DampedPolynomial>(out, target::Avx2)
}

/// The cases with a strut ([`Case::strut`]), in lanes of [`StrutLanes`] grouped by road
/// as the others are. Their kernels are built for AVX-512F (the bilateral tyre only),
/// AVX2 and the baseline: the struts' laws are vectors of compares and blends
/// ([`qcar::strut::StrutLanes`]), which AVX2 performs in one instruction per four lanes
/// and AVX-512F per eight.
fn run_struts(batch: &Batch, cases: &[Case], out: &mut [Result<Metrics, SolveError>]) {
    if batch.spec.method == BatchMethod::Exact {
        for (i, _) in cases.iter().enumerate().filter(|(_, c)| c.strut.is_some()) {
            out[i] = Err(SolveError::InvalidOption {
                name: "method",
                value: f64::NAN,
                allowed:
                    "rk4 for a case with a strut (the exact propagator is for the linear model)",
            });
        }
        return;
    }
    let groups = groups(batch, cases, |c| c.strut.is_some());
    let job = Job::new(batch, cases, &groups, out);
    #[cfg(all(target_arch = "x86_64", not(test)))]
    if batch.kernel_isa() == crate::Isa::Avx512 {
        if let Some(t) = target::Avx512::detect() {
            // SAFETY: `t` exists, so the CPU has avx512f and fma.
            return unsafe { run_avx512_struts(&job, out, t) };
        }
    }
    #[cfg(all(target_arch = "x86_64", not(test)))]
    if batch.kernel_isa() != crate::Isa::Portable && crate::Isa::Avx2.available() {
        // SAFETY: the CPU reports avx2 and fma.
        return unsafe { run_avx2_struts(&job, out) };
    }
    // Four lanes on the baseline: more ran slower there (measured: docs/elements.md).
    if batch.spec.tyre == TyreContact::Unilateral {
        job.run::<4, false, true, Separate, _, Struts>(out, target::Baseline)
    } else {
        job.run::<4, false, false, Separate, _, Struts>(out, target::Baseline)
    }
}

/// The struts' kernels, built for AVX2 with FMA (which they never use: their laws
/// reproduce single runs bit for bit, see [`StrutLanes`]), with the struts evaluated
/// by [`qcar::strut::StrutLanes::parts_avx2`].
///
/// # Safety
/// The CPU must have avx2 and fma.
#[cfg(all(target_arch = "x86_64", not(test)))]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2_struts(job: &Job<'_>, out: &mut [Result<Metrics, SolveError>]) {
    let t = target::Avx2;
    // Sixteen lanes: the struts' laws are evaluated out of line, one call a stage, and
    // within it each lane's force is a chain of dependent operations (the segment, the
    // cubic, the stops); four registers of lanes keep more of them in flight than one
    // or two (measured: docs/elements.md, "Speed").
    if job.batch.spec.tyre == TyreContact::Unilateral {
        job.run::<16, false, true, Separate, _, Struts>(out, t)
    } else {
        job.run::<16, false, false, Separate, _, Struts>(out, t)
    }
}

/// The struts' kernels on the bilateral tyre built for AVX-512F, with FMA enabled but
/// never used (the laws stay unfused to match single runs bit for bit, as in
/// [`run_avx2_struts`]), the struts evaluated by
/// [`qcar::strut::StrutLanes::parts_avx512`]. (`Batch::kernel_isa` sends the unilateral
/// tyre to AVX2.)
///
/// # Safety
/// The CPU must have avx512f and fma (`t` is the proof).
#[cfg(all(target_arch = "x86_64", not(test)))]
#[target_feature(enable = "avx512f,fma")]
unsafe fn run_avx512_struts(
    job: &Job<'_>,
    out: &mut [Result<Metrics, SolveError>],
    t: target::Avx512,
) {
    job.run::<16, false, false, Separate, _, Struts>(out, t)
}

/// The bilateral kernels built for AVX-512F with FMA.
///
/// # Safety
/// The CPU must have avx512f and fma (`t` is the proof).
#[cfg(all(target_arch = "x86_64", not(test)))]
#[target_feature(enable = "avx512f,fma")]
unsafe fn run_avx512(job: &Job<'_>, out: &mut [Result<Metrics, SolveError>], t: target::Avx512) {
    // Groups of two registers for both methods: two independent chains of dependent
    // operations in flight hide each other's latency, which outweighs the spills of the
    // larger set of live values (measured, see docs/performance.md; four registers gained
    // nothing more). The AVX2 kernels, inlined into their entry point, take more than
    // one register for the polynomial laws only: at two, the linear one ran at half the
    // speed, and so did the exact propagator on an AMD EPYC.
    match (job.batch.spec.method, job.fused()) {
        (BatchMethod::Rk4, false) => job.run::<16, false, false, Separate, _, AnyLaws>(out, t),
        (BatchMethod::Rk4, true) => job.run::<16, false, false, Fused, _, Linear>(out, t),
        (BatchMethod::Exact, _) => job.run::<16, true, false, Separate, _, AnyLaws>(out, t),
    }
}

/// The bilateral kernels built for AVX2 with FMA.
///
/// # Safety
/// The CPU must have avx2 and fma.
#[cfg(all(target_arch = "x86_64", not(test)))]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2(job: &Job<'_>, out: &mut [Result<Metrics, SolveError>]) {
    let t = target::Avx2;
    let linear = job.batch.spec.kind == ModelKind::Linear;
    // One register of lanes for the linear laws, four for the polynomial ones: their
    // stages are long chains of dependent operations, and more chains in flight hide
    // their latency (measured on an AMD EPYC: 16 lanes ran 1.25 to 1.3 times as fast as
    // 8, 32 at half the rate; see docs/performance.md).
    match (job.batch.spec.method, job.fused(), linear) {
        (BatchMethod::Rk4, false, true) => job.run::<4, false, false, Separate, _, Linear>(out, t),
        (BatchMethod::Rk4, true, _) => job.run::<4, false, false, Fused, _, Linear>(out, t),
        (BatchMethod::Rk4, false, false) => {
            job.run::<16, false, false, Separate, _, Polynomial>(out, t)
        }
        (BatchMethod::Exact, _, _) => job.run::<4, true, false, Separate, _, Linear>(out, t),
    }
}

/// The unilateral tyre's kernels (RK4 only: `Batch::new` refuses the exact propagator),
/// built for AVX2 with FMA.
///
/// # Safety
/// The CPU must have avx2 and fma.
#[cfg(all(target_arch = "x86_64", not(test)))]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2_unilateral(job: &Job<'_>, out: &mut [Result<Metrics, SolveError>]) {
    let t = target::Avx2;
    if job.fused() {
        job.run::<4, false, true, Fused, _, Linear>(out, t)
    } else {
        job.run::<4, false, true, Separate, _, AnyLaws>(out, t)
    }
}

/// Which force laws an entry point compiles kernels for at one lane count, as a type: an
/// entry point that runs the linear and the polynomial laws at different lane counts
/// compiles each at its own count only.
trait Laws {
    /// The linear laws' kernels.
    const LINEAR: bool;
    /// The polynomial laws' kernels.
    const POLYNOMIAL: bool;
    /// The struts' kernels ([`StrutLanes`]), and no other.
    const STRUT: bool = false;
    /// The polynomial laws' kernels with a damped tyre ([`run_damped`]) rather than an
    /// undamped one.
    const DAMPED: bool = false;
}

/// Both kinds of laws.
struct AnyLaws;

impl Laws for AnyLaws {
    const LINEAR: bool = true;
    const POLYNOMIAL: bool = true;
}

/// The struts' laws only.
struct Struts;

impl Laws for Struts {
    const LINEAR: bool = false;
    const POLYNOMIAL: bool = false;
    const STRUT: bool = true;
}

/// The polynomial laws with a damped tyre only.
struct DampedPolynomial;

impl Laws for DampedPolynomial {
    const LINEAR: bool = false;
    const POLYNOMIAL: bool = true;
    const DAMPED: bool = true;
}

/// The linear laws only.
#[cfg(all(target_arch = "x86_64", not(test)))]
struct Linear;

#[cfg(all(target_arch = "x86_64", not(test)))]
impl Laws for Linear {
    const LINEAR: bool = true;
    const POLYNOMIAL: bool = false;
}

/// The polynomial laws only.
#[cfg(all(target_arch = "x86_64", not(test)))]
struct Polynomial;

#[cfg(all(target_arch = "x86_64", not(test)))]
impl Laws for Polynomial {
    const LINEAR: bool = false;
    const POLYNOMIAL: bool = true;
}

impl<'a> Job<'a> {
    /// The job of `groups`, its cases for the scalar solver run at once into `out`.
    fn new(
        batch: &'a Batch,
        cases: &'a [Case],
        groups: &'a Groups<'a>,
        out: &mut [Result<Metrics, SolveError>],
    ) -> Self {
        for &i in &groups.scalar {
            out[i] = scalar_case(batch, &cases[i]);
        }
        Self {
            batch,
            cases,
            groups,
        }
    }

    /// Whether a kernel built with FMA fuses its products-plus-sums: RK4 with the linear
    /// laws only, and only when a_w and VDV are not wanted. (The exact propagator never
    /// fuses: measured, it gained nothing.) Fused lanes differ from the scalar solver by
    /// rounding, and two things amplify rounding past 1e-12 of the single run: the Wk
    /// filter's recursion, whose poles approach 1 as the step shrinks (by about the square
    /// of the samples per filter time constant: measured, fused a_w strayed past 1e-12 of
    /// the scalar value at steps of 0.5 ms), and the polynomial laws, whose stiff cases
    /// (a quartic spring of 2e7 N/m^4 on a fast sine road) put a fused r.m.s.
    /// acceleration 3e-12 from the single run's. The linear laws' other metrics stayed
    /// within 3e-14 of it at steps from 5 ms to 0.05 ms. So every other kernel computes
    /// the scalar solver's operations bit for bit ([`Separate`]), and the tests hold every
    /// metric to 1e-12 of single runs either way. See also docs/performance.md, "Fused
    /// multiply-adds and the weighted metrics".
    #[cfg_attr(test, allow(dead_code))]
    fn fused(&self) -> bool {
        let spec = &self.batch.spec;
        spec.method == BatchMethod::Rk4 && !spec.weighted && spec.kind == ModelKind::Linear
    }

    /// Every group through the kernel of one method and tyre contact, chosen at compile
    /// time (`EXACT`, `UNI`: the caller passes the spec's) so that each entry point
    /// compiles only the kernels it runs; `M` is how the entry point's instruction set
    /// forms products-plus-sums, `T` the instruction set the kernels are built for.
    #[inline(always)]
    fn run<const L: usize, const EXACT: bool, const UNI: bool, M: MulAdd, T: Target, S: Laws>(
        &self,
        out: &mut [Result<Metrics, SolveError>],
        target: T,
    ) {
        let cases = self.cases;
        for (table, idx) in &self.groups.shared {
            for chunk in idx.chunks(L) {
                let idx = pad::<L>(chunk);
                self.forces::<L, EXACT, UNI, M, T, S, _>(
                    &TableLanes::new(table),
                    &idx,
                    chunk.len(),
                    out,
                    target,
                );
            }
        }
        for chunk in self.groups.sine.chunks(L) {
            let idx = pad::<L>(chunk);
            let roads: [Sine; L] = std::array::from_fn(|i| match &cases[idx[i]].road {
                BuiltRoad::Sine(s) => *s,
                // Unreachable: the group holds sine roads only; a neutral road keeps the
                // lane harmless.
                _ => Sine {
                    amplitude: 0.0,
                    omega: 1.0,
                },
            });
            self.forces::<L, EXACT, UNI, M, T, S, _>(
                &SineLanes::new(&roads),
                &idx,
                chunk.len(),
                out,
                target,
            );
        }
        for chunk in self.groups.step.chunks(L) {
            let idx = pad::<L>(chunk);
            let roads: [Step; L] = std::array::from_fn(|i| match &cases[idx[i]].road {
                BuiltRoad::Step(s) => *s,
                // Unreachable, as above.
                _ => Step {
                    height: 0.0,
                    time: 0.0,
                },
            });
            self.forces::<L, EXACT, UNI, M, T, S, _>(
                &StepLanes::new(&roads),
                &idx,
                chunk.len(),
                out,
                target,
            );
        }
        for chunk in self.groups.other.chunks(L) {
            let idx = pad::<L>(chunk);
            // Evaluated through `BuiltRoad`'s forwarding `Road` impl: a match per call, the
            // price of serving any road kind without a vector form of its own.
            let roads: [&BuiltRoad; L] = std::array::from_fn(|i| &cases[idx[i]].road);
            self.forces::<L, EXACT, UNI, M, T, S, _>(
                &ScalarLanes::new(roads),
                &idx,
                chunk.len(),
                out,
                target,
            );
        }
    }

    #[inline(always)]
    fn forces<
        const L: usize,
        const EXACT: bool,
        const UNI: bool,
        M: MulAdd,
        T: Target,
        S: Laws,
        R: LaneRoad<L>,
    >(
        &self,
        road: &R,
        idx: &[usize; L],
        used: usize,
        out: &mut [Result<Metrics, SolveError>],
        target: T,
    ) {
        if S::STRUT {
            return self.struts::<L, UNI, T, R>(road, idx, used, out, target);
        }
        let cars: [QuarterCar; L] = std::array::from_fn(|i| self.cases[idx[i]].car);
        let idx = &idx[..used];
        let spec = &self.batch.spec;
        // The exact propagator is for the linear model only (checked by `Batch::new`), so
        // its kernels are compiled for the linear laws alone; an entry point compiles the
        // laws `S` says (it passes only cases those laws are for).
        let linear = EXACT || spec.kind == ModelKind::Linear;
        debug_assert!(if linear { S::LINEAR } else { S::POLYNOMIAL });
        if S::LINEAR && (linear || !S::POLYNOMIAL) {
            return self
                .contact::<L, EXACT, UNI, LinearLanes<L, M>, T, _>(road, &cars, idx, out, target);
        }
        // The tyre's damping as `S` says: the cases are grouped by `damped_polynomial`,
        // and under the unilateral tyre every lane's tyre is undamped (`groups` sends the
        // damped ones to the scalar solver). Undamped, the law forms no damping force.
        debug_assert!(S::DAMPED || cars.iter().all(|c| c.ct == 0.0));
        match (spec.form, S::DAMPED) {
            (PolynomialForm::Literal, false) => self
                .contact::<L, EXACT, UNI, PolynomialLanes<L, Literal, M, Undamped>, T, _>(
                    road, &cars, idx, out, target,
                ),
            (PolynomialForm::Literal, true) => self
                .contact::<L, EXACT, UNI, PolynomialLanes<L, Literal, M, Damped>, T, _>(
                    road, &cars, idx, out, target,
                ),
            // `Batch::new` accepts no other form.
            (_, false) => self
                .contact::<L, EXACT, UNI, PolynomialLanes<L, SignPreserving, M, Undamped>, T, _>(
                    road, &cars, idx, out, target,
                ),
            (_, true) => self
                .contact::<L, EXACT, UNI, PolynomialLanes<L, SignPreserving, M, Damped>, T, _>(
                    road, &cars, idx, out, target,
                ),
        }
    }

    /// The lanes of cases with a strut, on the bilateral tyre or (`UNI`) the unilateral
    /// one.
    #[inline(always)]
    fn struts<const L: usize, const UNI: bool, T: Target, R: LaneRoad<L>>(
        &self,
        road: &R,
        idx: &[usize; L],
        used: usize,
        out: &mut [Result<Metrics, SolveError>],
        target: T,
    ) {
        let cars: [QuarterCar; L] = std::array::from_fn(|i| self.cases[idx[i]].car);
        // Cannot fail: `run_struts` groups only the cases that have a strut, and pads a
        // group with its own first case.
        let struts: [&Strut; L] = std::array::from_fn(|i| {
            self.cases[idx[i]]
                .strut
                .as_deref()
                .expect("the strut groups hold cases with a strut")
        });
        let idx = &idx[..used];
        let kind = self.batch.spec.kind;
        match self.batch.spec.form {
            PolynomialForm::Literal => {
                let f = StrutLanes::<L, Literal>::new(&cars, struts, kind, T::LAWS);
                self.strut_contact::<L, UNI, T, _, _>(f, road, &cars, idx, out, target)
            }
            PolynomialForm::SignPreserving | _ => {
                let f = StrutLanes::<L, SignPreserving>::new(&cars, struts, kind, T::LAWS);
                self.strut_contact::<L, UNI, T, _, _>(f, road, &cars, idx, out, target)
            }
        }
    }

    /// [`Job::struts`] with the laws made.
    #[inline(always)]
    fn strut_contact<
        const L: usize,
        const UNI: bool,
        T: Target,
        F: LaneForces<L>,
        R: LaneRoad<L>,
    >(
        &self,
        forces: F,
        road: &R,
        cars: &[QuarterCar; L],
        idx: &[usize],
        out: &mut [Result<Metrics, SolveError>],
        target: T,
    ) {
        if UNI {
            let forces = UnilateralLanes::wrap(forces, cars);
            self.lanes::<L, false, T, _, _>(&forces, road, cars, idx, out, target)
        } else {
            self.lanes::<L, false, T, _, _>(&forces, road, cars, idx, out, target)
        }
    }

    /// The lanes with the bilateral law `F`, or (`UNI`) with `F` clamped by a unilateral
    /// tyre, chosen at compile time. The exact propagator is for the bilateral tyre only
    /// (checked by `Batch::new`), so it compiles no unilateral kernel.
    #[inline(always)]
    fn contact<
        const L: usize,
        const EXACT: bool,
        const UNI: bool,
        F: LaneForces<L> + FromCars<L>,
        T: Target,
        R: LaneRoad<L>,
    >(
        &self,
        road: &R,
        cars: &[QuarterCar; L],
        idx: &[usize],
        out: &mut [Result<Metrics, SolveError>],
        target: T,
    ) {
        if UNI && !EXACT {
            let forces = UnilateralLanes::<L, F>::new(cars);
            self.lanes::<L, EXACT, T, _, _>(&forces, road, cars, idx, out, target)
        } else {
            self.lanes::<L, EXACT, T, _, _>(&F::new(cars), road, cars, idx, out, target)
        }
    }

    #[inline(always)]
    fn lanes<const L: usize, const EXACT: bool, T: Target, F: LaneForces<L>, R: LaneRoad<L>>(
        &self,
        forces: &F,
        road: &R,
        cars: &[QuarterCar; L],
        idx: &[usize],
        out: &mut [Result<Metrics, SolveError>],
        target: T,
    ) {
        let sys = System {
            forces,
            road,
            inv_ms: Lanes::from_fn(|i| 1.0 / cars[i].ms),
            inv_mus: Lanes::from_fn(|i| 1.0 / cars[i].mus),
        };
        let b = self.batch;
        let outcome = if EXACT {
            exact::run(&sys, cars, &b.steps, b.weighting.as_ref())
        } else {
            let static_load = std::array::from_fn(|i| cars[i].static_wheel_load());
            target.rk4(&sys, &b.steps, b.weighting.as_ref(), &static_load)
        };
        for (lane, &case) in idx.iter().enumerate() {
            out[case] = match outcome.lanes[lane] {
                Some(m) => Ok(m),
                // Rare: let the scalar solver say where, exactly as a single run would.
                None => Err(self.scalar_failure(case)),
            };
        }
    }

    /// The divergence of case `i`, from the scalar solver.
    #[inline(never)]
    fn scalar_failure(&self, i: usize) -> SolveError {
        match scalar_case(self.batch, &self.cases[i]) {
            Err(e) => e,
            // The batch saw an excursion the scalar run did not (possible only at the
            // bound itself); report it at the end.
            Ok(_) => SolveError::Diverged {
                t: self.batch.spec.duration,
                state: Vec::new(),
            },
        }
    }
}

/// One case through the scalar solver and the single-run metrics.
fn scalar_case(batch: &Batch, c: &Case) -> Result<Metrics, SolveError> {
    let spec = &batch.spec;
    let sim = Simulation {
        model: Model {
            car: c.car,
            kind: spec.kind,
            form: spec.form,
            tyre: spec.tyre,
        },
        road: c.road.clone(),
        road_description: String::new(),
        method: match spec.method {
            BatchMethod::Rk4 => Method::Rk4(Rk4::with_step(spec.step)),
            BatchMethod::Exact => Method::Exact(Exact { step: spec.step }),
        },
        duration: spec.duration,
        output_step: spec.step,
    };
    let failed = |t: f64| SolveError::Diverged {
        t,
        state: Vec::new(),
    };
    let ran = match &c.strut {
        None => sim.run(),
        Some(strut) => qcar::simulation::Setup {
            simulation: sim,
            strut: Some(Strut::clone(strut)),
        }
        .run(),
    };
    match ran {
        Ok(r) => {
            Metrics::of_response_weighted(&r, spec.weighted).map_err(|_| failed(spec.duration))
        }
        Err(Error::Diverged { t, state, .. }) => Err(SolveError::Diverged {
            t,
            state: state.to_vec(),
        }),
        Err(Error::Solve(e)) => Err(e),
        Err(_) => Err(failed(f64::NAN)),
    }
}

/// Fewest cases sharing a sine road for it to be tabulated: a table costs about one
/// group's worth of vector sine evaluations, so sharing must span a few groups.
const MIN_SHARED_SINE: usize = 16;
/// Fewest cases sharing a road without a vector form for it to be tabulated: the lanes
/// would otherwise evaluate it once per case.
const MIN_SHARED_OTHER: usize = 2;
/// Most distinct roads considered for sharing in one batch run (bounds the search).
const MAX_CANDIDATES: usize = 64;
/// Most memory the tables of one batch run may take, bytes (each holds the elevation and
/// rate at the mid and end time of every step: 32 bytes a step). Roads beyond it are
/// evaluated in the lanes, as unshared ones are.
const TABLE_BUDGET: usize = 256 << 20;

/// The roads of `cases` that enough cases share to be worth a [`RoadTable`]: any kind
/// but the step (cheaper in registers than in a table) and roads with several jumps
/// (which go through the scalar solver).
fn shared_roads<'a>(
    cases: impl Iterator<Item = &'a Case>,
    t_end: f64,
    steps: usize,
) -> Vec<&'a BuiltRoad> {
    let mut candidates: Vec<(&BuiltRoad, usize)> = Vec::new();
    let mut last = 0;
    for c in cases {
        let r = &c.road;
        if matches!(r, BuiltRoad::Step(_)) {
            continue;
        }
        if let Some((_, n)) = candidates.get_mut(last).filter(|(x, _)| *x == r) {
            *n += 1;
        } else if let Some(j) = candidates.iter().position(|(x, _)| *x == r) {
            candidates[j].1 += 1;
            last = j;
        } else if candidates.len() < MAX_CANDIDATES {
            candidates.push((r, 1));
            last = candidates.len() - 1;
        }
    }
    candidates
        .into_iter()
        .filter(|(r, n)| {
            let min = match r {
                BuiltRoad::Sine(s) if SineLanes::<1>::fits(s, t_end) => MIN_SHARED_SINE,
                _ => MIN_SHARED_OTHER,
            };
            *n >= min && r.discontinuities(0.0, t_end).len() <= 1
        })
        .map(|(r, _)| r)
        .take(TABLE_BUDGET / steps.saturating_mul(32).max(1))
        .collect()
}

/// Index of `road` in `shared`, trying the previous match first.
fn find(shared: &[&BuiltRoad], road: &BuiltRoad, last: &mut usize) -> Option<usize> {
    if shared.get(*last).is_some_and(|r| *r == road) {
        return Some(*last);
    }
    let j = shared.iter().position(|r| *r == road)?;
    *last = j;
    Some(j)
}

/// `chunk` padded to `L` entries by repeating its first (the extra lanes are computed
/// and discarded).
fn pad<const L: usize>(chunk: &[usize]) -> [usize; L] {
    std::array::from_fn(|i| chunk.get(i).copied().unwrap_or(chunk[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_road_tables_keep_to_their_memory_budget() {
        let car = qcar::model::preset("car").expect("preset").car;
        let road = BuiltRoad::Sine(Sine {
            amplitude: 0.1,
            omega: 10.0,
        });
        let cases: Vec<Case> = (0..2 * MIN_SHARED_SINE)
            .map(|_| Case {
                car,
                road: road.clone(),
                strut: None,
            })
            .collect();
        assert_eq!(shared_roads(cases.iter(), 5.0, 1001).len(), 1);
        // A table of this many steps alone would exceed the budget.
        assert!(shared_roads(cases.iter(), 5.0, TABLE_BUDGET / 32 + 1).is_empty());
    }
}

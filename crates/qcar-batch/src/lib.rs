//! The batch engine: many cases advancing in lock-step, several per SIMD register.
//!
//! Cases share a model kind and form of force law, a fixed step and a duration; each has
//! its own [`QuarterCar`] and road. They are packed `L` to a group in
//! structure-of-arrays form ([`qcar::simd::lanes::Lanes`]), one lane per case, and integrated
//! together by the RK4 kernel (`rk4`) or, for the linear model with a bilateral tyre,
//! the exact discrete-time propagator (`exact`). The tyre may be unilateral
//! ([`BatchSpec::tyre`], `forces::UnilateralLanes`). No trajectory is stored: [`Metrics`] are
//! accumulated in the loop.
//!
//! The instruction set is chosen at run time, once per [`Batch::run`] ([`Isa::detect`]):
//! the same generic kernel is compiled three times, inside functions built with
//! `avx512f,fma`, with `avx2,fma`, and with the baseline of the target, so one portable binary
//! uses the widest vectors the CPU has. Results equal the scalar
//! [`qcar::Simulation::run`] to 1e-12 relative. Without the Wk-weighted metrics the AVX2
//! and AVX-512 RK4 kernels of the linear laws fuse their multiply-adds and differ from
//! single runs by rounding alone; every other kernel performs the scalar solver's
//! operations in its order, because the Wk filter and stiff polynomial laws amplify
//! rounding (see `Job::fused` in `dispatch.rs`).
//!
//! ```
//! use qcar_batch::{Batch, BatchSpec, Case};
//! use qcar::model::preset;
//! use qcar::road::{BuiltRoad, Sine};
//!
//! let car = preset("car")?.car;
//! let cases: Vec<Case> = (0..100)
//!     .map(|i| Case {
//!         car: qcar::model::QuarterCar { c1: 500.0 + 20.0 * i as f64, ..car },
//!         road: BuiltRoad::Sine(Sine { amplitude: 0.15, omega: 30.0 }),
//!         strut: None,
//!     })
//!     .collect();
//! let results = Batch::new(BatchSpec::default())?.run(&cases);
//! let first = results[0].as_ref().expect("the car on the sine road is stable");
//! assert!(first.peak_a1 > 1.0);
//! # Ok::<(), qcar::Error>(())
//! ```

mod dispatch;
mod exact;
mod forces;
mod metrics;
mod rk4;
mod road;
mod target;
pub mod yardstick;

pub use dispatch::Isa;
pub use metrics::{Metric, Metrics, Weighting};

use qcar::error::{invalid, Error};
use qcar::model::{ModelKind, PolynomialForm, QuarterCar, TyreContact};
use qcar::road::BuiltRoad;
use qcar::solver::{OutputGrid, SolveError};
use qcar::strut::Strut;
use std::sync::Arc;

/// Integration method of a batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum BatchMethod {
    /// Classical RK4 at the fixed step, as [`qcar::solver::Rk4`].
    #[default]
    Rk4,
    /// The exact discrete-time propagator of the linear model (see the `exact` module).
    Exact,
}

impl BatchMethod {
    /// Name used in flags and files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rk4 => "rk4",
            Self::Exact => "exact",
        }
    }
}

/// What every case of a batch shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatchSpec {
    /// Linear or polynomial force laws. Default linear.
    pub kind: ModelKind,
    /// Form of the even powers (non-linear only). Default literal.
    pub form: PolynomialForm,
    /// Tyre contact. Default bilateral (the tyre may pull the wheel down). A unilateral
    /// tyre clamps the tyre force at each case's static wheel load, as
    /// [`qcar::model::Unilateral`] does; it needs RK4 (the exact propagator is for the
    /// bilateral linear model), and the contact changes are not located within a step
    /// (see [`qcar::model::Unilateral`] on RK4's order there).
    pub tyre: TyreContact,
    /// Integration method. Default RK4.
    pub method: BatchMethod,
    /// Fixed step, which is also the sample interval of the metrics, s. Default 0.005.
    pub step: f64,
    /// Simulated time from rest at t = 0, s. Default 5.
    pub duration: f64,
    /// Instruction set; `None` (the default) picks the best the CPU has.
    pub isa: Option<Isa>,
    /// Compute the ISO 2631-1 Wk-weighted metrics, a_w and VDV. Their filter runs over
    /// every sample of every case, a sizeable share of a linear case's time; without it
    /// they are NaN and any step is accepted. Default true.
    pub weighted: bool,
}

impl Default for BatchSpec {
    fn default() -> Self {
        Self {
            kind: ModelKind::Linear,
            form: PolynomialForm::Literal,
            tyre: TyreContact::Bilateral,
            method: BatchMethod::Rk4,
            step: 0.005,
            duration: 5.0,
            isa: None,
            weighted: true,
        }
    }
}

/// One case: a car, its road and, for a vehicle with real elements, its strut.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Parameters (validated by the caller, e.g. with [`QuarterCar::validate`]).
    pub car: QuarterCar,
    /// The road.
    pub road: BuiltRoad,
    /// The strut (spring, stops, damper, friction) in place of the car's polynomial
    /// suspension laws, built for this car ([`qcar::Scenario::to_setup`] makes one); the
    /// tyre stays the car's, of the batch's kind and form. Cases with a strut run with
    /// RK4 only, and their tables are shared, not copied, by clones of the strut.
    pub strut: Option<Arc<Strut>>,
}

/// A validated batch configuration, ready to run any number of cases.
#[derive(Debug, Clone)]
pub struct Batch {
    spec: BatchSpec,
    isa: Isa,
    steps: OutputGrid,
    weighting: Option<Weighting>,
    /// Road tables of earlier runs, shared by clones (same step grid).
    tables: Arc<road::TableCache>,
}

impl Batch {
    /// Largest number of steps accepted, as for [`qcar::solver::Rk4`].
    pub const MAX_STEPS: f64 = 1e8;

    /// Check `spec` and prepare the step grid and the Wk filter.
    pub fn new(spec: BatchSpec) -> Result<Self, Error> {
        if !(spec.duration.is_finite() && spec.duration > 0.0) {
            return Err(invalid("duration", spec.duration, "a finite time > 0 s"));
        }
        if !(spec.step.is_finite() && spec.step > 0.0 && spec.step <= spec.duration) {
            return Err(invalid(
                "step",
                spec.step,
                format!(
                    "a finite step > 0 s and at most the duration {} s",
                    spec.duration
                ),
            ));
        }
        if spec.duration / spec.step > Self::MAX_STEPS {
            return Err(invalid(
                "step",
                spec.step,
                format!("a step giving at most {:e} steps", Self::MAX_STEPS),
            ));
        }
        // The kernels are written for these laws; a kind, form or contact added to the
        // model later is refused until the kernels have one.
        if !matches!(spec.kind, ModelKind::Linear | ModelKind::Nonlinear) {
            return Err(invalid("kind", spec.kind.name(), "linear or nonlinear"));
        }
        if !matches!(
            spec.form,
            PolynomialForm::Literal | PolynomialForm::SignPreserving
        ) {
            return Err(invalid(
                "form",
                spec.form.name(),
                "literal or sign-preserving",
            ));
        }
        if !matches!(spec.tyre, TyreContact::Bilateral | TyreContact::Unilateral) {
            return Err(invalid("tyre", spec.tyre.name(), "bilateral or unilateral"));
        }
        if spec.method == BatchMethod::Exact && spec.kind != ModelKind::Linear {
            return Err(invalid(
                "method",
                "exact",
                "rk4 for the non-linear model (the exact propagator is for the linear model only)",
            ));
        }
        if spec.method == BatchMethod::Exact && spec.tyre != TyreContact::Bilateral {
            return Err(invalid(
                "method",
                "exact",
                "rk4 with a unilateral tyre (tyre = unilateral; the exact propagator is for the linear model with a bilateral tyre)",
            ));
        }
        let isa = match spec.isa {
            Some(isa) if !isa.available() => {
                return Err(invalid(
                    "isa",
                    isa.name(),
                    format!("one this CPU has: {}", Isa::supported_names().join(", ")),
                ))
            }
            Some(isa) => isa,
            None => Isa::detect(),
        };
        let steps = OutputGrid::new(0.0, spec.duration, spec.step);
        let weighting = spec
            .weighted
            .then(|| Weighting::wk(spec.step))
            .transpose()?;
        Ok(Self {
            spec,
            isa,
            steps,
            weighting,
            tables: Arc::default(),
        })
    }

    /// The configuration.
    pub fn spec(&self) -> &BatchSpec {
        &self.spec
    }

    /// The instruction set in use.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// The instruction set the lane kernels run with: [`Batch::isa`], except that the
    /// unilateral tyre's kernels are built for AVX2 at most (an AVX-512 CPU runs them
    /// with AVX2); cases with a strut ([`Case::strut`]) follow the same rule. One kind of
    /// case differs whatever this says: the polynomial laws' cases whose bilateral tyre
    /// has damping (`ct` not 0) run AVX2 kernels on an AVX-512 CPU (under the unilateral
    /// tyre they run through the scalar solver).
    pub fn kernel_isa(&self) -> Isa {
        match self.isa {
            Isa::Avx512 if self.spec.tyre == TyreContact::Unilateral => {
                if Isa::Avx2.available() {
                    Isa::Avx2
                } else {
                    Isa::Portable
                }
            }
            isa => isa,
        }
    }

    /// The Wk filter at the batch's sample rate, when the weighted metrics are wanted.
    pub fn weighting(&self) -> Option<&Weighting> {
        self.weighting.as_ref()
    }

    /// Run every case; results are in the order of `cases`. A case whose state grows
    /// absurd gets [`SolveError::Diverged`], as the scalar solver reports it.
    ///
    /// A road that many cases share is tabulated at every stage time once and kept
    /// (bounded, see `road::TableCache`) for later runs of this batch and its clones,
    /// so running a large set of cases in many small calls costs no more road
    /// evaluations than one call.
    pub fn run(&self, cases: &[Case]) -> Vec<Result<Metrics, SolveError>> {
        let mut out = vec![Ok(Metrics::default()); cases.len()];
        dispatch::run(self, cases, &mut out);
        out
    }
}

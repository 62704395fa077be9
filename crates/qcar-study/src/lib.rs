//! The reference study redone: every vehicle over every road with the linear and the
//! non-linear model, peak tables in the study's layout beside the values it reports, and
//! the accuracy of its fixed-step method against a tight-tolerance reference.
//!
//! The study is data ([`StudySpec`], shipped as `data/study.toml`, linked from `scenarios/study.toml`); this crate
//! validates it into a [`Study`], runs the cases in parallel and returns plain result
//! data ([`StudyResults`]) for the front ends to present.
//!
//! ```
//! use qcar_study::{ReportedValues, StudySpec};
//! use qcar::Signal;
//!
//! let study = StudySpec::builtin()?.to_study()?;
//! assert_eq!(study.cases.len(), 8);
//! let results = study.run(&ReportedValues::embedded()?).map_err(|e| e.source)?;
//! let table = results.comparison("car", "sine").expect("the car on the sine road");
//! let a1 = table.row(Signal::SprungAcceleration).expect("sprung acceleration");
//! assert_eq!(a1.reported.as_ref().and_then(|r| r.linear), Some(149.0));
//! assert!(a1.linear > 20.0 && a1.linear < 30.0); // not 149: see the report
//! # Ok::<(), qcar::Error>(())
//! ```

// A study's error names its case and method beside the library's error; it ends the run
// once, so its size costs nothing worth boxing it for.
#![allow(clippy::result_large_err)]

mod evidence;
mod figures;
mod produce;
pub mod report;
mod reported;
mod results;
mod spec;
pub mod text;

pub use evidence::{
    exact_peaks, natural_frequencies, steady_sine_amplitudes, Refinement, STATED_OMEGA,
};
pub use figures::{time_histories, STUDY_PANELS};
pub use produce::{StudyError, StudyRun, Written};
pub use report::RenderedFigure;
pub use reported::{ReportedRow, ReportedValues, EMBEDDED_CSV, HEADER, SOURCE, SOURCE_SHORT};
pub use results::{
    relative_difference, CaseResult, Change, Comparison, ComparisonRow, Direction, PeakAccuracy,
    StudyResults,
};
pub use spec::{StudyRoad, StudySpec, StudyVehicle, BUILTIN_TOML, MODELS};

use qcar::error::Error;
use qcar::model::ModelKind;
use qcar::response::Signal;
use qcar::simulation::Simulation;
use rayon::prelude::*;
use serde::Serialize;

/// A peak of the method under study further than this from the reference's (relative) is
/// flagged in the tables, and its case gets a convergence check and a figure of its own.
pub const FLAG: f64 = 0.01;

/// How many times a flagged case's step is halved to show the peaks converging.
pub const HALVINGS: usize = 4;

/// The quantities the study tabulates, in its tables' order.
pub const STUDY_SIGNALS: [Signal; 4] = [
    Signal::SprungDisplacement,
    Signal::UnsprungDisplacement,
    Signal::SprungVelocity,
    Signal::SprungAcceleration,
];

/// A vehicle or road of a study, as named in its file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Entry {
    /// Short unique name, e.g. `car`.
    pub name: String,
    /// Longer name for reports.
    pub label: String,
    /// What it is, in one line.
    pub description: String,
}

/// One case: a vehicle, a road and a model, ready to run with both methods.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Index into [`Study::vehicles`].
    pub vehicle: usize,
    /// Index into [`Study::roads`].
    pub road: usize,
    /// Linear or non-linear.
    pub kind: ModelKind,
    /// The case with the method under study.
    pub fixed: Simulation,
    /// The case with the reference method, on the same output grid.
    pub reference: Simulation,
    /// The vehicle's strut of real elements (see [`qcar::strut`]), for the non-linear
    /// case of a vehicle that has one; its linear case is the strut linearised about the
    /// static position, a polynomial simulation.
    pub strut: Option<qcar::strut::Strut>,
}

impl Case {
    /// The case with the method under study, with its strut.
    pub fn fixed_setup(&self) -> qcar::simulation::Setup {
        qcar::simulation::Setup {
            simulation: self.fixed.clone(),
            strut: self.strut.clone(),
        }
    }

    /// The case with the reference method, with its strut.
    pub fn reference_setup(&self) -> qcar::simulation::Setup {
        qcar::simulation::Setup {
            simulation: self.reference.clone(),
            strut: self.strut.clone(),
        }
    }
}

/// A validated study (see [`StudySpec::to_study`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// Title.
    pub name: Option<String>,
    /// Vehicles, in file order.
    pub vehicles: Vec<Entry>,
    /// Roads, in file order.
    pub roads: Vec<Entry>,
    /// Every vehicle x road x model, vehicle-major, then road, then linear before
    /// non-linear.
    pub cases: Vec<Case>,
    /// The method under study, described.
    pub method: String,
    /// The reference method, described.
    pub reference_method: String,
}

/// A case of a study that could not be solved.
#[derive(Debug, thiserror::Error)]
#[error("case {case} with {method}")]
pub struct CaseError {
    /// The case, e.g. `bus-step-nonlinear`.
    pub case: String,
    /// The method that failed.
    pub method: String,
    /// Why.
    #[source]
    pub source: Error,
}

impl Study {
    /// `vehicle-road-model`, e.g. `car-sine-linear`.
    pub fn case_name(&self, c: &Case) -> String {
        let name = |e: Option<&Entry>| e.map_or("?", |e| e.name.as_str()).to_string();
        format!(
            "{}-{}-{}",
            name(self.vehicles.get(c.vehicle)),
            name(self.roads.get(c.road)),
            c.kind.name()
        )
    }

    /// Run every case with both methods, in parallel, and tabulate. `reported` supplies
    /// the study's values for the rows it covers (matched by vehicle and road name).
    pub fn run(&self, reported: &ReportedValues) -> Result<StudyResults, CaseError> {
        let runs: Vec<(qcar::Response, qcar::Response)> = self
            .cases
            .par_iter()
            // A task per case (a few, of uneven cost), not rayon's few splits.
            .with_max_len(1)
            .map(|c| {
                let (fixed, reference) =
                    rayon::join(|| c.fixed_setup().run(), || c.reference_setup().run());
                let fail = |method: &str, source| CaseError {
                    case: self.case_name(c),
                    method: method.to_string(),
                    source,
                };
                let fixed = fixed.map_err(|e| fail(&self.method, e))?;
                let reference = reference.map_err(|e| fail(&self.reference_method, e))?;
                Ok((fixed, reference))
            })
            .collect::<Result<_, CaseError>>()?;
        let cases = self
            .cases
            .iter()
            .zip(runs)
            .map(|(c, (response, reference))| {
                let vehicle = self
                    .vehicles
                    .get(c.vehicle)
                    .map_or("?", |e| e.name.as_str());
                let road = self.roads.get(c.road).map_or("?", |e| e.name.as_str());
                CaseResult::new(
                    vehicle,
                    road,
                    c.kind,
                    response,
                    reference,
                    exact_peaks(&c.fixed),
                )
            })
            .collect();
        Ok(StudyResults::tabulate(self, cases, reported))
    }
}

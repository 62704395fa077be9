//! A study run end to end: its cases, the evidence its policy asks for, and every file
//! of its report.

use crate::report::{self, RenderedFigure, Report};
use crate::text::case_name;
use crate::{
    CaseError, Refinement, ReportedValues, Study, StudyResults, StudySpec, FLAG, HALVINGS,
    STATED_OMEGA,
};
use qcar::io;
use qcar::model::ModelKind;
use qcar_present::figure::FigureError;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a study could not be run or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// The study's description, data or a file: an invalid value, a parse or I/O error.
    #[error(transparent)]
    Qcar(#[from] qcar::Error),
    /// A case failed in one of the two methods.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// The report's data could not be serialised.
    #[error("serialising the study's results: {0}")]
    Json(#[from] serde_json::Error),
}

/// A study run with the evidence its policy asks for: each case off by more than
/// [`FLAG`] at the study's step rerun at [`HALVINGS`] halved steps, and the linear sine
/// cases the study reports values for rerun at its stated speed.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// The study file that was run.
    pub spec: StudySpec,
    /// The validated study.
    pub study: Study,
    /// Its results beside the reported values.
    pub results: StudyResults,
    /// Cases rerun at finer steps: case index and the peaks at each step.
    pub refinements: Vec<(usize, Vec<Refinement>)>,
    /// Linear sine cases rerun at [`STATED_OMEGA`]: case index and the peaks of
    /// [`crate::STUDY_SIGNALS`].
    pub at_stated_speed: Vec<(usize, Vec<f64>)>,
    /// The cases flagged as off by more than [`FLAG`].
    pub flagged: Vec<usize>,
}

/// The files a study wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// The HTML report.
    pub report: PathBuf,
    /// Every other file, relative to the output folder, with what it holds.
    pub files: Vec<(String, String)>,
}

impl StudyRun {
    /// Validate `spec`, run every case with both methods and gather the evidence.
    pub fn new(spec: StudySpec) -> Result<Self, StudyError> {
        let study = spec.to_study()?;
        Self::of(spec, study)
    }

    /// Run `study`, already validated from `spec` ([`StudySpec::to_study`]), and gather
    /// the evidence.
    pub fn of(spec: StudySpec, study: Study) -> Result<Self, StudyError> {
        let reported = ReportedValues::embedded()?;
        let results = study.run(&reported)?;

        // Cases the method under study gets wrong by more than FLAG: rerun at finer steps.
        let flagged: Vec<usize> = results
            .cases
            .iter()
            .enumerate()
            .filter(|(_, c)| c.worst().is_some_and(|w| w.relative_difference > FLAG))
            .map(|(i, _)| i)
            .collect();
        let refinements = flagged
            .par_iter()
            // A task per flagged case (a few, of uneven cost).
            .with_max_len(1)
            .filter(|&&i| {
                study
                    .cases
                    .get(i)
                    .is_some_and(|c| matches!(c.fixed.method, qcar::Method::Rk4(_)))
            })
            .map(|&i| Ok((i, study.refine(i, HALVINGS)?)))
            .collect::<Result<Vec<_>, qcar::Error>>()?;

        // The linear sine cases the study reports values for, rerun at the frequency its
        // stated speed gives, to show whether that would explain its numbers.
        let at_stated_speed = results
            .cases
            .iter()
            .enumerate()
            .filter(|(_, c)| {
                c.model == ModelKind::Linear
                    && results.comparison(&c.vehicle, &c.road).is_some_and(|t| {
                        t.rows
                            .iter()
                            .any(|r| r.reported.as_ref().is_some_and(|x| x.linear.is_some()))
                    })
            })
            .filter_map(|(i, _)| {
                study
                    .peaks_at_omega(i, STATED_OMEGA)
                    .map(|r| r.map(|p| (i, p)))
            })
            .collect::<Result<Vec<_>, qcar::Error>>()?;
        Ok(Self {
            spec,
            study,
            results,
            refinements,
            at_stated_speed,
            flagged,
        })
    }

    /// Write the report, tables, figures and time series into the folder `out` (made if
    /// missing). Every file is written first beside its target and all are moved into
    /// place together at the end ([`io::Staged`]), so a failure on the way (a full disk)
    /// leaves the folder as it was, never half old and half new; other files in it are
    /// left alone.
    pub fn write(&self, out: &Path) -> Result<Written, StudyError> {
        let figures = crate::figures::render(&self.results, &self.flagged)?;
        let mut staged = io::Staged::default();
        let files = write_outputs(
            &mut staged,
            out,
            &self.spec,
            &self.results,
            &self.refinements,
            &figures,
        )?;
        let html = report::html(&Report {
            spec: &self.spec,
            study: &self.study,
            results: &self.results,
            refinements: &self.refinements,
            at_stated_speed: &self.at_stated_speed,
            figures: &figures,
            files: &files,
            flag: FLAG,
        });
        let path = out.join("report.html");
        staged.write(&path, |w| w.write_all(html.as_bytes()))?;
        staged.commit()?;
        Ok(Written {
            report: path,
            files,
        })
    }
}

/// Write the tables, figures and time series into `out`; returns the files written,
/// relative to `out`, with what each holds.
fn write_outputs(
    staged: &mut io::Staged,
    out: &Path,
    spec: &StudySpec,
    r: &StudyResults,
    refinements: &[(usize, Vec<Refinement>)],
    figures: &[RenderedFigure],
) -> Result<Vec<(String, String)>, StudyError> {
    let mut files = Vec::new();
    let mut put =
        |name: String, what: &str, fill: &dyn Fn(&mut dyn Write) -> std::io::Result<()>| {
            let path = out.join(&name);
            staged.write(&path, |w| fill(w))?;
            files.push((name, what.to_string()));
            Ok::<(), StudyError>(())
        };
    put(
        "comparison.csv".into(),
        "the peak tables, linear against non-linear, with the study's values",
        &|w| write_comparison_csv(r, w),
    )?;
    put(
        "accuracy.csv".into(),
        "every peak by the method under study and by the reference",
        &|w| write_accuracy_csv(r, w),
    )?;
    let refined: Vec<_> = refinements
        .iter()
        .filter_map(|(i, steps)| {
            let c = r.cases.get(*i)?;
            Some(serde_json::json!({
                "case": c.id(),
                "reference": c.peaks,
                "steps": steps,
            }))
        })
        .collect();
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "spec": spec,
        "results": r,
        "refinements": refined,
    }))?;
    put(
        "study.json".into(),
        "everything above as JSON, with the study file that was run",
        &|w| w.write_all(json.as_bytes()),
    )?;
    for f in figures {
        put(format!("figures/{}.svg", f.name), &f.title, &|w| {
            w.write_all(f.svg.as_bytes())
        })?;
        put(format!("figures/{}.png", f.name), &f.title, &|w| {
            w.write_all(&f.png)
        })?;
    }
    for c in &r.cases {
        put(
            format!("series/{}.csv", c.id()),
            &format!("every signal of {}, {}", case_name(c), r.method),
            &|mut w| io::write_csv(&c.response, &mut w),
        )?;
    }
    Ok(files)
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

fn write_comparison_csv(r: &StudyResults, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        w,
        "vehicle,road,quantity,unit,linear,nonlinear,change_percent,change_direction,\
         reference_linear,reference_nonlinear,study_linear,study_nonlinear,\
         study_stated_change_percent,study_stated_direction,study_implied_change_percent,\
         study_implied_direction"
    )?;
    for c in &r.comparisons {
        for row in &c.rows {
            let rep = row.reported.as_ref();
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                c.vehicle.name,
                c.road.name,
                row.signal.name(),
                row.unit,
                row.linear,
                row.nonlinear,
                opt(row.change.percent),
                row.change.direction.name(),
                row.reference_linear,
                row.reference_nonlinear,
                opt(rep.and_then(|r| r.linear)),
                opt(rep.and_then(|r| r.nonlinear)),
                opt(rep.and_then(|r| r.stated_change_percent)),
                rep.and_then(|r| r.stated_direction)
                    .map(|d| d.name())
                    .unwrap_or(""),
                opt(row.reported_change.and_then(|c| c.percent)),
                row.reported_change
                    .map(|c| c.direction.name())
                    .unwrap_or(""),
            )?;
        }
    }
    Ok(())
}

fn write_accuracy_csv(r: &StudyResults, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        w,
        "vehicle,road,model,quantity,unit,peak,peak_time,reference_peak,reference_peak_time,\
         relative_difference,history_difference,exact_peak"
    )?;
    for c in &r.cases {
        for p in &c.peaks {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                c.vehicle,
                c.road,
                c.model.name(),
                p.signal.name(),
                p.unit,
                p.fixed,
                p.fixed_time,
                p.reference,
                p.reference_time,
                p.relative_difference,
                p.history_difference,
                opt(p.exact),
            )?;
        }
    }
    Ok(())
}

//! Running a plan: chunks of cases on every core, rows in case order, resumable.

use super::Plan;
use crate::batch::{Batch, Metric, Metrics};
use crate::error::Error;
use crate::model::Model;
use crate::simulation::{Method, Simulation};
use crate::solver::Dopri5;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::BufRead;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Options of [`run`].
#[derive(Debug, Default)]
pub struct RunOptions {
    /// Cases per chunk: rows are handed over, and cancellation checked, once per chunk.
    /// Default (0): 4096 per worker thread.
    pub chunk: usize,
    /// Set from another thread (a Ctrl-C handler) to stop after the current chunk.
    /// Default: a fresh flag, never set.
    pub cancel: Arc<AtomicBool>,
    /// Instruction set for the batch engine; `None` (default) picks the best.
    pub isa: Option<crate::batch::Isa>,
}

/// How far a run got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Cases done, counting those done before a resume.
    pub done: usize,
    /// Cases in the design.
    pub total: usize,
    /// Cases that failed (diverged).
    pub failed: usize,
    /// The run was cancelled before the end.
    pub cancelled: bool,
}

/// Cases handed to one batch call inside a chunk.
const SLICE: usize = 512;

/// Run cases `start..` of `plan`, calling `sink(rows, progress)` after each chunk with
/// that chunk's CSV rows (newline-terminated, in case order). Stops early, between
/// chunks, when `opts.cancel` is set or `sink` fails.
pub fn run(
    plan: &Plan,
    start: usize,
    opts: &RunOptions,
    mut sink: impl FnMut(&str, &Progress) -> Result<(), Error>,
) -> Result<Progress, Error> {
    let batch = Batch::new(crate::batch::BatchSpec {
        isa: opts.isa,
        ..plan.spec
    })?;
    let total = plan.design.len();
    let chunk = if opts.chunk == 0 {
        4096 * rayon::current_num_threads().max(1)
    } else {
        opts.chunk
    };
    let mut progress = Progress {
        done: start.min(total),
        total,
        failed: 0,
        cancelled: false,
    };
    let mut lo = progress.done;
    while lo < total {
        if opts.cancel.load(Ordering::Relaxed) {
            progress.cancelled = true;
            break;
        }
        let hi = (lo + chunk).min(total);
        let slices: Vec<(String, usize)> = (lo..hi)
            .step_by(SLICE)
            .collect::<Vec<_>>()
            .into_par_iter()
            .map(|a| rows(plan, &batch, a, (a + SLICE).min(hi)))
            .collect::<Result<_, Error>>()?;
        let mut text = String::with_capacity(slices.iter().map(|s| s.0.len()).sum());
        for (s, failed) in &slices {
            text.push_str(s);
            progress.failed += failed;
        }
        progress.done = hi;
        sink(&text, &progress)?;
        lo = hi;
    }
    Ok(progress)
}

/// The rows of cases `a..b`, and how many failed.
fn rows(plan: &Plan, batch: &Batch, a: usize, b: usize) -> Result<(String, usize), Error> {
    let mut values = Vec::new();
    let mut cases = Vec::with_capacity(b - a);
    let mut params = Vec::with_capacity(b - a);
    for i in a..b {
        cases.push(plan.case(i, &mut values)?);
        params.push(values.clone());
    }
    let results = batch.run(&cases);
    let mut out = String::with_capacity((b - a) * 24 * (1 + plan.metrics.len()));
    let mut failed = 0;
    for (k, (r, vals)) in results.iter().zip(&params).enumerate() {
        let _ = write!(out, "{}", a + k);
        for v in vals {
            let _ = write!(out, ",{v}");
        }
        match r {
            Ok(m) => {
                for &metric in &plan.metrics {
                    let _ = write!(out, ",{}", m.get(metric));
                }
                out.push_str(",ok\n");
            }
            Err(e) => {
                failed += 1;
                for _ in &plan.metrics {
                    out.push(',');
                }
                let t = match e {
                    crate::solver::SolveError::Diverged { t, .. } => *t,
                    _ => f64::NAN,
                };
                let _ = writeln!(out, ",diverged at t = {t} s");
            }
        }
    }
    Ok((out, failed))
}

/// Where to resume an interrupted sweep written to `path`: checks that the file starts
/// with `header` and that its rows are cases `0, 1, 2, ...`, drops a last row cut off
/// mid-line, and returns the number of complete rows and the byte length to keep.
pub fn resume_point(path: &Path, header: &str) -> Result<(usize, u64), Error> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut reader = std::io::BufReader::new(file);
    let mut line = String::new();
    let mut kept: u64 = 0;
    let mut rows = 0usize;
    let mut first = true;
    loop {
        line.clear();
        let n = reader.read_line(&mut line).map_err(io)?;
        if n == 0 || !line.ends_with('\n') {
            break; // end, or a row cut off by the interruption
        }
        if first {
            if line != header {
                return Err(crate::error::invalid(
                    "--resume",
                    path.display(),
                    format!(
                        "a file written by the same sweep (its header differs: expected {:?})",
                        header.trim_end()
                    ),
                ));
            }
            first = false;
        } else {
            let id = line.split(',').next().unwrap_or("");
            if id != rows.to_string() {
                return Err(crate::error::invalid(
                    "--resume",
                    path.display(),
                    format!(
                        "rows numbered 0, 1, 2, ... (row {} holds case {id:?})",
                        rows + 1
                    ),
                ));
            }
            rows += 1;
        }
        kept += n as u64;
    }
    if first {
        // Not even a complete header: start again.
        return Ok((0, 0));
    }
    Ok((rows, kept))
}

/// The result of an accuracy check.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Cases re-run.
    pub cases: usize,
    /// Worst relative difference between the sweep's value and DOPRI5's.
    pub worst: f64,
    /// Where it occurred: case, metric, sweep value, DOPRI5 value.
    pub at: Option<(usize, Metric, f64, f64)>,
    /// Cases whose DOPRI5 run or sweep run failed.
    pub failed: usize,
}

/// Re-run `sample` cases of `plan` (evenly spread over the design) with DOPRI5 at tight
/// tolerances and compare the metrics with the sweep's. Relative differences are taken
/// against the larger of the DOPRI5 value and 1e-9 of the largest value of that metric in
/// the sample, so metrics that are zero by symmetry do not dominate.
pub fn check(plan: &Plan, sample: usize, isa: Option<crate::batch::Isa>) -> Result<Check, Error> {
    let n = plan.design.len();
    let sample = sample.min(n).max(1);
    let ids: Vec<usize> = (0..sample).map(|j| j * n / sample).collect();
    let mut values = Vec::new();
    let cases = ids
        .iter()
        .map(|&i| plan.case(i, &mut values))
        .collect::<Result<Vec<_>, _>>()?;
    let batch = Batch::new(crate::batch::BatchSpec { isa, ..plan.spec })?;
    let fast = batch.run(&cases);
    let reference: Vec<Option<Metrics>> = cases
        .par_iter()
        .map(|c| {
            let sim = Simulation {
                model: Model {
                    car: c.car,
                    kind: plan.spec.kind,
                    form: plan.spec.form,
                    tyre: crate::model::TyreContact::Bilateral,
                },
                road: c.road.clone(),
                road_description: String::new(),
                method: Method::Dopri5(Dopri5 {
                    rtol: 1e-10,
                    atol: 1e-12,
                    ..Dopri5::default()
                }),
                duration: plan.spec.duration,
                output_step: plan.spec.step,
            };
            sim.run()
                .ok()
                .and_then(|r| Metrics::of_response_weighted(&r, plan.spec.weighted).ok())
        })
        .collect();
    let mut out = Check {
        cases: sample,
        worst: 0.0,
        at: None,
        failed: 0,
    };
    for &m in &plan.metrics {
        let scale = reference
            .iter()
            .flatten()
            .map(|r| r.get(m).abs())
            .fold(0.0, f64::max);
        for (k, (f, r)) in fast.iter().zip(&reference).enumerate() {
            let (Ok(f), Some(r)) = (f, r) else {
                if m == plan.metrics[0] {
                    out.failed += 1;
                }
                continue;
            };
            let (a, b) = (f.get(m), r.get(m));
            let rel = (a - b).abs() / b.abs().max(1e-9 * scale).max(f64::MIN_POSITIVE);
            if rel > out.worst {
                out.worst = rel;
                out.at = Some((ids[k], m, a, b));
            }
        }
    }
    Ok(out)
}

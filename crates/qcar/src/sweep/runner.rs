//! Running a plan: chunks of cases on every core, rows in case order, resumable.

use super::output::{format_rows, Outcome, Rows};
use super::Plan;
use crate::batch::{Batch, Metric, Metrics};
use crate::error::Error;
use crate::model::Model;
use crate::simulation::{Method, Simulation};
use crate::solver::Dopri5;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Options of [`run`].
#[derive(Debug, Default)]
pub struct RunOptions {
    /// Cases per chunk: rows are handed over, and cancellation checked, once per chunk.
    /// Default (0): 4096 per worker thread.
    pub chunk: usize,
    /// Set from another thread (a Ctrl-C handler) to stop: the chunk being written and
    /// the one being computed meanwhile are finished and handed to the sink, and no other
    /// chunk is started. Default: a fresh flag, never set.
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
/// that chunk's rows (in case order). Stops early, between chunks, when `opts.cancel` is
/// set (see [`RunOptions::cancel`]) or `sink` fails.
///
/// The sink of one chunk runs while the next chunk is computed, as one more task in the
/// same worker pool: writing the rows (formatting them, for CSV) then keeps no core
/// waiting, and the run uses no thread beyond the pool's.
pub fn run_rows(
    plan: &Plan,
    start: usize,
    opts: &RunOptions,
    mut sink: impl FnMut(&Rows, &Progress) -> Result<(), Error> + Send,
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
    // The computed chunk not yet handed to the sink, with the progress it brings.
    let mut pending: Option<(Rows, Progress)> = None;
    let mut lo = progress.done;
    loop {
        let next = if lo >= total {
            None
        } else if opts.cancel.load(Ordering::Relaxed) {
            progress.cancelled = true;
            None
        } else {
            Some((lo, (lo + chunk).min(total)))
        };
        if pending.is_none() && next.is_none() {
            break;
        }
        let (sunk, computed) = rayon::join(
            || match &pending {
                Some((rows, p)) => sink(rows, p),
                None => Ok(()),
            },
            || {
                next.map(|(a, b)| chunk_rows(plan, &batch, a, b))
                    .transpose()
            },
        );
        sunk?;
        pending = match (computed?, next) {
            (Some(rows), Some((_, hi))) => {
                progress.failed += rows.failed();
                progress.done = hi;
                lo = hi;
                Some((rows, progress))
            }
            _ => None,
        };
    }
    Ok(progress)
}

/// The rows of cases `a..b`, computed in slices on every worker.
fn chunk_rows(plan: &Plan, batch: &Batch, a: usize, b: usize) -> Result<Rows, Error> {
    let slices: Vec<Rows> = (a..b)
        .step_by(SLICE)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|lo| rows(plan, batch, lo, (lo + SLICE).min(b)))
        .collect::<Result<_, Error>>()?;
    let mut all = Rows::new(a, plan.design.params().len());
    for s in &slices {
        all.append(s);
    }
    Ok(all)
}

/// [`run_rows`] with each chunk's rows as CSV text (newline-terminated lines, as
/// [`Plan::header`] heads them).
pub fn run(
    plan: &Plan,
    start: usize,
    opts: &RunOptions,
    mut sink: impl FnMut(&str, &Progress) -> Result<(), Error> + Send,
) -> Result<Progress, Error> {
    let mut text = String::new();
    run_rows(plan, start, opts, |rows, p| {
        text.clear();
        format_rows(rows, &plan.metrics, &mut text);
        sink(&text, p)
    })
}

/// The rows of cases `a..b`.
fn rows(plan: &Plan, batch: &Batch, a: usize, b: usize) -> Result<Rows, Error> {
    let mut values = Vec::new();
    let mut cases = Vec::with_capacity(b - a);
    let mut out = Rows::new(a, plan.design.params().len());
    let mut params = Vec::with_capacity((b - a) * plan.design.params().len());
    for i in a..b {
        cases.push(plan.case(i, &mut values)?);
        params.extend_from_slice(&values);
    }
    let n = plan.design.params().len();
    for (k, r) in batch.run(&cases).into_iter().enumerate() {
        let outcome = match r {
            Ok(m) => Outcome::Done(m),
            Err(crate::solver::SolveError::Diverged { t, .. }) => Outcome::Diverged { t },
            Err(_) => Outcome::Diverged { t: f64::NAN },
        };
        out.push(&params[k * n..(k + 1) * n], outcome);
    }
    Ok(out)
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
                    tyre: plan.spec.tyre,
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

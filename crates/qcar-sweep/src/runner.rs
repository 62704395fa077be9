//! Running a plan: chunks of cases on every core, rows in case order, resumable.

use crate::output::{format_rows, Outcome, Rows};
use crate::plan::Plan;
use crate::value::Value;
use qcar::error::{invalid, Error};
use qcar::model::Model;
use qcar::simulation::{Method, Simulation};
use qcar::solver::Dopri5;
use qcar_batch::{Batch, Metric, Metrics};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Options of [`run`].
#[derive(Debug, Default)]
pub struct RunOptions {
    /// Cases per chunk: rows are handed over once per chunk (cancellation is checked
    /// before each slice of a chunk).
    /// Default (0): [`CHUNK_PER_THREAD`] per worker thread.
    pub chunk: usize,
    /// Set from another thread (a Ctrl-C handler) to stop: the chunk being written is
    /// finished, the one being computed meanwhile is dropped within a slice of 512 cases
    /// (a resumed run computes it again), and no other is started. Default: a fresh
    /// flag, never set.
    pub cancel: Arc<AtomicBool>,
    /// Instruction set for the batch engine; `None` (default) picks the best.
    pub isa: Option<qcar_batch::Isa>,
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

/// Cases handed to one batch call inside a chunk: the unit of work a worker takes, and
/// of the wait at a chunk's end (a slice of the linear car takes about 2 ms).
pub const SLICE: usize = 512;

/// Default cases per chunk and worker thread (up to 16 threads). At the end of each
/// chunk a worker may wait for another's last slice; with 32 slices a worker, that wait
/// is a few per cent of the chunk (a quarter as many gave two cores a tenth fewer cases/s).
/// Rows take about 0.1 kB each in memory and 0.3 kB as CSV text; one chunk is written
/// while the next is computed, so some 15 MB per worker are held.
pub const CHUNK_PER_THREAD: usize = 16384;

/// Run cases `start..` of `plan`, calling `sink(rows, progress)` after each chunk with
/// that chunk's rows (in case order). Stops early, between chunks, when `opts.cancel` is
/// set (see [`RunOptions::cancel`]) or `sink` fails.
///
/// The sink of one chunk runs while the next chunk is computed, as one more task in the
/// same worker pool: writing the rows (formatting them, for CSV) then keeps no core
/// waiting, and the run uses no thread beyond the pool's. The sink therefore runs on a
/// worker thread of the current pool (hence `Send`), and must not wait for other work
/// on that pool.
pub fn run_rows(
    plan: &Plan,
    start: usize,
    opts: &RunOptions,
    mut sink: impl FnMut(&Rows, &Progress) -> Result<(), Error> + Send,
) -> Result<Progress, Error> {
    let batch = Batch::new(qcar_batch::BatchSpec {
        isa: opts.isa,
        ..plan.spec
    })?;
    let total = plan.design.len();
    let chunk = if opts.chunk == 0 {
        CHUNK_PER_THREAD * rayon::current_num_threads().clamp(1, MAX_CHUNK_THREADS)
    } else {
        opts.chunk
    };
    let mut progress = Progress {
        done: start.min(total),
        total,
        failed: 0,
        cancelled: false,
    };
    // Set when the sink fails, so that the chunk computed meanwhile stops early.
    let failed = AtomicBool::new(false);
    let stop = || opts.cancel.load(Ordering::Relaxed) || failed.load(Ordering::Relaxed);
    // The computed chunk not yet handed to the sink, with the progress it brings.
    let mut pending: Option<(Rows, Progress)> = None;
    let mut lo = progress.done;
    loop {
        let next = (lo < total && !stop()).then(|| (lo, (lo + chunk).min(total)));
        if pending.is_none() && next.is_none() {
            break;
        }
        let (sunk, computed) = rayon::join(
            || match &pending {
                Some((rows, p)) => {
                    sink(rows, p).inspect_err(|_| failed.store(true, Ordering::Relaxed))
                }
                None => Ok(()),
            },
            || match next {
                Some((a, b)) => chunk_rows(plan, &batch, a, b, &stop),
                None => Ok(None),
            },
        );
        sunk?;
        // Cancelled meanwhile: the chunk just computed (perhaps in part) is dropped, for
        // a resumed run to compute again, and nothing more is started.
        if opts.cancel.load(Ordering::Relaxed) {
            break;
        }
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
    progress.cancelled = progress.done < total && opts.cancel.load(Ordering::Relaxed);
    Ok(progress)
}

/// Most worker threads the default chunk grows with (its rows stay within some 200 MB).
const MAX_CHUNK_THREADS: usize = 16;

/// The rows of cases `a..b`, computed in slices on every worker, each slice filling its
/// part of the chunk's rows in place; `None` if `stop()` turned true before the last
/// slice started.
fn chunk_rows(
    plan: &Plan,
    batch: &Batch,
    a: usize,
    b: usize,
    stop: &(impl Fn() -> bool + Sync),
) -> Result<Option<Rows>, Error> {
    let mut all = Rows::placeholders(a, plan.design.params().len(), b - a);
    let done = all
        .slices_mut(SLICE)
        .into_par_iter()
        // Every slice a task of its own: rayon otherwise splits the list only a few
        // times, and a worker could wait at the chunk's end for another's run of slices.
        .with_max_len(1)
        .map(|(lo, values, outcomes)| match stop() {
            true => Ok(false),
            false => fill(plan, batch, lo, values, outcomes).map(|()| true),
        })
        .collect::<Result<Vec<bool>, Error>>()?;
    Ok(done.iter().all(|&d| d).then_some(all))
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

/// Cases `a..a + outcomes.len()`: their parameter values (`values`, as many per case as
/// the design has parameters) and outcomes.
fn fill(
    plan: &Plan,
    batch: &Batch,
    a: usize,
    values: &mut [Value],
    outcomes: &mut [Outcome],
) -> Result<(), Error> {
    let n = plan.design.params().len();
    let mut case_values = Vec::with_capacity(n);
    let mut cases = Vec::with_capacity(outcomes.len());
    for (k, i) in (a..a + outcomes.len()).enumerate() {
        cases.push(plan.case(i, &mut case_values)?);
        values[k * n..(k + 1) * n].copy_from_slice(&case_values);
    }
    for (slot, r) in outcomes.iter_mut().zip(batch.run(&cases)) {
        *slot = match r {
            Ok(m) => Outcome::Done(m),
            Err(qcar::solver::SolveError::Diverged { t, .. }) => Outcome::Diverged { t },
            Err(_) => Outcome::Diverged { t: f64::NAN },
        };
    }
    Ok(())
}

/// Most cases [`check`] re-runs: some 20 s of DOPRI5 on a core for the linear car, and
/// every case and its metrics held at once.
pub const MAX_CHECKED: usize = 100_000;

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
///
/// `sample` is at most [`MAX_CHECKED`] (an [`Error::Invalid`] of field `check`
/// otherwise): the cases checked are held in memory together.
pub fn check(plan: &Plan, sample: usize, isa: Option<qcar_batch::Isa>) -> Result<Check, Error> {
    if sample > MAX_CHECKED {
        return Err(invalid(
            "check",
            sample,
            format!("at most {MAX_CHECKED} cases (they are re-run and held in memory together)"),
        ));
    }
    let n = plan.design.len();
    let sample = sample.min(n).max(1);
    let ids: Vec<usize> = (0..sample).map(|j| j * n / sample).collect();
    let mut values = Vec::new();
    let cases = ids
        .iter()
        .map(|&i| plan.case(i, &mut values))
        .collect::<Result<Vec<_>, _>>()?;
    let batch = Batch::new(qcar_batch::BatchSpec { isa, ..plan.spec })?;
    let fast = batch.run(&cases);
    let reference: Vec<Option<Metrics>> = cases
        .par_iter()
        // A task per case: DOPRI5's cost differs from case to case.
        .with_max_len(1)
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
            let ran = match &c.strut {
                None => sim.run(),
                Some(strut) => qcar::simulation::Setup {
                    simulation: sim,
                    strut: Some(qcar::strut::Strut::clone(strut)),
                }
                .run(),
            };
            ran.ok()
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

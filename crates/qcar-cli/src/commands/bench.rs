//! `qcar bench-batch` (hidden): batch engine throughput for the comparison script
//! `bench/compare.py`; prints one JSON object.

use super::vehicle::{ModelArg, TyreArg};
use clap::ValueEnum;
use qcar::model::{preset, ModelKind, QuarterCar, TyreContact};
use qcar::road::{BuiltRoad, Sine};
use qcar_batch::yardstick::Yardstick;
use qcar_batch::{Batch, BatchMethod, BatchSpec, Case, Isa};
use rayon::prelude::*;
use std::time::Instant;

/// Arguments of `qcar bench-batch`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Number of cases.
    #[arg(long, default_value_t = 200_000)]
    cases: usize,
    /// Preset (car, bus, car-nl, bus-nl).
    #[arg(long, default_value = "car")]
    preset: String,
    /// linear or nonlinear.
    #[arg(long, value_enum, default_value = "linear")]
    model: ModelArg,
    /// rk4 or exact.
    #[arg(long, value_enum, default_value = "rk4")]
    method: MethodArg,
    /// Tyre contact: bilateral or unilateral (RK4 only).
    #[arg(long, value_enum, default_value = "bilateral")]
    tyre: TyreArg,
    /// Instruction set (default: the best available).
    #[arg(long)]
    isa: Option<String>,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Repetitions; the fastest is reported.
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Metrics computed: `all` 13, or `unweighted`: all but the Wk-weighted a_w and VDV
    /// (peaks, r.m.s. values, wheel load, lift-off), whose filter is then not run.
    #[arg(long, value_enum, default_value = "all")]
    metrics: MetricsArg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MethodArg {
    Rk4,
    Exact,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MetricsArg {
    All,
    Unweighted,
}

pub fn main(a: Args) -> anyhow::Result<()> {
    let car = preset(&a.preset)?.car;
    let kind = ModelKind::from(a.model);
    let method = match a.method {
        MethodArg::Rk4 => BatchMethod::Rk4,
        MethodArg::Exact => BatchMethod::Exact,
    };
    let tyre = TyreContact::from(a.tyre);
    let isa =
        match &a.isa {
            Some(n) => Some(Isa::from_name(n).filter(|i| i.available()).ok_or_else(|| {
                qcar::error::invalid("--isa", n, Isa::supported_names().join(", "))
            })?),
            None => None,
        };
    let weighted = a.metrics == MetricsArg::All;
    if a.threads == 0 || a.cases == 0 {
        return Err(qcar::error::invalid("--threads/--cases", 0, "at least 1").into());
    }
    let batch = Batch::new(BatchSpec {
        kind,
        method,
        isa,
        weighted,
        tyre,
        ..BatchSpec::default()
    })?;
    // The study's 5 s sine case at h = 0.005 s, stiffness and damping spread by +-20 %.
    let cases: Vec<Case> = (0..a.cases)
        .map(|i| {
            let f = 0.8 + 0.4 * i as f64 / a.cases as f64;
            Case {
                car: QuarterCar {
                    k1: car.k1 * f,
                    c1: car.c1 * (2.0 - f),
                    ..car
                },
                road: BuiltRoad::Sine(Sine {
                    amplitude: 0.15,
                    omega: 30.0,
                }),
                strut: None,
            }
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()?;
    // The yardstick (the plain lock-step loop, `qcar_batch::yardstick`) does the same
    // work where it can: RK4's unweighted metrics of the bilateral tyre.
    // It is compiled for the instruction set the engine's kernel uses.
    let yardstick = (!weighted && tyre == TyreContact::Bilateral).then(|| Yardstick {
        kind,
        step: BatchSpec::default().step,
        duration: BatchSpec::default().duration,
        isa: Some(batch.kernel_isa()),
    });
    let cars: Vec<QuarterCar> = cases.iter().map(|c| c.car).collect();
    let road = Sine {
        amplitude: 0.15,
        omega: 30.0,
    };
    let mut times = Vec::with_capacity(a.repeat.max(1));
    let mut yard_times = Vec::with_capacity(a.repeat.max(1));
    let mut peak = 0.0f64;
    for _ in 0..a.repeat.max(1) {
        let t0 = Instant::now();
        let p = pool.install(|| {
            cases
                // In batch calls of the size a sweep makes.
                .par_chunks(qcar_sweep::SLICE)
                // Every call a task of its own, so that no worker waits at the end for
                // another's run of calls (rayon otherwise splits the range only a few times).
                .with_max_len(1)
                .map(|c| {
                    batch
                        .run(c)
                        .iter()
                        .flatten()
                        .map(|m| m.peak_a1)
                        .fold(0.0f64, f64::max)
                })
                .reduce(|| 0.0, f64::max)
        });
        times.push(t0.elapsed().as_secs_f64());
        peak = peak.max(p);
        // Alternating with the engine, so that both see the same interference.
        if let Some(y) = &yardstick {
            let t0 = Instant::now();
            pool.install(|| {
                cars.par_chunks(qcar_sweep::SLICE)
                    .with_max_len(1)
                    .try_for_each(|c| y.run(c, &road).map(|_| ()))
            })?;
            yard_times.push(t0.elapsed().as_secs_f64());
        }
    }
    yard_times.sort_by(f64::total_cmp);
    let yard_rate = yard_times.first().map(|t| a.cases as f64 / t);
    // The fastest repetition is the machine's speed with the least interference from
    // other work; the median says how typical that is on a shared machine.
    // `times` is not empty: at least one repetition runs.
    times.sort_by(f64::total_cmp);
    let best = times[0];
    let median = times[times.len() / 2];
    let rate = a.cases as f64 / best;
    let json_number = |v: Option<f64>| v.map_or("null".to_string(), |v| v.to_string());
    println!(
        "{{\"cpu\": {:?}, \"cases\": {}, \"seconds\": {best}, \"cases_per_s\": {}, \"median_cases_per_s\": {}, \"yardstick_cases_per_s\": {}, \"ratio_to_yardstick\": {}, \"repeat\": {}, \"isa\": \"{}\", \"threads\": {}, \"model\": \"{}\", \"method\": \"{}\", \"tyre\": \"{}\", \"metrics\": \"{}\", \"peak_a1\": {peak}}}",
        cpu_model(),
        a.cases,
        rate,
        a.cases as f64 / median,
        json_number(yard_rate),
        json_number(yard_rate.map(|y| rate / y)),
        times.len(),
        batch.kernel_isa().name(),
        a.threads,
        kind.name(),
        method.name(),
        tyre.name(),
        if weighted { "all" } else { "unweighted" }
    );
    Ok(())
}

/// The CPU's model name, as the kernel reports it (`unknown` where it does not).
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, name)| name.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

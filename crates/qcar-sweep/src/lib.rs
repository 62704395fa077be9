//! Design studies: run a quarter car over many parameter combinations through the batch
//! engine and stream one row of metrics per case.
//!
//! A [`Plan`] is a base scenario (the car, road, step and horizon every case starts
//! from), a [`Design`] (a full grid, a list, or a Latin-hypercube / random sample of
//! ranges) over named [`Param`]s, and the [`qcar_batch::Metric`]s to report. Everything is checked
//! when the plan is made, before any case runs. [`run`] then computes the cases in
//! chunks, on every core, and hands each chunk's rows, in case order, to a sink: memory
//! stays bounded whatever the number of cases.
//!
//! ```
//! use qcar_sweep::{Plan, SweepFile};
//!
//! let file = SweepFile::from_toml(r#"
//!     metrics = ["aw", "rms_tyre_load"]
//!     [base.vehicle]
//!     preset = "car"
//!     [grid]
//!     c1 = [1000.0, 2000.0]
//!     "road.omega" = { from = 10.0, to = 30.0, steps = 3 }
//! "#, "example")?;
//! let plan = file.to_plan()?;
//! assert_eq!(plan.design.len(), 6);
//! let mut csv = plan.header();
//! qcar_sweep::run(&plan, 0, &Default::default(), |rows, _| { csv.push_str(rows); Ok(()) })?;
//! assert_eq!(csv.lines().count(), 7);
//! # Ok::<(), qcar::Error>(())
//! ```

mod cache;
mod chacha;
mod check;
pub mod design;
mod file;
pub mod fingerprint;
pub mod output;
pub mod param;
pub mod pareto;
mod plan;
pub mod road;
mod runner;
pub mod strut;
mod text;
pub mod tradeoff;
pub mod value;

pub use cache::RoadCache;
pub use design::{linspace, Axis, Design, Sampling};
pub use file::SweepFile;
pub use fingerprint::Fingerprint;
pub use output::{resume_point, Format, Outcome, Rows, Writer};
pub use param::Param;
pub use plan::{parse_metrics, Plan};
pub use runner::{
    check, run, run_rows, Check, Progress, RunOptions, CHUNK_PER_THREAD, MAX_CHECKED, SLICE,
};
pub use tradeoff::{trade_off, FrontCase, TradeOff};
pub use value::Value;

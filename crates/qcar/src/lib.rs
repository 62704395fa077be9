//! # qcar: quarter-car suspension ride dynamics
//!
//! qcar simulates passive 2-DOF quarter-car suspensions, linear or with polynomial spring,
//! damper and tyre, over road inputs, and returns every response signal with its unit.
//! This crate is the core every front end builds on; the other crates of the workspace
//! depend on it, never the reverse:
//!
//! - `qcar-batch`: many cases in lock-step in SIMD registers, with in-loop metrics;
//! - `qcar-sweep`: design studies on the batch engine, streamed to CSV or Parquet;
//! - `qcar-present`: figures, text tables and figure recipes;
//! - `qcar-study`: the reference study, its report and figures;
//! - `qcar-cli`: the `qcar` program.
//!
//! Here data flows one way, one module per stage:
//!
//! 1. [`scenario`]: what a user writes (TOML, or overrides from a front end), validated
//!    once into a [`Simulation`]: a [`model::Model`] (parameters and force laws,
//!    [`model`]), a road ([`road`]), a solver choice and a horizon;
//! 2. [`problem`]: the model driven by the road as an initial-value problem;
//! 3. [`solver`]: generic ODE methods (RK4, DOPRI5) that know nothing of vehicles;
//! 4. [`response`]: named signals with units on a time grid, and their summaries;
//! 5. analysis, functions of a response: [`metrics`] (ISO 2631-1 comfort, road holding,
//!    working space); and of the linear model: [`modal`], [`frf`];
//! 6. [`io`]: CSV and JSON, written without ever destroying what is there.
//!
//! [`strut`] holds the real suspension elements (tables, digressive dampers, end stops,
//! friction, springs about their free length) as a force law of their own, which a
//! [`simulation::Setup`] runs; [`fit`] fits force laws to measured data.
//!
//! [`linear`] holds the exact solution of the linear model, the oracle for the solvers,
//! and [`propagator`] its exact discrete-time propagator. [`spectrum`] estimates power
//! spectral densities (for ISO 8608 roads). [`simd`] holds the lanes of `f64` that single
//! runs and the batch engine share, and [`error`] the typed errors, which name fields as
//! a scenario file does and leave each front end to word them.
//!
//! ```
//! use qcar::scenario::Scenario;
//! use qcar::response::Signal;
//!
//! // The study's car on its sine road: RK4 at 0.005 s for 5 s.
//! let scenario = Scenario::from_toml(r#"
//!     [vehicle]
//!     preset = "car"
//!     [road]
//!     type = "sine"
//!     amplitude = 0.15
//!     omega = 30.0
//! "#, "example")?;
//! let response = scenario.to_simulation()?.run()?;
//! let peak = response.summary(Signal::SprungAcceleration);
//! assert!(peak.peak > 10.0 && peak.peak < 40.0);
//! # Ok::<(), qcar::Error>(())
//! ```

#![warn(missing_docs)]

pub mod error;
pub mod fit;
pub mod frf;
pub mod input;
mod interp;
pub mod io;
pub mod linear;
pub mod metrics;
pub mod modal;
pub mod model;
pub mod problem;
pub mod propagator;
pub mod response;
pub mod road;
pub mod scenario;
pub mod simd;
pub mod simulation;
pub mod solver;
pub mod spectrum;
pub mod strut;

pub use error::Error;
pub use response::{Response, Signal};
pub use scenario::{Overrides, Scenario};
pub use simulation::{Method, Simulation};

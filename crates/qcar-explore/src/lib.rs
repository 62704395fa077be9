//! # qcar-explore: the interactive suspension explorer
//!
//! A local web server that serves one page, a suspension explorer, and the JSON API the
//! page calls on every change: the vehicle (preset, every parameter, linear or
//! non-linear, form, tyre contact), the road (every kind of the library's registry with
//! its fields) and the solver go in as a scenario; the time histories, the ride metrics,
//! the modes and the frequency response come back, computed by the `qcar` library as
//! `qcar run`, `qcar modes` and `qcar frf` compute them.
//!
//! - [`api`]: the requests and answers, as functions of JSON text (no HTTP);
//! - [`server`]: the HTTP server ([`serve`]), its routes, limits and worker threads;
//! - the page's files (HTML, JavaScript, CSS and the vendored uPlot) are compiled into
//!   the binary from the crate's `assets/` folder: nothing is loaded from the network.
//!
//! ```no_run
//! use qcar_explore::{serve, ExploreOptions};
//!
//! let server = serve(&ExploreOptions::default())?;
//! println!("explorer at {}", server.url());
//! server.run()?; // answers requests until the process ends
//! # Ok::<(), qcar_explore::ServeError>(())
//! ```

#![warn(missing_docs)]

pub mod api;
mod assets;
pub mod server;

pub use server::{open_browser, serve, ExploreOptions, Running, ServeError, Server};

//! Ride analysis of a [`crate::Response`]: comfort to ISO 2631-1, road holding and
//! suspension working space.
//!
//! Every metric is a function of a response returning a serialisable result whose fields
//! carry their units in their docs; [`analyse`] computes them all.
//!
//! ```
//! use qcar::metrics::{analyse, MetricsOptions};
//! use qcar::Scenario;
//!
//! let s = Scenario::from_toml(
//!     "duration = 20.0\n[road]\ntype = \"sine\"\namplitude = 0.01\nomega = 10.0",
//!     "example",
//! )?;
//! let m = analyse(&s.to_simulation()?.run()?, &MetricsOptions::default())?;
//! assert!(m.comfort.a_w > 0.0 && m.road_holding.lift_off.is_empty());
//! # Ok::<(), qcar::Error>(())
//! ```

pub mod comfort;
pub mod holding;
pub mod iso2631;
pub mod travel;

pub use comfort::{comfort, Comfort, ComfortOptions, Reaction, WeightingMethod};
pub use holding::{road_holding, Interval, RoadHolding};
pub use travel::{travel, Transient, Travel, TravelOptions};

use crate::error::Error;
use crate::response::Response;
use serde::{Deserialize, Serialize};

/// Options of every metric.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MetricsOptions {
    /// Comfort options (weighting, method, running window).
    pub comfort: ComfortOptions,
    /// Working-space options (settling band).
    pub travel: TravelOptions,
}

/// Comfort, road holding and working space of one response.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideMetrics {
    /// ISO 2631-1 comfort of the sprung mass.
    pub comfort: Comfort,
    /// Tyre load and lift-off.
    pub road_holding: RoadHolding,
    /// Suspension working space and the body's settling.
    pub travel: Travel,
}

/// Every metric of `r`.
pub fn analyse(r: &Response, opts: &MetricsOptions) -> Result<RideMetrics, Error> {
    Ok(RideMetrics {
        comfort: comfort(r, &opts.comfort)?,
        road_holding: road_holding(r),
        travel: travel(r, &opts.travel)?,
    })
}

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

/// Every metric of `r`. A figure that overflows (a model whose forces reach 1e300) is an
/// [`Error::NonFinite`] naming it, never an infinite value in the results.
pub fn analyse(r: &Response, opts: &MetricsOptions) -> Result<RideMetrics, Error> {
    let m = RideMetrics {
        comfort: comfort(r, &opts.comfort)?,
        road_holding: road_holding(r),
        travel: travel(r, &opts.travel)?,
    };
    m.check_finite()?;
    Ok(m)
}

impl RideMetrics {
    /// Every figure finite, else an [`Error::NonFinite`] naming the first that is not.
    pub fn check_finite(&self) -> Result<(), Error> {
        let (c, h, t) = (&self.comfort, &self.road_holding, &self.travel);
        let transient = t.transient.as_ref();
        crate::error::all_finite(
            [
                ("comfort.a_w", c.a_w),
                ("comfort.peak", c.peak),
                ("comfort.crest_factor", c.crest_factor),
                ("comfort.vdv", c.vdv),
                ("comfort.mtvv", c.mtvv),
                ("road_holding.static_load", h.static_load),
                ("road_holding.dynamic_load_rms", h.dynamic_load_rms),
                (
                    "road_holding.dynamic_load_coefficient",
                    h.dynamic_load_coefficient,
                ),
                ("road_holding.dynamic_load_peak", h.dynamic_load_peak),
                (
                    "road_holding.dynamic_load_peak_ratio",
                    h.dynamic_load_peak_ratio,
                ),
                ("road_holding.min_total_load", h.min_total_load),
                ("road_holding.lift_off_time", h.lift_off_time),
                ("travel.peak", t.peak),
                ("travel.rms", t.rms),
                ("travel.max_extension", t.max_extension),
                ("travel.max_compression", t.max_compression),
            ]
            .into_iter()
            .chain(transient.into_iter().flat_map(|x| {
                [
                    ("travel.transient.final_value", x.final_value),
                    ("travel.transient.overshoot", x.overshoot),
                    ("travel.transient.overshoot_percent", x.overshoot_percent),
                ]
            })),
        )
    }
}

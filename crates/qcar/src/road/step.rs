//! The step road: height h from time t0 on.

use super::registry::{RoadField, RoadKind};
use super::{finite, join, Road};
use crate::error::{invalid, Error};
use serde::{Deserialize, Serialize};

/// The step road in the registry of kinds.
pub(super) const KIND: RoadKind = RoadKind {
    name: "step",
    description: "a step of height h at time t0",
    fields: &[
        RoadField::number("height", "m", "0.15", "step height h"),
        RoadField::number("time", "s", "1", "time of the step t0 (>= 0)"),
    ],
};

/// Description of a step road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepSpec {
    /// Step height h, m. Default 0.15 (the study's).
    #[serde(default = "default_height")]
    pub height: f64,
    /// Time of the step t0, s (>= 0). Default 1.
    #[serde(default = "default_time")]
    pub time: f64,
}

fn default_height() -> f64 {
    0.15
}
fn default_time() -> f64 {
    1.0
}

impl Default for StepSpec {
    fn default() -> Self {
        Self {
            height: default_height(),
            time: default_time(),
        }
    }
}

impl StepSpec {
    /// Validate and build.
    pub fn build(&self, prefix: &str) -> Result<Step, Error> {
        let height = finite(join(prefix, "height"), self.height)?;
        let time = finite(join(prefix, "time"), self.time)?;
        if time < 0.0 {
            return Err(invalid(join(prefix, "time"), time, "a finite time >= 0 s"));
        }
        Ok(Step { height, time })
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        format!("step, h = {} m at t = {} s", self.height, self.time)
    }
}

/// `r(t) = 0` for `t < t0`, `h` for `t >= t0`.
///
/// The rate is 0 everywhere: with a damped tyre (`ct > 0`) the impulse `ct h` that an
/// ideal step would deliver at `t0` (an instantaneous change `ct h / Mus` of the wheel's
/// velocity) is not applied. Where that matters, model the step as a steep ramp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Height h, m.
    pub height: f64,
    /// Time t0, s.
    pub time: f64,
}

impl Road for Step {
    #[inline(always)]
    fn elevation(&self, t: f64) -> f64 {
        if t >= self.time {
            self.height
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn rate(&self, _t: f64) -> f64 {
        0.0
    }
    fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
        if self.time > t0 && self.time < t1 {
            vec![self.time]
        } else {
            Vec::new()
        }
    }
}

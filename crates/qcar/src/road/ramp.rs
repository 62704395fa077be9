//! A ramp: the road rises (or falls) linearly by h over a length L, then stays there.

use super::bump::{DISTANCE, SPEED, TIME};
use super::registry::{RoadField, RoadKind};
use super::{finite, join, positive, start_time, Road};
use crate::error::{invalid, Error};
use serde::{Deserialize, Serialize};

/// The ramp in the registry of kinds.
pub(super) const KIND: RoadKind = RoadKind {
    name: "ramp",
    description: "a linear ramp up (or down) to a new level",
    fields: &[
        RoadField::number(
            "height",
            "m",
            "0.1",
            "change of elevation h (non-zero; negative for a descent)",
        ),
        RoadField::number("length", "m", "2", "length L of the change (> 0)"),
        SPEED,
        DISTANCE,
        TIME,
    ],
};

/// Description of a ramp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RampSpec {
    /// Change of elevation h, m (non-zero; negative for a descent). Default 0.1.
    #[serde(default = "default_height")]
    pub height: f64,
    /// Length L over which the road changes, m (> 0). Default 2.
    #[serde(default = "default_length")]
    pub length: f64,
    /// Vehicle speed, m/s (> 0). Default 5.
    #[serde(default = "super::bump::default_speed")]
    pub speed: f64,
    /// Distance travelled before the ramp starts, m (>= 0); or give `time`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// Time at which it starts, s (>= 0). Default 0.5 when `distance` is absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
}

fn default_height() -> f64 {
    0.1
}
fn default_length() -> f64 {
    2.0
}

impl Default for RampSpec {
    fn default() -> Self {
        Self {
            height: default_height(),
            length: default_length(),
            speed: super::bump::default_speed(),
            distance: None,
            time: None,
        }
    }
}

impl RampSpec {
    /// Validate and build.
    pub fn build(&self, prefix: &str) -> Result<Ramp, Error> {
        let height = finite(join(prefix, "height"), self.height)?;
        if height == 0.0 {
            return Err(invalid(
                join(prefix, "height"),
                height,
                "a non-zero change of elevation, m",
            ));
        }
        let length = positive(join(prefix, "length"), self.length)?;
        let speed = positive(join(prefix, "speed"), self.speed)?;
        let start = start_time(prefix, self.distance, self.time, speed, 0.5)?;
        let duration = super::bump::crossing_time(prefix, length, speed, start)?;
        Ok(Ramp {
            height,
            start,
            duration,
        })
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        format!(
            "ramp, h = {} m over L = {} m at {} m/s",
            self.height, self.length, self.speed
        )
    }
}

/// `r = 0` before `start`, `h (t - start) / duration` during, `h` after.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    /// Change of elevation, m.
    pub height: f64,
    /// Time the ramp starts, s.
    pub start: f64,
    /// Time it takes to climb, s.
    pub duration: f64,
}

impl Road for Ramp {
    #[inline(always)]
    fn elevation(&self, t: f64) -> f64 {
        self.height * ((t - self.start) / self.duration).clamp(0.0, 1.0)
    }
    #[inline(always)]
    fn rate(&self, t: f64) -> f64 {
        let s = (t - self.start) / self.duration;
        if (0.0..1.0).contains(&s) {
            self.height / self.duration
        } else {
            0.0
        }
    }
    /// Both ends, where r' jumps.
    fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
        [self.start, self.start + self.duration]
            .into_iter()
            .filter(|&t| t > t0 && t < t1)
            .collect()
    }
}

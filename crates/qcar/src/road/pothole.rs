//! A pothole: a bump's negative, crossed at a constant speed.

use super::bump::{describe, BumpShape, BumpSpec, DISTANCE, LENGTH, SHAPE, SPEED, TIME};
use super::registry::{RoadField, RoadKind};
use super::Bump;
use crate::error::Error;
use serde::{Deserialize, Serialize};

/// The pothole in the registry of kinds.
pub(super) const KIND: RoadKind = RoadKind {
    name: "pothole",
    description: "a pothole: a bump's negative",
    fields: &[
        RoadField::number("depth", "m", "0.05", "depth d (> 0)"),
        LENGTH,
        SPEED,
        DISTANCE,
        TIME,
        SHAPE,
    ],
};

/// Description of a pothole of depth d: the road dips by d with a bump's shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PotholeSpec {
    /// Shape. Default `cosine`.
    #[serde(default)]
    pub shape: BumpShape,
    /// Depth d, m (> 0). Default 0.05.
    #[serde(default = "default_depth")]
    pub depth: f64,
    /// Length L along the road, m (> 0). Default 0.5.
    #[serde(default = "default_length")]
    pub length: f64,
    /// Vehicle speed, m/s (> 0). Default 5.
    #[serde(default = "super::bump::default_speed")]
    pub speed: f64,
    /// Distance travelled before the pothole starts, m (>= 0); or give `time`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// Time at which it starts, s (>= 0). Default 0.5 when `distance` is absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
}

fn default_depth() -> f64 {
    0.05
}
fn default_length() -> f64 {
    0.5
}

impl Default for PotholeSpec {
    fn default() -> Self {
        Self {
            shape: BumpShape::default(),
            depth: default_depth(),
            length: default_length(),
            speed: super::bump::default_speed(),
            distance: None,
            time: None,
        }
    }
}

impl PotholeSpec {
    fn as_bump(&self) -> BumpSpec {
        BumpSpec {
            shape: self.shape,
            height: self.depth,
            length: self.length,
            speed: self.speed,
            distance: self.distance,
            time: self.time,
        }
    }

    /// Validate and build: a [`Bump`] of negative height.
    pub fn build(&self, prefix: &str) -> Result<Bump, Error> {
        self.as_bump().build_signed(prefix, -1.0, "depth")
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        describe("pothole", &self.as_bump(), "depth")
    }
}

//! A measured road profile: a CSV file of distance and elevation, crossed at a speed.
//!
//! The file holds one `distance,elevation` pair per line (metres), distances strictly
//! increasing; blank lines and lines starting with `#` are skipped, a UTF-8 byte-order
//! mark is dropped, and a first line none of whose cells is a number is taken as a header
//! (one with a number and a typo, `0,O.05`, is an error naming the line). The road is the profile relative to its first
//! elevation (measured profiles carry arbitrary offsets, and the car starts at rest at
//! zero), interpolated with C1 cubic Hermite polynomials whose slopes are central
//! differences, so r and r' are continuous along it; before the first point and after the
//! last the road is flat at the end values, and r' jumps there (declared discontinuities).

use super::registry::{Domain, RoadField, RoadKind, REQUIRED};
use super::{join, positive, Road};
use crate::error::{invalid, Error};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The measured profile in the registry of kinds.
pub(super) const KIND: RoadKind = RoadKind {
    name: "profile",
    description: "a measured profile from a CSV file of distance,elevation rows",
    fields: &[
        RoadField {
            name: "file",
            unit: "",
            domain: Domain::Path,
            default: REQUIRED,
            doc: "CSV file of distance,elevation rows, m",
        },
        RoadField::number("speed", "m/s", "10", "vehicle speed (> 0)"),
    ],
};

/// Description of a measured-profile road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileSpec {
    /// CSV file of `distance,elevation` rows, m (required; a relative path is taken from
    /// the working directory).
    pub file: PathBuf,
    /// Vehicle speed, m/s (> 0). Default 10.
    #[serde(default = "default_speed")]
    pub speed: f64,
}

fn default_speed() -> f64 {
    10.0
}

/// Largest profile file read (256 MiB: millions of rows).
pub const MAX_PROFILE_BYTES: u64 = 256 << 20;

impl ProfileSpec {
    /// Read, validate and build.
    pub fn build(&self, prefix: &str) -> Result<Profile, Error> {
        let speed = positive(join(prefix, "speed"), self.speed)?;
        let text = crate::input::read_text(&self.file, MAX_PROFILE_BYTES).map_err(|e| {
            invalid(
                join(prefix, "file"),
                self.file.display(),
                format!("a readable CSV file of distance,elevation rows (reading it failed: {e})"),
            )
        })?;
        let (x, y) = parse_profile(&text, &self.file)?;
        Ok(Profile::new(x, y, speed))
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        format!(
            "measured profile {} at {} m/s",
            self.file.display(),
            self.speed
        )
    }
}

/// Parse profile text; errors name the file and line.
pub fn parse_profile(text: &str, origin: &Path) -> Result<(Vec<f64>, Vec<f64>), Error> {
    crate::input::parse_pairs(text, origin, ["distance", "elevation"], "m", true)
}

/// A measured profile crossed at constant speed from its first point.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Distances, m, increasing (shared: cloning the road copies no points).
    pub x: Arc<[f64]>,
    /// Elevations relative to the first, m (shared).
    pub y: Arc<[f64]>,
    /// Slopes at the points, m/m (shared).
    pub slope: Arc<[f64]>,
    /// Speed, m/s.
    pub speed: f64,
}

impl Profile {
    /// Build from validated points (at least 2, strictly increasing distances).
    pub fn new(x: Vec<f64>, y: Vec<f64>, speed: f64) -> Self {
        let y0 = y[0];
        let y: Vec<f64> = y.iter().map(|v| v - y0).collect();
        let n = x.len();
        let slope = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                (y[b] - y[a]) / (x[b] - x[a])
            })
            .collect();
        Self {
            x: x.into(),
            y: y.into(),
            slope,
            speed,
        }
    }

    /// Elevation and slope at distance `d` from the first point.
    pub fn at(&self, d: f64) -> (f64, f64) {
        let n = self.x.len();
        let xa = self.x[0] + d;
        if xa < self.x[0] {
            return (self.y[0], 0.0);
        }
        if xa >= self.x[n - 1] {
            return (self.y[n - 1], 0.0);
        }
        // Index j with x[j] <= xa < x[j + 1].
        let j = self.x.partition_point(|&v| v <= xa) - 1;
        let h = self.x[j + 1] - self.x[j];
        let s = (xa - self.x[j]) / h;
        let (y0, y1, m0, m1) = (
            self.y[j],
            self.y[j + 1],
            self.slope[j] * h,
            self.slope[j + 1] * h,
        );
        let (v, dv) = crate::interp::hermite(y0, y1, m0, m1, s);
        (v, dv / h)
    }
}

impl Road for Profile {
    fn elevation(&self, t: f64) -> f64 {
        self.at(self.speed * t).0
    }
    fn rate(&self, t: f64) -> f64 {
        self.speed * self.at(self.speed * t).1
    }
    fn sample(&self, t: f64) -> (f64, f64) {
        let (v, d) = self.at(self.speed * t);
        (v, self.speed * d)
    }
    /// The last point's crossing, where r' drops to 0 (at t = 0 the car is already on
    /// the profile).
    fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
        let n = self.x.len();
        let end = (self.x[n - 1] - self.x[0]) / self.speed;
        if end > t0 && end < t1 {
            vec![end]
        } else {
            Vec::new()
        }
    }
}

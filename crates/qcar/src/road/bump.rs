//! A single bump crossed at a constant speed: half-sine or cosine (haversine) shape.

use super::registry::{RoadField, RoadKind, NONE};
use super::{join, positive, start_time, Road};
use crate::error::{invalid, Error};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The shape of a bump of height h and length L, over `0 <= x <= L`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum BumpShape {
    /// `h (1 - cos(2 pi x / L)) / 2`: smooth in r and r' (r'' jumps at the ends).
    #[default]
    Cosine,
    /// `h sin(pi x / L)`: r' jumps at both ends.
    HalfSine,
}

impl BumpShape {
    /// The shape called `name` (as [`SHAPES`] lists them).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "cosine" => Some(Self::Cosine),
            "half-sine" => Some(Self::HalfSine),
            _ => None,
        }
    }
}

/// Names of the bump and pothole shapes, as files write them.
pub const SHAPES: &[&str] = &["cosine", "half-sine"];

/// The length of a bump or pothole.
pub(super) const LENGTH: RoadField =
    RoadField::number("length", "m", "0.5", "length L along the road (> 0)");
/// The crossing speed of a bump, pothole or ramp.
pub(super) const SPEED: RoadField = RoadField::number("speed", "m/s", "5", "vehicle speed (> 0)");
/// Where a bump, pothole or ramp starts: at a distance...
pub(super) const DISTANCE: RoadField = RoadField::number(
    "distance",
    "m",
    NONE,
    "distance travelled before it starts (>= 0), or give time",
);
/// ... or at a time.
pub(super) const TIME: RoadField = RoadField::number(
    "time",
    "s",
    "0.5",
    "time at which it starts (>= 0), when distance is not given",
);
/// The shape of a bump or pothole.
pub(super) const SHAPE: RoadField = RoadField::names("shape", SHAPES, "cosine", "shape");

/// The bump in the registry of kinds.
pub(super) const KIND: RoadKind = RoadKind {
    name: "bump",
    description: "a single half-sine or cosine bump crossed at a speed",
    fields: &[
        RoadField::number("height", "m", "0.05", "height h (> 0)"),
        LENGTH,
        SPEED,
        DISTANCE,
        TIME,
        SHAPE,
    ],
};

/// Description of a bump (or, with [`super::PotholeSpec`], a pothole).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpSpec {
    /// Shape. Default `cosine`.
    #[serde(default)]
    pub shape: BumpShape,
    /// Height h, m (> 0). Default 0.05.
    #[serde(default = "default_height")]
    pub height: f64,
    /// Length L along the road, m (> 0). Default 0.5.
    #[serde(default = "default_length")]
    pub length: f64,
    /// Vehicle speed, m/s (> 0). Default 5 (18 km/h).
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Distance travelled before the bump starts, m (>= 0); or give `time`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// Time at which the bump starts, s (>= 0). Default 0.5 when `distance` is absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
}

fn default_height() -> f64 {
    0.05
}
fn default_length() -> f64 {
    0.5
}
pub(super) fn default_speed() -> f64 {
    5.0
}

impl Default for BumpSpec {
    fn default() -> Self {
        Self {
            shape: BumpShape::default(),
            height: default_height(),
            length: default_length(),
            speed: default_speed(),
            distance: None,
            time: None,
        }
    }
}

impl BumpSpec {
    /// Validate and build; `sign` is +1 for a bump, -1 for a pothole, and `height_name`
    /// the field that holds the size (`height` or `depth`).
    pub(super) fn build_signed(
        &self,
        prefix: &str,
        sign: f64,
        height_name: &str,
    ) -> Result<Bump, Error> {
        let height = positive(join(prefix, height_name), self.height)?;
        let length = positive(join(prefix, "length"), self.length)?;
        let speed = positive(join(prefix, "speed"), self.speed)?;
        let start = start_time(prefix, self.distance, self.time, speed, 0.5)?;
        let duration = crossing_time(prefix, length, speed, start)?;
        Ok(Bump {
            shape: self.shape,
            height: sign * height,
            start,
            duration,
        })
    }

    /// Validate and build.
    pub fn build(&self, prefix: &str) -> Result<Bump, Error> {
        self.build_signed(prefix, 1.0, "height")
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        describe("bump", self, "h")
    }
}

/// The time `length / speed` a feature starting at `start` takes to cross: > 0 (not
/// rounded to zero) and ending at a finite time, else an error naming the length.
pub(super) fn crossing_time(
    prefix: &str,
    length: f64,
    speed: f64,
    start: f64,
) -> Result<f64, Error> {
    let duration = length / speed;
    if !(duration > 0.0 && (start + duration).is_finite()) {
        return Err(invalid(
            join(prefix, "length"),
            length,
            format!(
                "a length whose crossing time at {speed} m/s is > 0 and ends at a finite time \
                 (length / speed = {duration} s from t = {start} s)"
            ),
        ));
    }
    Ok(duration)
}

pub(super) fn describe(kind: &str, s: &BumpSpec, h: &str) -> String {
    let shape = match s.shape {
        BumpShape::Cosine => "cosine",
        BumpShape::HalfSine => "half-sine",
    };
    let at = match (s.distance, s.time) {
        (Some(d), _) => format!("{d} m"),
        (None, Some(t)) => format!("t = {t} s"),
        (None, None) => "t = 0.5 s".into(),
    };
    format!(
        "{shape} {kind}, {h} = {} m, L = {} m at {} m/s, from {at}",
        s.height, s.length, s.speed
    )
}

/// A bump (height > 0) or pothole (height < 0) as a function of time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bump {
    /// Shape.
    pub shape: BumpShape,
    /// Signed height, m.
    pub height: f64,
    /// Time the tyre reaches it, s.
    pub start: f64,
    /// Time the tyre takes to cross it, s.
    pub duration: f64,
}

impl Road for Bump {
    #[inline(always)]
    fn elevation(&self, t: f64) -> f64 {
        self.sample(t).0
    }
    #[inline(always)]
    fn rate(&self, t: f64) -> f64 {
        self.sample(t).1
    }
    #[inline(always)]
    fn sample(&self, t: f64) -> (f64, f64) {
        let s = (t - self.start) / self.duration;
        if !(0.0..1.0).contains(&s) {
            return (0.0, 0.0);
        }
        let h = self.height;
        match self.shape {
            BumpShape::Cosine => {
                let (sn, cs) = (2.0 * PI * s).sin_cos();
                (0.5 * h * (1.0 - cs), h * PI * sn / self.duration)
            }
            BumpShape::HalfSine => {
                let (sn, cs) = (PI * s).sin_cos();
                (h * sn, h * PI * cs / self.duration)
            }
        }
    }
    /// Both ends: r' jumps there for the half-sine, r'' for the cosine (declared too, so
    /// no step straddles the kink).
    fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
        [self.start, self.start + self.duration]
            .into_iter()
            .filter(|&t| t > t0 && t < t1)
            .collect()
    }
}

//! Road inputs: what the tyre rolls over, as elevation against time.
//!
//! A [`Road`] answers three questions and nothing more: the elevation `r(t)`, its rate
//! `r'(t)`, and the times where either jumps. Roads are right-continuous: at a jump they
//! give the value after it.
//!
//! A [`RoadSpec`] is the description a user writes (flags, TOML, Python). It is validated
//! once by [`RoadSpec::build`], which returns a [`BuiltRoad`]; [`BuiltRoad::with_road`]
//! hands the concrete road type to generic code, so the hot loop is compiled once per road
//! kind with no dispatch per evaluation. New kinds of road are new variants of both enums.

mod sine;
mod step;

pub use sine::{Sine, SineSpec};
pub use step::{Step, StepSpec};

use crate::error::Error;
use serde::{Deserialize, Serialize};

/// A road profile seen by the tyre as a function of time.
pub trait Road: Send + Sync + std::fmt::Debug {
    /// Elevation r(t), m.
    fn elevation(&self, t: f64) -> f64;
    /// Rate of elevation r'(t), m/s.
    fn rate(&self, t: f64) -> f64;
    /// Elevation and rate together; override where both share work (a sine's sin_cos).
    #[inline(always)]
    fn sample(&self, t: f64) -> (f64, f64) {
        (self.elevation(t), self.rate(t))
    }
    /// Times in `(t0, t1)` where r or r' jumps, ascending.
    fn discontinuities(&self, _t0: f64, _t1: f64) -> Vec<f64> {
        Vec::new()
    }
}

/// A road as a user describes it. In TOML, a `[road]` table with `type = "..."`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum RoadSpec {
    /// `A sin(w t)`.
    Sine(SineSpec),
    /// A step of height h at time t0.
    Step(StepSpec),
}

impl Default for RoadSpec {
    /// The study's sine road.
    fn default() -> Self {
        Self::Sine(SineSpec::default())
    }
}

impl RoadSpec {
    /// The kind's name as used in flags and files.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Sine(_) => "sine",
            Self::Step(_) => "step",
        }
    }

    /// The names accepted by `type`.
    pub const KINDS: &'static [&'static str] = &["sine", "step"];

    /// Validate the description and build the road. `field` prefixes error field names.
    pub fn build(&self, field: &str) -> Result<BuiltRoad, Error> {
        Ok(match self {
            Self::Sine(s) => BuiltRoad::Sine(s.build(field)?),
            Self::Step(s) => BuiltRoad::Step(s.build(field)?),
        })
    }

    /// A one-line human description, e.g. `sine 0.15 m at 30 rad/s`.
    pub fn describe(&self) -> String {
        match self {
            Self::Sine(s) => s.describe(),
            Self::Step(s) => s.describe(),
        }
    }
}

/// A validated road of any kind.
#[derive(Debug, Clone, PartialEq)]
pub enum BuiltRoad {
    /// See [`Sine`].
    Sine(Sine),
    /// See [`Step`].
    Step(Step),
}

/// Code to run with a concrete [`Road`]; see [`BuiltRoad::with_road`].
pub trait RoadVisitor {
    /// What the visit returns.
    type Output;
    /// Run with road `r`.
    fn visit<R: Road>(self, r: &R) -> Self::Output;
}

impl BuiltRoad {
    /// Calls `v` with the concrete road.
    pub fn with_road<V: RoadVisitor>(&self, v: V) -> V::Output {
        match self {
            Self::Sine(r) => v.visit(r),
            Self::Step(r) => v.visit(r),
        }
    }
}

macro_rules! forward_road {
    ($($variant:ident),*) => {
        impl Road for BuiltRoad {
            fn elevation(&self, t: f64) -> f64 {
                match self { $(Self::$variant(r) => r.elevation(t),)* }
            }
            fn rate(&self, t: f64) -> f64 {
                match self { $(Self::$variant(r) => r.rate(t),)* }
            }
            fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
                match self { $(Self::$variant(r) => r.discontinuities(t0, t1),)* }
            }
        }
    };
}
// For convenience outside hot loops (plots, tables); simulations use `with_road`.
forward_road!(Sine, Step);

/// Check that `v` is finite and > 0.
pub(crate) fn positive(field: String, v: f64) -> Result<f64, Error> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(crate::error::invalid(field, v, "a finite number > 0"))
    }
}

/// Check that `v` is finite.
pub(crate) fn finite(field: String, v: f64) -> Result<f64, Error> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(crate::error::invalid(field, v, "a finite number"))
    }
}

/// `prefix.name`, or `name` when the prefix is empty.
pub(crate) fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

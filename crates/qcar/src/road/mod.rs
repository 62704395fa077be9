//! Road inputs: what the tyre rolls over, as elevation against time.
//!
//! A [`Road`] answers three questions and nothing more: the elevation `r(t)`, its rate
//! `r'(t)`, and the times where either jumps. Roads are right-continuous: at a jump they
//! give the value after it.
//!
//! A [`RoadSpec`] is the description a user writes (a TOML table or its one-line form, `RoadSpec::parse`). It is validated
//! once by [`RoadSpec::build`], which returns a [`BuiltRoad`]; [`BuiltRoad::with_road`]
//! hands the concrete road type to generic code, so the hot loop is compiled once per road
//! kind with no dispatch per evaluation. New kinds of road are new variants of both enums,
//! and new entries of [`KINDS`], the registry of kinds and their fields.

mod bump;
mod chirp;
pub mod iso8608;
mod pothole;
pub mod profile;
mod ramp;
mod registry;
mod sine;
mod step;

pub use bump::{Bump, BumpShape, BumpSpec, SHAPES};
pub use chirp::{Chirp, ChirpSpec, Sweep, SWEEPS};
pub use iso8608::{Iso8608, Iso8608Spec, RandomProfile, Synthesis};
pub use pothole::PotholeSpec;
pub use profile::{Profile, ProfileSpec};
pub use ramp::{Ramp, RampSpec};
pub use registry::{Domain, RoadField, RoadKind, NONE, REQUIRED};
pub use sine::{Sine, SineSpec};
pub use step::{Step, StepSpec};

/// Every kind of road with its fields, in the order of [`RoadSpec`]'s variants.
pub const KINDS: &[RoadKind] = &[
    sine::KIND,
    step::KIND,
    bump::KIND,
    pothole::KIND,
    ramp::KIND,
    chirp::KIND,
    iso8608::KIND,
    profile::KIND,
];

/// The kind called `name`.
pub fn kind(name: &str) -> Option<&'static RoadKind> {
    KINDS.iter().find(|k| k.name == name)
}

/// Every kind with its fields, as a reference for help texts: for each kind a line with
/// its name and description, then one line per field with its unit, default and
/// documentation. See [`RoadKind::example`] for a kind's one-line form.
pub fn fields_text() -> String {
    registry::render(KINDS)
}

const KIND_NAMES: [&str; KINDS.len()] = registry::names(KINDS, false);
const NAMES_WITH_DEFAULTS: [&str; registry::count_with_defaults(KINDS)] =
    registry::names(KINDS, true);

use crate::error::{invalid, Error};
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
    /// Elevations at two times, e.g. a step's mid and end stages. By default one
    /// [`Road::elevation`] after the other; a road may evaluate both together in one
    /// vector register (the sine does), with the same values.
    #[inline(always)]
    fn elevation2(&self, t: [f64; 2]) -> [f64; 2] {
        [self.elevation(t[0]), self.elevation(t[1])]
    }
    /// [`Road::sample`] at two times, as [`Road::elevation2`].
    #[inline(always)]
    fn sample2(&self, t: [f64; 2]) -> [(f64, f64); 2] {
        [self.sample(t[0]), self.sample(t[1])]
    }
    /// Times in `(t0, t1)` where r or r' jumps, ascending.
    fn discontinuities(&self, _t0: f64, _t1: f64) -> Vec<f64> {
        Vec::new()
    }
}

/// A road as a user describes it. In TOML, a `[road]` table with `type = "..."`.
///
/// Deserialised by hand (see the `Deserialize` impl below) so that an error names the
/// offending field: serde's derived internally tagged enums lose the field's name.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
#[non_exhaustive]
pub enum RoadSpec {
    /// `A sin(w t)`.
    Sine(SineSpec),
    /// A step of height h at time t0.
    Step(StepSpec),
    /// A single half-sine or cosine bump crossed at a speed.
    Bump(BumpSpec),
    /// A pothole: a bump's negative.
    Pothole(PotholeSpec),
    /// A linear ramp up (or down) to a new level.
    Ramp(RampSpec),
    /// A sine sweep.
    Chirp(ChirpSpec),
    /// An ISO 8608 random road of class A-H.
    Iso8608(Iso8608Spec),
    /// A measured profile from a CSV file.
    Profile(ProfileSpec),
}

impl<'de> Deserialize<'de> for RoadSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        // A TOML table as the intermediate: unlike JSON values it keeps NaN and
        // infinities, which validation must see to name them.
        use toml::Value;
        let kinds = KIND_NAMES.join(", ");
        let mut table = toml::Table::deserialize(d)?;
        let kind = match table.remove("type") {
            Some(Value::String(k)) => k,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "road type = {other}: expected one of {kinds}"
                )))
            }
            None => {
                return Err(D::Error::custom(format!(
                    "a road needs a `type`, one of {kinds}"
                )))
            }
        };
        let fields = Value::Table(table);
        fn part<T: serde::de::DeserializeOwned, E: serde::de::Error>(
            kind: &str,
            v: Value,
        ) -> Result<T, E> {
            serde_path_to_error::deserialize(v).map_err(|e| {
                let path = e.path().to_string();
                let inner = e.into_inner();
                if path == "." {
                    E::custom(format!("{kind} road: {inner}"))
                } else {
                    E::custom(format!("{kind} road, field {path}: {inner}"))
                }
            })
        }
        Ok(match kind.as_str() {
            "sine" => Self::Sine(part(&kind, fields)?),
            "step" => Self::Step(part(&kind, fields)?),
            "bump" => Self::Bump(part(&kind, fields)?),
            "pothole" => Self::Pothole(part(&kind, fields)?),
            "ramp" => Self::Ramp(part(&kind, fields)?),
            "chirp" => Self::Chirp(part(&kind, fields)?),
            "iso8608" => Self::Iso8608(part(&kind, fields)?),
            "profile" => Self::Profile(part(&kind, fields)?),
            other => {
                return Err(D::Error::custom(format!(
                    "unknown road type `{other}`, expected one of {kinds}"
                )))
            }
        })
    }
}

/// A value of the one-line road form as a TOML value: integer, float, boolean, else
/// string.
fn text_value(v: &str) -> toml::Value {
    if let Ok(i) = v.parse::<i64>() {
        toml::Value::Integer(i)
    } else if let Ok(f) = v.parse::<f64>() {
        toml::Value::Float(f)
    } else if let Ok(b) = v.parse::<bool>() {
        toml::Value::Boolean(b)
    } else {
        toml::Value::String(v.trim_matches('"').to_string())
    }
}

impl Default for RoadSpec {
    /// The study's sine road.
    fn default() -> Self {
        Self::Sine(SineSpec::default())
    }
}

impl RoadSpec {
    /// Parse the one-line form `KIND[:key=value,key=value...]` (as in
    /// `step:height=0.1,time=0.5`), through the same deserialiser and validation as a
    /// scenario file's `[road]` table. Values read as integers, numbers, booleans or
    /// else names.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let (kind, rest) = text.split_once(':').unwrap_or((text, ""));
        let mut table = toml::Table::new();
        table.insert("type".into(), toml::Value::String(kind.trim().to_string()));
        for pair in rest.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = pair.split_once('=').ok_or_else(|| {
                invalid(
                    "road parameter",
                    format!("{pair:?}"),
                    "key=value, as in step:height=0.1,time=0.5",
                )
            })?;
            if table
                .insert(k.trim().to_string(), text_value(v.trim()))
                .is_some()
            {
                return Err(invalid(
                    "road",
                    format!("{text:?}"),
                    format!("each parameter once ({} is given twice)", k.trim()),
                ));
            }
        }
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| Error::Parse {
                origin: format!("road {text:?}"),
                message: e.message().to_string(),
            })
    }

    /// The kind's name as used in flags and files.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Sine(_) => "sine",
            Self::Step(_) => "step",
            Self::Bump(_) => "bump",
            Self::Pothole(_) => "pothole",
            Self::Ramp(_) => "ramp",
            Self::Chirp(_) => "chirp",
            Self::Iso8608(_) => "iso8608",
            Self::Profile(_) => "profile",
        }
    }

    /// Refuse a road whose argument leaves floating-point range within `duration`:
    /// the distance `speed x duration` of a road crossed at a speed, the frequency times
    /// the duration of a sine or a chirp. Beyond that range the road is NaN, and a run
    /// would stop as if it had diverged. `field` prefixes the error's field name.
    pub fn check_horizon(&self, field: &str, duration: f64) -> Result<(), Error> {
        let (name, value) = match self {
            Self::Sine(s) => match (s.omega, s.speed) {
                (Some(w), _) => ("omega", w),
                (None, Some(v)) => ("speed", v),
                (None, None) => return Ok(()),
            },
            Self::Step(_) => return Ok(()),
            Self::Chirp(c) => ("f_end", c.f_end),
            Self::Bump(b) => ("speed", b.speed),
            Self::Pothole(p) => ("speed", p.speed),
            Self::Ramp(r) => ("speed", r.speed),
            Self::Iso8608(r) => ("speed", r.speed),
            Self::Profile(p) => ("speed", p.speed),
        };
        if (value * duration).is_finite() {
            Ok(())
        } else {
            Err(invalid(
                join(field, name),
                value,
                format!(
                    "a value whose {name} x duration over the {duration} s run is within floating-point range"
                ),
            ))
        }
    }

    /// The names accepted by `type` (those of [`KINDS`]).
    pub const KINDS: &'static [&'static str] = &KIND_NAMES;

    /// The kinds that can be built from their name alone, every field at its default
    /// (all but the measured profile, which needs its file): those [`RoadSpec::default_of`]
    /// gives a road of.
    pub const KINDS_WITH_DEFAULTS: &'static [&'static str] = &NAMES_WITH_DEFAULTS;

    /// The road of kind `kind` with every field at its default; `None` for a kind with
    /// a required field (a profile) and for an unknown name.
    pub fn default_of(kind: &str) -> Option<Self> {
        Some(match kind {
            "sine" => Self::Sine(SineSpec::default()),
            "step" => Self::Step(StepSpec::default()),
            "bump" => Self::Bump(BumpSpec::default()),
            "pothole" => Self::Pothole(PotholeSpec::default()),
            "ramp" => Self::Ramp(RampSpec::default()),
            "chirp" => Self::Chirp(ChirpSpec::default()),
            "iso8608" => Self::Iso8608(Iso8608Spec::default()),
            _ => return None,
        })
    }

    /// Validate the description and build the road. `field` prefixes error field names.
    pub fn build(&self, field: &str) -> Result<BuiltRoad, Error> {
        Ok(match self {
            Self::Sine(s) => BuiltRoad::Sine(s.build(field)?),
            Self::Step(s) => BuiltRoad::Step(s.build(field)?),
            Self::Bump(s) => BuiltRoad::Bump(s.build(field)?),
            Self::Pothole(s) => BuiltRoad::Pothole(s.build(field)?),
            Self::Ramp(s) => BuiltRoad::Ramp(s.build(field)?),
            Self::Chirp(s) => BuiltRoad::Chirp(s.build(field)?),
            Self::Iso8608(s) => BuiltRoad::Iso8608(s.build(field)?),
            Self::Profile(s) => BuiltRoad::Profile(s.build(field)?),
        })
    }

    /// A one-line human description, e.g. `sine 0.15 m at 30 rad/s`.
    pub fn describe(&self) -> String {
        match self {
            Self::Sine(s) => s.describe(),
            Self::Step(s) => s.describe(),
            Self::Bump(s) => s.describe(),
            Self::Pothole(s) => s.describe(),
            Self::Ramp(s) => s.describe(),
            Self::Chirp(s) => s.describe(),
            Self::Iso8608(s) => s.describe(),
            Self::Profile(s) => s.describe(),
        }
    }
}

/// A validated road of any kind.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum BuiltRoad {
    /// See [`Sine`].
    Sine(Sine),
    /// See [`Step`].
    Step(Step),
    /// See [`Bump`].
    Bump(Bump),
    /// A [`Bump`] of negative height.
    Pothole(Bump),
    /// See [`Ramp`].
    Ramp(Ramp),
    /// See [`Chirp`].
    Chirp(Chirp),
    /// See [`Iso8608`] (its synthesised profile is shared: a clone copies no data).
    Iso8608(Iso8608),
    /// See [`Profile`] (its measured points are shared: a clone copies no data).
    Profile(Profile),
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
            Self::Bump(r) | Self::Pothole(r) => v.visit(r),
            Self::Ramp(r) => v.visit(r),
            Self::Chirp(r) => v.visit(r),
            Self::Iso8608(r) => v.visit(r),
            Self::Profile(r) => v.visit(r),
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
            fn sample(&self, t: f64) -> (f64, f64) {
                match self { $(Self::$variant(r) => r.sample(t),)* }
            }
            fn elevation2(&self, t: [f64; 2]) -> [f64; 2] {
                match self { $(Self::$variant(r) => r.elevation2(t),)* }
            }
            fn sample2(&self, t: [f64; 2]) -> [(f64, f64); 2] {
                match self { $(Self::$variant(r) => r.sample2(t),)* }
            }
            fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
                match self { $(Self::$variant(r) => r.discontinuities(t0, t1),)* }
            }
        }
    };
}
// For convenience outside hot loops (plots, tables); simulations use `with_road`.
forward_road!(Sine, Step, Bump, Pothole, Ramp, Chirp, Iso8608, Profile);

pub(crate) use crate::error::{finite, positive};

/// `prefix.name`, or `name` when the prefix is empty.
pub(crate) fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// Start time of a feature placed either at a distance (m, at `speed`) or at a time (s),
/// not both; `default` s when neither is given.
pub(crate) fn start_time(
    prefix: &str,
    distance: Option<f64>,
    time: Option<f64>,
    speed: f64,
    default: f64,
) -> Result<f64, Error> {
    let non_negative = |name: &str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(crate::error::invalid(
                join(prefix, name),
                v,
                "a finite number >= 0",
            ))
        }
    };
    match (distance, time) {
        (Some(d), None) => Ok(non_negative("distance", d)? / speed),
        (None, Some(t)) => non_negative("time", t),
        (None, None) => Ok(default),
        (Some(d), Some(_)) => Err(crate::error::invalid(
            join(prefix, "distance"),
            d,
            "either distance or time, not both",
        )),
    }
}

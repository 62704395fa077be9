//! What a sweep may vary: any [`QuarterCar`] parameter, the road's parameters and its
//! type, each by name, and how a value is applied to a base case.

use crate::error::{invalid, Error};
use crate::model::{QuarterCar, PARAMETERS};
use crate::road::{RoadSpec, SineSpec, StepSpec};
use std::fmt;

/// Road parameters by name (flags and files may write them with or without `road.`).
pub const ROAD_PARAMETERS: &[&str] = &[
    "amplitude",
    "omega",
    "speed",
    "wavelength",
    "height",
    "time",
];

/// A parameter a sweep varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Param {
    /// A [`QuarterCar`] field, by its name in [`PARAMETERS`].
    Car(&'static str),
    /// A road field, by its name in [`ROAD_PARAMETERS`].
    Road(&'static str),
    /// The road's type (`sine`, `step`).
    RoadType,
}

impl Param {
    /// Look a name up: a car parameter (`c1`), a road parameter (`road.speed` or
    /// `speed`), or `road.type`. Unknown names are an error listing the known ones.
    pub fn parse(name: &str, field: &str) -> Result<Param, Error> {
        let bare = name.strip_prefix("road.").unwrap_or(name);
        if let Some(p) = PARAMETERS.iter().find(|p| p.name == name) {
            return Ok(Param::Car(p.name));
        }
        if bare == "type" {
            return Ok(Param::RoadType);
        }
        if let Some(r) = ROAD_PARAMETERS.iter().find(|&&r| r == bare) {
            return Ok(Param::Road(r));
        }
        Err(invalid(
            field,
            name,
            format!("a parameter name: {}", Self::known().join(", ")),
        ))
    }

    /// Every accepted name.
    pub fn known() -> Vec<String> {
        PARAMETERS
            .iter()
            .map(|p| p.name.to_string())
            .chain(ROAD_PARAMETERS.iter().map(|r| format!("road.{r}")))
            .chain(std::iter::once("road.type".to_string()))
            .collect()
    }

    /// Canonical name, used as the CSV column.
    pub fn name(&self) -> String {
        match self {
            Param::Car(n) => n.to_string(),
            Param::Road(n) => format!("road.{n}"),
            Param::RoadType => "road.type".into(),
        }
    }
}

/// Road types `road.type` may take (their parameters are the sweepable road
/// parameters); any road kind can be the base road.
pub const SWEPT_ROAD_TYPES: &[&str] = &["sine", "step"];

/// A value of a parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A number in the parameter's SI unit.
    Num(f64),
    /// A road type, by index into [`SWEPT_ROAD_TYPES`].
    Kind(usize),
}

impl Value {
    /// A road type by name.
    pub fn kind(name: &str, field: &str) -> Result<Value, Error> {
        SWEPT_ROAD_TYPES
            .iter()
            .position(|&k| k == name)
            .map(Value::Kind)
            .ok_or_else(|| {
                invalid(
                    field,
                    name,
                    format!(
                        "a road type a sweep can vary: {}",
                        SWEPT_ROAD_TYPES.join(", ")
                    ),
                )
            })
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Num(v) => write!(f, "{v}"),
            Value::Kind(k) => f.write_str(SWEPT_ROAD_TYPES.get(*k).copied().unwrap_or("?")),
        }
    }
}

/// Apply `value` of `param` to a car and a road description. Road types are applied
/// before any other road parameter by the caller (see [`apply_all`]).
pub fn apply(
    car: &mut QuarterCar,
    road: &mut RoadSpec,
    param: Param,
    value: Value,
) -> Result<(), Error> {
    let field = param.name();
    match (param, value) {
        (Param::Car(n), Value::Num(v)) => car.set(n, v),
        (Param::RoadType, Value::Kind(k)) => {
            *road = match SWEPT_ROAD_TYPES.get(k).copied() {
                Some("step") => RoadSpec::Step(StepSpec::default()),
                _ => RoadSpec::Sine(SineSpec::default()),
            };
            Ok(())
        }
        (Param::Road(n), Value::Num(v)) => match road {
            RoadSpec::Sine(s) => match n {
                "amplitude" => {
                    s.amplitude = v;
                    Ok(())
                }
                "omega" => {
                    s.omega = Some(v);
                    s.speed = None;
                    s.wavelength = None;
                    Ok(())
                }
                "speed" | "wavelength" => {
                    s.omega = None;
                    if n == "speed" {
                        s.speed = Some(v);
                    } else {
                        s.wavelength = Some(v);
                    }
                    Ok(())
                }
                _ => Err(invalid(field, v, "a parameter of the sine road: road.amplitude, road.omega, road.speed, road.wavelength")),
            },
            RoadSpec::Step(s) => match n {
                "height" => {
                    s.height = v;
                    Ok(())
                }
                "time" => {
                    s.time = v;
                    Ok(())
                }
                _ => Err(invalid(field, v, "a parameter of the step road: road.height, road.time")),
            },
            other => Err(invalid(
                "road.type",
                other.kind(),
                "sine or step for a sweep that varies road parameters",
            )),
        },
        (_, v) => Err(invalid(field, v, "a number (road.type alone takes a road type)")),
    }
}

/// Apply every `(param, value)` pair, road types first.
pub fn apply_all(
    car: &mut QuarterCar,
    road: &mut RoadSpec,
    params: &[Param],
    values: &[Value],
) -> Result<(), Error> {
    for (p, v) in params.iter().zip(values) {
        if *p == Param::RoadType {
            apply(car, road, *p, *v)?;
        }
    }
    for (p, v) in params.iter().zip(values) {
        if *p != Param::RoadType {
            apply(car, road, *p, *v)?;
        }
    }
    Ok(())
}

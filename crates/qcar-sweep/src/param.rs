//! What a sweep may vary: any [`QuarterCar`] parameter and any field of the road (its
//! type, numbers, class, seed, shape and sweep law), each by name, and how a value is
//! applied to a base case.

use crate::road::{self, Domain, RoadField};
use crate::value::{Value, MAX_EXACT};
use qcar::error::{invalid, Error};
use qcar::model::{QuarterCar, PARAMETERS};
use qcar::road::RoadSpec;
use qcar::strut::{swept_field, swept_fields, SweptField};
use std::hash::{Hash, Hasher};

pub use crate::road::SWEPT_ROAD_TYPES;

/// A parameter a sweep varies. Two parameters are the same when their names are.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum Param {
    /// A [`QuarterCar`] field, by its name in [`PARAMETERS`].
    Car(&'static str),
    /// A road field, as [`road::road_field`] gives it (`road.type` among them).
    Road(&'static RoadField),
    /// A field of the strut's elements, as [`qcar::strut::swept_field`] gives it
    /// (`damper.scale`, `bump_stop.gap`).
    Element(SweptField),
}

impl PartialEq for Param {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Param::Car(a), Param::Car(b)) => a == b,
            (Param::Road(a), Param::Road(b)) => a.name == b.name,
            (Param::Element(a), Param::Element(b)) => a == b,
            _ => false,
        }
    }
}

impl Eq for Param {}

impl Hash for Param {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.is_road().hash(state);
        match self {
            Param::Car(n) => n.hash(state),
            Param::Road(f) => f.name.hash(state),
            Param::Element(f) => {
                f.element.hash(state);
                f.field.0.hash(state);
            }
        }
    }
}

impl Param {
    /// `road.type`.
    pub const ROAD_TYPE: Param = Param::Road(&road::TYPE);

    /// Look a name up: a car parameter (`c1`) or a road field (`road.speed` or `speed`,
    /// `road.type`, `road.seed`, ...). An unknown name is an error whose field is
    /// `section` (where the name was written: `grid`, `list.params`, `sample.ranges`)
    /// and which lists the known names.
    pub fn parse(name: &str, section: &str) -> Result<Param, Error> {
        Self::parse_for(name, section, None)
    }

    /// [`Param::parse`], for a sweep whose base road is of kind `base_kind`: an unknown
    /// road field is answered with that kind's fields first.
    pub fn parse_for(name: &str, section: &str, base_kind: Option<&str>) -> Result<Param, Error> {
        if let Some(p) = PARAMETERS.iter().find(|p| p.name == name) {
            return Ok(Param::Car(p.name));
        }
        if let Some(f) = swept_field(name) {
            return Ok(Param::Element(f));
        }
        let bare = name.strip_prefix("road.").unwrap_or(name);
        if let Some(f) = road::road_field(bare) {
            return Ok(Param::Road(f));
        }
        if bare == "file" {
            return Err(invalid(
                section,
                name,
                "a parameter a sweep can vary (a profile's file is part of the base road, \
                 profile:file=..., and stays the same in every case)",
            ));
        }
        let car = PARAMETERS
            .iter()
            .map(|p| p.name)
            .collect::<Vec<_>>()
            .join(", ");
        let roads = road::road_fields()
            .iter()
            .map(|r| format!("road.{}", r.name))
            .collect::<Vec<_>>()
            .join(", ");
        let allowed = match base_kind {
            Some(kind) if name.starts_with("road.") => format!(
                "a field of the base road ({kind}): {}; or road.type, which changes the kind",
                road::parameters_of(kind)
            ),
            _ if name.starts_with("road.") => {
                format!("a road field: {roads}")
            }
            _ => format!(
                "a vehicle parameter ({car}), a field of the strut's elements ({}) or a road field ({roads})",
                element_names().join(", ")
            ),
        };
        Err(invalid(section, name, allowed))
    }

    /// Every accepted name.
    pub fn known() -> Vec<String> {
        PARAMETERS
            .iter()
            .map(|p| p.name.to_string())
            .chain(element_names())
            .chain(
                road::road_fields()
                    .iter()
                    .map(|r| format!("road.{}", r.name)),
            )
            .collect()
    }

    /// Canonical name, used as the CSV column.
    pub fn name(&self) -> String {
        match self {
            Param::Car(n) => n.to_string(),
            Param::Road(f) => format!("road.{}", f.name),
            Param::Element(f) => f.name(),
        }
    }

    /// The values it takes.
    pub fn domain(&self) -> Domain {
        match self {
            Param::Car(_) | Param::Element(_) => Domain::Number,
            Param::Road(f) => f.domain,
        }
    }

    /// `true` for a field of the strut's elements.
    pub fn is_element(&self) -> bool {
        matches!(self, Param::Element(_))
    }

    /// `true` for a field of the road.
    pub fn is_road(&self) -> bool {
        matches!(self, Param::Road(_))
    }

    /// The value given as a number: any number for a numeric parameter, a whole number
    /// from 0 to [`MAX_EXACT`] for a seed; an error for a named one.
    pub fn number(&self, v: f64, field: &str) -> Result<Value, Error> {
        match self.domain() {
            Domain::Number => Ok(Value::Num(v)),
            Domain::Integer => {
                if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v <= MAX_EXACT as f64 {
                    Ok(Value::Int(v as u64))
                } else if v.abs() >= 1e16 {
                    // Shortest form: `1e300`, not three hundred digits.
                    Err(invalid(field, format!("{v:e}"), self.allowed()))
                } else {
                    Err(invalid(field, v, self.allowed()))
                }
            }
            _ => Err(invalid(field, v, self.allowed())),
        }
    }

    /// The value given as a whole number (exact for seeds up to `i64::MAX`).
    pub fn integer(&self, v: i64, field: &str) -> Result<Value, Error> {
        match self.domain() {
            Domain::Integer if v >= 0 => Ok(Value::Int(v as u64)),
            Domain::Integer => Err(invalid(field, v, self.allowed())),
            _ => self.number(v as f64, field),
        }
    }

    /// The value given as a name (a road type, class, shape or sweep law; classes in
    /// either case).
    pub fn named(&self, v: &str, field: &str) -> Result<Value, Error> {
        match self.domain() {
            Domain::Names(names) => names
                .iter()
                .find(|&&n| n == v || (self.is_class() && n.eq_ignore_ascii_case(v)))
                .map(|&n| Value::Name(n))
                .ok_or_else(|| invalid(field, v, self.allowed())),
            _ => Err(invalid(field, v, self.allowed())),
        }
    }

    /// The value written in a flag: a name, or a number.
    pub fn parse_value(&self, text: &str, field: &str) -> Result<Value, Error> {
        let text = text.trim();
        match self.domain() {
            Domain::Names(_) => self.named(text, field),
            // Too many digits for an i64: refused as written, not as its nearest float.
            Domain::Integer
                if !text.is_empty()
                    && text
                        .trim_start_matches('-')
                        .bytes()
                        .all(|b| b.is_ascii_digit())
                    && text.parse::<i64>().is_err() =>
            {
                Err(invalid(field, text, self.allowed()))
            }
            Domain::Integer => match text.parse::<i64>() {
                Ok(i) => self.integer(i, field),
                Err(_) => match text.parse::<f64>() {
                    Ok(v) => self.number(v, field),
                    Err(_) => Err(invalid(field, text, self.allowed())),
                },
            },
            Domain::Number => text
                .parse::<f64>()
                .map(Value::Num)
                .map_err(|_| invalid(field, text, self.allowed())),
            _ => Err(invalid(field, text, self.allowed())),
        }
    }

    /// What the parameter's values may be, for error messages.
    pub fn allowed(&self) -> String {
        match (self, self.domain()) {
            (Param::Road(f), Domain::Names(_)) if f.name == "type" => format!(
                "a road type a sweep can vary: {} (a measured profile needs its file: make \
                 it the base road, profile:file=...; its road.speed can vary)",
                SWEPT_ROAD_TYPES.join(", ")
            ),
            (_, Domain::Integer) => format!(
                "a whole number from 0 to {MAX_EXACT} for {} (a seed)",
                self.name()
            ),
            (_, d) => format!("{} for {}", road::describe(&d), self.name()),
        }
    }
}

impl Param {
    /// `true` for `road.class`, whose names are taken in either case.
    fn is_class(&self) -> bool {
        matches!(self, Param::Road(f) if f.name == "class")
    }
}

/// The names of the elements' fields a sweep can vary.
fn element_names() -> Vec<String> {
    swept_fields().iter().map(SweptField::name).collect()
}

/// Apply `value` of `param` to a car and a road description. Road types are applied
/// before any other road field by the caller (see [`apply_all`]); the elements' fields
/// are applied to the strut ([`crate::strut::StrutBase::build`]), not here.
pub fn apply(
    car: &mut QuarterCar,
    road: &mut RoadSpec,
    param: Param,
    value: Value,
) -> Result<(), Error> {
    match (param, value) {
        (Param::Car(n), Value::Num(v)) => car.set(n, v),
        (Param::Road(f), v) => road::set(road, f, v),
        (Param::Element(_), Value::Num(_)) => Ok(()),
        (p, v) => Err(invalid(p.name(), v, p.allowed())),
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
        if *p == Param::ROAD_TYPE {
            apply(car, road, *p, *v)?;
        }
    }
    for (p, v) in params.iter().zip(values) {
        if *p != Param::ROAD_TYPE {
            apply(car, road, *p, *v)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err_of(r: Result<Value, Error>) -> (String, String, String) {
        match r {
            Err(Error::Invalid {
                field,
                value,
                allowed,
            }) => (field, value.to_string(), allowed.to_string()),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn values_are_parsed_by_the_parameters_domain() {
        let seed = Param::parse("road.seed", "f").expect("known");
        assert_eq!(seed.parse_value("7", "f").expect("seed"), Value::Int(7));
        assert_eq!(seed.parse_value("7.0", "f").expect("seed"), Value::Int(7));
        assert_eq!(
            seed.parse_value("18446744073", "f").expect("seed"),
            Value::Int(18_446_744_073)
        );
        for bad in ["1.5", "-1", "x", "1e300"] {
            let (field, value, allowed) = err_of(seed.parse_value(bad, "f"));
            assert_eq!((field.as_str(), value.as_str()), ("f", bad));
            assert!(allowed.contains("whole number"), "{allowed}");
        }
        let class = Param::parse("class", "f").expect("known");
        assert_eq!(
            class.parse_value("d", "f").expect("class"),
            Value::Name("D")
        );
        let (_, value, allowed) = err_of(class.parse_value("Z", "f"));
        assert_eq!(value, "Z");
        assert!(allowed.contains("A, B, C, D, E, F, G, H"), "{allowed}");
        let ty = Param::parse("road.type", "f").expect("known");
        assert_eq!(ty, Param::ROAD_TYPE);
        let (_, _, allowed) = err_of(ty.parse_value("profile", "f"));
        assert!(
            allowed.contains("iso8608") && allowed.contains("file"),
            "{allowed}"
        );
        assert_eq!(
            Param::parse("road.shape", "f")
                .and_then(|p| p.parse_value("half-sine", "f"))
                .expect("shape"),
            Value::Name("half-sine")
        );
        assert!(Param::parse("road.file", "f").is_err());
        assert!(Param::parse("road.bogus", "f").is_err());
    }
}

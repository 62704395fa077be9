//! The road fields a sweep may vary: which kinds have each field, what values it takes,
//! and setting one on a [`RoadSpec`].

use super::param::Value;
use qcar::error::{invalid, Error};
use qcar::road::iso8608::CLASSES;
use qcar::road::{
    BumpShape, BumpSpec, ChirpSpec, Iso8608Spec, PotholeSpec, RampSpec, RoadSpec, SineSpec,
    StepSpec, Sweep,
};

/// What values a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Domain {
    /// A number in the parameter's SI unit.
    Number,
    /// A whole number >= 0 (a seed).
    Integer,
    /// One of these names.
    Names(&'static [&'static str]),
}

/// A road field by name, with its values and the kinds of road that have it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RoadField {
    /// Name, as in the road's TOML table and after `road.` in a sweep.
    pub name: &'static str,
    /// Its values.
    pub domain: Domain,
    /// The kinds of road that have it.
    pub kinds: &'static [&'static str],
}

/// Road kinds `road.type` may take: every kind that can be built from its parameters
/// alone. A measured `profile` needs its file, so it is not among them (it can be the
/// base road, whose `road.speed` may vary).
pub const SWEPT_ROAD_TYPES: &[&str] = &[
    "sine", "step", "bump", "pothole", "ramp", "chirp", "iso8608",
];

/// Names of the bump and pothole shapes.
pub const SHAPES: &[&str] = &["cosine", "half-sine"];
/// Names of the chirp's sweep laws.
pub const SWEEPS: &[&str] = &["linear", "exponential"];

const PLACED: &[&str] = &["bump", "pothole", "ramp"];

/// Every road field a sweep may vary.
pub const ROAD_FIELDS: &[RoadField] = &[
    field("type", Domain::Names(SWEPT_ROAD_TYPES), SWEPT_ROAD_TYPES),
    field("amplitude", Domain::Number, &["sine", "chirp"]),
    field("omega", Domain::Number, &["sine"]),
    field(
        "speed",
        Domain::Number,
        &["sine", "bump", "pothole", "ramp", "iso8608", "profile"],
    ),
    field("wavelength", Domain::Number, &["sine"]),
    field("height", Domain::Number, &["step", "bump", "ramp"]),
    field("time", Domain::Number, &["step", "bump", "pothole", "ramp"]),
    field("depth", Domain::Number, &["pothole"]),
    field(
        "length",
        Domain::Number,
        &["bump", "pothole", "ramp", "iso8608"],
    ),
    field("distance", Domain::Number, PLACED),
    field("shape", Domain::Names(SHAPES), &["bump", "pothole"]),
    field("f_start", Domain::Number, &["chirp"]),
    field("f_end", Domain::Number, &["chirp"]),
    field("sweep_time", Domain::Number, &["chirp"]),
    field("sweep", Domain::Names(SWEEPS), &["chirp"]),
    field("class", Domain::Names(&CLASSES), &["iso8608"]),
    field("seed", Domain::Integer, &["iso8608"]),
    field("n_min", Domain::Number, &["iso8608"]),
    field("n_max", Domain::Number, &["iso8608"]),
    field("fade_in", Domain::Number, &["iso8608"]),
];

const fn field(name: &'static str, domain: Domain, kinds: &'static [&'static str]) -> RoadField {
    RoadField {
        name,
        domain,
        kinds,
    }
}

/// The road field called `name` (without `road.`).
pub fn road_field(name: &str) -> Option<&'static RoadField> {
    ROAD_FIELDS.iter().find(|f| f.name == name)
}

/// The sweepable parameters of a road kind, as `road.NAME`, comma-separated.
pub fn parameters_of(kind: &str) -> String {
    ROAD_FIELDS
        .iter()
        .filter(|f| f.name != "type" && f.kinds.contains(&kind))
        .map(|f| format!("road.{}", f.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The default road of a swept kind (`None` for any other name).
pub fn default_road(kind: &str) -> Option<RoadSpec> {
    Some(match kind {
        "sine" => RoadSpec::Sine(SineSpec::default()),
        "step" => RoadSpec::Step(StepSpec::default()),
        "bump" => RoadSpec::Bump(BumpSpec::default()),
        "pothole" => RoadSpec::Pothole(PotholeSpec::default()),
        "ramp" => RoadSpec::Ramp(RampSpec::default()),
        "chirp" => RoadSpec::Chirp(ChirpSpec::default()),
        "iso8608" => RoadSpec::Iso8608(Iso8608Spec::default()),
        _ => return None,
    })
}

/// Set field `f` of `road` to `value`. `road.type` replaces the road by the default road
/// of that kind, unless the road is of that kind already (then it is kept as it is). A
/// field the road's kind does not have is an error naming the kind's parameters.
pub fn set(road: &mut RoadSpec, f: &RoadField, value: Value) -> Result<(), Error> {
    let name = f.name;
    if name == "type" {
        if let Value::Name(kind) = value {
            if road.kind() != kind {
                if let Some(r) = default_road(kind) {
                    *road = r;
                    return Ok(());
                }
            } else {
                return Ok(());
            }
        }
        return Err(invalid(
            "road.type",
            value,
            format!(
                "a road type a sweep can vary: {}",
                SWEPT_ROAD_TYPES.join(", ")
            ),
        ));
    }
    if set_field(road, name, value) {
        return Ok(());
    }
    let kind = road.kind();
    Err(if f.kinds.contains(&kind) {
        // The kind has the field: the value is of the wrong sort (parsing prevents it).
        invalid(format!("road.{name}"), value, describe(&f.domain))
    } else {
        invalid(
            format!("road.{name}"),
            value,
            format!(
                "a parameter of the {kind} road, which has {} (road.{name} belongs to {})",
                parameters_of(kind),
                f.kinds.join(", ")
            ),
        )
    })
}

/// What a domain allows, for error messages.
pub fn describe(d: &Domain) -> String {
    match d {
        Domain::Number => "a number".into(),
        Domain::Integer => format!("a whole number from 0 to {}", super::param::MAX_EXACT),
        Domain::Names(n) => format!("one of {}", n.join(", ")),
    }
}

/// Sets the field; `false` when the road has no such field or the value is of the wrong
/// sort. Placement by distance or by time, and a sine's frequency by `omega` or by
/// speed and wavelength, exclude each other: setting one clears the other.
fn set_field(road: &mut RoadSpec, name: &str, value: Value) -> bool {
    match value {
        Value::Num(v) => set_number(road, name, v),
        Value::Int(seed) => match (road, name) {
            (RoadSpec::Iso8608(s), "seed") => {
                s.seed = seed;
                true
            }
            _ => false,
        },
        Value::Name(n) => match (road, name) {
            (RoadSpec::Bump(s), "shape") => shape(&mut s.shape, n),
            (RoadSpec::Pothole(s), "shape") => shape(&mut s.shape, n),
            (RoadSpec::Chirp(s), "sweep") => {
                s.sweep = match n {
                    "linear" => Sweep::Linear,
                    "exponential" => Sweep::Exponential,
                    _ => return false,
                };
                true
            }
            (RoadSpec::Iso8608(s), "class") => {
                s.class = n.to_string();
                true
            }
            _ => false,
        },
    }
}

fn shape(slot: &mut BumpShape, name: &str) -> bool {
    *slot = match name {
        "cosine" => BumpShape::Cosine,
        "half-sine" => BumpShape::HalfSine,
        _ => return false,
    };
    true
}

/// Placement of a bump, pothole or ramp: at a distance or at a time.
fn place(distance: &mut Option<f64>, time: &mut Option<f64>, name: &str, v: f64) -> bool {
    match name {
        "distance" => {
            *distance = Some(v);
            *time = None;
        }
        "time" => {
            *time = Some(v);
            *distance = None;
        }
        _ => return false,
    }
    true
}

fn set_number(road: &mut RoadSpec, name: &str, v: f64) -> bool {
    let slot: &mut f64 = match (road, name) {
        (RoadSpec::Sine(s), "amplitude") => &mut s.amplitude,
        (RoadSpec::Sine(s), "omega") => {
            s.omega = Some(v);
            s.speed = None;
            s.wavelength = None;
            return true;
        }
        (RoadSpec::Sine(s), "speed") => {
            s.omega = None;
            s.speed = Some(v);
            return true;
        }
        (RoadSpec::Sine(s), "wavelength") => {
            s.omega = None;
            s.wavelength = Some(v);
            return true;
        }
        (RoadSpec::Step(s), "height") => &mut s.height,
        (RoadSpec::Step(s), "time") => &mut s.time,
        (RoadSpec::Bump(s), "height") => &mut s.height,
        (RoadSpec::Bump(s), "length") => &mut s.length,
        (RoadSpec::Bump(s), "speed") => &mut s.speed,
        (RoadSpec::Bump(s), n) => return place(&mut s.distance, &mut s.time, n, v),
        (RoadSpec::Pothole(s), "depth") => &mut s.depth,
        (RoadSpec::Pothole(s), "length") => &mut s.length,
        (RoadSpec::Pothole(s), "speed") => &mut s.speed,
        (RoadSpec::Pothole(s), n) => return place(&mut s.distance, &mut s.time, n, v),
        (RoadSpec::Ramp(s), "height") => &mut s.height,
        (RoadSpec::Ramp(s), "length") => &mut s.length,
        (RoadSpec::Ramp(s), "speed") => &mut s.speed,
        (RoadSpec::Ramp(s), n) => return place(&mut s.distance, &mut s.time, n, v),
        (RoadSpec::Chirp(s), "amplitude") => &mut s.amplitude,
        (RoadSpec::Chirp(s), "f_start") => &mut s.f_start,
        (RoadSpec::Chirp(s), "f_end") => &mut s.f_end,
        (RoadSpec::Chirp(s), "sweep_time") => &mut s.sweep_time,
        (RoadSpec::Iso8608(s), "speed") => &mut s.speed,
        (RoadSpec::Iso8608(s), "length") => &mut s.length,
        (RoadSpec::Iso8608(s), "n_min") => &mut s.n_min,
        (RoadSpec::Iso8608(s), "n_max") => &mut s.n_max,
        (RoadSpec::Iso8608(s), "fade_in") => &mut s.fade_in,
        (RoadSpec::Profile(s), "speed") => &mut s.speed,
        _ => return false,
    };
    *slot = v;
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use qcar::road::ProfileSpec;

    /// A road of each kind with every optional field present.
    fn full(kind: &str) -> RoadSpec {
        match kind {
            "sine" => RoadSpec::Sine(SineSpec {
                omega: Some(1.0),
                speed: Some(1.0),
                wavelength: Some(1.0),
                ..SineSpec::default()
            }),
            "bump" => RoadSpec::Bump(BumpSpec {
                distance: Some(1.0),
                time: Some(1.0),
                ..BumpSpec::default()
            }),
            "pothole" => RoadSpec::Pothole(PotholeSpec {
                distance: Some(1.0),
                time: Some(1.0),
                ..PotholeSpec::default()
            }),
            "ramp" => RoadSpec::Ramp(RampSpec {
                distance: Some(1.0),
                time: Some(1.0),
                ..RampSpec::default()
            }),
            "profile" => RoadSpec::Profile(ProfileSpec {
                file: "p.csv".into(),
                speed: 10.0,
            }),
            k => default_road(k).expect("a swept kind"),
        }
    }

    fn sample(d: &Domain) -> Value {
        match d {
            Domain::Number => Value::Num(0.25),
            Domain::Integer => Value::Int(3),
            Domain::Names(n) => Value::Name(n[n.len() - 1]),
        }
    }

    #[test]
    fn the_table_lists_every_field_of_every_kind_and_each_can_be_set() {
        for &kind in RoadSpec::KINDS {
            let road = full(kind);
            // The fields as serialised: every field of the description.
            let toml::Value::Table(t) = toml::Value::try_from(&road).expect("serialises") else {
                panic!("{kind}: not a table");
            };
            let mut written: Vec<&str> = t
                .keys()
                .map(String::as_str)
                .filter(|k| *k != "file")
                .collect();
            written.sort_unstable();
            let mut listed: Vec<&str> = ROAD_FIELDS
                .iter()
                .filter(|f| f.kinds.contains(&kind) || (f.name == "type"))
                .map(|f| f.name)
                .collect();
            listed.sort_unstable();
            assert_eq!(written, listed, "{kind}");
            for f in ROAD_FIELDS.iter().filter(|f| f.name != "type") {
                let mut r = road.clone();
                let v = sample(&f.domain);
                let ok = set(&mut r, f, v).is_ok();
                assert_eq!(ok, f.kinds.contains(&kind), "{kind}.{}", f.name);
                if ok {
                    let toml::Value::Table(t) = toml::Value::try_from(&r).expect("serialises")
                    else {
                        panic!("{kind}: not a table");
                    };
                    let got = &t[f.name];
                    let want = match v {
                        Value::Num(x) => got.as_float() == Some(x),
                        Value::Int(i) => got.as_integer() == Some(i as i64),
                        Value::Name(n) => got.as_str() == Some(n),
                    };
                    assert!(want, "{kind}.{} = {got}", f.name);
                }
            }
        }
    }

    #[test]
    fn a_field_the_kind_lacks_is_an_error_listing_the_kinds_parameters() {
        let mut r = RoadSpec::default();
        let seed = road_field("seed").expect("known");
        match set(&mut r, seed, Value::Int(4)) {
            Err(Error::Invalid {
                field,
                value,
                allowed,
            }) => {
                assert_eq!(field, "road.seed");
                assert_eq!(value.to_string(), "4");
                assert!(
                    allowed.to_string().contains("road.amplitude, road.omega"),
                    "{allowed}"
                );
                assert!(allowed.to_string().contains("iso8608"), "{allowed}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn type_keeps_a_road_of_that_kind_and_resets_any_other() {
        let ty = road_field("type").expect("known");
        let base = RoadSpec::Sine(SineSpec {
            amplitude: 0.02,
            ..SineSpec::default()
        });
        let mut r = base.clone();
        set(&mut r, ty, Value::Name("sine")).expect("sine");
        assert_eq!(r, base);
        set(&mut r, ty, Value::Name("iso8608")).expect("iso8608");
        assert_eq!(r, RoadSpec::Iso8608(Iso8608Spec::default()));
        assert!(set(&mut r, ty, Value::Name("profile")).is_err());
    }
}

//! The road fields a sweep may vary, from the registry of road kinds
//! ([`qcar::road::KINDS`]): `road.type`, and every field of a kind except a profile's
//! file; what values each takes, and setting one on a [`RoadSpec`].

use crate::value::{Value, MAX_EXACT};
use qcar::error::{invalid, Error};
use qcar::road::{BumpShape, RoadSpec, Sweep, KINDS};

pub use qcar::road::{Domain, RoadField};

/// Road kinds `road.type` may take: every kind that can be built from its parameters
/// alone. A measured `profile` needs its file, so it is not among them (it can be the
/// base road, whose `road.speed` may vary).
pub const SWEPT_ROAD_TYPES: &[&str] = RoadSpec::KINDS_WITH_DEFAULTS;

/// `road.type`: the one road field that is no field of a kind.
pub const TYPE: RoadField = RoadField::names(
    "type",
    SWEPT_ROAD_TYPES,
    "the base road's",
    "the kind of road: a case of another kind starts from that kind's defaults",
);

/// The fields of the registry a sweep can set: all but paths (a profile's file).
fn settable() -> impl Iterator<Item = &'static RoadField> {
    KINDS
        .iter()
        .flat_map(|k| k.fields)
        .filter(|f| f.domain != Domain::Path)
}

/// The road field called `name` (without `road.`): [`TYPE`], or the registry's first
/// field of that name (a name has the same values in every kind that has it).
pub fn road_field(name: &str) -> Option<&'static RoadField> {
    if name == TYPE.name {
        return Some(&TYPE);
    }
    settable().find(|f| f.name == name)
}

/// Every road field a sweep may vary, each name once: [`TYPE`], then the registry's
/// fields in the order of its kinds.
pub fn road_fields() -> Vec<&'static RoadField> {
    let all: Vec<&'static RoadField> = settable().collect();
    let mut out: Vec<&'static RoadField> = vec![&TYPE];
    for (i, f) in all.iter().enumerate() {
        if !all[..i].iter().any(|g| g.name == f.name) {
            out.push(f);
        }
    }
    out
}

/// The kinds of road that have the field `name`.
pub fn kinds_with(name: &str) -> Vec<&'static str> {
    KINDS
        .iter()
        .filter(|k| k.field(name).is_some())
        .map(|k| k.name)
        .collect()
}

/// `true` when roads of kind `kind` have the field `name`.
fn has(kind: &str, name: &str) -> bool {
    qcar::road::kind(kind).is_some_and(|k| k.field(name).is_some())
}

/// The sweepable fields of a road kind, as `road.NAME`.
fn fields_of(kind: &str) -> Vec<String> {
    qcar::road::kind(kind)
        .map(|k| k.fields)
        .unwrap_or_default()
        .iter()
        .filter(|f| f.domain != Domain::Path)
        .map(|f| format!("road.{}", f.name))
        .collect()
}

/// The sweepable parameters of a road kind, as `road.NAME`, comma-separated.
pub fn parameters_of(kind: &str) -> String {
    fields_of(kind).join(", ")
}

/// Set field `f` of `road` to `value`. `road.type` replaces the road by the default road
/// of that kind, unless the road is of that kind already (then it is kept as it is). A
/// field the road's kind does not have is an error naming the kind's parameters.
pub fn set(road: &mut RoadSpec, f: &RoadField, value: Value) -> Result<(), Error> {
    let name = f.name;
    if name == TYPE.name {
        if let Value::Name(kind) = value {
            if road.kind() != kind {
                if let Some(r) = RoadSpec::default_of(kind) {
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
    Err(if has(kind, name) {
        // The kind has the field: the value is of the wrong sort (parsing prevents it).
        invalid(format!("road.{name}"), value, describe(&f.domain))
    } else {
        invalid(
            format!("road.{name}"),
            value,
            format!(
                "a parameter of the {kind} road, which has {} (road.{name} belongs to {})",
                parameters_of(kind),
                kinds_with(name).join(", ")
            ),
        )
    })
}

/// What a domain allows, for error messages.
pub fn describe(d: &Domain) -> String {
    match d {
        Domain::Number => "a number".into(),
        Domain::Integer => format!("a whole number from 0 to {MAX_EXACT}"),
        Domain::Names(n) => format!("one of {}", n.join(", ")),
        _ => "a value a sweep can vary".into(),
    }
}

/// The road fields a sweep may vary, kind by kind, for help texts: a line for
/// `road.type` with the kinds it takes, one per kind with its fields, then the fields
/// that take names, with their names; wrapped to [`HELP_WIDTH`] columns.
pub fn parameters_text() -> String {
    let mut out = String::new();
    let label = |name: &str| format!("  {name:17}");
    let note = "(a profile needs its file: make it the base road, profile:file=...; its \
                road.speed can vary)";
    let types = SWEPT_ROAD_TYPES.iter().copied().chain(note.split(' '));
    wrap(&mut out, &label("road.type"), types, 19);
    for k in KINDS {
        let fields = fields_of(k.name);
        wrap(
            &mut out,
            &label(k.name),
            fields.iter().map(String::as_str),
            19,
        );
    }
    let named: Vec<String> = road_fields()
        .iter()
        .filter_map(|f| match f.domain {
            Domain::Names(_) if f.name == TYPE.name => Some("road.type".to_string()),
            Domain::Names(n) => Some(format!("road.{} ({})", f.name, n.join(", "))),
            _ => None,
        })
        .collect();
    let named = format!("{}.", named.join(", "));
    let words = named.split(' ');
    wrap(&mut out, "Named values: ", words, 0);
    out
}

/// Width of [`parameters_text`]'s lines, in columns.
pub const HELP_WIDTH: usize = 90;

/// Append `prefix` and `words`, separated by spaces, as lines of at most [`HELP_WIDTH`]
/// columns (a longer word gets a line of its own), continued after `indent` spaces.
fn wrap<'a>(out: &mut String, prefix: &str, words: impl Iterator<Item = &'a str>, indent: usize) {
    let mut line = prefix.to_string();
    let mut fresh = true;
    for w in words {
        if !fresh && line.len() + 1 + w.len() > HELP_WIDTH {
            out.push_str(&line);
            out.push('\n');
            line = " ".repeat(indent);
            fresh = true;
        }
        if !fresh {
            line.push(' ');
        }
        line.push_str(w);
        fresh = false;
    }
    out.push_str(&line);
    out.push('\n');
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
            (RoadSpec::Chirp(s), "sweep") => match Sweep::from_name(n) {
                Some(w) => {
                    s.sweep = w;
                    true
                }
                None => false,
            },
            (RoadSpec::Iso8608(s), "class") => {
                s.class = n.to_string();
                true
            }
            _ => false,
        },
    }
}

fn shape(slot: &mut BumpShape, name: &str) -> bool {
    match BumpShape::from_name(name) {
        Some(s) => {
            *slot = s;
            true
        }
        None => false,
    }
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
    use qcar::road::{BumpSpec, Iso8608Spec, PotholeSpec, ProfileSpec, RampSpec, SineSpec};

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
            k => RoadSpec::default_of(k).expect("a swept kind"),
        }
    }

    fn sample(d: &Domain) -> Value {
        match d {
            Domain::Number => Value::Num(0.25),
            Domain::Integer => Value::Int(3),
            Domain::Names(n) => Value::Name(n[n.len() - 1]),
            other => panic!("{other:?} is not swept"),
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
            let mut listed: Vec<&str> = road_fields()
                .iter()
                .filter(|f| has(kind, f.name) || (f.name == "type"))
                .map(|f| f.name)
                .collect();
            listed.sort_unstable();
            assert_eq!(written, listed, "{kind}");
            for f in road_fields().into_iter().filter(|f| f.name != "type") {
                let mut r = road.clone();
                let v = sample(&f.domain);
                let ok = set(&mut r, f, v).is_ok();
                assert_eq!(ok, has(kind, f.name), "{kind}.{}", f.name);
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

    #[test]
    fn the_help_block_lists_every_kind_and_field_within_the_width() {
        let text = parameters_text();
        for line in text.lines() {
            assert!(line.len() <= HELP_WIDTH, "{line}");
        }
        for k in KINDS {
            assert!(
                text.contains(&format!("\n  {:17}road.", k.name)),
                "{}",
                k.name
            );
        }
        for f in road_fields() {
            assert!(text.contains(&format!("road.{}", f.name)), "{}", f.name);
        }
        assert!(
            text.starts_with("  road.type        sine step bump"),
            "{text}"
        );
        assert!(text.contains("road.shape (cosine, half-sine)"), "{text}");
    }
}

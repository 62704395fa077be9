//! A sweep's identity, so that resuming can tell whether a file was written by the same
//! sweep.
//!
//! The rows of a file show the design's values but not the base case: a resumed sweep
//! with another base road, duration or step, or another base value of a parameter that is
//! not varied, would write rows that look alike and mean something else. The
//! [`Fingerprint`] of a [`Plan`] is a canonical description of everything its rows depend
//! on, and a 64-bit hash of it:
//! - `qcar`: the version that wrote the rows;
//! - `vehicle`: every parameter of the base car (after preset and overrides), the force
//!   laws, their form (non-linear laws only: the linear laws have none) and the tyre
//!   contact (bilateral or unilateral);
//! - `road`: the base road as its description serialises (a measured profile by the hash
//!   of its points instead of the file's name, so a moved or renamed file of the same
//!   points is the same road, and an edited file another);
//! - `solver` (method and step), `duration`, `metrics` (in column order);
//! - `design`: its kind, parameters and size, a sampled design's ranges, method and seed,
//!   and a hash of a grid's or list's values (a long list would make a large record);
//!   an evenly spaced grid axis of more than [`MAX_HASHED`] values by its `from`, `to`
//!   and `steps` instead (`spaced`), which give its values exactly, so that a sweep of a
//!   billion steps does not spend seconds hashing them before its first case.
//!
//! The output path, the number of threads and the instruction set are not in it: they do
//! not change a row. Values are taken as resolved, not as written, so a base parameter
//! set explicitly to its preset's value is the same sweep.
//!
//! The hash is FNV-1a over a binary encoding of the description (numbers by their bits,
//! object keys sorted), so it depends on neither number formatting nor key order; std's
//! `DefaultHasher` is not used because its output may change between Rust releases, and
//! a sixteen-line FNV-1a needs no crate. It guards against mistakes, not against forgery.
//!
//! The record stored in a file ([`Fingerprint::record`]) is JSON holding the hash and the
//! description, so a refusal can name what differs.

use crate::design::{Axis, Design, Sampling};
use crate::plan::Plan;
use crate::value::Value;
use qcar::model::ModelKind;
use qcar::road::{BuiltRoad, RoadSpec};
use serde_json::{json, Map, Value as Json};

/// Version of the description's layout, part of the record.
const LAYOUT: u64 = 1;

/// A plan's canonical description and its hash (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Fingerprint {
    /// FNV-1a hash of [`Fingerprint::description`].
    pub hash: u64,
    /// What the rows depend on, as JSON.
    pub description: Json,
}

impl Plan {
    /// The plan's fingerprint: everything its rows depend on (see
    /// [`crate::fingerprint`]).
    pub fn fingerprint(&self) -> Fingerprint {
        let mut vehicle = match serde_json::to_value(self.car) {
            Ok(Json::Object(m)) => m,
            // A struct of numbers always serialises to an object.
            _ => Map::new(),
        };
        vehicle.insert("model".into(), self.spec.kind.name().into());
        if self.spec.kind == ModelKind::Nonlinear {
            vehicle.insert("form".into(), self.spec.form.name().into());
        }
        vehicle.insert("tyre".into(), self.spec.tyre.name().into());
        if let Some(strut) = &self.strut {
            vehicle.insert("elements".into(), strut.describe());
        }
        let description = json!({
            // Another release may round differently: its rows are not this one's.
            "qcar": env!("CARGO_PKG_VERSION"),
            "vehicle": vehicle,
            "road": road(&self.road, self.roads().base()),
            "solver": {
                "method": self.spec.method.name(),
                "step": self.spec.step,
            },
            "duration": self.spec.duration,
            "metrics": self.metrics.iter().map(|m| m.name()).collect::<Vec<_>>(),
            "design": design(&self.design),
        });
        let mut h = Fnv::new();
        h.json(&description);
        Fingerprint {
            hash: h.0,
            description,
        }
    }
}

impl Fingerprint {
    /// The record stored with a sweep's rows: one line of JSON,
    /// `{"layout":1,"fnv1a64":"<16 hex digits>","plan":{...}}`.
    pub fn record(&self) -> String {
        json!({
            "layout": LAYOUT,
            "fnv1a64": format!("{:016x}", self.hash),
            "plan": self.description,
        })
        .to_string()
    }

    /// Check a stored record against this fingerprint.
    pub fn check(&self, record: &str) -> Result<(), Mismatch> {
        let stored: Json = serde_json::from_str(record.trim()).map_err(|e| Mismatch {
            difference: None,
            reason: format!("its plan record is not readable JSON ({e})"),
        })?;
        let hash = stored.get("fnv1a64").and_then(Json::as_str);
        if hash == Some(format!("{:016x}", self.hash).as_str()) {
            return Ok(());
        }
        let difference = stored
            .get("plan")
            .and_then(|plan| difference("", plan, &self.description));
        let what = match (&difference, stored.get("plan")) {
            (Some(d), _) => d.clone(),
            (None, Some(_)) => "the descriptions agree but the fingerprints differ (a record \
                                edited by hand, or written by another version of qcar)"
                .into(),
            (None, None) => "its plan record holds no description".into(),
        };
        Err(Mismatch {
            difference,
            reason: format!(
                "the file was written by a different sweep: {what} (fingerprint {} in the \
                 file, {:016x} for this sweep)",
                hash.unwrap_or("none"),
                self.hash
            ),
        })
    }
}

/// Why a stored record is not a plan's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mismatch {
    /// The first part of the description that differs, with the file's value and the
    /// plan's (`None` when the record is unreadable or holds no description).
    pub difference: Option<String>,
    /// The whole reason, for an error message.
    pub reason: String,
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.reason)
    }
}

/// The base road's description; a measured profile by its points.
fn road(spec: &RoadSpec, built: &BuiltRoad) -> Json {
    let mut j = serde_json::to_value(spec).unwrap_or(Json::Null);
    if let (Json::Object(m), BuiltRoad::Profile(p)) = (&mut j, built) {
        m.remove("file");
        let mut h = Fnv::new();
        for (x, y) in p.x.iter().zip(p.y.iter()) {
            h.bytes(&x.to_bits().to_le_bytes());
            h.bytes(&y.to_bits().to_le_bytes());
        }
        m.insert("points".into(), p.x.len().into());
        m.insert("points_fnv1a64".into(), format!("{:016x}", h.0).into());
    }
    j
}

/// Most values of an evenly spaced grid axis hashed one by one into a plan's record;
/// a longer axis is described by its ends and number of steps.
pub const MAX_HASHED: u64 = 1 << 16;

/// The design's description (see the module docs).
fn design(d: &Design) -> Json {
    let params: Vec<String> = d.params().iter().map(|p| p.name()).collect();
    let digest = |values: &mut dyn Iterator<Item = Value>| {
        let mut h = Fnv::new();
        for v in values {
            match v {
                Value::Num(x) => {
                    h.bytes(&[0]);
                    h.bytes(&x.to_bits().to_le_bytes());
                }
                Value::Int(i) => {
                    h.bytes(&[1]);
                    h.bytes(&i.to_le_bytes());
                }
                Value::Name(s) => {
                    h.bytes(&[2]);
                    h.bytes(&(s.len() as u64).to_le_bytes());
                    h.bytes(s.as_bytes());
                }
            }
        }
        format!("{:016x}", h.0)
    };
    match d {
        Design::Grid { values, .. } => {
            let long = |a: &Axis| matches!(a, Axis::Spaced { steps, .. } if *steps > MAX_HASHED);
            let mut grid = json!({
                "params": params,
                "sizes": values.iter().map(Axis::len).collect::<Vec<_>>(),
                "values_fnv1a64": digest(&mut values.iter().filter(|a| !long(a)).flat_map(Axis::iter)),
            });
            let spaced: Vec<Json> = params
                .iter()
                .zip(values)
                .filter_map(|(p, a)| match a {
                    Axis::Spaced {
                        from, to, steps, ..
                    } if long(a) => {
                        Some(json!({"param": p, "from": from, "to": to, "steps": steps}))
                    }
                    _ => None,
                })
                .collect();
            // Only when there is one: every other grid's record stays as it was.
            if !spaced.is_empty() {
                grid["spaced"] = spaced.into();
            }
            json!({ "grid": grid })
        }
        Design::List { rows, .. } => json!({"list": {
            "params": params,
            "rows": rows.len(),
            "values_fnv1a64": digest(&mut rows.iter().flatten().copied()),
        }}),
        Design::Sample {
            ranges,
            n,
            method,
            seed,
            ..
        } => json!({"sample": {
            "params": params,
            "ranges": ranges,
            "n": n,
            "method": match method {
                Sampling::LatinHypercube => "lhs",
                Sampling::Random => "random",
            },
            "seed": seed,
        }}),
    }
}

/// The first place where `file` and `plan` differ, as `` `path` is X in the file, Y in
/// this sweep ``.
fn difference(path: &str, file: &Json, plan: &Json) -> Option<String> {
    if file == plan {
        return None;
    }
    if let (Json::Object(a), Json::Object(b)) = (file, plan) {
        let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
        keys.sort();
        keys.dedup();
        for k in keys {
            let sub = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            let (x, y) = (a.get(k.as_str()), b.get(k.as_str()));
            match (x, y) {
                (Some(x), Some(y)) => {
                    if let Some(d) = difference(&sub, x, y) {
                        return Some(d);
                    }
                }
                _ => {
                    let show = |v: Option<&Json>| v.map_or("absent".into(), Json::to_string);
                    return Some(format!(
                        "`{sub}` is {} in the file, {} in this sweep",
                        show(x),
                        show(y)
                    ));
                }
            }
        }
        return None;
    }
    Some(format!(
        "`{}` is {file} in the file, {plan} in this sweep",
        if path.is_empty() { "plan" } else { path }
    ))
}

/// 64-bit FNV-1a (offset basis 0xcbf29ce484222325, prime 0x100000001b3), fed bytes.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// Feed a JSON value: a tag byte per node, numbers by their bits, strings and
    /// containers with their lengths, object keys in sorted order.
    fn json(&mut self, v: &Json) {
        match v {
            Json::Null => self.bytes(&[0]),
            Json::Bool(b) => self.bytes(&[1, u8::from(*b)]),
            Json::Number(n) => {
                if let Some(u) = n.as_u64() {
                    self.bytes(&[2]);
                    self.bytes(&u.to_le_bytes());
                } else if let Some(i) = n.as_i64() {
                    self.bytes(&[3]);
                    self.bytes(&i.to_le_bytes());
                } else {
                    self.bytes(&[4]);
                    self.bytes(&n.as_f64().unwrap_or(f64::NAN).to_bits().to_le_bytes());
                }
            }
            Json::String(s) => {
                self.bytes(&[5]);
                self.bytes(&(s.len() as u64).to_le_bytes());
                self.bytes(s.as_bytes());
            }
            Json::Array(a) => {
                self.bytes(&[6]);
                self.bytes(&(a.len() as u64).to_le_bytes());
                for x in a {
                    self.json(x);
                }
            }
            Json::Object(m) => {
                self.bytes(&[7]);
                self.bytes(&(m.len() as u64).to_le_bytes());
                let mut keys: Vec<&String> = m.keys().collect();
                keys.sort();
                for k in keys {
                    self.json(&Json::String(k.clone()));
                    self.json(&m[k.as_str()]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // From the FNV reference test suite: "" and "a" and "foobar".
        for (text, want) in [
            ("", 0xcbf2_9ce4_8422_2325u64),
            ("a", 0xaf63_dc4c_8601_ec8c),
            ("foobar", 0x8594_4171_f739_67e8),
        ] {
            let mut h = Fnv::new();
            h.bytes(text.as_bytes());
            assert_eq!(h.0, want, "{text:?}");
        }
    }

    #[test]
    fn the_hash_ignores_key_order_but_not_values() {
        let hash = |v: &Json| {
            let mut h = Fnv::new();
            h.json(v);
            h.0
        };
        let a = json!({"x": 1.0, "y": [1, "a"]});
        let mut m = Map::new();
        m.insert("y".into(), json!([1, "a"]));
        m.insert("x".into(), json!(1.0));
        assert_eq!(hash(&a), hash(&Json::Object(m)));
        assert_ne!(hash(&a), hash(&json!({"x": 1.0, "y": [1, "b"]})));
        assert_ne!(
            hash(&json!(1.0)),
            hash(&json!(1)),
            "a float is not an integer"
        );
        assert_ne!(hash(&json!(["ab", "c"])), hash(&json!(["a", "bc"])));
    }

    #[test]
    fn difference_names_the_first_differing_path() {
        let file = json!({"road": {"amplitude": 0.05, "omega": 20.0}, "duration": 1.0});
        let plan = json!({"road": {"amplitude": 0.1, "omega": 20.0}, "duration": 1.0});
        assert_eq!(
            difference("", &file, &plan).as_deref(),
            Some("`road.amplitude` is 0.05 in the file, 0.1 in this sweep")
        );
        let plan = json!({"road": {"amplitude": 0.05}, "duration": 1.0});
        assert_eq!(
            difference("", &file, &plan).as_deref(),
            Some("`road.omega` is 20.0 in the file, absent in this sweep")
        );
        assert_eq!(difference("", &file, &file), None);
    }
}

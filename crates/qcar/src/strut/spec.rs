//! The strut's elements as a scenario file writes them: `[vehicle.spring]`,
//! `[vehicle.damper]`, `[vehicle.bump_stop]`, `[vehicle.rebound_stop]` and
//! `[vehicle.friction]`.
//!
//! ```toml
//! [vehicle.damper]
//! type = "digressive"          # polynomial | table | digressive
//! bump_low = 3000.0            # N s/m
//! bump_high = 900.0
//! bump_knee = 0.1              # m/s
//! rebound_low = 7000.0
//! rebound_high = 2200.0
//! rebound_knee = 0.12
//!
//! [vehicle.bump_stop]
//! gap = 0.05                   # m from the static position
//! points = [[0.0, 0.0], [0.01, 800.0], [0.02, 2600.0], [0.03, 7000.0]]
//!
//! [vehicle.spring]
//! type = "table"
//! reference = "free-length"    # static | free-length
//! file = "rig.csv"             # or points = [[deflection, force], ...]
//! ```
//!
//! Every table accepts `points` (inline `[x, force]` pairs) or `file` (a CSV file of
//! `x,force` rows, see [`crate::input::parse_pairs`]; a relative path is taken from the
//! scenario file's folder, see [`crate::scenario::VehicleSpec::resolve_files`]) and `interpolation` (`pchip`, the default, or
//! `linear`). [`KINDS`] lists each element's types and the fields each takes; the
//! parsers below and the messages naming what is allowed are made from it.

use super::{Curve, Digressive, Elements, Friction, Interpolation, Reference, Spring, Stop};
use super::{StopSide, Strut, Table};
use crate::error::{invalid, Error};
use crate::model::{Model, ModelKind, PolynomialForm};
use crate::road::join;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A field of an element type: `(name, unit, what)`.
pub type Field = (&'static str, &'static str, &'static str);

/// An element type: its name and the fields it takes.
pub type ElementType = (&'static str, &'static [Field]);

/// One element table of `[vehicle]`: its types and the fields each takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ElementKind {
    /// Table name under `[vehicle]`, e.g. `damper`.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// Its `type`s, the first the default, each with the fields it takes (besides
    /// `type`), as `(name, unit, what)`.
    pub types: &'static [ElementType],
}

const POINTS: Field = (
    "points",
    "",
    "inline [x, force] pairs, x strictly increasing",
);
const FILE: Field = ("file", "", "CSV file of x,force rows (instead of points)");
const INTERPOLATION: Field = (
    "interpolation",
    "",
    "pchip (monotone cubic, default) or linear",
);
const GAP: Field = ("gap", "m", "free travel from the static position (> 0)");
const SCALE: Field = (
    "scale",
    "",
    "factor on the force law (> 0, default 1): a firmer or softer copy of the curve",
);
const STOP_SCALE: Field = (
    "scale",
    "",
    "factor on the stiffness law (> 0, default 1; not on the damping)",
);
const DAMPING: Field = ("damping", "N s/m", "damping once engaged (>= 0, default 0)");
const DAMPING_DEPTH: Field = (
    "damping_depth",
    "m",
    "penetration over which the damping blends in (> 0, default 0.002)",
);
const REFERENCE: Field = (
    "reference",
    "",
    "static (default) or free-length: where d is measured from",
);
const PRELOAD: Field = (
    "preload",
    "N",
    "compressive force at the free length (free-length only, >= 0)",
);

const STOP_TABLE: &[Field] = &[
    GAP,
    POINTS,
    FILE,
    INTERPOLATION,
    STOP_SCALE,
    DAMPING,
    DAMPING_DEPTH,
];

const STOP_POLYNOMIAL: &[Field] = &[
    GAP,
    STOP_SCALE,
    ("k1", "N/m", "stiffness in penetration p (>= 0)"),
    ("k2", "N/m^2", "coefficient of p^2 (>= 0)"),
    ("k3", "N/m^3", "coefficient of p^3 (>= 0)"),
    DAMPING,
    DAMPING_DEPTH,
];

/// Every element table of `[vehicle]`, with its types and their fields.
pub const KINDS: &[ElementKind] = &[
    ElementKind {
        name: "spring",
        description: "main spring: force against deflection d (extension positive)",
        types: &[
            ("polynomial", &[REFERENCE, PRELOAD, SCALE]),
            (
                "table",
                &[POINTS, FILE, INTERPOLATION, REFERENCE, PRELOAD, SCALE],
            ),
        ],
    },
    ElementKind {
        name: "damper",
        description: "damper: force against relative velocity w (rebound positive)",
        types: &[
            ("polynomial", &[SCALE]),
            ("table", &[POINTS, FILE, INTERPOLATION, SCALE]),
            (
                "digressive",
                &[
                    SCALE,
                    ("bump_low", "N s/m", "bump damping below the knee (> 0)"),
                    ("bump_high", "N s/m", "bump damping above the knee (>= 0)"),
                    ("bump_knee", "m/s", "bump knee velocity (> 0)"),
                    (
                        "rebound_low",
                        "N s/m",
                        "rebound damping below the knee (> 0)",
                    ),
                    (
                        "rebound_high",
                        "N s/m",
                        "rebound damping above the knee (>= 0)",
                    ),
                    ("rebound_knee", "m/s", "rebound knee velocity (> 0)"),
                ],
            ),
        ],
    },
    ElementKind {
        name: "bump_stop",
        description: "bump stop: engages at d = -gap, force against penetration",
        types: &[("polynomial", STOP_POLYNOMIAL), ("table", STOP_TABLE)],
    },
    ElementKind {
        name: "rebound_stop",
        description: "rebound stop: engages at d = +gap, force against penetration",
        types: &[("polynomial", STOP_POLYNOMIAL), ("table", STOP_TABLE)],
    },
    ElementKind {
        name: "friction",
        description: "strut friction F0 tanh(w / v0)",
        types: &[(
            "coulomb",
            &[
                ("force", "N", "breakaway force F0 (> 0)"),
                (
                    "velocity_scale",
                    "m/s",
                    "smoothing velocity v0 (> 0, default 0.01)",
                ),
            ],
        )],
    },
];

/// The kind named `name` in [`KINDS`].
fn kind(name: &str) -> &'static ElementKind {
    KINDS.iter().find(|k| k.name == name).unwrap_or(&KINDS[0])
}

/// One element table as written: every field any type takes, all optional; which apply
/// is checked against [`KINDS`] by type.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementSpec {
    /// The element's type (see [`KINDS`]); default its first.
    #[serde(default, rename = "type", skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// Inline `[x, force]` points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<Vec<f64>>>,
    /// CSV file of `x,force` rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<PathBuf>,
    /// `pchip` or `linear`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<Interpolation>,
    /// The table of `points` or `file` already built (by
    /// [`crate::scenario::VehicleSpec::build_tables`]), used in their place: many
    /// variants of one vehicle then share one copy of each curve. Never read or written.
    #[serde(skip)]
    pub table: Option<Table>,
    /// Factor on the element's force law (a stop's stiffness law), default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// Spring reference.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// Spring preload, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preload: Option<f64>,
    /// Stop gap, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap: Option<f64>,
    /// Stop stiffness, N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    /// Stop coefficient of p^2, N/m^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k2: Option<f64>,
    /// Stop coefficient of p^3, N/m^3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k3: Option<f64>,
    /// Stop damping, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Stop damping blend depth, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_depth: Option<f64>,
    /// Digressive bump damping below the knee, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bump_low: Option<f64>,
    /// Digressive bump damping above the knee, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bump_high: Option<f64>,
    /// Digressive bump knee, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bump_knee: Option<f64>,
    /// Digressive rebound damping below the knee, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rebound_low: Option<f64>,
    /// Digressive rebound damping above the knee, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rebound_high: Option<f64>,
    /// Digressive rebound knee, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rebound_knee: Option<f64>,
    /// Friction breakaway force, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<f64>,
    /// Friction smoothing velocity, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_scale: Option<f64>,
}

impl ElementSpec {
    /// The fields given, by name, with whether each is set.
    fn given(&self) -> [(&'static str, bool); 21] {
        [
            ("points", self.points.is_some() || self.table.is_some()),
            ("scale", self.scale.is_some()),
            ("file", self.file.is_some()),
            ("interpolation", self.interpolation.is_some()),
            ("reference", self.reference.is_some()),
            ("preload", self.preload.is_some()),
            ("gap", self.gap.is_some()),
            ("k1", self.k1.is_some()),
            ("k2", self.k2.is_some()),
            ("k3", self.k3.is_some()),
            ("damping", self.damping.is_some()),
            ("damping_depth", self.damping_depth.is_some()),
            ("bump_low", self.bump_low.is_some()),
            ("bump_high", self.bump_high.is_some()),
            ("bump_knee", self.bump_knee.is_some()),
            ("rebound_low", self.rebound_low.is_some()),
            ("rebound_high", self.rebound_high.is_some()),
            ("rebound_knee", self.rebound_knee.is_some()),
            ("force", self.force.is_some()),
            ("velocity_scale", self.velocity_scale.is_some()),
            ("type", self.kind.is_some()),
        ]
    }

    /// The type, checked against element `element`'s, and its fields; a field given
    /// that the type does not take is an error naming both.
    fn check_type(&self, element: &str, prefix: &str) -> Result<&'static str, Error> {
        let k = kind(element);
        // Points or a file without a type make a table, where the element takes one.
        let tabulated = (self.points.is_some() || self.file.is_some() || self.table.is_some())
            && k.types.iter().any(|t| t.0 == "table");
        let default = if tabulated { "table" } else { k.types[0].0 };
        let name = self.kind.as_deref().unwrap_or(default);
        let Some((ty, fields)) = k.types.iter().find(|(t, _)| *t == name) else {
            return Err(invalid(
                join(prefix, "type"),
                name,
                crate::error::Allowed::OneOf(k.types.iter().map(|t| t.0.to_string()).collect()),
            ));
        };
        for (field, set) in self.given() {
            if set && field != "type" && !fields.iter().any(|f| f.0 == field) {
                let takes: Vec<&str> = fields.iter().map(|f| f.0).collect();
                return Err(invalid(
                    join(prefix, field),
                    "given",
                    format!(
                        "nothing: {element} type = \"{ty}\" takes {}",
                        if takes.is_empty() {
                            "no other fields".to_string()
                        } else {
                            takes.join(", ")
                        }
                    ),
                ));
            }
        }
        Ok(ty)
    }

    /// Build the table of element `element` (named `prefix` in errors) from its `points`
    /// or `file` into [`ElementSpec::table`], when it is a table and not built yet.
    pub(crate) fn build_table(&mut self, element: &str, prefix: &str) -> Result<(), Error> {
        if self.check_type(element, prefix)? == "table" && self.table.is_none() {
            let table = self.table(prefix, abscissa(element))?;
            self.table = Some(table);
            self.points = None;
            self.file = None;
        }
        Ok(())
    }

    /// The table of `points` or `file`, `what` naming the abscissa (`velocity`, m/s).
    fn table(&self, prefix: &str, what: (&str, &str)) -> Result<Table, Error> {
        if let Some(t) = &self.table {
            return Ok(t.clone());
        }
        let interpolation = self.interpolation.unwrap_or_default();
        let (x, y) = match (&self.points, &self.file) {
            (Some(_), Some(file)) => {
                return Err(invalid(
                    join(prefix, "file"),
                    file.display(),
                    "either points or file, not both",
                ))
            }
            (None, None) => {
                return Err(invalid(
                    prefix,
                    "a table without points",
                    format!("points = [[{}, force], ...] or file = \"....csv\"", what.0),
                ))
            }
            (Some(points), None) => {
                let field = join(prefix, "points");
                let mut x = Vec::with_capacity(points.len());
                let mut y = Vec::with_capacity(points.len());
                for (i, p) in points.iter().enumerate() {
                    if p.len() != 2 {
                        return Err(invalid(
                            format!("{field}[{i}]"),
                            format!("{p:?}"),
                            format!("a pair [{} {}, force N]", what.0, what.1),
                        ));
                    }
                    x.push(p[0]);
                    y.push(p[1]);
                }
                let t =
                    Table::new(x, y, interpolation).map_err(|e| e.for_points(&field, what.0))?;
                return Ok(t);
            }
            (None, Some(file)) => {
                let text =
                    crate::input::read_text(file, crate::input::MAX_INPUT_BYTES).map_err(|e| {
                        invalid(
                            join(prefix, "file"),
                            file.display(),
                            format!(
                                "a readable CSV file of {},force rows (reading it failed: {e})",
                                what.0
                            ),
                        )
                    })?;
                crate::input::parse_pairs(&text, file, [what.0, "force"], what.1, true)?
            }
        };
        Table::new(x, y, interpolation).map_err(|e| e.for_points(&join(prefix, "file"), what.0))
    }
}

/// A number in field `name` of table `prefix`, checked by `ok`, described by `allowed`.
/// The field's full name is formed for an error only: a sweep builds a strut for every
/// case, and the names of fields that pass cost more than their checks.
fn number(
    (prefix, name): (&str, &str),
    v: Option<f64>,
    default: Option<f64>,
    ok: fn(f64) -> bool,
    allowed: &str,
) -> Result<f64, Error> {
    match v.or(default) {
        Some(x) if x.is_finite() && ok(x) => Ok(x),
        Some(x) => Err(invalid(join(prefix, name), x, allowed)),
        None => Err(invalid(
            join(prefix, name),
            "missing",
            format!("{allowed} (required)"),
        )),
    }
}

/// `curve` times the `scale` of its element `s` (checked: > 0 and finite), unchanged
/// when none is given.
fn scaled(curve: Curve, s: &ElementSpec, prefix: &str) -> Result<Curve, Error> {
    match s.scale {
        None => Ok(curve),
        Some(f) => {
            let f = number((prefix, "scale"), Some(f), None, positive, "a factor > 0")?;
            Ok(curve.scaled(f))
        }
    }
}

/// What a table of element `element` is a function of, with its unit.
fn abscissa(element: &str) -> (&'static str, &'static str) {
    match element {
        "damper" => ("velocity", "m/s"),
        "bump_stop" | "rebound_stop" => ("penetration", "m"),
        _ => ("deflection", "m"),
    }
}

/// The fields of the elements that a sweep can vary, as `element.field`: every
/// element's `scale` and every stop's `gap` (see [`swept_field`]).
pub const SWEPT_FIELDS: [&str; 2] = ["scale", "gap"];

/// A field of an element that a sweep can vary: the element's name in [`KINDS`] and the
/// field, with its unit and meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweptField {
    /// The element, e.g. `damper`.
    pub element: &'static str,
    /// The field, its unit and what it is.
    pub field: &'static Field,
}

impl SweptField {
    /// `element.field`, e.g. `bump_stop.gap`.
    pub fn name(&self) -> String {
        format!("{}.{}", self.element, self.field.0)
    }
}

/// Every element field a sweep can vary ([`SWEPT_FIELDS`] of each element of [`KINDS`]
/// that takes them), in [`KINDS`] order.
pub fn swept_fields() -> Vec<SweptField> {
    let mut out: Vec<SweptField> = Vec::new();
    for k in KINDS {
        for name in SWEPT_FIELDS {
            let field = k
                .types
                .iter()
                .flat_map(|t| t.1.iter())
                .find(|f| f.0 == name);
            if let Some(field) = field {
                out.push(SweptField {
                    element: k.name,
                    field,
                });
            }
        }
    }
    out
}

/// The element field named `name` (`damper.scale`), if a sweep can vary it.
pub fn swept_field(name: &str) -> Option<SweptField> {
    swept_fields().into_iter().find(|f| f.name() == name)
}

fn positive(x: f64) -> bool {
    x > 0.0
}

fn non_negative(x: f64) -> bool {
    x >= 0.0
}

/// The strut's element tables of a `[vehicle]` table, as written, in [`KINDS`] order
/// (`spring`, `damper`, `bump_stop`, `rebound_stop`, `friction`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StrutSpec<'a> {
    /// Each table, `None` where not given.
    pub tables: [Option<&'a ElementSpec>; 5],
}

impl<'a> StrutSpec<'a> {
    /// The table of element `name`.
    fn get(&self, name: &str) -> Option<&'a ElementSpec> {
        let i = KINDS.iter().position(|k| k.name == name)?;
        self.tables.get(i).copied().flatten()
    }

    /// Whether any element table is given: then the vehicle is a strut.
    pub fn is_empty(&self) -> bool {
        self.tables.iter().all(Option::is_none)
    }

    /// The first element given, named as a field (`vehicle.damper`) with its type
    /// (`damper.table`), for refusals by consumers that take polynomial laws only.
    pub fn first_element(&self, prefix: &str) -> Option<(String, String)> {
        KINDS.iter().zip(self.tables).find_map(|(k, spec)| {
            spec.map(|s| {
                let ty = s.check_type(k.name, "").unwrap_or("?");
                (join(prefix, k.name), format!("{}.{ty}", k.name))
            })
        })
    }

    /// Validate into a [`Strut`] on `model` (whose polynomial laws stand in for a spring
    /// or damper not given); `None` when no element is given. `prefix` names the vehicle
    /// table in errors (`vehicle`).
    pub fn build(&self, model: &Model, prefix: &str) -> Result<Option<Strut>, Error> {
        if self.is_empty() {
            return Ok(None);
        }
        let car = &model.car;
        let nonlinear = model.kind == ModelKind::Nonlinear;
        let sign_preserving = model.form == PolynomialForm::SignPreserving;
        let poly = |c: [f64; 4]| Curve::Polynomial {
            coefficients: if nonlinear { c } else { [c[0], 0.0, 0.0, 0.0] },
            sign_preserving,
        };
        let spring_poly = poly([car.k1, car.k2, car.k3, car.k4]);
        let damper_poly = poly([car.c1, car.c2, car.c3, 0.0]);

        let spring = match self.get("spring") {
            None => Spring {
                law: spring_poly,
                reference: Reference::Static,
                preload: 0.0,
            },
            Some(s) => {
                let p = join(prefix, "spring");
                let ty = s.check_type("spring", &p)?;
                let reference = s.reference.unwrap_or_default();
                let preload = number(
                    (&p, "preload"),
                    s.preload,
                    Some(0.0),
                    non_negative,
                    "a force >= 0 N",
                )?;
                if reference == Reference::Static && preload != 0.0 {
                    return Err(invalid(
                        join(&p, "preload"),
                        preload,
                        "nothing about the static position (a preload applies with reference = \"free-length\")",
                    ));
                }
                let law = match ty {
                    "table" => Curve::Table(s.table(&p, ("deflection", "m"))?),
                    _ => spring_poly,
                };
                Spring {
                    law: scaled(law, s, &p)?,
                    reference,
                    preload,
                }
            }
        };
        let damper = match self.get("damper") {
            None => damper_poly,
            Some(s) => {
                let p = join(prefix, "damper");
                let law = match s.check_type("damper", &p)? {
                    "table" => Curve::Table(s.table(&p, ("velocity", "m/s"))?),
                    "digressive" => {
                        let f = |n: &str, v: Option<f64>, ok: fn(f64) -> bool, a: &str| {
                            number((&p, n), v, None, ok, a)
                        };
                        Curve::Digressive(Digressive {
                            bump_low: f("bump_low", s.bump_low, positive, "a damping > 0 N s/m")?,
                            bump_high: f(
                                "bump_high",
                                s.bump_high,
                                non_negative,
                                "a damping >= 0 N s/m",
                            )?,
                            bump_knee: f("bump_knee", s.bump_knee, positive, "a velocity > 0 m/s")?,
                            rebound_low: f(
                                "rebound_low",
                                s.rebound_low,
                                positive,
                                "a damping > 0 N s/m",
                            )?,
                            rebound_high: f(
                                "rebound_high",
                                s.rebound_high,
                                non_negative,
                                "a damping >= 0 N s/m",
                            )?,
                            rebound_knee: f(
                                "rebound_knee",
                                s.rebound_knee,
                                positive,
                                "a velocity > 0 m/s",
                            )?,
                        })
                    }
                    _ => damper_poly,
                };
                scaled(law, s, &p)?
            }
        };
        let stop = |name: &str, side: StopSide| -> Result<Option<Stop>, Error> {
            let Some(s) = self.get(name) else {
                return Ok(None);
            };
            let p = join(prefix, name);
            let ty = s.check_type(name, &p)?;
            let gap = number(
                (&p, "gap"),
                s.gap,
                None,
                positive,
                "a gap > 0 m from the static position",
            )?;
            let stiffness = if ty == "table" {
                let t = s.table(&p, ("penetration", "m"))?;
                if t.x()[0] != 0.0 {
                    return Err(invalid(
                        format!("{}[0]", join(&p, "points")),
                        t.x()[0],
                        "a first point at penetration 0 (with force 0)",
                    ));
                }
                if let Some(i) = (1..t.y().len()).find(|&i| t.y()[i] < t.y()[i - 1]) {
                    return Err(invalid(
                        format!("{}[{i}]", join(&p, "points")),
                        t.y()[i],
                        format!("a force >= the previous point's {} N (a stop stiffens as it is compressed)", t.y()[i - 1]),
                    ));
                }
                Curve::Table(t)
            } else {
                let k = |n: &str, v: Option<f64>| {
                    number((&p, n), v, Some(0.0), non_negative, "a coefficient >= 0")
                };
                let c = [k("k1", s.k1)?, k("k2", s.k2)?, k("k3", s.k3)?, 0.0];
                if c.iter().all(|&v| v == 0.0) {
                    return Err(invalid(
                        join(&p, "k1"),
                        0.0,
                        "a stiffness: at least one of k1, k2, k3 > 0",
                    ));
                }
                Curve::Polynomial {
                    coefficients: c,
                    sign_preserving: false,
                }
            };
            Ok(Some(Stop {
                side,
                gap,
                stiffness: scaled(stiffness, s, &p)?,
                damping: number(
                    (&p, "damping"),
                    s.damping,
                    Some(0.0),
                    non_negative,
                    "a damping >= 0 N s/m",
                )?,
                damping_depth: number(
                    (&p, "damping_depth"),
                    s.damping_depth,
                    Some(0.002),
                    positive,
                    "a depth > 0 m",
                )?,
            }))
        };
        let bump_stop = stop("bump_stop", StopSide::Bump)?;
        let rebound_stop = stop("rebound_stop", StopSide::Rebound)?;
        let friction = match self.get("friction") {
            None => None,
            Some(s) => {
                let p = join(prefix, "friction");
                s.check_type("friction", &p)?;
                Some(Friction {
                    force: number((&p, "force"), s.force, None, positive, "a force > 0 N")?,
                    velocity_scale: number(
                        (&p, "velocity_scale"),
                        s.velocity_scale,
                        Some(0.01),
                        positive,
                        "a velocity > 0 m/s",
                    )?,
                })
            }
        };
        let elements = Elements {
            spring,
            damper,
            bump_stop,
            rebound_stop,
            friction,
        };
        Strut::new(car, model.form, elements, prefix).map(Some)
    }
}

//! The study as data: a TOML description of vehicles, roads and solvers, validated once
//! into a [`Study`] of runnable cases.

use super::{Case, Entry, Study};
use qcar::error::{invalid, Error};
use qcar::model::ModelKind;
use qcar::road::RoadSpec;
use qcar::scenario::{MethodKind, Scenario, SolverSpec, VehicleSpec};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;

/// The reference study's description, shipped as `scenarios/study.toml`.
pub const BUILTIN_TOML: &str = include_str!("../data/study.toml");

/// A study: every vehicle over every road, each with the linear and the non-linear model,
/// solved by the study's method and by a reference method on one output grid.
///
/// ```toml
/// duration = 5.0
/// [solver]
/// method = "rk4"
/// step = 0.005
/// [reference]
/// method = "dopri5"
/// rtol = 1e-10
/// [[vehicles]]
/// name = "car"
/// preset = "car-nl"
/// [[roads]]
/// name = "sine"
/// type = "sine"
/// omega = 30.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudySpec {
    /// Optional title, shown in outputs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Simulated time of every case, s (> 0). Default 5.
    #[serde(default = "default_duration")]
    pub duration: f64,
    /// Output interval shared by both solvers, s. Default: the RK4 step of `[solver]`, or
    /// 0.005 s when `[solver]` is adaptive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_step: Option<f64>,
    /// The method under study. Default: RK4 at 0.005 s (the study's).
    #[serde(default)]
    pub solver: SolverSpec,
    /// The reference method the first is measured against. Default: DOPRI5 with
    /// rtol 1e-10 and atol 1e-12.
    #[serde(default = "default_reference")]
    pub reference: SolverSpec,
    /// The vehicles (at least one). Each is run with both models, so its own `model`
    /// must be left out.
    pub vehicles: Vec<StudyVehicle>,
    /// The roads (at least one).
    pub roads: Vec<StudyRoad>,
}

/// One `[[vehicles]]` entry: a name, and the same keys as a scenario's `[vehicle]` table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyVehicle {
    /// Short unique name, e.g. `car`; matched against the study's reported values.
    pub name: String,
    /// Longer name for reports. Default: the name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Preset, form and parameter overrides.
    #[serde(flatten)]
    pub spec: VehicleSpec,
}

/// One `[[roads]]` entry: a name, and the same keys as a scenario's `[road]` table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyRoad {
    /// Short unique name, e.g. `sine`; matched against the study's reported values.
    pub name: String,
    /// Longer name for reports. Default: the road's description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// The road.
    #[serde(flatten)]
    pub spec: RoadSpec,
}

/// The file as parsed, before each list entry is split into its name and its spec.
///
/// Entries are read as plain tables and then deserialised one by one, rather than with
/// `#[serde(flatten)]`, because flattening would silently accept misspelt keys and drop
/// the key's name from type errors.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    #[serde(default)]
    name: Option<String>,
    #[serde(default = "default_duration")]
    duration: f64,
    #[serde(default)]
    output_step: Option<f64>,
    #[serde(default, deserialize_with = "qcar::input::table")]
    solver: SolverSpec,
    #[serde(default = "default_reference", deserialize_with = "qcar::input::table")]
    reference: SolverSpec,
    vehicles: Vec<toml::Table>,
    roads: Vec<toml::Table>,
}

/// Split a list entry into its `name`, its `label` and the rest as a `T`.
fn entry<T: DeserializeOwned>(
    origin: &str,
    prefix: &str,
    mut table: toml::Table,
) -> Result<(String, Option<String>, T), Error> {
    let mut text = |key: &str, required: bool| match table.remove(key) {
        Some(toml::Value::String(s)) => Ok(Some(s)),
        None if !required => Ok(None),
        None => Err(invalid(
            format!("{prefix}.{key}"),
            "(missing)",
            "a short name, e.g. name = \"car\"",
        )),
        Some(other) => Err(invalid(
            format!("{prefix}.{key}"),
            other.to_string(),
            "a string",
        )),
    };
    let name = text("name", true)?.unwrap_or_default();
    let label = text("label", false)?;
    let spec = from_table(table).map_err(|e| parse_error(origin, prefix, &name, e))?;
    Ok((name, label, spec))
}

fn from_table<T: DeserializeOwned>(table: toml::Table) -> Result<T, toml::de::Error> {
    toml::Value::Table(table).try_into::<T>()
}

fn parse_error(origin: &str, prefix: &str, name: &str, e: toml::de::Error) -> Error {
    Error::Parse {
        origin: origin.to_string(),
        message: format!(
            "in {prefix} ({name:?}): {}",
            e.to_string().trim_end().replace('\n', " ")
        ),
    }
}

/// A road entry. The known kinds are deserialised straight into their own spec, so
/// that a type error names its key (serde's internally tagged enums lose it); any other
/// kind goes through [`RoadSpec`]'s own deserialiser.
fn road_entry(origin: &str, prefix: &str, table: toml::Table) -> Result<StudyRoad, Error> {
    let (name, label, mut rest) = entry::<toml::Table>(origin, prefix, table)?;
    let spec = match rest.get("type").and_then(|t| t.as_str()) {
        Some("sine") => {
            rest.remove("type");
            from_table(rest).map(RoadSpec::Sine)
        }
        Some("step") => {
            rest.remove("type");
            from_table(rest).map(RoadSpec::Step)
        }
        _ => from_table(rest),
    }
    .map_err(|e| parse_error(origin, prefix, &name, e))?;
    Ok(StudyRoad { name, label, spec })
}

fn default_duration() -> f64 {
    5.0
}

fn default_reference() -> SolverSpec {
    SolverSpec {
        method: MethodKind::Dopri5,
        rtol: Some(1e-10),
        atol: Some(1e-12),
        ..SolverSpec::default()
    }
}

/// The two models every vehicle is run with, in table order.
pub const MODELS: [ModelKind; 2] = [ModelKind::Linear, ModelKind::Nonlinear];

impl StudySpec {
    /// Parse a TOML study. `origin` (a path, say) prefixes error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, Error> {
        let raw: RawStudy = toml::from_str(text).map_err(|e| Error::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let vehicles = raw
            .vehicles
            .into_iter()
            .enumerate()
            .map(|(i, t)| {
                let (name, label, spec) = entry(origin, &format!("vehicles[{i}]"), t)?;
                Ok(StudyVehicle { name, label, spec })
            })
            .collect::<Result<_, Error>>()?;
        let roads = raw
            .roads
            .into_iter()
            .enumerate()
            .map(|(i, t)| road_entry(origin, &format!("roads[{i}]"), t))
            .collect::<Result<_, Error>>()?;
        Ok(Self {
            name: raw.name,
            duration: raw.duration,
            output_step: raw.output_step,
            solver: raw.solver,
            reference: raw.reference,
            vehicles,
            roads,
        })
    }

    /// Read and parse a TOML study file. A vehicle's element tables given by a relative
    /// `file` are read from the study file's folder, as a scenario's are.
    pub fn from_file(path: &std::path::Path) -> Result<Self, Error> {
        let text =
            qcar::input::read_text(path, qcar::input::MAX_INPUT_BYTES).map_err(|source| {
                Error::Io {
                    path: path.to_path_buf(),
                    source,
                }
            })?;
        let mut spec = Self::from_toml(&text, &path.display().to_string())?;
        if let Some(dir) = path.parent() {
            spec.resolve_files(dir);
        }
        Ok(spec)
    }

    /// Take every vehicle's relative element `file` from `dir` (the study file's folder;
    /// see [`VehicleSpec::resolve_files`]).
    pub fn resolve_files(&mut self, dir: &std::path::Path) {
        for v in &mut self.vehicles {
            v.spec.resolve_files(dir);
        }
    }

    /// The reference study as shipped in `scenarios/study.toml`.
    pub fn builtin() -> Result<Self, Error> {
        Self::from_toml(BUILTIN_TOML, "scenarios/study.toml")
    }

    /// Validate everything and build the runnable [`Study`]. Field names in errors are
    /// those of the file: `vehicles[1].k1`, `roads[0].omega`, `reference.rtol`, ...
    pub fn to_study(&self) -> Result<Study, Error> {
        let vehicles = self.entries_of_vehicles()?;
        let roads = self.entries_of_roads()?;
        let fixed = self.solver.to_method("solver")?;
        let reference = self.reference.to_method("reference")?;
        let output_step = self
            .output_step
            .unwrap_or(fixed.fixed_step().unwrap_or(0.005));
        let mut cases = Vec::with_capacity(vehicles.len() * roads.len() * MODELS.len());
        for (vi, v) in self.vehicles.iter().enumerate() {
            for (ri, r) in self.roads.iter().enumerate() {
                for kind in MODELS {
                    let scenario = |solver: &SolverSpec| Scenario {
                        name: None,
                        duration: self.duration,
                        output_step: Some(output_step),
                        vehicle: VehicleSpec {
                            model: Some(kind),
                            ..v.spec.clone()
                        },
                        road: r.spec.clone(),
                        solver: solver.clone(),
                    };
                    let fixed = scenario(&self.solver).to_setup()?;
                    let reference = scenario(&self.reference)
                        .to_setup()
                        .map_err(|e| rename_solver(e, "reference"))?;
                    // A vehicle with real elements: its linear case is the strut
                    // linearised about the static position.
                    let (fixed, reference, strut) = match (kind, fixed.strut.is_some()) {
                        (ModelKind::Linear, true) => {
                            let model = fixed.linearised();
                            let linear = |s: qcar::simulation::Setup| qcar::Simulation {
                                model,
                                ..s.simulation
                            };
                            (linear(fixed), linear(reference), None)
                        }
                        _ => (fixed.simulation, reference.simulation, fixed.strut),
                    };
                    cases.push(Case {
                        vehicle: vi,
                        road: ri,
                        kind,
                        fixed,
                        reference,
                        strut,
                    });
                }
            }
        }
        Ok(Study {
            name: self.name.clone(),
            vehicles,
            roads,
            cases,
            method: fixed.describe(),
            reference_method: reference.describe(),
        })
    }

    fn entries_of_vehicles(&self) -> Result<Vec<Entry>, Error> {
        if self.vehicles.is_empty() {
            return Err(invalid("vehicles", "[]", "at least one [[vehicles]] entry"));
        }
        let mut seen = HashSet::new();
        let mut out = Vec::with_capacity(self.vehicles.len());
        for (i, v) in self.vehicles.iter().enumerate() {
            let prefix = format!("vehicles[{i}]");
            check_name(&prefix, &v.name, &mut seen)?;
            if let Some(m) = v.spec.model {
                return Err(invalid(
                    format!("{prefix}.model"),
                    m.name(),
                    "nothing: a study runs every vehicle with both the linear and the non-linear model",
                ));
            }
            let model = v.spec.to_model(&prefix)?;
            let preset = v.spec.preset.as_deref().unwrap_or("car");
            let description = if model.car.has_nonlinear_terms() {
                format!("preset {preset}, {} polynomials", model.form.name())
            } else {
                format!("preset {preset}, no higher-order terms")
            };
            out.push(Entry {
                name: v.name.clone(),
                label: v.label.clone().unwrap_or_else(|| v.name.clone()),
                description,
            });
        }
        Ok(out)
    }

    fn entries_of_roads(&self) -> Result<Vec<Entry>, Error> {
        if self.roads.is_empty() {
            return Err(invalid("roads", "[]", "at least one [[roads]] entry"));
        }
        let mut seen = HashSet::new();
        let mut out = Vec::with_capacity(self.roads.len());
        for (i, r) in self.roads.iter().enumerate() {
            let prefix = format!("roads[{i}]");
            check_name(&prefix, &r.name, &mut seen)?;
            r.spec.build(&prefix)?;
            let description = r.spec.describe();
            out.push(Entry {
                name: r.name.clone(),
                label: r.label.clone().unwrap_or_else(|| description.clone()),
                description,
            });
        }
        Ok(out)
    }
}

/// Names become file names and table keys: short, unique, and made of letters, digits,
/// `-` and `_`.
fn check_name(prefix: &str, name: &str, seen: &mut HashSet<String>) -> Result<(), Error> {
    let ok = !name.is_empty()
        && name.len() <= 40
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if !ok {
        return Err(invalid(
            format!("{prefix}.name"),
            format!("{name:?}"),
            "1 to 40 letters, digits, '-' or '_'",
        ));
    }
    if !seen.insert(name.to_string()) {
        return Err(invalid(
            format!("{prefix}.name"),
            format!("{name:?}"),
            "a name not used by another entry of the list",
        ));
    }
    Ok(())
}

/// A scenario error about `solver.*` is about the study's `reference.*` table when the
/// scenario was built from it.
fn rename_solver(e: Error, table: &str) -> Error {
    match e {
        Error::Invalid {
            field,
            value,
            allowed,
        } => Error::Invalid {
            field: match field.strip_prefix("solver.") {
                Some(rest) => format!("{table}.{rest}"),
                None => field,
            },
            value,
            allowed,
        },
        other => other,
    }
}

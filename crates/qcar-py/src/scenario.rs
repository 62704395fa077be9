//! Python arguments as the library's scenario: a vehicle's overrides, a road's fields,
//! a solver and a horizon, gathered into [`qcar::Overrides`] and applied to the default
//! scenario, as every front end does.

use crate::errors::{invalid, Raise};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use qcar::error::Allowed;
use qcar::model::{ModelKind, PolynomialForm, TyreContact};
use qcar::road::RoadSpec;
use qcar::scenario::MethodKind;
use qcar::{Overrides, Scenario};

/// A vehicle as the Python `Vehicle` holds it: a preset, optional force laws and tyre
/// contact, and parameter values set over the preset's.
#[derive(Debug, Clone, FromPyObject)]
#[pyo3(from_item_all)]
pub struct VehicleArgs {
    preset: Option<String>,
    model: Option<String>,
    form: Option<String>,
    tyre: Option<String>,
    set: Vec<(String, f64)>,
    /// The strut's element tables: each name (`damper`, `bump_stop`, ...) with its
    /// fields as JSON.
    elements: Vec<(String, String)>,
}

/// The value among `candidates` whose `name` is `text`, else an error about `field`
/// listing the names.
fn named<T: Copy>(
    field: &str,
    text: &str,
    candidates: &[T],
    name: fn(T) -> &'static str,
) -> PyResult<T> {
    candidates
        .iter()
        .copied()
        .find(|&c| name(c) == text)
        .ok_or_else(|| {
            let names = candidates.iter().map(|&c| name(c).to_string()).collect();
            invalid(field, text, Allowed::OneOf(names))
        })
}

/// The solver method called `text`.
pub fn method(text: &str) -> PyResult<MethodKind> {
    let all = [MethodKind::Rk4, MethodKind::Dopri5, MethodKind::Exact];
    named("solver", text, &all, MethodKind::name)
}

impl VehicleArgs {
    /// The overrides this vehicle gives (every other field empty).
    pub fn overrides(&self) -> PyResult<Overrides> {
        let model = self
            .model
            .as_deref()
            .map(|m| {
                named(
                    "model",
                    m,
                    &[ModelKind::Linear, ModelKind::Nonlinear],
                    ModelKind::name,
                )
            })
            .transpose()?;
        let forms = [PolynomialForm::Literal, PolynomialForm::SignPreserving];
        let form = self
            .form
            .as_deref()
            .map(|f| named("form", f, &forms, PolynomialForm::name))
            .transpose()?;
        let tyres = [TyreContact::Bilateral, TyreContact::Unilateral];
        let tyre = self
            .tyre
            .as_deref()
            .map(|t| named("tyre", t, &tyres, TyreContact::name))
            .transpose()?;
        let elements = self
            .elements
            .iter()
            .map(|(name, json)| {
                // The same deserialiser as a scenario file's tables: unknown keys and
                // wrong shapes are refused, named by the element.
                let spec: qcar::strut::ElementSpec = serde_json::from_str(json).map_err(|e| {
                    crate::errors::to_py(qcar::Error::Parse {
                        origin: name.clone(),
                        message: e.to_string(),
                    })
                })?;
                Ok((name.clone(), spec))
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Overrides {
            preset: self.preset.clone(),
            model,
            form,
            tyre,
            set: self.set.clone(),
            elements,
            ..Overrides::default()
        })
    }

    /// The default scenario with this vehicle, validated as far as the vehicle goes
    /// (its elements too: their files read, the statics solved).
    pub fn model(&self) -> PyResult<qcar::model::Model> {
        let s = Scenario::default().with(&self.overrides()?).py()?;
        let model = s.vehicle.to_model("vehicle").py()?;
        s.vehicle.elements().build(&model, "vehicle").py()?;
        Ok(model)
    }

    /// The model the linear analyses see: with real elements, the strut linearised about
    /// the static position; else the vehicle's own model.
    pub fn linear_model(&self) -> PyResult<qcar::model::Model> {
        let s = Scenario::default().with(&self.overrides()?).py()?;
        let model = s.vehicle.to_model("vehicle").py()?;
        Ok(match s.vehicle.elements().build(&model, "vehicle").py()? {
            Some(strut) => qcar::model::Model::linear(strut.linearised(&model.car)),
            None => model,
        })
    }
}

/// A road given as its kind and fields (`{"type": "sine", "amplitude": 0.15}`), read by
/// the same deserialiser as a scenario file's `[road]` table.
pub fn road(fields: &Bound<'_, PyDict>) -> PyResult<RoadSpec> {
    let mut table = toml::Table::new();
    for (k, v) in fields.iter() {
        let key: String = k.extract()?;
        let value = if v.is_instance_of::<PyBool>() {
            toml::Value::Boolean(v.extract()?)
        } else if v.is_instance_of::<PyInt>() {
            toml::Value::Integer(v.extract()?)
        } else if v.is_instance_of::<PyFloat>() {
            toml::Value::Float(v.extract()?)
        } else if v.is_instance_of::<PyString>() {
            toml::Value::String(v.extract()?)
        } else {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "road field {key} must be a number or a name, got {}",
                v.get_type().name()?
            )));
        };
        table.insert(key, value);
    }
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| {
            crate::errors::to_py(qcar::Error::Parse {
                origin: "road".into(),
                message: e.message().to_string(),
            })
        })
}

/// The road of a one-line text (`"sine:amplitude=0.15,omega=30"`) as its fields, with
/// `type`, as a scenario file would hold them.
#[pyfunction]
pub fn parse_road(py: Python<'_>, text: &str) -> PyResult<Py<PyAny>> {
    let spec = RoadSpec::parse(text).py()?;
    crate::convert::serialised(py, &spec)
}

/// Solver settings and horizon, each `None` for the scenario's default.
#[derive(Debug, Clone, Default, FromPyObject)]
#[pyo3(from_item_all)]
pub struct SolverArgs {
    solver: Option<String>,
    step: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    max_step: Option<f64>,
    duration: Option<f64>,
    output_step: Option<f64>,
}

/// The scenario of a vehicle, a road and solver settings, not yet validated.
pub fn scenario(vehicle: &VehicleArgs, road: RoadSpec, solver: &SolverArgs) -> PyResult<Scenario> {
    let overrides = Overrides {
        road: Some(road),
        method: solver.solver.as_deref().map(method).transpose()?,
        step: solver.step,
        rtol: solver.rtol,
        atol: solver.atol,
        max_step: solver.max_step,
        duration: solver.duration,
        output_step: solver.output_step,
        ..vehicle.overrides()?
    };
    Scenario::default().with(&overrides).py()
}

/// Check a road's fields (as [`road`] reads them) and describe it in one line.
#[pyfunction]
pub fn check_road(fields: &Bound<'_, PyDict>) -> PyResult<String> {
    let spec = road(fields)?;
    spec.build("road").py()?;
    Ok(spec.describe())
}

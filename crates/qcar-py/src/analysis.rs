//! The vehicle's own analyses and the library's reference data: presets, parameters,
//! road kinds, metrics, modes and frequency response.

use crate::convert::serialised;
use crate::errors::Raise;
use crate::scenario::VehicleArgs;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use qcar::frf::{linear_at, FrfPoint, TRANSMISSIBILITIES};
use qcar::model::{PARAMETERS, PRESETS};
use qcar::road::Domain;

/// Every vehicle parameter: name, unit, description, in display order.
#[pyfunction]
pub fn parameters() -> Vec<(&'static str, &'static str, &'static str)> {
    PARAMETERS
        .iter()
        .map(|p| (p.name, p.unit, p.description))
        .collect()
}

/// The built-in vehicles: name, description, default model and every parameter.
#[pyfunction]
pub fn presets(py: Python<'_>) -> PyResult<Py<PyAny>> {
    let list = PyList::empty(py);
    for p in PRESETS {
        let d = PyDict::new(py);
        d.set_item("name", p.name)?;
        d.set_item("description", p.description)?;
        d.set_item("model", p.default_model.name())?;
        d.set_item("parameters", serialised(py, &p.car)?)?;
        list.append(d)?;
    }
    Ok(list.into_any().unbind())
}

/// The vehicle validated: its model, form, tyre and every parameter's value.
#[pyfunction]
pub fn resolve_vehicle(py: Python<'_>, vehicle: VehicleArgs) -> PyResult<Py<PyAny>> {
    let m = vehicle.model()?;
    serialised(py, &m)
}

/// The strut's element tables of the library's registry (`qcar::strut::KINDS`): for
/// each its name, description and types, each type with its fields (name, unit, what).
#[pyfunction]
pub fn element_kinds(py: Python<'_>) -> PyResult<Py<PyAny>> {
    let list = PyList::empty(py);
    for k in qcar::strut::KINDS {
        let d = PyDict::new(py);
        d.set_item("name", k.name)?;
        d.set_item("description", k.description)?;
        let types = PyDict::new(py);
        for (ty, fields) in k.types {
            types.set_item(*ty, fields.to_vec())?;
        }
        d.set_item("types", types)?;
        list.append(d)?;
    }
    Ok(list.into_any().unbind())
}

/// The road kinds of the library's registry: for each its name, description and fields
/// (name, unit, kind of value, default, documentation, names taken).
#[pyfunction]
pub fn road_kinds(py: Python<'_>) -> PyResult<Py<PyAny>> {
    let list = PyList::empty(py);
    for k in qcar::road::KINDS {
        let fields = PyList::empty(py);
        for f in k.fields {
            let (domain, names): (&str, Vec<&str>) = match f.domain {
                Domain::Number => ("number", vec![]),
                Domain::Integer => ("integer", vec![]),
                Domain::Names(n) => ("name", n.to_vec()),
                Domain::Path => ("path", vec![]),
                _ => ("other", vec![]),
            };
            let d = PyDict::new(py);
            d.set_item("name", f.name)?;
            d.set_item("unit", f.unit)?;
            d.set_item("domain", domain)?;
            d.set_item("default", f.default)?;
            d.set_item("doc", f.doc)?;
            d.set_item("names", names)?;
            fields.append(d)?;
        }
        let d = PyDict::new(py);
        d.set_item("name", k.name)?;
        d.set_item("description", k.description)?;
        d.set_item("fields", fields)?;
        list.append(d)?;
    }
    Ok(list.into_any().unbind())
}

/// The batch engine's metrics: name, unit, description.
#[pyfunction]
pub fn metrics() -> Vec<(&'static str, &'static str, &'static str)> {
    qcar_batch::Metric::ALL
        .iter()
        .map(|m| (m.name(), m.unit(), m.description()))
        .collect()
}

/// Body bounce and wheel hop of the vehicle's linear part (a strut linearised about the
/// static position).
#[pyfunction]
pub fn modes(py: Python<'_>, vehicle: VehicleArgs) -> PyResult<Py<PyAny>> {
    let m = vehicle.linear_model()?;
    let modes = qcar::modal::modes(&m.car).py()?;
    serialised(py, &modes)
}

/// Linear transmissibilities at `frequencies` (Hz): a dict of arrays, `frequency` first,
/// then `sprung_phase` and each transmissibility computed, with their units.
#[pyfunction]
pub fn frf<'py>(
    py: Python<'py>,
    vehicle: VehicleArgs,
    frequencies: PyReadonlyArray1<'py, f64>,
    weighted: bool,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let m = vehicle.linear_model()?;
    let f = frequencies.as_slice()?.to_vec();
    let points = py.detach(|| linear_at(&m, &f, weighted)).py()?;
    let (columns, units) = (PyDict::new(py), PyDict::new(py));
    let column = |name: &str, unit: &str, get: &dyn Fn(&FrfPoint) -> f64| -> PyResult<()> {
        let v: Vec<f64> = points.iter().map(get).collect();
        columns.set_item(name, v.into_pyarray(py))?;
        units.set_item(name, unit)
    };
    column("frequency", "Hz", &|p| p.frequency)?;
    column("sprung_phase", "deg", &|p| p.sprung_phase_deg)?;
    for t in TRANSMISSIBILITIES
        .iter()
        .filter(|t| t.is_in(&points) || points.is_empty())
    {
        if t.name == "weighted_acceleration" && !weighted {
            continue;
        }
        column(t.name, t.unit, &|p| t.at(p))?;
    }
    Ok((columns, units))
}

/// Indices of the Pareto front of `(x, y)`, both minimised (NaN points ignored), in
/// increasing `x`: qcar-sweep's front, as `qcar sweep --map` marks it.
#[pyfunction]
pub fn pareto_front(
    x: PyReadonlyArray1<'_, f64>,
    y: PyReadonlyArray1<'_, f64>,
) -> PyResult<Vec<usize>> {
    let (x, y) = (x.as_slice()?, y.as_slice()?);
    if x.len() != y.len() {
        return Err(crate::errors::invalid(
            "y",
            y.len(),
            format!("as many values as x ({})", x.len()),
        ));
    }
    let points: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).collect();
    Ok(qcar_sweep::pareto::front(&points))
}

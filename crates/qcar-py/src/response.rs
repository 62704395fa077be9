//! `run`: one quarter car over one road, and its response.

use crate::convert::serialised;
use crate::errors::{invalid, Raise};
use crate::scenario::{road, scenario, SolverArgs, VehicleArgs};
use numpy::ndarray::ArrayView1;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use qcar::metrics::iso2631::Weighting;
use qcar::metrics::{analyse, MetricsOptions, WeightingMethod};
use qcar::{Response, Signal};
use std::time::Instant;

/// A simulated response, owned here; its arrays are views of its memory.
#[pyclass(module = "qcar._qcar", name = "RawResponse", frozen)]
pub struct RawResponse {
    response: Response,
    name: Option<String>,
    engine_seconds: f64,
}

/// A read-only numpy view of `data`, which `owner` keeps alive.
fn view<'py>(data: &[f64], owner: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    // SAFETY: `data` lives in the frozen `RawResponse` that `owner` is, which the array
    // keeps alive as its base; nothing mutates it, and the array is marked read-only.
    let array = unsafe { PyArray1::borrow_from_array(&ArrayView1::from(data), owner) };
    array.getattr("flags")?.setattr("writeable", false)?;
    Ok(array)
}

#[pymethods]
impl RawResponse {
    /// Output times, s.
    fn time<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        view(&slf.get().response.time, slf.clone().into_any())
    }

    /// The samples of the signal called `name` (see `signals()`).
    fn signal<'py>(slf: &Bound<'py, Self>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = Signal::from_name(name).ok_or_else(|| {
            let names = Signal::ALL.iter().map(|s| s.name().to_string()).collect();
            invalid("signal", name, qcar::error::Allowed::OneOf(names))
        })?;
        view(slf.get().response.get(s), slf.clone().into_any())
    }

    /// The summary `qcar run --json` writes: model, road, solver, and each signal's
    /// extremes, peak and r.m.s.
    fn summary(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let v = qcar::io::summary_json(&self.response, self.name.as_deref());
        crate::convert::json(py, &v)
    }

    /// The ride metrics (comfort, road holding, travel), as `qcar run --json` gives them.
    #[pyo3(signature = (weighting = "wk", method = "exact"))]
    fn metrics(&self, py: Python<'_>, weighting: &str, method: &str) -> PyResult<Py<PyAny>> {
        let mut opts = MetricsOptions::default();
        opts.comfort.weighting = match weighting {
            "wk" => Weighting::Wk,
            "wd" => Weighting::Wd,
            other => return Err(invalid("weighting", other, "wk or wd")),
        };
        opts.comfort.method = match method {
            "exact" => WeightingMethod::Exact,
            "digital" => WeightingMethod::Digital,
            other => return Err(invalid("method", other, "exact or digital")),
        };
        let m = py.detach(|| analyse(&self.response, &opts)).py()?;
        serialised(py, &m)
    }

    /// Road, solver and model, described.
    fn describe(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let r = &self.response;
        let d = PyDict::new(py);
        d.set_item("road", &r.road)?;
        d.set_item("solver", &r.solver)?;
        d.set_item("model", serialised(py, &r.model)?)?;
        d.set_item("steps", r.stats.steps)?;
        Ok(d.into_any().unbind())
    }

    /// Time the library took: building the scenario from the arguments, validating it
    /// and simulating, s.
    fn engine_seconds(&self) -> f64 {
        self.engine_seconds
    }

    /// Number of output samples.
    fn __len__(&self) -> usize {
        self.response.len()
    }
}

/// Run one scenario: the vehicle's overrides, the road's fields and the solver settings
/// over the default scenario, validated by the library, then simulated with the GIL
/// released.
#[pyfunction]
pub fn run(
    py: Python<'_>,
    vehicle: VehicleArgs,
    road_fields: &Bound<'_, PyDict>,
    solver: SolverArgs,
) -> PyResult<RawResponse> {
    let start = Instant::now();
    let s = scenario(&vehicle, road(road_fields)?, &solver)?;
    let sim = s.to_setup().py()?;
    let response = py.detach(|| sim.run()).py()?;
    Ok(RawResponse {
        response,
        name: s.name,
        engine_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Every signal: name, symbol, unit and description, in column order.
#[pyfunction]
pub fn signals() -> Vec<(&'static str, &'static str, &'static str, &'static str)> {
    Signal::ALL
        .iter()
        .map(|s| (s.name(), s.symbol(), s.unit(), s.description()))
        .collect()
}

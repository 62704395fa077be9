//! qcar's Python extension module, `qcar._qcar`: a thin front end over the library
//! crates. Python arguments become the library's own descriptions (overrides of a
//! scenario, a road's fields, a sweep's design) and its errors Python exceptions, in
//! one place ([`errors`]); the package `qcar` (in `python/qcar`) wraps this module in
//! documented, typed classes.

use pyo3::prelude::*;

mod analysis;
mod convert;
mod errors;
mod response;
mod scenario;
mod study;
mod sweep;

#[pymodule]
fn _qcar(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<response::RawResponse>()?;
    m.add_class::<sweep::PyPlan>()?;
    m.add_function(wrap_pyfunction!(response::run, m)?)?;
    m.add_function(wrap_pyfunction!(response::signals, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::parse_road, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::check_road, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::parameters, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::presets, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::resolve_vehicle, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::road_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::element_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::metrics, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::modes, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::frf, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::pareto_front, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::plan, m)?)?;
    m.add_function(wrap_pyfunction!(study::study, m)?)?;
    Ok(())
}

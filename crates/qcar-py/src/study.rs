//! `study`: the reference study (or a variant's file), written as the program writes it.

use crate::errors::to_py;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use qcar_study::{StudyError, StudyRun, StudySpec};
use std::path::PathBuf;

fn study_error(e: StudyError) -> PyErr {
    match e {
        StudyError::Qcar(e) => to_py(e),
        StudyError::Case(c) => {
            pyo3::exceptions::PyRuntimeError::new_err(format!("{c}: {}", c.source))
        }
        other => pyo3::exceptions::PyRuntimeError::new_err(other.to_string()),
    }
}

/// Run the study of `config` (TOML text; default the reference study) and write its
/// report, tables, figures and time series into `out`. Returns the report's path, the
/// files written (path relative to `out`, what it holds) and the text summary.
#[pyfunction]
#[pyo3(signature = (out, config = None))]
pub fn study<'py>(
    py: Python<'py>,
    out: PathBuf,
    config: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = match config {
        Some(text) => StudySpec::from_toml(&text, "config").map_err(to_py)?,
        None => StudySpec::builtin().map_err(to_py)?,
    };
    let study = spec.to_study().map_err(to_py)?;
    let (written, text) = py.detach(|| {
        let run = StudyRun::of(spec, study).map_err(study_error)?;
        let written = run.write(&out).map_err(study_error)?;
        Ok::<_, PyErr>((written, qcar_study::text::render(&run.results)))
    })?;
    let d = PyDict::new(py);
    d.set_item("report", written.report)?;
    d.set_item("files", written.files)?;
    d.set_item("text", text)?;
    Ok(d)
}

//! The one place where the library's errors become Python exceptions.
//!
//! The library names fields as a scenario or sweep file does (`vehicle.k1`,
//! `solver.step`, `grid.c1`, `sample.ranges.c1`); here they are worded as the keyword
//! arguments of the Python API (`k1`, `step`, `grid['c1']`, `ranges['c1']`).

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// The keyword (or keyword and key) a library field is given by in Python.
pub fn python_field(field: &str) -> String {
    let field = field.strip_prefix("base.").unwrap_or(field);
    let keyed = |prefix: &str, name: &str| format!("{prefix}['{name}']");
    if let Some(name) = field.strip_prefix("grid.") {
        return keyed("grid", name);
    }
    if let Some(name) = field.strip_prefix("sample.ranges.") {
        return keyed("ranges", name);
    }
    if let Some(rest) = field.strip_prefix("list.") {
        return rest.to_string();
    }
    match field {
        "sample.ranges" => "ranges".into(),
        "sample.n" => "n".into(),
        "sample.seed" => "seed".into(),
        "sample.method" => "sample".into(),
        "solver.method" => "solver".into(),
        "vehicle" => "parameter".into(),
        f => match (f.strip_prefix("vehicle."), f.strip_prefix("solver.")) {
            (Some(name), _) | (_, Some(name)) => name.to_string(),
            _ => f.to_string(),
        },
    }
}

/// `text` with every field of a file (`vehicle.model`, `solver.step`) worded as its
/// Python keyword, for the library's descriptions of what is allowed.
fn python_words(text: &str) -> String {
    text.split(' ')
        .map(|word| {
            let start = word
                .find(|c: char| c.is_ascii_alphabetic())
                .unwrap_or(word.len());
            let end = word[start..]
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
                .map_or(word.len(), |e| start + e);
            let core = word[start..end].trim_end_matches('.');
            let end = start + core.len();
            let prefixed = ["vehicle.", "solver.", "sample.", "grid.", "base."]
                .iter()
                .any(|p| core.starts_with(p));
            if prefixed {
                format!("{}{}{}", &word[..start], python_field(core), &word[end..])
            } else {
                word.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The Python exception for a library error.
pub fn to_py(e: qcar::Error) -> PyErr {
    Python::attach(|py| match exception(py, e) {
        Ok(err) | Err(err) => err,
    })
}

fn exception(py: Python<'_>, e: qcar::Error) -> PyResult<PyErr> {
    let errors = py.import("qcar._errors")?;
    Ok(match e {
        qcar::Error::Invalid {
            field,
            value,
            allowed,
        } => {
            let field = python_field(&field);
            let (value, allowed) = (value.to_string(), python_words(&allowed.to_string()));
            let msg = format!("invalid {field} = {value}: expected {allowed}");
            let class = errors.getattr("InvalidArgument")?;
            PyErr::from_value(class.call1((msg, field, value, allowed))?)
        }
        qcar::Error::Diverged { t, state, bound } => {
            let msg = qcar::Error::Diverged { t, state, bound }.to_string();
            let class = errors.getattr("DivergenceError")?;
            PyErr::from_value(class.call1((msg, t, state.to_vec(), bound))?)
        }
        qcar::Error::Solve(qcar::solver::SolveError::Diverged { t, state }) => {
            let msg = format!("simulation diverged at t = {t:.6} s: state = {state:?}");
            let class = errors.getattr("DivergenceError")?;
            PyErr::from_value(class.call1((msg, t, state, f64::NAN))?)
        }
        qcar::Error::NotResumable { path, differs } => PyValueError::new_err(format!(
            "{} cannot be continued: it was not written by the same sweep ({differs}); \
             write elsewhere, or remove it",
            path.display()
        )),
        qcar::Error::Unsupported { field, element } => PyValueError::new_err(format!(
            "the batch engine supports polynomial laws only; `{element}` ({}) needs qcar.run",
            python_field(&field)
        )),
        e @ (qcar::Error::Parse { .. } | qcar::Error::NonFinite { .. }) => {
            PyValueError::new_err(e.to_string())
        }
        e @ qcar::Error::Io { .. } => {
            let cause = std::error::Error::source(&e)
                .map(|s| format!(": {s}"))
                .unwrap_or_default();
            PyOSError::new_err(format!("{e}{cause}"))
        }
        other => PyRuntimeError::new_err(other.to_string()),
    })
}

/// A library result as a Python one.
pub trait Raise<T> {
    /// The value, or the error as a Python exception.
    fn py(self) -> PyResult<T>;
}

impl<T> Raise<T> for Result<T, qcar::Error> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// An [`qcar::Error::Invalid`] made here, about a Python keyword.
pub fn invalid(
    field: &str,
    value: impl Into<qcar::error::Value>,
    allowed: impl Into<qcar::error::Allowed>,
) -> PyErr {
    to_py(qcar::error::invalid(field, value, allowed))
}

//! `sweep`: a design through qcar-sweep's runner, its rows gathered into columns.
//!
//! The run happens on a thread of its own with the GIL released; the calling thread
//! wakes every few milliseconds to report progress and to let Python handle signals, so
//! Ctrl-C (KeyboardInterrupt) sets the runner's cancel flag and the sweep stops within
//! a slice of cases.

use crate::errors::{invalid, to_py, Raise};
use crate::scenario::{road, scenario, SolverArgs, VehicleArgs};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyString};
use qcar::road::Domain;
use qcar_batch::Metric;
use qcar_sweep::{Design, Outcome, Plan, Progress, Rows, RunOptions, Sampling, Value};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// How often the waiting thread wakes to check for signals and report progress.
const POLL: Duration = Duration::from_millis(20);

/// Most worker threads `threads` accepts (as the program's `--threads`).
const MAX_THREADS: usize = 1024;

/// A design as the Python keywords give it: grid axes in order, or a sample.
#[derive(Debug, FromPyObject)]
#[pyo3(from_item_all)]
pub struct DesignArgs<'py> {
    grid: Option<Vec<(String, Vec<Bound<'py, PyAny>>)>>,
    sample: Option<String>,
    n: Option<i64>,
    seed: u64,
    ranges: Option<Vec<(String, (f64, f64))>>,
}

/// A value of a grid axis in the text form the library reads (`{}` writes the shortest
/// text that reads back as the same number).
fn value_text(name: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    let field = format!("grid['{name}']");
    if v.is_instance_of::<PyBool>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{field} values must be numbers or names, got a bool ({v})"
        )));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(format!("{}", v.extract::<f64>()?));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(format!("{i}"));
    }
    if v.is_instance_of::<PyString>() {
        let s: String = v.extract()?;
        if s.is_empty() || s.contains([',', '=', ':']) {
            return Err(invalid(&field, s.as_str(), "a name, without , = or :"));
        }
        return Ok(s);
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(format!("{x}"));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "{field} values must be numbers or names, got {}",
        v.get_type().name()?
    )))
}

impl DesignArgs<'_> {
    fn design(&self, base_kind: &str) -> PyResult<Design> {
        let sampled = self.sample.is_some() || self.n.is_some() || self.ranges.is_some();
        match (&self.grid, sampled) {
            (Some(_), true) => Err(invalid(
                "grid",
                "a grid and a sample",
                "either grid={...} or a sample (sample=, n=, ranges=), not both",
            )),
            (None, false) => Err(invalid(
                "grid",
                "None",
                "a design: grid={name: values, ...}, or sample=\"lhs\" with n= and ranges=",
            )),
            (Some(axes), false) => {
                let texts = axes
                    .iter()
                    .map(|(name, values)| {
                        if values.is_empty() {
                            let field = format!("grid['{name}']");
                            return Err(invalid(&field, "[]", "at least one value"));
                        }
                        let v = values
                            .iter()
                            .map(|v| value_text(name, v))
                            .collect::<PyResult<Vec<_>>>()?;
                        Ok(format!("{name}={}", v.join(",")))
                    })
                    .collect::<PyResult<Vec<_>>>()?;
                Design::grid_from_text(&texts, base_kind).py()
            }
            (None, true) => {
                let n = self
                    .n
                    .ok_or_else(|| invalid("n", "None", "the number of sampled cases, >= 1"))?;
                let method = match self.sample.as_deref().unwrap_or("lhs") {
                    "lhs" => Sampling::LatinHypercube,
                    "random" => Sampling::Random,
                    other => return Err(invalid("sample", other, "lhs or random")),
                };
                let ranges: Vec<String> = self
                    .ranges
                    .iter()
                    .flatten()
                    .map(|(name, (lo, hi))| format!("{name}={lo}:{hi}"))
                    .collect();
                Design::sample_from_text(&ranges, n, method, self.seed, base_kind).py()
            }
        }
    }
}

/// Names as codes into a list of categories, in order of first appearance.
#[derive(Debug, Default)]
struct Coded {
    codes: Vec<i32>,
    categories: Vec<String>,
    index: HashMap<String, i32>,
}

impl Coded {
    fn push(&mut self, name: &str) {
        let code = match self.index.get(name) {
            Some(&c) => c,
            None => {
                let c = self.categories.len() as i32;
                self.categories.push(name.to_string());
                self.index.insert(name.to_string(), c);
                c
            }
        };
        self.codes.push(code);
    }
}

/// One parameter's column.
#[derive(Debug)]
enum Column {
    Number(Vec<f64>),
    Integer(Vec<i64>),
    Name(Coded),
}

/// The rows of a sweep, by column.
#[derive(Debug)]
struct Columns {
    case: Vec<i64>,
    params: Vec<Column>,
    metrics: Vec<Vec<f64>>,
    status: Coded,
}

impl Columns {
    fn new(plan: &Plan, capacity: usize) -> Self {
        let params = plan
            .design
            .params()
            .iter()
            .map(|p| match p.domain() {
                Domain::Integer => Column::Integer(Vec::with_capacity(capacity)),
                Domain::Names(_) => Column::Name(Coded::default()),
                _ => Column::Number(Vec::with_capacity(capacity)),
            })
            .collect();
        let mut status = Coded::default();
        status.push("ok");
        status.codes.clear();
        Self {
            case: Vec::with_capacity(capacity),
            params,
            metrics: vec![Vec::with_capacity(capacity); plan.metrics.len()],
            status,
        }
    }

    fn push(&mut self, rows: &Rows, metrics: &[Metric]) {
        for (case, values, outcome) in rows.iter() {
            self.case.push(case as i64);
            for (col, v) in self.params.iter_mut().zip(values) {
                match (col, v) {
                    (Column::Number(c), Value::Num(x)) => c.push(*x),
                    (Column::Integer(c), Value::Int(i)) => c.push(*i as i64),
                    (Column::Name(c), Value::Name(n)) => c.push(n),
                    (Column::Number(c), other) => {
                        c.push(other.to_string().parse().unwrap_or(f64::NAN))
                    }
                    (Column::Integer(c), other) => c.push(other.to_string().parse().unwrap_or(-1)),
                    (Column::Name(c), other) => c.push(&other.to_string()),
                }
            }
            match outcome {
                Outcome::Done(m) => {
                    for (col, &k) in self.metrics.iter_mut().zip(metrics) {
                        col.push(m.get(k));
                    }
                    self.status.codes.push(0);
                }
                other => {
                    // A diverged case has no metrics: missing values, as pandas reads
                    // the program's empty CSV cells and Parquet nulls.
                    for col in &mut self.metrics {
                        col.push(f64::NAN);
                    }
                    self.status.push(&other.status());
                }
            }
        }
    }

    /// As Python objects: a dict of columns (arrays; names as `(codes, categories)`).
    fn into_py<'py>(self, py: Python<'py>, plan: &Plan) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("case", self.case.into_pyarray(py))?;
        let coded = |c: Coded| -> PyResult<Bound<'py, PyAny>> {
            Ok((c.codes.into_pyarray(py), c.categories)
                .into_pyobject(py)?
                .into_any())
        };
        for (p, col) in plan.design.params().iter().zip(self.params) {
            let v = match col {
                Column::Number(c) => c.into_pyarray(py).into_any(),
                Column::Integer(c) => c.into_pyarray(py).into_any(),
                Column::Name(c) => coded(c)?,
            };
            d.set_item(p.name(), v)?;
        }
        for (m, col) in plan.metrics.iter().zip(self.metrics) {
            d.set_item(m.name(), col.into_pyarray(py))?;
        }
        d.set_item("status", coded(self.status)?)?;
        Ok(d)
    }
}

/// A validated sweep, ready to run (and to be sent to another process as its inputs).
#[pyclass(module = "qcar._qcar", name = "Plan", frozen)]
pub struct PyPlan {
    plan: Plan,
}

/// Validate a sweep: the base scenario (vehicle, road, solver), the design and metrics.
#[pyfunction]
#[pyo3(signature = (vehicle, road_fields, solver, design, metrics = None))]
pub fn plan(
    vehicle: VehicleArgs,
    road_fields: &Bound<'_, PyDict>,
    solver: SolverArgs,
    design: DesignArgs<'_>,
    metrics: Option<Vec<String>>,
) -> PyResult<PyPlan> {
    let base = scenario(&vehicle, road(road_fields)?, &solver)?;
    let design = design.design(base.road.kind())?;
    let metrics = match metrics {
        Some(m) => qcar_sweep::parse_metrics(&m, "metrics").py()?,
        None => Metric::ALL.to_vec(),
    };
    let plan = Plan::new(&base, design, metrics).py()?;
    Ok(PyPlan { plan })
}

#[pymethods]
impl PyPlan {
    /// Number of cases.
    fn __len__(&self) -> usize {
        self.plan.design.len()
    }

    /// Column names, as the program's CSV header.
    fn columns(&self) -> Vec<String> {
        self.plan.columns()
    }

    /// The SI unit of each vehicle parameter and metric column, as JSON (the text the
    /// program's Parquet files hold under `qcar.units`).
    fn units(&self) -> String {
        let mut map = serde_json::Map::new();
        for p in self.plan.design.params() {
            if let Some(q) = qcar::model::PARAMETERS.iter().find(|q| q.name == p.name()) {
                map.insert(p.name(), q.unit.into());
            }
        }
        for m in &self.plan.metrics {
            map.insert(m.name().into(), m.unit().into());
        }
        serde_json::Value::Object(map).to_string()
    }

    /// The plan's record (canonical JSON with its hash), as a sweep file stores it.
    fn record(&self) -> String {
        self.plan.fingerprint().record()
    }

    /// Parameter names and their value kinds (`number`, `integer`, `name`).
    fn params(&self) -> Vec<(String, &'static str)> {
        self.plan
            .design
            .params()
            .iter()
            .map(|p| {
                let kind = match p.domain() {
                    Domain::Integer => "integer",
                    Domain::Names(_) => "name",
                    _ => "number",
                };
                (p.name(), kind)
            })
            .collect()
    }

    /// Metric names, in column order.
    fn metrics(&self) -> Vec<&'static str> {
        self.plan.metrics.iter().map(|m| m.name()).collect()
    }

    /// Run cases `start..end` (default: all) on `threads` worker threads (default:
    /// every core), calling `progress(done, total)` from the calling thread as chunks
    /// finish. Returns the columns.
    #[pyo3(signature = (start = 0, end = None, threads = None, progress = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        start: usize,
        end: Option<usize>,
        threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let plan = &self.plan;
        let total = plan.design.len();
        let end = end.unwrap_or(total);
        if end > total {
            return Err(invalid(
                "end",
                end,
                format!("at most the number of cases, {total}"),
            ));
        }
        if start >= end {
            return Err(invalid("start", start, format!("below end = {end}")));
        }
        let pool = match threads {
            None => None,
            Some(t) if (1..=MAX_THREADS).contains(&t) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?,
            ),
            Some(t) => {
                return Err(invalid(
                    "threads",
                    t,
                    format!("1 to {MAX_THREADS} worker threads"),
                ))
            }
        };
        let opts = RunOptions {
            // A part of the design is one chunk, whose rows end where it ends; the
            // chunk computed after it is cancelled as it starts (see the sink).
            chunk: if end < total { end - start } else { 0 },
            ..RunOptions::default()
        };
        let cancel = opts.cancel.clone();
        let reached_end = AtomicBool::new(false);
        let done = AtomicUsize::new(start);
        let mut columns = Columns::new(plan, end - start);
        let waiting = std::thread::current();
        let outcome = std::thread::scope(|s| -> PyResult<Result<Progress, qcar::Error>> {
            let columns = &mut columns;
            let (cancel, reached_end, done) = (&cancel, &reached_end, &done);
            let worker = s.spawn(move || {
                let mut work = || {
                    qcar_sweep::run_rows(plan, start, &opts, |rows, p| {
                        columns.push(rows, &plan.metrics);
                        done.store(p.done.min(end), Ordering::Relaxed);
                        if p.done >= end && end < total {
                            reached_end.store(true, Ordering::Relaxed);
                            cancel.store(true, Ordering::Relaxed);
                        }
                        Ok(())
                    })
                };
                let r = match &pool {
                    Some(p) => p.install(work),
                    None => work(),
                };
                waiting.unpark();
                r
            });
            let mut reported = usize::MAX;
            loop {
                py.detach(|| std::thread::park_timeout(POLL));
                let finished = worker.is_finished();
                let polled = py.check_signals().and_then(|()| {
                    let d = done.load(Ordering::Relaxed);
                    match &progress {
                        Some(cb) if d != reported => {
                            reported = d;
                            cb.call1((d - start, end - start)).map(drop)
                        }
                        _ => Ok(()),
                    }
                });
                if let Err(e) = polled {
                    cancel.store(true, Ordering::Relaxed);
                    // The runner stops within a slice of cases.
                    let _ = py.detach(|| worker.join());
                    return Err(e);
                }
                if finished {
                    break;
                }
            }
            py.detach(|| worker.join()).map_err(|_| {
                pyo3::exceptions::PyRuntimeError::new_err("the sweep's worker panicked")
            })
        })?;
        let p = outcome.map_err(to_py)?;
        if p.cancelled && !reached_end.load(Ordering::Relaxed) {
            return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
                "sweep cancelled",
            ));
        }
        if let Some(cb) = &progress {
            cb.call1((end - start, end - start))?;
        }
        columns.into_py(py, plan)
    }
}

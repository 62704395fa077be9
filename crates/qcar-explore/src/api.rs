//! The explorer's JSON API, as functions of a request's body: no HTTP here, so that the
//! answers can be tested, and reused, without a server.
//!
//! A request names its values as a scenario file does (`vehicle.k1`, `road.amplitude`,
//! `solver.step`), and every value is checked by the library's own validation
//! ([`Scenario::to_simulation`], [`FrfOptions::validate`]); the explorer adds only
//! bounds on the work one request may ask for ([`Limits`]). Every error is an
//! [`ApiError`] naming the field at fault, which the page shows beside its control.
//!
//! - [`meta`]: what the page builds its controls from: parameters with units and slider
//!   ranges, presets, the road kinds of the library's registry with their fields,
//!   solvers, signals, comfort bands and the limits;
//! - [`run`]: one scenario simulated, with its ride metrics (as `qcar run --json` writes
//!   them), its modes and its linear frequency response;
//! - [`export`]: the scenario as the TOML file `qcar run -c` reads;
//! - [`import`]: a TOML scenario file as the JSON scenario the page holds.

use qcar::error::{Allowed, Value};
use qcar::frf::{self, FrfOptions, FrfPoint, SteppedSineOptions};
use qcar::metrics::comfort::Reaction;
use qcar::metrics::{analyse, MetricsOptions};
use qcar::model::{Model, ModelKind, PolynomialForm, QuarterCar, TyreContact, PARAMETERS, PRESETS};
use qcar::road::{iso8608, Domain, RoadSpec, KINDS};
use qcar::scenario::MethodKind;
use qcar::simulation::Method;
use qcar::{Error, Response, Scenario, Signal, Simulation};
use serde::de::DeserializeOwned;
use serde::Deserialize;
use serde_json::{json, Map, Value as Json};
use std::time::Instant;

/// Bounds on what one request may ask for, so that no request can exhaust the machine.
/// The library's own limits (at most [`Simulation::MAX_SAMPLES`] output samples, a
/// road grid of at most [`iso8608::MAX_GRID`] points) are far larger: they guard a
/// batch run, these an interactive page.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Longest simulated time, s.
    pub max_duration: f64,
    /// Most output samples of one run (the plotted points of each signal).
    pub max_samples: usize,
    /// Most solver steps of one run (RK4 and the exact propagator: duration / step;
    /// DOPRI5: its step limit).
    pub max_steps: usize,
    /// Most frequencies of one frequency response.
    pub max_frequencies: usize,
    /// Most frequencies of one stepped-sine response (a simulation each).
    pub max_stepped_frequencies: usize,
    /// Largest grid of an ISO 8608 road's synthesised profile, points.
    pub max_road_grid: usize,
    /// Largest request body, bytes.
    pub max_body_bytes: usize,
    /// Whether a measured profile road (`type = "profile"`) may be read from the server's
    /// disk. The server allows it only when it listens on loopback.
    pub read_files: bool,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_duration: 120.0,
            max_samples: 24_001,
            max_steps: 2_000_000,
            max_frequencies: 2_000,
            max_stepped_frequencies: 40,
            max_road_grid: 1 << 21,
            max_body_bytes: 64 * 1024,
            read_files: true,
        }
    }
}

/// A refused or failed request: its HTTP status, the field at fault (as a scenario
/// file names it, `vehicle.k1`, or in the request, `frf.points`) and a message.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// HTTP status: 400 for bad input, 404/405/413 for bad requests, 422 for input the
    /// model cannot run (it diverges), 500 for a failure of the server.
    pub status: u16,
    /// The field at fault, when there is one.
    pub field: Option<String>,
    /// The value as given, for an out-of-range value.
    pub value: Option<String>,
    /// What the field accepts.
    pub allowed: Option<String>,
    /// The whole message, in words.
    pub message: String,
}

impl ApiError {
    /// An error of status `status` with a message and no field.
    pub fn new(status: u16, message: impl Into<String>) -> Self {
        Self {
            status,
            field: None,
            value: None,
            allowed: None,
            message: message.into(),
        }
    }

    /// A 400 about `field`, value `value`, accepting `allowed` (as the library words
    /// [`Error::Invalid`]).
    pub fn invalid(field: &str, value: impl Into<Value>, allowed: impl Into<Allowed>) -> Self {
        Self::from(qcar::error::invalid(field, value, allowed))
    }

    /// The error as the JSON body of the answer: `{"error": {"field", "value",
    /// "allowed", "message"}}`.
    pub fn to_json(&self) -> String {
        json!({"error": {
            "status": self.status,
            "field": self.field,
            "value": self.value,
            "allowed": self.allowed,
            "message": self.message,
        }})
        .to_string()
    }

    /// The same error about `prefix.field` (for options whose library names lack the
    /// request's key, as `points` of `frf.points`).
    fn prefixed(mut self, prefix: &str) -> Self {
        if let Some(f) = &self.field {
            let field = format!("{prefix}.{f}");
            self.message = self.message.replacen(f.as_str(), &field, 1);
            self.field = Some(field);
        }
        self
    }
}

impl From<Error> for ApiError {
    fn from(e: Error) -> Self {
        let message = e.to_string();
        match e {
            Error::Invalid {
                field,
                value,
                allowed,
            } => Self {
                status: 400,
                field: Some(field),
                value: Some(value.to_string()),
                allowed: Some(allowed.to_string()),
                message,
            },
            Error::Parse { .. } => Self::new(400, message),
            Error::Diverged { .. } | Error::NonFinite { .. } | Error::Solve(_) => {
                Self::new(422, message)
            }
            Error::Io { .. } => {
                let cause = std::error::Error::source(&e)
                    .map(|s| format!(": {s}"))
                    .unwrap_or_default();
                Self::new(400, format!("{message}{cause}"))
            }
            _ => Self::new(500, message),
        }
    }
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ApiError {}

/// What [`run`] and [`export`] read: a scenario (as a scenario file holds it, in JSON),
/// the ride metrics' options and the frequency response's, each defaulted when absent.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRequest {
    /// The scenario: `vehicle`, `road`, `solver`, `duration`, `output_step`, `name`.
    #[serde(default)]
    pub scenario: Scenario,
    /// Comfort weighting and method, running window, settling band.
    #[serde(default)]
    pub metrics: MetricsOptions,
    /// Frequencies of the frequency response, and whether to weight it by Wk.
    #[serde(default)]
    pub frf: FrfOptions,
    /// When given, also the model's own response (non-linear laws, tyre contact and
    /// all) by stepped-sine simulation, as `qcar frf` gives it for a non-linear model:
    /// at the road amplitude given, over `frf`'s range at no more than
    /// [`Limits::max_stepped_frequencies`] frequencies.
    #[serde(default)]
    pub stepped: Option<SteppedSineOptions>,
}

/// The signals of a run the page plots, by name.
pub const PLOTTED: [Signal; 7] = [
    Signal::Road,
    Signal::SprungDisplacement,
    Signal::UnsprungDisplacement,
    Signal::SprungAcceleration,
    Signal::SuspensionTravel,
    Signal::TyreForce,
    Signal::TyreLoad,
];

/// The digits of its largest magnitude to which each series of [`PLOTTED`] (and the
/// output times) is given in the answer of [`run`].
///
/// The summary and the metrics carry every digit; the plotted series need far fewer
/// than a plot can show (a thousandth of its height), and the shortest form of a number
/// rounded so is about half as long, which halves the answer the page fetches and
/// parses on every slider move.
pub const PLOTTED_DIGITS: i32 = 7;

/// `x` as [`run`] answers it: every value rounded to a multiple of `10^-k`, with `k`
/// chosen so that the largest magnitude has [`PLOTTED_DIGITS`] digits before the
/// point. Each value moves by at most half a unit of that place, which is at most
/// `5e-7` of the largest magnitude. An all-zero series, one with a value that is not
/// finite, and one whose place is beyond `10^±22` (where powers of ten stop being exact
/// doubles) are left as they are.
pub fn plotted(x: &[f64]) -> Vec<f64> {
    let peak = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if !(peak > 0.0 && peak.is_finite()) || x.iter().any(|v| !v.is_finite()) {
        return x.to_vec();
    }
    let k = PLOTTED_DIGITS - 1 - peak.log10().floor() as i32;
    // Powers of ten to 10^22 are exact, and dividing an integer by one rounds to the
    // double nearest the decimal, whose shortest form then has no more digits than it.
    match k {
        0..=22 => {
            let s = 10_f64.powi(k);
            x.iter().map(|v| (v * s).round() / s).collect()
        }
        -22..=-1 => {
            let s = 10_f64.powi(-k);
            x.iter().map(|v| (v / s).round() * s).collect()
        }
        _ => x.to_vec(),
    }
}

/// Parse a request body as JSON into `T`; every error names the field at fault.
pub fn parse<T: DeserializeOwned>(body: &[u8]) -> Result<T, ApiError> {
    let text = std::str::from_utf8(body)
        .map_err(|e| ApiError::new(400, format!("the request body is not UTF-8 text: {e}")))?;
    let value: Json = serde_json::from_str(text)
        .map_err(|e| ApiError::new(400, format!("the request body is not JSON: {e}")))?;
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        shape_error(&path, &e.into_inner().to_string())
    })
}

/// The error of a value of the wrong shape at `path` (serde's path, `scenario.vehicle`)
/// with serde's `message`, about the field as the page names it.
fn shape_error(path: &str, message: &str) -> ApiError {
    let path = match path {
        "." => "",
        p => p.strip_prefix("scenario.").unwrap_or(p),
    };
    let path = if path == "scenario" { "" } else { path };
    let join = |a: &str, b: &str| {
        if a.is_empty() {
            b.to_string()
        } else {
            format!("{a}.{b}")
        }
    };
    // serde names an unknown key in its message, at the path of the table holding it.
    let quoted = |m: &str, after: &str| {
        let rest = m.split_once(after)?.1;
        let name = rest.strip_prefix('`')?.split('`').next()?;
        Some(name.to_string())
    };
    let mut field = match quoted(message, "unknown field ") {
        // The path may or may not end at the unknown key itself.
        Some(name) if path.rsplit('.').next() != Some(name.as_str()) => join(path, &name),
        _ => path.to_string(),
    };
    // A road table's errors name the road's field in the message (the library's road
    // deserialiser: "sine road, field amplitude: ...", "unknown road type `x`").
    // serde_path_to_error's "in `field`" lines repeat the path: one line is enough.
    let mut inner = message.lines().next().unwrap_or_default().to_string();
    if path == "road" {
        if let Some((_, rest)) = message.split_once(" road, field ") {
            if let Some((name, why)) = rest.split_once(": ") {
                field = join("road", name);
                inner = why.lines().next().unwrap_or_default().to_string();
            }
        } else if message.contains("road type") || message.contains("needs a `type`") {
            field = "road.type".into();
        }
    }
    // A required key that is missing is named in the message too.
    if let Some(name) = quoted(&inner, "missing field ") {
        field = join(&field, &name);
    }
    let message = if field.is_empty() {
        format!("invalid request: {inner}")
    } else {
        format!("invalid {field}: {inner}")
    };
    ApiError {
        status: 400,
        field: (!field.is_empty()).then_some(field),
        value: None,
        allowed: None,
        message,
    }
}

/// The scenario validated by the library and within `limits`, as its simulation.
pub fn simulation(scenario: &Scenario, limits: &Limits) -> Result<Simulation, ApiError> {
    let d = scenario.duration;
    if d.is_finite() && d > limits.max_duration {
        return Err(ApiError::invalid(
            "duration",
            d,
            format!(
                "a time of at most {} s in the explorer",
                limits.max_duration
            ),
        ));
    }
    match &scenario.road {
        RoadSpec::Profile(_) if !limits.read_files => {
            return Err(ApiError::invalid(
                "road.type",
                "profile",
                "another kind: this explorer does not read files from its machine's disk \
                 (it listens beyond loopback)",
            ))
        }
        RoadSpec::Iso8608(r) => {
            r.validate("road")?;
            let grid = iso8608::POINTS_PER_WAVELENGTH * r.n_max * r.length;
            if grid > limits.max_road_grid as f64 {
                return Err(ApiError::invalid(
                    "road.length",
                    r.length,
                    format!(
                        "length * n_max <= {} in the explorer (a grid of at most {} points)",
                        limits.max_road_grid as f64 / iso8608::POINTS_PER_WAVELENGTH,
                        limits.max_road_grid
                    ),
                ));
            }
        }
        _ => {}
    }
    let mut sim = scenario.to_simulation()?;
    let samples = sim.grid().len();
    if samples > limits.max_samples {
        return Err(ApiError::invalid(
            "output_step",
            sim.output_step,
            format!(
                "an interval giving at most {} output samples over {} s in the explorer \
                 (this gives {samples})",
                limits.max_samples, sim.duration
            ),
        ));
    }
    match &mut sim.method {
        Method::Dopri5(m) => m.max_steps = m.max_steps.min(limits.max_steps),
        other => {
            let step = other.fixed_step().unwrap_or(sim.output_step);
            let steps = sim.duration / step;
            if steps > limits.max_steps as f64 {
                return Err(ApiError::invalid(
                    "solver.step",
                    step,
                    format!(
                        "a step giving at most {} steps over {} s in the explorer",
                        limits.max_steps, sim.duration
                    ),
                ));
            }
        }
    }
    Ok(sim)
}

/// The frequency response's options within `limits`; errors name `frf.FIELD`.
fn frf_options(opts: &FrfOptions, limits: &Limits) -> Result<(), ApiError> {
    opts.validate()
        .map_err(|e| ApiError::from(e).prefixed("frf"))?;
    if opts.points > limits.max_frequencies {
        return Err(ApiError::invalid(
            "frf.points",
            opts.points,
            format!(
                "2 to {} frequencies in the explorer",
                limits.max_frequencies
            ),
        ));
    }
    Ok(())
}

/// Microseconds since `t`.
fn micros(t: Instant) -> u64 {
    t.elapsed().as_micros().min(u64::MAX as u128) as u64
}

/// One scenario run: the body of `POST /api/run`.
///
/// The answer holds `summary`, exactly what `qcar run --json` writes for the same
/// scenario (every signal's extremes, peak and r.m.s. under `signals`, the ride metrics
/// under `metrics`); `time` and `signals`, the plotted signals ([`PLOTTED`]) at every
/// output time, each to [`PLOTTED_DIGITS`] digits of its largest magnitude
/// ([`plotted`]); `modes`, as `qcar modes --json`; `frf`, the linear transmissibilities
/// as columns (`frequency`, `sprung_displacement`, `unsprung_displacement`,
/// `sprung_acceleration`, `weighted_acceleration` when asked, `suspension_travel`,
/// `tyre_force`), as `qcar frf` computes them for the model's linear part;
/// `frf_stepped`, the same columns of the stepped-sine response when asked; `scenario`
/// and `model`, the scenario as read and the model it resolves to; `contact_changes`;
/// and `timing_us`, the server's time for each part.
pub fn run(body: &[u8], limits: &Limits) -> Result<String, ApiError> {
    let start = Instant::now();
    let req: RunRequest = parse(body)?;
    frf_options(&req.frf, limits)?;
    let sim = simulation(&req.scenario, limits)?;
    // The modes and the frequency response need only the car: they are computed on a
    // second thread while the run and its metrics take this one.
    let car = sim.model.car;
    let frf_options = req.frf;
    let (ran, linear, stepped) = std::thread::scope(|scope| {
        let linear = scope.spawn(move || {
            let t = Instant::now();
            let modes = qcar::modal::modes(&car).map_err(ApiError::from);
            let points = frf::linear(&Model::linear(car), &frf_options)
                .map_err(|e| ApiError::from(e).prefixed("frf"));
            (modes, points, micros(t))
        });
        let stepped = req.stepped.map(|sine| {
            let model = sim.model;
            let opts = FrfOptions {
                points: frf_options.points.min(limits.max_stepped_frequencies),
                ..frf_options
            };
            scope.spawn(move || {
                let t = Instant::now();
                let points = frf::stepped_sine(&model, &opts, &sine).map_err(|e| {
                    let mut e = ApiError::from(e);
                    // The sine's own options are the request's `stepped`, the
                    // frequencies `frf`'s.
                    match e.field.as_deref() {
                        Some("f_min" | "f_max" | "points") => e = e.prefixed("frf"),
                        Some(
                            "amplitude" | "periods" | "settle_to" | "samples_per_period" | "rtol",
                        ) => e = e.prefixed("stepped"),
                        _ => {}
                    }
                    e
                });
                (points, micros(t))
            })
        });
        let ran = run_and_analyse(&sim, &req.metrics);
        let stepped = stepped.map(|h| h.join());
        (ran, linear.join(), stepped)
    });

    let (response, metrics, simulate_us, metrics_us) = ran?;
    let (modes, points, frf_us) =
        linear.map_err(|_| ApiError::new(500, "the frequency response failed"))?;
    let (modes, points) = (modes?, points?);
    let (stepped, stepped_us) = match stepped {
        None => (None, 0),
        Some(joined) => {
            let (points, us) =
                joined.map_err(|_| ApiError::new(500, "the stepped-sine response failed"))?;
            (Some(frf_columns(&points?)), us)
        }
    };
    let mut summary = qcar::io::summary_json(&response, req.scenario.name.as_deref());
    summary["metrics"] = to_json(&metrics)?;
    let answer = json!({
        "scenario": to_json(&req.scenario)?,
        "model": to_json(&sim.model)?,
        "summary": summary,
        "time": plotted(&response.time),
        "signals": signals(&response),
        "contact_changes": response.contact_changes,
        "modes": to_json(&modes)?,
        "frf": frf_columns(&points),
        "frf_stepped": stepped,
        "timing_us": {
            "simulate": simulate_us,
            "metrics": metrics_us,
            "frf_and_modes": frf_us,
            "stepped": stepped_us,
            "total": micros(start),
        },
    });
    Ok(answer.to_string())
}

/// The run of `sim` and its ride metrics, with the time each took, us.
fn run_and_analyse(
    sim: &Simulation,
    opts: &MetricsOptions,
) -> Result<(Response, qcar::metrics::RideMetrics, u64, u64), ApiError> {
    let t = Instant::now();
    let response = sim.run()?;
    let simulate_us = micros(t);
    let t = Instant::now();
    // The metrics refuse what they cannot weight by the scenario's field
    // (`output_step (digital weighting)`), which names the control to change.
    let metrics = analyse(&response, opts).map_err(|e| {
        let mut e = ApiError::from(e);
        if let Some(f) = &mut e.field {
            f.truncate(f.find(' ').unwrap_or(f.len()));
        }
        e
    })?;
    Ok((response, metrics, simulate_us, micros(t)))
}

/// The plotted signals of `r`, by name.
fn signals(r: &Response) -> Json {
    let mut m = Map::new();
    for s in PLOTTED {
        m.insert(s.name().to_string(), json!(plotted(r.get(s))));
    }
    Json::Object(m)
}

/// The frequency response as columns.
fn frf_columns(points: &[FrfPoint]) -> Json {
    let col = |f: fn(&FrfPoint) -> f64| -> Json { points.iter().map(f).collect() };
    let weighted: Option<Vec<f64>> = points.iter().map(|p| p.weighted_acceleration).collect();
    json!({
        "frequency": col(|p| p.frequency),
        "sprung_displacement": col(|p| p.sprung_displacement),
        "unsprung_displacement": col(|p| p.unsprung_displacement),
        "sprung_phase_deg": col(|p| p.sprung_phase_deg),
        "sprung_acceleration": col(|p| p.sprung_acceleration),
        "weighted_acceleration": weighted.filter(|w| !w.is_empty()),
        "suspension_travel": col(|p| p.suspension_travel),
        "tyre_force": col(|p| p.tyre_force),
    })
}

/// `v` as JSON; a failure (there is none for the library's types) is a 500.
fn to_json<T: serde::Serialize>(v: &T) -> Result<Json, ApiError> {
    serde_json::to_value(v).map_err(|e| ApiError::new(500, format!("serialising: {e}")))
}

/// The scenario of a request as TOML: the body of `POST /api/toml`, answered with
/// `{"toml": ..., "filename": ...}`. The scenario is validated first (within the
/// explorer's limits), so the file runs with `qcar run -c`.
pub fn export(body: &[u8], limits: &Limits) -> Result<String, ApiError> {
    let req: RunRequest = parse(body)?;
    simulation(&req.scenario, limits)?;
    let toml = req.scenario.to_toml();
    // What is written must read back as the same scenario.
    if Scenario::from_toml(&toml, "export").ok().as_ref() != Some(&req.scenario) {
        return Err(ApiError::new(
            500,
            "the scenario does not read back from its TOML",
        ));
    }
    let header = "# A scenario exported by `qcar explore`; run it with `qcar run -c FILE`.\n";
    Ok(json!({"toml": format!("{header}{toml}"), "filename": "qcar-scenario.toml"}).to_string())
}

/// A TOML scenario file (the body, as text) as the JSON scenario of a request: the body
/// of `POST /api/import`, answered with `{"scenario": ...}`. Errors carry the parser's
/// line and column, or name the field.
pub fn import(body: &[u8], limits: &Limits) -> Result<String, ApiError> {
    let text = std::str::from_utf8(body)
        .map_err(|e| ApiError::new(400, format!("the scenario file is not UTF-8 text: {e}")))?;
    let scenario = Scenario::from_toml(text, "scenario")?;
    simulation(&scenario, limits)?;
    Ok(json!({"scenario": to_json(&scenario)?}).to_string())
}

/// The suggested slider range `(low, high, logarithmic)` of parameter `name` for a car
/// whose linear terms are those of `car`.
///
/// Masses and linear stiffnesses span a factor of 5 either side of the preset's value,
/// logarithmically; the suspension damping spans 0 to twice the body's critical damping
/// `2 sqrt(k1 ms)`, the tyre's 0 to half the wheel's on the tyre. A higher coefficient
/// spans plus or minus the value whose force equals the linear term's at the reference
/// amplitudes of the non-linear presets (deflection 0.1 m, relative velocity 1 m/s,
/// tyre deflection 0.1 m): `k2` up to `k1 / 0.1`, `k3` up to `k1 / 0.1^2`, and so on.
pub fn slider_range(name: &str, car: &QuarterCar) -> (f64, f64, bool) {
    let (d0, w0, e0) = (0.1, 1.0, 0.1);
    let around = |v: f64| (v / 5.0, v * 5.0, true);
    let signed = |v: f64| (-v, v, false);
    match name {
        "ms" => around(car.ms),
        "mus" => around(car.mus),
        "k1" => around(car.k1),
        "kt1" => around(car.kt1),
        "c1" => (0.0, 4.0 * (car.k1 * car.ms).sqrt(), false),
        "ct" => (0.0, (car.kt1 * car.mus).sqrt(), false),
        "k2" => signed(car.k1 / d0),
        "k3" => signed(car.k1 / (d0 * d0)),
        "k4" => signed(car.k1 / (d0 * d0 * d0)),
        "c2" => signed(car.c1 / w0),
        "c3" => signed(car.c1 / (w0 * w0)),
        "kt2" => signed(car.kt1 / e0),
        _ => (0.0, 1.0, false),
    }
}

/// Everything the page builds its controls from: the body of `GET /api/meta`.
pub fn meta(limits: &Limits) -> String {
    // The parameters the linear model uses: those `linearised` keeps.
    let mut ones = PRESETS[0].car;
    for p in PARAMETERS {
        let _ = ones.set(p.name, 1.0);
    }
    let kept = ones.linearised();
    let parameters: Vec<Json> = PARAMETERS
        .iter()
        .map(|p| {
            json!({
                "name": p.name,
                "description": p.description,
                "unit": p.unit,
                "linear": kept.get(p.name).is_some_and(|v| v != 0.0),
            })
        })
        .collect();
    let presets: Vec<Json> = PRESETS
        .iter()
        .map(|p| {
            let mut values = Map::new();
            let mut ranges = Map::new();
            for q in PARAMETERS {
                values.insert(q.name.into(), json!(p.car.get(q.name)));
                let (lo, hi, log) = slider_range(q.name, &p.car);
                ranges.insert(q.name.into(), json!({"min": lo, "max": hi, "log": log}));
            }
            json!({
                "name": p.name,
                "description": p.description,
                "model": p.default_model.name(),
                "values": values,
                "ranges": ranges,
            })
        })
        .collect();
    let roads: Vec<Json> = KINDS
        .iter()
        .map(|k| {
            let fields: Vec<Json> = k
                .fields
                .iter()
                .map(|f| {
                    let (domain, names): (&str, &[&str]) = match f.domain {
                        Domain::Number => ("number", &[]),
                        Domain::Integer => ("integer", &[]),
                        Domain::Names(n) => ("name", n),
                        Domain::Path => ("path", &[]),
                        _ => ("text", &[]),
                    };
                    json!({
                        "name": f.name,
                        "unit": f.unit,
                        "domain": domain,
                        "names": names,
                        "default": f.default,
                        "required": f.is_required(),
                        "doc": f.doc,
                    })
                })
                .collect();
            json!({
                "name": k.name,
                "description": k.description,
                "example": k.example(),
                "fields": fields,
                "available": limits.read_files || k.name != "profile",
            })
        })
        .collect();
    let signals: Vec<Json> = Signal::ALL
        .iter()
        .map(|s| {
            json!({
                "name": s.name(),
                "symbol": s.symbol(),
                "unit": s.unit(),
                "description": s.description(),
            })
        })
        .collect();
    let bands: Vec<Json> = Reaction::BANDS
        .iter()
        .map(|(r, lo, hi)| json!({"reaction": r.describe(), "low": lo, "high": hi.min(1e9)}))
        .collect();
    let names = |v: Vec<&'static str>| json!(v);
    json!({
        "version": env!("CARGO_PKG_VERSION"),
        "parameters": parameters,
        "presets": presets,
        "roads": roads,
        "solvers": names([MethodKind::Rk4, MethodKind::Dopri5, MethodKind::Exact].map(MethodKind::name).to_vec()),
        "models": names([ModelKind::Linear, ModelKind::Nonlinear].map(ModelKind::name).to_vec()),
        "forms": names([PolynomialForm::Literal, PolynomialForm::SignPreserving].map(PolynomialForm::name).to_vec()),
        "tyres": names([TyreContact::Bilateral, TyreContact::Unilateral].map(TyreContact::name).to_vec()),
        "signals": signals,
        "comfort_bands": bands,
        "defaults": {
            "scenario": to_json(&Scenario::default()).unwrap_or(Json::Null),
            "frf": to_json(&FrfOptions::default()).unwrap_or(Json::Null),
            "stepped": to_json(&SteppedSineOptions::default()).unwrap_or(Json::Null),
            "metrics": to_json(&MetricsOptions::default()).unwrap_or(Json::Null),
        },
        "limits": {
            "max_duration": limits.max_duration,
            "max_samples": limits.max_samples,
            "max_steps": limits.max_steps,
            "max_frequencies": limits.max_frequencies,
            "max_stepped_frequencies": limits.max_stepped_frequencies,
            "max_road_grid": limits.max_road_grid,
            "max_body_bytes": limits.max_body_bytes,
        },
    })
    .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(body: &str) -> ApiError {
        run(body.as_bytes(), &Limits::default()).expect_err(body)
    }

    #[test]
    fn every_road_field_of_the_wrong_type_is_named() {
        for kind in KINDS {
            for f in kind.fields {
                let wrong = match f.domain {
                    Domain::Names(_) | Domain::Path => "1.5",
                    _ => "\"x\"",
                };
                let body = format!(
                    r#"{{"scenario": {{"road": {{"type": "{}", "{}": {wrong}}}}}}}"#,
                    kind.name, f.name
                );
                let e = error(&body);
                assert_eq!(e.status, 400, "{body}");
                assert_eq!(
                    e.field.as_deref(),
                    Some(format!("road.{}", f.name).as_str()),
                    "{body}: {e:?}"
                );
            }
        }
    }

    #[test]
    fn unknown_keys_and_types_are_named() {
        for (body, field) in [
            (r#"{"scenario": {"vehicle": {"k9": 1}}}"#, "vehicle.k9"),
            (r#"{"scenario": {"bogus": 1}}"#, "bogus"),
            (r#"{"bogus": 1}"#, "bogus"),
            (r#"{"scenario": {"vehicle": {"k1": "soft"}}}"#, "vehicle.k1"),
            (
                r#"{"scenario": {"solver": {"method": "euler"}}}"#,
                "solver.method",
            ),
            (
                r#"{"scenario": {"road": {"type": "cobbles"}}}"#,
                "road.type",
            ),
            (r#"{"scenario": {"road": {"amplitude": 1}}}"#, "road.type"),
            (
                r#"{"scenario": {"road": {"type": "sine", "height": 1}}}"#,
                "road.height",
            ),
            (r#"{"frf": {"points": -1}}"#, "frf.points"),
            (r#"{"frf": {"points": 1}}"#, "frf.points"),
            (r#"{"frf": {"points": 100000}}"#, "frf.points"),
            (
                r#"{"metrics": {"comfort": {"weighting": "wz"}}}"#,
                "metrics.comfort.weighting",
            ),
            (r#"{"scenario": {"vehicle": {"k1": -1}}}"#, "vehicle.k1"),
            (r#"{"scenario": {"duration": 1e6}}"#, "duration"),
            (
                r#"{"scenario": {"solver": {"step": 1e-6}, "output_step": 0.01}}"#,
                "solver.step",
            ),
            (r#"{"scenario": {"solver": {"step": 1e-7}}}"#, "output_step"),
            (
                r#"{"scenario": {"output_step": 0.0001, "duration": 100, "solver": {"step": 0.0001}}}"#,
                "output_step",
            ),
        ] {
            let e = error(body);
            assert_eq!(e.status, 400, "{body}");
            assert_eq!(e.field.as_deref(), Some(field), "{body}: {e:?}");
            assert!(e.message.contains(field), "{body}: {}", e.message);
        }
    }

    #[test]
    fn plotted_series_keep_seven_digits_of_their_largest_magnitude() {
        let text = |x: &[f64]| serde_json::to_string(&plotted(x)).unwrap();
        assert_eq!(
            text(&[0.0123456789, -0.05, 1e-9, 0.015000000000000001]),
            "[0.01234568,-0.05,0.0,0.015]"
        );
        assert_eq!(text(&[3000.5, 1234.56789]), "[3000.5,1234.568]");
        assert_eq!(text(&[1.23456789e9, 5.0]), "[1234568000.0,0.0]");
        // Left as they are: nothing to scale by, or nothing finite to round.
        assert_eq!(plotted(&[0.0, -0.0]), [0.0, -0.0]);
        assert_eq!(plotted(&[1e-30, 2e-30]), [1e-30, 2e-30]);
        assert_eq!(plotted(&[]), Vec::<f64>::new());
        assert!(plotted(&[1.0, f64::NAN])[1].is_nan());
    }

    #[test]
    fn every_preset_value_is_within_its_slider_range() {
        for p in PRESETS {
            for q in PARAMETERS {
                let (lo, hi, log) = slider_range(q.name, &p.car);
                let v = p.car.get(q.name).expect("known");
                assert!(
                    lo <= v && v <= hi && lo < hi,
                    "{} {}: {lo} {v} {hi}",
                    p.name,
                    q.name
                );
                assert!(!log || lo > 0.0);
            }
        }
    }
}

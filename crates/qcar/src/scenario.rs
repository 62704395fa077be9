//! Scenario descriptions: what a user writes in a TOML file (or builds from flags),
//! validated once into a [`Simulation`].
//!
//! ```toml
//! name = "car over the study's sine road"
//! duration = 5.0          # s
//!
//! [vehicle]
//! preset = "car-nl"       # car | bus | car-nl | bus-nl
//! model = "nonlinear"     # linear | nonlinear (default: the preset's)
//! form = "literal"        # literal | sign-preserving
//! tyre = "bilateral"      # bilateral | unilateral (the wheel may leave the road)
//! k3 = 1.2e6              # any parameter may be overridden
//!
//! [road]
//! type = "sine"
//! amplitude = 0.15
//! omega = 30.0
//!
//! [solver]
//! method = "rk4"          # rk4 | dopri5 | exact (linear model only)
//! step = 0.005
//! ```

use crate::error::{invalid, Allowed, Error};
use crate::model::{preset, Model, ModelKind, PolynomialForm, QuarterCar, TyreContact, PARAMETERS};
use crate::propagator::Exact;
use crate::road::RoadSpec;
use crate::simulation::{Method, Setup, Simulation};
use crate::solver::{Dopri5, Rk4};
use crate::strut::{ElementSpec, StrutSpec, SweptField};
use serde::{Deserialize, Serialize};

/// A complete scenario, as written in a TOML file. Every field has a default: the empty
/// scenario is the study's car on its sine road, linear, RK4 at 0.005 s for 5 s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Optional name, shown in outputs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Simulated time, s (> 0). Default 5.
    #[serde(default = "default_duration")]
    pub duration: f64,
    /// Interval between output samples, s. Default: the RK4 step, or 0.005 s for DOPRI5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_step: Option<f64>,
    /// The vehicle.
    #[serde(default, deserialize_with = "crate::input::table")]
    pub vehicle: VehicleSpec,
    /// The road.
    #[serde(default)]
    pub road: RoadSpec,
    /// The solver.
    #[serde(default, deserialize_with = "crate::input::table")]
    pub solver: SolverSpec,
}

fn default_duration() -> f64 {
    5.0
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: None,
            duration: default_duration(),
            output_step: None,
            vehicle: VehicleSpec::default(),
            road: RoadSpec::default(),
            solver: SolverSpec::default(),
        }
    }
}

/// The `[vehicle]` table: a preset, the model to use, and any parameter overrides.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Preset name (default `car`); see [`crate::model::PRESETS`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Linear or non-linear force laws. Default: the preset's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelKind>,
    /// Form of the even powers in the non-linear laws. Default `literal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub form: Option<PolynomialForm>,
    /// Tyre contact: `bilateral` (can pull the wheel down) or `unilateral` (the wheel
    /// leaves the road). Default `bilateral`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tyre: Option<TyreContact>,
    /// Sprung mass, kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ms: Option<f64>,
    /// Unsprung mass, kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mus: Option<f64>,
    /// Spring k1, N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    /// Spring k2, N/m^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k2: Option<f64>,
    /// Spring k3, N/m^3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k3: Option<f64>,
    /// Spring k4, N/m^4.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k4: Option<f64>,
    /// Damper c1, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c1: Option<f64>,
    /// Damper c2, N s^2/m^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c2: Option<f64>,
    /// Damper c3, N s^3/m^3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c3: Option<f64>,
    /// Tyre kt1, N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt1: Option<f64>,
    /// Tyre kt2, N/m^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt2: Option<f64>,
    /// Tyre damping ct, N s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ct: Option<f64>,
    /// `[vehicle.spring]`: the main spring as a real element (see [`crate::strut`]).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::input::some_table"
    )]
    pub spring: Option<ElementSpec>,
    /// `[vehicle.damper]`: a tabulated, digressive or polynomial damper.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::input::some_table"
    )]
    pub damper: Option<ElementSpec>,
    /// `[vehicle.bump_stop]`: an end stop in compression.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::input::some_table"
    )]
    pub bump_stop: Option<ElementSpec>,
    /// `[vehicle.rebound_stop]`: an end stop in extension.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::input::some_table"
    )]
    pub rebound_stop: Option<ElementSpec>,
    /// `[vehicle.friction]`: smoothed Coulomb friction in the strut.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::input::some_table"
    )]
    pub friction: Option<ElementSpec>,
}

impl VehicleSpec {
    /// Every parameter override, by name.
    pub fn overrides(&self) -> [(&'static str, Option<f64>); 12] {
        [
            ("ms", self.ms),
            ("mus", self.mus),
            ("k1", self.k1),
            ("k2", self.k2),
            ("k3", self.k3),
            ("k4", self.k4),
            ("c1", self.c1),
            ("c2", self.c2),
            ("c3", self.c3),
            ("kt1", self.kt1),
            ("kt2", self.kt2),
            ("ct", self.ct),
        ]
    }

    /// The spec's override slot for parameter `name`.
    fn slot(&mut self, name: &str) -> Option<&mut Option<f64>> {
        Some(match name {
            "ms" => &mut self.ms,
            "mus" => &mut self.mus,
            "k1" => &mut self.k1,
            "k2" => &mut self.k2,
            "k3" => &mut self.k3,
            "k4" => &mut self.k4,
            "c1" => &mut self.c1,
            "c2" => &mut self.c2,
            "c3" => &mut self.c3,
            "kt1" => &mut self.kt1,
            "kt2" => &mut self.kt2,
            "ct" => &mut self.ct,
            _ => return None,
        })
    }

    /// Override parameter `name` (see [`PARAMETERS`]), in its unit. An unknown name is an
    /// [`Error::Invalid`] about the field `vehicle`, listing the parameter names; the
    /// value is checked by [`Scenario::to_simulation`], not here.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), Error> {
        match self.slot(name) {
            Some(s) => {
                *s = Some(value);
                Ok(())
            }
            None => Err(invalid(
                "vehicle",
                name,
                Allowed::OneOf(PARAMETERS.iter().map(|p| p.name.to_string()).collect()),
            )),
        }
    }

    /// The strut's element tables.
    pub fn elements(&self) -> StrutSpec<'_> {
        StrutSpec {
            tables: [
                self.spring.as_ref(),
                self.damper.as_ref(),
                self.bump_stop.as_ref(),
                self.rebound_stop.as_ref(),
                self.friction.as_ref(),
            ],
        }
    }

    /// The slot of element table `name` (see [`crate::strut::KINDS`]).
    fn element_slot(&mut self, name: &str) -> Option<&mut Option<ElementSpec>> {
        Some(match name {
            "spring" => &mut self.spring,
            "damper" => &mut self.damper,
            "bump_stop" => &mut self.bump_stop,
            "rebound_stop" => &mut self.rebound_stop,
            "friction" => &mut self.friction,
            _ => return None,
        })
    }

    /// Take every element table's relative `file` from `dir` (the folder of the scenario
    /// file that names it), so that a scenario and its data travel together.
    pub fn resolve_files(&mut self, dir: &std::path::Path) {
        for name in crate::strut::KINDS.iter().map(|k| k.name) {
            if let Some(Some(spec)) = self.element_slot(name) {
                if let Some(f) = spec.file.as_mut().filter(|f| f.is_relative()) {
                    *f = dir.join(&*f);
                }
            }
        }
    }

    /// Build every element's table (from its `points` or its `file`) once and keep it in
    /// the element (its `table` field) in their place: variants of this vehicle made
    /// by [`VehicleSpec::set_element_field`] then share one copy of each curve and read no
    /// file again. Errors are those of [`Scenario::to_setup`] for the same table.
    pub fn build_tables(&mut self) -> Result<(), Error> {
        for name in crate::strut::KINDS.iter().map(|k| k.name) {
            if let Some(Some(spec)) = self.element_slot(name) {
                spec.build_table(name, &crate::road::join("vehicle", name))?;
            }
        }
        Ok(())
    }

    /// Set a field a sweep varies ([`crate::strut::swept_fields`]: an element's `scale`,
    /// a stop's `gap`). A spring or damper not given gets a table of its own (the car's
    /// polynomial law, scaled); a stop must be given to have its gap or scale set, else
    /// the error names it. The value is checked by [`Scenario::to_setup`].
    pub fn set_element_field(&mut self, field: &SweptField, value: f64) -> Result<(), Error> {
        let element = field.element;
        let Some(slot) = self.element_slot(element) else {
            return Err(invalid("vehicle", element, "an element of the strut"));
        };
        // A spring or damper not given is the car's polynomial law; a stop has no
        // default to vary.
        if slot.is_none() && !matches!(element, "spring" | "damper") {
            return Err(invalid(
                crate::road::join("vehicle", element),
                "not given",
                format!(
                    "a [vehicle.{element}] table in the base scenario, for {} to vary",
                    field.name()
                ),
            ));
        }
        let spec = slot.get_or_insert_with(ElementSpec::default);
        match field.field.0 {
            "scale" => spec.scale = Some(value),
            "gap" => spec.gap = Some(value),
            other => return Err(invalid("vehicle", other, "scale or gap")),
        }
        Ok(())
    }

    /// Set element table `name` (`spring`, `damper`, `bump_stop`, `rebound_stop`,
    /// `friction`); an unknown name is an [`Error::Invalid`] listing them. The element is
    /// checked by [`Scenario::to_setup`], not here.
    pub fn set_element(&mut self, name: &str, spec: ElementSpec) -> Result<(), Error> {
        match self.element_slot(name) {
            Some(s) => {
                *s = Some(spec);
                Ok(())
            }
            None => Err(invalid(
                "vehicle",
                name,
                Allowed::OneOf(
                    crate::strut::KINDS
                        .iter()
                        .map(|k| k.name.to_string())
                        .collect(),
                ),
            )),
        }
    }

    /// The preset's name: the one given, else `car`.
    pub fn preset_name(&self) -> &str {
        self.preset.as_deref().unwrap_or("car")
    }

    /// Validate into a [`Model`]; `prefix` names the table in errors.
    pub fn to_model(&self, prefix: &str) -> Result<Model, Error> {
        let name = self.preset_name();
        let p = preset(name).map_err(|e| e.for_field(format!("{prefix}.preset")))?;
        let mut car: QuarterCar = p.car;
        for (name, value) in self.overrides() {
            if let Some(v) = value {
                car.set(name, v)?;
            }
        }
        car.validate(prefix)?;
        let kind = self.model.unwrap_or(p.default_model);
        let form = self.form.unwrap_or_default();
        let tyre = self.tyre.unwrap_or_default();
        Ok(Model {
            car,
            kind,
            form,
            tyre,
        })
    }
}

/// Solver names accepted in `[solver] method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum MethodKind {
    /// Fixed-step RK4.
    #[default]
    Rk4,
    /// Adaptive DOPRI5.
    Dopri5,
    /// The exact discrete-time propagator (linear model only).
    Exact,
}

/// The `[solver]` table.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// `rk4` (default), `dopri5` or `exact` (linear model only).
    #[serde(default)]
    pub method: MethodKind,
    /// RK4 (or exact propagator) step, s. Default 0.005.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// DOPRI5 relative tolerance. Default 1e-6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// DOPRI5 absolute tolerance. Default 1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// DOPRI5 largest step, s. Default unlimited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_step: Option<f64>,
}

impl SolverSpec {
    /// Validate into a [`Method`]; `prefix` names the table in errors.
    pub fn to_method(&self, prefix: &str) -> Result<Method, Error> {
        let f = |n: &str| format!("{prefix}.{n}");
        let pos = |n: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(invalid(f(n), v, "a finite number > 0"))
            }
        };
        match self.method {
            MethodKind::Rk4 | MethodKind::Exact => {
                for (n, v) in [
                    ("rtol", self.rtol),
                    ("atol", self.atol),
                    ("max_step", self.max_step),
                ] {
                    if let Some(v) = v {
                        return Err(invalid(
                            f(n),
                            v,
                            "nothing: it applies to method = \"dopri5\" only",
                        ));
                    }
                }
                let mut m = Rk4::default();
                if let Some(h) = self.step {
                    m.step = pos("step", h)?;
                }
                Ok(if self.method == MethodKind::Exact {
                    Method::Exact(Exact { step: m.step })
                } else {
                    Method::Rk4(m)
                })
            }
            MethodKind::Dopri5 => {
                if let Some(h) = self.step {
                    return Err(invalid(
                        f("step"),
                        h,
                        "nothing: dopri5 chooses its own steps (set rtol, atol, max_step, or the output_step)",
                    ));
                }
                let mut m = Dopri5::default();
                let within = |n: &str, v: f64, lo: f64, hi: f64, why: &str| {
                    if v.is_finite() && (lo..=hi).contains(&v) {
                        Ok(v)
                    } else {
                        Err(invalid(
                            f(n),
                            v,
                            format!("a tolerance from {lo:e} to {hi:e} ({why})"),
                        ))
                    }
                };
                if let Some(v) = self.rtol {
                    m.rtol = within("rtol", v, 1e-14, 0.1, "below 1e-14 rounding dominates")?;
                }
                if let Some(v) = self.atol {
                    m.atol = within("atol", v, 1e-20, 1.0, "in m and m/s")?;
                }
                if let Some(v) = self.max_step {
                    m.max_step = pos("max_step", v)?;
                }
                Ok(Method::Dopri5(m))
            }
        }
    }
}

impl MethodKind {
    /// The name written in `[solver] method`: `rk4`, `dopri5` or `exact`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rk4 => "rk4",
            Self::Dopri5 => "dopri5",
            Self::Exact => "exact",
        }
    }

    /// Whether the method takes a fixed `step` (RK4, exact); else it takes `rtol`, `atol`
    /// and `max_step` (DOPRI5).
    pub fn is_fixed_step(self) -> bool {
        !matches!(self, Self::Dopri5)
    }
}

impl SolverSpec {
    /// Switch to `method`, dropping the settings that do not apply to it (`rtol`, `atol`
    /// and `max_step` for a fixed-step method, `step` for DOPRI5) and keeping the rest.
    /// Choosing the method the table has already changes nothing.
    pub fn switch_to(&mut self, method: MethodKind) {
        if method == self.method {
            return;
        }
        self.method = method;
        if method.is_fixed_step() {
            self.rtol = None;
            self.atol = None;
            self.max_step = None;
        } else {
            self.step = None;
        }
    }
}

/// Changes to a [`Scenario`], as a front end gathers them from its flags or keyword
/// arguments: every field left `None` (or empty) keeps the scenario's value.
///
/// [`Overrides::apply`] only writes them into the scenario; [`Scenario::to_simulation`]
/// validates the result, once, whatever the values came from.
///
/// ```
/// use qcar::scenario::{MethodKind, Overrides, Scenario};
///
/// let overrides = Overrides {
///     preset: Some("bus".into()),
///     set: vec![("c1".into(), 8000.0)],
///     method: Some(MethodKind::Dopri5),
///     rtol: Some(1e-8),
///     ..Overrides::default()
/// };
/// let scenario = Scenario::default().with(&overrides)?;
/// assert_eq!(scenario.vehicle.c1, Some(8000.0));
/// scenario.to_simulation()?;
/// # Ok::<(), qcar::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overrides {
    /// Vehicle preset, by name (see [`crate::model::PRESETS`]).
    pub preset: Option<String>,
    /// Linear or non-linear force laws.
    pub model: Option<ModelKind>,
    /// Form of the even powers of the non-linear laws.
    pub form: Option<PolynomialForm>,
    /// Tyre contact: bilateral or unilateral.
    pub tyre: Option<TyreContact>,
    /// Vehicle parameters by name (see [`PARAMETERS`]), each in its unit (kg, N/m,
    /// N s/m, ...), set in order after the preset.
    pub set: Vec<(String, f64)>,
    /// The strut's element tables by name (see [`crate::strut::KINDS`]), each replacing
    /// the scenario's.
    pub elements: Vec<(String, ElementSpec)>,
    /// The road, replacing the scenario's whole (see [`RoadSpec::parse`] for the
    /// one-line form).
    pub road: Option<RoadSpec>,
    /// Solver method. Switching to another method drops the settings that do not apply
    /// to it ([`SolverSpec::switch_to`]) before the settings below are applied.
    pub method: Option<MethodKind>,
    /// RK4 (or exact propagator) step, s.
    pub step: Option<f64>,
    /// DOPRI5 relative tolerance (dimensionless).
    pub rtol: Option<f64>,
    /// DOPRI5 absolute tolerance, in m and m/s.
    pub atol: Option<f64>,
    /// DOPRI5 largest step, s.
    pub max_step: Option<f64>,
    /// Simulated time, s.
    pub duration: Option<f64>,
    /// Interval between output samples, s.
    pub output_step: Option<f64>,
}

impl Overrides {
    /// Write these overrides into `s`. Values are not checked here but by
    /// [`Scenario::to_simulation`]; the one error is an unknown name in
    /// [`Overrides::set`] (see [`VehicleSpec::set`]), and then `s` is left unchanged.
    pub fn apply(&self, s: &mut Scenario) -> Result<(), Error> {
        let mut vehicle = s.vehicle.clone();
        if let Some(p) = &self.preset {
            vehicle.preset = Some(p.clone());
        }
        vehicle.model = self.model.or(vehicle.model);
        vehicle.form = self.form.or(vehicle.form);
        vehicle.tyre = self.tyre.or(vehicle.tyre);
        for (name, value) in &self.set {
            vehicle.set(name, *value)?;
        }
        for (name, spec) in &self.elements {
            vehicle.set_element(name, spec.clone())?;
        }
        s.vehicle = vehicle;
        if let Some(r) = &self.road {
            s.road = r.clone();
        }
        let solver = &mut s.solver;
        if let Some(m) = self.method {
            solver.switch_to(m);
        }
        solver.step = self.step.or(solver.step);
        solver.rtol = self.rtol.or(solver.rtol);
        solver.atol = self.atol.or(solver.atol);
        solver.max_step = self.max_step.or(solver.max_step);
        s.duration = self.duration.unwrap_or(s.duration);
        s.output_step = self.output_step.or(s.output_step);
        Ok(())
    }
}

impl Scenario {
    /// This scenario with `overrides` applied ([`Overrides::apply`]), not yet validated.
    pub fn with(mut self, overrides: &Overrides) -> Result<Self, Error> {
        overrides.apply(&mut self)?;
        Ok(self)
    }

    /// Parse a TOML scenario. `origin` (a path, say) prefixes error messages, which carry
    /// the line and column of the problem.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, Error> {
        toml::from_str(text).map_err(|e| Error::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// Read and parse a TOML scenario file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, Error> {
        let text =
            crate::input::read_text(path, crate::input::MAX_INPUT_BYTES).map_err(|source| {
                Error::Io {
                    path: path.to_path_buf(),
                    source,
                }
            })?;
        let mut s = Self::from_toml(&text, &path.display().to_string())?;
        if let Some(dir) = path.parent() {
            s.vehicle.resolve_files(dir);
        }
        Ok(s)
    }

    /// This scenario as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Validate everything and build the [`Simulation`] of the polynomial laws. A
    /// vehicle with real elements (`[vehicle.damper]`, stops, ...) is refused with
    /// [`Error::Unsupported`] naming the first: build a [`Setup`] with
    /// [`Scenario::to_setup`] for it.
    pub fn to_simulation(&self) -> Result<Simulation, Error> {
        if let Some((field, element)) = self.vehicle.elements().first_element("vehicle") {
            return Err(Error::Unsupported { field, element });
        }
        self.build_simulation()
    }

    /// Validate everything and build the [`Setup`]: the simulation, with the strut of
    /// the vehicle's real elements when it has any.
    pub fn to_setup(&self) -> Result<Setup, Error> {
        let simulation = self.build_simulation()?;
        let strut = self
            .vehicle
            .elements()
            .build(&simulation.model, "vehicle")?;
        if strut.is_some() && matches!(simulation.method, Method::Exact(_)) {
            return Err(invalid(
                "solver.method",
                "exact",
                "rk4 or dopri5 for a vehicle with real elements (the exact propagator is for the linear model only)",
            ));
        }
        Ok(Setup { simulation, strut })
    }

    fn build_simulation(&self) -> Result<Simulation, Error> {
        let model = self.vehicle.to_model("vehicle")?;
        let road = self.road.build("road")?;
        let method = self.solver.to_method("solver")?;
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(invalid("duration", self.duration, "a finite time > 0 s"));
        }
        self.road.check_horizon("road", self.duration)?;
        let mut method = method;
        if let Method::Rk4(m) = &mut method {
            if self.solver.step.is_none() {
                // The default step, shortened for horizons shorter than it.
                m.step = m.step.min(self.duration);
            }
        }
        if let Method::Dopri5(m) = method {
            if self.duration / m.max_step > m.max_steps as f64 {
                return Err(invalid(
                    "solver.max_step",
                    m.max_step,
                    format!(
                        "a step giving at most {} steps over {} s",
                        m.max_steps, self.duration
                    ),
                ));
            }
        }
        if matches!(method, Method::Exact(_)) && model.tyre != TyreContact::Bilateral {
            return Err(invalid(
                "solver.method",
                "exact",
                "rk4 or dopri5 with a unilateral tyre (the exact propagator is for the linear model with a bilateral tyre)",
            ));
        }
        if matches!(method, Method::Exact(_)) && model.kind != ModelKind::Linear {
            return Err(invalid(
                "solver.method",
                "exact",
                "rk4 or dopri5 for the non-linear model (exact is for the linear model only; set vehicle.model = \"linear\" to use it)",
            ));
        }
        let default_out = match method {
            Method::Rk4(m) => m.step,
            Method::Exact(m) => m.step,
            Method::Dopri5(_) => 0.005,
        };
        let output_step = self.output_step.unwrap_or(default_out.min(self.duration));
        if !(output_step.is_finite() && output_step > 0.0) {
            return Err(invalid(
                "output_step",
                output_step,
                "a finite interval > 0 s",
            ));
        }
        if output_step > self.duration {
            return Err(invalid(
                "output_step",
                output_step,
                format!("at most the duration, {} s", self.duration),
            ));
        }
        let fixed = match method {
            Method::Rk4(m) => Some(m),
            Method::Exact(e) => Some(Rk4::with_step(e.step)),
            Method::Dopri5(_) => None,
        };
        if let Some(m) = fixed {
            if m.step > self.duration {
                return Err(invalid(
                    "solver.step",
                    m.step,
                    format!("at most the duration, {} s", self.duration),
                ));
            }
            let ratio = output_step / m.step;
            if (ratio - ratio.round()).abs() > 1e-9 * ratio.max(1.0) || ratio.round() < 1.0 {
                return Err(invalid(
                    "output_step",
                    output_step,
                    format!("a whole multiple of the RK4 step {} s", m.step),
                ));
            }
            let steps = self.duration / m.step;
            crate::solver::whole_steps("solver.step", m.step, self.duration)?;
            if steps > m.max_steps as f64 {
                return Err(invalid(
                    "solver.step",
                    m.step,
                    format!(
                        "a step giving at most {} steps over {} s",
                        m.max_steps, self.duration
                    ),
                ));
            }
        }
        let samples = self.duration / output_step + 1.0;
        if samples > Simulation::MAX_SAMPLES as f64 {
            return Err(invalid(
                "output_step",
                output_step,
                format!(
                    "an interval giving at most {} output samples over {} s (this gives {:.0})",
                    Simulation::MAX_SAMPLES,
                    self.duration,
                    samples
                ),
            ));
        }
        Ok(Simulation {
            model,
            road_description: self.road.describe(),
            road,
            method,
            duration: self.duration,
            output_step,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(toml: &str) -> Scenario {
        Scenario::from_toml(toml, "test").expect("parses")
    }

    #[test]
    fn switching_to_a_fixed_step_method_drops_the_tolerances_and_keeps_the_rest() {
        let s = scenario(
            "duration = 2.0\noutput_step = 0.01\n[solver]\nmethod = \"dopri5\"\nrtol = 1e-8\natol = 1e-10\nmax_step = 0.001\n",
        );
        let o = Overrides {
            method: Some(MethodKind::Rk4),
            ..Overrides::default()
        };
        let s = s.with(&o).expect("applies");
        assert_eq!(
            s.solver,
            SolverSpec {
                method: MethodKind::Rk4,
                ..SolverSpec::default()
            }
        );
        assert_eq!((s.duration, s.output_step), (2.0, Some(0.01)));
        s.to_simulation().expect("valid");
    }

    #[test]
    fn switching_to_dopri5_drops_the_step_and_keeps_the_given_tolerances() {
        let s = scenario("[solver]\nstep = 0.001\n");
        let o = Overrides {
            method: Some(MethodKind::Dopri5),
            rtol: Some(1e-9),
            ..Overrides::default()
        };
        let s = s.with(&o).expect("applies");
        assert_eq!(s.solver.step, None);
        assert_eq!(s.solver.rtol, Some(1e-9));
        assert!(matches!(
            s.to_simulation().expect("valid").method,
            Method::Dopri5(m) if m.rtol == 1e-9
        ));
    }

    #[test]
    fn the_same_method_or_between_fixed_step_methods_keeps_the_step() {
        for method in [MethodKind::Rk4, MethodKind::Exact] {
            let o = Overrides {
                method: Some(method),
                ..Overrides::default()
            };
            let s = scenario("[solver]\nstep = 0.001\n")
                .with(&o)
                .expect("applies");
            assert_eq!((s.solver.method, s.solver.step), (method, Some(0.001)));
        }
    }

    #[test]
    fn an_unknown_parameter_is_one_error_listing_the_names_and_changes_nothing() {
        let mut s = Scenario::default();
        let o = Overrides {
            preset: Some("bus".into()),
            set: vec![("k1".into(), 2e4), ("mass".into(), 3.0)],
            ..Overrides::default()
        };
        let e = o.apply(&mut s).expect_err("unknown name");
        assert_eq!(
            e.to_string(),
            "invalid vehicle = mass: expected one of ms, mus, k1, k2, k3, k4, c1, c2, c3, kt1, kt2, ct"
        );
        assert_eq!(s, Scenario::default());
    }

    #[test]
    fn overrides_replace_what_they_give_and_leave_the_rest() {
        let base = scenario("name = \"n\"\n[vehicle]\npreset = \"bus\"\nk1 = 1e5\n");
        let o = Overrides {
            tyre: Some(TyreContact::Unilateral),
            set: vec![("c1".into(), 5000.0)],
            road: Some(RoadSpec::parse("step").expect("road")),
            duration: Some(3.0),
            ..Overrides::default()
        };
        let s = base.clone().with(&o).expect("applies");
        assert_eq!(s.vehicle.preset_name(), "bus");
        assert_eq!((s.vehicle.k1, s.vehicle.c1), (Some(1e5), Some(5000.0)));
        assert_eq!(s.vehicle.tyre, Some(TyreContact::Unilateral));
        assert_eq!(s.road.kind(), "step");
        assert_eq!((s.name, s.duration), (base.name, 3.0));
        assert_eq!(
            Scenario::default()
                .with(&Overrides::default())
                .expect("applies"),
            Scenario::default()
        );
    }

    #[test]
    fn a_table_written_as_an_array_or_a_value_is_refused() {
        // Serde's derived structs would read ["bus"] as the first field (the preset).
        for text in [
            r#"vehicle = ["bus"]"#,
            r#"solver = ["dopri5"]"#,
            "solver = []",
            "solver = 3",
            r#"road = ["sine"]"#,
        ] {
            let e = Scenario::from_toml(text, "test")
                .expect_err(text)
                .to_string();
            assert!(
                e.contains("expected a table") || e.contains("invalid type"),
                "{text}: {e}"
            );
        }
        assert_eq!(
            scenario("[vehicle]\npreset = \"bus\"")
                .vehicle
                .preset
                .as_deref(),
            Some("bus")
        );
    }

    #[test]
    fn a_fixed_step_method_is_refused_a_duration_that_is_not_whole_steps() {
        for method in ["rk4", "exact"] {
            let text = format!("[solver]\nmethod = \"{method}\"\nstep = 0.003");
            match scenario(&text).to_simulation() {
                Err(Error::Invalid { field, allowed, .. }) => {
                    assert_eq!(field, "solver.step");
                    let allowed = allowed.to_string();
                    assert!(allowed.contains("1666.667"), "{allowed}");
                    assert!(allowed.contains("4.998 or 5.001 s"), "{allowed}");
                }
                other => panic!("{method}: {other:?}"),
            }
            let whole = format!("duration = 4.998\n{text}");
            assert!(scenario(&whole).to_simulation().is_ok(), "{method}");
        }
        // 5 / 0.005 is 1000 to rounding: whole.
        assert!(scenario("[solver]\nstep = 0.005").to_simulation().is_ok());
        assert!(scenario("duration = 0.3\n[solver]\nstep = 0.1")
            .to_simulation()
            .is_ok());
        // DOPRI5 chooses its own steps.
        assert!(scenario("duration = 1.2345\n[solver]\nmethod = \"dopri5\"")
            .to_simulation()
            .is_ok());
    }
}

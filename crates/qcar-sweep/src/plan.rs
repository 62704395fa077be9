//! A validated sweep: the base case, the design, the metrics, and the engine's spec.

use crate::cache::RoadCache;
use crate::check::Values;
use crate::design::Design;
use crate::param::{self, Param};
use crate::strut::StrutBase;
use crate::value::Value;
use qcar::error::{invalid, Error};
use qcar::model::QuarterCar;
use qcar::road::RoadSpec;
use qcar::scenario::Scenario;
use qcar::simulation::Method;
use qcar_batch::{Batch, BatchMethod, BatchSpec, Case, Metric};
use std::sync::Arc;

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The base case's car (parameters not varied keep these values).
    pub car: QuarterCar,
    /// The base case's road (the cases' roads are built through [`Plan::roads`], which
    /// holds this road built once).
    pub road: RoadSpec,
    /// Model, method, step and horizon shared by every case.
    pub spec: BatchSpec,
    /// The cases.
    pub design: Design,
    /// Metrics reported, in column order.
    pub metrics: Vec<Metric>,
    /// The base scenario (for re-running cases with another solver).
    pub base: Scenario,
    /// The base vehicle's strut elements, when it has any or the design varies one:
    /// each case then has a strut of its own.
    pub strut: Option<StrutBase>,
    /// Built roads shared between cases (clones of the plan share it).
    roads: Arc<RoadCache>,
}

impl Plan {
    /// Check `design` and `metrics` against `base` and build the plan. Every value of
    /// the design (each grid and list value, each end of each range) is applied to the
    /// base case alone and validated, so a bad value fails here, named by its design field.
    pub fn new(base: &Scenario, design: Design, metrics: Vec<Metric>) -> Result<Self, Error> {
        let sim = base.to_setup()?.simulation;
        let (method, step) = match sim.method {
            Method::Rk4(m) => (BatchMethod::Rk4, m.step),
            Method::Exact(m) => (BatchMethod::Exact, m.step),
            _ => return Err(invalid(
                "solver.method",
                "dopri5",
                "rk4 or exact: a sweep runs at a fixed step (its cases can be checked against DOPRI5)",
            )),
        };
        if (sim.output_step - step).abs() > 1e-12 * step {
            return Err(invalid(
                "output_step",
                sim.output_step,
                format!("the solver step {step} s (or unset): sweep metrics use every step"),
            ));
        }
        if metrics.is_empty() {
            return Err(invalid("metrics", "[]", "at least one metric"));
        }
        let spec = BatchSpec {
            kind: sim.model.kind,
            form: sim.model.form,
            tyre: sim.model.tyre,
            method,
            step,
            duration: sim.duration,
            isa: None,
            // The Wk filter runs only when its metrics are asked for.
            weighted: metrics
                .iter()
                .any(|m| matches!(m, Metric::Aw | Metric::Vdv)),
        };
        // Checks the step against the Wk filter's band too, when it runs.
        Batch::new(spec)?;
        design.validate()?;
        let strut = StrutBase::new(base, &sim.model, design.params())?;
        if strut.is_some() && method == BatchMethod::Exact {
            return Err(invalid(
                "solver.method",
                "exact",
                "rk4 for a vehicle with real elements (the exact propagator is for the linear model only)",
            ));
        }
        let plan = Self {
            car: sim.model.car,
            road: base.road.clone(),
            spec,
            design,
            metrics,
            base: base.clone(),
            strut,
            roads: Arc::new(RoadCache::new(&base.road)?),
        };
        Values {
            car: &plan.car,
            strut: plan.strut.as_ref(),
            road: &plan.road,
            design: &plan.design,
            roads: &plan.roads,
            duration: plan.spec.duration,
        }
        .check()?;
        Ok(plan)
    }

    /// The cache the cases' roads are built through.
    pub fn roads(&self) -> &RoadCache {
        &self.roads
    }

    /// Build case `i` into `values` (scratch space for the design's values). Cases whose
    /// road equals the base road, or shares its ISO 8608 profile with another case's,
    /// reuse one build: the road's data is shared, not copied.
    pub fn case(&self, i: usize, values: &mut Vec<Value>) -> Result<Case, Error> {
        self.design.case(i, values);
        let params = self.design.params();
        let mut car = self.car;
        let road = if params.iter().any(Param::is_road) {
            let mut road = self.road.clone();
            param::apply_all(&mut car, &mut road, params, values)?;
            self.roads.build(&road)?
        } else {
            param::apply_all(&mut car, &mut RoadSpec::default(), params, values)?;
            self.roads.build(&self.road)?
        };
        car.validate("vehicle")?;
        let strut = match &self.strut {
            Some(base) => Some(base.build(&car, params, values)?),
            None => None,
        };
        Ok(Case { car, road, strut })
    }

    /// The column names: `case`, the parameters, the metrics, `status`.
    pub fn columns(&self) -> Vec<String> {
        let mut c = vec!["case".to_string()];
        c.extend(self.design.params().iter().map(|p| p.name()));
        c.extend(self.metrics.iter().map(|m| m.name().to_string()));
        c.push("status".into());
        c
    }

    /// The CSV header line: `case`, the parameters, the metrics, `status`.
    pub fn header(&self) -> String {
        let mut h = self.columns().join(",");
        h.push('\n');
        h
    }
}

/// Metric names to metrics; unknown names are an error listing the known ones, and a
/// metric named twice an error too (its CSV column would be repeated).
pub fn parse_metrics<S: AsRef<str>>(names: &[S], field: &str) -> Result<Vec<Metric>, Error> {
    let mut out: Vec<Metric> = Vec::with_capacity(names.len());
    for n in names {
        let n = n.as_ref().trim();
        let m = Metric::from_name(n).ok_or_else(|| {
            invalid(
                field,
                n,
                format!(
                    "a metric: {}",
                    Metric::ALL
                        .iter()
                        .map(|m| m.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        if out.contains(&m) {
            return Err(invalid(field, n, "each metric at most once"));
        }
        out.push(m);
    }
    Ok(out)
}

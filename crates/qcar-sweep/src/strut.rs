//! The strut of each case, for a vehicle with real elements: the base scenario's element
//! tables, their curves built once, with the case's car and the elements' fields the
//! design varies (`damper.scale`, `bump_stop.gap`).

use crate::param::Param;
use crate::value::Value;
use qcar::error::{invalid, Error};
use qcar::model::{Model, QuarterCar};
use qcar::scenario::{Scenario, VehicleSpec};
use qcar::strut::Strut;
use serde_json::{json, Value as Json};
use std::sync::Arc;

/// The base vehicle's elements, from which each case's strut is made.
#[derive(Debug, Clone)]
pub struct StrutBase {
    /// The base vehicle, its tables built ([`VehicleSpec::build_tables`]).
    vehicle: VehicleSpec,
    /// The base model (its car is replaced by each case's).
    model: Model,
}

impl StrutBase {
    /// The elements of `base` when it has any or `params` vary one; `None` for a vehicle
    /// of polynomial laws alone.
    pub fn new(base: &Scenario, model: &Model, params: &[Param]) -> Result<Option<Self>, Error> {
        if base.vehicle.elements().is_empty() && !params.iter().any(Param::is_element) {
            return Ok(None);
        }
        let mut vehicle = base.vehicle.clone();
        vehicle.build_tables()?;
        Ok(Some(Self {
            vehicle,
            model: *model,
        }))
    }

    /// The strut of `car` with the elements' values of `values` (one per parameter of
    /// `params`). Errors name the element's field (`vehicle.bump_stop.gap`).
    pub fn build(
        &self,
        car: &QuarterCar,
        params: &[Param],
        values: &[Value],
    ) -> Result<Arc<Strut>, Error> {
        let mut vehicle = self.vehicle.clone();
        for (p, v) in params.iter().zip(values) {
            if let (Param::Element(f), Value::Num(x)) = (p, v) {
                vehicle.set_element_field(f, *x)?;
            }
        }
        let model = Model {
            car: *car,
            ..self.model
        };
        match vehicle.elements().build(&model, "vehicle")? {
            Some(strut) => Ok(Arc::new(strut)),
            // Unreachable: a base with elements, or one an element field was set on.
            None => Err(invalid("vehicle", "no elements", "a strut")),
        }
    }

    /// What the rows depend on, for the plan's fingerprint: every element as written,
    /// with its table's points (which may have come from a file).
    pub fn describe(&self) -> Json {
        let e = self.vehicle.elements();
        let mut out = serde_json::Map::new();
        for (kind, spec) in qcar::strut::KINDS.iter().zip(e.tables) {
            let Some(spec) = spec else { continue };
            let mut v = serde_json::to_value(spec).unwrap_or(Json::Null);
            if let (Json::Object(m), Some(t)) = (&mut v, &spec.table) {
                m.insert(
                    "table".into(),
                    json!({
                        "x": t.x(),
                        "y": t.y(),
                        "interpolation": t.interpolation().name(),
                        "scale": t.scale(),
                    }),
                );
            }
            out.insert(kind.name.into(), v);
        }
        Json::Object(out)
    }
}

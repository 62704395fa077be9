//! The batch engine with real suspension elements (tables, stops, friction) against
//! single runs of the same struts.

use qcar::model::QuarterCar;
use qcar::road::{BuiltRoad, Sine, Step};
use qcar::simulation::{Method, Setup, Simulation};
use qcar::solver::{Rk4, SolveError};
use qcar::strut::{swept_field, Strut};
use qcar::Scenario;
mod common;

use common::assert_close;
use qcar_batch::{Batch, BatchMethod, BatchSpec, Case, Isa, Metric, Metrics};
use std::sync::Arc;

/// A car with every element: a spring about its free length from a linear table, an
/// asymmetric digressive damper, a PCHIP bump stop with damping, a polynomial rebound
/// stop and friction. The stops' gaps are small so that the roads below reach them.
const FULL: &str = r#"
[vehicle]
preset = "car"

[vehicle.spring]
type = "table"
reference = "free-length"
interpolation = "linear"
points = [[-0.30, -6700.0], [-0.20, -4350.0], [-0.10, -2150.0], [0.0, 0.0]]

[vehicle.damper]
type = "digressive"
bump_low = 1100.0
bump_high = 500.0
bump_knee = 0.12
rebound_low = 2600.0
rebound_high = 1200.0
rebound_knee = 0.15

[vehicle.bump_stop]
gap = 0.02
points = [[0.0, 0.0], [0.005, 120.0], [0.01, 300.0], [0.02, 1100.0], [0.03, 3200.0], [0.045, 16000.0]]
damping = 800.0

[vehicle.rebound_stop]
gap = 0.025
k1 = 2.0e5

[vehicle.friction]
force = 40.0
"#;

/// The non-linear bus with a measured (PCHIP) damper table and a bump stop only, its
/// spring the bus's polynomial; sign-preserving even powers.
const TABLE_DAMPER: &str = r#"
[vehicle]
preset = "bus-nl"
form = "sign-preserving"

[vehicle.damper]
points = [[-1.0, -6000.0], [-0.3, -2500.0], [-0.05, -600.0], [0.0, 0.0], [0.05, 1400.0], [0.3, 5500.0], [1.0, 12000.0]]

[vehicle.bump_stop]
gap = 0.03
k1 = 1.0e5
k3 = 1.0e9
"#;

fn setup(text: &str, tyre: &str, changes: &[(&str, f64)]) -> Setup {
    let mut s = Scenario::from_toml(text, "test").expect("scenario");
    if tyre == "unilateral" {
        s.vehicle.tyre = Some(qcar::model::TyreContact::Unilateral);
    }
    for (name, value) in changes {
        let f = swept_field(name).expect("a swept field");
        s.vehicle.set_element_field(&f, *value).expect("set");
    }
    s.to_setup().expect("setup")
}

fn spec_of(setup: &Setup, step: f64, duration: f64, weighted: bool) -> BatchSpec {
    let m = setup.simulation.model;
    BatchSpec {
        kind: m.kind,
        form: m.form,
        tyre: m.tyre,
        step,
        duration,
        weighted,
        ..BatchSpec::default()
    }
}

/// The single run of `case` with `setup`'s model, as the batch runs it.
fn single(setup: &Setup, spec: &BatchSpec, case: &Case) -> (Metrics, f64) {
    let s = Setup {
        simulation: Simulation {
            model: qcar::model::Model {
                car: case.car,
                ..setup.simulation.model
            },
            road: case.road.clone(),
            road_description: String::new(),
            method: Method::Rk4(Rk4::with_step(spec.step)),
            duration: spec.duration,
            output_step: spec.step,
        },
        strut: case.strut.as_deref().cloned(),
    };
    let r = s.run().expect("the single run");
    let penetration = r
        .elements
        .as_ref()
        .map(|e| {
            e.stops
                .iter()
                .map(|s| s.peak_penetration)
                .fold(0.0, f64::max)
        })
        .unwrap_or(0.0);
    let m = Metrics::of_response_weighted(&r, spec.weighted).expect("metrics");
    (m, penetration)
}

/// Cases of `text` over sine roads (each its own, and 18 sharing one, which the batch
/// tabulates) and step roads, with the damper's scale and the bump stop's gap varied.
fn cases(text: &str, tyre: &str) -> (Setup, Vec<Case>) {
    let base = setup(text, tyre, &[]);
    let mut cases = Vec::new();
    for i in 0..54 {
        let scale = 0.6 + 0.05 * i as f64;
        let gap = 0.015 + 0.001 * (i % 7) as f64;
        let s = setup(
            text,
            tyre,
            &[("damper.scale", scale), ("bump_stop.gap", gap)],
        );
        let car = s.simulation.model.car;
        let road = match i % 3 {
            0 => BuiltRoad::Sine(Sine {
                amplitude: 0.02 + 0.002 * i as f64,
                omega: 8.0 + i as f64,
            }),
            1 => BuiltRoad::Sine(Sine {
                amplitude: 0.05,
                omega: 20.0,
            }),
            _ => BuiltRoad::Step(Step {
                height: 0.03 + 0.002 * i as f64,
                time: 0.1 + 0.0013 * i as f64,
            }),
        };
        cases.push(Case {
            car,
            road,
            strut: s.strut.map(Arc::new),
        });
    }
    (base, cases)
}

fn check(text: &str, tyre: &str, weighted: bool) {
    let (base, cases) = cases(text, tyre);
    let spec = spec_of(&base, 0.002, 1.5, weighted);
    let mut deepest = 0.0_f64;
    let want: Vec<(Metrics, f64)> = cases.iter().map(|c| single(&base, &spec, c)).collect();
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        let batch = Batch::new(BatchSpec {
            isa: Some(isa),
            ..spec
        })
        .expect("spec");
        let got = batch.run(&cases);
        for (i, (g, c)) in got.iter().zip(&cases).enumerate() {
            let g = g.as_ref().expect("the batch run");
            let (w, penetration) = &want[i];
            deepest = deepest.max(*penetration);
            assert_close(
                g,
                w,
                c.car.static_wheel_load(),
                1e-12,
                &format!("{} {tyre} case {i}", isa.name()),
            );
        }
    }
    // The stops were reached: the comparison covers their kinks.
    assert!(deepest > 1e-3, "the stops stayed clear: {deepest}");
}

#[test]
fn a_strut_of_every_element_runs_as_its_single_runs() {
    check(FULL, "bilateral", true);
    check(FULL, "bilateral", false);
}

#[test]
fn a_table_damper_and_a_polynomial_stop_run_as_their_single_runs() {
    check(TABLE_DAMPER, "bilateral", true);
}

#[test]
fn struts_on_a_unilateral_tyre_run_as_their_single_runs() {
    check(FULL, "unilateral", false);
    check(TABLE_DAMPER, "unilateral", true);
}

#[test]
fn struts_and_polynomial_cases_mix_in_one_batch() {
    let (base, mut cases) = cases(FULL, "bilateral");
    // Half of them with a damped tyre, which has kernels of its own.
    let plain: Vec<Case> = cases
        .iter()
        .take(10)
        .enumerate()
        .map(|(j, c)| Case {
            car: QuarterCar {
                ct: if j % 2 == 0 { 120.0 } else { 0.0 },
                ..c.car
            },
            strut: None,
            ..c.clone()
        })
        .collect();
    let first_plain = cases.len();
    cases.extend(plain);
    let spec = spec_of(&base, 0.005, 1.0, true);
    let got = Batch::new(spec).expect("spec").run(&cases);
    for (i, (g, c)) in got.iter().zip(&cases).enumerate() {
        let (w, _) = single(&base, &spec, c);
        assert_close(
            g.as_ref().expect("run"),
            &w,
            c.car.static_wheel_load(),
            1e-12,
            &format!("case {i}"),
        );
    }
    // The cases without a strut are the car's polynomial laws: not the strut's numbers.
    assert_ne!(
        got[0].as_ref().expect("run").get(Metric::PeakTravel),
        got[first_plain]
            .as_ref()
            .expect("run")
            .get(Metric::PeakTravel)
    );
}

#[test]
fn the_exact_propagator_refuses_a_strut_case_by_case() {
    let (base, cases) = cases(FULL, "bilateral");
    let spec = BatchSpec {
        method: BatchMethod::Exact,
        kind: qcar::model::ModelKind::Linear,
        ..spec_of(&base, 0.005, 1.0, false)
    };
    let got = Batch::new(spec).expect("spec").run(&cases[..3]);
    for g in got {
        assert!(
            matches!(g, Err(SolveError::InvalidOption { name: "method", .. })),
            "{g:?}"
        );
    }
}

#[test]
fn a_scaled_table_shares_its_points_and_scales_its_force() {
    let s = setup(TABLE_DAMPER, "bilateral", &[("damper.scale", 1.5)]);
    let scaled: &Strut = s.strut.as_ref().expect("strut");
    let base = setup(TABLE_DAMPER, "bilateral", &[]);
    let one: &Strut = base.strut.as_ref().expect("strut");
    for w in [-2.0, -0.2, -0.01, 0.0, 0.04, 0.5, 3.0] {
        assert_eq!(
            scaled.damping_force(w),
            1.5 * one.damping_force(w),
            "w = {w}"
        );
    }
}

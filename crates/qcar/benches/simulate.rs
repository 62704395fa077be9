//! Single-run speed: one 5 s quarter-car simulation at the study's settings.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use qcar::model::{preset, Model, PolynomialForm};
use qcar::road::{RoadSpec, SineSpec, StepSpec};
use qcar::scenario::Scenario;
use qcar::simulation::Simulation;

fn simulation(preset_name: &str, road: RoadSpec, nonlinear: bool) -> Simulation {
    let mut s = Scenario {
        road,
        ..Scenario::default()
    };
    s.vehicle.preset = Some(preset_name.into());
    let mut sim = s.to_simulation().expect("valid benchmark scenario");
    let car = preset(preset_name).expect("known preset").car;
    sim.model = if nonlinear {
        Model::nonlinear(car, PolynomialForm::Literal)
    } else {
        Model::linear(car)
    };
    sim
}

fn bench(c: &mut Criterion) {
    let sine = RoadSpec::Sine(SineSpec::default());
    let step = RoadSpec::Step(StepSpec::default());
    let cases = [
        (
            "car linear sine rk4 0.005",
            simulation("car", sine.clone(), false),
        ),
        (
            "car nonlinear sine rk4 0.005",
            simulation("car-nl", sine.clone(), true),
        ),
        (
            "car linear step rk4 0.005",
            simulation("car", step.clone(), false),
        ),
        (
            "car nonlinear step rk4 0.005",
            simulation("car-nl", step.clone(), true),
        ),
        (
            "bus nonlinear step rk4 0.005",
            simulation("bus-nl", step, true),
        ),
    ];
    let mut g = c.benchmark_group("states");
    for (name, sim) in &cases {
        g.bench_function(*name, |b| b.iter(|| black_box(sim.run_states())));
    }
    g.finish();
    let mut g = c.benchmark_group("response");
    for (name, sim) in &cases[..2] {
        g.bench_function(*name, |b| b.iter(|| black_box(sim.run())));
    }
    g.finish();
    let mut dp = simulation("car", sine, false);
    dp.method = qcar::Method::Dopri5(qcar::solver::Dopri5::with_tolerances(1e-8, 1e-10));
    c.bench_function("car linear sine dopri5 1e-8", |b| {
        b.iter(|| black_box(dp.run_states()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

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

/// The plainest RK4 one would write by hand for the linear car on the sine road, states
/// kept: a yardstick for the machine the benchmarks run on (the figures qcar's targets
/// quote were taken beside such a loop).
fn hand_written_rk4(car: &qcar::model::QuarterCar, amplitude: f64, omega: f64) -> Vec<[f64; 4]> {
    let (h, n) = (0.005, 1000);
    let f = |t: f64, y: &[f64; 4]| {
        let r = amplitude * (omega * t).sin();
        let fs = car.k1 * (y[0] - y[2]) + car.c1 * (y[1] - y[3]);
        [
            y[1],
            -fs / car.ms,
            y[3],
            (fs - car.kt1 * (y[2] - r)) / car.mus,
        ]
    };
    let add = |y: &[f64; 4], s: f64, k: &[f64; 4]| {
        [
            y[0] + s * k[0],
            y[1] + s * k[1],
            y[2] + s * k[2],
            y[3] + s * k[3],
        ]
    };
    let mut out = Vec::with_capacity(n + 1);
    let mut y = [0.0; 4];
    out.push(y);
    for i in 0..n {
        let t = i as f64 * h;
        let k1 = f(t, &y);
        let k2 = f(t + 0.5 * h, &add(&y, 0.5 * h, &k1));
        let k3 = f(t + 0.5 * h, &add(&y, 0.5 * h, &k2));
        let k4 = f(t + h, &add(&y, h, &k3));
        for j in 0..4 {
            y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        }
        out.push(y);
    }
    out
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
    let car = preset("car").expect("known preset").car;
    let (amplitude, omega) = match RoadSpec::Sine(SineSpec::default()).build("road") {
        Ok(qcar::road::BuiltRoad::Sine(s)) => (s.amplitude, s.omega),
        other => panic!("the default sine road: {other:?}"),
    };
    g.bench_function("hand-written rk4, car linear sine", |b| {
        b.iter(|| black_box(hand_written_rk4(black_box(&car), amplitude, omega)))
    });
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

//! Ride analysis speed: comfort weighting of a record, ISO 8608 road synthesis and
//! evaluation, a run over a random road with the unilateral tyre.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use qcar::metrics::{comfort, ComfortOptions, WeightingMethod};
use qcar::road::{Iso8608Spec, Road};
use qcar::Scenario;

fn bench(c: &mut Criterion) {
    let run = |tyre: &str, method: &str| {
        Scenario::from_toml(
            &format!("duration = 60.0\n[vehicle]\ntyre = \"{tyre}\"\n[road]\ntype = \"iso8608\"\nclass = \"D\"\n[solver]\nmethod = \"{method}\""),
            "bench",
        )
        .expect("valid scenario")
        .to_simulation()
        .expect("valid simulation")
    };
    let response = run("bilateral", "rk4").run().expect("runs");
    for (name, method) in [
        ("exact", WeightingMethod::Exact),
        ("digital", WeightingMethod::Digital),
    ] {
        let opts = ComfortOptions {
            method,
            ..ComfortOptions::default()
        };
        c.bench_function(
            &format!("comfort of 60 s at 200 Hz, {name} weighting"),
            |b| b.iter(|| comfort(black_box(&response), &opts).expect("valid")),
        );
    }
    let spec = Iso8608Spec::default();
    c.bench_function("ISO 8608 road synthesis, 250 m", |b| {
        b.iter(|| black_box(&spec).build("road").expect("valid"))
    });
    let road = spec.build("road").expect("valid");
    c.bench_function("ISO 8608 road, 1000 evaluations", |b| {
        b.iter(|| {
            (0..1000)
                .map(|i| road.sample(black_box(i as f64 * 0.0123)).0)
                .sum::<f64>()
        })
    });
    for (tyre, method) in [
        ("bilateral", "dopri5"),
        ("unilateral", "dopri5"),
        ("unilateral", "rk4"),
    ] {
        let sim = run(tyre, method);
        c.bench_function(&format!("60 s over class D, {tyre} tyre, {method}"), |b| {
            b.iter(|| sim.run().expect("runs"))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

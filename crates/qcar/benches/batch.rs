//! Batch engine throughput: cases per second on one core, with every metric, for the
//! study's 5 s sine case at h = 0.005 s, per instruction set.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use qcar::batch::{Batch, BatchMethod, BatchSpec, Case, Isa};
use qcar::model::{preset, ModelKind, QuarterCar};
use qcar::road::{BuiltRoad, Sine, Step};

const CASES: usize = 2048;

fn cases(name: &str, step_road: bool) -> Vec<Case> {
    let car = preset(name).expect("preset").car;
    (0..CASES)
        .map(|i| {
            let f = 0.8 + 0.4 * i as f64 / CASES as f64;
            Case {
                car: QuarterCar {
                    k1: car.k1 * f,
                    c1: car.c1 * (2.0 - f),
                    ..car
                },
                road: if step_road {
                    BuiltRoad::Step(Step {
                        height: 0.1 * f,
                        time: 1.0,
                    })
                } else {
                    BuiltRoad::Sine(Sine {
                        amplitude: 0.15,
                        omega: 30.0 * f,
                    })
                },
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("batch");
    g.throughput(Throughput::Elements(CASES as u64));
    g.sample_size(10);
    let runs = [
        (
            "linear-sine",
            "car",
            ModelKind::Linear,
            BatchMethod::Rk4,
            false,
        ),
        (
            "nonlinear-sine",
            "car-nl",
            ModelKind::Nonlinear,
            BatchMethod::Rk4,
            false,
        ),
        (
            "nonlinear-step",
            "bus-nl",
            ModelKind::Nonlinear,
            BatchMethod::Rk4,
            true,
        ),
        (
            "exact-sine",
            "car",
            ModelKind::Linear,
            BatchMethod::Exact,
            false,
        ),
    ];
    for (label, car, kind, method, step) in runs {
        let cs = cases(car, step);
        for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
            let batch = Batch::new(BatchSpec {
                kind,
                method,
                isa: Some(isa),
                ..BatchSpec::default()
            })
            .expect("spec");
            g.bench_with_input(BenchmarkId::new(label, isa.name()), &cs, |b, cs| {
                b.iter(|| batch.run(cs))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

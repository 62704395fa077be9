//! Batch engine throughput: cases per second on one core, with every metric, for the
//! study's 5 s sine case at h = 0.005 s, per instruction set; and, as a yardstick for
//! the machine, the plainest lock-step RK4 one would write by hand beside the engine on
//! the same cases.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use qcar::model::{preset, ModelKind, QuarterCar};
use qcar::road::{BuiltRoad, Sine, Step};
use qcar_batch::yardstick::Yardstick;
use qcar_batch::{Batch, BatchMethod, BatchSpec, Case, Isa};

const CASES: usize = 2048;

/// The preset `name` with stiffness and damping spread by +-20 %, case `i` on the road
/// `road(f)` for its spread factor `f`.
fn cases(name: &str, road: impl Fn(f64) -> BuiltRoad) -> Vec<Case> {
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
                road: road(f),
                strut: None,
            }
        })
        .collect()
}

/// A road per case: a step of `0.1 f` m at 1 s, or a sine of 0.15 m at `30 f` rad/s.
fn own_road(step_road: bool) -> impl Fn(f64) -> BuiltRoad {
    move |f| {
        if step_road {
            BuiltRoad::Step(Step {
                height: 0.1 * f,
                time: 1.0,
            })
        } else {
            BuiltRoad::Sine(Sine {
                amplitude: 0.15,
                omega: 30.0 * f,
            })
        }
    }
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
        let cs = cases(car, own_road(step));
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

/// The cases of `qcar bench-batch`: the study's car on one sine road (0.15 m at 30
/// rad/s), stiffness and damping spread by +-20 %.
fn shared_road_cases() -> Vec<Case> {
    cases("car", |_| {
        BuiltRoad::Sine(Sine {
            amplitude: 0.15,
            omega: 30.0,
        })
    })
}

/// The engine and the yardstick (`qcar_batch::yardstick`, the plain lock-step RK4 with
/// the same unweighted metrics) on the same cases, each compiled for the same
/// instruction set.
fn yardstick(c: &mut Criterion) {
    let mut g = c.benchmark_group("batch-yardstick");
    g.throughput(Throughput::Elements(CASES as u64));
    g.sample_size(10);
    let cs = shared_road_cases();
    let cars: Vec<QuarterCar> = cs.iter().map(|c| c.car).collect();
    let road = Sine {
        amplitude: 0.15,
        omega: 30.0,
    };
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        let batch = Batch::new(BatchSpec {
            isa: Some(isa),
            weighted: false,
            ..BatchSpec::default()
        })
        .expect("spec");
        let plain = Yardstick {
            isa: Some(isa),
            ..Yardstick::default()
        };
        g.bench_with_input(BenchmarkId::new("qcar", isa.name()), &cs, |b, cs| {
            b.iter(|| batch.run(cs))
        });
        g.bench_function(BenchmarkId::new("yardstick", isa.name()), |b| {
            b.iter(|| plain.run(&cars, &road).expect("the yardstick runs"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench, yardstick);
criterion_main!(benches);

//! Batch engine throughput: cases per second on one core, with every metric, for the
//! study's 5 s sine case at h = 0.005 s, per instruction set; and, as a yardstick for
//! the machine, the plainest lock-step RK4 one would write by hand beside the engine on
//! the same cases.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use qcar::model::{preset, ModelKind, QuarterCar};
use qcar::road::{BuiltRoad, Sine, Step};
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

/// The plainest lock-step RK4 for `L` linear cars on one sine road, written by hand:
/// plain arrays of lanes, the road shared by all lanes tabulated once,
/// the four stages as written, peaks of |x1|, |v1|, |a1| and |x2| kept. A yardstick, not
/// a reference: it checks nothing the engine checks (jumps, divergence, metrics).
#[inline(always)]
fn hand_written_lock_step<const L: usize>(cases: &[Case], peaks: &mut [[f64; 4]]) {
    let (h, n, amplitude, omega) = (0.005, 1000, 0.15, 30.0);
    // The road every lane shares, at each step's mid and end times, tabulated once.
    let road: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let t = k as f64 * h;
            [
                amplitude * (omega * (t + 0.5 * h)).sin(),
                amplitude * (omega * (t + h)).sin(),
            ]
        })
        .collect();
    for (group, out) in cases.chunks_exact(L).zip(peaks.chunks_exact_mut(L)) {
        let lane = |f: fn(&QuarterCar) -> f64| -> [f64; L] {
            let mut v = [0.0; L];
            for (v, c) in v.iter_mut().zip(group) {
                *v = f(&c.car);
            }
            v
        };
        let (k1, c1, kt1) = (lane(|c| c.k1), lane(|c| c.c1), lane(|c| c.kt1));
        let (inv_ms, inv_mus) = (lane(|c| 1.0 / c.ms), lane(|c| 1.0 / c.mus));
        let f = |y: &[[f64; L]; 4], r: f64| {
            let mut d = [[0.0; L]; 4];
            for i in 0..L {
                let fs = k1[i] * (y[0][i] - y[2][i]) + c1[i] * (y[1][i] - y[3][i]);
                d[0][i] = y[1][i];
                d[1][i] = -fs * inv_ms[i];
                d[2][i] = y[3][i];
                d[3][i] = (fs - kt1[i] * (y[2][i] - r)) * inv_mus[i];
            }
            d
        };
        let add = |y: &[[f64; L]; 4], s: f64, k: &[[f64; L]; 4]| {
            let mut o = *y;
            for j in 0..4 {
                for i in 0..L {
                    o[j][i] += s * k[j][i];
                }
            }
            o
        };
        let mut y = [[0.0; L]; 4];
        let mut peak = [[0.0f64; L]; 4];
        let mut r_a = 0.0;
        for &[r_h, r_b] in &road {
            let d1 = f(&y, r_a);
            let d2 = f(&add(&y, 0.5 * h, &d1), r_h);
            let d3 = f(&add(&y, 0.5 * h, &d2), r_h);
            let d4 = f(&add(&y, h, &d3), r_b);
            for i in 0..L {
                peak[0][i] = peak[0][i].max(y[0][i].abs());
                peak[1][i] = peak[1][i].max(y[1][i].abs());
                peak[2][i] = peak[2][i].max(d1[1][i].abs());
                peak[3][i] = peak[3][i].max(y[2][i].abs());
            }
            for j in 0..4 {
                for i in 0..L {
                    y[j][i] += h / 6.0 * (d1[j][i] + 2.0 * (d2[j][i] + d3[j][i]) + d4[j][i]);
                }
            }
            r_a = r_b;
        }
        for (i, o) in out.iter_mut().enumerate() {
            *o = [peak[0][i], peak[1][i], peak[2][i], peak[3][i]];
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn hand_written_avx512(cases: &[Case], peaks: &mut [[f64; 4]]) {
    hand_written_lock_step::<8>(cases, peaks)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn hand_written_avx2(cases: &[Case], peaks: &mut [[f64; 4]]) {
    hand_written_lock_step::<4>(cases, peaks)
}

/// The engine and the hand-written loop on the same cases, per instruction set, with
/// the metrics the loop keeps (no Wk filter).
fn yardstick(c: &mut Criterion) {
    let mut g = c.benchmark_group("batch-yardstick");
    g.throughput(Throughput::Elements(CASES as u64));
    g.sample_size(10);
    let cs = shared_road_cases();
    let mut peaks = vec![[0.0; 4]; CASES];
    // The loop must compute what the engine computes, or the comparison means nothing.
    hand_written_lock_step::<4>(&cs, &mut peaks);
    let engine = Batch::new(BatchSpec::default()).expect("spec").run(&cs);
    for (p, m) in peaks.iter().zip(&engine) {
        let m = m.as_ref().expect("the engine's case runs");
        let want = [m.peak_x1, m.peak_v1, m.peak_a1, m.peak_x2];
        for (got, want) in p.iter().zip(want) {
            assert!(
                (got - want).abs() <= 1e-9 * want.abs(),
                "yardstick {got} vs engine {want}"
            );
        }
    }
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        let batch = Batch::new(BatchSpec {
            isa: Some(isa),
            weighted: false,
            ..BatchSpec::default()
        })
        .expect("spec");
        g.bench_with_input(BenchmarkId::new("qcar", isa.name()), &cs, |b, cs| {
            b.iter(|| batch.run(cs))
        });
        g.bench_function(BenchmarkId::new("hand-written", isa.name()), |b| {
            b.iter(|| {
                match isa {
                    // SAFETY: `Isa::available` checked that this CPU has the features.
                    #[cfg(target_arch = "x86_64")]
                    Isa::Avx512 => unsafe { hand_written_avx512(&cs, &mut peaks) },
                    #[cfg(target_arch = "x86_64")]
                    Isa::Avx2 => unsafe { hand_written_avx2(&cs, &mut peaks) },
                    _ => hand_written_lock_step::<4>(&cs, &mut peaks),
                }
                criterion::black_box(&peaks);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, yardstick);
criterion_main!(benches);

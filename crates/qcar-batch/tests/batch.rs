//! The batch engine against the scalar solver and the closed forms.

use proptest::prelude::*;
use qcar::model::{preset, Model, ModelKind, PolynomialForm, QuarterCar, TyreContact};
use qcar::road::{BuiltRoad, Sine, Step};
use qcar::simulation::{Method, Simulation};
use qcar::solver::Rk4;
mod common;

use common::assert_close;
use qcar_batch::{Batch, BatchMethod, BatchSpec, Case, Isa, Metric, Metrics};

fn scalar(spec: &BatchSpec, case: &Case) -> Option<Metrics> {
    let model = Model {
        car: case.car,
        kind: spec.kind,
        form: spec.form,
        tyre: spec.tyre,
    };
    let method = match spec.method {
        BatchMethod::Exact => Method::Exact(qcar::propagator::Exact { step: spec.step }),
        _ => Method::Rk4(Rk4::with_step(spec.step)),
    };
    let sim = Simulation {
        model,
        road: case.road.clone(),
        road_description: String::new(),
        method,
        duration: spec.duration,
        output_step: spec.step,
    };
    sim.run()
        .ok()
        .map(|r| Metrics::of_response_weighted(&r, spec.weighted).expect("metrics"))
}

fn check(spec: BatchSpec, cases: &[Case]) {
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        let batch = Batch::new(BatchSpec {
            isa: Some(isa),
            ..spec
        })
        .expect("valid spec");
        let got = batch.run(cases);
        for (i, (g, c)) in got.iter().zip(cases).enumerate() {
            let want = scalar(&spec, c);
            match (g, want) {
                (Ok(g), Some(w)) => assert_close(
                    g,
                    &w,
                    c.car.static_wheel_load(),
                    1e-12,
                    &format!("{} case {i} {c:?}", isa.name()),
                ),
                (Err(_), None) => {}
                (g, w) => panic!("case {i}: batch {g:?}, scalar {w:?}"),
            }
        }
    }
}

fn car_strategy() -> impl Strategy<Value = QuarterCar> {
    (
        prop::sample::select(vec!["car", "bus", "car-nl", "bus-nl"]),
        0.5f64..2.0,
        0.5f64..2.0,
        0.5f64..2.0,
        0.0f64..2.0,
    )
        .prop_map(|(name, m, k, c, nl)| {
            let p = preset(name).expect("preset").car;
            QuarterCar {
                ms: p.ms * m,
                k1: p.k1 * k,
                c1: p.c1 * c,
                k2: p.k2 * nl,
                k3: p.k3 * nl,
                c2: p.c2 * nl,
                kt2: p.kt2 * nl,
                ct: if nl > 1.5 { 50.0 * nl } else { 0.0 },
                ..p
            }
        })
}

fn road_strategy() -> impl Strategy<Value = BuiltRoad> {
    prop_oneof![
        (0.001f64..0.2, 1.0f64..80.0)
            .prop_map(|(amplitude, omega)| BuiltRoad::Sine(Sine { amplitude, omega })),
        // Step times on and off the step grid.
        (0.001f64..0.2, 0.0f64..1.5, any::<bool>()).prop_map(|(height, t, on_grid)| {
            let time = if on_grid {
                (t / 0.005).round() * 0.005
            } else {
                t
            };
            BuiltRoad::Step(Step { height, time })
        }),
    ]
}

fn spec_strategy() -> impl Strategy<Value = BatchSpec> {
    (
        0usize..3,
        prop::sample::select(vec![0.0005, 0.002, 0.005]),
        0.3f64..1.5,
        // Without the weighted metrics, the kernels built with FMA fuse.
        any::<bool>(),
    )
        .prop_map(|(kind, step, duration, weighted)| {
            let (kind, form) = match kind {
                0 => (ModelKind::Linear, PolynomialForm::Literal),
                1 => (ModelKind::Nonlinear, PolynomialForm::Literal),
                _ => (ModelKind::Nonlinear, PolynomialForm::SignPreserving),
            };
            BatchSpec {
                kind,
                form,
                step,
                duration,
                weighted,
                ..BatchSpec::default()
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn batch_rk4_equals_scalar_rk4(
        spec in spec_strategy(),
        cases in prop::collection::vec((car_strategy(), road_strategy()), 1..40),
    ) {
        let cases: Vec<Case> = cases.into_iter().map(|(car, road)| Case {
            car,
            road,
            strut: None,
        }).collect();
        check(spec, &cases);
    }

    #[test]
    fn batch_rk4_equals_scalar_rk4_with_a_unilateral_tyre(
        spec in spec_strategy(),
        cases in prop::collection::vec((car_strategy(), road_strategy()), 1..40),
    ) {
        let spec = BatchSpec { tyre: TyreContact::Unilateral, ..spec };
        let cases: Vec<Case> = cases.into_iter().map(|(car, road)| Case {
            car,
            road,
            strut: None,
        }).collect();
        check(spec, &cases);
    }

    #[test]
    fn batch_exact_equals_scalar_exact(
        spec in spec_strategy(),
        cases in prop::collection::vec((car_strategy(), road_strategy()), 1..40),
    ) {
        let spec = BatchSpec { kind: ModelKind::Linear, method: BatchMethod::Exact, ..spec };
        let cases: Vec<Case> = cases.into_iter().map(|(car, road)| Case {
            car,
            road,
            strut: None,
        }).collect();
        check(spec, &cases);
    }
}

#[test]
fn study_cases_and_a_diverging_case() {
    let car = preset("bus-nl").expect("preset").car;
    let mut cases = vec![
        Case {
            car,
            road: BuiltRoad::Step(Step {
                height: 0.15,
                time: 1.0,
            }),
            strut: None,
        },
        Case {
            car,
            road: BuiltRoad::Sine(Sine {
                amplitude: 0.15,
                omega: 30.0,
            }),
            strut: None,
        },
    ];
    // A spring softening so fast the sprung mass runs away: the scalar solver reports
    // divergence, and so must the batch.
    cases.push(Case {
        car: QuarterCar { k3: -1e12, ..car },
        road: BuiltRoad::Step(Step {
            height: 0.15,
            time: 0.5,
        }),
        strut: None,
    });
    for form in [PolynomialForm::Literal, PolynomialForm::SignPreserving] {
        let spec = BatchSpec {
            kind: ModelKind::Nonlinear,
            form,
            duration: 5.0,
            ..BatchSpec::default()
        };
        check(spec, &cases);
        let r = Batch::new(spec).expect("spec").run(&cases);
        assert!(r[0].is_ok() && r[1].is_ok());
        assert!(r[2].is_err(), "{:?}", r[2]);
    }
}

#[test]
fn invalid_specs_are_rejected_by_field() {
    let bad = [
        BatchSpec {
            step: 0.0,
            ..BatchSpec::default()
        },
        BatchSpec {
            duration: f64::NAN,
            ..BatchSpec::default()
        },
        BatchSpec {
            kind: ModelKind::Nonlinear,
            method: BatchMethod::Exact,
            ..BatchSpec::default()
        },
        BatchSpec {
            method: BatchMethod::Exact,
            tyre: TyreContact::Unilateral,
            ..BatchSpec::default()
        },
    ];
    for (spec, field) in bad.iter().zip(["step", "duration", "method", "method"]) {
        match Batch::new(*spec) {
            Err(qcar::Error::Invalid { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{spec:?}: {other:?}"),
        }
    }
}

/// Roads that many cases share are tabulated once (any kind): the lanes reading the table
/// reproduce single runs as the per-lane road kernels do.
#[test]
fn shared_roads_reproduce_single_runs() {
    let car = preset("car-nl").unwrap().car;
    let sine = BuiltRoad::Sine(Sine {
        amplitude: 0.05,
        omega: 21.0,
    });
    let chirp = BuiltRoad::Chirp(qcar::road::Chirp {
        amplitude: 0.02,
        f0: 0.5,
        f1: 15.0,
        sweep_time: 4.0,
        sweep: qcar::road::Sweep::Linear,
    });
    // 40 cases on the sine (enough to share), 5 on the chirp, one lone sine.
    let mut cases: Vec<Case> = (0..45)
        .map(|i| Case {
            car: QuarterCar {
                c1: car.c1 * (0.6 + 0.02 * i as f64),
                // Half of the cases on each road damped: enough of each kind to share
                // a table (the damped and the undamped tyre run in kernels apart).
                ct: if i % 2 == 0 { 50.0 } else { 0.0 },
                ..car
            },
            road: if i < 40 { sine.clone() } else { chirp.clone() },
            strut: None,
        })
        .collect();
    cases.push(Case {
        car,
        road: BuiltRoad::Sine(Sine {
            amplitude: 0.05,
            omega: 22.0,
        }),
        strut: None,
    });
    for (kind, method) in [
        (ModelKind::Linear, BatchMethod::Rk4),
        (ModelKind::Linear, BatchMethod::Exact),
        (ModelKind::Nonlinear, BatchMethod::Rk4),
    ] {
        check(
            BatchSpec {
                kind,
                method,
                ..BatchSpec::default()
            },
            &cases,
        );
    }
}

/// Without the weighted metrics the Wk filter does not run: a_w and VDV are NaN, every
/// other metric is the same (to the bit where neither run fuses its multiply-adds, to
/// 1e-12 where the unweighted one does), and a step too coarse for the filter is
/// accepted.
#[test]
fn unweighted_batches_leave_out_only_aw_and_vdv() {
    let car = preset("car").unwrap().car;
    let cases: Vec<Case> = (0..13)
        .map(|i| Case {
            car: QuarterCar {
                c1: car.c1 * (0.5 + 0.1 * i as f64),
                ..car
            },
            road: if i % 2 == 0 {
                BuiltRoad::Sine(Sine {
                    amplitude: 0.05,
                    omega: 10.0 + i as f64,
                })
            } else {
                BuiltRoad::Step(Step {
                    height: 0.1,
                    time: 0.3 + 0.01 * i as f64,
                })
            },
            strut: None,
        })
        .collect();
    for (kind, method) in [
        (ModelKind::Linear, BatchMethod::Rk4),
        (ModelKind::Linear, BatchMethod::Exact),
        (ModelKind::Nonlinear, BatchMethod::Rk4),
    ] {
        // 1001 samples: the filter's blocks end mid-run and the last one is partial.
        let spec = BatchSpec {
            kind,
            method,
            ..BatchSpec::default()
        };
        let unweighted = BatchSpec {
            weighted: false,
            ..spec
        };
        for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
            let with = Batch::new(BatchSpec {
                isa: Some(isa),
                ..spec
            })
            .unwrap()
            .run(&cases);
            let without = Batch::new(BatchSpec {
                isa: Some(isa),
                ..unweighted
            })
            .unwrap()
            .run(&cases);
            for ((w, wo), c) in with.iter().zip(&without).zip(&cases) {
                let (w, wo) = (w.as_ref().unwrap(), wo.as_ref().unwrap());
                assert!(w.aw > 0.0 && w.vdv > 0.0, "{w:?}");
                assert!(wo.aw.is_nan() && wo.vdv.is_nan(), "{wo:?}");
                if isa == Isa::Portable || method == BatchMethod::Exact {
                    // Neither run fuses: the same operations.
                    for &m in Metric::ALL {
                        if !matches!(m, Metric::Aw | Metric::Vdv) {
                            assert_eq!(w.get(m).to_bits(), wo.get(m).to_bits(), "{}", m.name());
                        }
                    }
                } else {
                    // The unweighted RK4 run fuses, the weighted one does not.
                    let w = Metrics {
                        aw: f64::NAN,
                        vdv: f64::NAN,
                        ..*w
                    };
                    let what = format!("{} {kind:?} {method:?}", isa.name());
                    assert_close(wo, &w, c.car.static_wheel_load(), 1e-12, &what);
                }
            }
        }
    }
    // 10 Hz sampling cannot carry the Wk band: refused only when the filter is wanted.
    let coarse = BatchSpec {
        step: 0.1,
        kind: ModelKind::Linear,
        method: BatchMethod::Exact,
        ..BatchSpec::default()
    };
    assert!(matches!(
        Batch::new(coarse),
        Err(qcar::Error::Invalid { ref field, .. }) if field == "step"
    ));
    let r = Batch::new(BatchSpec {
        weighted: false,
        ..coarse
    })
    .unwrap()
    .run(&cases[..1]);
    assert!(r[0].as_ref().unwrap().peak_x1 > 0.0);
}

/// Cases of the car that lift off under a unilateral tyre (a fast sine of 0.15 m, a step
/// up of 0.15 m, then falling away) and cases that do not (a gentle sine, a small step).
fn lift_off_cases(car: QuarterCar) -> (Vec<Case>, Vec<Case>) {
    let lifting = vec![
        Case {
            car,
            road: BuiltRoad::Sine(Sine {
                amplitude: 0.15,
                omega: 30.0,
            }),
            strut: None,
        },
        Case {
            car,
            road: BuiltRoad::Step(Step {
                height: -0.15,
                time: 0.2,
            }),
            strut: None,
        },
        Case {
            car: QuarterCar {
                c1: 3.0 * car.c1,
                ..car
            },
            road: BuiltRoad::Sine(Sine {
                amplitude: 0.08,
                omega: 60.0,
            }),
            strut: None,
        },
    ];
    let grounded = vec![
        Case {
            car,
            road: BuiltRoad::Sine(Sine {
                amplitude: 0.01,
                omega: 10.0,
            }),
            strut: None,
        },
        Case {
            car,
            road: BuiltRoad::Step(Step {
                height: 0.005,
                time: 0.3,
            }),
            strut: None,
        },
    ];
    (lifting, grounded)
}

/// A unilateral tyre through the batch engine: equal to the scalar RK4 run with the same
/// tyre on cases that fly and cases that stay on the road; in flight the clamped load
/// is exactly zero while lift-off is judged on the unclamped law; on cases that stay
/// on the road the tyre never clamps, so every metric equals the bilateral one.
#[test]
fn unilateral_tyre_lifts_off_as_a_single_run_does() {
    for (name, kind) in [("car", ModelKind::Linear), ("car-nl", ModelKind::Nonlinear)] {
        let car = preset(name).unwrap().car;
        let (lifting, grounded) = lift_off_cases(car);
        let spec = BatchSpec {
            kind,
            tyre: TyreContact::Unilateral,
            duration: 2.0,
            ..BatchSpec::default()
        };
        let all: Vec<Case> = lifting.iter().chain(&grounded).cloned().collect();
        check(spec, &all);
        let uni = Batch::new(spec).unwrap().run(&all);
        let bi = Batch::new(BatchSpec {
            tyre: TyreContact::Bilateral,
            ..spec
        })
        .unwrap()
        .run(&all);
        for (i, (u, b)) in uni.iter().zip(&bi).enumerate() {
            let (u, b) = (u.as_ref().unwrap(), b.as_ref().unwrap());
            if i < lifting.len() {
                assert!(u.lift_off && b.lift_off, "{name} case {i}: {u:?}");
                // The clamped load never goes below zero, and reaches it in flight.
                assert_eq!(u.min_wheel_load, 0.0, "{name} case {i}");
                assert!(b.min_wheel_load < 0.0, "{name} case {i}");
                assert!(u.peak_a1 != b.peak_a1, "{name} case {i}");
            } else {
                assert!(!u.lift_off && u.min_wheel_load > 0.0, "{name} case {i}");
                // The linear bilateral model folds its RK4 stages, the unilateral one
                // does not: equal up to rounding.
                let what = format!("{name} case {i} against the bilateral tyre");
                assert_close(u, b, car.static_wheel_load(), 1e-12, &what);
            }
        }
    }
}

/// A damped tyre under a unilateral contact (lift-off judged with the road's rate as the
/// single run estimates it) and lanes padded from a partial group still match.
#[test]
fn unilateral_damped_tyres_and_partial_groups_match_single_runs() {
    let car = QuarterCar {
        ct: 150.0,
        ..preset("car").unwrap().car
    };
    let (lifting, grounded) = lift_off_cases(car);
    let mut cases: Vec<Case> = lifting.into_iter().chain(grounded).collect();
    let undamped = preset("car").unwrap().car;
    cases.extend(lift_off_cases(undamped).0);
    for kind in [ModelKind::Linear, ModelKind::Nonlinear] {
        check(
            BatchSpec {
                kind,
                tyre: TyreContact::Unilateral,
                duration: 1.0,
                ..BatchSpec::default()
            },
            &cases,
        );
    }
}

/// With a_w and VDV wanted, every kernel computes the scalar solver's operations (no
/// fused multiply-adds: the Wk filter would amplify their rounding past 1e-12 of the
/// single run's a_w at fine steps), so all instruction sets agree bit for bit, here at
/// a step of 0.5 ms. (On roads without jumps: a lane whose group holds a jump takes that
/// step unfolded, which agrees with the folded step to rounding, and each instruction set
/// groups cases by its own width.)
#[test]
fn weighted_kernels_agree_bit_for_bit_on_every_instruction_set() {
    let car = preset("car").unwrap().car;
    // The study's undamped tyre, and (for the polynomial laws, whose kernels differ by
    // tyre damping) a damped one.
    let cases = |ct: f64| -> Vec<Case> {
        (0..11)
            .map(|i| Case {
                car: QuarterCar {
                    k1: car.k1 * (0.6 + 0.1 * i as f64),
                    ct,
                    ..car
                },
                road: BuiltRoad::Sine(Sine {
                    amplitude: 0.05,
                    omega: 6.0 + i as f64,
                }),
                strut: None,
            })
            .collect()
    };
    for (kind, method, tyre, ct) in [
        (
            ModelKind::Linear,
            BatchMethod::Rk4,
            TyreContact::Bilateral,
            0.0,
        ),
        (
            ModelKind::Linear,
            BatchMethod::Exact,
            TyreContact::Bilateral,
            0.0,
        ),
        (
            ModelKind::Nonlinear,
            BatchMethod::Rk4,
            TyreContact::Bilateral,
            0.0,
        ),
        (
            ModelKind::Nonlinear,
            BatchMethod::Rk4,
            TyreContact::Bilateral,
            150.0,
        ),
        (
            ModelKind::Linear,
            BatchMethod::Rk4,
            TyreContact::Unilateral,
            0.0,
        ),
    ] {
        let cases = cases(ct);
        let spec = |isa| BatchSpec {
            kind,
            method,
            tyre,
            step: 0.0005,
            duration: 1.0,
            isa: Some(isa),
            ..BatchSpec::default()
        };
        let portable = Batch::new(spec(Isa::Portable)).unwrap().run(&cases);
        // The portable kernel's peaks are the single runs' own bits.
        for (p, c) in portable.iter().zip(&cases) {
            let (p, want) = (
                p.as_ref().unwrap(),
                scalar(&spec(Isa::Portable), c).unwrap(),
            );
            for m in [
                Metric::PeakX1,
                Metric::PeakV1,
                Metric::PeakA1,
                Metric::PeakX2,
            ] {
                let what = format!("portable {kind:?} {method:?} {tyre:?} ct {ct} {}", m.name());
                assert_eq!(p.get(m).to_bits(), want.get(m).to_bits(), "{what}");
            }
        }
        for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
            let got = Batch::new(spec(isa)).unwrap().run(&cases);
            for (g, p) in got.iter().zip(&portable) {
                let (g, p) = (g.as_ref().unwrap(), p.as_ref().unwrap());
                for &m in Metric::ALL {
                    let what = format!(
                        "{} {kind:?} {method:?} {tyre:?} ct {ct} {}",
                        isa.name(),
                        m.name()
                    );
                    assert_eq!(g.get(m).to_bits(), p.get(m).to_bits(), "{what}");
                }
            }
            // Without a_w and VDV the RK4 kernels built with FMA fuse the linear laws'
            // products-plus-sums (some bit differs), never the polynomial laws'.
            if isa != Isa::Portable && method == BatchMethod::Rk4 {
                let unweighted = BatchSpec {
                    weighted: false,
                    ..spec(isa)
                };
                let fused = Batch::new(unweighted).unwrap().run(&cases);
                let differs = fused.iter().zip(&portable).any(|(f, p)| {
                    let (f, p) = (f.as_ref().unwrap(), p.as_ref().unwrap());
                    f.peak_x1.to_bits() != p.peak_x1.to_bits()
                        || f.rms_a1.to_bits() != p.rms_a1.to_bits()
                });
                assert_eq!(
                    differs,
                    kind == ModelKind::Linear,
                    "{} {kind:?} {tyre:?}: fused rounding seen = {differs}",
                    isa.name()
                );
            }
        }
    }
}

#[test]
fn the_kernels_instruction_set_is_reported() {
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        for tyre in [TyreContact::Bilateral, TyreContact::Unilateral] {
            let batch = Batch::new(BatchSpec {
                isa: Some(isa),
                tyre,
                ..BatchSpec::default()
            })
            .expect("spec");
            assert_eq!(batch.isa(), isa);
            let want = match (isa, tyre) {
                // The unilateral kernels are built for AVX2 at most.
                (Isa::Avx512, TyreContact::Unilateral) => Isa::Avx2,
                _ => isa,
            };
            assert_eq!(batch.kernel_isa(), want, "{} {}", isa.name(), tyre.name());
        }
    }
}

#[test]
fn the_yardstick_computes_what_the_engine_computes() {
    use qcar_batch::yardstick::{Yardstick, LANES};
    for (name, kind) in [("car", ModelKind::Linear), ("car-nl", ModelKind::Nonlinear)] {
        let car = preset(name).unwrap().car;
        let road = Sine {
            amplitude: 0.15,
            omega: 30.0,
        };
        // A whole group and a short one.
        let cars: Vec<QuarterCar> = (0..LANES + 5)
            .map(|i| {
                let f = 0.8 + 0.4 * i as f64 / (LANES + 5) as f64;
                QuarterCar {
                    k1: car.k1 * f,
                    c1: car.c1 * (2.0 - f),
                    ..car
                }
            })
            .collect();
        let spec = BatchSpec {
            kind,
            weighted: false,
            ..BatchSpec::default()
        };
        for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
            let yard = Yardstick {
                kind,
                isa: Some(isa),
                ..Yardstick::default()
            };
            let got = yard.run(&cars, &road).unwrap();
            assert_eq!(got.len(), cars.len());
            for (c, g) in cars.iter().zip(&got) {
                let case = Case {
                    car: *c,
                    road: BuiltRoad::Sine(road),
                    strut: None,
                };
                let want = scalar(&spec, &case).unwrap();
                // Unfused and in another order than the single run: rounding apart.
                assert_close(
                    g,
                    &want,
                    car.static_wheel_load(),
                    1e-9,
                    &format!("{name} yardstick"),
                );
                assert_eq!(g.lift_off, want.lift_off);
            }
        }
    }
    // Its limits are refused, not run.
    let car = QuarterCar {
        ct: 100.0,
        ..preset("car").unwrap().car
    };
    let road = Sine {
        amplitude: 0.15,
        omega: 30.0,
    };
    assert!(Yardstick::default().run(&[car], &road).is_err());
    let uneven = Yardstick {
        step: 0.003,
        ..Yardstick::default()
    };
    assert!(uneven.run(&[preset("car").unwrap().car], &road).is_err());
}

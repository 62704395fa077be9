//! Modes and frequency responses against independent computations.

use qcar::frf::{self, FrfOptions, SteppedSineOptions};
use qcar::modal::modes;
use qcar::model::{preset, Model, PolynomialForm, QuarterCar};
use qcar::Error;
use std::f64::consts::PI;

type C = nalgebra::Complex<f64>;

/// det(l^2 M + l C + K) of the 2-DOF car: its characteristic polynomial.
fn char_poly(car: &QuarterCar, l: C) -> C {
    let (ms, mus, k, c, kt, ct) = (car.ms, car.mus, car.k1, car.c1, car.kt1, car.ct);
    let a = l * l * ms + l * c + k;
    let d = l * l * mus + l * (c + ct) + k + kt;
    let b = l * c + k;
    a * d - b * b
}

#[test]
fn undamped_modes_match_the_closed_form_frequencies() {
    let mut car = preset("car").unwrap().car;
    car.c1 = 0.0;
    // Ms Mus w^4 - (Ms (k + kt) + Mus k) w^2 + k kt = 0.
    let (a, b, c) = (
        car.ms * car.mus,
        -(car.ms * (car.k1 + car.kt1) + car.mus * car.k1),
        car.k1 * car.kt1,
    );
    let disc = (b * b - 4.0 * a * c).sqrt();
    let w_lo = ((-b - disc) / (2.0 * a)).sqrt();
    let w_hi = ((-b + disc) / (2.0 * a)).sqrt();
    let m = modes(&car).unwrap();
    assert_eq!(m.len(), 2);
    assert_eq!(m[0].name, "body bounce");
    assert_eq!(m[1].name, "wheel hop");
    assert!((m[0].natural_frequency - w_lo / (2.0 * PI)).abs() < 1e-9 * w_lo);
    assert!((m[1].natural_frequency - w_hi / (2.0 * PI)).abs() < 1e-9 * w_hi);
    assert!(m[0].damping_ratio.abs() < 1e-9 && m[1].damping_ratio.abs() < 1e-9);
    // Undamped shapes are real: in phase for bounce, in anti-phase for hop.
    assert!(m[0].unsprung.phase_deg.abs() < 1e-6);
    assert!((m[1].sprung.phase_deg.abs() - 180.0).abs() < 1e-6);
}

#[test]
fn damped_modes_are_roots_of_the_characteristic_polynomial() {
    for name in ["car", "bus"] {
        let mut car = preset(name).unwrap().car;
        car.ct = 150.0;
        let m = modes(&car).unwrap();
        assert_eq!(m.len(), 2, "{name}");
        let mut roots = Vec::new();
        for md in &m {
            let l = C::new(md.eigenvalue_re, md.eigenvalue_im);
            let scale = car.ms * car.mus * l.norm().powi(4);
            assert!(char_poly(&car, l).norm() < 1e-9 * scale, "{name}: {l}");
            assert!((md.natural_frequency * 2.0 * PI - l.norm()).abs() < 1e-9 * l.norm());
            assert!((md.damping_ratio + l.re / l.norm()).abs() < 1e-12);
            // The shape solves the second row of the quadratic eigenproblem too.
            let x1 = C::from_polar(md.sprung.amplitude, md.sprung.phase_deg.to_radians());
            let x2 = C::from_polar(md.unsprung.amplitude, md.unsprung.phase_deg.to_radians());
            let row2 = -(l * car.c1 + car.k1) * x1
                + (l * l * car.mus + l * (car.c1 + car.ct) + car.k1 + car.kt1) * x2;
            assert!(
                row2.norm() < 1e-8 * scale / l.norm().powi(2),
                "{name}: {row2}"
            );
            roots.push(l);
            roots.push(l.conj());
        }
        // Vieta: product and sum of the four roots from the polynomial's coefficients.
        let prod = roots.iter().fold(C::new(1.0, 0.0), |p, r| p * r);
        let want = car.k1 * car.kt1 / (car.ms * car.mus);
        assert!((prod.re - want).abs() < 1e-9 * want && prod.im.abs() < 1e-6 * want);
        let sum: C = roots.iter().sum();
        let want = -(car.c1 / car.ms + (car.c1 + car.ct) / car.mus);
        assert!((sum.re - want).abs() < 1e-9 * want.abs());
    }
}

#[test]
fn displacement_transmissibility_tends_to_one_at_low_frequency() {
    let model = Model::linear(preset("car").unwrap().car);
    let opts = FrfOptions {
        f_min: 1e-3,
        f_max: 1e-2,
        points: 3,
        weighted: true,
    };
    let pts = frf::linear(&model, &opts).unwrap();
    let mut last_err = f64::INFINITY;
    for p in pts.iter().rev() {
        let err = (p.sprung_displacement - 1.0).abs();
        assert!(err < 1e-3, "{}: {}", p.frequency, p.sprung_displacement);
        assert!(p.suspension_travel < 1e-3 && p.sprung_phase_deg.abs() < 1.0);
        assert!((p.unsprung_displacement - 1.0).abs() < 1e-3);
        // Converging as f -> 0 (the error falls like f^2).
        assert!(err < last_err);
        last_err = err;
        assert!(p.weighted_acceleration.unwrap() < p.sprung_acceleration);
    }
    // The body resonance shows as a peak near the bounce frequency.
    let m = modes(&model.car).unwrap();
    let pts = frf::linear(
        &model,
        &FrfOptions {
            f_min: 0.3,
            f_max: 5.0,
            points: 400,
            weighted: false,
        },
    )
    .unwrap();
    let peak = pts
        .iter()
        .max_by(|a, b| a.sprung_displacement.total_cmp(&b.sprung_displacement))
        .unwrap();
    assert!(
        (peak.frequency / m[0].natural_frequency - 1.0).abs() < 0.15,
        "{}",
        peak.frequency
    );
}

#[test]
fn stepped_sine_of_a_polynomial_model_with_zero_higher_terms_is_the_linear_frf() {
    let car = preset("car").unwrap().car; // k2.. = 0
    let lin = Model::linear(car);
    let poly = Model::nonlinear(car, PolynomialForm::Literal);
    let opts = FrfOptions {
        f_min: 0.5,
        f_max: 20.0,
        points: 5,
        weighted: false,
    };
    let a = frf::linear(&lin, &opts).unwrap();
    let b = frf::stepped_sine(&poly, &opts, &SteppedSineOptions::default()).unwrap();
    for (p, q) in a.iter().zip(&b) {
        let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1e-12);
        assert!(
            rel(p.sprung_displacement, q.sprung_displacement) < 1e-4,
            "{p:?}\n{q:?}"
        );
        assert!(rel(p.sprung_acceleration, q.sprung_acceleration) < 1e-4);
        assert!(rel(p.suspension_travel, q.suspension_travel) < 1e-4);
        assert!(rel(p.unsprung_displacement, q.unsprung_displacement) < 1e-4);
        assert!(rel(p.tyre_force, q.tyre_force) < 1e-4);
        assert!((p.sprung_phase_deg - q.sprung_phase_deg).abs() < 0.01);
    }
}

#[test]
fn non_linear_response_depends_on_amplitude_and_tends_to_linear_when_small() {
    let car = preset("car-nl").unwrap().car;
    let nl = Model::nonlinear(car, PolynomialForm::SignPreserving);
    let lin = Model::linear(car);
    let opts = FrfOptions {
        f_min: 1.2,
        f_max: 1.2,
        points: 2,
        weighted: false,
    };
    let opts = FrfOptions { f_max: 1.3, ..opts };
    let l = frf::linear(&lin, &opts).unwrap();
    let small = frf::stepped_sine(
        &nl,
        &opts,
        &SteppedSineOptions {
            amplitude: 1e-4,
            ..Default::default()
        },
    )
    .unwrap();
    let large = frf::stepped_sine(
        &nl,
        &opts,
        &SteppedSineOptions {
            amplitude: 0.05,
            ..Default::default()
        },
    )
    .unwrap();
    for i in 0..2 {
        let d_small = (small[i].sprung_displacement / l[i].sprung_displacement - 1.0).abs();
        let d_large = (large[i].sprung_displacement / l[i].sprung_displacement - 1.0).abs();
        assert!(d_small < 0.01, "{d_small}");
        assert!(
            d_large > 5.0 * d_small && d_large > 0.02,
            "{d_large} vs {d_small}"
        );
    }
}

#[test]
fn bad_frf_options_are_rejected_with_the_field_named() {
    let model = Model::linear(preset("car").unwrap().car);
    let field = |r: Result<Vec<frf::FrfPoint>, Error>| match r {
        Err(Error::Invalid { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let d = FrfOptions::default();
    assert_eq!(
        field(frf::linear(&model, &FrfOptions { f_min: 0.0, ..d })),
        "f_min"
    );
    assert_eq!(
        field(frf::linear(&model, &FrfOptions { f_max: 0.05, ..d })),
        "f_max"
    );
    assert_eq!(
        field(frf::linear(&model, &FrfOptions { points: 1, ..d })),
        "points"
    );
    let s = SteppedSineOptions::default();
    assert_eq!(
        field(frf::stepped_sine(
            &model,
            &d,
            &SteppedSineOptions {
                amplitude: -1.0,
                ..s
            }
        )),
        "amplitude"
    );
    assert_eq!(
        field(frf::stepped_sine(
            &model,
            &d,
            &SteppedSineOptions { periods: 0, ..s }
        )),
        "periods"
    );
}

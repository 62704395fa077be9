//! No infinite or undefined figure reaches a result: each is computed finite or refused
//! with an error naming it.

use qcar::metrics::{analyse, MetricsOptions};
use qcar::model::preset;
use qcar::response::summarise;
use qcar::{Error, Scenario, Signal};

#[test]
fn an_rms_of_huge_samples_is_finite_and_right() {
    let t = [0.0, 1.0, 2.0, 3.0];
    let x = [3e300, -4e300, 3e300, -4e300];
    let s = summarise(Signal::TyreForce, &t, &x);
    // sqrt((9 + 16 + 9 + 16) / 4) = sqrt(12.5)
    assert!(
        (s.rms / 3e300 - 12.5f64.sqrt() / 3.0).abs() < 1e-15,
        "{}",
        s.rms
    );
    assert_eq!(s.peak, 4e300);
    // Ordinary samples keep the plain sum's bits.
    let y = [1.0, -2.0, 3.0, -4.0];
    assert_eq!(summarise(Signal::Road, &t, &y).rms, (30.0f64 / 4.0).sqrt());
}

#[test]
fn a_car_whose_forces_square_past_the_largest_double_has_finite_figures() {
    // Forces of some 1e299 N: their squares overflow, yet every figure is finite.
    let mut s = Scenario::default();
    for p in ["ms", "mus", "k1", "c1", "kt1"] {
        s.vehicle.set(p, 1e300).unwrap();
    }
    let r = s.to_simulation().unwrap().run().unwrap();
    let force = r.summary(Signal::TyreForce);
    assert!(force.peak > 1e290, "{force:?}");
    for summary in r.summaries() {
        assert!(
            summary.rms.is_finite() && summary.rms <= summary.peak,
            "{summary:?}"
        );
    }
    let m = analyse(&r, &MetricsOptions::default()).expect("finite metrics");
    m.check_finite().unwrap();
    assert!(m.road_holding.dynamic_load_rms > 1e290);
}

#[test]
fn modes_of_a_vanishing_sprung_mass_are_refused_not_nan() {
    let mut car = preset("car").unwrap().car;
    car.ms = 1e-300;
    match qcar::modal::modes(&car) {
        Err(Error::NonFinite { quantity, .. }) => {
            assert!(quantity.starts_with("mode "), "{quantity}")
        }
        Ok(m) => {
            // Were they computed, they must be finite and distinct.
            assert!(m.iter().all(|m| m.damping_ratio.is_finite()));
            assert_ne!(m[0].name, m[1].name);
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn frequency_responses_of_a_huge_tyre_are_refused_not_nan() {
    let mut car = preset("car").unwrap().car;
    car.kt1 = 1e300;
    let model = qcar::model::Model::linear(car);
    match qcar::frf::linear(&model, &qcar::frf::FrfOptions::default()) {
        Err(Error::NonFinite { quantity, .. }) => {
            assert_eq!(quantity, "sprung displacement at 0.1000 Hz")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_road_beyond_the_state_bound_is_named_as_the_cause_of_a_divergence() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let file = dir.join(format!("qcar-finite-{}-huge.csv", std::process::id()));
    std::fs::write(&file, "0,0\n1,1e308\n2,0\n").unwrap();
    let roads = [
        format!(
            "type = \"profile\"\nfile = {:?}\nspeed = 1.0",
            file.display().to_string()
        ),
        "type = \"sine\"\namplitude = 1e300".to_string(),
        "type = \"step\"\nheight = 1e10".to_string(),
    ];
    for road in &roads {
        for method in ["rk4", "dopri5"] {
            let text = format!("[road]\n{road}\n[solver]\nmethod = \"{method}\"");
            let s = Scenario::from_toml(&text, "test").unwrap();
            match s.to_simulation().unwrap().run() {
                Err(Error::Invalid { field, allowed, .. }) => {
                    assert_eq!(field, "road", "{road}");
                    assert!(allowed.to_string().contains("1000 m"), "{allowed}");
                }
                other => panic!("{road} {method}: {other:?}"),
            }
        }
    }
    // A car that diverges on an ordinary road (RK4 far past its stability limit) is
    // still a divergence.
    let s = Scenario::from_toml("[solver]\nstep = 0.05", "test").unwrap();
    let e = s.to_simulation().unwrap().run().unwrap_err();
    assert!(matches!(e, Error::Diverged { .. }), "{e}");
    std::fs::remove_file(file).ok();
}

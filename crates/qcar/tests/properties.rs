//! Properties over many random inputs: validation never panics, linearity, symmetry.

use proptest::prelude::*;
use qcar::model::{Model, PolynomialForm};
use qcar::road::{RoadSpec, SineSpec, StepSpec};
use qcar::scenario::{MethodKind, Scenario};
use qcar::Signal;

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e7..1e7f64,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e-300),
        1 => Just(1e300),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Any values in any field: validation answers, and a validated scenario (short enough
    /// to run in a test) runs to an answer, a response or an error, never a panic and
    /// never a non-finite sample.
    #[test]
    fn any_scenario_validates_or_errors_without_panic(
        ms in any_f64(), k1 in any_f64(), c1 in any_f64(), k4 in any_f64(),
        amp in any_f64(), omega in any_f64(), step in any_f64(), duration in any_f64(),
        output_step in proptest::option::of(any_f64()), rtol in any_f64(), atol in any_f64(),
        max_step in proptest::option::of(any_f64()), dopri in any::<bool>(),
    ) {
        let mut s = Scenario::default();
        s.vehicle.preset = Some("car-nl".into());
        s.vehicle.ms = Some(ms);
        s.vehicle.k1 = Some(k1);
        s.vehicle.c1 = Some(c1);
        s.vehicle.k4 = Some(k4);
        s.road = RoadSpec::Sine(SineSpec { amplitude: amp, omega: Some(omega), ..SineSpec::default() });
        s.duration = duration;
        s.output_step = output_step;
        if dopri {
            s.solver.method = MethodKind::Dopri5;
            s.solver.rtol = Some(rtol);
            s.solver.atol = Some(atol);
            s.solver.max_step = max_step;
        } else {
            s.solver.step = Some(step);
        }
        if let Ok(sim) = s.to_simulation() {
            // Only short, coarse runs are executed here; validation was exercised anyway.
            let work = sim.duration / sim.output_step.min(match sim.method {
                qcar::Method::Dopri5(m) => m.max_step,
                m => m.fixed_step().unwrap_or(f64::INFINITY),
            });
            if sim.duration <= 1.0 && work <= 1e5 {
                if let Ok(r) = sim.run() {
                    for &g in Signal::ALL {
                        prop_assert!(r.get(g).iter().all(|v| v.is_finite()));
                    }
                }
            }
        }
    }

    /// Physically valid scenarios always run: the only error allowed is a reported
    /// divergence of an unstable non-linear car.
    #[test]
    fn valid_scenarios_run_or_report_divergence(
        ms in 50.0..5000.0f64, mus in 5.0..300.0f64, k1 in 1e3..1e6f64, c1 in 0.0..2e4f64,
        kt1 in 5e4..5e6f64, k3 in -1e7..1e7f64, amp in 0.0..0.5f64, omega in 0.5..100.0f64,
        dopri in any::<bool>(), nonlinear in any::<bool>(),
    ) {
        let mut s = Scenario { duration: 1.0, ..Scenario::default() };
        s.vehicle.preset = Some(if nonlinear { "car-nl" } else { "car" }.into());
        s.vehicle.ms = Some(ms);
        s.vehicle.mus = Some(mus);
        s.vehicle.k1 = Some(k1);
        s.vehicle.c1 = Some(c1);
        s.vehicle.kt1 = Some(kt1);
        s.vehicle.k3 = Some(k3);
        s.road = RoadSpec::Sine(SineSpec { amplitude: amp, omega: Some(omega), ..SineSpec::default() });
        if dopri {
            s.solver.method = MethodKind::Dopri5;
        } else {
            s.solver.step = Some(0.0005);
        }
        let sim = s.to_simulation().map_err(|e| TestCaseError::fail(e.to_string()))?;
        match sim.run() {
            Ok(r) => prop_assert_eq!(r.len(), if dopri { 201 } else { 2001 }),
            Err(qcar::Error::Diverged { .. }) => prop_assert!(nonlinear || !dopri),
            Err(e) => prop_assert!(false, "unexpected error {}", e),
        }
    }

    /// Arbitrary text as a scenario file is parsed or rejected, never a panic.
    #[test]
    fn any_text_parses_or_errors(text in "[\\[\\]a-z_=\". 0-9\\n-]{0,120}") {
        let _ = Scenario::from_toml(&text, "fuzz");
    }

    /// The linear model is linear: twice the road, twice every signal.
    #[test]
    fn linear_response_scales_with_the_road(amp in 0.001..0.3f64, omega in 1.0..80.0f64, k1 in 5e3..5e4f64) {
        let run = |a: f64| {
            let mut s = Scenario { duration: 1.0, ..Scenario::default() };
            s.vehicle.k1 = Some(k1);
            s.road = RoadSpec::Sine(SineSpec { amplitude: a, omega: Some(omega), ..SineSpec::default() });
            s.to_simulation().unwrap().run().unwrap()
        };
        let (one, two) = (run(amp), run(2.0 * amp));
        // Every dynamic signal; the total tyre load carries the static load as an offset
        // (its variation is the tyre force, checked here).
        for &g in Signal::ALL.iter().filter(|&&g| g != Signal::TyreLoad) {
            for (x, y) in one.get(g).iter().zip(two.get(g)) {
                prop_assert!((2.0 * x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{g:?}");
            }
        }
    }

    /// Sign-preserving laws are odd, so a mirrored road mirrors the response exactly;
    /// the literal laws are not, and with a non-zero even term it does not.
    #[test]
    fn sign_preserving_response_is_odd_in_the_road(h in 0.01..0.2f64, k2 in -2e4..2e4f64) {
        let run = |height: f64, form: PolynomialForm| {
            let mut s = Scenario { duration: 2.0, ..Scenario::default() };
            s.vehicle.preset = Some("car-nl".into());
            s.vehicle.k2 = Some(k2);
            // The only even term is k2, so the literal form's asymmetry comes from it alone.
            s.vehicle.k4 = Some(0.0);
            s.vehicle.c2 = Some(0.0);
            s.vehicle.kt2 = Some(0.0);
            s.road = RoadSpec::Step(StepSpec { height, time: 0.5 });
            let mut sim = s.to_simulation().unwrap();
            sim.model = Model::nonlinear(sim.model.car, form);
            sim.run().unwrap()
        };
        let (up, down) = (run(h, PolynomialForm::SignPreserving), run(-h, PolynomialForm::SignPreserving));
        for &g in Signal::ALL.iter().filter(|&&g| g != Signal::TyreLoad) {
            for (x, y) in up.get(g).iter().zip(down.get(g)) {
                prop_assert!((x + y).abs() <= 1e-9 * (1.0 + x.abs()), "{g:?}");
            }
        }
        let (up, down) = (run(h, PolynomialForm::Literal), run(-h, PolynomialForm::Literal));
        let x1 = Signal::SprungDisplacement;
        let asym = up.get(x1).iter().zip(down.get(x1)).map(|(x, y)| (x + y).abs()).fold(0.0, f64::max);
        prop_assert!(asym > 1e-7 * k2.abs() / 2e4, "literal form with k2 = {k2} should be asymmetric, got {asym:e}");
    }
}

//! Wheel lift-off: detection from the tyre load, and the unilateral tyre whose contact
//! changes are located as events by DOPRI5.

use qcar::linear::exact_sine;
use qcar::metrics::road_holding;
use qcar::model::{preset, LinearForces, TyreContact, Undamped, Unilateral};
use qcar::problem::QuarterCarProblem;
use qcar::road::Sine;
use qcar::solver::{Dopri5, OutputGrid, Rk4, Solver};
use qcar::Scenario;

fn scenario(road: &str, tyre: &str, solver: &str) -> Scenario {
    Scenario::from_toml(
        &format!("duration = 3.0\noutput_step = 0.001\n[vehicle]\npreset = \"car\"\ntyre = \"{tyre}\"\n[road]\n{road}\n[solver]\nmethod = \"{solver}\"\n{}",
            if solver == "rk4" { "step = 0.0005" } else { "rtol = 1e-9\natol = 1e-12" }),
        "test",
    )
    .unwrap()
}

const BIG_BUMP: &str =
    "type = \"bump\"\nshape = \"half-sine\"\nheight = 0.1\nlength = 0.5\nspeed = 10.0";
const SMALL_BUMP: &str = "type = \"bump\"\nheight = 0.01\nlength = 1.0\nspeed = 5.0";

#[test]
fn a_big_fast_bump_lifts_the_wheel_and_a_small_slow_one_does_not() {
    for solver in ["rk4", "dopri5"] {
        let big = road_holding(
            &scenario(BIG_BUMP, "bilateral", solver)
                .to_simulation()
                .unwrap()
                .run()
                .unwrap(),
        );
        assert!(
            !big.lift_off.is_empty() && big.min_total_load < 0.0,
            "{solver}: {big:?}"
        );
        let small = road_holding(
            &scenario(SMALL_BUMP, "bilateral", solver)
                .to_simulation()
                .unwrap()
                .run()
                .unwrap(),
        );
        assert!(
            small.lift_off.is_empty() && small.min_total_load > 0.5 * small.static_load,
            "{solver}: {small:?}"
        );
        // With a tyre that cannot pull, the wheel flies instead: load exactly 0 there.
        let uni = road_holding(
            &scenario(BIG_BUMP, "unilateral", solver)
                .to_simulation()
                .unwrap()
                .run()
                .unwrap(),
        );
        assert!(!uni.lift_off.is_empty(), "{solver}: {uni:?}");
        assert!(
            uni.min_total_load >= 0.0 && uni.min_total_load < 1e-9,
            "{solver}: {}",
            uni.min_total_load
        );
        // The flight found from the response matches the solver's located events.
        if solver == "dopri5" {
            let first = uni.lift_off[0];
            assert!(first.duration() > 0.01, "{first:?}");
        }
        let same = road_holding(
            &scenario(SMALL_BUMP, "unilateral", solver)
                .to_simulation()
                .unwrap()
                .run()
                .unwrap(),
        );
        // No lift-off: the unilateral tyre changes nothing but rounding (the bilateral
        // linear car takes RK4's folded affine step, the unilateral one its stages).
        assert!(same.lift_off.is_empty(), "{solver}: {same:?}");
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
        for (a, b) in [
            (same.dynamic_load_rms, small.dynamic_load_rms),
            (same.dynamic_load_peak, small.dynamic_load_peak),
            (same.min_total_load, small.min_total_load),
            (same.dynamic_load_peak_time, small.dynamic_load_peak_time),
        ] {
            assert!(
                close(a, b),
                "{solver}: no lift-off, the unilateral tyre changes nothing: {a} vs {b}"
            );
        }
    }
}

/// The study's sine road (0.15 m at 30 rad/s) lifts the car's wheel within 0.06 s.
fn first_lift_off_exact() -> f64 {
    let car = preset("car").unwrap().car;
    let fz = car.static_wheel_load();
    // Before contact is first lost the unilateral car is the linear car: bisect the
    // exact solution's total load static - kt (x2 - r).
    let load = |t: f64| {
        let y = exact_sine(&car, 0.15, 30.0, t).unwrap();
        fz - car.kt1 * (y[2] - 0.15 * (30.0 * t).sin())
    };
    let (mut lo, mut hi) = (0.0, 0.1);
    assert!(load(lo) > 0.0 && load(hi) < 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if load(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn events(rtol: f64) -> (Vec<f64>, Vec<[f64; 4]>) {
    let car = preset("car").unwrap().car;
    let road = Sine {
        amplitude: 0.15,
        omega: 30.0,
    };
    let forces = Unilateral::new(LinearForces::<Undamped>::new(&car), car.static_wheel_load());
    let p = QuarterCarProblem::new(car.ms, car.mus, forces, &road);
    let mut at = Vec::new();
    let mut states = Vec::new();
    Dopri5::with_tolerances(rtol, rtol * 1e-3)
        .solve_with_events(
            &p,
            [0.0; 4],
            &OutputGrid::new(0.0, 1.0, 0.01),
            |_, _| {},
            |t, y| {
                at.push(t);
                states.push(*y);
            },
        )
        .unwrap();
    (at, states)
}

#[test]
fn dopri5_locates_the_lift_off_instant_of_the_exact_solution() {
    let exact = first_lift_off_exact();
    let car = preset("car").unwrap().car;
    for rtol in [1e-8, 1e-11] {
        let (at, states) = events(rtol);
        assert!(at.len() >= 4, "{at:?}");
        let err = (at[0] - exact).abs();
        eprintln!(
            "rtol {rtol:e}: first lift-off at {} s, exact {exact} s, error {err:e} s; {} events",
            at[0],
            at.len()
        );
        assert!(
            err < 1e3 * rtol,
            "rtol {rtol}: {} vs {exact} ({err:e})",
            at[0]
        );
        // At every event the unclamped load is zero: the state sits on the switch.
        for (t, y) in at.iter().zip(&states) {
            let r = 0.15 * (30.0 * t).sin();
            let margin = car.static_wheel_load() - car.kt1 * (y[2] - r);
            assert!(
                margin.abs() < 1e-6 * car.static_wheel_load(),
                "t = {t}: {margin}"
            );
        }
    }
    // Later events (contact regained after flight, lost again) converge too.
    let (a, _) = events(1e-8);
    let (b, _) = events(1e-11);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-5, "{x} vs {y}");
    }
}

#[test]
fn lift_off_intervals_of_a_unilateral_run_match_the_located_events() {
    let s = Scenario::from_toml(
        "duration = 1.0\noutput_step = 0.001\n[vehicle]\ntyre = \"unilateral\"\n[road]\ntype = \"sine\"\n[solver]\nmethod = \"dopri5\"\nrtol = 1e-10\natol = 1e-13",
        "test",
    )
    .unwrap();
    let h = road_holding(&s.to_simulation().unwrap().run().unwrap());
    let (at, _) = events(1e-11);
    // Events alternate loss, regain, loss, ...: pair them into flights (the last may
    // still be in the air when the record ends).
    assert_eq!(
        h.lift_off.len(),
        at.len().div_ceil(2),
        "{:?} vs {at:?}",
        h.lift_off
    );
    for (flight, pair) in h.lift_off.iter().zip(at.chunks(2)) {
        assert!(
            (flight.start - pair[0]).abs() < 1e-5,
            "{flight:?} vs {pair:?}"
        );
        let end = pair.get(1).copied().unwrap_or(1.0);
        assert!((flight.end - end).abs() < 1e-5, "{flight:?} vs {pair:?}");
    }
    assert!((h.lift_off[0].start - first_lift_off_exact()).abs() < 1e-5);
}

#[test]
fn rk4_steps_through_contact_changes_and_still_converges() {
    // RK4 applies the clamp at every stage and does not locate the events, so its
    // error near lift-off converges at a reduced order; it still converges.
    let car = preset("car").unwrap().car;
    let road = Sine {
        amplitude: 0.15,
        omega: 30.0,
    };
    let forces = Unilateral::new(LinearForces::<Undamped>::new(&car), car.static_wheel_load());
    let p = QuarterCarProblem::new(car.ms, car.mus, forces, &road);
    let grid = OutputGrid::new(0.0, 1.0, 0.01);
    let reference = Dopri5::with_tolerances(1e-12, 1e-15)
        .solve(&p, [0.0; 4], &grid)
        .unwrap();
    let err = |h: f64| {
        let s = Rk4::with_step(h).solve(&p, [0.0; 4], &grid).unwrap();
        s.y.iter()
            .zip(&reference.y)
            .map(|(a, b)| (a[2] - b[2]).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2, e3) = (err(1e-3), err(5e-4), err(2.5e-4));
    let (o1, o2) = ((e1 / e2).log2(), (e2 / e3).log2());
    assert!(e3 < e2 && e2 < e1, "{e1:e} {e2:e} {e3:e}");
    assert!(o1 > 1.5 && o2 > 1.5, "observed orders {o1:.2}, {o2:.2}");
    eprintln!("RK4 with a unilateral tyre: errors {e1:e} {e2:e} {e3:e}, orders {o1:.2} {o2:.2}");
}

#[test]
fn tyre_contact_is_read_from_scenarios_and_rejected_when_unknown() {
    let s = scenario(SMALL_BUMP, "unilateral", "dopri5");
    assert_eq!(
        s.to_simulation().unwrap().model.tyre,
        TyreContact::Unilateral
    );
    assert!(Scenario::from_toml("[vehicle]\ntyre = \"sticky\"", "t").is_err());
}

/// The flights of a unilateral car over `road` for `duration` s, by `solver` (a TOML
/// `[solver]` body) with output every `output_step` s.
fn flights(road: &str, duration: f64, output_step: f64, solver: &str) -> Vec<(f64, f64)> {
    let s = Scenario::from_toml(
        &format!("duration = {duration}\noutput_step = {output_step}\n[vehicle]\ntyre = \"unilateral\"\n[road]\n{road}\n[solver]\n{solver}"),
        "test",
    )
    .unwrap();
    road_holding(&s.to_simulation().unwrap().run().unwrap())
        .lift_off
        .iter()
        .map(|f| (f.start, f.end))
        .collect()
}

const ROUGH: &str = "type = \"iso8608\"\nclass = \"D\"\nspeed = 25.0\nlength = 500.0\nseed = 42";

#[test]
fn flights_are_timed_by_the_solver_not_the_output_samples() {
    // The first lift-off on the study's sine road against the exact linear solution, at
    // a 5 ms output step: the solvers' located events, not the samples.
    let exact = first_lift_off_exact();
    let sine = "type = \"sine\"";
    for (solver, out, within) in [
        ("method = \"dopri5\"", 0.005, 1e-7),
        ("method = \"rk4\"\nstep = 0.001", 0.005, 1e-8),
        ("method = \"rk4\"\nstep = 0.0001", 0.005, 1e-10),
    ] {
        let f = flights(sine, 1.0, out, solver);
        assert_eq!(f.len(), 5, "{solver}: {f:?}");
        assert!(
            (f[0].0 - exact).abs() < within,
            "{solver}: {} vs {exact}",
            f[0].0
        );
    }
    // The same flights whatever the output step.
    assert_eq!(
        flights(sine, 1.0, 0.005, "method = \"dopri5\""),
        flights(sine, 1.0, 0.0005, "method = \"dopri5\"")
    );

    // The rough road: 45 flights, the shortest 0.37 ms, every one counted at a 5 ms
    // output step and timed against a DOPRI5 reference at rtol 1e-10.
    let reference = flights(
        ROUGH,
        20.0,
        0.005,
        "method = \"dopri5\"\nrtol = 1e-10\natol = 1e-13",
    );
    assert_eq!(reference.len(), 45);
    let shortest = reference
        .iter()
        .map(|f| f.1 - f.0)
        .fold(f64::INFINITY, f64::min);
    assert!(shortest < 0.005, "{shortest}");
    for (solver, out, within) in [
        ("method = \"dopri5\"", 0.005, 1e-7),
        ("method = \"rk4\"\nstep = 0.001", 0.005, 5e-5),
        ("method = \"rk4\"\nstep = 0.0002", 0.001, 5e-6),
    ] {
        let f = flights(ROUGH, 20.0, out, solver);
        assert_eq!(f.len(), reference.len(), "{solver}");
        for (a, b) in f.iter().zip(&reference) {
            let off = (a.0 - b.0).abs().max((a.1 - b.1).abs());
            assert!(off < within, "{solver}: {a:?} vs {b:?}");
        }
    }
}

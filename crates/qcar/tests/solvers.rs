//! Every solver over every reference problem, against the exact solution; convergence
//! order; tolerance proportionality; energy conservation.

mod reference;

use qcar::linear;
use qcar::model::{preset, Model, PolynomialForm, QuarterCar};
use qcar::problem::QuarterCarProblem;
use qcar::road::Road;
use qcar::scenario::Scenario;
use qcar::simulation::{Method, Simulation};
use qcar::solver::{Dopri5, OdeProblem, OutputGrid, Rk4, Solver};
use reference::Reference;

fn simulation(r: &Reference, method: Method, output_step: f64) -> Simulation {
    let mut s = Scenario {
        road: r.road.clone(),
        duration: r.duration,
        output_step: Some(output_step),
        ..Scenario::default()
    };
    if let Method::Rk4(m) = method {
        s.solver.step = Some(m.step);
    }
    let mut sim = s.to_simulation().expect("valid reference scenario");
    sim.model = Model::linear(r.car);
    sim.method = method;
    sim
}

/// Largest |x - exact| over the grid for displacements (x1, x2), and the largest |exact|.
fn displacement_error(r: &Reference, sim: &Simulation) -> (f64, f64) {
    let traj = sim.run_states().expect("solves");
    let mut err: f64 = 0.0;
    let mut peak: f64 = 0.0;
    for (t, y) in traj.t.iter().zip(&traj.y) {
        let e = r.exact(*t);
        for i in [0, 2] {
            err = err.max((y[i] - e[i]).abs());
            peak = peak.max(e[i].abs());
        }
    }
    (err, peak)
}

fn tight() -> Method {
    Method::Dopri5(Dopri5::with_tolerances(1e-12, 1e-14))
}

#[test]
fn eigen_oracle_agrees_with_matrix_exponential() {
    let mut damped = preset("car").unwrap().car;
    damped.ct = 150.0;
    for (name, car) in [
        ("car", preset("car").unwrap().car),
        ("bus", preset("bus").unwrap().car),
        ("damped-tyre car", damped),
    ] {
        for i in 0..=50 {
            let t = i as f64 * 0.1;
            let a = reference::sine(&car, 0.15, 30.0, t);
            let b = linear::exact_sine(&car, 0.15, 30.0, t).unwrap();
            let c = reference::step(&car, 0.15, 1.0, t);
            let d = linear::exact_step(&car, 0.15, 1.0, t);
            for k in 0..4 {
                assert!(
                    (a[k] - b[k]).abs() <= 1e-9 * (1.0 + b[k].abs()),
                    "{name} sine t={t}"
                );
                assert!(
                    (c[k] - d[k]).abs() <= 1e-9 * (1.0 + d[k].abs()),
                    "{name} step t={t}"
                );
            }
        }
    }
}

#[test]
fn dopri5_tight_is_within_1e8_m_of_exact_on_every_reference() {
    for r in reference::all() {
        let (err, _) = displacement_error(&r, &simulation(&r, tight(), 0.005));
        assert!(err <= 1e-8, "{}: max displacement error {err:e} m", r.name);
    }
}

#[test]
fn rk4_at_study_step_is_within_1e3_of_peak_on_every_car_reference() {
    for r in reference::all() {
        let m = Method::Rk4(Rk4::with_step(0.005));
        let (err, peak) = displacement_error(&r, &simulation(&r, m, 0.005));
        eprintln!("{}: RK4 0.005 s error {:.3e} of peak", r.name, err / peak);
        // The bus's wheel-hop mode (24.7 Hz, w h = 0.78 at 0.005 s) is resolved less well
        // than the car's (11.7 Hz): measured 1.5e-3 (sine) and 3.3e-3 (step) of the peak.
        let bound = if r.car.ms > 1000.0 { 4e-3 } else { 1e-3 };
        assert!(
            err <= bound * peak,
            "{}: error {err:e} m vs peak {peak} m",
            r.name
        );
    }
}

#[test]
fn rk4_converges_at_fourth_order_on_smooth_roads() {
    for r in reference::all().into_iter().filter(Reference::smooth) {
        let errs: Vec<f64> = [0.004, 0.002, 0.001]
            .iter()
            .map(|&h| {
                displacement_error(&r, &simulation(&r, Method::Rk4(Rk4::with_step(h)), 0.004)).0
            })
            .collect();
        for w in errs.windows(2) {
            let ratio = w[0] / w[1];
            let order = ratio.log2();
            assert!(
                (3.8..=4.3).contains(&order),
                "{}: errors {errs:?}, ratio {ratio:.2}, order {order:.2}",
                r.name
            );
        }
    }
}

#[test]
fn dopri5_error_falls_with_tolerance() {
    for r in reference::all() {
        let mut last = f64::INFINITY;
        for k in [4, 6, 8, 10] {
            let tol = 10f64.powi(-k);
            let m = Method::Dopri5(Dopri5::with_tolerances(tol, tol * 1e-2));
            let (err, _) = displacement_error(&r, &simulation(&r, m, 0.005));
            // Falls with the tolerance until rounding (about 1e-13 m here) dominates.
            assert!(
                err < last || err < 1e-12,
                "{}: error {err:e} at tol {tol:e} not below {last:e}",
                r.name
            );
            // Error is controlled: within a few orders of the tolerance times the scale.
            assert!(err < 1e3 * tol, "{}: error {err:e} at tol {tol:e}", r.name);
            last = err;
        }
    }
}

/// A flat road, for free motion.
#[derive(Debug)]
struct Flat;

impl Road for Flat {
    fn elevation(&self, _t: f64) -> f64 {
        0.0
    }
    fn rate(&self, _t: f64) -> f64 {
        0.0
    }
}

fn energy(car: &QuarterCar, y: &[f64; 4]) -> f64 {
    let d = y[0] - y[2];
    0.5 * car.ms * y[1] * y[1]
        + 0.5 * car.mus * y[3] * y[3]
        + 0.5 * car.k1 * d * d
        + 0.5 * car.kt1 * y[2] * y[2]
}

#[test]
fn undamped_free_motion_conserves_energy() {
    for name in ["car", "bus"] {
        let mut car = preset(name).unwrap().car;
        car.c1 = 0.0;
        let forces = qcar::model::LinearForces::<qcar::model::Undamped>::new(&car);
        let p = QuarterCarProblem::new(car.ms, car.mus, forces, &Flat);
        let y0 = [0.05, 0.0, -0.01, 0.3];
        let grid = OutputGrid::new(0.0, 5.0, 0.01);
        let traj = Dopri5::with_tolerances(1e-13, 1e-15)
            .solve(&p, y0, &grid)
            .unwrap();
        let e0 = energy(&car, &y0);
        let drift = traj
            .y
            .iter()
            .map(|y| ((energy(&car, y) - e0) / e0).abs())
            .fold(0.0, f64::max);
        assert!(drift <= 1e-8, "{name}: relative energy drift {drift:e}");
        // Not trivially conserved: the motion is substantial.
        assert!(traj.y.iter().any(|y| y[0] < -0.02));
    }
}

#[test]
fn polynomial_with_zero_higher_terms_equals_linear() {
    // Equal to 1e-12 of each signal's scale (1 + its peak): the linear car under RK4 takes
    // the folded affine step and the polynomial one its stages, the same arithmetic in
    // another order, so they part by rounding (measured: below 2e-13 of the scale).
    let mut worst: f64 = 0.0;
    for r in reference::all() {
        for m in [
            Method::Rk4(Rk4::with_step(0.005)),
            Method::Dopri5(Dopri5::default()),
        ] {
            let mut a = simulation(&r, m, 0.005);
            let lin = a.run().unwrap();
            for form in [PolynomialForm::Literal, PolynomialForm::SignPreserving] {
                a.model = Model::nonlinear(r.car.linearised(), form);
                let nl = a.run().unwrap();
                for &s in qcar::Signal::ALL {
                    let scale = 1.0 + lin.summary(s).peak;
                    for (x, y) in lin.get(s).iter().zip(nl.get(s)) {
                        let e = (x - y).abs() / scale;
                        worst = worst.max(e);
                        assert!(e <= 1e-12, "{} {s:?}: {x} vs {y}", r.name);
                    }
                }
            }
        }
    }
    eprintln!("worst difference {worst:e} of the signal's scale");
}

#[test]
fn dopri5_lands_on_the_step_and_counts_its_work() {
    let all = reference::all();
    let r = all.iter().find(|r| r.name.contains("1.0025")).unwrap();
    let sim = simulation(r, tight(), 0.005);
    let traj = sim.run_states().unwrap();
    assert_eq!(traj.t.len(), 1001);
    assert!(traj.stats.steps > 100 && traj.stats.rhs_evals > 6 * traj.stats.steps);
    // Just before the step the car is still at rest: no smearing of the jump backwards.
    let i = traj.t.iter().position(|&t| t > 1.0).unwrap() - 1;
    assert_eq!(traj.y[i], [0.0; 4]);
}

/// A scalar test problem unrelated to vehicles: y' = -y + u(t), u a unit step at t = 0.5.
struct Relax;

impl OdeProblem<1> for Relax {
    type Input = f64;
    fn input(&self, t: f64) -> f64 {
        if t >= 0.5 {
            1.0
        } else {
            0.0
        }
    }
    fn rhs_with(&self, _t: f64, u: &f64, y: &[f64; 1]) -> [f64; 1] {
        [-y[0] + u]
    }
    fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
        if t0 < 0.5 && 0.5 < t1 {
            vec![0.5]
        } else {
            Vec::new()
        }
    }
}

#[test]
fn solvers_are_generic_over_problems() {
    let exact = |t: f64| {
        if t < 0.5 {
            (-t).exp()
        } else {
            (-t).exp() + 1.0 - (-(t - 0.5)).exp()
        }
    };
    let grid = OutputGrid::new(0.0, 2.0, 0.1);
    let a = Rk4::with_step(0.01).solve(&Relax, [1.0], &grid).unwrap();
    let b = Dopri5::with_tolerances(1e-12, 1e-14)
        .solve(&Relax, [1.0], &grid)
        .unwrap();
    for (t, y) in a.t.iter().zip(&a.y) {
        assert!((y[0] - exact(*t)).abs() < 1e-9, "rk4 t={t}");
    }
    for (t, y) in b.t.iter().zip(&b.y) {
        assert!((y[0] - exact(*t)).abs() < 1e-11, "dopri5 t={t}");
    }
}

/// A problem whose solution blows up in finite time: y' = y^2, y(0) = 1, singular at t = 1.
struct Blowup;

impl OdeProblem<1> for Blowup {
    type Input = ();
    fn input(&self, _t: f64) {}
    fn rhs_with(&self, _t: f64, _u: &(), y: &[f64; 1]) -> [f64; 1] {
        [y[0] * y[0]]
    }
    fn state_bound(&self) -> f64 {
        1e6
    }
}

#[test]
fn divergence_is_an_error_with_time_and_state() {
    let grid = OutputGrid::new(0.0, 2.0, 0.01);
    for e in [
        Rk4::with_step(0.01)
            .solve(&Blowup, [1.0], &grid)
            .unwrap_err(),
        Dopri5::default().solve(&Blowup, [1.0], &grid).unwrap_err(),
    ] {
        match e {
            qcar::solver::SolveError::Diverged { t, ref state } => {
                assert!(t > 0.9 && t < 1.1, "{e}");
                assert!(!state.is_empty(), "{e}");
            }
            qcar::solver::SolveError::StepSizeTooSmall { t, .. } => {
                assert!(t > 0.99 && t < 1.01, "{e}")
            }
            other => panic!("unexpected {other}"),
        }
    }
}

#[test]
fn out_of_range_options_are_errors_not_hangs() {
    let grid = OutputGrid::new(0.0, 1.0, 0.1);
    let bad_rk4 = [0.0, -0.1, f64::NAN, f64::INFINITY];
    for h in bad_rk4 {
        let e = Rk4::with_step(h).solve(&Relax, [1.0], &grid).unwrap_err();
        assert!(e.to_string().contains("step"), "{e}");
    }
    for (rtol, atol) in [
        (-1.0, 1e-9),
        (0.0, 0.0),
        (f64::NAN, 1e-9),
        (1e-6, f64::INFINITY),
    ] {
        let e = Dopri5::with_tolerances(rtol, atol)
            .solve(&Relax, [1.0], &grid)
            .unwrap_err();
        assert!(
            matches!(e, qcar::solver::SolveError::InvalidOption { .. }),
            "{e}"
        );
    }
    let m = Dopri5 {
        max_step: 0.0,
        ..Dopri5::default()
    };
    assert!(m.solve(&Relax, [1.0], &grid).is_err());
    // Output spacing that is not a whole number of steps.
    let e = Rk4::with_step(0.03)
        .solve(&Relax, [1.0], &grid)
        .unwrap_err();
    assert!(e.to_string().contains("whole number"), "{e}");
    // Absurd step counts are refused before any allocation, in debug and release alike.
    let e = Rk4::with_step(1e-300).solve(&Relax, [1.0], &OutputGrid::new(0.0, 1.0, 1.0));
    assert!(
        matches!(e, Err(qcar::solver::SolveError::TooManySteps { .. })),
        "{e:?}"
    );
    let huge = OutputGrid::new(0.0, 1e300, 1e-300);
    assert!(huge.len() > 1);
    // Tiny tolerances still start with a usable step.
    let t = Dopri5::with_tolerances(1e-13, 1e-300).solve(&Relax, [1.0], &grid);
    assert!(t.is_ok(), "{t:?}");
    let backwards = OutputGrid::new(1.0, f64::NAN, 0.1);
    assert!(Rk4::default().solve(&Relax, [1.0], &backwards).is_err());
}

#[test]
fn rk4_converges_at_fourth_order_on_the_nonlinear_cars() {
    // No closed form: compare with DOPRI5 at tight tolerance on the same grid.
    for name in ["car-nl", "bus-nl"] {
        for form in [PolynomialForm::Literal, PolynomialForm::SignPreserving] {
            let run = |method: Method| {
                let mut s = Scenario {
                    duration: 3.0,
                    output_step: Some(0.004),
                    ..Scenario::default()
                };
                s.vehicle.preset = Some(name.into());
                s.solver.step = Some(method.fixed_step().unwrap_or(0.004));
                let mut sim = s.to_simulation().unwrap();
                sim.model = Model::nonlinear(sim.model.car, form);
                sim.method = method;
                sim.run_states().unwrap()
            };
            let reference = run(Method::Dopri5(Dopri5::with_tolerances(1e-12, 1e-14)));
            let err = |h: f64| {
                let t = run(Method::Rk4(Rk4::with_step(h)));
                t.y.iter()
                    .zip(&reference.y)
                    .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[2] - b[2]).abs()])
                    .fold(0.0, f64::max)
            };
            let (e1, e2, e3) = (err(0.002), err(0.001), err(0.0005));
            // The literal laws are polynomials, so smooth: order 4. The sign-preserving
            // ones have a kink in their second derivative where d, w or e cross zero
            // (d|d| is only C1), which costs RK4 about one order: measured 3.1.
            let orders = match form {
                PolynomialForm::Literal => 3.7..=4.3,
                _ => 2.8..=4.3,
            };
            for (a, b) in [(e1, e2), (e2, e3)] {
                let order = (a / b).log2();
                assert!(
                    orders.contains(&order),
                    "{name} {form:?}: errors {e1:e} {e2:e} {e3:e}, order {order:.2}"
                );
            }
        }
    }
}

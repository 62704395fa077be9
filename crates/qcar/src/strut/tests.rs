use super::*;
use crate::model::preset;
use crate::problem::QuarterCarProblem;
use crate::response::Signal;
use crate::road::Step;
use crate::scenario::Scenario;
use crate::solver::{Dopri5, OutputGrid, Solver};

fn setup(toml: &str) -> crate::simulation::Setup {
    Scenario::from_toml(toml, "test")
        .expect("parses")
        .to_setup()
        .expect("valid")
}

fn points(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> String {
    let p: Vec<String> = (0..n)
        .map(|i| {
            let x = lo + (hi - lo) * i as f64 / (n - 1) as f64;
            format!("[{x:e}, {:e}]", f(x))
        })
        .collect();
    format!("[{}]", p.join(", "))
}

const ROAD: &str = "[road]\ntype = \"bump\"\nheight = 0.08\nlength = 0.5\nspeed = 8.0\n";

#[test]
fn tables_sampled_from_the_linear_laws_give_the_linear_response_to_rounding() {
    let car = preset("car").expect("preset").car;
    for interpolation in ["linear", "pchip"] {
        let strut = format!(
            "[vehicle]\npreset = \"car\"\n[vehicle.spring]\ntype = \"table\"\ninterpolation = \"{interpolation}\"\npoints = {}\n[vehicle.damper]\ntype = \"table\"\ninterpolation = \"{interpolation}\"\npoints = {}\n{ROAD}",
            points(|d| car.k1 * d, -0.3, 0.3, 13),
            points(|w| car.c1 * w, -4.0, 4.0, 17),
        );
        let poly = format!("[vehicle]\npreset = \"car\"\n{ROAD}");
        let a = setup(&strut).run().expect("runs");
        let b = setup(&poly).run().expect("runs");
        assert!(a.elements.is_some() && b.elements.is_none());
        for s in [
            Signal::SprungAcceleration,
            Signal::SuspensionTravel,
            Signal::TyreForce,
        ] {
            let scale = b.summary(s).peak;
            let worst = a
                .get(s)
                .iter()
                .zip(b.get(s))
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-11 * scale,
                "{interpolation} {s:?}: {worst:e} of {scale:e}"
            );
        }
    }
}

#[test]
fn a_polynomial_scenario_runs_the_polynomial_code_unchanged() {
    let text = format!("[vehicle]\npreset = \"car-nl\"\ntyre = \"unilateral\"\n{ROAD}");
    let s = Scenario::from_toml(&text, "t").expect("parses");
    let a = s.to_simulation().expect("valid").run().expect("runs");
    let b = s.to_setup().expect("valid").run().expect("runs");
    assert_eq!(a, b);
}

#[test]
fn a_spring_about_its_free_length_finds_its_static_position_and_moves_as_about_it() {
    let car = preset("car").expect("preset").car;
    let k = car.k1;
    let free = format!(
        "[vehicle]\npreset = \"car\"\n[vehicle.spring]\ntype = \"table\"\nreference = \"free-length\"\npreload = 500.0\ninterpolation = \"linear\"\npoints = [[-0.5, {}], [0.1, {}]]\n{ROAD}",
        -0.5 * k,
        0.1 * k
    );
    let s = setup(&free);
    let statics = *s.strut.as_ref().expect("strut").statics().expect("statics");
    // k s0 - 500 = -Ms g, exactly a straight line's root.
    let s0 = (500.0 - car.ms * crate::model::GRAVITY) / k;
    assert!(
        (statics.suspension_deflection - s0).abs() < 1e-12,
        "{statics:?}"
    );
    let e0 = -car.static_wheel_load() / car.kt1;
    assert!((statics.tyre_deflection - e0).abs() < 1e-12);
    assert!((statics.ride_height - (s0 + e0)).abs() < 1e-12);
    assert!((statics.spring_force - car.ms * crate::model::GRAVITY).abs() < 1e-9);
    assert!((statics.stiffness - k).abs() < 1e-6 * k);
    let a = s.run().expect("runs");
    let b = setup(&format!("[vehicle]\npreset = \"car\"\n{ROAD}"))
        .run()
        .expect("runs");
    let worst = a
        .get(Signal::SuspensionTravel)
        .iter()
        .zip(b.get(Signal::SuspensionTravel))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-10, "{worst:e}");
}

#[test]
fn a_preload_above_the_sprung_weight_and_a_static_table_off_zero_are_refused() {
    let e = Scenario::from_toml(
        "[vehicle.spring]\ntype = \"table\"\nreference = \"free-length\"\npreload = 1e5\npoints = [[-0.1, -2000.0], [0.1, 2000.0]]",
        "t",
    )
    .expect("parses")
    .to_setup()
    .expect_err("topped out");
    assert_eq!(e.field(), Some("vehicle.spring.preload"));
    let e = Scenario::from_toml(
        "[vehicle.spring]\ntype = \"table\"\npoints = [[-0.1, -2000.0], [0.1, 3000.0]]",
        "t",
    )
    .expect("parses")
    .to_setup()
    .expect_err("not through zero");
    assert_eq!(e.field(), Some("vehicle.spring.points"));
}

/// The sprung mass moving down at `v` from rest position onto a bump stop, undamped:
/// the stop can store no more than the kinetic energy, so its penetration is bounded
/// by `∫_0^p K = Ms v^2 / 2`.
#[test]
fn a_stop_never_lets_the_deflection_pass_the_gap_by_more_than_its_stiffness_allows() {
    for (k1, k3) in [(2e5, 0.0), (5e4, 1e9), (1e7, 0.0)] {
        let text = format!(
            "[vehicle]\npreset = \"car\"\nc1 = 0.0\n[vehicle.bump_stop]\ngap = 0.02\nk1 = {k1}\nk3 = {k3}\n"
        );
        let s = setup(&text);
        let strut = s.strut.as_ref().expect("strut");
        let model = s.simulation.model;
        let road = Step {
            height: 0.0,
            time: 0.0,
        };
        let p = QuarterCarProblem::new(
            model.car.ms,
            model.car.mus,
            strut.forces::<crate::model::Undamped>(&model),
            &road,
        );
        let v = 1.5;
        let grid = OutputGrid::new(0.0, 0.6, 1e-4);
        let traj = Dopri5::with_tolerances(1e-10, 1e-12)
            .solve(&p, [0.0, -v, 0.0, 0.0], &grid)
            .expect("solves");
        let deepest = traj
            .y
            .iter()
            .map(|y| -(y[0] - y[2]) - 0.02)
            .fold(0.0, f64::max);
        let energy = 0.5 * model.car.ms * v * v;
        let stop = strut.bump_stop().expect("stop");
        // Largest penetration the energy allows: the root of ∫_0^p K = energy.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if stop.stiffness.integral(0.0, mid) < energy {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!(deepest > 0.0, "the stop engages");
        assert!(deepest <= hi * (1.0 + 1e-6), "{k1} {k3}: {deepest} > {hi}");
    }
}

#[test]
fn dopri5_locates_every_engagement_and_rk4_converges_through_them() {
    let text = format!(
        "duration = 1.0\n[vehicle]\npreset = \"car\"\n[vehicle.bump_stop]\ngap = 0.015\nk1 = 1.5e5\nk3 = 1e9\n[vehicle.rebound_stop]\ngap = 0.03\nk1 = 1e5\n{ROAD}[solver]\nmethod = \"dopri5\"\nrtol = 1e-11\natol = 1e-13\n"
    );
    let reference = setup(&format!("output_step = 0.0005\n{text}"))
        .run()
        .expect("runs");
    let summary = reference.elements.clone().expect("elements");
    let engagements: usize = summary.stops.iter().map(|s| s.engagements).sum();
    assert!(engagements >= 2, "{summary:?}");
    // Every change of region seen on the fine output grid is located, within a sample.
    let d = reference.get(Signal::SuspensionTravel);
    let region = |x: f64| (x < -0.015) as u8 + 2 * (x > 0.03) as u8;
    let changes: Vec<f64> = (1..d.len())
        .filter(|&i| region(d[i]) != region(d[i - 1]))
        .map(|i| reference.time[i])
        .collect();
    assert_eq!(
        summary.law_changes.len(),
        changes.len(),
        "{summary:?} {changes:?}"
    );
    for (located, seen) in summary.law_changes.iter().zip(&changes) {
        assert!(
            seen - located >= 0.0 && seen - located <= 0.0005,
            "{located} {seen}"
        );
    }
    let reference = setup(&format!("output_step = 0.01\n{text}"))
        .run()
        .expect("runs");
    let x_ref = reference.get(Signal::SuspensionTravel).to_vec();
    let rk4 = |h: f64| {
        let mut s = Scenario::from_toml(&text, "t").expect("parses");
        s.solver = crate::scenario::SolverSpec {
            step: Some(h),
            ..Default::default()
        };
        s.output_step = Some(0.01);
        let r = s.to_setup().expect("valid").run().expect("runs");
        r.get(Signal::SuspensionTravel)
            .iter()
            .zip(&x_ref)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    // The error's phase against the steps jumps from one step to the next as the kinks
    // fall at different places in them: the order is the least-squares slope of
    // log(error) against log(step) over five halvings.
    let h = [0.002, 0.001, 0.0005, 0.00025, 0.000125];
    let e: Vec<f64> = h.iter().map(|&h| rk4(h)).collect();
    let (lx, ly): (Vec<f64>, Vec<f64>) = h.iter().zip(&e).map(|(h, e)| (h.ln(), e.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / 5.0, ly.iter().sum::<f64>() / 5.0);
    let order = lx
        .iter()
        .zip(&ly)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / lx.iter().map(|x| (x - mx) * (x - mx)).sum::<f64>();
    eprintln!("RK4 through the stops: errors {e:?}, observed order {order:.2}");
    assert!(e[4] < e[0] * 1e-2, "{e:?}");
    assert!(order > 1.5, "observed order {order} ({e:?})");
}

#[test]
fn the_energy_a_damper_dissipates_over_a_cycle_is_its_loop_integral() {
    // Prescribed motion x = A sin(wt): the energy is the area of the force-displacement
    // loop (shoelace formula over the sampled loop), computed independently of the
    // time integral of F(v) v.
    let digressive = Curve::Digressive(Digressive {
        bump_low: 3000.0,
        bump_high: 800.0,
        bump_knee: 0.1,
        rebound_low: 7000.0,
        rebound_high: 2000.0,
        rebound_knee: 0.12,
    });
    let table = Curve::Table(
        Table::new(
            vec![-2.0, -0.5, -0.1, 0.0, 0.1, 0.4, 2.0],
            vec![-1800.0, -900.0, -320.0, 0.0, 600.0, 1500.0, 3600.0],
            Interpolation::Pchip,
        )
        .expect("valid"),
    );
    let friction = Friction {
        force: 80.0,
        velocity_scale: 0.01,
    };
    let (a, omega) = (0.03, 2.0 * std::f64::consts::PI * 3.0);
    for law in [digressive, table] {
        let force = |v: f64| law.eval(v) + friction.eval(v);
        let n = 200_000;
        let dt = 2.0 * std::f64::consts::PI / omega / n as f64;
        let time_integral: f64 = (0..n)
            .map(|i| {
                let t = (i as f64 + 0.5) * dt;
                let v = a * omega * (omega * t).cos();
                force(v) * v * dt
            })
            .sum();
        let loop_area: f64 = (0..n)
            .map(|i| {
                let (t0, t1) = (i as f64 * dt, (i + 1) as f64 * dt);
                let (x0, x1) = (a * (omega * t0).sin(), a * (omega * t1).sin());
                let f0 = force(a * omega * (omega * t0).cos());
                let f1 = force(a * omega * (omega * t1).cos());
                0.5 * (f0 + f1) * (x1 - x0)
            })
            .sum();
        assert!(time_integral > 0.0);
        assert!(
            (time_integral - loop_area).abs() < 1e-6 * time_integral,
            "{time_integral} vs {loop_area}"
        );
    }
    // And a linear damper's loop is the ellipse of area pi c A^2 w.
    let linear = Curve::Digressive(Digressive {
        bump_low: 1500.0,
        bump_high: 1500.0,
        bump_knee: 0.1,
        rebound_low: 1500.0,
        rebound_high: 1500.0,
        rebound_knee: 0.1,
    });
    let n = 100_000;
    let dt = 2.0 * std::f64::consts::PI / omega / n as f64;
    let e: f64 = (0..n)
        .map(|i| {
            let v = a * omega * (omega * (i as f64 + 0.5) * dt).cos();
            linear.eval(v) * v * dt
        })
        .sum();
    let exact = std::f64::consts::PI * 1500.0 * a * a * omega;
    assert!((e - exact).abs() < 1e-9 * exact, "{e} vs {exact}");
}

#[test]
fn the_linearisation_about_rest_is_the_slopes_there() {
    let s = setup(
        "[vehicle]\npreset = \"car\"\n[vehicle.damper]\ntype = \"digressive\"\nbump_low = 3000.0\nbump_high = 800.0\nbump_knee = 0.1\nrebound_low = 7000.0\nrebound_high = 2000.0\nrebound_knee = 0.12\n[vehicle.friction]\nforce = 50.0\nvelocity_scale = 0.02\n[vehicle.bump_stop]\ngap = 0.04\nk1 = 1e5\n",
    );
    let m = s.linearised();
    let car = preset("car").expect("preset").car;
    assert_eq!(m.car.k1, car.k1);
    assert_eq!(m.car.c1, 0.5 * (3000.0 + 7000.0) + 50.0 / 0.02);
    assert!(!m.car.has_nonlinear_terms());
}

#[test]
fn rk4_and_dopri5_agree_on_a_strut_with_every_element() {
    let base = format!(
        "duration = 1.5\noutput_step = 0.0005\n[vehicle]\npreset = \"car\"\ntyre = \"unilateral\"\n[vehicle.damper]\ntype = \"digressive\"\nbump_low = 1800.0\nbump_high = 600.0\nbump_knee = 0.08\nrebound_low = 4000.0\nrebound_high = 1400.0\nrebound_knee = 0.1\n[vehicle.bump_stop]\ngap = 0.02\npoints = [[0.0, 0.0], [0.01, 600.0], [0.02, 2000.0], [0.03, 6000.0]]\ndamping = 500.0\n[vehicle.friction]\nforce = 40.0\n{ROAD}"
    );
    let a = setup(&format!("{base}[solver]\nstep = 0.0005\n"))
        .run()
        .expect("runs");
    let b = setup(&format!(
        "{base}[solver]\nmethod = \"dopri5\"\nrtol = 1e-9\natol = 1e-12\n"
    ))
    .run()
    .expect("runs");
    let peak_a = a.summary(Signal::SuspensionTravel).peak;
    let peak_b = b.summary(Signal::SuspensionTravel).peak;
    assert!((peak_a - peak_b).abs() < 1e-4 * peak_b, "{peak_a} {peak_b}");
    let stop = &b.elements.as_ref().expect("elements").stops[0];
    assert!(stop.engagements >= 1 && stop.peak_force > 0.0 && stop.contact_time > 0.0);
}

#[test]
fn rk4_scans_for_contact_changes_with_the_slopes_of_its_own_stages() {
    // Under the unilateral tyre RK4 locates the contact changes; on a sine road (no
    // jumps) the scan of every step takes the step's first stage and the next one's, so
    // the run costs four right-hand sides a step and one more (the slope at the last
    // step's end).
    let text = "duration = 1.0\n[vehicle]\npreset = \"car\"\ntyre = \"unilateral\"\n[vehicle.bump_stop]\ngap = 0.015\nk1 = 1.5e5\n[road]\ntype = \"sine\"\namplitude = 0.08\nomega = 40.0\n[solver]\nmethod = \"rk4\"\nstep = 0.005\n";
    let traj = setup(text).run_states().expect("runs");
    assert_eq!(traj.stats.steps, 200);
    assert_eq!(traj.stats.rhs_evals, 4 * traj.stats.steps + 1);
    // The wheel left the road: the scan found contact changes.
    assert!(traj.events.len() >= 2, "{:?}", traj.events);
}

//! The exact discrete-time propagator against closed forms and a very tight DOPRI5.

use qcar::linear::{exact_sine, exact_step};
use qcar::model::{preset, Damped, LinearForces, QuarterCar};
use qcar::problem::QuarterCarProblem;
use qcar::propagator::Exact;
use qcar::road::{Road, Sine, Step};
use qcar::solver::{Dopri5, OutputGrid, Solver};

fn scale(y: &[[f64; 4]]) -> f64 {
    y.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()))
}

#[test]
fn step_road_on_and_off_the_sample_grid_is_followed_exactly() {
    let car = preset("car").expect("preset").car;
    for t0 in [1.0, 1.0013] {
        let road = Step {
            height: 0.15,
            time: t0,
        };
        let grid = OutputGrid::new(0.0, 3.0, 0.005);
        let tr = Exact { step: 0.005 }
            .solve(&car, &road, &grid)
            .expect("solves");
        let s = scale(&tr.y);
        let mut worst = 0.0f64;
        for (t, y) in tr.t.iter().zip(&tr.y) {
            let want = exact_step(&car, 0.15, t0, *t);
            for c in 0..4 {
                worst = worst.max((y[c] - want[c]).abs());
            }
        }
        assert!(worst <= 1e-10 * s, "t0 = {t0}: worst {worst:e} of {s:e}");
    }
}

/// A piecewise-linear road: ramps between breakpoints, one of them off the sample grid.
#[derive(Debug)]
struct Ramps {
    knots: Vec<(f64, f64)>,
}

impl Road for Ramps {
    fn elevation(&self, t: f64) -> f64 {
        let k = &self.knots;
        if t <= k[0].0 {
            return k[0].1;
        }
        for w in k.windows(2) {
            let ((t0, r0), (t1, r1)) = (w[0], w[1]);
            if t < t1 {
                return r0 + (r1 - r0) * (t - t0) / (t1 - t0);
            }
        }
        k[k.len() - 1].1
    }
    fn rate(&self, t: f64) -> f64 {
        let k = &self.knots;
        for w in k.windows(2) {
            let ((t0, r0), (t1, r1)) = (w[0], w[1]);
            if t >= t0 && t < t1 {
                return (r1 - r0) / (t1 - t0);
            }
        }
        0.0
    }
    fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.knots
            .iter()
            .map(|k| k.0)
            .filter(|&t| t > t0 && t < t1)
            .collect()
    }
}

#[test]
fn piecewise_linear_road_matches_a_very_tight_dopri5() {
    // A damped tyre, so the road's rate enters the equations too.
    let car = QuarterCar {
        ct: 300.0,
        ..preset("car").expect("preset").car
    };
    let road = Ramps {
        knots: vec![
            (0.2, 0.0),
            (0.5, 0.08),
            (0.8, 0.08),
            (1.1237, -0.03),
            (1.6, 0.0),
        ],
    };
    let grid = OutputGrid::new(0.0, 2.5, 0.01);
    let exact = Exact { step: 0.01 }
        .solve(&car, &road, &grid)
        .expect("solves");
    let problem = QuarterCarProblem::new(car.ms, car.mus, LinearForces::<Damped>::new(&car), &road);
    let tight = Dopri5 {
        rtol: 1e-12,
        atol: 1e-14,
        ..Dopri5::default()
    }
    .solve(&problem, [0.0; 4], &grid)
    .expect("solves");
    let s = scale(&tight.y);
    let worst = exact
        .y
        .iter()
        .zip(&tight.y)
        .flat_map(|(a, b)| (0..4).map(move |c| (a[c] - b[c]).abs()))
        .fold(0.0f64, f64::max);
    assert!(worst <= 1e-10 * s, "worst {worst:e} of {s:e}");
}

#[test]
fn sine_road_converges_at_second_order() {
    let car = preset("car").expect("preset").car;
    let road = Sine {
        amplitude: 0.15,
        omega: 30.0,
    };
    let err = |h: f64| {
        let grid = OutputGrid::new(0.0, 2.0, 0.02);
        let tr = Exact { step: h }.solve(&car, &road, &grid).expect("solves");
        tr.t.iter()
            .zip(&tr.y)
            .map(|(t, y)| {
                let want = exact_sine(&car, 0.15, 30.0, *t).expect("not resonant");
                (y[0] - want[0]).abs().max((y[2] - want[2]).abs())
            })
            .fold(0.0f64, f64::max)
    };
    let e: Vec<f64> = [0.01, 0.005, 0.0025].iter().map(|&h| err(h)).collect();
    for w in e.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((order - 2.0).abs() < 0.15, "errors {e:?}, order {order}");
    }
}

#[test]
fn exact_method_in_a_scenario_is_linear_only() {
    use qcar::Scenario;
    let ok = Scenario::from_toml(
        "[vehicle]\npreset = \"car\"\n[solver]\nmethod = \"exact\"\nstep = 0.005",
        "t",
    )
    .expect("parses");
    let sim = ok.to_simulation().expect("valid");
    assert!(sim.method.describe().starts_with("exact"));
    let r = sim.run().expect("runs");
    assert!(r.len() > 100);
    let bad = Scenario::from_toml(
        "[vehicle]\npreset = \"car-nl\"\nmodel = \"nonlinear\"\n[solver]\nmethod = \"exact\"",
        "t",
    )
    .expect("parses");
    match bad.to_simulation() {
        Err(qcar::Error::Invalid { field, .. }) => assert_eq!(field, "solver.method"),
        other => panic!("{other:?}"),
    }
}

//! The study's 8 cases against independent evaluations: the exact LTI solution for the
//! linear cases, and an RK4 written here (its own force laws, its own stepping) for the
//! non-linear ones.

use qcar::linear::{exact_sine, exact_step};
use qcar::model::{ModelKind, QuarterCar};
use qcar::road::RoadSpec;
use qcar::{Error, Signal};
use qcar_study::{
    relative_difference, Direction, ReportedValues, StudyResults, StudySpec, STUDY_SIGNALS,
};
use std::sync::OnceLock;

fn results() -> &'static StudyResults {
    static R: OnceLock<StudyResults> = OnceLock::new();
    R.get_or_init(|| {
        StudySpec::builtin()
            .unwrap()
            .to_study()
            .unwrap()
            .run(&ReportedValues::embedded().unwrap())
            .unwrap()
    })
}

const DT: f64 = 0.005;
const N: usize = 1000; // 5 s / 0.005 s

/// Peaks of x1, x2, v1, a1 (in STUDY_SIGNALS order) over rows `[x1, v1, x2, v2, a1]`.
fn peaks(rows: &[[f64; 5]]) -> [f64; 4] {
    let mut p = [0.0f64; 4];
    for r in rows {
        for (k, i) in [0, 2, 1, 4].into_iter().enumerate() {
            p[k] = p[k].max(r[i].abs());
        }
    }
    p
}

/// The exact linear response on the output grid, with a1 from the equations of motion.
fn exact_rows(car: &QuarterCar, road: &RoadSpec) -> Vec<[f64; 5]> {
    (0..=N)
        .map(|i| {
            let t = i as f64 * DT;
            let y = match road {
                RoadSpec::Sine(s) => exact_sine(car, s.amplitude, s.angular_frequency(), t)
                    .expect("30 rad/s is no eigenfrequency"),
                RoadSpec::Step(s) => exact_step(car, s.height, s.time, t),
                other => panic!(
                    "the study has only sine and step roads, not {}",
                    other.kind()
                ),
            };
            let a1 = -(car.k1 * (y[0] - y[2]) + car.c1 * (y[1] - y[3])) / car.ms;
            [y[0], y[1], y[2], y[3], a1]
        })
        .collect()
}

/// Accelerations of the literal polynomial quarter car, written out term by term.
fn accel(c: &QuarterCar, y: &[f64; 4], r: f64, rr: f64) -> (f64, f64) {
    let d = y[0] - y[2];
    let w = y[1] - y[3];
    let e = y[2] - r;
    let fk = c.k1 * d + c.k2 * d * d + c.k3 * d * d * d + c.k4 * d * d * d * d;
    let fc = c.c1 * w + c.c2 * w * w + c.c3 * w * w * w;
    let ft = c.kt1 * e + c.kt2 * e * e + c.ct * (y[3] - rr);
    (-(fk + fc) / c.ms, (fk + fc - ft) / c.mus)
}

/// Classical RK4 at `DT / sub` over the study's horizon, sampled every `DT`. The step
/// road is handled by integrating [0, t0] with r = 0 and [t0, 5] with r = h; the study's
/// step time is on the grid.
fn rk4_rows(c: &QuarterCar, road: &RoadSpec, sub: usize) -> Vec<[f64; 5]> {
    let h = DT / sub as f64;
    let (a, w, step_time, step_h) = match road {
        RoadSpec::Sine(s) => (s.amplitude, s.angular_frequency(), f64::INFINITY, 0.0),
        RoadSpec::Step(s) => (0.0, 0.0, s.time, s.height),
        other => panic!(
            "the study has only sine and step roads, not {}",
            other.kind()
        ),
    };
    let step_index = (step_time / h).round() as usize;
    let f = |k: usize, t: f64, y: &[f64; 4]| -> [f64; 4] {
        // Road seen by step k: its segment decides the step road's level.
        let r = a * (w * t).sin() + if k >= step_index { step_h } else { 0.0 };
        let rr = a * w * (w * t).cos();
        let (a1, a2) = accel(c, y, r, rr);
        [y[1], a1, y[3], a2]
    };
    let add = |y: &[f64; 4], s: f64, k: &[f64; 4]| -> [f64; 4] {
        [
            y[0] + s * k[0],
            y[1] + s * k[1],
            y[2] + s * k[2],
            y[3] + s * k[3],
        ]
    };
    let row = |k: usize, t: f64, y: &[f64; 4]| -> [f64; 5] {
        let d = f(k, t, y);
        [y[0], y[1], y[2], y[3], d[1]]
    };
    let mut y = [0.0; 4];
    let mut out = vec![row(0, 0.0, &y)];
    for k in 0..N * sub {
        let t = k as f64 * h;
        let k1 = f(k, t, &y);
        let k2 = f(k, t + h / 2.0, &add(&y, h / 2.0, &k1));
        let k3 = f(k, t + h / 2.0, &add(&y, h / 2.0, &k2));
        let k4 = f(k, t + h, &add(&y, h, &k3));
        for i in 0..4 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        if (k + 1) % sub == 0 {
            out.push(row(k + 1, (k + 1) as f64 * h, &y));
        }
    }
    out
}

fn spec_parts(vehicle: &str, road: &str, kind: ModelKind) -> (QuarterCar, RoadSpec) {
    let spec = StudySpec::builtin().unwrap();
    let v = spec.vehicles.iter().find(|v| v.name == vehicle).unwrap();
    let r = spec.roads.iter().find(|r| r.name == road).unwrap();
    let model = v.spec.to_model("v").unwrap();
    let car = match kind {
        ModelKind::Linear => model.car.linearised(),
        _ => model.car,
    };
    (car, r.spec.clone())
}

fn case_peaks(vehicle: &str, road: &str, kind: ModelKind) -> ([f64; 4], [f64; 4]) {
    let c = results().case(vehicle, road, kind).unwrap();
    let f = STUDY_SIGNALS.map(|s| c.peak(s).unwrap().fixed);
    let r = STUDY_SIGNALS.map(|s| c.peak(s).unwrap().reference);
    (f, r)
}

const PAIRS: [(&str, &str); 4] = [
    ("car", "sine"),
    ("car", "step"),
    ("bus", "sine"),
    ("bus", "step"),
];

#[test]
fn the_builtin_study_is_the_papers_eight_cases() {
    let spec = StudySpec::builtin().unwrap();
    let study = spec.to_study().unwrap();
    assert_eq!(study.cases.len(), 8);
    assert_eq!(study.method, "RK4, h = 0.005 s");
    assert!(study.reference_method.starts_with("DOPRI5, rtol = 1e-10"));
    let names: Vec<_> = study.vehicles.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["car", "bus"]);
    for c in &study.cases {
        assert_eq!(c.fixed.model.kind, c.kind);
        assert_eq!(c.fixed.duration, 5.0);
        assert_eq!(c.fixed.output_step, DT);
        assert_eq!(c.reference.output_step, DT);
        assert_eq!(c.fixed.model, c.reference.model);
    }
    let car = &study.cases[0].fixed.model.car;
    assert_eq!(
        (car.ms, car.mus, car.k1, car.c1, car.kt1),
        (370.0, 40.5, 21_500.0, 1_400.0, 190_900.0)
    );
    assert!((car.k3 - 1_075_000.0).abs() < 1e-6);
    let bus = &study.cases[4].fixed.model.car;
    assert_eq!(
        (bus.ms, bus.mus, bus.k1, bus.c1, bus.kt1),
        (2_050.0, 100.0, 400_000.0, 5_000.0, 2_000_000.0)
    );
}

#[test]
fn linear_peaks_agree_with_the_exact_solution() {
    for (v, r) in PAIRS {
        let (car, road) = spec_parts(v, r, ModelKind::Linear);
        let exact = peaks(&exact_rows(&car, &road));
        let (fixed, reference) = case_peaks(v, r, ModelKind::Linear);
        for k in 0..4 {
            let ef = relative_difference(fixed[k], exact[k]);
            let er = relative_difference(reference[k], exact[k]);
            // RK4 at 0.005 s: 1e-3 holds for every peak but the bus's step-road
            // acceleration (1.24e-3), where the stiff tyre's wheel-hop mode (155 rad/s,
            // w h = 0.78) costs RK4 that much. Its fourth order is checked below.
            assert!(
                ef < 1.5e-3,
                "{v} {r} {:?}: RK4 {} vs exact {} ({ef:e})",
                STUDY_SIGNALS[k],
                fixed[k],
                exact[k]
            );
            assert!(
                er < 1e-6,
                "{v} {r} {:?}: reference {} vs exact {} ({er:e})",
                STUDY_SIGNALS[k],
                reference[k],
                exact[k]
            );
        }
    }
}

#[test]
fn rk4_error_is_fourth_order_in_the_step() {
    // The study's own linear simulations, at its step and at half of it: the largest
    // error of every state over the grid falls 16-fold.
    let study = StudySpec::builtin().unwrap().to_study().unwrap();
    for c in study.cases.iter().filter(|c| c.kind == ModelKind::Linear) {
        let (v, r) = (&study.vehicles[c.vehicle].name, &study.roads[c.road].name);
        let (car, road) = spec_parts(v, r, ModelKind::Linear);
        let exact = exact_rows(&car, &road);
        let err = |h: f64| {
            let sim = qcar::Simulation {
                method: qcar::Method::Rk4(qcar::solver::Rk4::with_step(h)),
                ..c.fixed.clone()
            };
            let traj = sim.run_states().unwrap();
            let mut e = [0.0f64; 4];
            for (y, x) in traj.y.iter().zip(&exact) {
                for k in 0..4 {
                    e[k] = e[k].max((y[k] - x[k]).abs());
                }
            }
            e
        };
        let (e1, e2) = (err(DT), err(DT / 2.0));
        for k in 0..4 {
            let order = (e1[k] / e2[k]).log2();
            assert!(
                (3.6..4.4).contains(&order),
                "{v} {r} state {k}: order {order} ({:e} -> {:e})",
                e1[k],
                e2[k]
            );
        }
    }
}

#[test]
fn independent_rk4_reproduces_the_fixed_step_peaks() {
    for (v, r) in PAIRS {
        for kind in [ModelKind::Linear, ModelKind::Nonlinear] {
            let (car, road) = spec_parts(v, r, kind);
            let mine = peaks(&rk4_rows(&car, &road, 1));
            let (fixed, _) = case_peaks(v, r, kind);
            for k in 0..4 {
                let e = relative_difference(fixed[k], mine[k]);
                assert!(
                    e < 1e-9,
                    "{v} {r} {kind:?} {:?}: {} vs {} ({e:e})",
                    STUDY_SIGNALS[k],
                    fixed[k],
                    mine[k]
                );
            }
        }
    }
}

#[test]
fn nonlinear_reference_peaks_agree_with_a_much_finer_rk4() {
    for (v, r) in PAIRS {
        let (car, road) = spec_parts(v, r, ModelKind::Nonlinear);
        let fine = peaks(&rk4_rows(&car, &road, 64));
        let c = results().case(v, r, ModelKind::Nonlinear).unwrap();
        for (k, s) in STUDY_SIGNALS.iter().enumerate() {
            let p = c.peak(*s).unwrap();
            let e = relative_difference(p.reference, fine[k]);
            assert!(
                e < 1e-6,
                "{v} {r} {s:?}: reference {} vs fine RK4 {} ({e:e})",
                p.reference,
                fine[k]
            );
            // The accuracy table states the fixed step's true error.
            let truth = relative_difference(p.fixed, fine[k]);
            assert!(
                (p.relative_difference - truth).abs() < 1e-5 * truth.max(1.0),
                "{v} {r} {s:?}"
            );
        }
    }
    // The study's step is far off for the bus on the step road (its damper's cubic term
    // makes the wheel-hop transient stiff); the table must show it.
    let worst = results()
        .case("bus", "step", ModelKind::Nonlinear)
        .unwrap()
        .worst()
        .unwrap();
    assert_eq!(worst.signal, Signal::SprungAcceleration);
    assert!(worst.relative_difference > 0.1, "{worst:?}");
}

#[test]
fn every_table_row_carries_what_the_study_reports() {
    let res = results();
    assert_eq!(res.comparisons.len(), 4);
    let reported = ReportedValues::embedded().unwrap();
    for row in &reported.rows {
        let t = res.comparison(&row.vehicle, &row.road).unwrap();
        let ours = t.row(row.signal).unwrap();
        assert_eq!(ours.reported.as_ref(), Some(row));
    }
    for t in &res.comparisons {
        assert_eq!(t.rows.len(), 4);
        for (row, s) in t.rows.iter().zip(STUDY_SIGNALS) {
            assert_eq!(row.signal, s);
            let lin = res
                .case(&t.vehicle.name, &t.road.name, ModelKind::Linear)
                .unwrap();
            let nl = res
                .case(&t.vehicle.name, &t.road.name, ModelKind::Nonlinear)
                .unwrap();
            assert_eq!(row.linear, lin.peak(s).unwrap().fixed);
            assert_eq!(row.nonlinear, nl.peak(s).unwrap().fixed);
            let pct = (row.nonlinear - row.linear).abs() / row.linear * 100.0;
            assert!((row.change.percent.unwrap() - pct).abs() < 1e-9);
            let dir = if row.nonlinear > row.linear {
                Direction::Increase
            } else {
                Direction::Reduction
            };
            assert_eq!(row.change.direction, dir);
            if t.vehicle.name == "car" {
                let rep = row.reported.as_ref().unwrap();
                assert!(rep.linear.is_some() && rep.nonlinear.is_some());
                assert!(row.reported_change.is_some());
            }
        }
    }
    // The study's car step-road unsprung peak rises (0.25 -> 0.29 m) though it is listed
    // as a reduction: the implied change says so.
    let x2 = res
        .comparison("car", "step")
        .unwrap()
        .row(Signal::UnsprungDisplacement)
        .unwrap();
    assert_eq!(x2.reported_change.unwrap().direction, Direction::Increase);
    assert_eq!(
        x2.reported.as_ref().unwrap().stated_direction,
        Some(Direction::Reduction)
    );
}

#[test]
fn the_known_disagreement_with_the_study() {
    // Our linear car on the sine road, against the study's 0.2 / 0.24 / 5.85 / 149.
    let t = results().comparison("car", "sine").unwrap();
    let got: Vec<f64> = t.rows.iter().map(|r| r.linear).collect();
    for (g, want) in got.iter().zip([0.057, 0.18, 0.89, 23.6]) {
        assert!((g - want).abs() < 0.01 * want, "{g} vs about {want}");
    }
    // The step road's sprung displacement agrees with the study's 0.24 m.
    let x1 = results()
        .comparison("car", "step")
        .unwrap()
        .row(Signal::SprungDisplacement)
        .unwrap();
    assert!((x1.linear - 0.24).abs() < 0.01, "{}", x1.linear);
}

fn study_error(edit: impl FnOnce(&mut String)) -> String {
    let mut text = qcar_study::BUILTIN_TOML.to_string();
    edit(&mut text);
    match StudySpec::from_toml(&text, "test.toml").and_then(|s| s.to_study()) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_studies_are_errors_naming_the_field() {
    let replace = |from: &'static str, to: &'static str| {
        move |t: &mut String| {
            assert!(t.contains(from), "{from}");
            *t = t.replacen(from, to, 1);
        }
    };
    let cases = [
        (
            "preset = \"bus-nl\"",
            "preset = \"bus-nl\"\nms = -5",
            "vehicles[1].ms = -5",
        ),
        ("omega = 30.0", "omega = -1.0", "roads[0].omega = -1"),
        ("rtol = 1e-10", "rtol = 0.0", "reference.rtol = 0"),
        ("step = 0.005", "step = 0.003", "output_step"),
        (
            "preset = \"car-nl\"",
            "preset = \"car-nl\"\nmodel = \"linear\"",
            "vehicles[0].model",
        ),
        ("name = \"bus\"", "name = \"car\"", "vehicles[1].name"),
        ("name = \"step\"", "name = \"st ep\"", "roads[1].name"),
        (
            "preset = \"car-nl\"",
            "preset = \"truck\"",
            "vehicles[0].preset = truck",
        ),
        ("duration = 5.0", "duration = 0.0", "duration = 0"),
        ("duration = 5.0", "duraton = 5.0", "duraton"),
        ("type = \"sine\"", "type = \"cosine\"", "cosine"),
    ];
    for (from, to, want) in cases {
        let e = study_error(replace(from, to));
        assert!(e.contains(want), "wanted {want:?} in: {e}");
    }
    // Keys of list entries are checked too, and type errors name the key.
    let e = study_error(replace(
        "preset = \"car-nl\"",
        "preset = \"car-nl\"\nmss = 3",
    ));
    assert!(
        e.contains("vehicles[0]") && e.contains("unknown field `mss`"),
        "{e}"
    );
    let e = study_error(replace("omega = 30.0", "omega = \"fast\""));
    assert!(e.contains("roads[0]") && e.contains("`omega`"), "{e}");
    let e = study_error(replace("name = \"sine\"", "nom = \"sine\""));
    assert!(e.contains("roads[0].name"), "{e}");
    let e = StudySpec::from_toml("duration = 5.0\nroads = []\n", "t.toml").unwrap_err();
    assert!(
        matches!(e, Error::Parse { .. }) && e.to_string().contains("vehicles"),
        "{e}"
    );
}

#[test]
fn results_carry_the_exact_linear_peaks() {
    for (v, r) in PAIRS {
        let (car, road) = spec_parts(v, r, ModelKind::Linear);
        let exact = peaks(&exact_rows(&car, &road));
        let c = results().case(v, r, ModelKind::Linear).unwrap();
        for (k, s) in STUDY_SIGNALS.iter().enumerate() {
            let got = c.peak(*s).unwrap().exact.unwrap();
            assert!(relative_difference(got, exact[k]) < 1e-12, "{v} {r} {s:?}");
        }
        let nl = results().case(v, r, ModelKind::Nonlinear).unwrap();
        assert!(nl.peaks.iter().all(|p| p.exact.is_none()));
    }
}

#[test]
fn refining_the_step_converges_to_the_reference() {
    let study = StudySpec::builtin().unwrap().to_study().unwrap();
    let i = study
        .cases
        .iter()
        .position(|c| {
            study.vehicles[c.vehicle].name == "bus"
                && study.roads[c.road].name == "step"
                && c.kind == ModelKind::Nonlinear
        })
        .unwrap();
    let steps = study.refine(i, 4).unwrap();
    assert_eq!(steps.len(), 4);
    assert!((steps[3].step - 0.005 / 16.0).abs() < 1e-15);
    let reference = results().case("bus", "step", ModelKind::Nonlinear).unwrap();
    let a1 = reference.peak(Signal::SprungAcceleration).unwrap();
    let errors: Vec<f64> = steps
        .iter()
        .map(|s| relative_difference(s.peaks[3], a1.reference))
        .collect();
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(errors[0] > 0.1 && errors[3] < 1e-4, "{errors:?}");
    assert!(study.refine(99, 1).is_err());
}

#[test]
fn natural_frequencies_solve_the_undamped_eigenproblem() {
    for (v, _) in PAIRS {
        let (car, _) = spec_parts(v, "sine", ModelKind::Linear);
        let [w1, w2] = qcar_study::natural_frequencies(&car);
        assert!(w1 < w2);
        // det(K - w^2 M) = 0 for K = [[k, -k], [-k, k + kt]], M = diag(ms, mus).
        for w in [w1, w2] {
            let det =
                (car.k1 - w * w * car.ms) * (car.k1 + car.kt1 - w * w * car.mus) - car.k1 * car.k1;
            assert!(
                det.abs() < 1e-9 * (car.k1 * car.kt1),
                "{v}: {w} gives {det}"
            );
        }
    }
    // The car's body mode is near 1.1 Hz, its wheel hop near 11.4 Hz.
    let (car, _) = spec_parts("car", "sine", ModelKind::Linear);
    let [w1, w2] = qcar_study::natural_frequencies(&car);
    assert!((w1 / std::f64::consts::TAU - 1.15).abs() < 0.05, "{w1}");
    assert!((w2 / std::f64::consts::TAU - 11.4).abs() < 0.2, "{w2}");
}

#[test]
fn steady_state_amplitudes_bound_the_late_response() {
    // After the transient (the last second of 5 s), the linear car's sampled sine
    // response swings at the frequency-response amplitude: to within the sampling (at
    // 0.005 s a sample is at most w dt / 2 = 0.075 rad from a crest, 0.3 % low) and what
    // is left of the transient (the body mode decays as e^{-1.8 t}).
    let study = StudySpec::builtin().unwrap().to_study().unwrap();
    let c = &study.cases[0];
    assert_eq!(
        (c.kind, study.roads[c.road].name.as_str()),
        (ModelKind::Linear, "sine")
    );
    let amp = qcar_study::steady_sine_amplitudes(&c.fixed).unwrap();
    let (car, road) = spec_parts("car", "sine", ModelKind::Linear);
    let rows = exact_rows(&car, &road);
    let late = peaks(&rows[800..]);
    for k in 0..4 {
        assert!(
            relative_difference(late[k], amp[k]) < 5e-3,
            "{k}: {} vs {}",
            late[k],
            amp[k]
        );
    }
    assert!(qcar_study::steady_sine_amplitudes(&study.cases[1].fixed).is_none());
}

#[test]
fn peaks_at_the_stated_speed_are_the_exact_ones_there() {
    let study = StudySpec::builtin().unwrap().to_study().unwrap();
    let w = qcar_study::STATED_OMEGA;
    assert!((w - 8.29).abs() < 0.005, "{w}");
    let got = study.peaks_at_omega(0, w).unwrap().unwrap();
    let (car, _) = spec_parts("car", "sine", ModelKind::Linear);
    let road = RoadSpec::Sine(qcar::road::SineSpec {
        omega: Some(w),
        ..Default::default()
    });
    let exact = peaks(&exact_rows(&car, &road));
    for k in 0..4 {
        assert!(
            relative_difference(got[k], exact[k]) < 1e-6,
            "{k}: {} vs {}",
            got[k],
            exact[k]
        );
    }
    // Not a sine: no answer; a bad frequency: an error.
    assert!(study.peaks_at_omega(2, w).is_none());
    assert!(study.peaks_at_omega(0, -1.0).unwrap().is_err());
}

#[test]
fn a_variant_with_real_elements_runs_them_non_linear_and_their_linearisation_linear() {
    let text = r#"
duration = 1.0
[[vehicles]]
name = "strut"
preset = "car"
[vehicles.damper]
type = "digressive"
bump_low = 1100.0
bump_high = 500.0
bump_knee = 0.12
rebound_low = 2600.0
rebound_high = 1200.0
rebound_knee = 0.15
[vehicles.bump_stop]
gap = 0.02
k1 = 1e5
[[roads]]
name = "bump"
type = "bump"
height = 0.08
speed = 8.0
"#;
    let study = StudySpec::from_toml(text, "variant")
        .unwrap()
        .to_study()
        .unwrap();
    assert_eq!(study.cases.len(), 2);
    for c in &study.cases {
        match c.kind {
            // The strut linearised about rest: the mean of the low-speed slopes.
            ModelKind::Linear => {
                assert!(c.strut.is_none());
                assert_eq!(c.fixed.model.car.c1, 1850.0);
            }
            _ => {
                let strut = c.strut.as_ref().expect("strut");
                assert_eq!(strut.bump_stop().expect("stop").gap, 0.02);
                let r = c.fixed_setup().run().unwrap();
                let stops = &r.elements.as_ref().expect("elements").stops;
                assert!(stops[0].engagements >= 1, "{stops:?}");
            }
        }
    }
}

#[test]
fn a_variants_element_file_is_read_from_the_study_files_folder() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-study-files-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("dyno.csv"),
        "velocity,force\n-1,-1500\n0,0\n1,3000\n",
    )
    .unwrap();
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "duration = 0.5\n[[vehicles]]\nname = \"measured\"\n[vehicles.damper]\nfile = \"dyno.csv\"\n\
         [[roads]]\nname = \"step\"\ntype = \"step\"\nheight = 0.05\n",
    )
    .unwrap();
    // From another working directory than the file's.
    assert_ne!(std::env::current_dir().unwrap(), dir);
    let spec = StudySpec::from_file(&study).unwrap();
    let damper = spec.vehicles[0].spec.damper.as_ref().unwrap();
    assert_eq!(damper.file.as_deref(), Some(dir.join("dyno.csv").as_path()));
    assert_eq!(spec.to_study().unwrap().cases.len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

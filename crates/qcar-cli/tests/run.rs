//! `qcar run` and `qcar presets` as a user runs them: outputs, scenario files, bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn qcar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_qcar"))
        .args(args)
        .output()
        .expect("qcar runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Assert a rejected input: exit code 2, no panic, message containing every `needle`.
fn rejects(args: &[&str], needles: &[&str]) {
    let o = qcar(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: {e:?} lacks {n:?}");
    }
}

#[test]
fn default_run_prints_an_aligned_summary() {
    let o = qcar(&["run"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("RK4, h = 0.005 s: 1000 steps"), "{out}");
    let row = out
        .lines()
        .find(|l| l.starts_with("sprung_acceleration"))
        .expect("a row per signal");
    // The study's car on the sine road: peak a1 about 23.6 m/s^2 (not the study's 149).
    assert!(row.contains("23.56"), "{row}");
    let widths: Vec<usize> = out.lines().skip(5).take(12).map(str::len).collect();
    assert!(
        widths.windows(2).all(|w| w[0] == w[1]),
        "aligned table: {out}"
    );
}

#[test]
fn csv_and_json_outputs_are_complete_and_atomic() {
    let d = temp_dir("outputs");
    let csv = d.join("car.csv");
    let json = d.join("car.json");
    let o = qcar(&[
        "run",
        "--preset",
        "car-nl",
        "--road",
        "step",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).is_empty(), "--quiet prints nothing");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("time [s],road [m],sprung_displacement [m],"),
        "{header}"
    );
    assert!(header.contains("sprung_acceleration [m/s^2]") && header.contains("tyre_force [N]"));
    let cols = header.split(',').count();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 1001);
    assert!(rows
        .iter()
        .all(|r| r.len() == cols && r.iter().all(|v| v.is_finite())));
    assert_eq!(rows[200][0], 1.0);
    assert_eq!(rows[200][1], 0.15, "road is right-continuous at the step");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let signals = v["signals"].as_array().unwrap();
    assert_eq!(signals.len(), cols - 1);
    assert_eq!(v["model"]["kind"], "nonlinear");
    assert_eq!(v["solver_stats"]["steps"], 1000);
    // Only the two files: no temporary file is left behind.
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn plot_files_are_written() {
    let d = temp_dir("plot");
    for f in ["p.png", "p.svg"] {
        let p = d.join(f);
        let o = qcar(&["run", "--plot", p.to_str().unwrap(), "-q"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let bytes = std::fs::read(&p).unwrap();
        assert!(bytes.len() > 1000);
    }
    rejects(
        &["run", "--plot", "x.pdf"],
        &["--plot", "x.pdf", ".svg or .png"],
    );
}

#[test]
fn every_example_scenario_runs() {
    let mut n = 0;
    for e in std::fs::read_dir(repo().join("scenarios")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if p.extension().is_some_and(|x| x == "toml") && !name.starts_with("study") {
            let o = qcar(&["run", "--config", p.to_str().unwrap()]);
            assert!(o.status.success(), "{name}: {}", stderr(&o));
            assert!(stdout(&o).contains("sprung_displacement"), "{name}");
            n += 1;
        }
    }
    assert!(n >= 3, "found {n} scenarios");
}

#[test]
fn flags_override_the_scenario_file() {
    let f = repo().join("scenarios/car-sine.toml");
    let o = qcar(&[
        "run",
        "-c",
        f.to_str().unwrap(),
        "--preset",
        "bus",
        "--road",
        "step:height=0.1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("vehicle  bus") && out.contains("step, h = 0.1 m"),
        "{out}"
    );
}

#[test]
fn presets_lists_every_parameter_with_units() {
    let o = qcar(&["presets"]);
    assert!(o.status.success());
    let out = stdout(&o);
    for needle in [
        "car-nl",
        "bus-nl",
        "N s^2/m^2",
        "kt2",
        "qcar's own choice",
        "-190900",
    ] {
        assert!(out.contains(needle), "{needle}: {out}");
    }
    let o = qcar(&["presets", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 4);
    assert_eq!(v[2]["parameters"]["k3"], 1_075_000.0);
}

#[test]
fn invalid_vehicle_values_are_rejected_with_the_field() {
    rejects(&["run", "--set", "ms=-1"], &["vehicle.ms", "-1", "> 0"]);
    rejects(&["run", "--set", "mus=0"], &["vehicle.mus", "> 0"]);
    rejects(&["run", "--set", "k1=nan"], &["vehicle.k1", "NaN"]);
    rejects(&["run", "--set", "kt1=inf"], &["vehicle.kt1", "inf"]);
    rejects(&["run", "--set", "c1=-5"], &["vehicle.c1", "-5", ">= 0"]);
    rejects(&["run", "--set", "ct=-1"], &["vehicle.ct", ">= 0"]);
    rejects(&["run", "--set", "k3=inf"], &["vehicle.k3", "finite"]);
    rejects(&["run", "--set", "mass=3"], &["--set", "mass", "ms, mus"]);
    rejects(&["run", "--set", "k1"], &["NAME=VALUE"]);
    rejects(&["run", "--set", "k1=soft"], &["k1", "number"]);
    rejects(
        &["run", "--preset", "truck"],
        &["vehicle.preset", "truck", "car-nl"],
    );
}

#[test]
fn invalid_solver_and_horizon_values_are_rejected() {
    rejects(&["run", "--step", "0"], &["solver.step", "> 0"]);
    rejects(&["run", "--step", "-0.01"], &["solver.step", "-0.01"]);
    rejects(
        &["run", "--step", "10"],
        &["solver.step", "10", "at most the duration"],
    );
    rejects(&["run", "--duration", "0"], &["duration", "> 0"]);
    rejects(&["run", "--duration", "-5"], &["duration", "-5"]);
    rejects(
        &["run", "--output-step", "0.0003"],
        &["output_step", "whole multiple"],
    );
    rejects(
        &["run", "--solver", "dopri5", "--output-step", "1e-7"],
        &["output_step", "2000000 output samples", "50000001"],
    );
    rejects(&["run", "--step", "1e-9"], &["solver.step", "steps"]);
    rejects(&["run", "--rtol", "1e-6"], &["solver.rtol", "dopri5"]);
    rejects(
        &["run", "--solver", "dopri5", "--step", "0.01"],
        &["solver.step", "dopri5"],
    );
    rejects(
        &["run", "--solver", "dopri5", "--rtol", "0"],
        &["solver.rtol", "1e-14 to 1e-1"],
    );
    rejects(
        &["run", "--solver", "dopri5", "--atol", "0"],
        &["solver.atol", "1e-20"],
    );
    rejects(
        &["run", "--solver", "dopri5", "--max-step", "1e-9"],
        &["solver.max_step", "steps"],
    );
    rejects(&["run", "--solver", "euler"], &["euler", "rk4", "dopri5"]);
}

#[test]
fn invalid_roads_are_rejected() {
    rejects(&["run", "--road", "sine:omega=-3"], &["road.omega", "-3"]);
    rejects(
        &["run", "--road", "sine:omega=30,speed=3"],
        &["road.omega", "not both"],
    );
    rejects(
        &["run", "--road", "sine:speed=3"],
        &["invalid road.speed = 3: expected a wavelength with it (w = 2 pi speed / wavelength)"],
    );
    rejects(
        &["run", "--road", "sine:wavelength=4"],
        &["invalid road.wavelength = 4: expected a speed with it (w = 2 pi speed / wavelength)"],
    );
    rejects(
        &["run", "--road", "sine:amplitud=3"],
        &["amplitud", "amplitude"],
    );
    rejects(&["run", "--road", "step:time=-1"], &["road.time", "-1"]);
    rejects(&["run", "--road", "washboard"], &["washboard", "sine"]);
    rejects(
        &["run", "--road", "sine:omega=fast"],
        &["field omega", "fast", "f64"],
    );
    rejects(&["run", "--road", "step:height"], &["key=value"]);
    // A speed so high that speed x time overflows: refused up front, not a divergence.
    rejects(
        &[
            "run",
            "--road",
            "iso8608:class=C,speed=1e308",
            "--duration",
            "5",
        ],
        &["duration", "5", "speed x duration"],
    );
}

#[test]
fn bad_scenario_files_are_rejected_with_their_line() {
    let d = temp_dir("bad-files");
    let cases = [
        (
            "unknown-key.toml",
            "[vehicle]\npreset = \"car\"\nmass = 3\n",
            vec!["line 3", "mass"],
        ),
        ("malformed.toml", "duration = 5\n[vehicle\n", vec!["line 2"]),
        (
            "wrong-type.toml",
            "duration = \"long\"\n",
            vec!["line 1", "duration"],
        ),
        (
            "bad-model.toml",
            "[vehicle]\nmodel = \"quadratic\"\n",
            vec!["line 2", "linear"],
        ),
        (
            "bad-value.toml",
            "[vehicle]\nms = -370.0\n",
            vec!["vehicle.ms", "-370"],
        ),
        ("unknown-table.toml", "[tyre]\nkt1 = 1\n", vec!["tyre"]),
        (
            "road-type.toml",
            "[road]\ntype = \"sine\"\nomega = \"fast\"\n",
            vec!["line 1", "field omega", "fast"],
        ),
    ];
    for (name, text, needles) in cases {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        let mut n = vec![name];
        n.extend(needles.iter().copied().filter(|s| !s.contains("vehicle.")));
        if needles.iter().any(|s| s.contains("vehicle.")) {
            n = needles.clone();
        }
        rejects(&["run", "--config", p.to_str().unwrap()], &n);
    }
    rejects(
        &["run", "--config", "/nonexistent/x.toml"],
        &["cannot read", "/nonexistent/x.toml"],
    );
}

#[test]
fn divergence_stops_with_time_and_state_and_writes_no_rows() {
    let d = temp_dir("diverge");
    let csv = d.join("out.csv");
    let o = qcar(&[
        "run",
        "--preset",
        "car-nl",
        "--road",
        "step:height=1.5",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("diverged at t = 1.0") && e.contains("x1 = ") && e.contains("v2 = "),
        "{e}"
    );
    assert!(!csv.exists(), "no file of NaN rows");
}

#[test]
fn switching_the_solver_drops_the_settings_of_the_file_that_do_not_apply() {
    let d = temp_dir("switch");
    let dopri = d.join("dopri5.toml");
    std::fs::write(
        &dopri,
        "duration = 1.0\noutput_step = 0.01\n[solver]\nmethod = \"dopri5\"\nrtol = 1e-8\natol = 1e-10\nmax_step = 0.001\n",
    )
    .unwrap();
    // To RK4: the tolerances go, the file's output step stays.
    let o = qcar(&["run", "-c", dopri.to_str().unwrap(), "--solver", "rk4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("RK4, h = 0.005 s: 200 steps"), "{out}");
    assert!(out.contains("101 samples every 0.01000 s"), "{out}");
    // Given again with the switch, a tolerance is refused as before.
    rejects(
        &[
            "run",
            "-c",
            dopri.to_str().unwrap(),
            "--solver",
            "rk4",
            "--rtol",
            "1e-6",
        ],
        &["solver.rtol", "dopri5"],
    );
    // To DOPRI5: the file's step goes, a tolerance given with the switch applies.
    let rk4 = d.join("rk4.toml");
    std::fs::write(&rk4, "duration = 1.0\n[solver]\nstep = 0.001\n").unwrap();
    let o = qcar(&[
        "run",
        "-c",
        rk4.to_str().unwrap(),
        "--solver",
        "dopri5",
        "--rtol",
        "1e-9",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("DOPRI5, rtol = 1e-9"), "{out}");
    // The same method keeps the file's settings.
    let o = qcar(&["run", "-c", rk4.to_str().unwrap(), "--solver", "rk4"]);
    assert!(
        stdout(&o).contains("RK4, h = 0.001 s: 1000 steps"),
        "{}",
        stdout(&o)
    );
    // A sweep switches the same way: its base file's DOPRI5 tolerances go with --solver.
    let base = d.join("base.toml");
    std::fs::write(
        &base,
        "duration = 0.5\n[solver]\nmethod = \"dopri5\"\nrtol = 1e-8\n",
    )
    .unwrap();
    let rows = d.join("rows.csv");
    let o = qcar(&[
        "sweep",
        "--base",
        base.to_str().unwrap(),
        "--solver",
        "rk4",
        "--grid",
        "c1=1000",
        "--quiet",
        "-o",
        rows.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

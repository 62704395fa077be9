//! `qcar run`'s ride section, `qcar modes`, `qcar frf` and `qcar road` as a user runs them.

use std::path::PathBuf;
use std::process::{Command, Output};

fn qcar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_qcar"))
        .args(args)
        .output()
        .expect("qcar runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-ride-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(args: &[&str]) -> String {
    let o = qcar(args);
    assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
    text(&o.stdout)
}

fn rejects(args: &[&str], needles: &[&str]) {
    let o = qcar(args);
    let e = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: {e:?} lacks {n:?}");
    }
}

#[test]
fn run_prints_the_ride_section_and_writes_metrics_to_json() {
    let d = temp_dir("json");
    let json = d.join("s.json");
    let out = ok(&[
        "run",
        "--road",
        "bump:height=0.05,speed=8",
        "--duration",
        "3",
        "--json",
        json.to_str().unwrap(),
    ]);
    for needle in [
        "a_w (weighted r.m.s.)",
        "VDV",
        "MTVV (1 s)",
        "basic r.m.s. method",
        "dynamic tyre load r.m.s.",
        "wheel lift-off",
        "body settling time",
    ] {
        assert!(out.contains(needle), "{out}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let m = &v["metrics"];
    assert!(m["comfort"]["a_w"].as_f64().unwrap() > 0.0);
    assert!(m["comfort"]["reactions"].is_array());
    assert!(m["road_holding"]["static_load"].as_f64().unwrap() > 3000.0);
    assert!(m["travel"]["transient"]["settling_time"].as_f64().is_some());
}

#[test]
fn digital_weighting_needs_a_fine_enough_output_step() {
    ok(&["run", "--weighting-method", "digital", "--duration", "2"]);
    rejects(
        &[
            "run",
            "--weighting-method",
            "digital",
            "--output-step",
            "0.02",
            "--step",
            "0.005",
            "--duration",
            "2",
        ],
        &["output_step (digital weighting) = 0.02", "Hz"],
    );
}

#[test]
fn every_road_runs_from_flags() {
    let d = temp_dir("roads");
    let profile = d.join("p.csv");
    std::fs::write(&profile, "distance,elevation\n0,0\n2,0.02\n4,-0.01\n6,0\n").unwrap();
    let file = format!("profile:file={},speed=6", profile.display());
    for road in [
        "bump",
        "bump:shape=half-sine",
        "pothole:depth=0.04",
        "ramp:height=-0.05",
        "chirp:f_end=5",
        "iso8608:class=B,length=100",
        &file,
    ] {
        ok(&["run", "--road", road, "--duration", "2", "-q"]);
        ok(&[
            "run",
            "--road",
            road,
            "--duration",
            "2",
            "--solver",
            "dopri5",
            "-q",
        ]);
    }
}

#[test]
fn bad_road_and_analysis_values_exit_2_naming_the_field() {
    rejects(&["run", "--road", "bump:length=0"], &["road.length", "0"]);
    rejects(&["run", "--road", "bump:speed=-4"], &["road.speed"]);
    rejects(
        &["run", "--road", "iso8608:class=J"],
        &["road.class", "J", "A, B"],
    );
    rejects(
        &["run", "--road", "profile:file=/nonexistent/p.csv"],
        &["/nonexistent/p.csv"],
    );
    rejects(&["frf", "--f-min", "0"], &["--f-min"]);
    rejects(&["frf", "--f-min", "5", "--f-max", "1"], &["--f-max"]);
    rejects(
        &[
            "frf",
            "--preset",
            "car-nl",
            "--amplitude=-1",
            "--points",
            "2",
        ],
        &["--amplitude"],
    );
    rejects(
        &["road", "--road", "iso8608:length=100", "--segment", "500"],
        &["--segment"],
    );
    rejects(&["modes", "--set", "ms=-1"], &["vehicle.ms"]);
}

#[test]
fn modes_frf_and_road_write_their_files() {
    let d = temp_dir("outputs");
    let out = ok(&[
        "modes",
        "--preset",
        "bus",
        "--json",
        d.join("m.json").to_str().unwrap(),
    ]);
    assert!(
        out.contains("body bounce") && out.contains("wheel hop"),
        "{out}"
    );
    let modes: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("m.json")).unwrap()).unwrap();
    assert_eq!(modes.as_array().unwrap().len(), 2);

    let csv = d.join("frf.csv");
    let png = d.join("frf.png");
    ok(&[
        "frf",
        "--points",
        "20",
        "--weighted",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    let t = std::fs::read_to_string(&csv).unwrap();
    assert!(t.starts_with("frequency [Hz],sprung_phase [deg],sprung_displacement [-]"));
    assert_eq!(t.lines().count(), 21);
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);

    let road = d.join("road.csv");
    let svg = d.join("psd.svg");
    let out = ok(&[
        "road",
        "--road",
        "iso8608:class=A,length=400,seed=5",
        "--csv",
        road.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(out.contains("bins within the scatter"), "{out}");
    // The road as runs cross it (faded in over the default 5 m) beside the synthesised
    // profile: w(x) = (1 - cos(pi x / 5)) / 2 below 5 m, 1 beyond.
    let rows = std::fs::read_to_string(&road).unwrap();
    let mut lines = rows.lines();
    assert_eq!(
        lines.next(),
        Some("distance [m],elevation [m],untapered elevation [m]")
    );
    let (mut faded, mut whole) = (0, 0);
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let w = if v[0] >= 5.0 {
            1.0
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * v[0] / 5.0).cos())
        };
        assert!(
            (v[1] - w * v[2]).abs() <= 1e-15 + 1e-12 * v[2].abs(),
            "{line}"
        );
        if v[0] < 5.0 {
            faded += 1;
        } else {
            whole += 1;
        }
    }
    assert!(faded > 100 && whole > 10 * faded, "{faded} {whole}");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    // Same seed, same file.
    let again = d.join("again.csv");
    ok(&[
        "road",
        "--road",
        "iso8608:class=A,length=400,seed=5",
        "--csv",
        again.to_str().unwrap(),
    ]);
    assert_eq!(
        std::fs::read(&road).unwrap(),
        std::fs::read(&again).unwrap()
    );
}

#[test]
fn road_checks_every_value_before_writing_and_names_the_flag_at_fault() {
    let d = temp_dir("road-checks");
    let csv = d.join("road.csv");
    let c = csv.to_str().unwrap();
    for seg in ["0", "-1", "nan", "inf", "1e300", "1e-9"] {
        let flag = format!("--segment={seg}");
        rejects(
            &["road", "--road", "iso8608:length=100", &flag, "--csv", c],
            &["--segment"],
        );
        assert!(!csv.exists(), "{seg}: the CSV was written before the check");
    }
    rejects(
        &["road", "--road", "step", "--duration=1e12", "--csv", c],
        &["--duration", "1000000000000"],
    );
    rejects(
        &["road", "--road", "step", "--step=1e-12", "--csv", c],
        &["--step", "a step of at least"],
    );
    rejects(
        &["road", "--road", "step", "--segment=10", "--csv", c],
        &["--segment", "ISO 8608"],
    );
    rejects(
        &["road", "--road", "iso8608", "--duration=2", "--csv", c],
        &["--duration"],
    );
    assert!(!csv.exists());
    ok(&[
        "road",
        "--road",
        "step",
        "--duration=2",
        "--step=0.5",
        "--csv",
        c,
        "-q",
    ]);
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 6);
}

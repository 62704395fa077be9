//! Absurd input from the command line and from files: every case here once panicked,
//! aborted, ran on with a meaningless road or failed with exit code 1; each must now be
//! an input error (exit code 2) whose message names the field.

use std::path::PathBuf;
use std::process::{Command, Output};

fn qcar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_qcar"))
        .args(args)
        .output()
        .expect("qcar runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-input-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Run `args`; expect exit code 2 and every one of `words` in the error message.
fn refused(args: &[&str], words: &[&str]) {
    let out = qcar(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for w in words {
        assert!(err.contains(w), "{args:?}: {err} lacks {w:?}");
    }
}

#[test]
fn sample_rates_too_high_for_the_exact_weighting_are_refused_not_a_crash() {
    // A 1e-300 s horizon shortens the default step to 1e-300 s: the 12 s of padding the
    // exact weighting adds overflowed the sample count (a panic).
    refused(
        &["run", "--duration", "1e-300", "--quiet"],
        &["output_step (exact weighting)", "1e-300"],
    );
    // A 1 GHz record: the padding asked for 192 GB and the process aborted.
    refused(
        &["run", "--duration", "1e-3", "--step", "1e-9", "--quiet"],
        &["output_step (exact weighting)", "digital weighting"],
    );
    // The digital filter has no padding: the same run is fine with it.
    let out = qcar(&[
        "run",
        "--duration",
        "1e-3",
        "--step",
        "1e-7",
        "--weighting-method",
        "digital",
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn roads_whose_derived_quantities_overflow_are_refused() {
    for (road, field) in [
        ("sine:speed=1e300,wavelength=1e-300", "road.speed = 1e300"),
        ("sine:speed=1e-300,wavelength=1e300", "road.speed = 1e-300"),
        ("ramp:length=1e-300,speed=1e300", "road.length = 1e-300"),
        ("ramp:length=1e300,speed=1e-300", "road.length = 1e300"),
        ("bump:length=1e-300,speed=1e300", "road.length = 1e-300"),
        ("chirp:sweep_time=1e-308", "road.sweep_time = 1e-308"),
        ("chirp:f_end=1e308,sweep=exponential", "road.f_end = 1e308"),
    ] {
        refused(&["run", "--road", road, "--quiet"], &[field]);
    }
    refused(
        &["run", "--road", "sine:amplitude=1,amplitude=2"],
        &["amplitude is given twice"],
    );
}

#[test]
fn output_paths_that_cannot_be_files_are_refused_before_any_work() {
    let d = temp_dir("paths");
    let dir = d.display().to_string();
    let file = d.join("a-file");
    std::fs::write(&file, "x").expect("write");
    let under_file = file.join("x.csv").display().to_string();
    for args in [
        vec!["run", "--csv", &dir],
        vec!["run", "--json", &dir],
        vec!["run", "--plot", &dir],
        vec!["frf", "--csv", &dir],
        vec!["modes", "--json", &dir],
        vec!["road", "--csv", &dir],
        vec!["sweep", "--grid", "c1=1000", "-o", &dir],
    ] {
        let flag = args[args.len() - 2];
        let flag = if flag == "-o" { "--out" } else { flag };
        refused(&args, &[&format!("invalid {flag} = "), "directory"]);
    }
    refused(
        &["run", "--csv", &under_file],
        &["invalid --csv", "is a file"],
    );
    let f = file.display().to_string();
    refused(
        &["study", "--out", &f, "--quiet"],
        &["invalid --out", "is a file"],
    );
    refused(
        &["sweep", "--grid", "c1=1000", "--map", "m.gif"],
        &["invalid --map = m.gif", ".svg or .png"],
    );
    // A sweep's output folder is made when missing, as every other output's is.
    let nested = d.join("new/folder/s.csv");
    let out = qcar(&[
        "sweep",
        "--grid",
        "c1=1000",
        "--duration",
        "0.1",
        "--quiet",
        "-o",
        &nested.display().to_string(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(&nested)
            .expect("rows")
            .lines()
            .count(),
        2
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn stepped_sine_frequencies_out_of_reach_name_the_end_of_the_range() {
    // Too low: the settling run outgrows DOPRI5's step limit (was exit 1, unnamed).
    refused(
        &[
            "frf",
            "--stepped",
            "--points",
            "2",
            "--f-min",
            "1e-6",
            "--f-max",
            "1e-5",
        ],
        &["invalid --f-min", "higher f_min"],
    );
    // Too high: too many samples (was named --output-step, which frf does not have).
    refused(
        &[
            "frf", "--preset", "car-nl", "--points", "2", "--f-max", "1e4",
        ],
        &["invalid --f-max", "lower f_max"],
    );
}

#[test]
fn frf_modes_and_road_are_quiet_with_quiet() {
    let d = temp_dir("quiet");
    let csv = d.join("frf.csv").display().to_string();
    for args in [
        vec!["frf", "--points", "5", "--csv", &csv, "--quiet"],
        vec!["modes", "-q"],
        vec!["road", "--road", "step", "--quiet"],
    ] {
        let out = qcar(&args);
        assert!(out.status.success(), "{args:?}");
        assert!(out.stdout.is_empty() && out.stderr.is_empty(), "{args:?}");
    }
    assert!(std::fs::read_to_string(&csv).expect("csv").lines().count() > 5);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sweep_flags_out_of_range_are_refused() {
    refused(
        &["sweep", "--grid", "c1=1000", "--threads", "100000"],
        &["invalid --threads = 100000", "1 to 1024"],
    );
    refused(
        &["sweep", "--grid", "c1=1000", "--metrics", "aw,aw"],
        &["invalid metrics = aw", "at most once"],
    );
    refused(
        &["sweep", "--grid", "c1=1:2"],
        &["invalid --grid c1 = 1:2", "FROM:TO:STEPS"],
    );
    refused(
        &["sweep", "--grid", "c1=1,,2"],
        &["invalid --grid c1 = \"\" (empty)"],
    );
    // The unknown parameter is named once, with what the base road has.
    let out = qcar(&["sweep", "--road", "bump", "--grid", "road.bogus=1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.matches("road.bogus").count(), 1, "{err}");
    assert!(
        err.contains("a field of the base road (bump): road.height, road.length, road.speed"),
        "{err}"
    );
}

#[test]
fn an_interior_sweep_combination_breaking_a_road_rule_is_refused_before_any_case_runs() {
    // Every length is fine at the first speed and every speed at the first length; the
    // case road.length = 1e300, road.speed = 1e-300 is not (its crossing time overflows).
    let d = temp_dir("interior");
    let out = d.join("rows.csv");
    let o = out.display().to_string();
    refused(
        &[
            "sweep",
            "--road",
            "bump",
            "--grid",
            "road.length=0.5,1e300,1",
            "--grid",
            "road.speed=5,1e-300,6",
            "-o",
            &o,
        ],
        &[
            "invalid grid.road.length = 1e300",
            "in the case road.length = 1e300, road.speed = 1e-300",
        ],
    );
    assert!(!out.exists(), "no case ran, no file was written");
    let _ = std::fs::remove_dir_all(&d);
}

#[cfg(unix)]
#[test]
fn endless_input_files_are_refused_not_read_until_memory_runs_out() {
    // /dev/zero never ends: reading it whole hung and grew without bound.
    refused(
        &["run", "--config", "/dev/zero", "--quiet"],
        &["cannot read /dev/zero", "larger than"],
    );
    refused(
        &["run", "--road", "profile:file=/dev/zero", "--quiet"],
        &["invalid road.file = /dev/zero", "larger than"],
    );
    refused(
        &["sweep", "/dev/zero", "--quiet"],
        &["cannot read /dev/zero", "larger than"],
    );
}

#[test]
fn modes_and_frf_check_the_whole_scenario_file_they_are_given() {
    // Only the file's [vehicle] was read: `duration = nan` went unnoticed.
    let d = temp_dir("whole-file");
    let f = d.join("nan.toml");
    std::fs::write(&f, "duration = nan\n[vehicle]\npreset = \"bus\"\n").expect("write");
    let f = f.display().to_string();
    for command in ["modes", "frf"] {
        refused(&[command, "-c", &f, "--quiet"], &["invalid duration = NaN"]);
    }
    // The flags are applied before the check: the file's exact propagator does not
    // take the non-linear model they ask for.
    let f = d.join("exact.toml");
    std::fs::write(&f, "[solver]\nmethod = \"exact\"\n").expect("write");
    let f = f.display().to_string();
    refused(
        &["modes", "-c", &f, "--model", "nonlinear"],
        &["invalid solver.method = exact"],
    );
    let out = qcar(&["modes", "-c", &f, "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_unknown_vehicle_parameter_is_the_same_error_in_every_command() {
    let message = |args: &[&str]| {
        let out = qcar(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let run = message(&["run", "--set", "bogus=1", "--quiet"]);
    assert_eq!(
        run,
        "error: invalid --set = bogus: expected one of ms, mus, k1, k2, k3, k4, c1, c2, c3, kt1, kt2, ct\n"
    );
    for args in [
        &["sweep", "--grid", "c1=1000", "--set", "bogus=1", "--quiet"][..],
        &["modes", "--set", "bogus=1", "--quiet"],
        &["frf", "--set", "bogus=1", "--quiet"],
    ] {
        assert_eq!(message(args), run, "{args:?}");
    }
}

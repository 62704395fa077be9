//! Real suspension elements from the command line: scenarios with tables, stops and a
//! digressive damper, `qcar fit`, and the refusals (exit code 2, naming the field, the
//! line and the value).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn qcar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_qcar"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("qcar runs")
}

/// The repository's root: scenarios name their data files from there.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-elements-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn ok(args: &[&str]) -> String {
    let out = qcar(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    String::from_utf8_lossy(&out.stdout).into_owned()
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

/// A scenario file holding `text`, in a fresh folder.
fn scenario(name: &str, text: &str) -> PathBuf {
    let p = temp_dir(name).join("s.toml");
    std::fs::write(&p, text).expect("write");
    p
}

#[test]
fn the_example_scenarios_run_and_report_their_stops() {
    for file in [
        "scenarios/car-strut-bump.toml",
        "scenarios/car-strut-pothole.toml",
    ] {
        let out = ok(&["run", "-c", file]);
        assert!(out.contains("bump stop: gap 0.0"), "{file}: {out}");
        assert!(out.contains("peak force [N]"), "{file}: {out}");
    }
    let out = ok(&["run", "-c", "scenarios/car-strut-bump.toml"]);
    assert!(out.contains("ride height"), "{out}");
}

#[test]
fn bad_tables_files_and_parameters_exit_2_naming_the_field_line_and_value() {
    let dir = temp_dir("bad");
    let csv = dir.join("dyno.csv");
    std::fs::write(&csv, "velocity,force\n-1,-900\n0,0\n0.5,abc\n").expect("write");
    let damper_file = |file: &Path| {
        format!(
            "[vehicle.damper]\ntype = \"table\"\nfile = \"{}\"\n",
            file.display()
        )
    };
    let s = scenario("file-cell", &damper_file(&csv));
    refused(
        &["run", "-c", s.to_str().unwrap()],
        &["dyno.csv:4", "force \"abc\" is not a number"],
    );
    std::fs::write(&csv, "velocity,force\n-1,-900\n0.5,400\n0.2,100\n").expect("write");
    refused(
        &["run", "-c", s.to_str().unwrap()],
        &[
            "dyno.csv:4",
            "velocity 0.2 m/s is less than the previous 0.5 m/s",
        ],
    );
    let missing = scenario("missing", &damper_file(&dir.join("nowhere.csv")));
    refused(
        &["run", "-c", missing.to_str().unwrap()],
        &["vehicle.damper.file", "nowhere.csv"],
    );
    for (text, words) in [
        (
            "[vehicle.damper]\npoints = [[-1.0, -900.0], [0.0, 0.0], [0.0, 10.0]]\n",
            &["vehicle.damper.points[2] = 0", "strictly increasing"][..],
        ),
        (
            "[vehicle.damper]\npoints = [[-1.0, -900.0], [0.0, 0.0, 3.0]]\n",
            &["vehicle.damper.points[1]", "a pair"][..],
        ),
        (
            "[vehicle.damper]\npoints = [[0.0, 0.0]]\n",
            &["vehicle.damper.points", "at least 2 points"][..],
        ),
        (
            "[vehicle.damper]\ntype = \"digressive\"\nbump_low = 1000.0\nbump_high = 400.0\nbump_knee = -0.1\nrebound_low = 2000.0\nrebound_high = 900.0\nrebound_knee = 0.1\n",
            &["vehicle.damper.bump_knee = -0.1", "a velocity > 0 m/s"][..],
        ),
        (
            "[vehicle.damper]\ntype = \"digressive\"\nbump_low = 1000.0\n",
            &["vehicle.damper.bump_high", "required"][..],
        ),
        (
            "[vehicle.damper]\ntype = \"cubic\"\n",
            &["vehicle.damper.type = cubic", "polynomial", "digressive"][..],
        ),
        (
            "[vehicle.damper]\ntype = \"table\"\npoints = [[0.0, 0.0], [1.0, 1.0]]\nbump_low = 3.0\n",
            &["vehicle.damper.bump_low", "takes points, file, interpolation"][..],
        ),
        (
            "[vehicle.damper]\ntype = \"table\"\npoint = [[0.0, 0.0], [1.0, 1.0]]\n",
            &["unknown field `point`"][..],
        ),
        (
            "[vehicle.bump_stop]\ngap = 0.0\nk1 = 1e5\n",
            &["vehicle.bump_stop.gap = 0", "a gap > 0 m"][..],
        ),
        (
            "[vehicle.bump_stop]\ngap = 0.03\npoints = [[0.0, 0.0], [0.01, 500.0], [0.02, 300.0]]\n",
            &["vehicle.bump_stop.points[2] = 300", "a stop stiffens"][..],
        ),
        (
            "[vehicle.bump_stop]\ngap = 0.03\npoints = [[0.0, 50.0], [0.01, 500.0]]\n",
            &["vehicle.bump_stop.points", "starting from (0, 0)"][..],
        ),
        (
            "[vehicle.friction]\nforce = 40.0\nvelocity_scale = 0.0\n",
            &["vehicle.friction.velocity_scale = 0", "> 0 m/s"][..],
        ),
        (
            "[vehicle.spring]\ntype = \"table\"\nreference = \"free-length\"\npreload = 9000.0\npoints = [[-0.3, -6000.0], [0.0, 0.0]]\n",
            &["vehicle.spring.preload = 9000", "topped out"][..],
        ),
        (
            "[vehicle.damper]\npoints = [[0.0, 0.0], [1.0, 1.0]]\nscale = 0.0\n",
            &["vehicle.damper.scale = 0", "a factor > 0"][..],
        ),
        (
            "[vehicle.friction]\nforce = 40.0\nscale = 2.0\n",
            &["vehicle.friction.scale", "takes force, velocity_scale"][..],
        ),
        (
            "vehicle = { damper = [1.0, 2.0] }\n",
            &["expected a table"][..],
        ),
        (
            "[vehicle.damper]\ntype = \"digressive\"\nbump_low = 1000.0\nbump_high = 400.0\nbump_knee = 0.1\nrebound_low = 2000.0\nrebound_high = 900.0\nrebound_knee = 0.1\n[solver]\nmethod = \"exact\"\n",
            &["solver.method = exact", "rk4 or dopri5"][..],
        ),
    ] {
        let s = scenario("bad-table", text);
        refused(&["run", "-c", s.to_str().unwrap()], words);
    }
}

#[test]
fn a_strut_sweeps_through_the_batch_engine() {
    let s = scenario("sweep", "[vehicle.bump_stop]\ngap = 0.03\nk1 = 1e5\n");
    let out = s.with_file_name("sweep.csv");
    ok(&[
        "sweep",
        "--base",
        s.to_str().unwrap(),
        "--grid",
        "c1=1000,2000",
        "--grid",
        "bump_stop.gap=0.01,0.03",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ]);
    let csv = std::fs::read_to_string(&out).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.starts_with("case,c1,bump_stop.gap,"), "{csv}");
}

#[test]
fn modes_and_frf_state_the_linearisation_about_the_static_position() {
    let file = "scenarios/car-strut-bump.toml";
    let out = ok(&["modes", "-c", file]);
    assert!(
        out.contains("linearised about the static position"),
        "{out}"
    );
    let out = ok(&["frf", "-c", file, "--points", "6", "--f-max", "15"]);
    assert!(
        out.contains("linearised about the static position"),
        "{out}"
    );
    assert!(out.contains("stepped sine"), "{out}");
}

#[test]
fn fit_recovers_the_sample_data_and_writes_a_fragment_that_runs() {
    let dir = temp_dir("fit");
    let toml = dir.join("damper.toml");
    let plot = dir.join("fit.svg");
    let out = ok(&[
        "fit",
        "damper",
        "examples/dyno.csv",
        "--toml",
        toml.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(
        out.contains("c1") && out.contains("N s/m") && out.contains("std. error"),
        "{out}"
    );
    assert!(std::fs::metadata(&plot).expect("plot").len() > 1000);
    let fragment = std::fs::read_to_string(&toml).expect("fragment");
    assert!(
        fragment.contains("[vehicle]") && fragment.contains("c2 = "),
        "{fragment}"
    );
    // The digressive data are no cubic: the fit says where its slope ends.
    assert!(
        out.contains("warning: the fitted polynomial's slope"),
        "{out}"
    );
    // The fragment is a scenario that runs (over a road within the fit's range).
    let gentle = "sine:amplitude=0.01,omega=10";
    ok(&[
        "run",
        "-c",
        toml.to_str().unwrap(),
        "--road",
        gentle,
        "--quiet",
    ]);
    // The smoothed table as a fragment, also a scenario that runs.
    let table = dir.join("table.toml");
    ok(&[
        "fit",
        "damper",
        "examples/dyno.csv",
        "--table-points",
        "9",
        "--table",
        "--toml",
        table.to_str().unwrap(),
        "--quiet",
    ]);
    let fragment = std::fs::read_to_string(&table).expect("fragment");
    assert!(fragment.contains("[vehicle.damper]"), "{fragment}");
    ok(&["run", "-c", table.to_str().unwrap(), "--quiet"]);
    ok(&[
        "run",
        "-c",
        table.to_str().unwrap(),
        "--road",
        gentle,
        "--quiet",
    ]);
    let out = ok(&["fit", "spring", "examples/rig.csv"]);
    assert!(out.contains("k4") && out.contains("N/m^3"), "{out}");
}

#[test]
fn fit_refuses_data_it_cannot_fit_honestly() {
    let dir = temp_dir("fit-bad");
    let one_way = dir.join("one-way.csv");
    std::fs::write(
        &one_way,
        "velocity,force\n0.1,200\n0.2,390\n0.3,610\n0.4,800\n0.5,990\n",
    )
    .expect("write");
    refused(
        &["fit", "damper", one_way.to_str().unwrap()],
        &["one-way.csv (data)", "each direction of motion"],
    );
    let few = dir.join("few.csv");
    std::fs::write(&few, "velocity,force\n-0.1,-100\n0.1,200\n0.2,390\n").expect("write");
    refused(
        &["fit", "damper", few.to_str().unwrap()],
        &["few.csv (data)", "at least 5 points"],
    );
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "velocity,force\n-0.1,-100\n0.1,inf\n").expect("write");
    refused(
        &["fit", "damper", bad.to_str().unwrap()],
        &["bad.csv:3", "not finite"],
    );
    refused(
        &["fit", "damper", "examples/dyno.csv", "--terms", "4"],
        &["--terms = 4", "1 to 3"],
    );
}

#[test]
fn the_elements_plot_draws_the_struts_laws_and_needs_a_strut() {
    let d = temp_dir("elements-plot");
    let png = d.join("laws.png");
    let svg = d.join("laws.svg");
    for p in [&png, &svg] {
        ok(&[
            "run",
            "-c",
            "scenarios/car-strut-bump.toml",
            "-q",
            "--elements-plot",
            p.to_str().unwrap(),
        ]);
    }
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    let text = std::fs::read_to_string(&svg).unwrap();
    for words in ["spring and stops", "damper and friction", "digressive"] {
        assert!(text.contains(words), "{words}");
    }
    let none = d.join("none.png");
    refused(
        &["run", "--elements-plot", none.to_str().unwrap()],
        &["--elements-plot", "a vehicle with real elements"],
    );
    assert!(!none.exists());
    refused(
        &[
            "run",
            "-c",
            "scenarios/car-strut-bump.toml",
            "--elements-plot",
            d.join("laws.gif").to_str().unwrap(),
        ],
        &["--elements-plot", ".svg or .png"],
    );
}

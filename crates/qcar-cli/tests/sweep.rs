//! `qcar sweep` end to end: interruption and resume, the map, input errors; Parquet
//! output (the CSV's rows, the same map, resume after Ctrl-C, refusal of another
//! sweep's file).

use qcar_sweep::output::{self, Format};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn qcar() -> Command {
    Command::new(env!("CARGO_BIN_EXE_qcar"))
}

/// Run `cmd` and require it to succeed (its stderr in the message otherwise).
fn succeeds(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn dir(name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-sweep-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A design big enough to take a moment: 200 000 short linear cases.
const DESIGN: &[&str] = &[
    "sweep",
    "--duration",
    "0.3",
    "--sample",
    "lhs",
    "--n",
    "200000",
    "--seed",
    "5",
    "--range",
    "c1=500:3000",
    "--range",
    "k1=1e4:4e4",
    "--metrics",
    "aw,rms_tyre_load,peak_travel,lift_off",
    "--quiet",
];

fn run_to(out: &Path, extra: &[&str]) -> std::process::Output {
    qcar()
        .args(DESIGN)
        .arg("-o")
        .arg(out)
        .args(extra)
        .output()
        .expect("runs")
}

#[test]
fn resume_after_interruption_yields_exactly_the_uninterrupted_file() {
    let d = dir("resume");
    let full = d.join("full.csv");
    assert!(run_to(&full, &[]).status.success());
    let want = std::fs::read(&full).expect("read");

    // Interrupted by Ctrl-C (SIGINT) once some rows are on disk.
    let part = d.join("part.csv");
    let mut child = qcar()
        .args(DESIGN)
        .arg("-o")
        .arg(&part)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawns");
    // The rows go to a temporary file beside the target until the run stops.
    let tmp = d.join(format!(".part.csv.qcar-{}.tmp", child.id()));
    let t0 = Instant::now();
    while std::fs::metadata(&tmp).map(|m| m.len()).unwrap_or(0) < 10_000
        && !part.exists()
        && t0.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().expect("waits");
    let got = std::fs::read(&part).expect("read");
    // Either interrupted (exit 130) with a prefix of whole rows, or already done.
    if status.code() == Some(130) {
        assert!(got.len() < want.len(), "interrupted early");
        assert_eq!(
            &want[..got.len()],
            &got[..],
            "finished rows are the full file's"
        );
        assert_eq!(got.last(), Some(&b'\n'));
    } else {
        assert!(status.success(), "{status:?}");
    }
    assert!(run_to(&part, &["--resume"]).status.success());
    assert_eq!(std::fs::read(&part).expect("read"), want);

    // A row cut off mid-line (a crash, not Ctrl-C) is dropped and recomputed.
    let cut = d.join("cut.csv");
    std::fs::write(&cut, &want[..want.len() / 3]).expect("write");
    // A crash leaves the plan record beside the rows, as the run wrote it.
    std::fs::copy(d.join("full.csv.plan"), d.join("cut.csv.plan")).expect("copy");
    assert!(run_to(&cut, &["--resume"]).status.success());
    assert_eq!(std::fs::read(&cut).expect("read"), want);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn map_lists_the_front_and_bad_input_exits_2_naming_the_field() {
    let d = dir("map");
    let out = succeeds(
        qcar()
            .args([
                "sweep",
                "--grid",
                "c1=500:3000:6",
                "--grid",
                "k1=1e4,2e4,3e4",
                "--road",
                "sine:amplitude=0.02,omega=20",
                "--map",
            ])
            .arg(d.join("map.svg"))
            .arg("-o")
            .arg(d.join("g.csv"))
            .args(["--check", "3"]),
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Pareto front"), "{text}");
    assert!(text.contains("accuracy check"), "{text}");
    let svg = std::fs::read_to_string(d.join("map.svg")).expect("svg");
    assert!(svg.contains("<svg"));
    let csv = std::fs::read_to_string(d.join("g.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 19);

    for (args, field) in [
        (vec!["--grid", "c9=1,2"], "--grid"),
        (vec!["--grid", "ms=-1,300"], "grid.ms"),
        (
            vec!["--sample", "lhs", "--n", "10", "--range", "k1=3:1"],
            "sample.ranges.k1",
        ),
        (vec!["--grid", "ms=300", "--metrics", "bogus"], "metrics"),
        // Every checked case is held at once: bounded before the sweep runs.
        (vec!["--grid", "ms=300", "--check", "100001"], "--check"),
        (vec![], "design"),
        // A speed whose distance over the run overflows: refused, not run as divergent.
        (
            vec!["--road", "iso8608:class=C", "--grid", "road.speed=10,1e308"],
            "grid.road.speed",
        ),
    ] {
        let out = qcar()
            .arg("sweep")
            .args(&args)
            .arg("-o")
            .arg(d.join("x.csv"))
            .output()
            .expect("runs");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("invalid {field} ")),
            "{args:?}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The peak of `signal` in a `qcar run --json` summary.
fn peak(json: &Path, signal: &str) -> f64 {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).expect("json")).expect("parses");
    v["signals"]
        .as_array()
        .expect("signals")
        .iter()
        .find(|s| s["signal"] == signal)
        .and_then(|s| s["peak"].as_f64())
        .unwrap_or_else(|| panic!("no {signal} in {v}"))
}

#[test]
fn seed_and_class_sweeps_give_the_rows_of_single_runs() {
    let d = dir("seeds");
    let road = "iso8608:speed=15,length=120";
    succeeds(
        qcar()
            .args(["sweep", "--duration", "2", "--road", road])
            .args(["--grid", "road.class=B,e", "--grid", "road.seed=3:5:3"])
            .args(["--metrics", "peak_a1,peak_x2", "--quiet", "-o"])
            .arg(d.join("s.csv")),
    );
    let csv = std::fs::read_to_string(d.join("s.csv")).expect("csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "case,road.class,road.seed,peak_a1,peak_x2,status");
    assert_eq!(lines.len(), 7);
    for line in &lines[1..] {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[5], "ok");
        let json = d.join(format!("run-{}.json", f[0]));
        succeeds(
            qcar()
                .args(["run", "--duration", "2", "-q", "--json"])
                .arg(&json)
                .arg("--road")
                .arg(format!("{road},class={},seed={}", f[1], f[2])),
        );
        for (k, signal) in [(3, "sprung_acceleration"), (4, "unsprung_displacement")] {
            let got: f64 = f[k].parse().expect("number");
            let want = peak(&json, signal);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{line}: {signal} {got} vs {want}"
            );
        }
    }
    let classes: Vec<&str> = lines[1..].iter().map(|l| &l[2..3]).collect();
    assert_eq!(classes, ["B", "B", "B", "E", "E", "E"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn every_buildable_road_type_sweeps_and_bad_road_parameters_exit_2() {
    let d = dir("types");
    succeeds(
        qcar()
            .args(["sweep", "--duration", "1", "--quiet", "--metrics", "aw"])
            .args([
                "--grid",
                "road.type=sine,step,bump,pothole,ramp,chirp,iso8608",
                "-o",
            ])
            .arg(d.join("t.csv")),
    );
    let csv = std::fs::read_to_string(d.join("t.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 8);
    assert!(csv.lines().skip(1).all(|l| l.ends_with(",ok")), "{csv}");

    for (args, field, hint) in [
        (
            vec!["--grid", "road.bogus=1"],
            "--grid",
            "--grid = road.bogus: expected a field of the base road (sine): road.amplitude",
        ),
        (
            vec!["--grid", "road.seed=1,2"],
            "grid.road.seed",
            "sine road",
        ),
        (
            vec!["--road", "iso8608", "--grid", "road.seed=1.5"],
            "--grid road.seed",
            "whole number",
        ),
        (
            vec!["--road", "iso8608", "--grid", "road.class=A,Z"],
            "--grid road.class",
            "A, B, C",
        ),
        (
            vec!["--grid", "road.type=profile"],
            "--grid road.type",
            "file",
        ),
        (
            vec![
                "--road",
                "iso8608",
                "--sample",
                "lhs",
                "--n",
                "5",
                "--range",
                "road.seed=0:2.5",
            ],
            "sample.ranges.road.seed",
            "whole number",
        ),
        (
            vec!["--road", "bump", "--grid", "road.depth=0.1"],
            "grid.road.depth",
            "road.height",
        ),
    ] {
        let out = qcar()
            .arg("sweep")
            .args(&args)
            .arg("-o")
            .arg(d.join("x.csv"))
            .output()
            .expect("runs");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("invalid {field} ")) && err.contains(hint),
            "{args:?}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The file read back as CSV text.
fn as_csv(path: &Path, format: Format) -> String {
    let mut text = String::new();
    output::read_rows(path, format, |header, row| {
        if text.is_empty() {
            text = header.join(",") + "\n";
        }
        let fields: Vec<String> = row.iter().map(|c| c.to_string()).collect();
        text += &(fields.join(",") + "\n");
        Ok(())
    })
    .expect("reads");
    text
}

/// Every cell of the file with its type, row by row.
fn cells(path: &Path) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    output::read_rows(path, Format::of_path(path), |_, row| {
        out.push(row.iter().map(|c| format!("{c:?}")).collect());
        Ok(())
    })
    .expect("reads");
    out
}

const GRID: &[&str] = &[
    "sweep",
    "--grid",
    "c1=500:3000:6",
    "--grid",
    "k1=1e4,2e4,3e4",
    "--road",
    "sine:amplitude=0.02,omega=20",
    "--metrics",
    "aw,vdv,rms_tyre_load,lift_off",
];

#[test]
fn parquet_output_holds_the_csv_rows_and_draws_the_same_map() {
    let d = dir("parquet-map");
    let run = |out: &str, extra: &[&str]| {
        let o = qcar()
            .args(GRID)
            .arg("-o")
            .arg(d.join(out))
            .arg("--map")
            .arg(d.join("map.svg"))
            .args(extra)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let csv_map = run("g.csv", &[]);
    let pq_map = run("g.parquet", &[]);
    assert!(pq_map.contains("Pareto front"), "{pq_map}");
    assert_eq!(pq_map, csv_map, "the map's front from either file");
    let csv = std::fs::read_to_string(d.join("g.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 19);
    assert_eq!(as_csv(&d.join("g.parquet"), Format::Parquet), csv);
    assert_eq!(
        &std::fs::read(d.join("g.parquet")).expect("read")[..4],
        b"PAR1"
    );

    // --format overrides the name; an unknown extension without it stays CSV.
    run("g.dat", &["--format", "parquet"]);
    assert_eq!(as_csv(&d.join("g.dat"), Format::Parquet), csv);
    run("g.txt", &[]);
    assert_eq!(std::fs::read_to_string(d.join("g.txt")).expect("txt"), csv);
    // Without -o, --format parquet writes sweep.parquet.
    let o = qcar()
        .args(GRID)
        .args(["--format", "parquet", "--quiet"])
        .current_dir(&d)
        .output()
        .expect("runs");
    assert!(o.status.success());
    assert_eq!(as_csv(&d.join("sweep.parquet"), Format::Parquet), csv);
    let _ = std::fs::remove_dir_all(&d);
}

fn temporaries(d: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(d)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(".tmp"))
        .collect()
}

#[test]
fn resume_after_ctrl_c_gives_the_uninterrupted_parquet_rows() {
    let d = dir("parquet-resume");
    let full = d.join("full.parquet");
    let o = run_to(&full, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let want = cells(&full);
    assert_eq!(want.len(), 200_000);

    let part = d.join("part.parquet");
    let mut child = qcar()
        .args(DESIGN)
        .arg("-o")
        .arg(&part)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawns");
    // Interrupt once the temporary file holds some row groups.
    let t0 = Instant::now();
    while temporaries(&d)
        .first()
        .and_then(|p| std::fs::metadata(p).ok())
        .map(|m| m.len())
        .unwrap_or(0)
        < 10_000
        && t0.elapsed() < Duration::from_secs(60)
    {
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().expect("waits");
    assert!(temporaries(&d).is_empty(), "renamed onto the target");
    let got = cells(&part);
    if status.code() == Some(130) {
        assert!(got.len() < want.len(), "interrupted early");
        assert_eq!(
            got[..],
            want[..got.len()],
            "finished rows are the full file's"
        );
    } else {
        assert!(status.success(), "{status:?}");
    }
    let o = run_to(&part, &["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(cells(&part), want);
    assert!(temporaries(&d).is_empty());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn resuming_another_sweeps_parquet_file_exits_2_naming_the_file_and_the_difference() {
    let d = dir("parquet-mismatch");
    let out = d.join("s.parquet");
    let o = qcar()
        .args(GRID)
        .arg("-o")
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success());
    let before = std::fs::read(&out).expect("read");
    let o = qcar()
        .args(&GRID[..GRID.len() - 1])
        .arg("aw,peak_x1,rms_tyre_load,lift_off")
        .arg("-o")
        .arg(&out)
        .arg("--resume")
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("invalid --resume = {}", out.display())),
        "{err}"
    );
    assert!(
        err.contains("column 5 is `peak_x1` (optional DOUBLE) in the sweep, `vdv` (optional DOUBLE) in the file"),
        "{err}"
    );
    assert_eq!(std::fs::read(&out).expect("read"), before, "left as it was");
    assert!(temporaries(&d).is_empty());
    let _ = std::fs::remove_dir_all(&d);
}

/// A small sampled sweep, quiet.
const SMALL: &[&str] = &[
    "sweep",
    "--duration",
    "0.2",
    "--sample",
    "lhs",
    "--n",
    "30",
    "--seed",
    "1",
    "--range",
    "c1=500:3000",
    "--range",
    "k1=1e4:4e4",
    "--road",
    "sine:amplitude=0.02,omega=20",
    "--metrics",
    "aw,rms_tyre_load",
    "--quiet",
];

/// `args` with the value after `flag` replaced by `value`.
fn with(args: &[&'static str], flag: &str, value: &'static str) -> Vec<&'static str> {
    let mut v = args.to_vec();
    let k = v.iter().position(|a| *a == flag).expect("flag present");
    v[k + 1] = value;
    v
}

#[test]
fn resuming_with_another_seed_grid_or_base_exits_2_and_leaves_the_file_as_it_was() {
    let d = dir("resume-design");
    let grid: Vec<&str> = vec![
        "sweep",
        "--duration",
        "0.2",
        "--grid",
        "c1=500,1000,1500",
        "--grid",
        "k1=1e4,2e4",
        "--metrics",
        "aw,peak_travel",
        "--quiet",
    ];
    let refusals: Vec<(&[&str], Vec<&str>, &str)> = vec![
        (
            SMALL,
            with(SMALL, "--seed", "2"),
            "the design differs (another seed, grid, list or range); its plan record too: \
             `design.sample.seed` is 1 in the file, 2 in this sweep",
        ),
        (
            &grid,
            with(&grid, "--grid", "c1=500,1200,1500"),
            "case 2 has c1 = 1000 in the file, 1200 in this sweep",
        ),
        (
            SMALL,
            with(SMALL, "--road", "sine:amplitude=0.03,omega=20"),
            "the file was written by a different sweep: `road.amplitude` is 0.02 in the file, \
             0.03 in this sweep",
        ),
        (
            SMALL,
            with(SMALL, "--duration", "0.25"),
            "the file was written by a different sweep: `duration` is 0.2 in the file, 0.25 \
             in this sweep",
        ),
        (
            &grid,
            [&grid[..], &["--set", "ms=320"]].concat(),
            "the file was written by a different sweep: `vehicle.ms` is ",
        ),
        (
            &grid,
            [&grid[..], &["--tyre", "unilateral"]].concat(),
            "the file was written by a different sweep: `vehicle.tyre` is \"bilateral\" in the \
             file, \"unilateral\" in this sweep",
        ),
    ];
    for ext in ["csv", "parquet"] {
        for (k, (first, second, why)) in refusals.iter().enumerate() {
            let out = d.join(format!("s{k}.{ext}"));
            let o = qcar()
                .args(*first)
                .arg("-o")
                .arg(&out)
                .output()
                .expect("runs");
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let before = std::fs::read(&out).expect("read");
            let rows = cells(&out);
            let record = d.join(format!("s{k}.{ext}.plan"));
            let record_before = std::fs::read(&record).ok();
            assert_eq!(
                record_before.is_some(),
                ext == "csv",
                "a record beside a CSV only"
            );
            let o = qcar()
                .args(second)
                .arg("-o")
                .arg(&out)
                .arg("--resume")
                .output()
                .expect("runs");
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{err}");
            assert!(
                err.contains(&format!(
                    "invalid --resume = {}: expected a file written by the same sweep (",
                    out.display()
                )),
                "{err}"
            );
            assert!(err.contains(why), "{ext} {k}: {err}");
            assert_eq!(std::fs::read(&out).expect("read"), before, "left as it was");
            assert_eq!(std::fs::read(&record).ok(), record_before);
            assert!(temporaries(&d).is_empty());
            // The same command resumes (there is nothing left to run) and keeps every row.
            let o = qcar()
                .args(*first)
                .arg("-o")
                .arg(&out)
                .arg("--resume")
                .output()
                .expect("runs");
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert_eq!(cells(&out), rows);
            if ext == "csv" {
                assert_eq!(std::fs::read(&out).expect("read"), before);
            }
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// A unilateral tyre end to end: the sweep's rows equal single `qcar run`s with the same
/// tyre (a case that flies and one that does not), `--check` re-runs with that tyre, and
/// the exact propagator is refused naming the field.
#[test]
fn unilateral_tyre_sweeps_give_the_rows_of_single_runs() {
    let d = dir("unilateral");
    let common = ["--duration", "1", "--solver", "rk4", "--step", "0.005"];
    succeeds(
        qcar()
            .arg("sweep")
            .args(common)
            .args([
                "--tyre",
                "unilateral",
                "--road",
                "sine:amplitude=0.15,omega=30",
            ])
            .args(["--grid", "road.amplitude=0.15,0.005"])
            .args([
                "--metrics",
                "peak_a1,peak_tyre_load,min_wheel_load,lift_off",
            ])
            .args(["--check", "2", "--quiet", "-o"])
            .arg(d.join("u.csv")),
    );
    let csv = std::fs::read_to_string(d.join("u.csv")).expect("csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "case,road.amplitude,peak_a1,peak_tyre_load,min_wheel_load,lift_off,status"
    );
    assert_eq!(lines.len(), 3);
    for (line, flies) in lines[1..].iter().zip([true, false]) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[6], "ok");
        assert_eq!(f[5], if flies { "1" } else { "0" }, "{line}");
        let json = d.join(format!("run-{}.json", f[0]));
        succeeds(
            qcar()
                .arg("run")
                .args(common)
                .args(["--tyre", "unilateral", "-q", "--json"])
                .arg(&json)
                .arg("--road")
                .arg(format!("sine:amplitude={},omega=30", f[1])),
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parses");
        let h = &v["metrics"]["road_holding"];
        let want = [
            peak(&json, "sprung_acceleration"),
            h["dynamic_load_peak"].as_f64().expect("peak load"),
            h["min_total_load"].as_f64().expect("min load"),
        ];
        for (k, want) in (2..5).zip(want) {
            let got: f64 = f[k].parse().expect("number");
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{line}: column {k} {got} vs {want}"
            );
        }
        let lifted = !h["lift_off"].as_array().expect("intervals").is_empty();
        assert_eq!(lifted, flies, "{line}");
        if flies {
            assert_eq!(f[4], "0", "the clamped load reaches zero in flight");
        }
    }
    let exact = qcar()
        .args([
            "sweep",
            "--tyre",
            "unilateral",
            "--solver",
            "exact",
            "--quiet",
        ])
        .args(["--grid", "c1=1000,2000", "-o"])
        .arg(d.join("e.csv"))
        .output()
        .expect("runs");
    assert_eq!(exact.status.code(), Some(2));
    let err = String::from_utf8_lossy(&exact.stderr);
    assert!(
        err.contains("solver.method") && err.contains("unilateral"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[cfg(unix)]
#[test]
fn rows_can_go_to_a_device() {
    // A device is written to as it is, and not synced (it cannot be): the run succeeds.
    let out = succeeds(qcar().args([
        "sweep",
        "--duration",
        "0.2",
        "--grid",
        "c1=500,1000",
        "-o",
        "/dev/null",
    ]));
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(text.contains("2 of 2 cases"), "{text}");
    assert!(text.contains("rows in /dev/null"), "{text}");
}

/// Wait (up to a minute) until `ready()`.
fn wait_for(mut ready: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !ready() {
        assert!(t0.elapsed() < Duration::from_secs(60), "timed out");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn size(p: &Path) -> u64 {
    std::fs::metadata(p).map(|m| m.len()).unwrap_or(0)
}

/// The resident memory of process `pid`, in kB (0 where /proc is missing).
fn resident_kb(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|k| k.parse().ok()))
        })
        .unwrap_or(0)
}

/// A grid of a billion cases (two billion with its second axis), far more than a test
/// runs: stopped by Ctrl-C.
const HUGE: &[&str] = &[
    "sweep",
    "--duration",
    "0.05",
    "--grid",
    "c1=1:2:1000000000",
    "--grid",
    "k1=1e4,2e4",
    "--metrics",
    "peak_travel",
    "--quiet",
];

/// Start the [`HUGE`] sweep into `out` (a CSV file in a folder of its own) and wait
/// until its temporary file beside `out` holds some rows; returns the process and that
/// file.
fn huge_sweep(out: &Path) -> (std::process::Child, PathBuf) {
    let child = qcar()
        .args(HUGE)
        .arg("-o")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawns");
    let name = out.file_name().expect("a file").to_string_lossy();
    let tmp = out.with_file_name(format!(".{name}.qcar-{}.tmp", child.id()));
    wait_for(|| size(&tmp) > 20_000);
    (child, tmp)
}

#[test]
fn a_billion_step_grid_starts_at_once_and_a_second_sweep_on_its_output_is_refused() {
    let d = dir("huge");
    let out = d.join("s.csv");
    std::fs::write(&out, "the previous result\n").expect("write");
    // Rows stream into a temporary file beside the target, which stays as it was.
    let (mut child, tmp) = huge_sweep(&out);
    assert_eq!(
        std::fs::read_to_string(&out).expect("read"),
        "the previous result\n"
    );
    // Storing the axis took 24 GB (an abort); computing each value takes nothing.
    let rss = resident_kb(child.id());
    assert!(rss < 400_000, "resident {rss} kB");

    // A second sweep on the same output, in either format and with --resume, is
    // refused at once, naming the file and the process writing it.
    for extra in [&[][..], &["--resume"], &["--format", "parquet"]] {
        let second = qcar()
            .args(HUGE)
            .arg("-o")
            .arg(&out)
            .args(extra)
            .output()
            .expect("runs");
        assert_eq!(second.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&second.stderr);
        assert!(
            err.contains(&format!(
                "{} is being written by another qcar sweep (process {})",
                out.display(),
                child.id()
            )),
            "{extra:?}: {err}"
        );
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().expect("waits");
    assert_eq!(status.code(), Some(130));
    // Ctrl-C moves the finished rows into place: each case once, in order, resumable.
    let text = std::fs::read_to_string(&out).expect("read");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("case,c1,k1,peak_travel,status"));
    let mut n = 0;
    for (i, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[0], i.to_string());
        let c1: f64 = f[1].parse().expect("c1");
        assert_eq!(c1, 1.0 + (i / 2) as f64 / 999_999_999.0);
        n += 1;
    }
    assert!(n > 0);
    assert!(!tmp.exists());
    // The lock went with the run.
    assert!(!d.join(".s.csv.lock").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_fresh_sweep_killed_midway_leaves_the_previous_file_and_record_as_they_were() {
    let d = dir("killed");
    let out = d.join("s.csv");
    // The previous result, whole, with its record.
    succeeds(
        qcar()
            .args(["sweep", "--grid", "c1=500:3000:6", "--quiet", "-o"])
            .arg(&out),
    );
    let (rows, record) = (
        std::fs::read(&out).expect("read"),
        std::fs::read(d.join("s.csv.plan")).expect("read"),
    );
    let (mut child, _) = huge_sweep(&out);
    child.kill().expect("kills");
    child.wait().expect("waits");
    assert_eq!(std::fs::read(&out).expect("read"), rows);
    assert_eq!(std::fs::read(d.join("s.csv.plan")).expect("read"), record);
    // The next sweep on it removes what the killed one left.
    succeeds(
        qcar()
            .args(["sweep", "--grid", "c1=500:3000:6", "--quiet", "-o"])
            .arg(&out),
    );
    assert_eq!(std::fs::read(&out).expect("read"), rows);
    assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn every_output_is_checked_before_any_case_runs() {
    let d = dir("outputs");
    let out = d.join("s.csv");
    let sweep = |extra: &[&std::ffi::OsStr]| {
        qcar()
            .args(["sweep", "--grid", "c1=500:3000:6", "--quiet", "-o"])
            .arg(&out)
            .args(extra)
            .output()
            .expect("runs")
    };
    let refused = |o: std::process::Output, want: &str| {
        assert_eq!(o.status.code(), Some(2), "{want}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{want}: {err}");
        // Nothing was run, nothing written.
        assert!(!out.exists() && temporaries(&d).is_empty(), "{want}");
    };
    // A map in a folder where no file can be made (a read-only file system as root, a
    // folder without write permission otherwise) was found only after the sweep.
    let sys = Path::new("/sys/qcar-map.svg");
    if Path::new("/sys").is_dir() && std::fs::File::create(sys).is_err() {
        refused(
            sweep(&["--map".as_ref(), sys.as_os_str()]),
            "invalid --map = /sys/qcar-map.svg: expected a path where a file can be written",
        );
    }
    // The map onto the rows.
    let rows_svg = d.join("s.svg");
    let o = qcar()
        .args(["sweep", "--grid", "c1=500:3000:6", "--quiet", "-o"])
        .arg(&rows_svg)
        .arg("--map")
        .arg(&rows_svg)
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("a file other than the sweep's rows"), "{err}");
    assert!(!rows_svg.exists());
    // The plan record's place taken by a folder.
    std::fs::create_dir(d.join("s.csv.plan")).expect("dir");
    refused(sweep(&[]), "invalid --out = ");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_piped_stderr_gets_plain_progress_lines() {
    let d = dir("progress");
    // DESIGN without --quiet, one thread (a chunk of 16384 cases), a line at every chunk.
    let args: Vec<&str> = DESIGN.iter().copied().filter(|a| *a != "--quiet").collect();
    let out = succeeds(
        qcar()
            .args(&args)
            .args(["--threads", "1", "--progress-every", "0.001", "-o"])
            .arg(d.join("s.csv")),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    assert!(lines.len() >= 2, "{err}");
    for l in &lines {
        // `progress: D of 200000 cases (P %), R cases/s, ETA E`
        let rest = l.strip_prefix("progress: ").expect("prefix");
        let (done, rest) = rest.split_once(" of 200000 cases (").expect(l);
        assert!(done.parse::<usize>().is_ok_and(|d| d < 200_000), "{l}");
        assert!(
            rest.contains(" %), ") && rest.contains(" cases/s, ETA "),
            "{l}"
        );
    }
    // No terminal bar (no carriage returns or escapes), and the summary still last.
    assert!(!err.contains('\r') && !err.contains('\u{1b}'), "{err}");
    assert!(err.contains("200000 of 200000 cases in "), "{err}");
    // The interval must be a positive time.
    for bad in ["0", "-1", "nan", "1e300"] {
        let o = qcar()
            .args(["sweep", "--grid", "c1=1,2", "--progress-every", bad, "-o"])
            .arg(d.join("t.csv"))
            .output()
            .expect("runs");
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("invalid --progress-every"));
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `scenarios/car-strut-bump.toml` on a sine road with RK4 at 2 ms for 1.5 s, with
/// `edit` applied to its text.
fn strut_scenario(edit: impl Fn(String) -> String) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/car-strut-bump.toml");
    let text = std::fs::read_to_string(path).expect("scenario");
    let body = text.split("[road]").next().expect("vehicle").to_string();
    let body = body
        .replace("output_step = 0.001\n", "")
        .replace("duration = 3.0", "duration = 1.5");
    edit(body)
        + "[road]\ntype = \"sine\"\namplitude = 0.04\nomega = 25.0\n\n[solver]\nmethod = \"rk4\"\nstep = 0.002\n"
}

#[test]
fn strut_sweeps_vary_damper_scale_and_stop_gap_and_give_the_rows_of_single_runs() {
    let d = dir("strut");
    let base = d.join("base.toml");
    std::fs::write(&base, strut_scenario(|s| s)).expect("base");
    succeeds(
        qcar()
            .args(["sweep", "--base"])
            .arg(&base)
            .args([
                "--grid",
                "damper.scale=0.7,1.4",
                "--grid",
                "bump_stop.gap=0.012,0.12",
            ])
            .args([
                "--metrics",
                "peak_a1,peak_travel,rms_tyre_load",
                "--check",
                "2",
            ])
            .args(["--quiet", "-o"])
            .arg(d.join("s.csv")),
    );
    let csv = std::fs::read_to_string(d.join("s.csv")).expect("csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "case,damper.scale,bump_stop.gap,peak_a1,peak_travel,rms_tyre_load,status"
    );
    assert_eq!(lines.len(), 5);
    let mut travels = Vec::new();
    for line in &lines[1..] {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[6], "ok", "{line}");
        // The same case written as a scenario and run alone.
        let case = d.join(format!("case-{}.toml", f[0]));
        let text = strut_scenario(|s| {
            s.replace(
                "[vehicle.damper]\n",
                &format!("[vehicle.damper]\nscale = {}\n", f[1]),
            )
            .replace("gap = 0.06 ", &format!("gap = {} ", f[2]))
        });
        std::fs::write(&case, text).expect("case");
        let json = d.join(format!("run-{}.json", f[0]));
        succeeds(
            qcar()
                .arg("run")
                .arg("-c")
                .arg(&case)
                .args(["-q", "--json"])
                .arg(&json),
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parses");
        let stops = &v["elements"]["stops"];
        assert_eq!(stops[0]["gap"].as_f64(), f[2].parse().ok(), "{v}");
        let want = [
            peak(&json, "sprung_acceleration"),
            peak(&json, "suspension_travel"),
        ];
        for (k, want) in (3..5).zip(want) {
            let got: f64 = f[k].parse().expect("number");
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{line}: column {k} {got} vs {want}"
            );
        }
        travels.push((
            f[2].to_string(),
            stops[0]["peak_penetration"].as_f64().expect("depth"),
        ));
    }
    // The near stop is reached and the far one is not: the gap changes the case.
    assert!(
        travels.iter().any(|(g, p)| g == "0.012" && *p > 0.0),
        "{travels:?}"
    );
    assert!(
        travels.iter().any(|(g, p)| g == "0.12" && *p == 0.0),
        "{travels:?}"
    );

    // A damper scale on a car of polynomial laws is its damping scaled.
    let common = [
        "sweep",
        "--duration",
        "1",
        "--road",
        "sine:amplitude=0.05,omega=20",
        "--metrics",
        "peak_a1,rms_travel",
        "--quiet",
    ];
    for (grid, out) in [
        ("damper.scale=0.5,2", "scaled.csv"),
        ("c1=700,2800", "c1.csv"),
    ] {
        succeeds(
            qcar()
                .args(common)
                .args(["--grid", grid, "-o"])
                .arg(d.join(out)),
        );
    }
    let rows = |p: &str| -> Vec<Vec<f64>> {
        std::fs::read_to_string(d.join(p))
            .expect("csv")
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .skip(2)
                    .take(2)
                    .map(|x| x.parse().expect("number"))
                    .collect()
            })
            .collect()
    };
    let (scaled, c1) = (rows("scaled.csv"), rows("c1.csv"));
    assert_eq!(scaled.len(), 2);
    for (a, b) in scaled.iter().flatten().zip(c1.iter().flatten()) {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
    }

    // Bad element values and fields exit 2 naming them.
    let refused = |base: Option<&Path>, grid: &str, words: &[&str]| {
        let mut cmd = qcar();
        cmd.arg("sweep");
        if let Some(b) = base {
            cmd.arg("--base").arg(b);
        }
        let o = cmd
            .args(["--grid", grid, "--quiet", "-o"])
            .arg(d.join("bad.csv"))
            .output()
            .expect("runs");
        assert_eq!(o.status.code(), Some(2), "{grid}");
        let err = String::from_utf8_lossy(&o.stderr);
        for w in words {
            assert!(err.contains(w), "{grid}: {w}: {err}");
        }
    };
    refused(
        Some(&base),
        "bump_stop.gap=0.02,-0.01",
        &["grid.bump_stop.gap", "-0.01"],
    );
    refused(Some(&base), "damper.scale=0", &["grid.damper.scale"]);
    refused(
        Some(&base),
        "rebound_stop.scale=nan",
        &["grid.rebound_stop.scale"],
    );
    refused(
        None,
        "bump_stop.gap=0.02",
        &["vehicle.bump_stop", "base scenario"],
    );
    refused(None, "damper.gap=0.02", &["damper.gap", "bump_stop.gap"]);
    assert!(!d.join("bad.csv").exists());
    let _ = std::fs::remove_dir_all(&d);
}

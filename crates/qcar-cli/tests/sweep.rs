//! `qcar sweep` end to end: interruption and resume, the map, input errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn qcar() -> Command {
    Command::new(env!("CARGO_BIN_EXE_qcar"))
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qcar-sweep-{name}-{}", std::process::id()));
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
    let t0 = Instant::now();
    while std::fs::metadata(&part).map(|m| m.len()).unwrap_or(0) < 10_000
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
    assert!(run_to(&cut, &["--resume"]).status.success());
    assert_eq!(std::fs::read(&cut).expect("read"), want);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn map_lists_the_front_and_bad_input_exits_2_naming_the_field() {
    let d = dir("map");
    let out = qcar()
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
        .args(["--check", "3"])
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Pareto front"), "{text}");
    assert!(text.contains("accuracy check"), "{text}");
    let svg = std::fs::read_to_string(d.join("map.svg")).expect("svg");
    assert!(svg.contains("<svg"));
    let csv = std::fs::read_to_string(d.join("g.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 19);

    for (args, field) in [
        (vec!["--grid", "c9=1,2"], "--grid c9"),
        (vec!["--grid", "ms=-1,300"], "grid.ms"),
        (
            vec!["--sample", "lhs", "--n", "10", "--range", "k1=3:1"],
            "sample.k1",
        ),
        (vec!["--grid", "ms=300", "--metrics", "bogus"], "metrics"),
        (vec![], "design"),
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

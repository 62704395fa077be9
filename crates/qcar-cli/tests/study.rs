//! `qcar study` end to end: what it prints, the files it writes, and its errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn qcar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_qcar"))
        .args(args)
        // No system fonts to be found: the figures must use the embedded one.
        .env("FONTCONFIG_FILE", "/nonexistent/fonts.conf")
        .env("FONTCONFIG_PATH", "/nonexistent")
        .env("XDG_DATA_DIRS", "/nonexistent")
        .env("XDG_DATA_HOME", "/nonexistent")
        .output()
        .expect("the qcar binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-study-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One run of the reference study shared by the tests: its output folder and stdout.
/// A stale report and a stale figure are planted first, to be replaced.
fn study() -> &'static (PathBuf, String) {
    static RUN: OnceLock<(PathBuf, String)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("reference");
        std::fs::create_dir_all(dir.join("figures")).unwrap();
        std::fs::write(dir.join("report.html"), "stale").unwrap();
        std::fs::write(dir.join("figures/car-sine.png"), "stale").unwrap();
        let out = qcar(&["study", "--out", dir.to_str().unwrap()]);
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "qcar study failed: {}\n{stdout}",
            String::from_utf8_lossy(&out.stderr)
        );
        (dir, stdout)
    })
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

const FIGURES: [&str; 4] = ["car-sine", "car-step", "bus-sine", "bus-step"];

#[test]
fn prints_the_car_tables_beside_the_studys_values() {
    let (_, stdout) = study();
    assert!(
        stdout.contains("car (light-duty car) on the sine road"),
        "{stdout}"
    );
    let line = |q: &str, road: &str| -> Vec<String> {
        let block = stdout
            .split("\n\n")
            .find(|b| b.starts_with(&format!("car (light-duty car) on the {road} road")))
            .unwrap_or_else(|| panic!("no car {road} table in\n{stdout}"));
        let l = block
            .lines()
            .find(|l| l.starts_with(q))
            .unwrap_or_else(|| panic!("no {q} row in\n{block}"));
        l[q.len()..].split_whitespace().map(String::from).collect()
    };
    // unit, linear, non-linear, change (3 words), study linear, study non-linear, change.
    let a1 = line("sprung acceleration", "sine");
    assert_eq!(a1[0], "m/s^2");
    assert!(a1[1].starts_with("23.5"), "{a1:?}");
    assert_eq!(a1[3..6].join(" "), "105.5 % increase");
    assert_eq!(a1[6..].join(" "), "149 50 66.4 % reduction");
    let x1 = line("sprung displacement", "sine");
    assert!(x1[1].starts_with("0.0570"), "{x1:?}");
    assert_eq!(x1[6..].join(" "), "0.2 0.1 50 % reduction");
    let x2 = line("unsprung displacement", "step");
    assert_eq!(x2[6..].join(" "), "0.25 0.29 13.8 % reduction *");
    assert!(stdout.contains(
        "* the study's own unsprung displacement peaks (0.25 -> 0.29 m) are a 16.0 % increase"
    ));
    // Columns line up: every row of a table is as wide as its rule or narrower, and the
    // numbers end in the same column.
    let block = stdout.split("\n\n").nth(1).unwrap();
    let rows: Vec<&str> = block.lines().skip(3).collect();
    let end = |l: &str, word: &str| l.rfind(word).map(|i| i + word.len());
    let ends: Vec<_> = rows
        .iter()
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            end(l, w[w.len() - 1])
        })
        .collect();
    assert!(ends.windows(2).all(|e| e[0] == e[1]), "{block}");
    // A change the study's step gets wrong is marked, with the reference's change: for
    // the bus on the step road, RK4 at 0.005 s turns a rise of the acceleration peak into
    // a fall.
    let bus_a1 = stdout
        .split("\n\n")
        .find(|b| b.starts_with("bus (heavy-duty bus) on the step road"))
        .and_then(|b| b.lines().find(|l| l.starts_with("sprung acceleration")))
        .unwrap();
    assert!(bus_a1.contains("17.6 % reduction !"), "{bus_a1}");
    assert!(
        stdout.contains("! sprung acceleration: the study's step is more than 1 % off here; the reference gives 56.86 -> 128.1 m/s^2, a 125.4 % increase"),
        "{stdout}"
    );
    // The accuracy table flags the bus's step case.
    let acc = stdout
        .lines()
        .find(|l| l.starts_with("bus step non-linear"))
        .unwrap();
    assert!(acc.ends_with('!'), "{acc}");
    assert!(stdout.contains("off by more than 1 %"));
}

#[test]
fn writes_every_file_and_replaces_old_ones() {
    let (dir, _) = study();
    for f in [
        "report.html",
        "comparison.csv",
        "accuracy.csv",
        "study.json",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    assert_ne!(read(&dir.join("report.html")), "stale");
    for name in FIGURES {
        assert!(dir.join(format!("figures/{name}.svg")).is_file(), "{name}");
        assert!(dir.join(format!("figures/{name}.png")).is_file(), "{name}");
    }
    assert!(dir
        .join("figures/accuracy-bus-step-nonlinear.svg")
        .is_file());
    for case in ["car-sine-linear", "bus-step-nonlinear"] {
        let csv = read(&dir.join(format!("series/{case}.csv")));
        assert_eq!(csv.lines().count(), 1002, "{case}");
        assert!(csv.starts_with("time [s],road [m],sprung_displacement [m]"));
    }
    // Atomic writes leave no temporary files behind.
    for sub in ["", "figures", "series"] {
        for e in std::fs::read_dir(dir.join(sub)).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!n.ends_with(".tmp"), "{n}");
        }
    }
}

#[test]
fn pngs_decode_and_svgs_are_documents() {
    let (dir, _) = study();
    for name in FIGURES {
        let bytes = std::fs::read(dir.join(format!("figures/{name}.png"))).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = dec.read_info().expect("a PNG header");
        let (w, h) = (reader.info().width, reader.info().height);
        assert!(w >= 800 && h >= 600, "{name}: {w} x {h}");
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).expect("PNG data decodes");
        assert_eq!(info.color_type, png::ColorType::Rgb);
        // The title is drawn (with the embedded font): dark pixels in the top band.
        let stride = info.line_size;
        let dark = buf[..stride * 35]
            .chunks(3)
            .filter(|p| p.iter().all(|&c| c < 100))
            .count();
        assert!(dark > 200, "{name}: title missing ({dark} dark pixels)");
        let svg = read(&dir.join(format!("figures/{name}.svg")));
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{name}"
        );
        for label in [
            "time [s]",
            "x1 [m]",
            "v1 [m/s]",
            "a1 [m/s^2]",
            "x2 [m]",
            "linear",
            "non-linear",
            "road",
        ] {
            assert!(svg.contains(label), "{name}: no {label:?}");
        }
    }
}

/// Check that `html` is a sane document: one doctype, every element closed in order
/// (void elements and self-closed SVG elements apart), and `html`, `head`, `body` present.
fn check_html(html: &str) -> Result<usize, String> {
    const VOID: [&str; 6] = ["meta", "br", "hr", "img", "input", "link"];
    if !html.starts_with("<!DOCTYPE html>") {
        return Err("no doctype".into());
    }
    let mut stack: Vec<String> = Vec::new();
    let mut count = 0;
    let mut rest = html;
    while let Some(i) = rest.find('<') {
        rest = &rest[i + 1..];
        let j = rest.find('>').ok_or("unclosed tag")?;
        let tag = &rest[..j];
        rest = &rest[j + 1..];
        if tag.starts_with('!') || tag.starts_with('?') {
            continue;
        }
        count += 1;
        if let Some(name) = tag.strip_prefix('/') {
            let name = name.trim().to_ascii_lowercase();
            match stack.pop() {
                Some(open) if open == name => {}
                other => return Err(format!("</{name}> closes {other:?}")),
            }
            continue;
        }
        let name: String = tag
            .chars()
            .take_while(|c| !c.is_whitespace() && *c != '/')
            .collect::<String>()
            .to_ascii_lowercase();
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-') {
            return Err(format!("bad tag <{tag}>"));
        }
        if !(tag.ends_with('/') || VOID.contains(&name.as_str())) {
            stack.push(name);
        }
    }
    if !stack.is_empty() {
        return Err(format!("unclosed: {stack:?}"));
    }
    for t in ["<html", "<head>", "<body>", "<title>", "<main>"] {
        if !html.contains(t) {
            return Err(format!("no {t}"));
        }
    }
    Ok(count)
}

#[test]
fn the_checker_rejects_broken_html() {
    assert!(check_html("<!DOCTYPE html><html><head><title>t</title></head><body><main><p>x</p></main></body></html>").is_ok());
    assert!(check_html("<html></html>").is_err());
    assert!(check_html(
        "<!DOCTYPE html><html><head><title>t</title></head><body><main><p>x</main></body></html>"
    )
    .is_err());
    assert!(check_html(
        "<!DOCTYPE html><html><head><title>t</title></head><body><main><div></main></body></html>"
    )
    .is_err());
}

#[test]
fn the_report_is_self_contained_and_complete() {
    let (dir, _) = study();
    let html = read(&dir.join("report.html"));
    let tags = check_html(&html).unwrap_or_else(|e| panic!("report.html: {e}"));
    assert!(tags > 1000);
    // Nothing outside the file: no web addresses, no sources, no links but anchors.
    for bad in [
        "http://", "https://", "src=", "url(", "@import", "<script", "<link", "<img", "<iframe",
    ] {
        assert!(!html.contains(bad), "report.html contains {bad:?}");
    }
    for (i, _) in html.match_indices("href=\"") {
        assert_eq!(
            &html[i + 6..i + 7],
            "#",
            "non-anchor link at {}",
            &html[i..i + 40]
        );
    }
    // Every figure inline, sections present.
    assert_eq!(html.matches("<svg").count(), FIGURES.len() + 2);
    for id in [
        "summary",
        "setup",
        "assumptions",
        "tables",
        "figures",
        "accuracy",
        "discussion",
        "files",
    ] {
        assert!(html.contains(&format!("id=\"{id}\"")), "no section {id}");
    }
    for needle in [
        "8.29 rad/s",
        "eq. 6",
        "qcar&#x27;s documented choice",
        "Literal polynomials",
        "149",
        "5.85",
        "0.05701",
        "23.56",
        "bus step non-linear",
        "128.1",
        "46.81",
        "do not follow from its own parameters",
        "reverses a change",
    ] {
        let needle = needle.replace("&#x27;", "'");
        assert!(html.contains(&needle), "report.html lacks {needle:?}");
    }
}

#[test]
fn tables_as_csv_and_json_carry_the_studys_values() {
    let (dir, _) = study();
    let csv = read(&dir.join("comparison.csv"));
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(head.len(), 16);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 16);
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let reported = [
        ("car", "sine", "sprung_acceleration", "149", "50", "66.4"),
        (
            "car",
            "step",
            "unsprung_displacement",
            "0.25",
            "0.29",
            "13.8",
        ),
        ("bus", "sine", "unsprung_displacement", "", "", "85"),
        ("bus", "step", "sprung_acceleration", "", "", "43.47"),
    ];
    for (v, r, q, lin, nl, ch) in reported {
        let row = rows
            .iter()
            .find(|x| x[0] == v && x[1] == r && x[2] == q)
            .unwrap();
        assert_eq!(row[col("study_linear")], lin);
        assert_eq!(row[col("study_nonlinear")], nl);
        assert_eq!(row[col("study_stated_change_percent")], ch);
    }
    for row in rows.iter().filter(|x| x[0] == "car") {
        assert!(!row[col("study_linear")].is_empty(), "{row:?}");
        let lin: f64 = row[col("linear")].parse().unwrap();
        let nl: f64 = row[col("nonlinear")].parse().unwrap();
        let pct: f64 = row[col("change_percent")].parse().unwrap();
        assert!(((nl - lin).abs() / lin * 100.0 - pct).abs() < 1e-9);
    }
    let acc = read(&dir.join("accuracy.csv"));
    assert_eq!(acc.lines().count(), 1 + 8 * 4);
    let json: serde_json::Value = serde_json::from_str(&read(&dir.join("study.json"))).unwrap();
    let tables = json["results"]["comparisons"].as_array().unwrap();
    assert_eq!(tables.len(), 4);
    assert_eq!(tables[0]["vehicle"]["name"], "car");
    assert_eq!(tables[0]["rows"][3]["reported"]["linear"], 149.0);
    assert_eq!(json["results"]["cases"].as_array().unwrap().len(), 8);
    assert_eq!(json["spec"]["vehicles"][1]["preset"], "bus-nl");
    assert!(!json["refinements"].as_array().unwrap().is_empty());
}

#[test]
fn a_variant_study_runs_from_a_file() {
    let dir = scratch("variant");
    let cfg = dir.join("variant.toml");
    std::fs::write(
        &cfg,
        "name = \"stiffer car\"\n[[vehicles]]\nname = \"car\"\nlabel = \"<b>car & co</b>\"\n\
         preset = \"car-nl\"\nk1 = 30000\n\
         [[roads]]\nname = \"step\"\ntype = \"step\"\nheight = 0.1\n",
    )
    .unwrap();
    let out = qcar(&[
        "study",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.starts_with("stiffer car\n2 cases"), "{stdout}");
    assert!(stdout.contains("step, h = 0.1 m at t = 1 s"));
    let html = read(&dir.join("out/report.html"));
    check_html(&html).unwrap();
    assert!(html.contains("30000&Dagger;"), "the override is marked");
    assert!(html.contains("&lt;b&gt;car &amp; co&lt;/b&gt;") && !html.contains("<b>car"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_study_files_exit_2_naming_the_field() {
    let dir = scratch("bad");
    let cases = [
        ("[[vehicles]]\nname = \"car\"\nk1 = -1\n[[roads]]\nname = \"sine\"\ntype = \"sine\"\n", "vehicles[0].k1 = -1"),
        ("[[vehicles]]\nname = \"car\"\n[[roads]]\nname = \"sine\"\ntype = \"sine\"\nomega = \"fast\"\n", "`omega`"),
        ("[[vehicles]]\nname = \"car\"\n[[roads]]\nname = \"s\"\ntype = \"step\"\n[reference]\nmethod = \"dopri5\"\nstep = 0.1\n", "reference.step"),
        ("[[vehicles]]\nname = \"car\"\nwheels = 4\n[[roads]]\nname = \"s\"\ntype = \"step\"\n", "unknown field `wheels`"),
        ("duration = 5.0\n", "missing field `vehicles`"),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let cfg = dir.join(format!("bad{i}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let out = qcar(&[
            "study",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {stderr}");
        assert!(stderr.contains(want), "wanted {want:?} in {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let out = qcar(&[
        "study",
        "--config",
        dir.join("missing.toml").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.toml"));
    assert!(
        !dir.join("out").exists(),
        "nothing is written for a bad study"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_diverging_case_fails_naming_it() {
    let dir = scratch("diverge");
    let cfg = dir.join("soft.toml");
    std::fs::write(
        &cfg,
        "[[vehicles]]\nname = \"soft\"\npreset = \"car-nl\"\nk3 = -1e9\n\
         [[roads]]\nname = \"step\"\ntype = \"step\"\n",
    )
    .unwrap();
    let out = qcar(&[
        "study",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("case soft-step-nonlinear") && stderr.contains("diverged"),
        "{stderr}"
    );
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_printed_config_is_the_shipped_study() {
    let out = qcar(&["study", "--print-config"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    // scenarios/study.toml links to the study crate's data file, which the program
    // embeds: the file a user copies is the one that runs.
    let shipped =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/study.toml");
    assert_eq!(text, std::fs::read_to_string(shipped).unwrap());
}

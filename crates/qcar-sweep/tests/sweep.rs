//! Sweeps: rows equal single runs, designs give the stated cases, bad input is refused.

use qcar::road::{BuiltRoad, RoadSpec};
use qcar_batch::{Metric, Metrics};
use qcar_sweep::{self as sweep, SweepFile};
use std::sync::Arc;

fn rows(file: &str) -> (qcar_sweep::Plan, Vec<Vec<String>>) {
    let plan = SweepFile::from_toml(file, "test")
        .expect("parses")
        .to_plan()
        .expect("valid");
    let mut csv = plan.header();
    sweep::run(&plan, 0, &Default::default(), |r, _| {
        csv.push_str(r);
        Ok(())
    })
    .expect("runs");
    let rows = csv
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (plan, rows)
}

#[test]
fn sweep_rows_equal_single_runs_of_the_same_parameters() {
    let (plan, rows) = rows(
        r#"
        [base]
        duration = 2.0
        [base.vehicle]
        preset = "car-nl"
        form = "sign-preserving"
        [grid]
        "road.type" = ["sine", "step"]
        c1 = [800.0, 1900.0]
        k3 = [0.0, 2.0e6]
        ct = [0.0, 150.0]
        "#,
    );
    assert_eq!(rows.len(), 1 + 16);
    let header = &rows[0];
    for row in &rows[1..] {
        // The same case through the scenario path of `qcar run`.
        let mut s = plan.base.clone();
        for (name, v) in header.iter().zip(row).skip(1).take(4) {
            if name == "road.type" {
                s.road = match v.as_str() {
                    "step" => RoadSpec::Step(Default::default()),
                    _ => RoadSpec::Sine(Default::default()),
                };
            } else {
                s.vehicle
                    .set(name, v.parse().expect("number"))
                    .expect("known");
            }
        }
        let single = Metrics::of_response(&s.to_simulation().expect("valid").run().expect("runs"))
            .expect("metrics");
        assert_eq!(row.last().map(String::as_str), Some("ok"));
        for (k, &m) in plan.metrics.iter().enumerate() {
            let got: f64 = row[5 + k].parse().expect("number");
            let want = single.get(m);
            let scale = if m == Metric::MinWheelLoad {
                plan.car.static_wheel_load()
            } else {
                want.abs().max(1e-9)
            };
            assert!(
                (got - want).abs() <= 1e-12 * scale,
                "{row:?}: {} = {got}, single run {want}",
                m.name()
            );
        }
    }
}

/// Each row of `rows` against a single run of the same case, built independently of
/// the sweep's own setters: the road from the base road's TOML table with the row's road
/// fields written into it (a new `type` starts a table of that type's defaults), the car
/// through the scenario's vehicle overrides.
fn assert_rows_equal_single_runs(plan: &qcar_sweep::Plan, base_road: &str, rows: &[Vec<String>]) {
    let header = &rows[0];
    let n = plan.design.params().len();
    let base: toml::Table = toml::from_str(base_road).expect("base road table");
    for row in &rows[1..] {
        let mut s = plan.base.clone();
        let mut road = base.clone();
        let fields: Vec<(&String, &String)> = header.iter().zip(row).skip(1).take(n).collect();
        for (name, v) in &fields {
            if name.as_str() == "road.type" && road.get("type").and_then(|t| t.as_str()) != Some(v)
            {
                road = toml::Table::new();
                road.insert("type".into(), toml::Value::String(v.to_string()));
            }
        }
        for (name, v) in &fields {
            match name.strip_prefix("road.") {
                Some("type") => {}
                Some(f) => {
                    let value = if let Ok(i) = v.parse::<i64>() {
                        toml::Value::Integer(i)
                    } else if let Ok(x) = v.parse::<f64>() {
                        toml::Value::Float(x)
                    } else {
                        toml::Value::String(v.to_string())
                    };
                    road.insert(f.to_string(), value);
                }
                None => s
                    .vehicle
                    .set(name, v.parse().expect("number"))
                    .expect("known"),
            }
        }
        s.road = toml::Value::Table(road).try_into().expect("a road");
        let single = Metrics::of_response(&s.to_simulation().expect("valid").run().expect("runs"))
            .expect("metrics");
        assert_eq!(row.last().map(String::as_str), Some("ok"), "{row:?}");
        for (k, &m) in plan.metrics.iter().enumerate() {
            let got: f64 = row[1 + n + k].parse().expect("number");
            let want = single.get(m);
            let scale = if m == Metric::MinWheelLoad {
                plan.car.static_wheel_load()
            } else {
                want.abs().max(1e-9)
            };
            assert!(
                (got - want).abs() <= 1e-12 * scale,
                "{row:?}: {} = {got}, single run {want}",
                m.name()
            );
        }
    }
}

#[test]
fn road_type_takes_every_buildable_kind_and_rows_equal_single_runs() {
    let (plan, rows) = rows(
        r#"
        [base]
        duration = 1.5
        [base.vehicle]
        preset = "car"
        [grid]
        c1 = [800.0, 1900.0]
        "road.type" = ["sine", "step", "bump", "pothole", "ramp", "chirp", "iso8608"]
        "#,
    );
    assert_eq!(rows.len(), 1 + 14);
    let kinds: Vec<&str> = rows[1..8].iter().map(|r| r[2].as_str()).collect();
    assert_eq!(
        kinds,
        ["sine", "step", "bump", "pothole", "ramp", "chirp", "iso8608"]
    );
    assert_rows_equal_single_runs(&plan, "type = \"sine\"", &rows);
}

const ISO_BASE: &str = r#"
    [base]
    duration = 2.0
    [base.vehicle]
    preset = "car-nl"
    [base.road]
    type = "iso8608"
    speed = 15.0
    length = 120.0
"#;

#[test]
fn seed_and_class_sweeps_equal_single_runs_and_share_their_profiles() {
    let file = format!(
        "{ISO_BASE}\n[grid]\n\"road.seed\" = [1, 2, 3]\n\"road.class\" = [\"A\", \"d\"]\nc1 = [900.0, 1500.0]\n"
    );
    let (plan, rows) = rows(&file);
    assert_eq!(rows.len(), 1 + 12);
    assert_eq!(rows[0][1..4], ["c1", "road.class", "road.seed"]);
    assert_eq!(rows[1][1..4], ["900", "A", "1"]);
    assert_eq!(rows[2][1..4], ["900", "A", "2"]);
    assert_eq!(rows[4][1..4], ["900", "D", "1"], "classes are upper-cased");
    assert_rows_equal_single_runs(
        &plan,
        "type = \"iso8608\"\nspeed = 15.0\nlength = 120.0",
        &rows,
    );
    // Distinct roads differ: every class and seed gives other metrics.
    let aw: Vec<&str> = rows[1..7].iter().map(|r| r[4].as_str()).collect();
    for (i, a) in aw.iter().enumerate() {
        assert!(!aw[..i].contains(a), "{aw:?}");
    }
    // One synthesis per (class, seed), shared by the c1 cases: the base road's profile
    // (class C, seed 1) plus six.
    assert_eq!(plan.roads().syntheses(), 7);
}

fn profile(b: &BuiltRoad) -> &Arc<qcar::road::RandomProfile> {
    match b {
        BuiltRoad::Iso8608(r) => &r.profile,
        other => panic!("{other:?}"),
    }
}

#[test]
fn cases_on_the_same_road_share_one_build() {
    // Only the car and the speed vary: one profile for every case.
    let file = format!(
        "{ISO_BASE}\n[grid]\nc1 = [900.0, 1500.0, 2000.0]\n\"road.speed\" = [10.0, 20.0]\n"
    );
    let plan = SweepFile::from_toml(&file, "t")
        .and_then(|f| f.to_plan())
        .expect("valid");
    let mut v = Vec::new();
    let cases: Vec<_> = (0..plan.design.len())
        .map(|i| plan.case(i, &mut v).expect("case"))
        .collect();
    let first = profile(&cases[0].road);
    for c in &cases {
        assert!(Arc::ptr_eq(first, profile(&c.road)));
    }
    assert_eq!(plan.roads().syntheses(), 1);
    match (&cases[0].road, &cases[1].road) {
        (BuiltRoad::Iso8608(a), BuiltRoad::Iso8608(b)) => {
            assert_eq!((a.speed, b.speed), (10.0, 20.0))
        }
        other => panic!("{other:?}"),
    }
    // Nothing of the road varies: every case clones the base road.
    let file = format!("{ISO_BASE}\n[grid]\nc1 = [900.0, 1500.0]\n");
    let plan = SweepFile::from_toml(&file, "t")
        .and_then(|f| f.to_plan())
        .expect("valid");
    let a = plan.case(0, &mut v).expect("case");
    let b = plan.case(1, &mut v).expect("case");
    assert!(Arc::ptr_eq(profile(&a.road), profile(&b.road)));
    assert!(Arc::ptr_eq(profile(&a.road), profile(plan.roads().base())));
    assert_eq!(plan.roads().syntheses(), 1);
}

#[test]
fn a_sampled_seed_range_draws_whole_seeds_each_once_in_a_latin_hypercube() {
    let file = format!(
        "{ISO_BASE}\nmetrics = [\"aw\"]\n[sample]\nn = 10\nseed = 4\nranges = {{ \"road.seed\" = [20, 29], c1 = [800.0, 1600.0] }}\n"
    );
    // `metrics` must precede the tables: move it to the top.
    let file = format!(
        "metrics = [\"aw\"]\n{}",
        file.replace("metrics = [\"aw\"]\n", "")
    );
    let (_, rows) = rows(&file);
    assert_eq!(rows[0][1..3], ["c1", "road.seed"]);
    let mut seeds: Vec<u64> = rows[1..]
        .iter()
        .map(|r| r[2].parse().expect("a whole number"))
        .collect();
    seeds.sort_unstable();
    assert_eq!(seeds, (20..30).collect::<Vec<_>>());
}

#[test]
fn list_rows_are_checked_whole() {
    // A step may go down; a bump may not: each row is checked as the case it is.
    let (_, rows) = rows(
        r#"
        metrics = ["peak_travel"]
        [base]
        duration = 1.0
        [list]
        params = ["road.type", "road.height"]
        rows = [["step", -0.1], ["bump", 0.05]]
        "#,
    );
    assert_eq!(rows.len(), 3);
}

#[test]
fn list_and_sample_designs_give_the_stated_cases() {
    let (_, r) = rows(
        r#"
        metrics = ["aw"]
        [list]
        params = ["ms", "road.omega"]
        rows = [[250.0, 10.0], [300.0, 20.0], [350, 5]]
        "#,
    );
    let cases: Vec<(&str, &str, &str)> = r[1..]
        .iter()
        .map(|x| (x[0].as_str(), x[1].as_str(), x[2].as_str()))
        .collect();
    assert_eq!(
        cases,
        [("0", "250", "10"), ("1", "300", "20"), ("2", "350", "5")]
    );

    let (_, r) = rows(
        r#"
        metrics = ["peak_travel"]
        [base]
        duration = 0.5
        [sample]
        method = "lhs"
        n = 40
        seed = 3
        ranges = { k1 = [1.0e4, 3.0e4], "road.amplitude" = [0.01, 0.02] }
        "#,
    );
    assert_eq!(r.len(), 41);
    assert_eq!(
        r[0],
        ["case", "k1", "road.amplitude", "peak_travel", "status"]
    );
    let mut strata = vec![0; 40];
    for row in &r[1..] {
        let k1: f64 = row[1].parse().expect("number");
        assert!((1.0e4..3.0e4).contains(&k1));
        strata[((k1 - 1.0e4) / 2.0e4 * 40.0) as usize] += 1;
    }
    assert!(strata.iter().all(|&s| s == 1), "{strata:?}");
}

#[test]
fn bad_designs_are_refused_before_any_work_with_the_field_named() {
    let cases = [
        ("[grid]\nc9 = [1.0]", "grid"),
        ("[grid]\nms = [-3.0, 300.0]", "grid.ms"),
        ("[grid]\nms = []", "grid.ms"),
        (
            "[sample]\nn = 10\nranges = { k1 = [3.0, 1.0] }",
            "sample.ranges.k1",
        ),
        ("[sample]\nn = 0\nranges = { k1 = [1.0, 3.0] }", "sample.n"),
        (
            "[sample]\nn = 10\nranges = { ms = [-1.0, 300.0] }",
            "sample.ranges.ms",
        ),
        ("metrics = [\"comfort\"]\n[grid]\nms = [300.0]", "metrics"),
        ("[grid]\n\"road.height\" = [0.1]", "grid.road.height"),
        ("[grid]\n\"road.bogus\" = [0.1]", "grid"),
        ("[grid]\n\"road.seed\" = [1, 2]", "grid.road.seed"),
        ("[grid]\n\"road.type\" = [\"profile\"]", "grid.road.type"),
        ("[grid]\n\"road.type\" = [\"sine\", 3]", "grid.road.type"),
        (
            "[grid]\n\"road.type\" = [\"iso8608\", \"sine\"]\n\"road.seed\" = [1]",
            "grid.road.seed",
        ),
        (
            "[grid]\n\"road.type\" = [\"iso8608\"]\n\"road.seed\" = [1.5]",
            "grid.road.seed",
        ),
        (
            "[grid]\n\"road.type\" = [\"iso8608\"]\n\"road.seed\" = [-1]",
            "grid.road.seed",
        ),
        (
            "[grid]\n\"road.type\" = [\"iso8608\"]\n\"road.class\" = [\"A\", \"Z\"]",
            "grid.road.class",
        ),
        (
            "[grid]\n\"road.type\" = [\"iso8608\"]\n\"road.seed\" = { from = 1, to = 2, steps = 3 }",
            "grid.road.seed",
        ),
        (
            "[list]\nparams = [\"road.type\", \"road.height\"]\nrows = [[\"step\", -0.1], [\"bump\", -0.1]]",
            "list.rows[1].road.height",
        ),
        (
            "[sample]\nn = 10\nranges = { \"road.class\" = [1, 2] }",
            "sample.ranges.road.class",
        ),
        (
            "[base.road]\ntype = \"iso8608\"\n[sample]\nn = 10\nranges = { \"road.seed\" = [0.5, 3] }",
            "sample.ranges.road.seed",
        ),
        // Each value is fine with the other axis's first value; the largest length
        // with the highest band edge is not (too fine a grid): found at a corner.
        (
            "[base.road]\ntype = \"iso8608\"\n[grid]\n\"road.length\" = [100.0, 1.0e5]\n\"road.n_max\" = [1.0, 20.0]",
            "grid.road.length",
        ),
        ("[list]\nparams = [\"ms\"]\nrows = []", "list.rows"),
        (
            "[base.solver]\nmethod = \"dopri5\"\n[grid]\nms = [300.0]",
            "solver.method",
        ),
        ("", "design"),
    ];
    for (text, field) in cases {
        let r = SweepFile::from_toml(text, "t").and_then(|f| f.to_plan());
        match r {
            Err(qcar::Error::Invalid { field: f, .. }) => assert_eq!(f, field, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
}

#[test]
fn resume_point_drops_a_cut_row_and_checks_the_header() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let p = dir.join("s.csv");
    let header = "case,c1,aw,status\n";
    std::fs::write(&p, format!("{header}0,1,2,ok\n1,1,2,ok\n2,1,")).expect("write");
    let (rows, keep) = sweep::resume_point(&p, header).expect("resumable");
    assert_eq!(rows, 2);
    assert_eq!(keep as usize, header.len() + 2 * "0,1,2,ok\n".len());
    assert!(sweep::resume_point(&p, "case,k1,aw,status\n").is_err());
    std::fs::write(&p, format!("{header}0,1,2,ok\n5,1,2,ok\n")).expect("write");
    assert!(sweep::resume_point(&p, header).is_err());
    let _ = std::fs::remove_dir_all(&dir);
    assert!(Metric::from_name("aw").is_some());
}

#[test]
fn a_measured_profile_is_read_once_and_its_speed_varies() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-sweep-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("road.csv");
    let mut text = String::from("distance,elevation\n");
    for i in 0..200 {
        let x = 0.1 * i as f64;
        text.push_str(&format!(
            "{x},{}\n",
            0.02 * (1.3 * x).sin() * (0.4 * x).cos()
        ));
    }
    std::fs::write(&path, text).expect("write");
    let road = format!(
        "type = \"profile\"\nfile = {:?}",
        path.display().to_string()
    );
    let file = format!(
        "[base]\nduration = 1.5\n[base.road]\n{road}\n[grid]\n\"road.speed\" = [4.0, 9.0]\nc1 = [900.0, 1500.0]\n"
    );
    let (plan, rows) = rows(&file);
    assert_eq!(rows.len(), 5);
    assert_rows_equal_single_runs(&plan, &road, &rows);
    let mut v = Vec::new();
    let points = |c: &qcar_batch::Case| match &c.road {
        BuiltRoad::Profile(p) => (p.x.clone(), p.speed),
        other => panic!("{other:?}"),
    };
    let (a, sa) = points(&plan.case(0, &mut v).expect("case"));
    let (b, sb) = points(&plan.case(3, &mut v).expect("case"));
    assert!(Arc::ptr_eq(&a, &b), "the points are shared");
    assert_eq!((sa, sb), (4.0, 9.0));
    // The file is not a sweep parameter.
    let bad = format!("{file}\"road.file\" = [\"other.csv\"]\n");
    match SweepFile::from_toml(&bad, "t").and_then(|f| f.to_plan()) {
        Err(qcar::Error::Invalid { field, value, .. }) => {
            assert_eq!(
                (field.as_str(), value.to_string().as_str()),
                ("grid", "road.file")
            )
        }
        other => panic!("{other:?}"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The error of a sweep file that must be refused when the plan is made.
fn refused(text: &str) -> (String, String, String) {
    match SweepFile::from_toml(text, "t").and_then(|f| f.to_plan()) {
        Err(qcar::Error::Invalid {
            field,
            value,
            allowed,
        }) => (field, value.to_string(), allowed.to_string()),
        other => panic!("{text}: expected a refusal, got {other:?}"),
    }
}

#[test]
fn a_combination_breaking_a_rule_on_two_road_fields_is_refused_with_its_values() {
    // Each grid below is valid along every axis from the first row (each value alone
    // with the other axes' first values), so only checking combinations finds the case
    // that breaks its road's rule; the error names the field and the whole case.
    let cases = [
        // sine: w = 2 pi speed / wavelength overflows.
        (
            "[base.road]\ntype = \"sine\"\nspeed = 1.0\nwavelength = 1.0\n[grid]\n\
             \"road.speed\" = [1.0, 2.0, 1e300]\n\"road.wavelength\" = [1.0, 1e-300, 3.0]",
            "grid.road.speed",
            &["road.speed = 1e300", "road.wavelength = 1e-300"][..],
        ),
        // bump: length / speed overflows.
        (
            "[base.road]\ntype = \"bump\"\n[grid]\n\"road.length\" = [0.5, 1e300, 1.0]\n\
             \"road.speed\" = [5.0, 1e-300]",
            "grid.road.length",
            &["road.length = 1e300", "road.speed = 1e-300"][..],
        ),
        // pothole: length / speed rounds to zero.
        (
            "[base.road]\ntype = \"pothole\"\n[grid]\n\"road.length\" = [0.5, 1e-300]\n\
             \"road.speed\" = [5.0, 1e300, 6.0]",
            "grid.road.length",
            &["road.length = 1e-300", "road.speed = 1e300"][..],
        ),
        // ramp: the start distance / speed plus the crossing time overflows.
        (
            "[base.road]\ntype = \"ramp\"\n[grid]\n\"road.distance\" = [1.0, 1.5e308]\n\
             \"road.length\" = [2.0, 1.5e308]\n\"road.speed\" = [1.0, 2.0]",
            "grid.road.length",
            &[
                "road.distance = 1.5e308",
                "road.length = 1.5e308",
                "road.speed = 1",
            ][..],
        ),
        // chirp: the sweep rate max(f) / sweep_time overflows.
        (
            "[base.road]\ntype = \"chirp\"\n[grid]\n\"road.f_start\" = [1.0, 1e300]\n\
             \"road.sweep_time\" = [20.0, 1e-300]",
            "grid.road.sweep_time",
            &["road.f_start = 1e300", "road.sweep_time = 1e-300"][..],
        ),
        // iso8608: n_min < n_max, broken inside the grid (not on its first row).
        (
            "[base.road]\ntype = \"iso8608\"\n[grid]\n\"road.n_min\" = [0.01, 7.0, 5.0]\n\
             \"road.n_max\" = [10.0, 6.0]",
            "grid.road.n_max",
            &["road.n_min = 7", "road.n_max = 6"][..],
        ),
        // iso8608: length * n_max >= 1 (the band holds a frequency).
        (
            "[base.road]\ntype = \"iso8608\"\nn_min = 0.001\n[grid]\n\
             \"road.length\" = [250.0, 0.5]\n\"road.n_max\" = [10.0, 1.5]",
            "grid.road.length",
            &["road.length = 0.5", "road.n_max = 1.5"][..],
        ),
        // Under one road type of several: the bump's rule, on a grid over types.
        (
            "[grid]\n\"road.type\" = [\"ramp\", \"bump\"]\n\
             \"road.length\" = [0.5, 1e300]\n\"road.speed\" = [5.0, 1e-300]",
            "grid.road.length",
            &[
                "road.type = ramp",
                "road.length = 1e300",
                "road.speed = 1e-300",
            ][..],
        ),
        // Sampled ranges: the largest ends together give too fine an ISO 8608 grid, each
        // end alone with the other's low end does not.
        (
            "[base.road]\ntype = \"iso8608\"\n[sample]\nn = 1000\n\
             ranges = { \"road.length\" = [100.0, 1.0e5], \"road.n_max\" = [1.0, 20.0] }",
            "sample.ranges.road.length",
            &["road.length = 100000", "road.n_max = 20"][..],
        ),
    ];
    for (text, field, named) in cases {
        let (f, _, allowed) = refused(text);
        assert_eq!(f, field, "{text}: {allowed}");
        assert!(allowed.contains("in the case"), "{text}: {allowed}");
        for n in named {
            assert!(allowed.contains(n), "{text}: {allowed} lacks {n}");
        }
    }
}

#[test]
fn axes_with_too_many_combinations_are_checked_at_their_corners() {
    // 100 x 100 values: more combinations than are checked one by one. The corner of the
    // largest length and lowest speed breaks the bump's rule (its crossing time
    // overflows); every rule is monotone, so the corner is where it breaks first.
    let lengths: Vec<String> = (0..100).map(|i| format!("{:?}", 0.5 + i as f64)).collect();
    let mut speeds: Vec<String> = (0..99).map(|i| format!("{:?}", 1.0 + i as f64)).collect();
    speeds.push("1e-307".into());
    let mut lengths_big = lengths.clone();
    lengths_big[50] = "1e300".into();
    let text = format!(
        "[base.road]\ntype = \"bump\"\n[grid]\n\"road.length\" = [{}]\n\"road.speed\" = [{}]",
        lengths_big.join(", "),
        speeds.join(", ")
    );
    let (f, _, allowed) = refused(&text);
    assert_eq!(f, "grid.road.length", "{allowed}");
    assert!(allowed.contains("road.length = 1e300") && allowed.contains("road.speed = 1e-307"));
    // The same axes without the offending values make a valid plan.
    let ok = format!(
        "[base.road]\ntype = \"bump\"\n[grid]\n\"road.length\" = [{}]\n\"road.speed\" = [{}]",
        lengths.join(", "),
        speeds[..99].join(", ")
    );
    assert_eq!(
        SweepFile::from_toml(&ok, "t")
            .and_then(|f| f.to_plan())
            .map(|p| p.design.len())
            .ok(),
        Some(9900)
    );
}

#[test]
fn an_exponential_chirp_may_sweep_between_equal_frequencies_inside_a_grid() {
    // f_start = f_end = 2 is a constant tone: valid, and its row is a normal case.
    let (plan, rows) = rows(
        "metrics = [\"peak_x1\"]\n[base]\nduration = 0.5\n[base.road]\ntype = \"chirp\"\n\
         sweep = \"exponential\"\n[grid]\n\"road.f_start\" = [1.0, 2.0, 3.0]\n\"road.f_end\" = [5.0, 2.0]",
    );
    assert_eq!(plan.design.len(), 6);
    let tone = rows
        .iter()
        .find(|r| r[1] == "2" && r[2] == "2")
        .expect("the (2, 2) case");
    assert_eq!(tone.last().map(String::as_str), Some("ok"), "{tone:?}");
}

#[test]
fn a_grid_of_billions_of_cases_is_planned_at_once_in_bounded_memory() {
    let t0 = std::time::Instant::now();
    let plan = SweepFile::from_toml(
        "metrics = [\"aw\"]\n[grid]\nc1 = { from = 1.0, to = 2.0, steps = 1000000000 }\nk1 = [1.0e4, 2.0e4]",
        "t",
    )
    .and_then(|f| f.to_plan())
    .expect("valid");
    assert_eq!(plan.design.len(), 2_000_000_000);
    // The long axis is recorded by its ends and steps, not hashed value by value.
    let record = plan.fingerprint().record();
    assert!(
        record.contains(r#""spaced":[{"from":1.0,"param":"c1","steps":1000000000,"to":2.0}]"#),
        "{record}"
    );
    let mut values = Vec::new();
    let case = plan.case(1_999_999_999, &mut values).expect("case");
    assert_eq!(case.car.c1, 2.0);
    assert_eq!(values[1], sweep::Value::Num(2.0e4));
    // Storing the axis took 24 GB and minutes; now it is a few words and no time.
    assert!(t0.elapsed().as_secs() < 20, "{:?}", t0.elapsed());
    // A short grid's record is what it was: its values hashed, no `spaced`.
    let small = SweepFile::from_toml("[grid]\nc1 = { from = 1.0, to = 2.0, steps = 3 }", "t")
        .and_then(|f| f.to_plan())
        .expect("valid");
    assert!(!small.fingerprint().record().contains("spaced"));
}

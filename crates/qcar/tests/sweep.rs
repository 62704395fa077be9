//! Sweeps: rows equal single runs, designs give the stated cases, bad input is refused.

use qcar::batch::{Metric, Metrics};
use qcar::road::RoadSpec;
use qcar::sweep::{self, SweepFile};

fn rows(file: &str) -> (qcar::sweep::Plan, Vec<Vec<String>>) {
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
        ("[grid]\nc9 = [1.0]", "grid.c9"),
        ("[grid]\nms = [-3.0, 300.0]", "grid.ms"),
        ("[grid]\nms = []", "grid.ms"),
        (
            "[sample]\nn = 10\nranges = { k1 = [3.0, 1.0] }",
            "sample.k1",
        ),
        ("[sample]\nn = 0\nranges = { k1 = [1.0, 3.0] }", "sample.n"),
        (
            "[sample]\nn = 10\nranges = { ms = [-1.0, 300.0] }",
            "sample.ms",
        ),
        ("metrics = [\"comfort\"]\n[grid]\nms = [300.0]", "metrics"),
        ("[grid]\n\"road.height\" = [0.1]", "grid.road.height"),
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
    let dir = std::env::temp_dir().join(format!("qcar-resume-{}", std::process::id()));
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

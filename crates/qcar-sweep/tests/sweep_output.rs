//! Sweep output files: Parquet holds exactly the CSV's rows, with typed columns and
//! nulls for failed cases; resumed files equal uninterrupted ones; mismatched files are
//! refused with what differs.

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::file::reader::FileReader;
use parquet::file::serialized_reader::SerializedFileReader;
use qcar_sweep::output::{self, Format, Writer, UNITS_KEY};
use qcar_sweep::{self as sweep, Plan, RunOptions, SweepFile};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

fn dir(name: &str) -> PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("qcar-output-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn plan(text: &str) -> Plan {
    SweepFile::from_toml(text, "test")
        .expect("parses")
        .to_plan()
        .expect("valid")
}

/// Names, seeds and numbers among the parameters; 12 cases. A `[grid]` table is read
/// in key order: c1, road.class, road.seed (fastest).
const ROUGH: &str = r#"
    metrics = ["aw", "rms_tyre_load", "lift_off"]
    [base]
    duration = 0.5
    [base.road]
    type = "iso8608"
    length = 40.0
    [grid]
    "road.class" = ["A", "D"]
    "road.seed" = [1, 2, 3]
    c1 = [800.0, 1600.0]
"#;

/// A list whose second case diverges: a tyre so stiff that RK4 at 5 ms is unstable.
const DIVERGING: &str = r#"
    metrics = ["aw", "peak_x1"]
    [base]
    duration = 0.5
    [list]
    params = ["kt1", "c1"]
    rows = [[2.0e5, 1000.0], [1.0e10, 1000.0], [3.0e5, 1500.0]]
"#;

/// Write `plan`'s sweep to `path` in `format`, `chunk` cases per chunk; with `stop_after`
/// chunks, cancel there as Ctrl-C would (the chunk computed meanwhile is dropped).
fn write(plan: &Plan, path: &Path, format: Format, chunk: usize, stop_after: Option<usize>) {
    let (mut w, start) = Writer::create(path, format, plan, true).expect("opens");
    let opts = RunOptions {
        chunk,
        ..RunOptions::default()
    };
    let cancel = opts.cancel.clone();
    let mut chunks = 0;
    sweep::run_rows(plan, start, &opts, |rows, _| {
        w.write(rows)?;
        chunks += 1;
        if Some(chunks) == stop_after {
            cancel.store(true, Ordering::Relaxed);
        }
        Ok(())
    })
    .expect("runs");
    w.finish().expect("closes");
}

/// The file read back: header, then each row's cells as `Debug` text (variant and value).
fn cells(path: &Path, format: Format) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    output::read_rows(path, format, |header, row| {
        if out.is_empty() {
            out.push(header.to_vec());
        }
        out.push(row.iter().map(|c| format!("{c:?}")).collect());
        Ok(())
    })
    .expect("reads");
    out
}

/// The file read back and written as CSV text.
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

/// No temporary file is left in `d`, nor a lock file (writers remove theirs when
/// dropped).
fn no_temporary_files(d: &Path) {
    let left: Vec<_> = std::fs::read_dir(d)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp") || n.ends_with(".lock"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn parquet_holds_the_csv_rows_with_typed_columns_one_row_group_per_chunk() {
    let d = dir("typed");
    let plan = plan(ROUGH);
    let (csv, pq) = (d.join("s.csv"), d.join("s.parquet"));
    write(&plan, &csv, Format::Csv, 5, None);
    write(&plan, &pq, Format::Parquet, 5, None);
    no_temporary_files(&d);
    let text = std::fs::read_to_string(&csv).expect("csv");
    assert_eq!(text.lines().count(), 13);
    assert_eq!(as_csv(&pq, Format::Parquet), text);
    // The CSV writer's text is the runner's own CSV.
    let mut direct = plan.header();
    sweep::run(&plan, 0, &Default::default(), |r, _| {
        direct.push_str(r);
        Ok(())
    })
    .expect("runs");
    assert_eq!(direct, text);

    let reader =
        SerializedFileReader::new(std::fs::File::open(&pq).expect("open")).expect("parquet");
    let meta = reader.metadata();
    assert_eq!(meta.num_row_groups(), 3, "12 cases in chunks of 5");
    assert_eq!(
        (0..3)
            .map(|g| meta.row_group(g).num_rows())
            .collect::<Vec<_>>(),
        [5, 5, 2]
    );
    let schema = meta.file_metadata().schema_descr();
    let types: Vec<(String, Physical, Option<LogicalType>, Repetition)> = schema
        .columns()
        .iter()
        .map(|c| {
            (
                c.name().to_string(),
                c.physical_type(),
                c.logical_type_ref().cloned(),
                c.self_type().get_basic_info().repetition(),
            )
        })
        .collect();
    let (req, opt) = (Repetition::REQUIRED, Repetition::OPTIONAL);
    let text_type = Some(LogicalType::String);
    assert_eq!(
        types,
        [
            ("case".into(), Physical::INT64, None, req),
            ("c1".into(), Physical::DOUBLE, None, req),
            (
                "road.class".into(),
                Physical::BYTE_ARRAY,
                text_type.clone(),
                req
            ),
            ("road.seed".into(), Physical::INT64, None, req),
            ("aw".into(), Physical::DOUBLE, None, opt),
            ("rms_tyre_load".into(), Physical::DOUBLE, None, opt),
            ("lift_off".into(), Physical::DOUBLE, None, opt),
            ("status".into(), Physical::BYTE_ARRAY, text_type, req),
        ]
    );
    let kv = meta.file_metadata().key_value_metadata().expect("metadata");
    let units = kv
        .iter()
        .find(|k| k.key == UNITS_KEY)
        .and_then(|k| k.value.as_deref())
        .expect("units");
    let units: serde_json::Value = serde_json::from_str(units).expect("json");
    assert_eq!(units["c1"], "N s/m");
    assert_eq!(units["aw"], "m/s^2");
    assert_eq!(units["rms_tyre_load"], "N");
    let rows = cells(&pq, Format::Parquet);
    assert_eq!(
        rows[1][..4],
        ["Int(0)", "Num(800.0)", "Text(\"A\")", "Int(1)"]
    );
    assert_eq!(
        rows[12][..4],
        ["Int(11)", "Num(1600.0)", "Text(\"D\")", "Int(3)"]
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Which columns of the first row group have a dictionary page.
fn dictionary_columns(path: &Path) -> Vec<(String, bool)> {
    let reader =
        SerializedFileReader::new(std::fs::File::open(path).expect("open")).expect("parquet");
    let group = reader.metadata().row_group(0).clone();
    group
        .columns()
        .iter()
        .map(|c| {
            (
                c.column_path().string(),
                c.dictionary_page_offset().is_some(),
            )
        })
        .collect()
}

#[test]
fn temporaries_that_killed_writers_left_are_removed_by_the_next() {
    let d = dir("stale");
    let plan = plan(ROUGH);
    for name in ["s.csv", "s.parquet"] {
        // A process id above the kernel's largest is never running.
        let stale = d.join(format!(".{name}.qcar-4194305.tmp"));
        std::fs::write(&stale, "left by a killed sweep").unwrap();
        let format = if name.ends_with(".csv") {
            Format::Csv
        } else {
            Format::Parquet
        };
        write(&plan, &d.join(name), format, 5, None);
        assert!(!stale.exists(), "{name}");
    }
    no_temporary_files(&d);
}

#[test]
fn parquet_dictionaries_only_for_columns_whose_values_repeat() {
    let d = dir("dictionary");
    // A grid: names, seeds and the grid's numbers repeat; case numbers and metrics do not.
    let pq = d.join("grid.parquet");
    write(&plan(ROUGH), &pq, Format::Parquet, 12, None);
    let expect = |names: &[(&str, bool)]| -> Vec<(String, bool)> {
        names.iter().map(|(n, b)| (n.to_string(), *b)).collect()
    };
    assert_eq!(
        dictionary_columns(&pq),
        expect(&[
            ("case", false),
            ("c1", true),
            ("road.class", true),
            ("road.seed", true),
            ("aw", false),
            ("rms_tyre_load", false),
            ("lift_off", false),
            ("status", true),
        ])
    );
    // A sample: its numbers are all distinct.
    let sampled = plan(
        r#"
        metrics = ["peak_x1"]
        [base]
        duration = 0.5
        [sample]
        method = "lhs"
        n = 40
        ranges = { c1 = [500.0, 3000.0] }
    "#,
    );
    let pq = d.join("sample.parquet");
    write(&sampled, &pq, Format::Parquet, 40, None);
    assert_eq!(
        dictionary_columns(&pq),
        expect(&[
            ("case", false),
            ("c1", false),
            ("peak_x1", false),
            ("status", true),
        ])
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_diverged_case_has_null_metrics_in_parquet_and_empty_fields_in_csv() {
    let d = dir("null");
    let plan = plan(DIVERGING);
    let (csv, pq) = (d.join("s.csv"), d.join("s.parquet"));
    write(&plan, &csv, Format::Csv, 2, None);
    write(&plan, &pq, Format::Parquet, 2, None);
    let text = std::fs::read_to_string(&csv).expect("csv");
    assert_eq!(as_csv(&pq, Format::Parquet), text);
    let rows = cells(&pq, Format::Parquet);
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[2][3..5], ["Null", "Null"], "{:?}", rows[2]);
    assert!(
        rows[2][5].starts_with("Text(\"diverged at t = "),
        "{:?}",
        rows[2]
    );
    assert!(rows[1][3].starts_with("Num(") && rows[3][3].starts_with("Num("));
    assert_eq!(rows[3][5], "Text(\"ok\")");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_resumed_parquet_file_equals_the_uninterrupted_one() {
    let d = dir("resume");
    let plan = plan(ROUGH);
    let full = d.join("full.parquet");
    write(&plan, &full, Format::Parquet, 4, None);
    let part = d.join("part.parquet");
    write(&plan, &part, Format::Parquet, 4, Some(2));
    // Cancelled after two chunks: a valid file of the first 8 rows.
    let got = cells(&part, Format::Parquet);
    assert_eq!(got.len(), 1 + 8);
    assert_eq!(got[..], cells(&full, Format::Parquet)[..9]);
    // Resumed: the rest appended after the copied rows.
    let (w, start) = Writer::create(&part, Format::Parquet, &plan, true).expect("resumes");
    assert_eq!(start, 8);
    drop(w);
    no_temporary_files(&d);
    write(&plan, &part, Format::Parquet, 4, None);
    assert_eq!(cells(&part, Format::Parquet), cells(&full, Format::Parquet));
    // Resuming a finished file runs nothing and keeps every row.
    write(&plan, &part, Format::Parquet, 4, None);
    assert_eq!(cells(&part, Format::Parquet), cells(&full, Format::Parquet));
    no_temporary_files(&d);
    let _ = std::fs::remove_dir_all(&d);
}

fn resume_error(path: &Path, plan: &Plan) -> String {
    match Writer::create(path, Format::Parquet, plan, true) {
        Err(qcar::Error::NotResumable { path: p, differs }) => {
            assert_eq!(p, path);
            differs
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn resume_refuses_a_file_of_another_sweep_saying_what_differs() {
    let d = dir("mismatch");
    let a = plan(ROUGH);
    let path = d.join("a.parquet");
    write(&a, &path, Format::Parquet, 4, Some(1));

    let other_metrics = plan(&ROUGH.replace("\"lift_off\"", "\"vdv\""));
    let why = resume_error(&path, &other_metrics);
    assert!(
        why.contains("column 7 is `vdv` (optional DOUBLE) in the sweep, `lift_off` (optional DOUBLE) in the file"),
        "{why}"
    );
    let fewer = plan(&ROUGH.replace("c1 = [800.0, 1600.0]", ""));
    let why = resume_error(&path, &fewer);
    assert!(why.contains("the sweep has 7 columns"), "{why}");
    assert!(
        why.contains("the file 8 (case, c1, road.class, road.seed,"),
        "{why}"
    );

    // Same names, another type: `road.seed` written as DOUBLE.
    let typed = d.join("typed.parquet");
    write_seed_as_double(&typed);
    let seeds = plan(
        r#"
        metrics = ["aw"]
        [base.road]
        type = "iso8608"
        [grid]
        "road.seed" = [1, 2]
        "#,
    );
    let why = resume_error(&typed, &seeds);
    assert!(
        why.contains(
            "column 2 is `road.seed` (INT64) in the sweep, `road.seed` (DOUBLE) in the file"
        ),
        "{why}"
    );

    // Not Parquet at all.
    let csv = d.join("c.parquet");
    std::fs::write(&csv, "case,c1,aw,status\n0,1,2,ok\n").expect("write");
    let why = resume_error(&csv, &a);
    assert!(why.contains("not a readable Parquet file"), "{why}");
    // Nothing was changed or left behind.
    assert_eq!(cells(&path, Format::Parquet).len(), 5);
    no_temporary_files(&d);
    let _ = std::fs::remove_dir_all(&d);
}

/// A file with a sweep's column names but `road.seed` as DOUBLE, written directly with
/// the parquet crate.
fn write_seed_as_double(path: &Path) {
    use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
    use parquet::schema::parser::parse_message_type;
    let schema = parse_message_type(
        "message sweep { required int64 case; required double road.seed; \
         optional double aw; required binary status (UTF8); }",
    )
    .expect("schema");
    let file = std::fs::File::create(path).expect("create");
    let mut w =
        parquet::file::writer::SerializedFileWriter::new(file, schema.into(), Default::default())
            .expect("writer");
    let mut g = w.next_row_group().expect("group");
    let mut c = g.next_column().expect("ok").expect("case");
    c.typed::<Int64Type>()
        .write_batch(&[0], None, None)
        .expect("w");
    c.close().expect("close");
    let mut c = g.next_column().expect("ok").expect("seed");
    c.typed::<DoubleType>()
        .write_batch(&[1.0], None, None)
        .expect("w");
    c.close().expect("close");
    let mut c = g.next_column().expect("ok").expect("aw");
    c.typed::<DoubleType>()
        .write_batch(&[0.5], Some(&[1]), None)
        .expect("w");
    c.close().expect("close");
    let mut c = g.next_column().expect("ok").expect("status");
    c.typed::<ByteArrayType>()
        .write_batch(&[ByteArray::from("ok")], None, None)
        .expect("w");
    c.close().expect("close");
    g.close().expect("close");
    w.close().expect("close");
}

#[test]
fn the_format_follows_the_extension_and_unknown_extensions_stay_csv() {
    for (p, f) in [
        ("a.parquet", Format::Parquet),
        ("a.PARQUET", Format::Parquet),
        ("a.csv", Format::Csv),
        ("a.txt", Format::Csv),
        ("a", Format::Csv),
    ] {
        assert_eq!(Format::of_path(Path::new(p)), f, "{p}");
    }
    assert_eq!(Format::from_name("parquet"), Some(Format::Parquet));
    assert_eq!(Format::from_name("xlsx"), None);
}

/// A sampled design over a sine road; 12 cases.
const SAMPLED: &str = r#"
    metrics = ["aw", "rms_tyre_load"]
    [base]
    duration = 0.3
    [base.road]
    type = "sine"
    amplitude = 0.02
    [sample]
    n = 12
    seed = 3
    ranges = { c1 = [500.0, 3000.0], k1 = [1.0e4, 4.0e4] }
"#;

/// Resuming `path` (in `format`) with `plan` is refused, and the file, its plan record
/// and its folder are left as they were; returns the reason.
fn refused(path: &Path, format: Format, plan: &Plan) -> String {
    let record = output::plan_path(path);
    let before = (std::fs::read(path).ok(), std::fs::read(&record).ok());
    let why = match Writer::create(path, format, plan, true) {
        Err(qcar::Error::NotResumable { path: p, differs }) => {
            assert_eq!(p, path);
            differs
        }
        other => panic!("{other:?}"),
    };
    let after = (std::fs::read(path).ok(), std::fs::read(&record).ok());
    assert!(before == after, "{} left as it was", path.display());
    no_temporary_files(path.parent().expect("in a folder"));
    why
}

/// Both formats, interrupted after the first chunk of 4 cases.
fn interrupted(d: &Path, plan: &Plan) -> [(PathBuf, Format); 2] {
    let files = [
        (d.join("s.csv"), Format::Csv),
        (d.join("s.parquet"), Format::Parquet),
    ];
    for (p, f) in &files {
        let _ = std::fs::remove_file(p);
        write(plan, p, *f, 4, Some(1));
        assert_eq!(cells(p, *f).len(), 1 + 4);
    }
    files
}

#[test]
fn resume_refuses_another_seed_naming_the_case_the_parameter_and_both_values() {
    let d = dir("seed");
    let a = plan(SAMPLED);
    let b = plan(&SAMPLED.replace("seed = 3", "seed = 4"));
    let mut values = Vec::new();
    a.design.case(0, &mut values);
    let ours = values[0];
    b.design.case(0, &mut values);
    let theirs = values[0];
    for (path, format) in interrupted(&d, &a) {
        let why = refused(&path, format, &b);
        assert!(
            why.contains(&format!(
                "case 0 has c1 = {ours} in the file, {theirs} in this sweep: the design differs"
            )),
            "{format:?}: {why}"
        );
        assert!(
            why.ends_with(
                "its plan record too: `design.sample.seed` is 3 in the file, 4 in this sweep"
            ),
            "{format:?}: {why}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn resume_refuses_a_changed_grid_value_at_the_first_row_it_changes() {
    let d = dir("grid");
    let a = plan(ROUGH);
    let changes = [
        // c1 is the slowest axis: its first value shows in rows 0..6.
        (
            ROUGH.replace("c1 = [800.0, 1600.0]", "c1 = [850.0, 1600.0]"),
            "case 0 has c1 = 800 in the file, 850 in this sweep",
        ),
        // Another seed of the road, in the fastest axis: case 1 is the first to differ.
        (
            ROUGH.replace("\"road.seed\" = [1, 2, 3]", "\"road.seed\" = [1, 5, 3]"),
            "case 1 has road.seed = 2 in the file, 5 in this sweep",
        ),
        // A value of no case written yet: the rows agree, the fingerprint does not.
        (
            ROUGH.replace("c1 = [800.0, 1600.0]", "c1 = [800.0, 1700.0]"),
            "the file was written by a different sweep: `design.grid.values_fnv1a64`",
        ),
    ];
    refused_each(&d, &a, &changes);
}

/// Each `(sweep file, reason)`: a file of `a` interrupted in `d`, in both formats, is
/// refused by that sweep for that reason.
fn refused_each(d: &Path, a: &Plan, changes: &[(String, &str)]) {
    for (text, what) in changes {
        let b = plan(text);
        for (path, format) in interrupted(d, a) {
            let why = refused(&path, format, &b);
            assert!(why.contains(what), "{format:?}: {why}");
        }
    }
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn resume_refuses_a_changed_base_that_no_row_shows() {
    let d = dir("base");
    let a = plan(SAMPLED);
    let changes = [
        (
            SAMPLED.replace("amplitude = 0.02", "amplitude = 0.03"),
            "the file was written by a different sweep: `road.amplitude` is 0.02 in the file, 0.03 in this sweep",
        ),
        (
            SAMPLED.replace("duration = 0.3", "duration = 0.4"),
            "the file was written by a different sweep: `duration` is 0.3 in the file, 0.4 in this sweep",
        ),
        (
            SAMPLED.replace("[base.road]", "[base.vehicle]\nms = 300.0\n[base.road]"),
            "the file was written by a different sweep: `vehicle.ms` is ",
        ),
        (
            SAMPLED.replace("[base.road]", "[base.solver]\nstep = 0.0025\n[base.road]"),
            "the file was written by a different sweep: `solver.step` is 0.005 in the file, 0.0025 in this sweep",
        ),
        (
            SAMPLED.replace(
                "[base.road]",
                "[base.vehicle]\nmodel = \"nonlinear\"\n[base.road]",
            ),
            "the file was written by a different sweep: `vehicle.form` is absent in the file, \"literal\" in this sweep",
        ),
    ];
    refused_each(&d, &a, &changes);
}

#[test]
fn an_unchanged_resume_gives_the_uninterrupted_file_in_both_formats() {
    let d = dir("same");
    let a = plan(SAMPLED);
    // Another description of the same sweep: the base car's preset value set explicitly.
    let k = a.car.ms;
    let same = plan(&SAMPLED.replace(
        "[base.road]",
        &format!("[base.vehicle]\nms = {k:?}\n[base.road]"),
    ));
    assert_eq!(a.fingerprint(), same.fingerprint());
    for (path, format) in interrupted(&d, &a) {
        let full = d.join(format!("full.{}", format.name()));
        write(&a, &full, format, 4, None);
        let (_, start) = Writer::create(&path, format, &same, true).expect("resumes");
        assert_eq!(start, 4);
        no_temporary_files(&d);
        write(&same, &path, format, 4, None);
        assert_eq!(cells(&path, format), cells(&full, format));
        if format == Format::Csv {
            assert_eq!(std::fs::read(&path).ok(), std::fs::read(&full).ok());
            assert_eq!(
                std::fs::read(output::plan_path(&path)).ok(),
                std::fs::read(output::plan_path(&full)).ok()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_plan_record_is_stored_with_the_rows_and_required_to_resume() {
    let d = dir("record");
    let a = plan(SAMPLED);
    let [(csv, _), (pq, _)] = interrupted(&d, &a);
    let record = a.fingerprint().record();
    assert_eq!(
        std::fs::read_to_string(output::plan_path(&csv)).expect("record"),
        record.clone() + "\n"
    );
    assert_eq!(output::plan_path(&csv), d.join("s.csv.plan"));
    let reader = SerializedFileReader::new(std::fs::File::open(&pq).expect("open")).expect("pq");
    let kv = reader
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .expect("metadata")
        .iter()
        .find(|e| e.key == output::PLAN_KEY)
        .and_then(|e| e.value.clone());
    assert_eq!(kv, Some(record));
    // Without its record a CSV file is refused: its base cannot be checked.
    std::fs::remove_file(output::plan_path(&csv)).expect("remove");
    let why = refused(&csv, Format::Csv, &a);
    assert!(why.contains("s.csv.plan is missing"), "{why}");
    // An unreadable record is refused too.
    std::fs::write(output::plan_path(&csv), "not json").expect("write");
    let why = refused(&csv, Format::Csv, &a);
    assert!(
        why.contains("its plan record is not readable JSON"),
        "{why}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_measured_profile_is_known_by_its_points_not_its_file_name() {
    let d = dir("profile");
    let points = "distance,elevation\n0,0\n5,0.01\n10,-0.02\n20,0.0\n";
    let (p1, p2, p3) = (d.join("a.csv"), d.join("b.csv"), d.join("c.csv"));
    std::fs::write(&p1, points).expect("write");
    std::fs::write(&p2, points).expect("write");
    std::fs::write(&p3, points.replace("0.01", "0.015")).expect("write");
    let with = |p: &Path| {
        plan(&format!(
            "metrics = [\"aw\"]\n[base]\nduration = 0.2\n[base.road]\ntype = \"profile\"\nfile = {:?}\n[grid]\nc1 = [800.0, 1600.0]\n",
            p.display().to_string()
        ))
    };
    assert_eq!(with(&p1).fingerprint(), with(&p2).fingerprint());
    let why = with(&p1)
        .fingerprint()
        .check(&with(&p3).fingerprint().record())
        .expect_err("other points")
        .reason;
    assert!(why.contains("`road.points_fnv1a64`"), "{why}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `push_number`'s text for `v`.
fn number(v: f64) -> String {
    let mut s = String::new();
    output::push_number(&mut s, v);
    s
}

#[test]
fn numbers_are_written_as_the_standard_library_lays_them_out() {
    let cases = [
        (1.0, "1"),
        (-2.5, "-2.5"),
        (0.1, "0.1"),
        (1e-7, "0.0000001"),
        (-1.25e-9, "-0.00000000125"),
        (123456789.0, "123456789"),
        (1e16, "10000000000000000"),
        (1.5e22, "15000000000000000000000"),
        (13709.245448369395, "13709.245448369395"),
        (0.0, "0"),
        (-0.0, "-0"),
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (f64::NEG_INFINITY, "-inf"),
    ];
    for (v, text) in cases {
        assert_eq!(number(v), text, "{v:?}");
        assert_eq!(number(v), format!("{v}"), "{v:?}");
    }
    // Either side of where zmij starts and stops writing an exponent, and of where
    // `push_number` stops looking for one.
    for v in [
        1e-5f64,
        1e-4,
        1e15,
        1e16,
        9_999_999_999_999_998.0,
        0.000_099_999_999_999_999_99,
    ] {
        for v in [v.next_down(), v, v.next_up(), -v] {
            assert_eq!(number(v), format!("{v}"), "{v:?}");
        }
    }
    // The extremes: all their digits, as `{}` writes them.
    for v in [f64::MAX, f64::MIN_POSITIVE, 5e-324, -1.7e300] {
        assert_eq!(number(v), format!("{v}"), "{v:?}");
    }
    // A tie in the seventeenth digit (the value is ...025.625 exactly): rounded to even,
    // where `{}` rounds up; both read back as the same value.
    let tie = 226_985_133_835_025.62;
    assert_eq!(tie, 226_985_133_835_025.0 + 0.625, "exactly halfway");
    assert_eq!(number(tie), "226985133835025.62");
    assert_eq!(format!("{tie}"), "226985133835025.63");
    assert_eq!("226985133835025.62".parse::<f64>(), Ok(tie));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]

    /// Any finite value: it reads back exactly, with as many characters as `{}` writes and
    /// the same text but for, at a tie, its last digit.
    #[test]
    fn numbers_read_back_exactly_in_the_standard_librarys_layout(bits in proptest::prelude::any::<u64>()) {
        let v = f64::from_bits(bits);
        proptest::prop_assume!(v.is_finite());
        let (ours, std) = (number(v), format!("{v}"));
        proptest::prop_assert_eq!(ours.parse::<f64>().map(f64::to_bits), Ok(bits));
        proptest::prop_assert_eq!(ours.len(), std.len());
        proptest::prop_assert_eq!(&ours[..ours.len() - 1], &std[..std.len() - 1]);
    }

    /// Values of the size sweep metrics and parameters have (the plain layout of zmij's
    /// output, without an exponent): they read back exactly, and have `{}`'s text but, at
    /// a tie, for the last digit.
    #[test]
    fn ordinary_numbers_have_the_standard_text(m in 1.0f64..10.0, e in -7i32..18) {
        let v = m * 10f64.powi(e);
        let (ours, std) = (number(v), format!("{v}"));
        proptest::prop_assert_eq!(ours.parse::<f64>(), Ok(v));
        proptest::prop_assert_eq!(ours.len(), std.len());
        proptest::prop_assert_eq!(&ours[..ours.len() - 1], &std[..std.len() - 1]);
    }
}

#[test]
fn resume_compares_numbers_by_value_not_by_their_digits() {
    let d = dir("digits");
    let a = plan(ROUGH);
    let [(csv, _), _] = interrupted(&d, &a);
    // The first row's c1 (800) written another way, as another program might.
    let text = std::fs::read_to_string(&csv).expect("reads");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    assert!(lines[1].starts_with("0,800,"), "{}", lines[1]);
    lines[1] = lines[1].replacen("0,800,", "0,8e2,", 1);
    std::fs::write(&csv, lines.join("\n") + "\n").expect("writes");
    let (_, start) = Writer::create(&csv, Format::Csv, &a, true).expect("resumes");
    assert_eq!(start, 4);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_failing_sink_stops_the_run_with_its_error_and_progress_counts_the_rows_handed_over() {
    let a = plan(ROUGH);
    let opts = RunOptions {
        chunk: 4,
        ..RunOptions::default()
    };
    let mut seen = Vec::new();
    let err = sweep::run_rows(&a, 0, &opts, |rows, p| {
        seen.push((rows.first(), rows.len(), p.done, p.total, p.cancelled));
        if seen.len() == 2 {
            return Err(qcar::error::invalid("sink", "full", "room"));
        }
        Ok(())
    })
    .expect_err("the sink's error");
    assert!(err.to_string().contains("sink"), "{err}");
    // Called for chunks 0 and 1 only, in order, each with the progress it brings.
    assert_eq!(seen, [(0, 4, 4, 12, false), (4, 4, 8, 12, false)]);

    // Run to the end on one worker thread: every row, in case order, as on many.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mut one = String::new();
    let p = pool
        .install(|| {
            sweep::run(&a, 0, &opts, |text, _| {
                one.push_str(text);
                Ok(())
            })
        })
        .expect("runs");
    assert_eq!((p.done, p.total, p.cancelled), (12, 12, false));
    let mut many = String::new();
    sweep::run(&a, 0, &opts, |text, _| {
        many.push_str(text);
        Ok(())
    })
    .expect("runs");
    assert_eq!(one, many);
    let ids: Vec<&str> = one
        .lines()
        .map(|l| l.split(',').next().unwrap_or(""))
        .collect();
    let want: Vec<String> = (0..12).map(|i| i.to_string()).collect();
    assert_eq!(ids, want);

    // Cancelled before the start: nothing is handed over, and the run says so.
    let cancelled = RunOptions::default();
    cancelled.cancel.store(true, Ordering::Relaxed);
    let p = sweep::run_rows(&a, 0, &cancelled, |_, _| panic!("no rows")).expect("runs");
    assert_eq!((p.done, p.cancelled), (0, true));
}

/// One chunk of `plan`'s rows, cases `0..n`.
fn first_rows(plan: &Plan, n: usize) -> qcar_sweep::Rows {
    let mut out = None;
    let opts = RunOptions {
        chunk: n,
        ..RunOptions::default()
    };
    let cancel = opts.cancel.clone();
    sweep::run_rows(plan, 0, &opts, |rows, _| {
        out.get_or_insert_with(|| rows.clone());
        cancel.store(true, Ordering::Relaxed);
        Ok(())
    })
    .expect("runs");
    out.expect("a chunk")
}

#[test]
fn a_second_writer_of_an_output_is_refused_at_once_naming_it() {
    let d = dir("lock");
    let a = plan(SAMPLED);
    for (name, format) in [("s.csv", Format::Csv), ("s.parquet", Format::Parquet)] {
        let path = d.join(name);
        let (first, _) = Writer::create(&path, format, &a, false).expect("opens");
        for resume in [false, true] {
            match Writer::create(&path, format, &a, resume) {
                Err(qcar::Error::InUse { path: p, pid }) => {
                    assert_eq!(p, path);
                    assert_eq!(pid, Some(std::process::id()));
                }
                other => panic!("{name}: {other:?}"),
            }
        }
        first.finish().expect("closes");
        // Released with the writer.
        let (again, _) = Writer::create(&path, format, &a, true).expect("free again");
        again.finish().expect("closes");
    }
    // A CSV's plan record is locked with it: a sweep writing its rows to that record is
    // refused too.
    let csv = d.join("s.csv");
    let (first, _) = Writer::create(&csv, Format::Csv, &a, false).expect("opens");
    let record = output::plan_path(&csv);
    assert!(matches!(
        Writer::create(&record, Format::Csv, &a, false),
        Err(qcar::Error::InUse { .. })
    ));
    drop(first);
    no_temporary_files(&d);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_fresh_csv_replaces_the_previous_file_only_when_it_closes() {
    let d = dir("fresh");
    let a = plan(SAMPLED);
    let path = d.join("s.csv");
    std::fs::write(&path, "the previous result\n").expect("write");
    std::fs::write(output::plan_path(&path), "its record\n").expect("write");
    let rows = first_rows(&a, 7);
    let (mut w, start) = Writer::create(&path, Format::Csv, &a, false).expect("opens");
    assert_eq!(start, 0);
    w.write(&rows).expect("writes");
    // Until it is closed the previous file and its record are there, whole.
    assert_eq!(
        std::fs::read_to_string(&path).expect("read"),
        "the previous result\n"
    );
    assert_eq!(
        std::fs::read_to_string(output::plan_path(&path)).expect("read"),
        "its record\n"
    );
    // Dropped without closing (a failure on the way): still the previous file.
    drop(w);
    assert_eq!(
        std::fs::read_to_string(&path).expect("read"),
        "the previous result\n"
    );
    no_temporary_files(&d);
    // Closed (at the end, or on Ctrl-C): the new rows and record, which resume.
    let (mut w, _) = Writer::create(&path, Format::Csv, &a, false).expect("opens");
    w.write(&rows).expect("writes");
    w.finish().expect("closes");
    let text = std::fs::read_to_string(&path).expect("read");
    assert_eq!(text.lines().count(), 8);
    assert_eq!(
        std::fs::read_to_string(output::plan_path(&path)).expect("read"),
        a.fingerprint().record() + "\n"
    );
    let (w, start) = Writer::create(&path, Format::Csv, &a, true).expect("resumes");
    assert_eq!(start, 7);
    w.finish().expect("closes");
    no_temporary_files(&d);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_plan_record_that_cannot_be_written_leaves_the_previous_file_untouched() {
    let d = dir("full");
    let a = plan(SAMPLED);
    let path = d.join("s.csv");
    std::fs::write(&path, "the previous result\n").expect("write");
    // The record's writes fail as on a full disk.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/full", output::plan_path(&path)).expect("link");
        let e = Writer::create(&path, Format::Csv, &a, false).expect_err("no space");
        assert!(
            matches!(&e, qcar::Error::Io { source, .. } if source.raw_os_error() == Some(28)),
            "{e:?}"
        );
        assert_eq!(
            std::fs::read_to_string(&path).expect("read"),
            "the previous result\n"
        );
        no_temporary_files(&d);
        std::fs::remove_file(output::plan_path(&path)).expect("unlink");
    }
    // A folder in the record's place: refused, the rows' file untouched as well.
    std::fs::create_dir(output::plan_path(&path)).expect("dir");
    assert!(Writer::create(&path, Format::Csv, &a, false).is_err());
    assert_eq!(
        std::fs::read_to_string(&path).expect("read"),
        "the previous result\n"
    );
    no_temporary_files(&d);
    let _ = std::fs::remove_dir_all(&d);
}

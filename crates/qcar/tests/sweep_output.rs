//! Sweep output files: Parquet holds exactly the CSV's rows, with typed columns and
//! nulls for failed cases; resumed files equal uninterrupted ones; mismatched files are
//! refused with what differs.

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::file::reader::FileReader;
use parquet::file::serialized_reader::SerializedFileReader;
use qcar::sweep::output::{self, Format, Writer, UNITS_KEY};
use qcar::sweep::{self, Plan, RunOptions, SweepFile};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qcar-output-{name}-{}", std::process::id()));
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
/// chunks, cancel there as Ctrl-C would.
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

fn no_temporary_files(d: &Path) {
    let left: Vec<_> = std::fs::read_dir(d)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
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
        Err(qcar::Error::Invalid {
            field,
            value,
            allowed,
        }) => {
            assert_eq!(field, "--resume");
            assert_eq!(value, path.display().to_string());
            allowed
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

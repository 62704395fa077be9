//! Parquet output, through the `parquet` crate's low-level column writers (no Arrow).
//!
//! Schema: `case` INT64, each parameter as its values are (numbers DOUBLE, seeds INT64,
//! names BYTE_ARRAY UTF8), each metric an optional DOUBLE (null when the case
//! diverged), `status` BYTE_ARRAY UTF8; the column names are the CSV header's. The units
//! of the vehicle parameters and metrics are in the file's key-value metadata under
//! [`UNITS_KEY`], as a JSON object from column name to unit, and the plan's record
//! ([`Fingerprint::record`](crate::Fingerprint::record)) under [`PLAN_KEY`]. Pages are Snappy-compressed
//! (a pure-Rust codec).
//!
//! Every chunk of cases becomes one row group, so memory is bounded by a few chunks. The rows
//! go to a temporary file beside the target, `.NAME.qcar-PID.tmp` (one a killed run
//! left is removed by the next); [`ParquetWriter::finish`]
//! writes the footer and renames it onto the target, which therefore always holds a
//! whole file: the previous one until the rename, then the new one. Resuming copies the
//! target's row groups into the new temporary file one at a time, then appends.

use super::lock::Lock;
use super::resume::{not_resumable, Expected};
use super::rows::{Cell, Outcome, Rows};
use crate::design::Design;
use crate::param::Param;
use crate::plan::Plan;
use crate::road::Domain;
use crate::value::Value;
use parquet::basic::{Compression, ConvertedType, LogicalType, Repetition, Type as Physical};
use parquet::column::reader::ColumnReader;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, RowGroupReader};
use parquet::file::serialized_reader::SerializedFileReader;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::{ColumnDescriptor, Type};
use qcar::error::Error;
use qcar_batch::Metric;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Key of the key-value metadata entry holding the columns' units (a JSON object from
/// column name to unit; road fields and `case`/`status` have none).
pub const UNITS_KEY: &str = "qcar.units";

/// Key of the key-value metadata entry holding the record of the plan that wrote the
/// file, checked when a sweep resumes the file.
pub const PLAN_KEY: &str = "qcar.plan";

/// A column's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// Required INT64.
    Int,
    /// Required DOUBLE.
    Num,
    /// Required BYTE_ARRAY, UTF8.
    Text,
    /// Optional DOUBLE.
    OptNum,
}

impl Kind {
    fn describe(self) -> &'static str {
        match self {
            Kind::Int => "INT64",
            Kind::Num => "DOUBLE",
            Kind::Text => "UTF8 text",
            Kind::OptNum => "optional DOUBLE",
        }
    }

    /// The kind of a column read from a file, if it is one of ours.
    fn of(d: &ColumnDescriptor) -> Option<Kind> {
        let utf8 = matches!(d.logical_type_ref(), Some(LogicalType::String))
            || d.converted_type() == ConvertedType::UTF8;
        if d.max_rep_level() != 0 || d.path().parts().len() != 1 {
            return None;
        }
        match (d.physical_type(), d.max_def_level(), utf8) {
            (Physical::INT64, 0, _) => Some(Kind::Int),
            (Physical::DOUBLE, 0, _) => Some(Kind::Num),
            (Physical::DOUBLE, 1, _) => Some(Kind::OptNum),
            (Physical::BYTE_ARRAY, 0, true) => Some(Kind::Text),
            _ => None,
        }
    }
}

/// Describe a file's column for an error message.
fn describe(d: &ColumnDescriptor) -> String {
    match Kind::of(d) {
        Some(k) => format!("`{}` ({})", d.path().string(), k.describe()),
        None => format!(
            "`{}` ({}{}, {} levels)",
            d.path().string(),
            d.physical_type(),
            d.logical_type_ref()
                .map(|l| format!(" {l:?}"))
                .unwrap_or_default(),
            d.max_def_level()
        ),
    }
}

/// The columns of `plan`'s output: names and kinds.
fn schema_of(plan: &Plan) -> Vec<(String, Kind)> {
    let mut cols = vec![("case".to_string(), Kind::Int)];
    for p in plan.design.params() {
        let kind = match p.domain() {
            Domain::Number => Kind::Num,
            Domain::Integer => Kind::Int,
            _ => Kind::Text,
        };
        cols.push((p.name(), kind));
    }
    cols.extend(
        plan.metrics
            .iter()
            .map(|m| (m.name().to_string(), Kind::OptNum)),
    );
    cols.push(("status".into(), Kind::Text));
    cols
}

/// Whether a column's values repeat enough for dictionary encoding to pay: names, whole
/// numbers (seeds) and a grid's or list's parameter values do. The case numbers, a
/// sample's parameter values and the metrics hardly ever repeat, so a dictionary would
/// only cost (hashing every value: about a tenth of a one-core linear sweep's time) and
/// grow the file.
fn dictionary_pays(kind: Kind, name: &str, design: &Design) -> bool {
    match kind {
        Kind::Text => true,
        Kind::Int => name != "case",
        Kind::Num => !matches!(design, Design::Sample { .. }),
        Kind::OptNum => false,
    }
}

fn parquet_type(columns: &[(String, Kind)]) -> Result<Type, ParquetError> {
    let fields = columns
        .iter()
        .map(|(name, kind)| {
            let (physical, repetition) = match kind {
                Kind::Int => (Physical::INT64, Repetition::REQUIRED),
                Kind::Num => (Physical::DOUBLE, Repetition::REQUIRED),
                Kind::Text => (Physical::BYTE_ARRAY, Repetition::REQUIRED),
                Kind::OptNum => (Physical::DOUBLE, Repetition::OPTIONAL),
            };
            let logical = (*kind == Kind::Text).then_some(LogicalType::String);
            Type::primitive_type_builder(name, physical)
                .with_repetition(repetition)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Type::group_type_builder("sweep")
        .with_fields(fields)
        .build()
}

/// The units of the columns that have one, as JSON.
fn units(plan: &Plan) -> String {
    let mut map = serde_json::Map::new();
    for p in plan.design.params() {
        match p {
            Param::Car(n) => {
                if let Some(q) = qcar::model::PARAMETERS.iter().find(|q| q.name == *n) {
                    map.insert(p.name(), q.unit.into());
                }
            }
            Param::Element(f) if !f.field.1.is_empty() => {
                map.insert(p.name(), f.field.1.into());
            }
            _ => {}
        }
    }
    for m in &plan.metrics {
        map.insert(m.name().into(), m.unit().into());
    }
    serde_json::Value::Object(map).to_string()
}

/// One row group's columns, in schema order.
#[derive(Debug)]
enum Data {
    Int(Vec<i64>),
    Num(Vec<f64>),
    Text(Vec<ByteArray>),
    /// Non-null values and one definition level per row (1 present, 0 null).
    OptNum(Vec<f64>, Vec<i16>),
}

/// An open Parquet output file (see the module docs).
pub struct ParquetWriter {
    writer: Option<SerializedFileWriter<BufWriter<File>>>,
    tmp: PathBuf,
    path: PathBuf,
    kinds: Vec<Kind>,
    metrics: Vec<Metric>,
    /// Held until the writer is dropped (see [`Lock`]).
    _lock: Lock,
}

impl std::fmt::Debug for ParquetWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParquetWriter")
            .field("path", &self.path)
            .field("tmp", &self.tmp)
            .finish_non_exhaustive()
    }
}

/// A Parquet error as an I/O error on `path`.
fn io_error(path: &Path, e: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
    }
}

impl ParquetWriter {
    /// Open a temporary file beside `path` for `plan`'s rows; with `resume` and an
    /// existing `path`, check it is the same sweep's (same columns and types, cases
    /// 0, 1, 2, ...) and copy its rows first. Returns the writer and the first case
    /// still to run. An output another sweep is writing is an [`Error::InUse`].
    pub fn create(path: &Path, plan: &Plan, resume: bool) -> Result<(Self, usize), Error> {
        // The file is written beside the target and renamed onto it, which must not
        // replace a device or a pipe (-o /dev/null).
        if path.exists() && !path.is_file() {
            return Err(qcar::error::invalid(
                "output",
                path.display(),
                "a regular file for Parquet output (it is written beside the target and renamed onto it); use CSV for a device or a pipe",
            ));
        }
        let columns = schema_of(plan);
        let schema = parquet_type(&columns).map_err(|e| io_error(path, e))?;
        let tmp = qcar::io::temporary_path(path);
        // Before the file is read: another sweep may be writing it.
        let lock = Lock::acquire(&[path])?;
        // Under the lock no live writer has one: what is there was left by a killed run.
        qcar::io::remove_stale_temporaries(path);
        let previous = match resume && path.is_file() {
            true => {
                let reader = open_matching(path, &columns)?;
                let record = reader
                    .metadata()
                    .file_metadata()
                    .key_value_metadata()
                    .and_then(|kv| kv.iter().find(|e| e.key == PLAN_KEY))
                    .and_then(|e| e.value.as_deref());
                let missing = format!(
                    "its metadata holds no plan record ({PLAN_KEY}), so its base scenario \
                     cannot be checked"
                );
                let expected = Expected::new(plan, record, &missing);
                Some((reader, expected))
            }
            false => None,
        };
        let mut props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_key_value_metadata(Some(vec![
                KeyValue::new(UNITS_KEY.into(), units(plan)),
                KeyValue::new(PLAN_KEY.into(), plan.fingerprint().record()),
            ]));
        for (name, kind) in &columns {
            if !dictionary_pays(*kind, name, &plan.design) {
                props = props.set_column_dictionary_enabled(name.as_str().into(), false);
            }
        }
        let props = props.build();
        // Missing folders are made, as for every other output.
        if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d).map_err(|source| Error::Io {
                path: d.to_path_buf(),
                source,
            })?;
        }
        let file = File::create(&tmp).map_err(|source| Error::Io {
            path: tmp.clone(),
            source,
        })?;
        let writer = SerializedFileWriter::new(BufWriter::new(file), schema.into(), props.into())
            .map_err(|e| io_error(&tmp, e))?;
        let mut w = Self {
            writer: Some(writer),
            tmp,
            path: path.to_path_buf(),
            kinds: columns.iter().map(|c| c.1).collect(),
            metrics: plan.metrics.clone(),
            _lock: lock,
        };
        let mut start = 0;
        if let Some((reader, mut expected)) = previous {
            for g in 0..reader.num_row_groups() {
                let group = reader.get_row_group(g).map_err(|e| io_error(path, e))?;
                let data = read_group(&*group, &w.kinds).map_err(|e| io_error(path, e))?;
                check_values(path, &data, start, &mut expected)?;
                if let Some(Data::Int(cases)) = data.first() {
                    for (k, &c) in cases.iter().enumerate() {
                        if c != (start + k) as i64 {
                            return Err(not_resumable(
                                path,
                                format_args!(
                                    "its rows are not numbered 0, 1, 2, ...: row {} holds case {c}",
                                    start + k
                                ),
                            ));
                        }
                    }
                    start += cases.len();
                }
                w.write_group(&data)?;
            }
            // Dropping `w` on a refusal removes the temporary file.
            expected.finish(path)?;
        }
        Ok((w, start))
    }

    /// Write `rows` as one row group.
    pub fn write(&mut self, rows: &Rows) -> Result<(), Error> {
        if rows.is_empty() {
            return Ok(());
        }
        let data = self.columns_of(rows)?;
        self.write_group(&data)
    }

    fn columns_of(&self, rows: &Rows) -> Result<Vec<Data>, Error> {
        let n = rows.len();
        let params = self.kinds.len() - self.metrics.len() - 2;
        let mut data = Vec::with_capacity(self.kinds.len());
        data.push(Data::Int(
            (0..n).map(|k| (rows.first() + k) as i64).collect(),
        ));
        for j in 0..params {
            let values = rows.iter().map(|(_, v, _)| v[j]);
            data.push(match self.kinds[1 + j] {
                Kind::Num => Data::Num(
                    values
                        .map(|v| match v {
                            Value::Num(x) => Ok(x),
                            other => Err(other),
                        })
                        .collect::<Result<_, _>>()
                        .map_err(|v| self.mistyped(j, v))?,
                ),
                Kind::Int => Data::Int(
                    values
                        .map(|v| match v {
                            // Seeds are at most i64::MAX (see `Param::integer`).
                            Value::Int(i) => i64::try_from(i).map_err(|_| v),
                            other => Err(other),
                        })
                        .collect::<Result<_, _>>()
                        .map_err(|v| self.mistyped(j, v))?,
                ),
                _ => Data::Text(
                    values
                        .map(|v| match v {
                            Value::Name(s) => Ok(ByteArray::from(s)),
                            other => Err(other),
                        })
                        .collect::<Result<_, _>>()
                        .map_err(|v| self.mistyped(j, v))?,
                ),
            });
        }
        for &m in &self.metrics {
            let mut values = Vec::with_capacity(n);
            let mut defs = Vec::with_capacity(n);
            for (_, _, o) in rows.iter() {
                match o {
                    Outcome::Done(r) => {
                        values.push(r.get(m));
                        defs.push(1);
                    }
                    Outcome::Diverged { .. } => defs.push(0),
                }
            }
            data.push(Data::OptNum(values, defs));
        }
        data.push(Data::Text(
            rows.iter()
                .map(|(_, _, o)| ByteArray::from(o.status().into_owned().into_bytes()))
                .collect(),
        ));
        Ok(data)
    }

    fn mistyped(&self, j: usize, v: Value) -> Error {
        qcar::error::invalid(
            format!("parameter {j} of the sweep"),
            v,
            format!(
                "a value of its column type, {}",
                self.kinds[1 + j].describe()
            ),
        )
    }

    fn write_group(&mut self, data: &[Data]) -> Result<(), Error> {
        let Some(w) = self.writer.as_mut() else {
            return Ok(());
        };
        write_group(w, data).map_err(|e| io_error(&self.tmp, e))?;
        // What the buffer still holds goes out with the next group or the footer.
        super::start_writeback(w.inner().get_ref());
        Ok(())
    }

    /// Write the footer and rename the file onto the target.
    pub fn finish(mut self) -> Result<(), Error> {
        let Some(w) = self.writer.take() else {
            return Ok(());
        };
        let tmp = self.tmp.clone();
        let io = |source| Error::Io {
            path: tmp.clone(),
            source,
        };
        let written = w
            .into_inner()
            .map_err(|e| io_error(&tmp, e))
            .and_then(|b| b.into_inner().map_err(|e| io(e.into_error())))
            .and_then(|f| f.sync_all().map_err(io));
        super::rename_onto(&tmp, &self.path, written)
    }
}

impl Drop for ParquetWriter {
    /// A writer dropped without [`ParquetWriter::finish`] (an error on the way) removes
    /// its temporary file; the target is left as it was.
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

fn write_group(
    w: &mut SerializedFileWriter<BufWriter<File>>,
    data: &[Data],
) -> Result<(), ParquetError> {
    let mut group = w.next_row_group()?;
    for d in data {
        let mut col = group
            .next_column()?
            .ok_or_else(|| ParquetError::General("more data than columns".into()))?;
        // The data's kinds come from the same column list as the schema, so each typed
        // writer matches its column's physical type.
        match d {
            Data::Int(v) => col.typed::<Int64Type>().write_batch(v, None, None)?,
            Data::Num(v) => col.typed::<DoubleType>().write_batch(v, None, None)?,
            Data::Text(v) => col.typed::<ByteArrayType>().write_batch(v, None, None)?,
            Data::OptNum(v, defs) => col.typed::<DoubleType>().write_batch(v, Some(defs), None)?,
        };
        col.close()?;
    }
    group.close()?;
    Ok(())
}

/// Check that the row group `data`, whose first row is case `first`, holds the plan's
/// parameter values: numbers bit for bit, seeds and names exactly.
fn check_values(
    path: &Path,
    data: &[Data],
    first: usize,
    expected: &mut Expected<'_>,
) -> Result<(), Error> {
    let rows = match data.first() {
        Some(Data::Int(cases)) => cases.len(),
        _ => 0,
    };
    for k in 0..rows {
        let case = first + k;
        let n = expected.of(path, case)?.len();
        for j in 0..n {
            let want = expected.values[j];
            let same = match (&data[1 + j], want) {
                (Data::Num(v), Value::Num(x)) => v[k].to_bits() == x.to_bits(),
                (Data::Int(v), Value::Int(i)) => u64::try_from(v[k]) == Ok(i),
                (Data::Text(v), Value::Name(s)) => v[k].data() == s.as_bytes(),
                // The columns' kinds were checked against the plan's.
                _ => false,
            };
            if !same {
                let found = match &data[1 + j] {
                    Data::Num(v) => v[k].to_string(),
                    Data::Int(v) => v[k].to_string(),
                    Data::Text(v) => String::from_utf8_lossy(v[k].data()).into_owned(),
                    Data::OptNum(..) => "?".into(),
                };
                return Err(expected.differs(path, case, j, found));
            }
        }
    }
    Ok(())
}

/// Open `path` and check that its columns are `columns`, by name and type.
fn open_matching(
    path: &Path,
    columns: &[(String, Kind)],
) -> Result<SerializedFileReader<File>, Error> {
    let file = File::open(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let reader = SerializedFileReader::new(file)
        .map_err(|e| not_resumable(path, format_args!("it is not a readable Parquet file: {e}")))?;
    let schema = reader.metadata().file_metadata().schema_descr();
    let found = schema.columns();
    let names = |v: Vec<String>| v.join(", ");
    if found.len() != columns.len() {
        return Err(not_resumable(
            path,
            format_args!(
                "the sweep has {} columns ({}), the file {} ({})",
                columns.len(),
                names(columns.iter().map(|c| c.0.clone()).collect()),
                found.len(),
                names(found.iter().map(|d| d.path().string()).collect())
            ),
        ));
    }
    for (k, ((name, kind), d)) in columns.iter().zip(found).enumerate() {
        if d.path().string() != *name || Kind::of(d) != Some(*kind) {
            return Err(not_resumable(
                path,
                format_args!(
                    "column {} is `{name}` ({}) in the sweep, {} in the file",
                    k + 1,
                    kind.describe(),
                    describe(d)
                ),
            ));
        }
    }
    Ok(reader)
}

/// Read every column of a row group whose columns are of `kinds`.
fn read_group(group: &dyn RowGroupReader, kinds: &[Kind]) -> Result<Vec<Data>, ParquetError> {
    let n = usize::try_from(group.metadata().num_rows())
        .map_err(|_| ParquetError::General("a negative row count".into()))?;
    let short = |got: usize| ParquetError::General(format!("{got} of {n} rows in a column"));
    kinds
        .iter()
        .enumerate()
        .map(|(i, kind)| {
            Ok(match (kind, group.get_column_reader(i)?) {
                (Kind::Int, ColumnReader::Int64ColumnReader(mut r)) => {
                    let mut v = Vec::with_capacity(n);
                    let (rows, _, _) = r.read_records(n, None, None, &mut v)?;
                    (rows == n).then_some(Data::Int(v)).ok_or(short(rows))?
                }
                (Kind::Num, ColumnReader::DoubleColumnReader(mut r)) => {
                    let mut v = Vec::with_capacity(n);
                    let (rows, _, _) = r.read_records(n, None, None, &mut v)?;
                    (rows == n).then_some(Data::Num(v)).ok_or(short(rows))?
                }
                (Kind::OptNum, ColumnReader::DoubleColumnReader(mut r)) => {
                    let (mut v, mut defs) = (Vec::with_capacity(n), Vec::with_capacity(n));
                    let (rows, _, _) = r.read_records(n, Some(&mut defs), None, &mut v)?;
                    (rows == n)
                        .then_some(Data::OptNum(v, defs))
                        .ok_or(short(rows))?
                }
                (Kind::Text, ColumnReader::ByteArrayColumnReader(mut r)) => {
                    let mut v = Vec::with_capacity(n);
                    let (rows, _, _) = r.read_records(n, None, None, &mut v)?;
                    (rows == n).then_some(Data::Text(v)).ok_or(short(rows))?
                }
                _ => return Err(ParquetError::General(format!("column {i}: wrong type"))),
            })
        })
        .collect()
}

/// Read a Parquet sweep file row group by row group; see [`super::read_rows`].
pub(super) fn read_rows(
    path: &Path,
    mut visit: impl FnMut(&[String], &[Cell<'_>]) -> Result<(), Error>,
) -> Result<(), Error> {
    let file = File::open(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let reader = SerializedFileReader::new(file).map_err(|e| io_error(path, e))?;
    let schema = reader.metadata().file_metadata().schema_descr();
    let header: Vec<String> = schema.columns().iter().map(|d| d.path().string()).collect();
    let kinds = schema
        .columns()
        .iter()
        .map(|d| {
            Kind::of(d).ok_or_else(|| {
                io_error(
                    path,
                    format!("column {} is not of a sweep's types", describe(d)),
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    for g in 0..reader.num_row_groups() {
        let group = reader.get_row_group(g).map_err(|e| io_error(path, e))?;
        let data = read_group(&*group, &kinds).map_err(|e| io_error(path, e))?;
        let rows = usize::try_from(group.metadata().num_rows()).unwrap_or(0);
        // Position of each optional column's next non-null value.
        let mut next = vec![0usize; data.len()];
        let mut cells = Vec::with_capacity(kinds.len());
        for r in 0..rows {
            cells.clear();
            for (c, d) in data.iter().enumerate() {
                cells.push(match d {
                    Data::Int(v) => Cell::Int(v[r]),
                    Data::Num(v) => Cell::Num(v[r]),
                    Data::Text(v) => Cell::Text(v[r].as_utf8().map_err(|e| io_error(path, e))?),
                    Data::OptNum(v, defs) => match defs[r] {
                        0 => Cell::Null,
                        _ => {
                            next[c] += 1;
                            Cell::Num(v[next[c] - 1])
                        }
                    },
                });
            }
            visit(&header, &cells)?;
        }
    }
    Ok(())
}

//! Where a sweep's rows go: the rows the runner hands over, one chunk at a time
//! ([`Rows`]), and the files they are written to ([`Writer`]), CSV or Parquet, each
//! resumable; and reading such a file back ([`read_rows`]).
//!
//! Both formats hold the same table: `case`, the varied parameters, the metrics, `status`
//! (`ok`, or `diverged at t = ... s` with the metrics left empty).

mod csv;
mod parquet;

pub use self::csv::{format_rows, plan_path, push_number, resume_point, CsvWriter};
pub use self::parquet::{ParquetWriter, PLAN_KEY, UNITS_KEY};

use super::param::Value;
use super::Plan;
use qcar::error::Error;
use qcar_batch::Metrics;
use std::borrow::Cow;
use std::fmt;
use std::path::Path;

/// File format of a sweep's output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Format {
    /// Comma-separated text, one line per case, streamed into the file (the default).
    #[default]
    Csv,
    /// Apache Parquet: one row group per chunk of cases, written to a temporary file
    /// beside the target and renamed onto it when the run ends or is cancelled.
    Parquet,
}

impl Format {
    /// The formats' names, as `--format` takes them.
    pub const NAMES: [&'static str; 2] = ["csv", "parquet"];

    /// The format named `name` (`csv` or `parquet`).
    pub fn from_name(name: &str) -> Option<Format> {
        match name {
            "csv" => Some(Format::Csv),
            "parquet" => Some(Format::Parquet),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Parquet => "parquet",
        }
    }

    /// The format a path's extension implies: `.parquet` (any case) is Parquet, anything
    /// else (`.csv`, another extension, none) CSV.
    pub fn of_path(path: &Path) -> Format {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("parquet") => Format::Parquet,
            _ => Format::Csv,
        }
    }
}

/// How one case ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Outcome {
    /// It ran to the end: its metrics.
    Done(Metrics),
    /// It diverged at time `t`, s (NaN if the solver gave no time).
    Diverged {
        /// Time of divergence, s.
        t: f64,
    },
}

impl Outcome {
    /// The `status` column: `ok` (borrowed: no allocation for the common row), or
    /// `diverged at t = T s`.
    pub fn status(&self) -> Cow<'static, str> {
        match self {
            Outcome::Done(_) => Cow::Borrowed("ok"),
            Outcome::Diverged { t } => Cow::Owned(format!("diverged at t = {t} s")),
        }
    }
}

/// Consecutive finished cases, in case order: what the runner hands over per chunk.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rows {
    first: usize,
    params: usize,
    values: Vec<Value>,
    outcomes: Vec<Outcome>,
}

impl Rows {
    /// `len` rows, the first case `first`, each with `params` parameter values, all to
    /// be filled in through [`Rows::slices_mut`] (until then each row is a case diverged
    /// at an unknown time, with zero parameter values).
    pub(crate) fn placeholders(first: usize, params: usize, len: usize) -> Self {
        Self {
            first,
            params,
            values: vec![Value::Num(0.0); len * params],
            outcomes: vec![Outcome::Diverged { t: f64::NAN }; len],
        }
    }

    /// The rows in runs of `slice` (the last may be shorter): for each, its first case and
    /// its parameter values and outcomes to fill in.
    pub(crate) fn slices_mut(
        &mut self,
        slice: usize,
    ) -> Vec<(usize, &mut [Value], &mut [Outcome])> {
        let slice = slice.max(1);
        let mut out = Vec::with_capacity(self.len().div_ceil(slice));
        let (mut values, mut outcomes) = (&mut self.values[..], &mut self.outcomes[..]);
        let mut first = self.first;
        while !outcomes.is_empty() {
            let k = slice.min(outcomes.len());
            let (v, v_rest) = values.split_at_mut(k * self.params);
            let (o, o_rest) = outcomes.split_at_mut(k);
            out.push((first, v, o));
            (values, outcomes, first) = (v_rest, o_rest, first + k);
        }
        out
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.outcomes.len()
    }

    /// `true` when there is no row.
    pub fn is_empty(&self) -> bool {
        self.outcomes.is_empty()
    }

    /// Case number of the first row.
    pub fn first(&self) -> usize {
        self.first
    }

    /// Row `k`: its case number, parameter values and outcome.
    pub fn row(&self, k: usize) -> (usize, &[Value], &Outcome) {
        (
            self.first + k,
            &self.values[k * self.params..(k + 1) * self.params],
            &self.outcomes[k],
        )
    }

    /// The rows, in order, as [`Rows::row`] gives them.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &[Value], &Outcome)> + '_ {
        (0..self.len()).map(|k| self.row(k))
    }

    /// Cases that diverged.
    pub fn failed(&self) -> usize {
        self.outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::Diverged { .. }))
            .count()
    }
}

/// An open output file of either format.
#[derive(Debug)]
#[non_exhaustive]
pub enum Writer {
    /// CSV, streamed into the target.
    Csv(CsvWriter),
    /// Parquet, into a temporary file renamed onto the target by [`Writer::finish`].
    Parquet(Box<ParquetWriter>),
}

impl Writer {
    /// Open `path` for `plan`'s rows in `format`. With `resume`, an existing file is
    /// checked to be the same sweep's and continued: the same columns; cases numbered
    /// 0, 1, 2, ...; each row's parameter values exactly those of the plan's case; and
    /// the plan's [`Fingerprint`](crate::Fingerprint) stored with the file (for
    /// Parquet in its metadata under [`PLAN_KEY`], for CSV in the file [`plan_path`]
    /// beside it) equal to this plan's. Returns the writer and the first case still to
    /// run. A file that is not the same sweep's is an [`Error::NotResumable`], the file
    /// and what differs, and the file is left as it was.
    pub fn create(
        path: &Path,
        format: Format,
        plan: &Plan,
        resume: bool,
    ) -> Result<(Writer, usize), Error> {
        Ok(match format {
            Format::Csv => {
                let (w, start) = CsvWriter::create(path, plan, resume)?;
                (Writer::Csv(w), start)
            }
            Format::Parquet => {
                let (w, start) = ParquetWriter::create(path, plan, resume)?;
                (Writer::Parquet(Box::new(w)), start)
            }
        })
    }

    /// Write a chunk of rows (and flush it, for CSV).
    pub fn write(&mut self, rows: &Rows) -> Result<(), Error> {
        match self {
            Writer::Csv(w) => w.write(rows),
            Writer::Parquet(w) => w.write(rows),
        }
    }

    /// Close the file: for Parquet, write the footer and rename the temporary file onto
    /// the target. The file is then valid and holds every row written.
    pub fn finish(self) -> Result<(), Error> {
        match self {
            Writer::Csv(w) => w.finish(),
            Writer::Parquet(w) => (*w).finish(),
        }
    }
}

/// One value read back from a sweep file.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Cell<'a> {
    /// Empty (a failed case's metric).
    Null,
    /// A whole number (the case number, a seed).
    Int(i64),
    /// A number.
    Num(f64),
    /// Text: a name, a status, or (from CSV) a value not yet parsed.
    Text(&'a str),
}

impl Cell<'_> {
    /// The value as a number, if it is one (CSV text is parsed).
    pub fn number(&self) -> Option<f64> {
        match self {
            Cell::Int(i) => Some(*i as f64),
            Cell::Num(x) => Some(*x),
            Cell::Text(s) => s.parse().ok(),
            Cell::Null => None,
        }
    }
}

impl fmt::Display for Cell<'_> {
    /// As the CSV writes it (empty for [`Cell::Null`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cell::Null => Ok(()),
            Cell::Int(i) => write!(f, "{i}"),
            Cell::Num(x) => {
                let mut text = String::new();
                push_number(&mut text, *x);
                f.write_str(&text)
            }
            Cell::Text(s) => f.write_str(s),
        }
    }
}

/// Read a sweep file written in `format` back, row by row, in file order: `visit` gets
/// the column names and one row's cells. Memory is bounded by one line (CSV) or one row
/// group (Parquet).
pub fn read_rows(
    path: &Path,
    format: Format,
    visit: impl FnMut(&[String], &[Cell<'_>]) -> Result<(), Error>,
) -> Result<(), Error> {
    match format {
        Format::Csv => csv::read_rows(path, visit),
        Format::Parquet => parquet::read_rows(path, visit),
    }
}

/// The column names: `case`, the parameters, the metrics, `status`.
pub fn columns(plan: &Plan) -> Vec<String> {
    let mut c = vec!["case".to_string()];
    c.extend(plan.design.params().iter().map(|p| p.name()));
    c.extend(plan.metrics.iter().map(|m| m.name().to_string()));
    c.push("status".into());
    c
}

/// What a resumed file is checked against: the plan's parameter values of each case, and
/// the verdict on the plan record stored with the file. Rows are checked first, so a
/// changed design is reported by the first case it changes (with the record's
/// difference, when it names one); a record that differs while every row agrees (a
/// changed base) is reported by [`Expected::finish`].
struct Expected<'p> {
    plan: &'p Plan,
    values: Vec<Value>,
    verdict: Result<(), String>,
    hint: Option<String>,
}

impl<'p> Expected<'p> {
    /// `record`: the plan record stored with the file, `None` if there is none, for
    /// `missing`'s reason.
    fn new(plan: &'p Plan, record: Option<&str>, missing: &str) -> Self {
        let (verdict, hint) = match record.map(|r| plan.fingerprint().check(r)) {
            None => (Err(missing.to_string()), None),
            Some(Ok(())) => (Ok(()), None),
            // A difference of hashes (a grid's or list's values) says less than the row.
            Some(Err(m)) => (
                Err(m.reason),
                m.difference.filter(|d| !d.contains("fnv1a64")),
            ),
        };
        Self {
            plan,
            values: Vec::new(),
            verdict,
            hint,
        }
    }

    /// The values of case `case`; an error if the plan has no such case.
    fn of(&mut self, path: &Path, case: usize) -> Result<&[Value], Error> {
        let total = self.plan.design.len();
        if case >= total {
            return Err(not_resumable(
                path,
                format_args!("it holds case {case}, but this sweep has {total} cases"),
            ));
        }
        self.plan.design.case(case, &mut self.values);
        Ok(&self.values)
    }

    /// The error for case `case`'s parameter `j` read as `file` where the plan has
    /// another value.
    fn differs(&self, path: &Path, case: usize, j: usize, file: impl fmt::Display) -> Error {
        let name = self.plan.design.params()[j].name();
        let hint = match &self.hint {
            Some(h) => format!("; its plan record too: {h}"),
            None => String::new(),
        };
        not_resumable(
            path,
            format_args!(
                "case {case} has {name} = {file} in the file, {} in this sweep: the design \
                 differs (another seed, grid, list or range){hint}",
                self.values[j]
            ),
        )
    }

    /// Every row agreed: the verdict on the plan record.
    fn finish(self, path: &Path) -> Result<(), Error> {
        self.verdict.map_err(|why| not_resumable(path, why))
    }
}

/// The error for a file that resuming cannot continue, saying what differs.
fn not_resumable(path: &Path, why: impl fmt::Display) -> Error {
    Error::NotResumable {
        path: path.to_path_buf(),
        differs: why.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fill the placeholders slice by slice: parameter value = case number, outcome =
    /// diverged at the case number.
    fn filled(first: usize, params: usize, len: usize, slice: usize) -> (Rows, Vec<usize>) {
        let mut rows = Rows::placeholders(first, params, len);
        let mut starts = Vec::new();
        for (lo, values, outcomes) in rows.slices_mut(slice) {
            starts.push(lo);
            assert_eq!(values.len(), outcomes.len() * params);
            for (k, o) in outcomes.iter_mut().enumerate() {
                let case = lo + k;
                values[k * params..(k + 1) * params].fill(Value::Num(case as f64));
                *o = Outcome::Diverged { t: case as f64 };
            }
        }
        (rows, starts)
    }

    #[test]
    fn slices_cover_every_row_once_in_order() {
        let (rows, starts) = filled(100, 2, 1030, 512);
        assert_eq!(starts, [100, 612, 1124]);
        assert_eq!(rows.len(), 1030);
        for (case, values, outcome) in rows.iter() {
            assert_eq!(values, [Value::Num(case as f64); 2]);
            assert_eq!(*outcome, Outcome::Diverged { t: case as f64 });
        }
        // Exactly divisible, and fewer rows than a slice.
        assert_eq!(filled(0, 1, 1024, 512).1, [0, 512]);
        assert_eq!(filled(7, 3, 5, 512).1, [7]);
    }

    #[test]
    fn slices_work_without_parameters_and_without_rows() {
        let (rows, starts) = filled(3, 0, 10, 4);
        assert_eq!(starts, [3, 7, 11]);
        assert_eq!(
            rows.iter().map(|(c, v, _)| (c, v.len())).last(),
            Some((12, 0))
        );
        assert!(filled(0, 2, 0, 512).1.is_empty());
        // A zero slice is taken as one row per slice rather than looping forever.
        assert_eq!(filled(0, 1, 3, 0).1, [0, 1, 2]);
    }
}

//! CSV output: a header line, then one line per case.
//!
//! A fresh sweep writes its rows into a temporary file beside the target
//! ([`qcar::io::temporary_path`]), renamed onto the target when the run ends or stops
//! (Ctrl-C, a failure): until then the target is the file that was there, and a hard
//! kill leaves it so. A resumed sweep appends to the target itself, each chunk with one
//! call and flushed, so that whatever stops it the file holds its finished rows, whole
//! lines but perhaps the last, to be resumed again. The plan record beside the file is
//! written before any row, and the output and its record are locked for the whole run
//! ([`Lock`]).

use super::lock::Lock;
use super::number::push_number;
use super::resume::{not_resumable, Expected};
use super::rows::{Cell, Outcome, Rows};
use crate::plan::Plan;
use crate::value::Value;
use qcar::error::Error;
use qcar::io::{Staged, Target};
use qcar_batch::Metric;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

/// An open CSV output file.
#[derive(Debug)]
pub struct CsvWriter {
    file: File,
    /// The target is a regular file (not a device or a pipe, which cannot be synced).
    regular: bool,
    /// The target (the file a symbolic link points to).
    path: PathBuf,
    /// A fresh sweep's rows until [`CsvWriter::finish`] renames them onto the target,
    /// with its plan record, staged to be renamed just before.
    fresh: Option<(PathBuf, Staged)>,
    metrics: Vec<Metric>,
    text: String,
    /// Held until the writer is dropped; `None` for a device or a pipe.
    _lock: Option<Lock>,
}

impl CsvWriter {
    /// Open `path` for `plan`'s rows: a new file with its header (in a temporary file
    /// beside it until [`CsvWriter::finish`]), or with `resume` an existing file of the
    /// same sweep, with a last row cut off mid-line dropped. Returns the writer and the
    /// first case still to run. An output another sweep is writing is an
    /// [`Error::InUse`]; a device or a pipe (`-o /dev/null`) is written as it is,
    /// without lock, record or temporary file.
    pub fn create(path: &Path, plan: &Plan, resume: bool) -> Result<(Self, usize), Error> {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let header = plan.header();
        let metrics = plan.metrics.clone();
        if qcar::io::target("output", path)? == Target::Stream {
            let mut file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(io)?;
            file.write_all(header.as_bytes()).map_err(io)?;
            let w = Self {
                file,
                regular: false,
                path: path.to_path_buf(),
                fresh: None,
                metrics,
                text: String::new(),
                _lock: None,
            };
            return Ok((w, 0));
        }
        // A link is written by way of the file it points to.
        let resolved = std::fs::canonicalize(path).ok().filter(|p| p.is_file());
        let target = resolved.as_deref().unwrap_or(path);
        let sidecar = plan_path(path);
        let lock = Lock::acquire(&[target, &sidecar])?;
        if resume && target.is_file() {
            // Every check comes before anything is changed: a refused file is left as
            // it was.
            let record = match sidecar.is_file() {
                true => Some(qcar::io::read_text(&sidecar, MAX_RECORD_BYTES).map_err(
                    |source| Error::Io {
                        path: sidecar.clone(),
                        source,
                    },
                )?),
                false => None,
            };
            let missing = format!(
                "its plan record {} is missing, so its base scenario cannot be checked",
                sidecar.display()
            );
            let mut expected = Expected::new(plan, record.as_deref(), &missing);
            let (rows, keep) = scan(path, &header, Some(&mut expected))?;
            // Not even a header: nothing to keep, nothing to check; written afresh.
            if keep > 0 {
                expected.finish(path)?;
                let file = std::fs::OpenOptions::new()
                    .append(true)
                    .open(target)
                    .map_err(io)?;
                file.set_len(keep).map_err(io)?;
                let w = Self {
                    file,
                    regular: true,
                    path: target.to_path_buf(),
                    fresh: None,
                    metrics,
                    text: String::new(),
                    _lock: Some(lock),
                };
                return Ok((w, rows));
            }
        }
        // The plan record first: a disk too full for it stops the run before a byte of
        // rows is written, and the previous file is left as it was.
        let mut record = Staged::default();
        let text = plan.fingerprint().record() + "\n";
        record.write(&sidecar, |w| w.write_all(text.as_bytes()))?;
        // Missing folders are made, as for every other output.
        if let Some(d) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d).map_err(io)?;
        }
        qcar::io::remove_stale_temporaries(target);
        let tmp = qcar::io::temporary_path(target);
        let tmp_io = |source| Error::Io {
            path: tmp.clone(),
            source,
        };
        let mut file = File::create(&tmp).map_err(tmp_io)?;
        if let Err(e) = file.write_all(header.as_bytes()) {
            let _ = std::fs::remove_file(&tmp);
            return Err(tmp_io(e));
        }
        let w = Self {
            file,
            regular: true,
            path: target.to_path_buf(),
            fresh: Some((tmp, record)),
            metrics,
            text: String::new(),
            _lock: Some(lock),
        };
        Ok((w, 0))
    }

    /// Append `rows` with one write, flush, and start their writeback to the disk.
    pub fn write(&mut self, rows: &Rows) -> Result<(), Error> {
        self.text.clear();
        format_rows(rows, &self.metrics, &mut self.text);
        self.file
            .write_all(self.text.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|source| Error::Io {
                path: self.path.clone(),
                source,
            })?;
        if self.regular {
            super::start_writeback(&self.file);
        }
        Ok(())
    }

    /// Close the file, synced to the disk if it is a regular file; a fresh sweep's
    /// plan record and then its rows are renamed onto their targets. The target then
    /// holds every row written (all of them, or those a resumed run can continue).
    pub fn finish(mut self) -> Result<(), Error> {
        if !self.regular {
            return Ok(());
        }
        let fresh = self.fresh.take();
        let synced = self.file.sync_all().map_err(|source| Error::Io {
            path: fresh.as_ref().map_or(&self.path, |f| &f.0).clone(),
            source,
        });
        let Some((tmp, record)) = fresh else {
            return synced;
        };
        super::rename_onto(&tmp, &self.path, synced.and_then(|()| record.commit()))
    }
}

impl Drop for CsvWriter {
    /// A fresh sweep's writer dropped without [`CsvWriter::finish`] (an error on the
    /// way) removes its temporary files; the target and its record are left as they were.
    fn drop(&mut self) {
        if let Some((tmp, _record)) = self.fresh.take() {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Append the CSV lines of `rows` (newline-terminated) to `out`: the case number, the
/// parameter values, the metrics in `metrics`' order (empty for a failed case), the
/// status. Numbers are written as [`push_number`] writes them.
pub fn format_rows(rows: &Rows, metrics: &[Metric], out: &mut String) {
    out.reserve(rows.len() * 24 * (1 + metrics.len()));
    for (case, values, outcome) in rows.iter() {
        // itoa, as serde_json uses it: `{}` on an integer goes through the formatting
        // machinery, a few per cent of a linear case's cost here.
        out.push_str(itoa::Buffer::new().format(case));
        for v in values {
            out.push(',');
            push_value(out, v);
        }
        match outcome {
            Outcome::Done(m) => {
                for &metric in metrics {
                    out.push(',');
                    push_number(out, m.get(metric));
                }
            }
            Outcome::Diverged { .. } => {
                for _ in metrics {
                    out.push(',');
                }
            }
        }
        out.push(',');
        out.push_str(&outcome.status());
        out.push('\n');
    }
}

/// Append a parameter value: a number as [`push_number`] writes it, a whole number or a
/// name as it is.
fn push_value(out: &mut String, v: &Value) {
    match v {
        Value::Num(x) => push_number(out, *x),
        // Writing to a String cannot fail.
        Value::Int(_) | Value::Name(_) => {
            let _ = write!(out, "{v}");
        }
    }
}

/// Largest plan record read (it is a few hundred bytes).
const MAX_RECORD_BYTES: u64 = 1 << 20;

/// The file beside a CSV sweep file holding its plan's record
/// ([`Fingerprint::record`](crate::Fingerprint::record)): `NAME.plan` for `NAME`
/// (`s.csv.plan` for `s.csv`). A comment line in the CSV itself would trip plain CSV
/// readers.
pub fn plan_path(csv: &Path) -> PathBuf {
    let mut name = csv.file_name().unwrap_or_default().to_os_string();
    name.push(".plan");
    csv.with_file_name(name)
}

/// Where to resume an interrupted sweep written to `path`: checks that the file starts
/// with `header` and that its rows are cases `0, 1, 2, ...`, drops a last row cut off
/// mid-line, and returns the number of complete rows and the byte length to keep. It
/// checks neither the rows' values nor the plan record: [`CsvWriter::create`] does.
pub fn resume_point(path: &Path, header: &str) -> Result<(usize, u64), Error> {
    scan(path, header, None)
}

/// [`resume_point`], and with `expected`, each row's parameter values against the
/// plan's cases.
fn scan(
    path: &Path,
    header: &str,
    mut expected: Option<&mut Expected<'_>>,
) -> Result<(usize, u64), Error> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io)?;
    let mut reader = std::io::BufReader::new(file);
    let mut line = String::new();
    let mut kept: u64 = 0;
    let mut rows = 0usize;
    let mut first = true;
    let mut text = String::new();
    loop {
        line.clear();
        let n = reader.read_line(&mut line).map_err(io)?;
        if n == 0 || !line.ends_with('\n') {
            break; // end, or a row cut off by the interruption
        }
        if first {
            if line != header {
                return Err(not_resumable(
                    path,
                    format_args!("its header differs: expected {:?}", header.trim_end()),
                ));
            }
            first = false;
        } else {
            let id = line.split(',').next().unwrap_or("");
            if id != rows.to_string() {
                return Err(not_resumable(
                    path,
                    format_args!(
                        "its rows are not numbered 0, 1, 2, ...: row {} holds case {id:?}",
                        rows + 1
                    ),
                ));
            }
            if let Some(e) = expected.as_mut() {
                check_values(path, &line, rows, e, &mut text)?;
            }
            rows += 1;
        }
        kept += n as u64;
    }
    if first {
        // Not even a complete header: start again.
        return Ok((0, 0));
    }
    Ok((rows, kept))
}

/// Check that `line`, case `case`'s row, holds the plan's parameter values, as
/// [`format_rows`] writes them (`text` is scratch space).
fn check_values(
    path: &Path,
    line: &str,
    case: usize,
    expected: &mut Expected<'_>,
    text: &mut String,
) -> Result<(), Error> {
    let mut fields = line.trim_end_matches(['\n', '\r']).split(',').skip(1);
    let n = expected.of(path, case)?.len();
    for j in 0..n {
        let found = fields.next().unwrap_or("");
        // Numbers are compared as the values they read back as, so a file whose digits
        // were written by another formatter (see `push_number`) still resumes.
        let same = match expected.values[j] {
            Value::Num(x) => found
                .parse::<f64>()
                .is_ok_and(|f| f.to_bits() == x.to_bits()),
            ref other => {
                text.clear();
                // Writing to a String cannot fail.
                let _ = write!(text, "{other}");
                found == text
            }
        };
        if !same {
            return Err(expected.differs(path, case, j, found));
        }
    }
    Ok(())
}

/// Read a CSV sweep file line by line: the header's names, then each line's fields as
/// [`Cell::Text`] (the case number as [`Cell::Int`], empty fields as [`Cell::Null`]).
pub(super) fn read_rows(
    path: &Path,
    mut visit: impl FnMut(&[String], &[Cell<'_>]) -> Result<(), Error>,
) -> Result<(), Error> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut reader = std::io::BufReader::new(File::open(path).map_err(io)?);
    let mut line = String::new();
    if reader.read_line(&mut line).map_err(io)? == 0 {
        return Ok(());
    }
    let header: Vec<String> = line.trim_end().split(',').map(str::to_string).collect();
    loop {
        line.clear();
        if reader.read_line(&mut line).map_err(io)? == 0 {
            return Ok(());
        }
        let mut cells = Vec::with_capacity(header.len());
        for (k, f) in line.trim_end_matches(['\n', '\r']).split(',').enumerate() {
            cells.push(match (k, f) {
                (_, "") => Cell::Null,
                (0, _) => f.parse().map(Cell::Int).unwrap_or(Cell::Text(f)),
                _ => Cell::Text(f),
            });
        }
        visit(&header, &cells)?;
    }
}

//! Where a sweep's rows go: the rows the runner hands over, one chunk at a time
//! ([`Rows`]), and the files they are written to ([`Writer`]), CSV or Parquet, each
//! resumable; and reading such a file back ([`read_rows`]).
//!
//! Both formats hold the same table: `case`, the varied parameters, the metrics, `status`
//! (`ok`, or `diverged at t = ... s` with the metrics left empty).

mod csv;
mod lock;
mod number;
mod parquet;
mod resume;
mod rows;

pub use self::csv::{format_rows, plan_path, resume_point, CsvWriter};
pub use self::lock::{lock_path, Lock};
pub use self::number::push_number;
pub use self::parquet::{ParquetWriter, PLAN_KEY, UNITS_KEY};
pub use self::rows::{Cell, Outcome, Rows};

use crate::plan::Plan;
use qcar::error::Error;
use std::fs::File;
use std::path::Path;

/// File format of a sweep's output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Format {
    /// Comma-separated text, one line per case (the default): a fresh sweep's rows in a
    /// temporary file beside the target, renamed onto it when the run ends or stops; a
    /// resumed sweep's appended to the file itself.
    #[default]
    Csv,
    /// Apache Parquet: one row group per chunk of cases, written to a temporary file
    /// beside the target and renamed onto it when the run ends or is cancelled.
    Parquet,
}

impl Format {
    /// The formats' names, as [`Format::from_name`] takes them.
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

/// An open output file of either format.
#[derive(Debug)]
#[non_exhaustive]
pub enum Writer {
    /// CSV (see [`CsvWriter`]).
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

    /// Close the file: write Parquet's footer, and rename a temporary file (Parquet's, a
    /// fresh CSV's and its plan record) onto the target. The file is then valid and
    /// holds every row written. The output's lock is released.
    pub fn finish(self) -> Result<(), Error> {
        match self {
            Writer::Csv(w) => w.finish(),
            Writer::Parquet(w) => (*w).finish(),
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

/// Once `written` (a temporary file's last writes) succeeded, rename the temporary file
/// `tmp` onto `target`; on any failure remove it, leaving the target as it was.
fn rename_onto(tmp: &Path, target: &Path, written: Result<(), Error>) -> Result<(), Error> {
    let renamed = written.and_then(|()| {
        std::fs::rename(tmp, target).map_err(|source| Error::Io {
            path: target.to_path_buf(),
            source,
        })
    });
    if renamed.is_err() {
        let _ = std::fs::remove_file(tmp);
    }
    renamed
}

/// Have the kernel start writing `file`'s dirty pages to the disk now, without waiting
/// for them (Linux: `sync_file_range` with `SYNC_FILE_RANGE_WRITE`). Called after each
/// chunk, so that the sync at the end of a run finds most of the file on the disk
/// already and waits for less (docs/performance.md). Only a hint: its failure changes
/// nothing, and the final sync reports any error. Elsewhere a no-op.
fn start_writeback(file: &File) {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        // SAFETY: the descriptor is open for as long as `file` is borrowed, and the call
        // reads no memory of this process.
        let _ =
            unsafe { libc::sync_file_range(file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE) };
    }
    #[cfg(not(target_os = "linux"))]
    let _ = file;
}

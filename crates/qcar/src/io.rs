//! Writing results: outputs that never destroy what is there, CSV time series (of
//! responses and of roads) and JSON summaries.

use crate::error::{invalid, Error};
use crate::response::{Response, Signal};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// What an output path is, found before anything is written to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Target {
    /// Nothing there yet.
    New,
    /// A regular file (after following symbolic links), replaced atomically.
    File,
    /// A device, pipe or socket: written to directly, never replaced.
    Stream,
}

/// What `path` is as an output: a directory, or a path whose nearest existing ancestor
/// is not a directory, is an [`Error::Invalid`] naming `field`.
pub fn target(field: &str, path: &Path) -> Result<Target, Error> {
    if path.as_os_str().is_empty() {
        return Err(invalid(field, "", "a file path"));
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(invalid(
            field,
            path.display(),
            "a file path (this is a directory)",
        )),
        Ok(m) if m.is_file() => Ok(Target::File),
        Ok(_) => Ok(Target::Stream),
        Err(_) => inside_folders(field, path).map(|()| Target::New),
    }
}

/// [`target`], and for a file (new or there) that a file can be made in its folder (the
/// nearest one that exists, where missing folders would be made): a read-only file
/// system or a folder without write permission is an [`Error::Invalid`] naming `field`,
/// found before any work rather than when the output is written. A device or a pipe
/// is not opened (a pipe would wait for its reader).
pub fn writable(field: &str, path: &Path) -> Result<Target, Error> {
    let t = target(field, path)?;
    if t == Target::Stream {
        return Ok(t);
    }
    // A link is replaced by way of the file it points to.
    let resolved = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let folder = resolved
        .ancestors()
        .skip(1)
        .find(|a| !a.as_os_str().is_empty() && a.is_dir())
        .unwrap_or(Path::new("."));
    // The name of the temporary file an atomic write would make: nothing of anyone's.
    let probe = folder.join(temporary_path(&resolved).file_name().unwrap_or_default());
    match OpenOptions::new().write(true).create_new(true).open(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(t)
        }
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(t),
        Err(e) => Err(invalid(
            field,
            path.display(),
            format!(
                "a path where a file can be written (no file can be made in {}: {e})",
                folder.display()
            ),
        )),
    }
}

/// The nearest existing ancestor of `path` is a directory (missing folders are made
/// when the file is written), else an [`Error::Invalid`] naming `field`.
pub fn inside_folders(field: &str, path: &Path) -> Result<(), Error> {
    let existing = path
        .ancestors()
        .skip(1)
        .find(|a| !a.as_os_str().is_empty() && a.exists());
    match existing {
        Some(a) if !a.is_dir() => Err(invalid(
            field,
            path.display(),
            format!("a path inside folders ({} is a file)", a.display()),
        )),
        _ => Ok(()),
    }
}

/// The temporary file beside `path` that an atomic write of it fills first:
/// `.NAME.qcar-PID.tmp`, the process id telling a later run whether its writer is
/// still alive ([`remove_stale_temporaries`]).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = file_name(path);
    path.with_file_name(format!(".{name}.qcar-{}.tmp", std::process::id()))
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into())
}

/// Remove the temporary files that writers of `path` killed before they finished
/// left beside it ([`temporary_path`]: a process id that is no longer running). Files
/// of running writers, and anything not named so, are left alone. Where it cannot be
/// told whether a process runs (no `/proc`), nothing is removed.
pub fn remove_stale_temporaries(path: &Path) {
    let proc = Path::new("/proc/self");
    if !proc.exists() {
        return;
    }
    let dir = match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(d) => d.to_path_buf(),
        None => PathBuf::from("."),
    };
    let prefix = format!(".{}.qcar-", file_name(path));
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .and_then(|pid| pid.parse::<u32>().ok())
        else {
            continue;
        };
        let alive = Path::new("/proc").join(pid.to_string()).exists();
        let regular = entry.file_type().is_ok_and(|t| t.is_file());
        if !alive && regular && pid != std::process::id() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Write a file without ever destroying what is there: `fill` writes into a temporary
/// file beside `path` ([`temporary_path`]), which then replaces `path` in one rename, so
/// readers never see a half-written file and a failure leaves any previous file
/// untouched. A symbolic link is followed: the file it points to is replaced, the link
/// stays. A device or a pipe (`/dev/null`) is written to directly, never replaced; a
/// directory is refused. Temporary files left by killed writers of `path` are removed
/// first ([`remove_stale_temporaries`]).
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<(), Error>
where
    F: FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
{
    let mut staged = Staged::default();
    staged.write(path, fill)?;
    staged.commit()
}

/// Files written together, each as [`write_atomic`] writes one, but renamed into place
/// only once every one of them is written ([`Staged::commit`]): a failure on the way (a
/// full disk) leaves every target as it was, never half old and half new. Dropped
/// without a commit, it removes its temporary files.
#[derive(Debug, Default)]
pub struct Staged {
    /// Temporary file and target, in the order written.
    files: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    /// Fill the temporary file of `path` (a device or pipe is written at once: it
    /// cannot be staged).
    pub fn write<F>(&mut self, path: &Path, fill: F) -> Result<(), Error>
    where
        F: FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
    {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        if target("output", path)? == Target::Stream {
            let file = OpenOptions::new().write(true).open(path).map_err(io)?;
            let mut w = BufWriter::new(file);
            fill(&mut w).map_err(io)?;
            return w.flush().map_err(io);
        }
        // A link is replaced by way of the file it points to.
        let resolved = std::fs::canonicalize(path).ok().filter(|p| p.is_file());
        let path = resolved.as_deref().unwrap_or(path);
        if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d).map_err(io)?;
        }
        remove_stale_temporaries(path);
        let tmp = temporary_path(path);
        let written = (|| {
            let mut w = BufWriter::new(File::create(&tmp)?);
            fill(&mut w)?;
            let f = w.into_inner().map_err(|e| e.into_error())?;
            f.sync_all()
        })();
        match written {
            Ok(()) => {
                self.files.push((tmp, path.to_path_buf()));
                Ok(())
            }
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(io(e))
            }
        }
    }

    /// Rename every written file into place, in the order written.
    pub fn commit(mut self) -> Result<(), Error> {
        let mut files = std::mem::take(&mut self.files).into_iter();
        while let Some((tmp, path)) = files.next() {
            if let Err(source) = std::fs::rename(&tmp, &path) {
                let _ = std::fs::remove_file(&tmp);
                // The rest are removed on drop.
                self.files = files.collect();
                return Err(Error::Io { path, source });
            }
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        for (tmp, _) in &self.files {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

// Reading input moved to its own module, below every other; these names stay for code
// written against them.
#[doc(hidden)]
pub use crate::input::{read_text, MAX_INPUT_BYTES};

/// Write `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    write_atomic(path, |w| w.write_all(text.as_bytes()))
}

/// Write every signal of `r` as CSV: a header naming each column with its unit
/// (`time [s]`, `road [m]`, ...), then one row per output time.
pub fn write_csv(r: &Response, w: &mut impl Write) -> std::io::Result<()> {
    write!(w, "time [s]")?;
    for s in Signal::ALL {
        write!(w, ",{}", s.header())?;
    }
    writeln!(w)?;
    let cols: Vec<&[f64]> = Signal::ALL.iter().map(|&s| r.get(s)).collect();
    for (i, t) in r.time.iter().enumerate() {
        write!(w, "{t}")?;
        for c in &cols {
            write!(w, ",{}", c[i])?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Write an ISO 8608 road's spatial profile as CSV, one row per synthesis grid point:
/// `distance [m]`, `elevation [m]` as runs cross the road (the fade-in taper applied,
/// [`Iso8608::at_distance`](crate::road::iso8608::Iso8608::at_distance)), and
/// `untapered elevation [m]`, the synthesised profile whose PSD is checked against the
/// class line. The two columns differ over the first `fade_in` metres only.
pub fn write_profile_csv(
    road: &crate::road::iso8608::Iso8608,
    w: &mut impl Write,
) -> std::io::Result<()> {
    writeln!(w, "distance [m],elevation [m],untapered elevation [m]")?;
    let p = &road.profile;
    for (j, v) in p.values.iter().enumerate() {
        let x = j as f64 * p.dx;
        writeln!(w, "{x},{},{v}", road.at_distance(x).0)?;
    }
    Ok(())
}

/// Write a road's elevation and rate at `time` as CSV: a header
/// `time [s],elevation [m],rate [m/s]`, then one row per time, `road` holding
/// `(elevation, rate)` at each (as [`crate::road::Road::sample`] gives them).
pub fn write_road_csv(
    time: &[f64],
    road: &[(f64, f64)],
    w: &mut impl Write,
) -> std::io::Result<()> {
    writeln!(w, "time [s],elevation [m],rate [m/s]")?;
    for (t, (r, dr)) in time.iter().zip(road) {
        writeln!(w, "{t},{r},{dr}")?;
    }
    Ok(())
}

/// The JSON summary of a response: what was simulated, solver work, and peak / min / max /
/// r.m.s. of every signal, and with real elements what each did (`elements`).
pub fn summary_json(r: &Response, name: Option<&str>) -> serde_json::Value {
    let mut v = serde_json::json!({
        "name": name,
        "model": r.model,
        "road": r.road,
        "solver": r.solver,
        "solver_stats": r.stats,
        "samples": r.len(),
        "duration_s": r.time.last().copied().unwrap_or(0.0),
        "signals": r.summaries(),
    });
    if let Some(e) = &r.elements {
        v["elements"] = serde_json::to_value(e).unwrap_or_default();
    }
    v
}

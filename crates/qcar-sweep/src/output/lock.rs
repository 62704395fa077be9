//! An exclusive lock on a sweep's output for the whole run: two sweeps writing one CSV
//! would interleave their chunks (every case twice), two writing one Parquet file would
//! each rename a whole file onto it and one result would be lost.
//!
//! The lock is an advisory `flock` on a file beside the output, `.NAME.lock` (not on the
//! output itself, which a fresh run replaces by a rename, so that a lock on it would be
//! left on the old file). The operating system releases it when the process ends, however
//! it ends, so a killed sweep leaves no stale lock to detect. The lock file holds the
//! holder's process id, for the message of a run refused. It is removed when the lock is
//! released; a run that locked a file just removed (between its open and its lock)
//! finds it gone and tries again, so that two runs never hold locks on two different
//! files of one name.

use qcar::error::Error;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// How often a lock is tried again when its file was removed under it.
const ATTEMPTS: usize = 16;

/// Locks held on outputs; released (and their lock files removed) when dropped.
#[derive(Debug, Default)]
pub struct Lock {
    /// Each lock file, open and locked.
    held: Vec<(PathBuf, File)>,
}

impl Lock {
    /// Lock each of `paths` (an output and the files kept with it) for this process.
    /// One that another run holds is an [`Error::InUse`] naming it, and nothing stays
    /// locked.
    pub fn acquire(paths: &[&Path]) -> Result<Lock, Error> {
        let mut lock = Lock::default();
        for p in paths {
            let file = lock_path(p);
            let open = lock_one(p, &file)?;
            lock.held.push((file, open));
        }
        Ok(lock)
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        for (path, file) in self.held.drain(..) {
            // Removed while still locked: a run that opens it meanwhile finds it gone once
            // it holds the lock, and starts again on a new file.
            if cfg!(unix) {
                let _ = std::fs::remove_file(&path);
            }
            let _ = file.unlock();
        }
    }
}

/// The lock file of output `path`: `.NAME.lock` beside it, beside the file a symbolic
/// link points to (two names of one file share a lock).
pub fn lock_path(path: &Path) -> PathBuf {
    let resolved = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    let name = resolved
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    resolved.with_file_name(format!(".{name}.lock"))
}

fn lock_one(output: &Path, path: &Path) -> Result<File, Error> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(io)?;
    }
    for _ in 0..ATTEMPTS {
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                return Err(Error::InUse {
                    path: output.to_path_buf(),
                    pid: text.trim().parse().ok(),
                });
            }
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        if !same_file(&file, path) {
            continue;
        }
        file.set_len(0)
            .and_then(|()| file.rewind())
            .and_then(|()| writeln!(file, "{}", std::process::id()))
            .map_err(io)?;
        return Ok(file);
    }
    Err(io(std::io::Error::other(
        "its lock file kept being removed while it was locked",
    )))
}

/// Whether `file` is still the file at `path` (not removed since it was opened).
#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Lock files are not removed where there is no `unix` (see [`Lock`]'s drop).
#[cfg(not(unix))]
fn same_file(_: &File, _: &Path) -> bool {
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_output_is_refused_naming_it_and_free_again_once_released() {
        let d = std::env::temp_dir().join(format!("qcar-lock-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("dir");
        let out = d.join("s.csv");
        let record = d.join("s.csv.plan");
        let held = Lock::acquire(&[&out, &record]).expect("free");
        assert!(d.join(".s.csv.lock").is_file() && d.join(".s.csv.plan.lock").is_file());
        // Each open of a lock file is locked on its own, so this process is refused too.
        for path in [&out, &record] {
            match Lock::acquire(&[path]) {
                Err(Error::InUse { path: p, pid }) => {
                    assert_eq!(&p, path);
                    assert_eq!(pid, Some(std::process::id()));
                }
                other => panic!("{other:?}"),
            }
        }
        // A sweep whose output is this one's plan record is refused as well, and holds
        // nothing after the refusal.
        let other = d.join("s.csv.plan.plan");
        assert!(Lock::acquire(&[&other, &record]).is_err());
        assert!(!d.join(".s.csv.plan.plan.lock").exists());
        drop(held);
        assert!(!d.join(".s.csv.lock").exists());
        let again = Lock::acquire(&[&out, &record]).expect("released");
        drop(again);
        let _ = std::fs::remove_dir_all(&d);
    }
}

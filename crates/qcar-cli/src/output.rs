//! Output files, checked before any work and written by the library's atomic writers:
//! the helpers every command that writes shares.

use crate::errors::InputError;
use anyhow::Context;
use qcar_present::figure::Figure;
use std::path::Path;

/// Context helper for a failed write: "writing WHAT" (the flag or the kind of output; the
/// error itself names the file).
pub fn writing(what: &str) -> impl FnOnce() -> String + '_ {
    move || format!("writing {what}")
}

/// Check, before any work, that `path` (given with `flag`) can be written as a file: it
/// is not a directory, and its nearest existing folder is one (missing folders are made
/// when the file is written). A failure is an input error naming the flag.
pub fn output_file(flag: &str, path: &Path) -> anyhow::Result<()> {
    if path.as_os_str().is_empty() {
        return Err(qcar::error::invalid(flag, "\"\"", "a file path").into());
    }
    if path.is_dir() {
        return Err(qcar::error::invalid(
            flag,
            path.display(),
            "a file path (this is a directory)",
        )
        .into());
    }
    parent_folders(flag, path)
}

/// Check, before any work, that `path` (given with `flag`) can be used as an output
/// folder: a directory, or not there yet with its nearest existing folder a directory.
pub fn output_dir(flag: &str, path: &Path) -> anyhow::Result<()> {
    if path.exists() && !path.is_dir() {
        return Err(qcar::error::invalid(
            flag,
            path.display(),
            "a folder to write into (this is a file)",
        )
        .into());
    }
    parent_folders(flag, path)
}

/// The nearest existing ancestor of `path` must be a directory.
fn parent_folders(flag: &str, path: &Path) -> anyhow::Result<()> {
    let existing = path
        .ancestors()
        .skip(1)
        .find(|a| !a.as_os_str().is_empty() && a.exists());
    match existing {
        Some(a) if !a.is_dir() => Err(qcar::error::invalid(
            flag,
            path.display(),
            format!("a path inside folders ({} is a file)", a.display()),
        )
        .into()),
        _ => Ok(()),
    }
}

/// Whether a figure file (given with `flag`) is SVG (`true`) or PNG (`false`), from its
/// extension; any other is an input error naming the flag.
pub fn figure_format(flag: &str, path: &Path) -> anyhow::Result<bool> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => Ok(true),
        Some("png") => Ok(false),
        other => Err(InputError(format!(
            "invalid {flag} = {}: extension {:?}, expected .svg or .png",
            path.display(),
            other.unwrap_or("")
        ))
        .into()),
    }
}

/// Write a figure as SVG or PNG, chosen by the file's extension (callers check it with
/// [`figure_format`] before any work, under their flag's name).
pub fn write_figure(fig: &Figure, path: &Path) -> anyhow::Result<()> {
    if figure_format("figure", path)? {
        fig.write_svg(path)
    } else {
        fig.write_png(path)
    }
    .with_context(writing("the figure"))
}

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

/// Check, before any work, that `path` (given with `flag`) can be written as a file
/// ([`qcar::io::writable`]: not a directory, inside folders, in a folder where a file
/// can be made). A failure is an input error naming the flag.
pub fn output_file(flag: &str, path: &Path) -> anyhow::Result<()> {
    qcar::io::writable(flag, path)?;
    Ok(())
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
    Ok(qcar::io::inside_folders(flag, path)?)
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

//! One module per subcommand.

pub mod bench;
pub mod frf;
pub mod modes;
pub mod presets;
pub mod road;
pub mod run;
pub mod study;
pub mod sweep;
pub mod vehicle;

use crate::{EXIT_FAILURE, EXIT_USAGE};
use qcar::road::RoadSpec;
use std::fmt;
use std::path::Path;

/// Input errors (bad values, unreadable or unparsable input files) exit with 2; failures
/// while computing or writing exit with 1.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    for c in e.chain() {
        if let Some(q) = c.downcast_ref::<qcar::Error>() {
            if matches!(q, qcar::Error::Invalid { .. } | qcar::Error::Parse { .. }) {
                return EXIT_USAGE;
            }
        }
        if c.downcast_ref::<InputError>().is_some() {
            return EXIT_USAGE;
        }
    }
    EXIT_FAILURE
}

/// An input problem found by the program itself, such as an unreadable scenario file.
#[derive(Debug)]
pub struct InputError(pub String);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Read a text input file; failure is an input error.
pub fn read_input(path: &Path) -> anyhow::Result<String> {
    qcar::io::read_text(path, qcar::io::MAX_INPUT_BYTES)
        .map_err(|e| InputError(format!("cannot read {}: {e}", path.display())).into())
}

/// Parse `KIND[:key=value,key=value...]` into a road description, through the same
/// deserialiser and validation as a scenario file's `[road]` table.
pub fn parse_road(text: &str) -> anyhow::Result<RoadSpec> {
    let (kind, rest) = text.split_once(':').unwrap_or((text, ""));
    let mut table = toml::Table::new();
    table.insert("type".into(), toml::Value::String(kind.trim().to_string()));
    for pair in rest.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').ok_or_else(|| {
            InputError(format!(
                "invalid --road parameter {pair:?}: expected key=value, as in --road step:height=0.1,time=0.5"
            ))
        })?;
        if table
            .insert(k.trim().to_string(), toml_value(v.trim()))
            .is_some()
        {
            return Err(InputError(format!(
                "invalid --road {text:?}: {} is given twice; give each parameter once",
                k.trim()
            ))
            .into());
        }
    }
    let spec: RoadSpec = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| {
            InputError(format!("invalid --road {text:?}: {}", e.message()))
        })?;
    Ok(spec)
}

/// A flag value as a TOML value: integer, float, boolean, else string.
fn toml_value(v: &str) -> toml::Value {
    if let Ok(i) = v.parse::<i64>() {
        toml::Value::Integer(i)
    } else if let Ok(f) = v.parse::<f64>() {
        toml::Value::Float(f)
    } else if let Ok(b) = v.parse::<bool>() {
        toml::Value::Boolean(b)
    } else {
        toml::Value::String(v.trim_matches('"').to_string())
    }
}

/// Parse `NAME=VALUE` for `--set`.
pub fn parse_assignment(s: &str) -> Result<(String, f64), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got {s:?}"))?;
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("value of {} must be a number, got {:?}", k.trim(), v.trim()))?;
    Ok((k.trim().to_string(), v))
}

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

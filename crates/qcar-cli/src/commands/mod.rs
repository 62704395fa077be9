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

/// The road of a `--road` flag.
pub fn parse_road(text: &str) -> anyhow::Result<RoadSpec> {
    Ok(RoadSpec::parse(text)?)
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


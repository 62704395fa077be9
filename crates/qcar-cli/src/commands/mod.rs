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

pub use crate::errors::InputError;
use qcar::road::RoadSpec;
use std::path::Path;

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

//! One module per subcommand.

pub mod bench;
pub mod explore;
pub mod fit;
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
use qcar::{Overrides, Scenario};
use std::path::Path;

/// Read a text input file; failure is an input error.
pub fn read_input(path: &Path) -> anyhow::Result<String> {
    qcar::input::read_text(path, qcar::input::MAX_INPUT_BYTES)
        .map_err(|e| InputError(format!("cannot read {}: {e}", path.display())).into())
}

/// Read and parse a scenario file; an unreadable one is an input error. Its element
/// tables' files are named from its folder, as [`Scenario::from_file`] reads them.
pub fn read_scenario(path: &Path) -> anyhow::Result<Scenario> {
    let mut s = Scenario::from_toml(&read_input(path)?, &path.display().to_string())?;
    if let Some(dir) = path.parent() {
        s.vehicle.resolve_files(dir);
    }
    Ok(s)
}

/// The scenario of a file (the default one without), with the flags' overrides applied;
/// not yet validated.
pub fn scenario(file: Option<&Path>, overrides: &Overrides) -> anyhow::Result<Scenario> {
    let mut s = match file {
        Some(p) => read_scenario(p)?,
        None => Scenario::default(),
    };
    apply(overrides, &mut s)?;
    Ok(s)
}

/// Apply the flags' overrides to `s`. The library's one error here, an unknown vehicle
/// parameter, is named by the flag that gave it.
pub fn apply(overrides: &Overrides, s: &mut Scenario) -> anyhow::Result<()> {
    overrides.apply(s).map_err(|e| e.for_field("--set"))?;
    Ok(())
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

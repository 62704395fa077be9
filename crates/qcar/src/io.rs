//! Writing results: atomic file replacement, CSV time series (of responses and of
//! roads) and JSON summaries.

use crate::error::Error;
use crate::response::{Response, Signal};
use crate::road::RandomProfile;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Write a file atomically: `fill` writes into a temporary file beside `path`, which then
/// replaces `path` in one rename. Readers never see a half-written file, and a failure
/// leaves any previous file untouched.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<(), Error>
where
    F: FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
{
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(d) = dir {
        std::fs::create_dir_all(d).map_err(io)?;
    }
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = path.with_file_name(format!(".{file_name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Largest scenario, sweep or study file read (64 MiB: far beyond any real one).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Read a text file of at most `max_bytes`: a larger file, or an endless one such as
/// `/dev/zero`, is an error of kind `InvalidData` instead of exhausting memory.
pub fn read_text(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    use std::io::Read;
    let mut text = String::new();
    File::open(path)?
        .take(max_bytes.saturating_add(1))
        .read_to_string(&mut text)?;
    if text.len() as u64 > max_bytes {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {max_bytes} bytes"),
        ));
    }
    Ok(text)
}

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

/// Write an ISO 8608 profile as CSV: a header `distance [m],elevation [m]`, then one row
/// per grid point.
pub fn write_profile_csv(p: &RandomProfile, w: &mut impl Write) -> std::io::Result<()> {
    writeln!(w, "distance [m],elevation [m]")?;
    for (j, v) in p.values.iter().enumerate() {
        writeln!(w, "{},{v}", j as f64 * p.dx)?;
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
/// r.m.s. of every signal.
pub fn summary_json(r: &Response, name: Option<&str>) -> serde_json::Value {
    serde_json::json!({
        "name": name,
        "model": r.model,
        "road": r.road,
        "solver": r.solver,
        "solver_stats": r.stats,
        "samples": r.len(),
        "duration_s": r.time.last().copied().unwrap_or(0.0),
        "signals": r.summaries(),
    })
}

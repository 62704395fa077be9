//! Reading input files, bounded: the lowest layer of the library, which roads (measured
//! profiles), scenarios and the other crates' files all read through.

use std::fs::File;
use std::path::Path;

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

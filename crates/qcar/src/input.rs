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

/// Deserialise a struct only from a table (a map), for `#[serde(deserialize_with)]` on
/// table fields. Serde's derived structs also accept a sequence, filling the fields in
/// order, so that without this `vehicle = ["bus"]` in a TOML file would be read as
/// `[vehicle] preset = "bus"` and `solver = []` as the default solver.
pub fn table<'de, D, T>(deserializer: D) -> Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    struct OnlyMap<T>(std::marker::PhantomData<T>);
    impl<'de, T: serde::Deserialize<'de>> serde::de::Visitor<'de> for OnlyMap<T> {
        type Value = T;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
            T::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    deserializer.deserialize_map(OnlyMap(std::marker::PhantomData))
}

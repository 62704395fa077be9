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

/// Rows of two numbers from CSV text: one `a,b` pair per line, blank lines and lines
/// starting with `#` skipped, a UTF-8 byte-order mark dropped, and a first line none of
/// whose cells is a number taken as a header (one with a number and a typo, `0,O.05`, is
/// an error naming the line). `names` are the two columns' names and `unit` the first's,
/// for messages; with `increasing` the first column must strictly increase (a table),
/// else the rows may come in any order (measurements). Errors are
/// [`crate::Error::Parse`] with `origin:line`.
pub fn parse_pairs(
    text: &str,
    origin: &Path,
    names: [&str; 2],
    unit: &str,
    increasing: bool,
) -> Result<(Vec<f64>, Vec<f64>), crate::Error> {
    let err = |line: usize, message: String| crate::Error::Parse {
        origin: format!("{}:{line}", origin.display()),
        message,
    };
    let (mut x, mut y): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut seen_data_or_header = false;
    // A byte-order mark (spreadsheets write one) is not part of the first cell.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let nums: Vec<Result<f64, _>> = cells.iter().map(|c| c.parse::<f64>()).collect();
        // A header names columns: no cell of it is a number. A first row with one
        // number and one typo (`0,O.05`) is data with an error, reported below.
        if !seen_data_or_header && nums.iter().all(Result::is_err) {
            seen_data_or_header = true;
            continue;
        }
        seen_data_or_header = true;
        if cells.len() != 2 {
            return Err(err(
                line_no,
                format!(
                    "expected 2 columns ({},{}), found {}",
                    names[0],
                    names[1],
                    cells.len()
                ),
            ));
        }
        let mut v = [0.0; 2];
        for (k, (cell, n)) in cells.iter().zip(nums).enumerate() {
            let name = names[k];
            v[k] = n.map_err(|_| err(line_no, format!("{name} {cell:?} is not a number")))?;
            if !v[k].is_finite() {
                return Err(err(line_no, format!("{name} {cell} is not finite")));
            }
        }
        if let Some(&last) = x.last().filter(|_| increasing) {
            let first = names[0];
            if v[0] == last {
                return Err(err(
                    line_no,
                    format!(
                        "duplicate {first} {} {unit} ({first} must strictly increase)",
                        v[0]
                    ),
                ));
            }
            if v[0] < last {
                return Err(err(
                    line_no,
                    format!(
                        "{first} {} {unit} is less than the previous {last} {unit} (rows must be sorted by {first})",
                        v[0]
                    ),
                ));
            }
        }
        x.push(v[0]);
        y.push(v[1]);
    }
    if x.len() < 2 {
        return Err(crate::Error::Parse {
            origin: origin.display().to_string(),
            message: format!(
                "at least 2 rows of {},{} are needed; found {}",
                names[0],
                names[1],
                x.len()
            ),
        });
    }
    Ok((x, y))
}

/// [`table`] for an optional table field (`#[serde(default, deserialize_with)]`): a
/// table present is `Some`.
pub fn some_table<'de, D, T>(deserializer: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    table(deserializer).map(Some)
}

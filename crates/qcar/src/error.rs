//! The library's error type.

use crate::solver::SolveError;
use std::path::PathBuf;

/// Everything that can go wrong in qcar's library.
///
/// The variants carry typed fields, so that each front end can word them in its own
/// language: the library names fields as a scenario file does (`vehicle.ms`,
/// `solver.step`, `road.speed`), never a flag or a keyword argument.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A value that is not allowed, named by its field.
    #[error("invalid {field} = {value}: expected {allowed}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `vehicle.ms` or `solver.step`.
        field: String,
        /// The value as given.
        value: Value,
        /// What would have been accepted.
        allowed: Allowed,
    },
    /// A scenario or data file that could not be parsed.
    #[error("{origin}: {}", clip(message, MAX_MESSAGE))]
    Parse {
        /// Where the text came from (a path, or `<string>`).
        origin: String,
        /// The parser's message, with line and column where known.
        message: String,
    },
    /// The quarter car's state became non-finite or physically absurd.
    #[error(
        "simulation diverged at t = {t:.6} s: x1 = {:.4e} m, v1 = {:.4e} m/s, x2 = {:.4e} m, v2 = {:.4e} m/s \
         (outside |value| <= {bound}); the model is unstable for this input, or the step is too large",
        state[0], state[1], state[2], state[3]
    )]
    Diverged {
        /// Time of the first bad state, s.
        t: f64,
        /// The state `[x1, v1, x2, v2]` there.
        state: [f64; 4],
        /// The bound that was exceeded (m or m/s).
        bound: f64,
    },
    /// A computed figure overflowed (or is undefined): no output may hold it.
    #[error(
        "{quantity} is not a finite number ({value}): the inputs are too large or too small \
         for double precision"
    )]
    NonFinite {
        /// What was computed, e.g. `comfort.vdv` or `mode 1 damping ratio`.
        quantity: String,
        /// The value it came out as (`inf`, `NaN`).
        value: f64,
    },
    /// The solver could not complete.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// An existing output cannot be continued: it was not written by the same run.
    #[error("{} cannot be continued: it was not written by the same run ({differs})", path.display())]
    NotResumable {
        /// The existing output.
        path: PathBuf,
        /// What differs between it and this run.
        differs: String,
    },
    /// An output that another run is writing (it holds the output's lock): two runs
    /// writing one file would mix or lose their results.
    #[error("{} is being written by another run{}", path.display(), pid.map(|p| format!(" (process {p})")).unwrap_or_default())]
    InUse {
        /// The output.
        path: PathBuf,
        /// The process writing it, when it could be read from the lock.
        pid: Option<u32>,
    },
    /// A vehicle element that this way of running cannot model (the polynomial
    /// [`crate::Simulation`], and so the batch engine, take polynomial laws only).
    #[error("{field}: {element} is not supported here (polynomial force laws only)")]
    Unsupported {
        /// The table that holds it, e.g. `vehicle.damper`.
        field: String,
        /// The element and its type, e.g. `damper.table`.
        element: String,
    },
    /// Reading or writing a file failed.
    // The cause is the error's source, so it is not repeated in the message.
    #[error("file {}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl Error {
    /// `true` for errors in what was given (values, files that do not parse, outputs
    /// that cannot be continued or that another run is writing), as opposed to failures
    /// while computing or writing.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Error::Invalid { .. }
                | Error::Parse { .. }
                | Error::Unsupported { .. }
                | Error::NotResumable { .. }
                | Error::InUse { .. }
        )
    }

    /// The same error about `field` instead, for front ends that name the place a
    /// value came from (`Error::Invalid` only; any other error is returned as it is).
    pub fn for_field(self, field: impl Into<String>) -> Self {
        match self {
            Error::Invalid { value, allowed, .. } => Error::Invalid {
                field: field.into(),
                value,
                allowed,
            },
            other => other,
        }
    }

    /// The field an [`Error::Invalid`] names.
    pub fn field(&self) -> Option<&str> {
        match self {
            Error::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// Longest echo of a given value or parser message, in characters: longer ones are cut
/// with their length stated, so that a huge input never floods the terminal.
pub const MAX_ECHO: usize = 200;
/// Longest parser message shown, in characters.
const MAX_MESSAGE: usize = 2000;

/// `text` cut to `max` characters, with the full length said when it was cut.
fn clip(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        text.to_string()
    } else {
        let head: String = text.chars().take(max).collect();
        format!("{head}... ({n} characters in all)")
    }
}

/// A value as given, for messages.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Value {
    /// A number.
    Number(f64),
    /// A whole number.
    Integer(i128),
    /// Anything else, as written (a name, a path, a list).
    Text(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Number(v) => f.write_str(&number(*v)),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Text(t) => {
                let t = match shorten(t) {
                    Some(short) => short,
                    // An empty value would read `x = : expected ...`.
                    None if t.is_empty() => "\"\" (empty)".to_string(),
                    None => t.clone(),
                };
                f.write_str(&clip(&t, MAX_ECHO))
            }
        }
    }
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Number(v)
    }
}

macro_rules! integer_values {
    ($($t:ty),*) => {$(
        impl From<$t> for Value {
            fn from(v: $t) -> Self {
                Value::Integer(v as i128)
            }
        }
    )*};
}
integer_values!(i32, i64, u32, u64, usize);

impl From<&usize> for Value {
    fn from(v: &usize) -> Self {
        Value::Integer(*v as i128)
    }
}

impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::Text(v.to_string())
    }
}

impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::Text(v)
    }
}

impl From<&String> for Value {
    fn from(v: &String) -> Self {
        Value::Text(v.clone())
    }
}

impl From<std::path::Display<'_>> for Value {
    fn from(v: std::path::Display<'_>) -> Self {
        Value::Text(v.to_string())
    }
}

impl From<std::fmt::Arguments<'_>> for Value {
    fn from(v: std::fmt::Arguments<'_>) -> Self {
        Value::Text(v.to_string())
    }
}

/// What a field accepts, for messages.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Allowed {
    /// A finite number greater than zero.
    Positive,
    /// A finite number.
    Finite,
    /// A number from `low` to `high`, both included.
    Range {
        /// Smallest allowed value.
        low: f64,
        /// Largest allowed value.
        high: f64,
    },
    /// One of these names.
    OneOf(Vec<String>),
    /// Described in words.
    Text(String),
}

impl std::fmt::Display for Allowed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Allowed::Positive => f.write_str("a finite number > 0"),
            Allowed::Finite => f.write_str("a finite number"),
            Allowed::Range { low, high } => {
                write!(f, "a number from {} to {}", number(*low), number(*high))
            }
            Allowed::OneOf(names) => write!(f, "one of {}", names.join(", ")),
            Allowed::Text(t) => f.write_str(&compact_numbers(t)),
        }
    }
}

impl From<&str> for Allowed {
    fn from(v: &str) -> Self {
        Allowed::Text(v.to_string())
    }
}

impl From<String> for Allowed {
    fn from(v: String) -> Self {
        Allowed::Text(v)
    }
}

/// Shorthand for [`Error::Invalid`]. Numbers printed in full, in `value` or in
/// `allowed`, are shown in their shortest form ([`number`]): `1e-300`, not three hundred
/// digits; a long value is cut ([`MAX_ECHO`]).
pub fn invalid(
    field: impl Into<String>,
    value: impl Into<Value>,
    allowed: impl Into<Allowed>,
) -> Error {
    Error::Invalid {
        field: field.into(),
        value: value.into(),
        allowed: allowed.into(),
    }
}

/// `v` when it is finite and > 0, else an [`Error::Invalid`] naming `field`.
pub fn positive(field: impl Into<String>, v: f64) -> Result<f64, Error> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, Allowed::Positive))
    }
}

/// `v` when it is finite, else an [`Error::Invalid`] naming `field`.
pub fn finite(field: impl Into<String>, v: f64) -> Result<f64, Error> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, v, Allowed::Finite))
    }
}

/// Every `(quantity, value)` finite, else an [`Error::NonFinite`] naming the first that
/// is not.
pub fn all_finite<'a>(values: impl IntoIterator<Item = (&'a str, f64)>) -> Result<(), Error> {
    match values.into_iter().find(|(_, v)| !v.is_finite()) {
        Some((quantity, value)) => Err(Error::NonFinite {
            quantity: quantity.to_string(),
            value,
        }),
        None => Ok(()),
    }
}

/// `text` with every number that is printed in full and long ([`shorten`]) in its
/// shortest form, so messages built with `{}` from any value stay readable.
fn compact_numbers(text: &str) -> String {
    text.split(' ')
        .map(|word| {
            let start = word
                .find(|c: char| c != '(' && c != '[')
                .unwrap_or(word.len());
            let core = word[start..].trim_end_matches([',', ';', ':', ')', ']']);
            let end = start + core.len();
            match shorten(core) {
                Some(short) => format!("{}{short}{}", &word[..start], &word[end..]),
                None => word.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The shortest form of a number printed in full (`1e300` for its 301 digits), or
/// `None` when `text` is not such a number: long decimals, and digit strings longer than
/// any 64-bit integer's (shorter ones are kept as written, exactly).
fn shorten(text: &str) -> Option<String> {
    let digits = text
        .trim_start_matches('-')
        .bytes()
        .all(|b| b.is_ascii_digit());
    let long = if digits {
        text.len() > 20
    } else {
        text.len() > 17
    };
    if !long {
        return None;
    }
    text.parse::<f64>().ok().map(number)
}

/// A number for messages: as Rust prints it (the shortest text that reads back to the
/// same value), in exponent form when that would be long (`1e300`, `2.5e-12`).
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

//! The library's error type.

use crate::solver::SolveError;
use std::fmt::Display;
use std::path::PathBuf;

/// Everything that can go wrong in qcar's library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value that is not allowed, named by its field.
    #[error("invalid {field} = {value}: expected {allowed}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `vehicle.ms` or `--step`.
        field: String,
        /// The value as given.
        value: String,
        /// What would have been accepted.
        allowed: String,
    },
    /// A scenario or data file that could not be parsed.
    #[error("{origin}: {message}")]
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
    /// The solver could not complete.
    #[error(transparent)]
    Solve(#[from] SolveError),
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

/// Shorthand for [`Error::Invalid`]. Numbers printed in full, in `value` or in
/// `allowed`, are shown in their shortest form ([`number`]): `1e-300`, not three hundred
/// digits.
pub fn invalid(field: impl Into<String>, value: impl Display, allowed: impl Into<String>) -> Error {
    let value = value.to_string();
    let value = match shorten(&value) {
        Some(short) => short,
        // An empty value would read `x = : expected ...`.
        None if value.is_empty() => "\"\" (empty)".to_string(),
        None => value,
    };
    Error::Invalid {
        field: field.into(),
        value,
        allowed: compact_numbers(&allowed.into()),
    }
}

/// `v` when it is finite and > 0, else an [`Error::Invalid`] naming `field`.
pub fn positive(field: impl Into<String>, v: f64) -> Result<f64, Error> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, "a finite number > 0"))
    }
}

/// `v` when it is finite, else an [`Error::Invalid`] naming `field`.
pub fn finite(field: impl Into<String>, v: f64) -> Result<f64, Error> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, v, "a finite number"))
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

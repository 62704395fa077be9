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

/// Shorthand for [`Error::Invalid`].
pub fn invalid(field: impl Into<String>, value: impl Display, allowed: impl Into<String>) -> Error {
    Error::Invalid {
        field: field.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

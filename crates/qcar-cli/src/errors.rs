//! How the program words the library's errors, and which exit code each gets.
//!
//! The library names fields as a scenario file does and never a flag; the few errors
//! whose remedy is a flag of this program are worded here.

use crate::{EXIT_FAILURE, EXIT_USAGE};
use std::error::Error as StdError;
use std::fmt;

/// An input problem found by the program itself, such as an unreadable scenario file.
#[derive(Debug)]
pub struct InputError(pub String);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// The library error `e` is, or wraps without a message of its own.
fn library<'a>(e: &'a (dyn StdError + 'static)) -> Option<&'a qcar::Error> {
    if let Some(q) = e.downcast_ref::<qcar::Error>() {
        return Some(q);
    }
    match e.downcast_ref::<qcar_study::StudyError>() {
        Some(qcar_study::StudyError::Qcar(q)) => return Some(q),
        Some(qcar_study::StudyError::Figure(qcar_present::figure::FigureError::Write(q))) => {
            return Some(q)
        }
        _ => {}
    }
    match e.downcast_ref::<qcar_present::figure::FigureError>() {
        Some(qcar_present::figure::FigureError::Write(q)) => Some(q),
        _ => None,
    }
}

/// Input errors (bad values, unreadable or unparsable input files, an output that
/// cannot be resumed or that another sweep is writing) exit with 2; failures while computing or writing exit with 1.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    for c in e.chain() {
        if library(c).is_some_and(qcar::Error::is_input) || c.downcast_ref::<InputError>().is_some()
        {
            return EXIT_USAGE;
        }
    }
    EXIT_FAILURE
}

/// A library error in this program's words, where they differ from the library's.
fn worded(q: &qcar::Error) -> Option<String> {
    match q {
        qcar::Error::NotResumable { path, differs } => Some(format!(
            "invalid --resume = {}: expected a file written by the same sweep ({differs})",
            path.display()
        )),
        qcar::Error::InUse { path, pid } => Some(format!(
            "{} is being written by another qcar sweep{}: wait for it to end, or write to \
             another file (-o)",
            path.display(),
            pid.map(|p| format!(" (process {p})")).unwrap_or_default()
        )),
        qcar::Error::Unsupported { field, element } => Some(format!(
            "the batch engine supports polynomial laws only; `{element}` (in {field}) needs \
             `qcar run` (or `qcar study`, `modes`, `frf`)"
        )),
        _ => None,
    }
}

/// The whole message of `e`: each cause after the one it explains, as `{e:#}` writes
/// it, with the library's errors in this program's words.
pub fn message(e: &anyhow::Error) -> String {
    let mut parts = Vec::new();
    for c in e.chain() {
        match library(c).and_then(worded) {
            Some(w) => {
                parts.push(w);
                // The worded error says all its causes would.
                break;
            }
            None => parts.push(c.to_string()),
        }
    }
    parts.join(": ")
}

//! Checking a file being resumed against the plan: its rows' parameter values, then the
//! plan record stored with it.

use crate::plan::Plan;
use crate::value::Value;
use qcar::error::Error;
use std::fmt;
use std::path::Path;

/// What a resumed file is checked against: the plan's parameter values of each case, and
/// the verdict on the plan record stored with the file. Rows are checked first, so a
/// changed design is reported by the first case it changes (with the record's
/// difference, when it names one); a record that differs while every row agrees (a
/// changed base) is reported by [`Expected::finish`].
pub(super) struct Expected<'p> {
    plan: &'p Plan,
    pub(super) values: Vec<Value>,
    verdict: Result<(), String>,
    hint: Option<String>,
}

impl<'p> Expected<'p> {
    /// `record`: the plan record stored with the file, `None` if there is none, for
    /// `missing`'s reason.
    pub(super) fn new(plan: &'p Plan, record: Option<&str>, missing: &str) -> Self {
        let (verdict, hint) = match record.map(|r| plan.fingerprint().check(r)) {
            None => (Err(missing.to_string()), None),
            Some(Ok(())) => (Ok(()), None),
            // A difference of hashes (a grid's or list's values) says less than the row.
            Some(Err(m)) => (
                Err(m.reason),
                m.difference.filter(|d| !d.contains("fnv1a64")),
            ),
        };
        Self {
            plan,
            values: Vec::new(),
            verdict,
            hint,
        }
    }

    /// The values of case `case`; an error if the plan has no such case.
    pub(super) fn of(&mut self, path: &Path, case: usize) -> Result<&[Value], Error> {
        let total = self.plan.design.len();
        if case >= total {
            return Err(not_resumable(
                path,
                format_args!("it holds case {case}, but this sweep has {total} cases"),
            ));
        }
        self.plan.design.case(case, &mut self.values);
        Ok(&self.values)
    }

    /// The error for case `case`'s parameter `j` read as `file` where the plan has
    /// another value.
    pub(super) fn differs(
        &self,
        path: &Path,
        case: usize,
        j: usize,
        file: impl fmt::Display,
    ) -> Error {
        let name = self.plan.design.params()[j].name();
        let hint = match &self.hint {
            Some(h) => format!("; its plan record too: {h}"),
            None => String::new(),
        };
        not_resumable(
            path,
            format_args!(
                "case {case} has {name} = {file} in the file, {} in this sweep: the design \
                 differs (another seed, grid, list or range){hint}",
                self.values[j]
            ),
        )
    }

    /// Every row agreed: the verdict on the plan record.
    pub(super) fn finish(self, path: &Path) -> Result<(), Error> {
        self.verdict.map_err(|why| not_resumable(path, why))
    }
}

/// The error for a file that resuming cannot continue, saying what differs.
pub(super) fn not_resumable(path: &Path, why: impl fmt::Display) -> Error {
    Error::NotResumable {
        path: path.to_path_buf(),
        differs: why.to_string(),
    }
}

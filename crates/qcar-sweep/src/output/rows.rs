//! The rows a run hands over ([`Rows`], each case's [`Outcome`]) and the cells read
//! back from a file ([`Cell`]).

use super::number::push_number;
use crate::value::Value;
use qcar_batch::Metrics;
use std::borrow::Cow;
use std::fmt;

/// How one case ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Outcome {
    /// It ran to the end: its metrics.
    Done(Metrics),
    /// It diverged at time `t`, s (NaN if the solver gave no time).
    Diverged {
        /// Time of divergence, s.
        t: f64,
    },
}

impl Outcome {
    /// The `status` column: `ok` (borrowed: no allocation for the common row), or
    /// `diverged at t = T s`.
    pub fn status(&self) -> Cow<'static, str> {
        match self {
            Outcome::Done(_) => Cow::Borrowed("ok"),
            Outcome::Diverged { t } => Cow::Owned(format!("diverged at t = {t} s")),
        }
    }
}

/// Consecutive finished cases, in case order: what the runner hands over per chunk.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rows {
    first: usize,
    params: usize,
    values: Vec<Value>,
    outcomes: Vec<Outcome>,
}

impl Rows {
    /// `len` rows, the first case `first`, each with `params` parameter values, all to
    /// be filled in through [`Rows::slices_mut`] (until then each row is a case diverged
    /// at an unknown time, with zero parameter values).
    pub(crate) fn placeholders(first: usize, params: usize, len: usize) -> Self {
        Self {
            first,
            params,
            values: vec![Value::Num(0.0); len * params],
            outcomes: vec![Outcome::Diverged { t: f64::NAN }; len],
        }
    }

    /// The rows in runs of `slice` (the last may be shorter): for each, its first case and
    /// its parameter values and outcomes to fill in.
    pub(crate) fn slices_mut(
        &mut self,
        slice: usize,
    ) -> Vec<(usize, &mut [Value], &mut [Outcome])> {
        let slice = slice.max(1);
        let mut out = Vec::with_capacity(self.len().div_ceil(slice));
        let (mut values, mut outcomes) = (&mut self.values[..], &mut self.outcomes[..]);
        let mut first = self.first;
        while !outcomes.is_empty() {
            let k = slice.min(outcomes.len());
            let (v, v_rest) = values.split_at_mut(k * self.params);
            let (o, o_rest) = outcomes.split_at_mut(k);
            out.push((first, v, o));
            (values, outcomes, first) = (v_rest, o_rest, first + k);
        }
        out
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.outcomes.len()
    }

    /// `true` when there is no row.
    pub fn is_empty(&self) -> bool {
        self.outcomes.is_empty()
    }

    /// Case number of the first row.
    pub fn first(&self) -> usize {
        self.first
    }

    /// Row `k`: its case number, parameter values and outcome.
    pub fn row(&self, k: usize) -> (usize, &[Value], &Outcome) {
        (
            self.first + k,
            &self.values[k * self.params..(k + 1) * self.params],
            &self.outcomes[k],
        )
    }

    /// The rows, in order, as [`Rows::row`] gives them.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &[Value], &Outcome)> + '_ {
        (0..self.len()).map(|k| self.row(k))
    }

    /// Cases that diverged.
    pub fn failed(&self) -> usize {
        self.outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::Diverged { .. }))
            .count()
    }
}

/// One value read back from a sweep file.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Cell<'a> {
    /// Empty (a failed case's metric).
    Null,
    /// A whole number (the case number, a seed).
    Int(i64),
    /// A number.
    Num(f64),
    /// Text: a name, a status, or (from CSV) a value not yet parsed.
    Text(&'a str),
}

impl Cell<'_> {
    /// The value as a number, if it is one (CSV text is parsed).
    pub fn number(&self) -> Option<f64> {
        match self {
            Cell::Int(i) => Some(*i as f64),
            Cell::Num(x) => Some(*x),
            Cell::Text(s) => s.parse().ok(),
            Cell::Null => None,
        }
    }
}

impl fmt::Display for Cell<'_> {
    /// As the CSV writes it (empty for [`Cell::Null`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cell::Null => Ok(()),
            Cell::Int(i) => write!(f, "{i}"),
            Cell::Num(x) => {
                let mut text = String::new();
                push_number(&mut text, *x);
                f.write_str(&text)
            }
            Cell::Text(s) => f.write_str(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fill the placeholders slice by slice: parameter value = case number, outcome =
    /// diverged at the case number.
    fn filled(first: usize, params: usize, len: usize, slice: usize) -> (Rows, Vec<usize>) {
        let mut rows = Rows::placeholders(first, params, len);
        let mut starts = Vec::new();
        for (lo, values, outcomes) in rows.slices_mut(slice) {
            starts.push(lo);
            assert_eq!(values.len(), outcomes.len() * params);
            for (k, o) in outcomes.iter_mut().enumerate() {
                let case = lo + k;
                values[k * params..(k + 1) * params].fill(Value::Num(case as f64));
                *o = Outcome::Diverged { t: case as f64 };
            }
        }
        (rows, starts)
    }

    #[test]
    fn slices_cover_every_row_once_in_order() {
        let (rows, starts) = filled(100, 2, 1030, 512);
        assert_eq!(starts, [100, 612, 1124]);
        assert_eq!(rows.len(), 1030);
        for (case, values, outcome) in rows.iter() {
            assert_eq!(values, [Value::Num(case as f64); 2]);
            assert_eq!(*outcome, Outcome::Diverged { t: case as f64 });
        }
        // Exactly divisible, and fewer rows than a slice.
        assert_eq!(filled(0, 1, 1024, 512).1, [0, 512]);
        assert_eq!(filled(7, 3, 5, 512).1, [7]);
    }

    #[test]
    fn slices_work_without_parameters_and_without_rows() {
        let (rows, starts) = filled(3, 0, 10, 4);
        assert_eq!(starts, [3, 7, 11]);
        assert_eq!(
            rows.iter().map(|(c, v, _)| (c, v.len())).last(),
            Some((12, 0))
        );
        assert!(filled(0, 2, 0, 512).1.is_empty());
        // A zero slice is taken as one row per slice rather than looping forever.
        assert_eq!(filled(0, 1, 3, 0).1, [0, 1, 2]);
    }
}

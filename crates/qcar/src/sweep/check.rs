//! Checking a plan's values before any case runs.
//!
//! A grid may hold billions of cases, so not every one is checked; instead:
//! - every value of every axis, with the other axes at their first values, under every
//!   road type the grid uses (a value that is wrong for one kind of road is found);
//! - every corner of the box spanned by the numeric road axes (the smallest and largest
//!   value of each), under every road type: the limits that tie road fields together
//!   (an ISO 8608 band `n_min < n_max`, its grid size `length * n_max`) are monotone, so
//!   a combination breaking one is found at a corner.
//!
//! A sampled design is checked the same way with the ends of its ranges, and a list
//! row by row. Roads are validated without synthesising profiles.

use super::param::{self, Param, Value};
use super::road::Domain;
use super::{Design, Plan};
use crate::error::Error;

/// Most numeric road axes whose corners are checked (2^10 combinations per road type).
const MAX_CORNER_AXES: usize = 10;

impl Plan {
    /// Check the design's values against the base case; see the module docs.
    pub(super) fn check_values(&self) -> Result<(), Error> {
        let params = self.design.params();
        let (section, axes): (&str, Vec<Vec<Value>>) = match &self.design {
            Design::Grid { values, .. } => ("grid", values.clone()),
            Design::Sample { ranges, .. } => (
                "sample",
                params
                    .iter()
                    .zip(ranges)
                    .map(|(p, r)| {
                        r.iter()
                            .map(|&x| match p.domain() {
                                // Design::validate has checked that the ends are seeds.
                                Domain::Integer => Value::Int(x as u64),
                                _ => Value::Num(x),
                            })
                            .collect()
                    })
                    .collect(),
            ),
            Design::List { rows, .. } => {
                for (i, row) in rows.iter().enumerate() {
                    self.check_row(&format!("list.rows[{i}]"), row, None, false)?;
                }
                return Ok(());
            }
        };
        let ty = params.iter().position(|p| *p == Param::ROAD_TYPE);
        let types: Vec<Option<Value>> = match ty {
            Some(t) => axes[t].iter().map(|v| Some(*v)).collect(),
            None => vec![None],
        };
        let first: Vec<Value> = axes.iter().map(|a| a[0]).collect();
        let corner_axes: Vec<usize> = (0..params.len())
            .filter(|&j| params[j].is_road() && Some(j) != ty && numeric(&axes[j]).is_some())
            .take(MAX_CORNER_AXES)
            .collect();
        for t in &types {
            let mut row = first.clone();
            if let (Some(k), Some(v)) = (ty, t) {
                row[k] = *v;
            }
            self.check_row(section, &row, ty, false)?;
            for (j, values) in axes.iter().enumerate() {
                if Some(j) == ty {
                    continue;
                }
                for v in values {
                    let mut r = row.clone();
                    r[j] = *v;
                    self.check_row(section, &r, Some(j), false)?;
                }
            }
            if corner_axes.len() >= 2 {
                for mask in 0..1usize << corner_axes.len() {
                    let mut r = row.clone();
                    for (b, &j) in corner_axes.iter().enumerate() {
                        if let Some((lo, hi)) = numeric(&axes[j]) {
                            r[j] = if mask >> b & 1 == 1 { hi } else { lo };
                        }
                    }
                    self.check_row(section, &r, None, true)?;
                }
            }
        }
        Ok(())
    }

    /// Apply one row of values to the base case and validate the car and the road. An
    /// error is renamed to the design column it concerns, `{section}.{column}`: the
    /// column its field names, else `varied`; without either, `section` itself.
    fn check_row(
        &self,
        section: &str,
        values: &[Value],
        varied: Option<usize>,
        corner: bool,
    ) -> Result<(), Error> {
        let params = self.design.params();
        let mut car = self.car;
        let mut road = self.road.clone();
        param::apply_all(&mut car, &mut road, params, values)
            .and_then(|_| car.validate("vehicle"))
            .and_then(|_| self.roads().check(&road))
            .map_err(|e| match e {
                Error::Invalid {
                    field: inner,
                    value,
                    allowed,
                } => {
                    let named = params.iter().position(|p| names(p, &inner));
                    let col = named.or(varied);
                    let field = match col {
                        Some(c) => format!("{section}.{}", params[c].name()),
                        None => section.to_string(),
                    };
                    let mut allowed = if named.is_some() || inner == "parameter" {
                        allowed
                    } else {
                        format!("{allowed} ({inner})")
                    };
                    if corner {
                        let case: Vec<String> = params
                            .iter()
                            .zip(values)
                            .filter(|(p, _)| p.is_road())
                            .map(|(p, v)| format!("{} = {v}", p.name()))
                            .collect();
                        allowed.push_str(&format!(", in the case {}", case.join(", ")));
                    }
                    Error::Invalid {
                        field,
                        value,
                        allowed,
                    }
                }
                other => other,
            })
    }
}

/// Whether an error's `field` is parameter `p` (`road.length`, `vehicle.ms`, `ms`).
fn names(p: &Param, field: &str) -> bool {
    match p {
        Param::Car(n) => field == *n || field.strip_suffix(n).is_some_and(|f| f.ends_with('.')),
        Param::Road(_) => field == p.name(),
    }
}

/// The smallest and largest of numeric values (`None` for names).
fn numeric(values: &[Value]) -> Option<(Value, Value)> {
    let key = |v: &Value| match v {
        Value::Num(x) => Some(*x),
        Value::Int(i) => Some(*i as f64),
        Value::Name(_) => None,
    };
    let mut lo = *values.first()?;
    let mut hi = lo;
    for v in values {
        let x = key(v)?;
        if x < key(&lo)? {
            lo = *v;
        }
        if x > key(&hi)? {
            hi = *v;
        }
    }
    Some((lo, hi))
}

//! Checking a plan's values before any case runs.
//!
//! A grid may hold billions of cases, so not every one is checked; instead:
//! - every value of every axis, with the other axes at their first values, under every
//!   road type the grid uses (a value that is wrong for one kind of road is found). This
//!   is complete for every rule on one parameter: the car's ([`QuarterCar::validate`]
//!   checks each parameter alone) and most of the road's;
//! - for the rules that tie road fields together ([`COUPLED`]), every combination of the
//!   varied fields each rule involves, under every road type: only those few axes, so
//!   the check stays cheap whatever the number of cases. When a rule's axes hold more
//!   than [`MAX_COMBINATIONS`] combinations, the smallest and largest value of each
//!   axis (the corners of their box) are checked instead, which suffices because every
//!   coupled rule is monotone in each of its fields (see [`COUPLED`]).
//!
//! An evenly spaced axis longer than [`MAX_COMBINATIONS`] is checked at its two ends
//! only (see [`checked`]).
//!
//! A sampled design is checked the same way with the ends of its ranges as the axes:
//! every value it can draw lies in the box whose corners are checked, and by the same
//! monotonicity a draw inside breaks a rule only if a corner does. A list is checked row
//! by row, which is complete. Roads are validated without synthesising profiles.
//!
//! [`QuarterCar::validate`]: qcar::model::QuarterCar::validate

use crate::cache::RoadCache;
use crate::design::{Axis, Design};
use crate::param::{self, Param};
use crate::road::Domain;
use crate::strut::StrutBase;
use crate::value::Value;
use qcar::error::{invalid, number, Error};
use qcar::model::QuarterCar;
use qcar::road::RoadSpec;

/// Road fields whose allowed values depend on each other: one entry per kind of road
/// and rule of its `build`. Each rule is monotone in each of its fields (pushing a field
/// one way can only break it), so on a box of values it is broken somewhere only if it
/// is broken at a corner. No rule ties two car parameters together, nor a car parameter
/// to the road; the step road's and the profile's fields are checked alone.
pub(crate) struct Coupled {
    /// The road kinds with this rule.
    pub kinds: &'static [&'static str],
    /// The fields it involves.
    pub fields: &'static [&'static str],
}

/// Every rule of a road's validation that involves more than one field.
pub(crate) const COUPLED: &[Coupled] = &[
    // `omega = 2 pi speed / wavelength` finite and > 0: it rises with speed and falls
    // with wavelength.
    Coupled {
        kinds: &["sine"],
        fields: &["speed", "wavelength"],
    },
    // The crossing time `length / speed` > 0, and the start (`distance / speed`, or
    // `time`) plus the crossing time finite: both rise with length, distance and time
    // and fall with speed.
    Coupled {
        kinds: &["bump", "pothole", "ramp"],
        fields: &["length", "speed", "distance", "time"],
    },
    // `f_end / f_start` and `f_start / f_end` finite (each rises with one frequency and
    // falls with the other); `max(f_start, f_end) / sweep_time` and
    // `max(f_start, f_end) * sweep_time` finite (both rise with the frequencies; the
    // first falls with sweep_time, the second rises).
    Coupled {
        kinds: &["chirp"],
        fields: &["f_start", "f_end", "sweep_time"],
    },
    // `n_min < n_max` (broken as n_min rises or n_max falls); `length * n_max >= 1`, so
    // the band holds a frequency (broken as either falls); `16 length * n_max <=
    // MAX_GRID` (broken as either rises).
    Coupled {
        kinds: &["iso8608"],
        fields: &["n_min", "n_max", "length"],
    },
];

/// Most combinations of one coupled rule's axes checked one by one (per road type);
/// beyond it, the corners of their box.
pub const MAX_COMBINATIONS: usize = 1 << 12;

/// What a plan's values are checked against: its base case and the run's duration.
pub(crate) struct Values<'a> {
    /// The base case's car.
    pub car: &'a QuarterCar,
    /// The base vehicle's strut elements, when the cases have a strut.
    pub strut: Option<&'a StrutBase>,
    /// The base case's road.
    pub road: &'a RoadSpec,
    /// The design whose values are checked.
    pub design: &'a Design,
    /// The cache the cases' roads are built through.
    pub roads: &'a RoadCache,
    /// Simulated time, s (roads must stay within floating-point range over it).
    pub duration: f64,
}

impl Values<'_> {
    /// Check the design's values against the base case; see the module docs.
    pub(crate) fn check(&self) -> Result<(), Error> {
        let params = self.design.params();
        let (section, axes): (&str, Vec<Vec<Value>>) = match &self.design {
            Design::Grid { values, .. } => ("grid", values.iter().map(checked).collect()),
            Design::Sample { ranges, .. } => (
                "sample.ranges",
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
        for t in &types {
            let mut row = first.clone();
            if let (Some(k), Some(v)) = (ty, t) {
                row[k] = *v;
            }
            // Each axis's values in turn (its first value gives the first row), so an
            // error the first row already shows is put on the column it comes from.
            let mut along = false;
            for (j, values) in axes.iter().enumerate() {
                if Some(j) == ty {
                    continue;
                }
                along = true;
                for v in values {
                    let mut r = row.clone();
                    r[j] = *v;
                    self.check_row(section, &r, Some(j), false)?;
                }
            }
            if !along {
                self.check_row(section, &row, ty, false)?;
            }
            let kind = self.kind_of(&row)?;
            for rule in COUPLED.iter().filter(|c| c.kinds.contains(&kind)) {
                self.check_coupled(section, &row, &axes, rule)?;
            }
        }
        Ok(())
    }

    /// The kind of road of a row (the base road's, unless the row sets `road.type`).
    fn kind_of(&self, row: &[Value]) -> Result<&'static str, Error> {
        let mut road = self.road.clone();
        let mut car: QuarterCar = *self.car;
        for (p, v) in self.design.params().iter().zip(row) {
            if *p == Param::ROAD_TYPE {
                param::apply(&mut car, &mut road, *p, *v)?;
            }
        }
        Ok(road.kind())
    }

    /// Check every combination of the varied fields `rule` involves (the corners of
    /// their box when there are more than [`MAX_COMBINATIONS`]), the other axes at the
    /// values of `row`.
    fn check_coupled(
        &self,
        section: &str,
        row: &[Value],
        axes: &[Vec<Value>],
        rule: &Coupled,
    ) -> Result<(), Error> {
        let params = self.design.params();
        let cols: Vec<usize> = (0..params.len())
            .filter(|&j| matches!(params[j], Param::Road(f) if rule.fields.contains(&f.name)))
            .collect();
        if cols.len() < 2 {
            // One varied field against the base road's others: the per-axis check.
            return Ok(());
        }
        let mut sets: Vec<Vec<Value>> = cols.iter().map(|&j| axes[j].clone()).collect();
        let count = sets.iter().fold(1usize, |n, s| n.saturating_mul(s.len()));
        if count > MAX_COMBINATIONS {
            for s in &mut sets {
                if let Some((lo, hi)) = numeric(s) {
                    *s = vec![lo, hi];
                }
            }
        }
        let mut index = vec![0usize; cols.len()];
        let mut r = row.to_vec();
        loop {
            for (k, &j) in cols.iter().enumerate() {
                r[j] = sets[k][index[k]];
            }
            self.check_row(section, &r, None, true)?;
            // Next combination, the last axis fastest.
            let mut k = cols.len();
            loop {
                if k == 0 {
                    return Ok(());
                }
                k -= 1;
                index[k] += 1;
                if index[k] < sets[k].len() {
                    break;
                }
                index[k] = 0;
            }
        }
    }

    /// Apply one row of values to the base case and validate the car and the road. An
    /// error is renamed to the design column it concerns, `{section}.{column}`: the
    /// column its field names, else `varied`; without either, `section` itself.
    fn check_row(
        &self,
        section: &str,
        values: &[Value],
        varied: Option<usize>,
        combination: bool,
    ) -> Result<(), Error> {
        let params = self.design.params();
        let mut car = *self.car;
        let mut road = self.road.clone();
        param::apply_all(&mut car, &mut road, params, values)
            .and_then(|_| car.validate("vehicle"))
            .and_then(|_| match self.strut {
                Some(s) => s.build(&car, params, values).map(|_| ()),
                None => Ok(()),
            })
            .and_then(|_| self.roads.check(&road))
            .and_then(|_| road.check_horizon("road", self.duration))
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
                        allowed.to_string()
                    } else {
                        format!("{allowed} ({inner})")
                    };
                    if combination {
                        let case: Vec<String> = params
                            .iter()
                            .zip(values)
                            .filter(|(p, _)| p.is_road())
                            .map(|(p, v)| match v {
                                Value::Num(x) => format!("{} = {}", p.name(), number(*x)),
                                _ => format!("{} = {v}", p.name()),
                            })
                            .collect();
                        allowed.push_str(&format!(", in the case {}", case.join(", ")));
                    }
                    invalid(field, value, allowed)
                }
                other => other,
            })
    }
}

/// The values of a grid axis that are checked: every one, except on an evenly spaced
/// axis of more than [`MAX_COMBINATIONS`] values, whose two ends only (its values lie
/// between them, and each rule on one field is a range: a sign, finiteness, bounds;
/// seeds have been checked to be whole when the axis was made). A grid of a billion
/// steps is thus checked in the time of a small one.
fn checked(axis: &Axis) -> Vec<Value> {
    match axis {
        Axis::Spaced { steps, .. } if *steps as usize > MAX_COMBINATIONS => {
            vec![axis.get(0), axis.get(axis.len() - 1)]
        }
        _ => axis.iter().collect(),
    }
}

/// Whether an error's `field` is parameter `p` (`road.length`, `vehicle.ms`, `ms`).
fn names(p: &Param, field: &str) -> bool {
    match p {
        Param::Car(n) => field == *n || field.strip_suffix(n).is_some_and(|f| f.ends_with('.')),
        Param::Road(_) => field == p.name(),
        Param::Element(_) => field.strip_prefix("vehicle.") == Some(p.name().as_str()),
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

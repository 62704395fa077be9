//! The sweep file (TOML): a base scenario, the metrics and one design table.
//!
//! ```toml
//! metrics = ["aw", "rms_tyre_load", "lift_off"]   # default: every metric
//!
//! [base]                 # a scenario, as in a scenario file (default: the study's car)
//! duration = 5.0
//! [base.vehicle]
//! preset = "car"
//! [base.road]
//! type = "sine"
//!
//! # exactly one of [grid], [list], [sample]:
//! [grid]                 # every combination
//! c1 = [800.0, 1200.0, 1600.0]
//! k1 = { from = 1.0e4, to = 3.0e4, steps = 5 }
//! "road.type" = ["sine", "step"]
//! # on an ISO 8608 base road: "road.class" = ["A", "C"], "road.seed" = [1, 2, 3]
//!
//! [list]                 # cases one by one
//! params = ["c1", "k1"]
//! rows = [[800.0, 1.0e4], [1200.0, 2.0e4]]
//!
//! [sample]               # n points in ranges
//! method = "lhs"         # lhs | random
//! n = 100000
//! seed = 1
//! ranges = { c1 = [500.0, 3000.0], "road.speed" = [5.0, 30.0] }
//! ```

use crate::design::{cases, spaced, Design, Sampling};
use crate::param::Param;
use crate::plan::{parse_metrics, Plan};
use crate::value::Value;
use qcar::error::{invalid, Error};
use qcar::scenario::Scenario;
use qcar_batch::Metric;
use serde::Deserialize;

/// A sweep file as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Metric names (default: all).
    #[serde(default)]
    pub metrics: Option<Vec<String>>,
    /// The base scenario.
    #[serde(default)]
    pub base: Scenario,
    /// Grid axes: name = list of values, or `{ from, to, steps }`.
    #[serde(default)]
    pub grid: Option<toml::Table>,
    /// A list design.
    #[serde(default)]
    pub list: Option<ListTable>,
    /// A sampled design.
    #[serde(default)]
    pub sample: Option<SampleTable>,
}

/// The `[list]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListTable {
    /// Parameter names, one per column.
    pub params: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<toml::Value>>,
}

/// The `[sample]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleTable {
    /// `lhs` (default) or `random`.
    #[serde(default)]
    pub method: Option<String>,
    /// Number of cases.
    pub n: i64,
    /// Generator seed (default 0).
    #[serde(default)]
    pub seed: Option<i64>,
    /// `name = [low, high]`.
    pub ranges: toml::Table,
}

impl SweepFile {
    /// Parse a sweep file; `origin` prefixes error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, Error> {
        toml::from_str(text).map_err(|e| Error::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// The design this file describes.
    pub fn design(&self) -> Result<Design, Error> {
        let given = [
            self.grid.is_some(),
            self.list.is_some(),
            self.sample.is_some(),
        ];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(invalid(
                "design",
                format!("{} design tables", given.iter().filter(|&&g| g).count()),
                "exactly one of [grid], [list], [sample]",
            ));
        }
        if let Some(g) = &self.grid {
            let mut params = Vec::new();
            let mut values = Vec::new();
            for (name, v) in g {
                let field = format!("grid.{name}");
                let p = Param::parse_for(name, "grid", Some(self.base.road.kind()))?;
                values.push(grid_values(p, v, &field)?);
                params.push(p);
            }
            return Ok(Design::Grid { params, values });
        }
        if let Some(l) = &self.list {
            let params = l
                .params
                .iter()
                .map(|n| Param::parse_for(n, "list.params", Some(self.base.road.kind())))
                .collect::<Result<Vec<_>, _>>()?;
            let rows = l
                .rows
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    r.iter()
                        .zip(params.iter().chain(std::iter::repeat(&Param::Car("k1"))))
                        .map(|(v, p)| value(*p, v, &format!("list.rows[{i}]")))
                        .collect::<Result<Vec<_>, _>>()
                })
                .collect::<Result<Vec<_>, _>>()?;
            return Ok(Design::List { params, rows });
        }
        let s = self
            .sample
            .as_ref()
            .ok_or_else(|| invalid("design", "none", "a design table"))?;
        let method = match s.method.as_deref().unwrap_or("lhs") {
            "lhs" => Sampling::LatinHypercube,
            "random" => Sampling::Random,
            other => return Err(invalid("sample.method", other, "lhs or random")),
        };
        let n = cases(s.n)?;
        let seed = s.seed.unwrap_or(0);
        if seed < 0 {
            return Err(invalid("sample.seed", seed, "an integer >= 0"));
        }
        let mut params = Vec::new();
        let mut ranges = Vec::new();
        for (name, v) in &s.ranges {
            let field = format!("sample.ranges.{name}");
            params.push(Param::parse_for(
                name,
                "sample.ranges",
                Some(self.base.road.kind()),
            )?);
            let r = v
                .as_array()
                .filter(|a| a.len() == 2)
                .and_then(|a| Some([number(&a[0])?, number(&a[1])?]))
                .ok_or_else(|| {
                    invalid(&field, v.to_string(), "a range [low, high] of two numbers")
                })?;
            ranges.push(r);
        }
        Ok(Design::Sample {
            params,
            ranges,
            n,
            method,
            seed: seed as u64,
        })
    }

    /// The metrics (all when none are named).
    pub fn metrics(&self) -> Result<Vec<Metric>, Error> {
        match &self.metrics {
            Some(m) => parse_metrics(m, "metrics"),
            None => Ok(Metric::ALL.to_vec()),
        }
    }

    /// Validate everything into a [`Plan`].
    pub fn to_plan(&self) -> Result<Plan, Error> {
        Plan::new(&self.base, self.design()?, self.metrics()?)
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

fn value(p: Param, v: &toml::Value, field: &str) -> Result<Value, Error> {
    match v {
        toml::Value::String(s) => p.named(s, field),
        toml::Value::Integer(i) => p.integer(*i, field),
        toml::Value::Float(x) => p.number(*x, field),
        other => Err(invalid(field, other.to_string(), p.allowed())),
    }
}

/// Grid values: an array, or `{ from, to, steps }` (evenly spaced, both ends included).
fn grid_values(p: Param, v: &toml::Value, field: &str) -> Result<Vec<Value>, Error> {
    match v {
        toml::Value::Array(a) => a.iter().map(|x| value(p, x, field)).collect(),
        toml::Value::Table(t) => {
            let get = |k: &str| t.get(k).and_then(number);
            let (Some(from), Some(to), Some(steps)) = (get("from"), get("to"), get("steps")) else {
                return Err(invalid(
                    field,
                    v.to_string(),
                    "a list of values or { from, to, steps }",
                ));
            };
            spaced(p, from, to, steps, field)
        }
        other => Err(invalid(
            field,
            other.to_string(),
            "a list of values or { from, to, steps }",
        )),
    }
}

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

use crate::design::{cases, spaced, Axis, Design, Sampling};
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
    /// Parse a sweep file; `origin` prefixes error messages. Every key outside `[base]`
    /// must be one the file can hold, and every value of the kind its key takes (a
    /// table, an array, a number, a name): anything else is an [`Error::Invalid`] naming
    /// the key's path (`grid.c1.by`) and what is allowed there, so that a misspelt key
    /// is never dropped unread. `[base]` is a scenario, read as a scenario file is.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, Error> {
        let parse = |e: toml::de::Error| Error::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        };
        shape(&text.parse::<toml::Table>().map_err(parse)?)?;
        // Parsed again into the structure (the files are small), so that an error in
        // `[base]` keeps its line and column.
        toml::from_str(text).map_err(parse)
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

/// The keys a sweep file, its design tables and a grid range may hold.
const FILE_KEYS: &[&str] = &["metrics", "base", "grid", "list", "sample"];
const LIST_KEYS: &[&str] = &["params", "rows"];
const SAMPLE_KEYS: &[&str] = &["method", "n", "seed", "ranges"];
const RANGE_KEYS: &[&str] = &["from", "to", "steps"];

/// Check the keys and the kinds of values of a sweep file (see
/// [`SweepFile::from_toml`]); the values themselves are checked with the design.
fn shape(file: &toml::Table) -> Result<(), Error> {
    keys(file, "", FILE_KEYS, "a key of a sweep file")?;
    if let Some(m) = file.get("metrics") {
        strings(m, "metrics", "an array of metric names")?;
    }
    if let Some(b) = file.get("base") {
        table(b, "base", "a table: the base scenario")?;
    }
    if let Some(g) = file.get("grid") {
        for (name, axis) in table(g, "grid", "a table of axes, NAME = values")? {
            let field = format!("grid.{name}");
            match axis {
                toml::Value::Array(_) => {}
                toml::Value::Table(t) => keys(t, &field, RANGE_KEYS, "a key of a grid range")?,
                other => {
                    return Err(invalid(
                        field,
                        other.to_string(),
                        "a list of values or { from, to, steps }",
                    ))
                }
            }
        }
    }
    if let Some(l) = file.get("list") {
        let l = table(l, "list", "a table with params and rows")?;
        keys(l, "list", LIST_KEYS, "a key of [list]")?;
        if let Some(p) = l.get("params") {
            strings(p, "list.params", "an array of parameter names")?;
        }
        if let Some(rows) = l.get("rows") {
            let rows = array(
                rows,
                "list.rows",
                "an array of rows, each an array of values",
            )?;
            for (i, r) in rows.iter().enumerate() {
                array(
                    r,
                    &format!("list.rows[{i}]"),
                    "an array of values, one per parameter",
                )?;
            }
        }
    }
    if let Some(s) = file.get("sample") {
        let s = table(s, "sample", "a table with method, n, seed and ranges")?;
        keys(s, "sample", SAMPLE_KEYS, "a key of [sample]")?;
        let kinds = [
            (
                "method",
                "lhs or random",
                toml::Value::is_str as fn(&toml::Value) -> bool,
            ),
            ("n", "a whole number of cases", toml::Value::is_integer),
            ("seed", "a whole number", toml::Value::is_integer),
        ];
        for (key, allowed, is) in kinds {
            if let Some(v) = s.get(key).filter(|v| !is(v)) {
                return Err(invalid(format!("sample.{key}"), v.to_string(), allowed));
            }
        }
        if let Some(r) = s.get("ranges") {
            table(r, "sample.ranges", "a table of ranges, NAME = [low, high]")?;
        }
    }
    Ok(())
}

/// Refuse a key of `t` (at `path`) that is not among `allowed`.
fn keys(t: &toml::Table, path: &str, allowed: &[&str], what: &str) -> Result<(), Error> {
    match t.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => {
            let field = match path {
                "" => k.clone(),
                p => format!("{p}.{k}"),
            };
            Err(invalid(
                field,
                t[k].to_string(),
                format!("{what}: {}", allowed.join(", ")),
            ))
        }
        None => Ok(()),
    }
}

fn table<'a>(v: &'a toml::Value, field: &str, allowed: &str) -> Result<&'a toml::Table, Error> {
    v.as_table()
        .ok_or_else(|| invalid(field, v.to_string(), allowed))
}

fn array<'a>(v: &'a toml::Value, field: &str, allowed: &str) -> Result<&'a [toml::Value], Error> {
    v.as_array()
        .map(Vec::as_slice)
        .ok_or_else(|| invalid(field, v.to_string(), allowed))
}

/// An array of strings at `field`; an element that is not one is named by its index.
fn strings(v: &toml::Value, field: &str, allowed: &str) -> Result<(), Error> {
    for (i, x) in array(v, field, allowed)?.iter().enumerate() {
        if !x.is_str() {
            return Err(invalid(
                format!("{field}[{i}]"),
                x.to_string(),
                "a name (a string)",
            ));
        }
    }
    Ok(())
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
fn grid_values(p: Param, v: &toml::Value, field: &str) -> Result<Axis, Error> {
    match v {
        toml::Value::Array(a) => a
            .iter()
            .map(|x| value(p, x, field))
            .collect::<Result<Vec<_>, _>>()
            .map(Axis::Values),
        toml::Value::Table(t) => {
            let get = |k: &str| {
                t.get(k)
                    .map(|x| {
                        number(x).ok_or_else(|| {
                            invalid(format!("{field}.{k}"), x.to_string(), "a number")
                        })
                    })
                    .transpose()
            };
            let (Some(from), Some(to), Some(steps)) = (get("from")?, get("to")?, get("steps")?)
            else {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The field and allowed text of the error reading `text` and its design gives.
    fn refusal(text: &str) -> (String, String) {
        match SweepFile::from_toml(text, "t").and_then(|f| f.design()) {
            Err(Error::Invalid { field, allowed, .. }) => (field, allowed.to_string()),
            other => panic!("{text}: {other:?}"),
        }
    }

    #[test]
    fn unknown_keys_and_values_of_the_wrong_kind_are_refused_by_their_path() {
        for (text, field, allowed) in [
            (
                "[grid]\nc1 = { from = 1.0, to = 2.0, steps = 3, by = 1 }",
                "grid.c1.by",
                "from, to, steps",
            ),
            (
                "[grid]\nc1 = { from = 1.0, to = \"x\", steps = 3 }",
                "grid.c1.to",
                "a number",
            ),
            ("[grid]\nc1 = 5", "grid.c1", "a list of values"),
            ("grid = [1, 2]", "grid", "a table of axes"),
            ("[[grid]]\nc1 = [1]", "grid", "a table of axes"),
            (
                "metric = [\"aw\"]\n[grid]\nc1 = [1]",
                "metric",
                "metrics, base, grid",
            ),
            (
                "metrics = { aw = 1 }",
                "metrics",
                "an array of metric names",
            ),
            ("metrics = [\"aw\", 1]", "metrics[1]", "a name"),
            ("base = 1", "base", "a table"),
            (
                "[list]\nparams = [\"c1\"]\nrows = [[1.0]]\ncolumns = 1",
                "list.columns",
                "params, rows",
            ),
            (
                "[list]\nparams = [\"c1\"]\nrows = { a = 1 }",
                "list.rows",
                "an array of rows",
            ),
            (
                "[list]\nparams = [\"c1\"]\nrows = [{ c1 = 1.0 }]",
                "list.rows[0]",
                "an array of values",
            ),
            (
                "[list]\nparams = \"c1\"\nrows = [[1.0]]",
                "list.params",
                "an array",
            ),
            (
                "[sample]\nn = 5\nsead = 1\nranges = { c1 = [1.0, 2.0] }",
                "sample.sead",
                "method, n, seed, ranges",
            ),
            (
                "[sample]\nn = 5.5\nranges = { c1 = [1.0, 2.0] }",
                "sample.n",
                "a whole number",
            ),
            (
                "[sample]\nn = 5\nmethod = 1\nranges = { c1 = [1.0, 2.0] }",
                "sample.method",
                "lhs or random",
            ),
            (
                "[sample]\nn = 5\nranges = [[1.0, 2.0]]",
                "sample.ranges",
                "a table of ranges",
            ),
            (
                "[sample]\nn = 5\nranges = { c1 = { low = 1.0, high = 2.0 } }",
                "sample.ranges.c1",
                "a range",
            ),
        ] {
            let (f, a) = refusal(text);
            assert_eq!(f, field, "{text}");
            assert!(a.contains(allowed), "{text}: {a}");
        }
        // Known keys of every table still read.
        let ok = "metrics = [\"aw\"]\n[base]\nduration = 1.0\n[grid]\nc1 = { from = 1.0, to = 2.0, steps = 2 }";
        assert_eq!(
            SweepFile::from_toml(ok, "t")
                .and_then(|f| f.design())
                .map(|d| d.len())
                .ok(),
            Some(2)
        );
        assert_eq!(
            refusal("[grid]\nc1 = { from = 1, to = 2, steps = 2, step = 1 }").0,
            "grid.c1.step"
        );
    }
}

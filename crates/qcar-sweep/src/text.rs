//! Designs from one-line text, the forms a command line or a script passes: grid axes
//! `NAME=v1,v2,...` or `NAME=FROM:TO:STEPS`, and sampled ranges `NAME=LOW:HIGH`. An error
//! names its field as a sweep file would: `grid` or `sample.ranges` for an axis or range
//! that is not of the form or names no parameter, `grid.NAME` or `sample.ranges.NAME`
//! for its values, `sample.n` for the number of cases.

use crate::design::{cases, spaced, Axis, Design, Sampling};
use crate::param::Param;
use crate::road::Domain;
use qcar::error::{invalid, Error};

impl Design {
    /// A grid from its axes, each `NAME=v1,v2,...` or `NAME=FROM:TO:STEPS` (`STEPS`
    /// evenly spaced values, both ends included), or `NAME=a,b,...` for a parameter that
    /// takes names (`road.type`, `road.class`, `road.shape`, `road.sweep`); seeds take
    /// whole numbers. `base_kind` is the kind of the base road, whose fields an unknown
    /// road field's error lists.
    pub fn grid_from_text<S: AsRef<str>>(
        axes: impl IntoIterator<Item = S>,
        base_kind: &str,
    ) -> Result<Design, Error> {
        let mut params = Vec::new();
        let mut values = Vec::new();
        for axis in axes {
            let form = "NAME=v1,v2,... or NAME=FROM:TO:STEPS";
            let (p, name, text) = assignment(axis.as_ref(), "grid", form, base_kind)?;
            values.push(axis_values(p, text, &format!("grid.{name}"))?);
            params.push(p);
        }
        Ok(Design::Grid { params, values })
    }

    /// A sample of `n` cases from its ranges, each `NAME=LOW:HIGH`, drawn by `method`
    /// from generator seed `seed`. `base_kind` is as for [`Design::grid_from_text`].
    pub fn sample_from_text<S: AsRef<str>>(
        ranges: impl IntoIterator<Item = S>,
        n: i64,
        method: Sampling,
        seed: u64,
        base_kind: &str,
    ) -> Result<Design, Error> {
        let n = cases(n)?;
        let mut params = Vec::new();
        let mut boxes = Vec::new();
        for range in ranges {
            let (p, name, span) =
                assignment(range.as_ref(), "sample.ranges", "NAME=LOW:HIGH", base_kind)?;
            match numbers(span).as_deref() {
                Some([low, high]) => boxes.push([*low, *high]),
                _ => {
                    return Err(invalid(
                        format!("sample.ranges.{name}"),
                        span,
                        "LOW:HIGH, two numbers",
                    ))
                }
            }
            params.push(p);
        }
        Ok(Design::Sample {
            params,
            ranges: boxes,
            n,
            method,
            seed,
        })
    }
}

/// `NAME=TEXT` in `section` (of the given `form`): the parameter named, its name as
/// written and its text, both trimmed.
fn assignment<'a>(
    item: &'a str,
    section: &str,
    form: &str,
    base_kind: &str,
) -> Result<(Param, &'a str, &'a str), Error> {
    let (name, text) = item
        .split_once('=')
        .ok_or_else(|| invalid(section, item, form))?;
    let name = name.trim();
    let p = Param::parse_for(name, section, Some(base_kind))?;
    Ok((p, name, text.trim()))
}

/// The numbers of `a:b:...`, if every part is one.
fn numbers(text: &str) -> Option<Vec<f64>> {
    text.split(':').map(|s| s.trim().parse().ok()).collect()
}

/// `v1,v2,...` or `FROM:TO:STEPS` (numbers; seeds whole), or `name1,name2,...` for a
/// parameter that takes names.
fn axis_values(p: Param, text: &str, field: &str) -> Result<Axis, Error> {
    let list = || {
        text.split(',')
            .map(|s| p.parse_value(s, field))
            .collect::<Result<Vec<_>, _>>()
            .map(Axis::Values)
    };
    if let Domain::Names(_) = p.domain() {
        return list();
    }
    match text.split(':').count() {
        1 => list(),
        3 => match numbers(text).as_deref() {
            Some([from, to, steps]) => spaced(p, *from, *to, *steps, field),
            _ => Err(invalid(field, text, "FROM:TO:STEPS, three numbers")),
        },
        _ => Err(invalid(
            field,
            text,
            "values v1,v2,... or a range FROM:TO:STEPS (three numbers)",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::value::Value;

    fn field_of(r: Result<Design, Error>) -> String {
        match r {
            Err(e) => e.field().unwrap_or("not Invalid").to_string(),
            Ok(d) => panic!("accepted: {d:?}"),
        }
    }

    #[test]
    fn grids_from_text_are_the_values_written() {
        let d = Design::grid_from_text(["c1=500:1500:3", "road.type=sine,step"], "sine")
            .expect("parses");
        let Design::Grid { params, values } = &d else {
            panic!("{d:?}")
        };
        assert_eq!(params, &[Param::Car("c1"), Param::ROAD_TYPE]);
        let values: Vec<Vec<Value>> = values.iter().map(|a| a.iter().collect()).collect();
        assert_eq!(
            values,
            [
                vec![Value::Num(500.0), Value::Num(1000.0), Value::Num(1500.0)],
                vec![Value::Name("sine"), Value::Name("step")],
            ]
        );
        let seeds = Design::grid_from_text([" road.seed = 1:3:3 "], "iso8608").expect("seeds");
        assert_eq!(seeds.len(), 3);
        let mut v = Vec::new();
        seeds.case(2, &mut v);
        assert_eq!(v, [Value::Int(3)]);
    }

    #[test]
    fn text_errors_name_the_sweep_files_fields() {
        for (axes, field) in [
            (vec!["c1"], "grid"),
            (vec!["c9=1,2"], "grid"),
            (vec!["c1=1:2"], "grid.c1"),
            (vec!["c1=1:x:3"], "grid.c1"),
            (vec!["c1=a,b"], "grid.c1"),
            (vec!["c1=1:2:0"], "grid.c1.steps"),
            (vec!["road.seed=1.5"], "grid.road.seed"),
        ] {
            assert_eq!(
                field_of(Design::grid_from_text(&axes, "sine")),
                field,
                "{axes:?}"
            );
        }
        let sample = |ranges: &[&str], n| {
            Design::sample_from_text(ranges, n, Sampling::LatinHypercube, 0, "sine")
        };
        assert_eq!(field_of(sample(&["c1"], 5)), "sample.ranges");
        assert_eq!(field_of(sample(&["bogus=1:2"], 5)), "sample.ranges");
        assert_eq!(field_of(sample(&["c1=1"], 5)), "sample.ranges.c1");
        assert_eq!(field_of(sample(&["c1=1:2"], -1)), "sample.n");
        let d = sample(&["c1=1:2", "k1 = 3:4"], 5).expect("parses");
        assert_eq!(d.params(), [Param::Car("c1"), Param::Car("k1")]);
        assert_eq!(d.len(), 5);
    }
}

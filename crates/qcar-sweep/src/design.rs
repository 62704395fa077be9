//! Designs: which cases a sweep runs. Every design gives the values of case `i` directly
//! from `i`, so no list of cases is ever held in memory and a sweep can resume anywhere.

use crate::chacha::CaseStream;
use crate::param::Param;
use crate::road::Domain;
use crate::value::Value;
use qcar::error::{invalid, Error};

/// How sampled designs place their points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Sampling {
    /// Latin hypercube: each parameter's range is cut into `n` equal strata and every
    /// stratum holds exactly one point, at a uniform position inside it.
    LatinHypercube,
    /// Independent uniform draws.
    Random,
}

/// A set of cases.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Design {
    /// Every combination of the axes' values; the last axis varies fastest.
    Grid {
        /// Parameters, in column order.
        params: Vec<Param>,
        /// Values of each parameter.
        values: Vec<Axis>,
    },
    /// Cases given one by one.
    List {
        /// Parameters, in column order.
        params: Vec<Param>,
        /// One row of values per case.
        rows: Vec<Vec<Value>>,
    },
    /// `n` points in a box of ranges.
    Sample {
        /// Parameters, in column order (numeric parameters only).
        params: Vec<Param>,
        /// `[low, high]` of each parameter.
        ranges: Vec<[f64; 2]>,
        /// Number of cases.
        n: usize,
        /// Latin hypercube or random.
        method: Sampling,
        /// Seed of the generator: the same seed gives the same cases.
        seed: u64,
    },
}

/// Largest number of cases a design may have, and of values a grid axis may have:
/// 2^40 (about 1.1e12), far more than a sweep can run (some 300 000 cases a second a
/// core), few enough that every case number is exact as a double and fits the `case`
/// column (INT64) and a `usize` of a 64-bit machine. Nothing is held per case or per
/// grid value, so the limit is one of counting, not of memory.
pub const MAX_CASES: u64 = 1 << 40;

/// The values of one grid axis: a list as written, or evenly spaced numbers each
/// computed from its index when asked for, so that an axis of a billion steps takes no
/// more memory than one of three.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Axis {
    /// Values as given.
    Values(Vec<Value>),
    /// `steps` (at least 2) values from `from` to `to`, both included (see [`linspace`]).
    Spaced {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values.
        steps: u64,
        /// Whole numbers (seeds): each value is a [`Value::Int`], else a [`Value::Num`].
        whole: bool,
    },
}

impl Axis {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Axis::Values(v) => v.len(),
            // At most MAX_CASES (see `linspace`).
            Axis::Spaced { steps, .. } => *steps as usize,
        }
    }

    /// `true` when the axis has no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` (`i < len()`).
    ///
    /// # Panics
    /// A list of values panics for `i >= len()`, as a slice index would.
    pub fn get(&self, i: usize) -> Value {
        match self {
            Axis::Values(v) => v[i],
            Axis::Spaced {
                from,
                to,
                steps,
                whole,
            } => {
                // The last value is `to` itself, not the sum's rounding of it.
                let x = if i as u64 + 1 >= *steps {
                    *to
                } else {
                    from + (to - from) * i as f64 / (steps - 1) as f64
                };
                match whole {
                    // `spaced` has checked that every value is a whole number >= 0.
                    true => Value::Int(x as u64),
                    false => Value::Num(x),
                }
            }
        }
    }

    /// The values in order.
    pub fn iter(&self) -> impl Iterator<Item = Value> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }
}

impl From<Vec<Value>> for Axis {
    fn from(v: Vec<Value>) -> Self {
        Axis::Values(v)
    }
}

impl Design {
    /// The parameters, in column order.
    pub fn params(&self) -> &[Param] {
        match self {
            Design::Grid { params, .. }
            | Design::List { params, .. }
            | Design::Sample { params, .. } => params,
        }
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        match self {
            // Saturating: a grid too large to count is refused by `validate`.
            Design::Grid { values, .. } => {
                values.iter().fold(1usize, |n, a| n.saturating_mul(a.len()))
            }
            Design::List { rows, .. } => rows.len(),
            Design::Sample { n, .. } => *n,
        }
    }

    /// `true` when the design has no case.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Check the design's shape: at least one parameter and one case, no parameter
    /// twice, rows as long as the parameter list, ranges finite and ordered.
    pub fn validate(&self) -> Result<(), Error> {
        let params = self.params();
        if params.is_empty() {
            return Err(invalid(
                "design",
                "no parameters",
                "at least one parameter to vary",
            ));
        }
        for (i, p) in params.iter().enumerate() {
            if params[..i].contains(p) {
                return Err(invalid("design", p.name(), "each parameter at most once"));
            }
        }
        match self {
            Design::Grid { params, values } => {
                let mut total: u64 = 1;
                for (p, v) in params.iter().zip(values) {
                    if v.is_empty() {
                        return Err(invalid(
                            format!("grid.{}", p.name()),
                            "[]",
                            "at least one value",
                        ));
                    }
                    // As `linspace` makes them (an axis built by hand may not be).
                    if let Axis::Spaced {
                        from, to, steps, ..
                    } = v
                    {
                        if !(from.is_finite() && to.is_finite() && from != to && *steps >= 2) {
                            return Err(invalid(
                                format!("grid.{}", p.name()),
                                format!("{from}:{to}:{steps}"),
                                "evenly spaced values: finite, distinct ends and at least 2 steps",
                            ));
                        }
                    }
                    total = total.saturating_mul(v.len() as u64);
                }
                if total > MAX_CASES {
                    return Err(invalid("grid", total, format!("at most {MAX_CASES} cases")));
                }
            }
            Design::List { params, rows } => {
                if rows.is_empty() {
                    return Err(invalid("list.rows", "[]", "at least one row"));
                }
                for (i, r) in rows.iter().enumerate() {
                    if r.len() != params.len() {
                        return Err(invalid(
                            format!("list.rows[{i}]"),
                            r.len(),
                            format!("{} values, one per column", params.len()),
                        ));
                    }
                }
            }
            Design::Sample {
                params, ranges, n, ..
            } => {
                if *n == 0 {
                    return Err(invalid("sample.n", 0, "at least 1 case"));
                }
                if *n as u64 > MAX_CASES {
                    return Err(invalid("sample.n", n, format!("at most {MAX_CASES} cases")));
                }
                for (p, r) in params.iter().zip(ranges) {
                    let field = format!("sample.ranges.{}", p.name());
                    if let Domain::Names(_) = p.domain() {
                        return Err(invalid(
                            field,
                            "a range",
                            format!(
                                "a numeric parameter ({} takes names: vary it in a grid or list)",
                                p.name()
                            ),
                        ));
                    }
                    if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                        return Err(invalid(
                            field,
                            format!("[{}, {}]", r[0], r[1]),
                            "a range [low, high] of finite numbers with low < high",
                        ));
                    }
                    if p.domain() == Domain::Integer {
                        // Both ends must be seeds themselves.
                        for end in r {
                            p.number(*end, &field)?;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The values of case `i` (`i < len()`), written into `out` (one per parameter).
    ///
    /// # Panics
    /// A list design panics for `i >= len()`, as a slice index would; the runner and
    /// resume only ask for cases of the design.
    pub fn case(&self, i: usize, out: &mut Vec<Value>) {
        out.clear();
        match self {
            Design::Grid { values, .. } => {
                let mut rest = i;
                out.resize(values.len(), Value::Num(0.0));
                for (slot, v) in out.iter_mut().zip(values).rev() {
                    *slot = v.get(rest % v.len());
                    rest /= v.len();
                }
            }
            Design::List { rows, .. } => out.extend_from_slice(&rows[i]),
            Design::Sample {
                params,
                ranges,
                n,
                method,
                seed,
            } => {
                // Each case draws from its own ChaCha8 stream: case i's values depend on
                // the seed and i alone.
                let mut rng = CaseStream::new(*seed, i as u64);
                for (d, (r, p)) in ranges.iter().zip(params).enumerate() {
                    let u = unit(rng.next_u64());
                    let x = match method {
                        Sampling::Random => u,
                        Sampling::LatinHypercube => {
                            let stratum = permute(i as u64, *n as u64, seed.wrapping_add(d as u64));
                            (stratum as f64 + u) / *n as f64
                        }
                    };
                    out.push(if matches!(p.domain(), Domain::Integer) {
                        // Whole numbers low..=high, each taking an equal share of [0, 1):
                        // with n = high - low + 1 cases a Latin hypercube draws each once.
                        let (lo, hi) = (r[0] as u64, r[1] as u64);
                        let span = hi - lo + 1;
                        Value::Int(lo + ((x * span as f64) as u64).min(span - 1))
                    } else {
                        Value::Num(r[0] + (r[1] - r[0]) * x)
                    });
                }
            }
        }
    }
}

/// `steps` values from `from` to `to`, both included: value `i` is `from + (to - from)
/// * i / (steps - 1)`, the last `to` itself. The values are computed when asked for
/// ([`Axis::get`]), never stored; `steps` is at most [`MAX_CASES`].
pub fn linspace(from: f64, to: f64, steps: f64, field: &str) -> Result<Axis, Error> {
    if !(from.is_finite() && to.is_finite()) {
        return Err(invalid(field, format!("{from}..{to}"), "finite ends"));
    }
    if !(steps >= 1.0 && steps.fract() == 0.0 && steps <= MAX_CASES as f64) {
        return Err(invalid(
            format!("{field}.steps"),
            steps,
            format!("a whole number of values from 1 to {MAX_CASES}"),
        ));
    }
    if steps == 1.0 {
        return Ok(Axis::Values(vec![Value::Num(from)]));
    }
    if from == to {
        return Err(invalid(
            field,
            format!("{from}..{to}"),
            "distinct ends for more than one value",
        ));
    }
    Ok(Axis::Spaced {
        from,
        to,
        steps: steps as u64,
        whole: false,
    })
}

/// A sampled design's number of cases `n`, refused (as `sample.n`) when negative.
pub(crate) fn cases(n: i64) -> Result<usize, Error> {
    usize::try_from(n).map_err(|_| invalid("sample.n", n, "a number of cases >= 1"))
}

/// `steps` values of `p` from `from` to `to`, both included (see [`linspace`]), as `p`
/// takes them: seeds must be whole numbers, each of them, the first that is not named
/// in the error.
pub(crate) fn spaced(p: Param, from: f64, to: f64, steps: f64, field: &str) -> Result<Axis, Error> {
    let axis = linspace(from, to, steps, field)?;
    if p.domain() != Domain::Integer {
        return Ok(axis);
    }
    let Axis::Spaced {
        from, to, steps, ..
    } = axis
    else {
        return Ok(Axis::Values(vec![p.number(from, field)?]));
    };
    p.number(from, field)?;
    p.number(to, field)?;
    // With whole ends and a whole step whose products stay below 2^53 every value is
    // computed exactly, so whole; otherwise each is looked at (without being stored).
    let (span, gaps) = (to - from, (steps - 1) as f64);
    let exact = span % gaps == 0.0 && (span * gaps).abs() < (1u64 << 53) as f64;
    let whole = Axis::Spaced {
        from,
        to,
        steps,
        whole: true,
    };
    if !exact {
        let numbers = Axis::Spaced {
            from,
            to,
            steps,
            whole: false,
        };
        for x in numbers.iter() {
            if let Value::Num(x) = x {
                p.number(x, field)?;
            }
        }
    }
    Ok(whole)
}

/// A uniform number in `[0, 1)` from 64 random bits.
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A pseudo-random permutation of `0..n` evaluated at `i`, keyed by `key`: a four-round
/// Feistel network on the smallest even-width power of two covering `n`, with cycle
/// walking back into range. It is what lets a Latin hypercube of any size be generated
/// case by case in constant memory (a shuffled array would need `n` entries per
/// parameter).
fn permute(i: u64, n: u64, key: u64) -> u64 {
    let bits = (64 - (n.max(2) - 1).leading_zeros()).max(2);
    let half = bits.div_ceil(2);
    let mask = (1u64 << half) - 1;
    let mut x = i;
    loop {
        let (mut l, mut r) = (x >> half, x & mask);
        for round in 0..4u64 {
            let f = mix(r ^ key.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(round)) & mask;
            (l, r) = (r, l ^ f);
        }
        x = (l << half) | r;
        if x < n {
            return x;
        }
    }
}

/// The SplitMix64 finaliser: a fast bijective mixing of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(v: &Value) -> f64 {
        match v {
            Value::Num(x) => *x,
            Value::Int(k) => *k as f64,
            Value::Name(_) => f64::NAN,
        }
    }

    #[test]
    fn grid_is_every_combination_last_axis_fastest() {
        let d = Design::Grid {
            params: vec![Param::Car("k1"), Param::Car("c1")],
            values: vec![
                vec![Value::Num(1.0), Value::Num(2.0)].into(),
                vec![Value::Num(10.0), Value::Num(20.0), Value::Num(30.0)].into(),
            ],
        };
        d.validate().unwrap();
        assert_eq!(d.len(), 6);
        let mut v = Vec::new();
        let cases: Vec<(f64, f64)> = (0..6)
            .map(|i| {
                d.case(i, &mut v);
                (num(&v[0]), num(&v[1]))
            })
            .collect();
        assert_eq!(
            cases,
            [
                (1.0, 10.0),
                (1.0, 20.0),
                (1.0, 30.0),
                (2.0, 10.0),
                (2.0, 20.0),
                (2.0, 30.0)
            ]
        );
    }

    #[test]
    fn permutation_is_a_bijection_for_many_sizes() {
        for n in [1u64, 2, 3, 7, 16, 100, 1000, 4097] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let p = permute(i, n, 42);
                assert!(p < n && !seen[p as usize], "n = {n}");
                seen[p as usize] = true;
            }
        }
    }

    #[test]
    fn latin_hypercube_fills_every_stratum_once_and_is_reproducible() {
        let n = 500;
        let d = Design::Sample {
            params: vec![
                Param::Car("k1"),
                Param::parse("road.speed", "t").expect("known"),
            ],
            ranges: vec![[10.0, 20.0], [-1.0, 1.0]],
            n,
            method: Sampling::LatinHypercube,
            seed: 7,
        };
        d.validate().unwrap();
        let mut v = Vec::new();
        for (dim, r) in [[10.0, 20.0], [-1.0f64, 1.0]].iter().enumerate() {
            let mut hit = vec![0; n];
            for i in 0..n {
                d.case(i, &mut v);
                let x = num(&v[dim]);
                assert!(x >= r[0] && x < r[1]);
                let s = ((x - r[0]) / (r[1] - r[0]) * n as f64).floor() as usize;
                hit[s.min(n - 1)] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "dimension {dim}");
        }
        let (mut a, mut b) = (Vec::new(), Vec::new());
        d.case(123, &mut a);
        d.case(123, &mut b);
        assert_eq!(a, b);
        // Dimensions are not permuted alike.
        d.case(0, &mut a);
        let first: Vec<f64> = a.iter().map(num).collect();
        assert!(((first[0] - 10.0) / 10.0 - (first[1] + 1.0) / 2.0).abs() > 1e-3);
    }

    #[test]
    fn random_sample_is_uniform_in_range() {
        let d = Design::Sample {
            params: vec![Param::Car("c1")],
            ranges: vec![[0.0, 1.0]],
            n: 20_000,
            method: Sampling::Random,
            seed: 1,
        };
        let mut v = Vec::new();
        let mean: f64 = (0..20_000)
            .map(|i| {
                d.case(i, &mut v);
                num(&v[0])
            })
            .sum::<f64>()
            / 20_000.0;
        // Standard error 1/sqrt(12 * 20000) = 0.002.
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }

    #[test]
    fn bad_designs_are_rejected_by_field() {
        let cases = [
            (
                Design::Grid {
                    params: vec![Param::Car("k1")],
                    values: vec![vec![].into()],
                },
                "grid.k1",
            ),
            (
                Design::Grid {
                    params: vec![Param::Car("k1")],
                    values: vec![Axis::Spaced {
                        from: 1.0,
                        to: 2.0,
                        steps: 1,
                        whole: false,
                    }],
                },
                "grid.k1",
            ),
            (
                Design::List {
                    params: vec![Param::Car("k1")],
                    rows: vec![],
                },
                "list.rows",
            ),
            (
                Design::Sample {
                    params: vec![Param::Car("k1")],
                    ranges: vec![[2.0, 1.0]],
                    n: 10,
                    method: Sampling::Random,
                    seed: 0,
                },
                "sample.ranges.k1",
            ),
            (
                Design::Sample {
                    params: vec![Param::Car("k1")],
                    ranges: vec![[1.0, 2.0]],
                    n: 0,
                    method: Sampling::Random,
                    seed: 0,
                },
                "sample.n",
            ),
            (
                Design::Grid {
                    params: vec![],
                    values: vec![],
                },
                "design",
            ),
        ];
        for (d, field) in cases {
            match d.validate() {
                Err(Error::Invalid { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{d:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn spaced_axes_are_the_values_a_stored_list_had_and_take_no_memory() {
        // The values as they were computed into a list before axes were lazy.
        let stored = |from: f64, to: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| match i + 1 == n {
                    true => to,
                    false => from + (to - from) * i as f64 / (n - 1) as f64,
                })
                .collect()
        };
        for (from, to, n) in [
            (500.0, 3000.0, 6),
            (0.1, 0.7, 7),
            (1e4, 3e4, 5),
            (-1.0, 1.0, 1001),
            (3.0, -2.5, 17),
        ] {
            let a = linspace(from, to, n as f64, "f").expect("axis");
            let got: Vec<f64> = a.iter().map(|v| num(&v)).collect();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&stored(from, to, n)), "{from}:{to}:{n}");
        }
        // A billion steps: an axis of a few words, its values computed when asked for.
        let big = linspace(1.0, 2.0, 1e9, "grid.c1").expect("axis");
        assert!(std::mem::size_of_val(&big) <= 64);
        assert_eq!(big.len(), 1_000_000_000);
        assert_eq!(big.get(999_999_999), Value::Num(2.0));
        assert_eq!(
            big.get(500_000_000),
            Value::Num(1.0 + 500_000_000.0 / 999_999_999.0)
        );
        let d = Design::grid_from_text(["c1=1:2:1000000000", "k1=1,2"], "sine").expect("grid");
        d.validate().expect("valid");
        assert_eq!(d.len(), 2_000_000_000);
        // Counts are bounded by what the case column holds, and the error says so.
        let too_many = format!("c1=1:2:{}", MAX_CASES + 1);
        match Design::grid_from_text([too_many.as_str()], "sine") {
            Err(Error::Invalid { field, allowed, .. }) => {
                assert_eq!(field, "grid.c1.steps");
                assert!(
                    allowed.to_string().contains(&MAX_CASES.to_string()),
                    "{allowed}"
                );
            }
            other => panic!("{other:?}"),
        }
        let product =
            Design::grid_from_text(["c1=1:2:1000000", "k1=1:2:1000000", "ms=1,2"], "sine")
                .expect("axes");
        match product.validate() {
            Err(Error::Invalid { field, allowed, .. }) => {
                assert_eq!(field, "grid");
                assert!(
                    allowed.to_string().contains(&MAX_CASES.to_string()),
                    "{allowed}"
                );
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn spaced_seeds_are_whole_numbers_or_the_first_that_is_not_is_named() {
        let seeds = Design::grid_from_text(["road.seed=0:1000000000000:1000001"], "iso8608")
            .expect("whole steps");
        let mut v = Vec::new();
        seeds.case(1, &mut v);
        assert_eq!(v, [Value::Int(1_000_000)]);
        seeds.case(1_000_000, &mut v);
        assert_eq!(v, [Value::Int(1_000_000_000_000)]);
        match Design::grid_from_text(["road.seed=0:10:4"], "iso8608") {
            Err(Error::Invalid { field, value, .. }) => {
                assert_eq!(field, "grid.road.seed");
                assert_eq!(value.to_string(), "3.3333333333333335");
            }
            other => panic!("{other:?}"),
        }
    }
}

//! Tabulated force laws: force against deflection or velocity, from points.
//!
//! A [`Table`] holds points `(x_i, y_i)` with strictly increasing finite abscissae (at
//! least two) and interpolates them either piecewise linearly or by the monotone cubic
//! Hermite interpolant of Fritsch and Carlson (PCHIP: slopes by the weighted harmonic
//! mean of the neighbouring secants, zero at local extrema, so the curve never overshoots
//! the data between points). Beyond the ends it continues along a straight line with the
//! end slope (the last segment's for linear interpolation, the end derivative for PCHIP,
//! so that PCHIP stays continuously differentiable there).
//!
//! Evaluation is a pure function of the table and `x`; tables are shared behind [`Arc`]
//! so that a strut, and every copy of it, holds one set of points.

use crate::error::{invalid, Error};
use crate::simd::lanes::{Lanes, Pick};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The most points between its lanes' segments that [`Table::unscaled_lanes`] blends:
/// past it, each lane's own search costs less than a blend per point.
const SELECT_POINTS: usize = 16;

/// A segment's cubic at `dx` from its start, `(y + dx c1) + dx^2 (c2 + dx c3)`: split in
/// halves evaluated side by side (Estrin's scheme), two dependent operations fewer than
/// Horner's form on the solvers' critical path. One definition for single runs (`f64`)
/// and lanes, so that both perform the same operations.
#[inline(always)]
fn cubic<T>(y: T, [c1, c2, c3]: [T; 3], dx: T) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<Output = T>,
{
    (y + dx * c1) + (dx * dx) * (c2 + dx * c3)
}

/// The straight continuation beyond an end point `(x0, y0)` of slope `m`, at `x`.
#[inline(always)]
fn line<T>(y0: T, m: T, x: T, x0: T) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Sub<Output = T> + std::ops::Mul<Output = T>,
{
    y0 + m * (x - x0)
}

/// How a [`Table`] interpolates between its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Interpolation {
    /// Monotone piecewise cubic (Fritsch-Carlson, PCHIP): continuous slope, no overshoot.
    #[default]
    Pchip,
    /// Straight lines between points: the slope jumps at every point.
    Linear,
}

impl Interpolation {
    /// Name used in files: `pchip` or `linear`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pchip => "pchip",
            Self::Linear => "linear",
        }
    }
}

#[derive(Debug, PartialEq)]
struct Points {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Derivative at each point (PCHIP) or slope of the segment starting there (linear;
    /// the last entry repeats the last segment's).
    m: Vec<f64>,
    /// Each segment's cubic in the power basis of `dx = x - x_j`, as `[c1, c2, c3]` of
    /// `y_j + c1 dx + c2 dx^2 + c3 dx^3` ([`cubic`]): an evaluation needs no division
    /// (the Hermite form divides by the segment's length).
    c: Vec<[f64; 3]>,
}

/// A validated, interpolated table `y(x)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    points: Arc<Points>,
    interpolation: Interpolation,
    /// The factor on every value ([`Table::scaled`]); the points are shared.
    scale: f64,
    /// Whether `scale` is 1. A flag rather than a comparison at each evaluation: on a
    /// comparison of floats the compiler computes the product anyway and selects, where
    /// a flag's test is a branch the predictor takes for free.
    unit: bool,
}

/// Why points do not make a table: which point (0-based) and what is wrong with it.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TableError {
    /// Fewer than two points.
    TooFew {
        /// How many were given.
        count: usize,
    },
    /// A non-finite abscissa or value.
    NonFinite {
        /// The point's index.
        index: usize,
        /// The offending number.
        value: f64,
    },
    /// An abscissa not greater than the one before it.
    NotIncreasing {
        /// The point's index.
        index: usize,
        /// Its abscissa.
        x: f64,
        /// The previous point's.
        previous: f64,
    },
}

impl TableError {
    /// This error as an [`Error::Invalid`] about the points in `field` (`field[i]` for a
    /// point). `what` names the abscissa, e.g. `velocity`.
    pub fn for_points(&self, field: &str, what: &str) -> Error {
        match *self {
            TableError::TooFew { count } => invalid(
                field,
                format!("{count} point(s)"),
                "at least 2 points [x, force]",
            ),
            TableError::NonFinite { index, value } => {
                invalid(format!("{field}[{index}]"), value, "finite numbers")
            }
            TableError::NotIncreasing { index, x, previous } => invalid(
                format!("{field}[{index}]"),
                x,
                format!(
                    "a {what} greater than the previous point's {previous} (strictly increasing)"
                ),
            ),
        }
    }
}

impl Table {
    /// A table through `(x[i], y[i])`. The abscissae must strictly increase and every
    /// number be finite; at least two points.
    pub fn new(x: Vec<f64>, y: Vec<f64>, interpolation: Interpolation) -> Result<Self, TableError> {
        let n = x.len().min(y.len());
        if n < 2 {
            return Err(TableError::TooFew { count: n });
        }
        for i in 0..n {
            for v in [x[i], y[i]] {
                if !v.is_finite() {
                    return Err(TableError::NonFinite { index: i, value: v });
                }
            }
            if i > 0 && x[i] <= x[i - 1] {
                return Err(TableError::NotIncreasing {
                    index: i,
                    x: x[i],
                    previous: x[i - 1],
                });
            }
        }
        let (x, y) = (x[..n].to_vec(), y[..n].to_vec());
        let secant: Vec<f64> = (0..n - 1)
            .map(|i| (y[i + 1] - y[i]) / (x[i + 1] - x[i]))
            .collect();
        // A steep enough table overflows its secants: refused as a non-finite slope.
        if let Some(i) = secant.iter().position(|s| !s.is_finite()) {
            return Err(TableError::NonFinite {
                index: i + 1,
                value: secant[i],
            });
        }
        let m = match interpolation {
            Interpolation::Linear => {
                let mut m = secant.clone();
                m.push(secant[n - 2]);
                m
            }
            Interpolation::Pchip => pchip_slopes(&x, &secant),
        };
        Ok(Self {
            points: {
                let c = (0..n - 1)
                    .map(|j| match interpolation {
                        Interpolation::Linear => [m[j], 0.0, 0.0],
                        Interpolation::Pchip => {
                            let h = x[j + 1] - x[j];
                            let (m0, m1, d) = (m[j], m[j + 1], secant[j]);
                            [
                                m0,
                                (3.0 * d - 2.0 * m0 - m1) / h,
                                (m0 + m1 - 2.0 * d) / (h * h),
                            ]
                        }
                    })
                    .collect();
                Arc::new(Points { x, y, m, c })
            },
            interpolation,
            scale: 1.0,
            unit: true,
        })
    }

    /// The abscissae.
    pub fn x(&self) -> &[f64] {
        &self.points.x
    }

    /// The values as given, before the factor of [`Table::scaled`] ([`Table::scale`]).
    pub fn y(&self) -> &[f64] {
        &self.points.y
    }

    /// The factor on every value: 1 unless [`Table::scaled`].
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// How it interpolates.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The same table with every value multiplied by `factor`. The points are shared, not
    /// copied: a sweep of the factor keeps one copy of a measured curve.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            points: Arc::clone(&self.points),
            interpolation: self.interpolation,
            scale: self.scale * factor,
            unit: self.scale * factor == 1.0,
        }
    }

    /// Index `j` of the segment `[x_j, x_{j+1}]` holding `x` (`0` before the first point,
    /// `n - 2` after the last).
    #[inline(always)]
    fn segment(&self, x: f64) -> usize {
        self.segment_from(0, x)
    }

    /// [`Table::segment`] of `x` known to lie at or above the interior points before
    /// segment `from` (as the highest lane does beside the lowest's segment): the
    /// search starts there.
    #[inline(always)]
    fn segment_from(&self, from: usize, x: f64) -> usize {
        let xs = &self.points.x;
        let n = xs.len();
        let inner = &xs[1..n - 1];
        // The points are sorted, so the segment is the first point above `x`. For a table
        // of a few points the scan branches on purpose: a solution moves little between
        // evaluations, the predictor guesses the segment, and the coefficients' loads
        // start before `x` is known instead of waiting for a branch-free count (which,
        // tried for the lanes' two ends, cost a sweep a tenth of its rate).
        if inner.len() <= 16 {
            let mut j = from;
            while j < inner.len() && inner[j] <= x {
                j += 1;
            }
            j
        } else {
            let rest = inner.get(from..).unwrap_or_default();
            from + rest.partition_point(|&v| v <= x)
        }
    }

    /// The value at `x`.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> f64 {
        self.eval_with_slope(x).0
    }

    /// The value and derivative at `x`. At a point of a linear table, the derivative is
    /// that of the segment to its right.
    #[inline(always)]
    pub fn eval_with_slope(&self, x: f64) -> (f64, f64) {
        let (v, dv) = self.unscaled(x);
        // `1 * v` is `v`: an unscaled table skips the product, which would only lengthen
        // the solvers' chain of dependent operations.
        if self.unit {
            (v, dv)
        } else {
            (self.scale * v, self.scale * dv)
        }
    }

    /// The value and derivative at `x` of the points as given.
    #[inline(always)]
    fn unscaled(&self, x: f64) -> (f64, f64) {
        let p = &*self.points;
        let n = p.x.len();
        if x <= p.x[0] {
            return (line(p.y[0], p.m[0], x, p.x[0]), p.m[0]);
        }
        if x >= p.x[n - 1] {
            return (line(p.y[n - 1], p.m[n - 1], x, p.x[n - 1]), p.m[n - 1]);
        }
        let j = self.segment(x);
        let dx = x - p.x[j];
        let [c1, c2, c3] = p.c[j];
        (
            cubic(p.y[j], p.c[j], dx),
            c1 + dx * (2.0 * c2 + 3.0 * dx * c3),
        )
    }

    /// Whether `other` interpolates the same points the same way (its factor of
    /// [`Table::scaled`] may differ): tables the lanes of [`super::StrutLanes`] can share.
    pub(crate) fn same_points(&self, other: &Table) -> bool {
        // By bits, not by `==`: a point at -0 and one at 0 give forces of different signs.
        let bits = |v: &[f64], w: &[f64]| {
            v.len() == w.len() && v.iter().zip(w).all(|(a, b)| a.to_bits() == b.to_bits())
        };
        let (p, q) = (&*self.points, &*other.points);
        self.interpolation == other.interpolation
            && (Arc::ptr_eq(&self.points, &other.points)
                || (bits(&p.x, &q.x)
                    && bits(&p.y, &q.y)
                    && bits(&p.m, &q.m)
                    && bits(p.c.as_flattened(), q.c.as_flattened())))
    }

    /// The values at `x` of the points as given, lane by lane, each lane with the
    /// operations of [`Table::eval`] before its factor, so bit for bit its value.
    ///
    /// The lanes' segments lie between those of the lowest and the highest lane: those
    /// are found as single runs find theirs, and each point between them takes a blend
    /// per coefficient (lanes of neighbouring cases usually share a segment,
    /// and then no point is). When more than [`SELECT_POINTS`] points lie between, lane
    /// by lane.
    #[inline(always)]
    pub(crate) fn unscaled_lanes<const L: usize, P: Pick>(&self, pick: P, x: Lanes<L>) -> Lanes<L> {
        let p = &*self.points;
        let n = p.x.len();
        let (lo, hi) = x.bounds();
        // `hi >= lo` unless both are NaN (every lane NaN), and then both segments are 0.
        let first = self.segment(lo);
        let last = self.segment_from(first, hi);
        if last > first + SELECT_POINTS {
            return self.unscaled_each(x);
        }
        let s = Lanes::<L>::splat;
        let (mut xj, mut yj) = (s(p.x[first]), s(p.y[first]));
        let [c1, c2, c3] = p.c[first];
        let (mut c1, mut c2, mut c3) = (s(c1), s(c2), s(c3));
        // Segment `j` is the count of interior points at or below `x`: the last one
        // reached wins.
        for j in first + 1..=last {
            let at = s(p.x[j]);
            let [a, b, c] = p.c[j];
            yj = pick.ge_select(x, at, s(p.y[j]), yj);
            c1 = pick.ge_select(x, at, s(a), c1);
            c2 = pick.ge_select(x, at, s(b), c2);
            c3 = pick.ge_select(x, at, s(c), c3);
            xj = pick.ge_select(x, at, at, xj);
        }
        let dx = x - xj;
        let inner = cubic(yj, [c1, c2, c3], dx);
        let (x0, xn) = (p.x[0], p.x[n - 1]);
        if lo > x0 && hi < xn {
            return inner;
        }
        let left = line(s(p.y[0]), s(p.m[0]), x, s(x0));
        let right = line(s(p.y[n - 1]), s(p.m[n - 1]), x, s(xn));
        pick.le_select(x, s(x0), left, pick.ge_select(x, s(xn), right, inner))
    }

    /// [`Table::unscaled_lanes`] lane by lane: out of line, so that the kernels inline
    /// the selects only.
    #[inline(never)]
    fn unscaled_each<const L: usize>(&self, x: Lanes<L>) -> Lanes<L> {
        Lanes::from_fn(|i| self.unscaled(x.0[i]).0)
    }

    /// The mean of the one-sided derivatives at `x`: the derivative where the curve is
    /// smooth, the average of the two slopes at a point of a linear table.
    pub fn mean_slope(&self, x: f64) -> f64 {
        let right = self.eval_with_slope(x).1;
        if self.interpolation == Interpolation::Pchip {
            return right;
        }
        let p = &*self.points;
        match p.x.iter().position(|&v| v == x) {
            Some(i) if i > 0 => 0.5 * (self.scale * p.m[i - 1] + right),
            _ => right,
        }
    }

    /// Whether the slope jumps at the points (linear interpolation).
    pub fn has_kinks(&self) -> bool {
        self.interpolation == Interpolation::Linear && self.points.x.len() > 2
    }

    /// A continuous function of `x` that changes sign at each interior point of a linear
    /// table, and only there: `(-1)^j` times the distance to the nearer end of segment
    /// `j`, over that segment's length (so the switching function the solvers bisect
    /// sees every kink). `1` for a table without kinks.
    #[inline]
    pub fn kink_margin(&self, x: f64) -> f64 {
        if !self.has_kinks() {
            return 1.0;
        }
        let p = &*self.points;
        let n = p.x.len();
        let j = self.segment(x);
        let (x0, x1) = (p.x[j], p.x[j + 1]);
        // The end segments reach to infinity on their outer side.
        let left = if j == 0 { f64::INFINITY } else { x - x0 };
        let right = if j == n - 2 { f64::INFINITY } else { x1 - x };
        let d = left.min(right) / (x1 - x0);
        let d = if d.is_finite() { d } else { 1.0 };
        if j.is_multiple_of(2) {
            d
        } else {
            -d
        }
    }

    /// The integral of the table from `a` to `b`, exact for both interpolations (the
    /// Hermite cubic integrates in closed form).
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        if b < a {
            return -self.integral(b, a);
        }
        let p = &*self.points;
        let n = p.x.len();
        // Breakpoints inside (a, b), then the pieces between them.
        let mut cuts = vec![a];
        cuts.extend(p.x.iter().copied().filter(|&v| v > a && v < b));
        cuts.push(b);
        let mut total = 0.0;
        for w in cuts.windows(2) {
            let (u, v) = (w[0], w[1]);
            let mid = 0.5 * (u + v);
            if mid <= p.x[0] || mid >= p.x[n - 1] || self.interpolation == Interpolation::Linear {
                // A straight piece: the trapezoid is exact.
                total += 0.5 * (self.eval(u) + self.eval(v)) * (v - u);
            } else {
                // A cubic piece: Simpson's rule is exact for cubics.
                total += (self.eval(u) + 4.0 * self.eval(mid) + self.eval(v)) * (v - u) / 6.0;
            }
        }
        total
    }
}

/// Fritsch-Carlson derivatives at the points (in the form of Fritsch and Butland, as in
/// SciPy's `PchipInterpolator`): the weighted harmonic mean of the two secants where they
/// have the same sign, zero where they do not; at the ends the three-point estimate,
/// limited so as to keep the shape.
fn pchip_slopes(x: &[f64], secant: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n == 2 {
        return vec![secant[0]; 2];
    }
    let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
    let mut m = vec![0.0; n];
    for k in 1..n - 1 {
        let (d0, d1) = (secant[k - 1], secant[k]);
        if d0 * d1 > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            m[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
        }
    }
    let edge = |h0: f64, h1: f64, d0: f64, d1: f64| {
        let m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if m.signum() != d0.signum() || d0 == 0.0 {
            0.0
        } else if d0.signum() != d1.signum() && m.abs() > 3.0 * d0.abs() {
            3.0 * d0
        } else {
            m
        }
    };
    m[0] = edge(h[0], h[1], secant[0], secant[1]);
    m[n - 1] = edge(h[n - 2], h[n - 3], secant[n - 2], secant[n - 3]);
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn table(x: &[f64], y: &[f64], i: Interpolation) -> Table {
        Table::new(x.to_vec(), y.to_vec(), i).expect("valid")
    }

    #[test]
    fn both_interpolations_pass_through_the_points_and_extrapolate_linearly() {
        let (x, y) = (
            [-1.0, -0.2, 0.0, 0.3, 1.5],
            [-900.0, -300.0, 0.0, 600.0, 1500.0],
        );
        for i in [Interpolation::Linear, Interpolation::Pchip] {
            let t = table(&x, &y, i);
            for k in 0..x.len() {
                assert_eq!(t.eval(x[k]), y[k], "{i:?} at {}", x[k]);
            }
            let (_, m_end) = t.eval_with_slope(1.5);
            assert!((t.eval(2.5) - (1500.0 + m_end)).abs() < 1e-9, "{i:?}");
            let (_, m0) = t.eval_with_slope(-1.0);
            assert!((t.eval(-3.0) - (-900.0 - 2.0 * m0)).abs() < 1e-9, "{i:?}");
        }
        // The linear table's end slopes are its end segments'.
        let t = table(&x, &y, Interpolation::Linear);
        assert_eq!(t.eval(-2.0), -900.0 - 750.0);
        assert_eq!(t.eval(0.15), 300.0);
    }

    #[test]
    fn a_table_of_a_line_is_that_line_everywhere() {
        let x = [-0.5, -0.1, 0.0, 0.2, 0.7];
        let y: Vec<f64> = x.iter().map(|v| 1500.0 * v).collect();
        for i in [Interpolation::Linear, Interpolation::Pchip] {
            let t = table(&x, &y, i);
            for k in -40..=40 {
                let v = k as f64 * 0.025;
                assert!((t.eval(v) - 1500.0 * v).abs() < 1e-10, "{i:?} {v}");
            }
        }
    }

    #[test]
    fn bad_points_are_refused_with_their_index() {
        let lin = Interpolation::Linear;
        assert_eq!(
            Table::new(vec![0.0], vec![1.0], lin),
            Err(TableError::TooFew { count: 1 })
        );
        assert_eq!(
            Table::new(vec![0.0, 1.0, 1.0], vec![0.0, 1.0, 2.0], lin),
            Err(TableError::NotIncreasing {
                index: 2,
                x: 1.0,
                previous: 1.0
            })
        );
        assert!(matches!(
            Table::new(vec![0.0, f64::NAN], vec![0.0, 1.0], lin),
            Err(TableError::NonFinite { index: 1, value }) if value.is_nan()
        ));
        let e = TableError::NotIncreasing {
            index: 2,
            x: 0.1,
            previous: 0.2,
        }
        .for_points("vehicle.damper.points", "velocity");
        assert_eq!(
            e.to_string(),
            "invalid vehicle.damper.points[2] = 0.1: expected a velocity greater than the previous point's 0.2 (strictly increasing)"
        );
    }

    #[test]
    fn the_kink_margin_changes_sign_at_every_interior_point_only() {
        let t = table(
            &[0.0, 1.0, 3.0, 4.0],
            &[0.0, 1.0, 0.0, 2.0],
            Interpolation::Linear,
        );
        let sign = |v: f64| t.kink_margin(v) > 0.0;
        assert!(sign(-5.0) && sign(0.5) && sign(0.99));
        assert!(!sign(1.01) && !sign(2.0) && !sign(2.99));
        assert!(sign(3.01) && sign(10.0));
        assert!(t.kink_margin(1.0).abs() < 1e-15 && t.kink_margin(3.0).abs() < 1e-15);
        let smooth = table(&[0.0, 1.0, 3.0], &[0.0, 1.0, 0.0], Interpolation::Pchip);
        assert_eq!(smooth.kink_margin(1.0), 1.0);
    }

    #[test]
    fn integrals_are_exact_for_lines_and_cubics() {
        let x = [-1.0, 0.0, 0.5, 2.0];
        let y = [-3.0, 0.0, 1.0, 1.5];
        let lin = table(&x, &y, Interpolation::Linear);
        // Trapezoids: -1.5 + 0.25 + 1.875, and the extrapolated piece past 2 (slope 1/3).
        assert!((lin.integral(-1.0, 2.0) - 0.625).abs() < 1e-14);
        assert!((lin.integral(2.0, 3.0) - (1.5 + 1.0 / 6.0)).abs() < 1e-14);
        let p = table(&x, &y, Interpolation::Pchip);
        let fine: f64 = (0..200_000)
            .map(|k| {
                let v = -1.5 + (k as f64 + 0.5) * 4.0e-5;
                p.eval(v) * 4.0e-5
            })
            .sum();
        assert!((p.integral(-1.5, 6.5) - fine).abs() < 1e-6, "{fine}");
    }

    proptest! {
        #[test]
        fn pchip_preserves_monotone_data_and_never_leaves_the_data_range(
            steps in prop::collection::vec((0.01f64..2.0, 0.0f64..5.0), 2..12),
            x0 in -3.0f64..3.0,
            y0 in -100.0f64..100.0,
        ) {
            let mut x = vec![x0];
            let mut y = vec![y0];
            for (dx, dy) in &steps {
                x.push(x.last().unwrap() + dx);
                y.push(y.last().unwrap() + dy);
            }
            let t = Table::new(x.clone(), y.clone(), Interpolation::Pchip).unwrap();
            let (lo, hi) = (x[0], *x.last().unwrap());
            let mut prev = t.eval(lo);
            for k in 1..=400 {
                let v = lo + (hi - lo) * k as f64 / 400.0;
                let f = t.eval(v);
                prop_assert!(f >= prev - 1e-9 * (1.0 + prev.abs()), "{} < {} at {}", f, prev, v);
                prev = f;
                // Within the segment's end values: no overshoot.
                let j = x.partition_point(|&a| a <= v).clamp(1, x.len() - 1) - 1;
                let (a, b) = (y[j].min(y[j + 1]), y[j].max(y[j + 1]));
                prop_assert!(f >= a - 1e-9 * (1.0 + a.abs()) && f <= b + 1e-9 * (1.0 + b.abs()));
            }
        }
    }
}

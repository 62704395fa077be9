//! Struts in lanes: `L` struts evaluated together, one per lane, for the batch engine.
//!
//! Lanes whose struts are made of the same elements (the cases of one sweep, which
//! differ in scale factors, gaps and coefficients) are evaluated as vectors: a table
//! the lanes share by comparisons and selects on its points, the polynomial, digressive
//! and stop laws with one parameter vector each. Every lane performs the operations of
//! [`Strut::parts`] in their order, so lane `i` equals the single strut's force bit for
//! bit; lanes of struts made differently are evaluated one by one.

use super::elements::{is_cubic, polynomial, Curve, Stop, StopSide};
use super::table::Table;
use super::Strut;
use crate::simd::lanes::{Lanes, Pick, PortablePick};

/// `L` struts, one per lane; see [`StrutLanes::parts`].
#[derive(Debug, Clone)]
pub struct StrutLanes<const L: usize> {
    form: Form<L>,
}

#[derive(Debug, Clone)]
enum Form<const L: usize> {
    /// The same elements in every lane.
    Shared(Box<Shared<L>>),
    /// Different elements: each lane its own strut.
    Each(Vec<Strut>),
}

#[derive(Debug, Clone)]
struct Shared<const L: usize> {
    spring: CurveLanes<L>,
    /// Whether every lane's spring is given about the static position, so that its
    /// `s0` (-0) and `g0` (0) change no bit ([`Strut::spring_force`]).
    about_static: bool,
    s0: Lanes<L>,
    g0: Lanes<L>,
    bump_stop: Option<StopLanes<L>>,
    rebound_stop: Option<StopLanes<L>>,
    damper: CurveLanes<L>,
    /// Breakaway force and smoothing velocity.
    friction: Option<(Lanes<L>, Lanes<L>)>,
}

/// One [`Curve`] per lane.
#[derive(Debug, Clone)]
enum CurveLanes<const L: usize> {
    Polynomial {
        k: [Lanes<L>; 4],
        sign_preserving: bool,
        /// Whether every lane's polynomial skips its last coefficient ([`is_cubic`]).
        cubic: bool,
    },
    /// One table's points (lane 0's), each lane's factor.
    Table { table: Table, scale: Lanes<L> },
    Digressive {
        bump_low: Lanes<L>,
        bump_high: Lanes<L>,
        bump_knee: Lanes<L>,
        rebound_low: Lanes<L>,
        rebound_high: Lanes<L>,
        rebound_knee: Lanes<L>,
    },
    /// Curves of different kinds or points, lane by lane.
    Each(Vec<Curve>),
}

#[derive(Debug, Clone)]
struct StopLanes<const L: usize> {
    side: StopSide,
    gap: Lanes<L>,
    stiffness: CurveLanes<L>,
    damping: Lanes<L>,
    damping_depth: Lanes<L>,
    /// Whether any lane's stop is damped.
    damped: bool,
}

fn lanes<const L: usize, T>(items: &[&T; L], f: impl Fn(&T) -> f64) -> Lanes<L> {
    Lanes::from_fn(|i| f(items[i]))
}

/// `f` of every lane's item, when every lane has one.
fn every<'a, const L: usize, S, T>(
    items: &[&'a S; L],
    f: impl Fn(&'a S) -> Option<T>,
) -> Option<[T; L]> {
    let found: Option<Vec<T>> = items.iter().map(|&s| f(s)).collect();
    found.and_then(|v| v.try_into().ok())
}

impl<const L: usize> CurveLanes<L> {
    fn new(curves: [&Curve; L]) -> Self {
        let poly = every(&curves, |c| match c {
            Curve::Polynomial {
                coefficients,
                sign_preserving,
            } => Some((coefficients, *sign_preserving)),
            _ => None,
        });
        if let Some(p) = poly.filter(|p| p.iter().all(|q| q.1 == p[0].1)) {
            return CurveLanes::Polynomial {
                k: std::array::from_fn(|n| Lanes::from_fn(|i| p[i].0[n])),
                sign_preserving: p[0].1,
                cubic: p.iter().all(|q| is_cubic(q.0)),
            };
        }
        let tables = every(&curves, |c| match c {
            Curve::Table(t) => Some(t),
            _ => None,
        });
        if let Some(t) = tables.filter(|t| t.iter().all(|u| u.same_points(t[0]))) {
            return CurveLanes::Table {
                table: t[0].clone(),
                scale: lanes(&t, |t| t.scale()),
            };
        }
        let digressive = every(&curves, |c| match c {
            Curve::Digressive(d) => Some(d),
            _ => None,
        });
        if let Some(d) = digressive {
            return CurveLanes::Digressive {
                bump_low: lanes(&d, |d| d.bump_low),
                bump_high: lanes(&d, |d| d.bump_high),
                bump_knee: lanes(&d, |d| d.bump_knee),
                rebound_low: lanes(&d, |d| d.rebound_low),
                rebound_high: lanes(&d, |d| d.rebound_high),
                rebound_knee: lanes(&d, |d| d.rebound_knee),
            };
        }
        CurveLanes::Each(curves.iter().map(|&c| c.clone()).collect())
    }

    /// [`Curve::eval`] in every lane.
    #[inline(always)]
    fn eval<P: Pick>(&self, pick: P, x: Lanes<L>) -> Lanes<L> {
        match self {
            CurveLanes::Polynomial {
                k,
                sign_preserving,
                cubic,
            } => {
                let s = if *sign_preserving { x.abs() } else { x };
                // Lanes of mixed forms take the full one: the same bits for finite `x`.
                polynomial(x, s, k, *cubic)
            }
            CurveLanes::Table { table, scale } => *scale * table.unscaled_lanes(pick, x),
            CurveLanes::Digressive {
                bump_low,
                bump_high,
                bump_knee,
                rebound_low,
                rebound_high,
                rebound_knee,
            } => {
                let (rk, bk) = (*rebound_knee, *bump_knee);
                let rebound = pick.le_select(
                    x,
                    rk,
                    *rebound_low * x,
                    *rebound_low * rk + *rebound_high * (x - rk),
                );
                let bump = pick.ge_select(
                    x,
                    -bk,
                    *bump_low * x,
                    -*bump_low * bk + *bump_high * (x + bk),
                );
                pick.ge_select(x, Lanes::splat(0.0), rebound, bump)
            }
            CurveLanes::Each(curves) => each_curve(curves, x),
        }
    }
}

/// [`CurveLanes::Each`]: out of line, so that the kernels inline the vector forms only.
#[inline(never)]
fn each_curve<const L: usize>(curves: &[Curve], x: Lanes<L>) -> Lanes<L> {
    Lanes::from_fn(|i| curves[i].eval(x.0[i]))
}

/// [`Form::Each`]: out of line, as [`each_curve`].
#[inline(never)]
fn each_strut<const L: usize>(struts: &[Strut], d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
    let mut spring = Lanes::splat(0.0);
    let mut damper = Lanes::splat(0.0);
    for (i, strut) in struts.iter().enumerate().take(L) {
        (spring.0[i], damper.0[i]) = strut.parts(d.0[i], w.0[i]);
    }
    (spring, damper)
}

impl<const L: usize> StopLanes<L> {
    fn new(stops: [&Stop; L]) -> Self {
        Self {
            side: stops[0].side,
            gap: lanes(&stops, |s| s.gap),
            stiffness: CurveLanes::new(stops.map(|s| &s.stiffness)),
            damping: lanes(&stops, |s| s.damping),
            damping_depth: lanes(&stops, |s| s.damping_depth),
            damped: stops.iter().any(|s| s.damping != 0.0),
        }
    }

    /// [`Stop::force`] in every lane.
    #[inline(always)]
    fn force<P: Pick>(&self, pick: P, d: Lanes<L>, w: Lanes<L>) -> Lanes<L> {
        let zero = Lanes::splat(0.0);
        let (p, rate) = match self.side {
            StopSide::Bump => (-self.gap - d, -w),
            StopSide::Rebound => (d - self.gap, w),
        };
        if p.all_le(0.0) {
            // No lane engaged (the common case): the force every lane's single run gives.
            return match self.side {
                StopSide::Bump => -zero,
                StopSide::Rebound => zero,
            };
        }
        // A lane not engaged gives no force whatever its law says (the select below), so
        // it is evaluated at the deepest lane's penetration instead: a table's work then
        // spans the segments of the engaged lanes only, where the free lanes would pull
        // in its first segment and its straight continuation below the first point.
        let q = pick.le_select(p, zero, Lanes::splat(p.bounds().1), p);
        let k = self.stiffness.eval(pick, q);
        let stiff = k.zip(zero, f64::max);
        let push = if self.damped {
            let damped =
                (k + self.damping * rate * q / (q + self.damping_depth)).zip(zero, f64::max);
            // Lanes whose damping is exactly 0 take the stiffness alone.
            let c = self.damping;
            pick.ge_select(c, zero, pick.le_select(c, zero, stiff, damped), damped)
        } else {
            stiff
        };
        let n = pick.le_select(p, zero, zero, push);
        match self.side {
            StopSide::Bump => -n,
            StopSide::Rebound => n,
        }
    }
}

impl<const L: usize> StrutLanes<L> {
    /// The struts of the lanes, lane `i` holding `struts[i]`.
    pub fn new(struts: [&Strut; L]) -> Self {
        fn same<const L: usize, T: PartialEq>(struts: &[&Strut; L], f: fn(&Strut) -> T) -> bool {
            let first = f(struts[0]);
            struts.iter().all(|&s| f(s) == first)
        }
        // Each slot's stop on the same side in every lane (`Strut` does not insist that
        // its bump stop acts in bump), or absent in every lane.
        let alike = same(&struts, |s| s.bump_stop.as_ref().map(|b| b.side))
            && same(&struts, |s| s.rebound_stop.as_ref().map(|b| b.side))
            && same(&struts, |s| s.friction.is_some());
        if !alike {
            return Self {
                form: Form::Each(struts.iter().map(|&s| s.clone()).collect()),
            };
        }
        // Every lane has each of these or none has (`alike`).
        let stop = |f: fn(&Strut) -> Option<&Stop>| every(&struts, f).map(StopLanes::new);
        let friction = every(&struts, |s| s.friction.as_ref())
            .map(|f| (lanes(&f, |f| f.force), lanes(&f, |f| f.velocity_scale)));
        Self {
            form: Form::Shared(Box::new(Shared {
                spring: CurveLanes::new(struts.map(|s| &s.spring.law)),
                about_static: struts
                    .iter()
                    .all(|s| s.spring.reference == super::Reference::Static),
                s0: lanes(&struts, |s| s.s0),
                g0: lanes(&struts, |s| s.g0),
                bump_stop: stop(|s| s.bump_stop.as_ref()),
                rebound_stop: stop(|s| s.rebound_stop.as_ref()),
                damper: CurveLanes::new(struts.map(|s| &s.damper)),
                friction,
            })),
        }
    }

    /// Whether the lanes' struts have the same elements (the same stops and friction),
    /// so that they are evaluated as vectors. An element whose lanes differ in kind (a
    /// table in one, a polynomial in another), in a polynomial's form or in a table's
    /// points still goes lane by lane.
    pub fn is_shared(&self) -> bool {
        matches!(self.form, Form::Shared(_))
    }

    /// [`Strut::parts`] in every lane: `(spring + stops, damper + friction)`, N.
    ///
    /// Out of line: inlined into an integrator's loop, the choices among the lanes'
    /// element kinds would be hoisted out of it, one copy of the loop for each
    /// combination, and the kernels would take many minutes to compile.
    #[inline(never)]
    pub fn parts(&self, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        self.parts_inline(PortablePick, d, w)
    }

    /// [`StrutLanes::parts`] compiled for AVX2, whose blends select lanes in one
    /// instruction.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline(never)]
    pub unsafe fn parts_avx2(&self, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        // SAFETY: the caller's promise: the CPU has AVX2; this function is built with it.
        self.parts_inline(unsafe { crate::simd::lanes::Avx2Pick::new() }, d, w)
    }

    /// [`StrutLanes::parts`] compiled for AVX-512F, whose compares and blends take eight
    /// lanes at a time.
    ///
    /// # Safety
    /// The CPU must have AVX-512F.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    #[inline(never)]
    pub unsafe fn parts_avx512(&self, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        // SAFETY: the caller's promise: the CPU has AVX-512F; this function is built with
        // it.
        self.parts_inline(unsafe { crate::simd::lanes::Avx512Pick::new() }, d, w)
    }

    #[inline(always)]
    fn parts_inline<P: Pick>(&self, pick: P, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        let s = match &self.form {
            Form::Shared(s) => s,
            Form::Each(struts) => return each_strut(struts, d, w),
        };
        let spring = if s.about_static {
            s.spring.eval(pick, d)
        } else {
            s.spring.eval(pick, s.s0 + d) - s.g0
        };
        let stops = match (&s.bump_stop, &s.rebound_stop) {
            (Some(b), Some(r)) => b.force(pick, d, w) + r.force(pick, d, w),
            (Some(stop), None) | (None, Some(stop)) => stop.force(pick, d, w),
            (None, None) => Lanes::splat(0.0),
        };
        let mut damping = s.damper.eval(pick, w);
        if let Some((force, scale)) = &s.friction {
            damping = damping + *force * crate::simd::hyperbolic::tanh(w / *scale);
        }
        (spring + stops, damping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{preset, PolynomialForm};
    use crate::strut::{Digressive, Elements, Friction, Interpolation, Reference, Spring};

    /// An asymmetric digressive damper.
    fn digressive() -> Curve {
        Curve::Digressive(Digressive {
            bump_low: 1100.0,
            bump_high: 500.0,
            bump_knee: 0.12,
            rebound_low: 2600.0,
            rebound_high: 1200.0,
            rebound_knee: 0.15,
        })
    }

    fn table(x: &[f64], y: &[f64], interpolation: Interpolation) -> Curve {
        Curve::Table(Table::new(x.to_vec(), y.to_vec(), interpolation).expect("table"))
    }

    /// A strut of every element; `i` varies its parameters as a sweep would.
    fn strut(i: usize, damper: &Curve) -> Strut {
        let f = 1.0 + 0.1 * i as f64;
        let car = preset("car").expect("car").car;
        let spring = table(
            &[-0.3, -0.2, -0.1, 0.0],
            &[-6700.0, -4350.0, -2150.0, 0.0],
            Interpolation::Linear,
        );
        let bump = table(
            &[0.0, 0.005, 0.01, 0.02, 0.03, 0.045],
            &[0.0, 120.0, 300.0, 1100.0, 3200.0, 16000.0],
            Interpolation::Pchip,
        );
        let elements = Elements {
            spring: Spring {
                law: spring.scaled(f),
                reference: Reference::FreeLength,
                preload: 0.0,
            },
            damper: damper.scaled(f),
            bump_stop: Some(Stop {
                side: StopSide::Bump,
                gap: 0.02 * f,
                stiffness: bump,
                damping: if i.is_multiple_of(2) { 800.0 } else { 0.0 },
                damping_depth: 0.002,
            }),
            rebound_stop: Some(Stop {
                side: StopSide::Rebound,
                gap: 0.025,
                stiffness: Curve::Polynomial {
                    coefficients: [2e5 * f, 0.0, 1e8, 0.0],
                    sign_preserving: false,
                },
                damping: 0.0,
                damping_depth: 0.002,
            }),
            friction: Some(Friction {
                force: 40.0 * f,
                velocity_scale: 0.01,
            }),
        };
        Strut::new(&car, PolynomialForm::Literal, elements, "vehicle").expect("strut")
    }

    /// Lanes `L` of `struts` (repeated as needed) against each strut, bit for bit, by
    /// the portable evaluation and those of AVX2 and AVX-512F where the CPU has them; the
    /// lanes' deflections `spread` apart.
    fn check_lanes<const L: usize>(struts: &[&Strut], shared: bool, spread: f64) {
        let lanes = StrutLanes::<L>::new(std::array::from_fn(|i| struts[i % struts.len()]));
        assert_eq!(lanes.is_shared(), shared);
        let mut count = 0;
        for a in -60..=60 {
            for b in -20..=20 {
                // Deflections across every table point and stop, velocities across
                // the knees; each lane a different point.
                let d = Lanes::from_fn(|i| 0.001 * a as f64 + spread * i as f64);
                let w = Lanes::from_fn(|i| 0.05 * b as f64 - 20.0 * spread * i as f64);
                let mut got = vec![lanes.parts(d, w)];
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2.
                    got.push(unsafe { lanes.parts_avx2(d, w) });
                }
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU has AVX-512F.
                    got.push(unsafe { lanes.parts_avx512(d, w) });
                }
                for (spring, damper) in got {
                    for i in 0..L {
                        let (s, c) = struts[i % struts.len()].parts(d.0[i], w.0[i]);
                        assert_eq!(spring.0[i].to_bits(), s.to_bits(), "spring {i} {d:?}");
                        assert_eq!(damper.0[i].to_bits(), c.to_bits(), "damper {i} {w:?}");
                        count += usize::from(s != 0.0);
                    }
                }
            }
        }
        assert!(count > 1000);
    }

    fn check(struts: [&Strut; 4], shared: bool) {
        for spread in [0.0, 0.0007, 0.02] {
            check_lanes::<4>(&struts, shared, spread);
            check_lanes::<8>(&struts, shared, spread);
            check_lanes::<16>(&struts, shared, spread);
        }
    }

    #[test]
    fn lanes_of_one_design_are_vectors_equal_to_each_strut_bit_for_bit() {
        let damper = table(
            &[-1.0, -0.3, -0.05, 0.0, 0.05, 0.3, 1.0],
            &[-6000.0, -2500.0, -600.0, 0.0, 1400.0, 5500.0, 12000.0],
            Interpolation::Pchip,
        );
        let s: Vec<Strut> = (0..4).map(|i| strut(i, &damper)).collect();
        check([&s[0], &s[1], &s[2], &s[3]], true);
        let digressive = digressive();
        let s: Vec<Strut> = (0..4).map(|i| strut(i, &digressive)).collect();
        check([&s[0], &s[1], &s[2], &s[3]], true);
        // A table of many points: blends over the lanes' segments, or lane by lane where
        // the lanes lie far apart on it.
        let x: Vec<f64> = (0..40).map(|k| -1.0 + 0.05 * k as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 3000.0 * v + 500.0 * v * v.abs()).collect();
        let long = table(&x, &y, Interpolation::Pchip);
        let s: Vec<Strut> = (0..4).map(|i| strut(i, &long)).collect();
        check([&s[0], &s[1], &s[2], &s[3]], true);
    }

    /// Every window of `L` of `xs` (wrapping) as the lanes of `t`, by `pick`, against the
    /// table's scalar evaluation bit for bit.
    fn check_table_lanes<const L: usize, P: Pick>(pick: P, t: &Table, xs: &[f64]) {
        for start in 0..xs.len() {
            let x = Lanes::<L>::from_fn(|i| xs[(start + i) % xs.len()]);
            for (i, v) in t.unscaled_lanes(pick, x).0.iter().enumerate() {
                let want = t.eval(x.0[i]);
                assert!(
                    v.to_bits() == want.to_bits() || (v.is_nan() && want.is_nan()),
                    "{} points, {L} lanes, at {}: {v} against {want}",
                    t.x().len(),
                    x.0[i]
                );
            }
        }
    }

    fn check_table<P: Pick>(pick: P, t: &Table, xs: &[f64]) {
        check_table_lanes::<4, P>(pick, t, xs);
        check_table_lanes::<8, P>(pick, t, xs);
        check_table_lanes::<16, P>(pick, t, xs);
    }

    #[test]
    fn a_table_in_lanes_is_its_scalar_self_at_points_ends_infinities_and_nan() {
        // From 2 points to 19: the lanes blended across every segment they span, and
        // lane by lane where more than 16 points lie between them.
        for n in 2..=19 {
            for interpolation in [Interpolation::Pchip, Interpolation::Linear] {
                let x: Vec<f64> = (0..n)
                    .map(|k| -1.0 + 2.0 * (k as f64 / (n - 1) as f64).powi(2))
                    .collect();
                let y: Vec<f64> = x.iter().map(|v| 3000.0 * v + 900.0 * v * v.abs()).collect();
                let t = Table::new(x.clone(), y, interpolation).expect("table");
                let mut xs = vec![
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    f64::NAN,
                    -0.0,
                    0.0,
                    -3.0,
                    3.0,
                ];
                for w in x.windows(2) {
                    xs.extend([w[0], w[0].next_down(), w[0].next_up(), 0.5 * (w[0] + w[1])]);
                }
                xs.extend([x[n - 1], x[n - 1].next_down(), x[n - 1].next_up()]);
                check_table(PortablePick, &t, &xs);
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2.
                    check_table(unsafe { crate::simd::lanes::Avx2Pick::new() }, &t, &xs);
                }
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU has AVX-512F.
                    check_table(unsafe { crate::simd::lanes::Avx512Pick::new() }, &t, &xs);
                }
            }
        }
    }

    #[test]
    fn stops_on_other_sides_in_one_slot_are_not_shared() {
        let s = strut(0, &digressive());
        let mut flipped = s.clone();
        if let Some(stop) = flipped.bump_stop.as_mut() {
            stop.side = StopSide::Rebound;
        }
        check([&s, &s, &flipped, &s], false);
    }

    #[test]
    fn lanes_of_different_designs_are_each_strut_bit_for_bit() {
        let poly = Curve::Polynomial {
            coefficients: [1385.4, 500.0, 0.0, 0.0],
            sign_preserving: true,
        };
        let digressive = digressive();
        // Curves of different kinds in one element: that element lane by lane.
        let s = [
            strut(0, &poly),
            strut(1, &digressive),
            strut(2, &poly),
            strut(3, &poly),
        ];
        check([&s[0], &s[1], &s[2], &s[3]], true);
        // A lane without friction: every strut on its own.
        let mut bare = strut(3, &poly);
        bare.friction = None;
        check([&s[0], &s[1], &s[2], &bare], false);
    }
}

//! Force laws of the suspension and the tyre, as concrete types for the hot loop.

use super::QuarterCar;
use std::marker::PhantomData;

/// Suspension and tyre force laws.
///
/// Implementations are small `Copy` values; the equations of motion are generic over
/// them, so each law is compiled into its own loop with no dispatch per call.
pub trait ForceLaw: Copy + Send + Sync + std::fmt::Debug {
    /// Whether [`ForceLaw::tyre`] uses the rate of tyre deflection, and so needs the
    /// road's rate. Known at compile time, so problems skip evaluating it otherwise.
    const USES_ROAD_RATE: bool;

    /// The suspension force's parts `(Fk(d), Fc(w))`, spring and damper, for deflection
    /// `d = x1 - x2` (m) and relative velocity `w = v1 - v2` (m/s), N, positive when they
    /// pull the masses together. The equations of motion add them to the tyre force in
    /// the order that keeps the solvers' chain of dependent operations short (see
    /// [`crate::problem::QuarterCarProblem::point_with`]).
    fn suspension_parts(&self, d: f64, w: f64) -> (f64, f64);

    /// Suspension force `Fk(d) + Fc(w)`, N.
    #[inline(always)]
    fn suspension(&self, d: f64, w: f64) -> f64 {
        let (spring, damper) = self.suspension_parts(d, w);
        spring + damper
    }
    /// Tyre force `Ft(e, e')` for tyre deflection `e = x2 - r` (m) and its rate (m/s), N,
    /// measured from the static load and positive when the tyre pulls the wheel down.
    fn tyre(&self, e: f64, e_rate: f64) -> f64;

    /// Whether the tyre can leave the road (see [`super::Unilateral`]). Known at compile
    /// time, so laws that cannot compile no contact handling.
    const CAN_LEAVE_ROAD: bool = false;

    /// Whether both forces are linear in their arguments (`suspension(d, w) = k d + c w`,
    /// `tyre(e, e') = kt e + ct e'`), so the equations of motion are affine in the state.
    /// Known at compile time; solvers may exploit it (see
    /// [`crate::solver::OdeProblem::AFFINE`]).
    const LINEAR: bool = false;

    /// Whether the suspension law's slope jumps somewhere in `(d, w)` (an end stop
    /// engaging, a damper's knee), marked by [`Self::kink_margin`]. Known at compile time;
    /// the problem then has state events where the margin changes sign.
    const HAS_KINKS: bool = false;

    /// A continuous function of deflection and relative velocity whose sign changes
    /// exactly where the suspension law's slope jumps. Only meaningful when
    /// [`Self::HAS_KINKS`].
    #[inline(always)]
    fn kink_margin(&self, _d: f64, _w: f64) -> f64 {
        1.0
    }

    /// How far the tyre is from losing contact: the total load its unclamped law would
    /// give, N (positive in contact). Only meaningful when [`Self::CAN_LEAVE_ROAD`].
    #[inline(always)]
    fn contact_margin(&self, _e: f64, _e_rate: f64) -> f64 {
        f64::INFINITY
    }
}

/// Tyre damping, as a type: [`Undamped`] (the study's tyre) or [`Damped`].
///
/// A type rather than a value so that an undamped tyre compiles to code that never asks
/// the road for its rate.
pub trait TyreDamping: Copy + Send + Sync + std::fmt::Debug {
    /// Whether the force depends on the deflection rate.
    const PRESENT: bool;
    /// From the damping coefficient ct, N s/m.
    fn new(ct: f64) -> Self;
    /// Damping force for deflection rate `e_rate`, N.
    fn force(&self, e_rate: f64) -> f64;
}

/// No tyre damping.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Undamped;

/// Viscous tyre damping `ct e'`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Damped(pub f64);

impl TyreDamping for Undamped {
    const PRESENT: bool = false;
    fn new(_ct: f64) -> Self {
        Undamped
    }
    /// `-0.0`, the additive identity of floating point (`x + -0.0` is `x` for every `x`,
    /// `-0.0` included, where `x + 0.0` turns `-0.0` into `+0.0`): adding it is exact, so
    /// the compiler drops the addition and an undamped law costs nothing for its tyre
    /// damping.
    #[inline(always)]
    fn force(&self, _e_rate: f64) -> f64 {
        -0.0
    }
}

impl TyreDamping for Damped {
    const PRESENT: bool = true;
    fn new(ct: f64) -> Self {
        Damped(ct)
    }
    #[inline(always)]
    fn force(&self, e_rate: f64) -> f64 {
        self.0 * e_rate
    }
}

/// The linear laws `k1 d + c1 w` and `kt1 e + ct e'`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearForces<D: TyreDamping = Undamped> {
    k1: f64,
    c1: f64,
    kt1: f64,
    damping: D,
}

impl<D: TyreDamping> LinearForces<D> {
    /// The linear part of `car`.
    pub fn new(car: &QuarterCar) -> Self {
        Self {
            k1: car.k1,
            c1: car.c1,
            kt1: car.kt1,
            damping: D::new(car.ct),
        }
    }
}

impl<D: TyreDamping> ForceLaw for LinearForces<D> {
    const USES_ROAD_RATE: bool = D::PRESENT;
    const LINEAR: bool = true;
    #[inline(always)]
    fn suspension_parts(&self, d: f64, w: f64) -> (f64, f64) {
        (self.k1 * d, self.c1 * w)
    }
    #[inline(always)]
    fn tyre(&self, e: f64, e_rate: f64) -> f64 {
        self.kt1 * e + self.damping.force(e_rate)
    }
}

/// How a polynomial's even powers are formed: the factor `s(x)` in `x P(s(x))`.
pub trait EvenPower: Copy + Send + Sync + std::fmt::Debug + Default {
    /// `x` for the literal form, `|x|` for the sign-preserving form.
    fn s(x: f64) -> f64;
}

/// The study's literal form: `k2 d^2`, `k4 d^4`, ... (asymmetric elements).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Literal;

/// The sign-preserving form: `k2 d|d|`, `k4 d^3|d|`, ... (symmetric elements).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SignPreserving;

impl EvenPower for Literal {
    #[inline(always)]
    fn s(x: f64) -> f64 {
        x
    }
}

impl EvenPower for SignPreserving {
    #[inline(always)]
    fn s(x: f64) -> f64 {
        x.abs()
    }
}

/// Polynomial laws: spring of degree 4, damper of degree 3, tyre of degree 2 (plus linear
/// tyre damping).
///
/// Each is evaluated as `x P(s(x))` with `P` in Horner form: with `s(x) = x` this is the
/// literal polynomial; with `s(x) = |x|` each even power becomes sign-preserving
/// (`k2 d|d|`, `k4 d^3|d|`) while odd powers are unchanged (`d |d|^2 = d^3`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolynomialForces<E: EvenPower, D: TyreDamping = Undamped> {
    k: [f64; 4],
    c: [f64; 3],
    kt: [f64; 2],
    damping: D,
    form: PhantomData<E>,
}

impl<E: EvenPower, D: TyreDamping> PolynomialForces<E, D> {
    /// The full polynomial laws of `car`.
    pub fn new(car: &QuarterCar) -> Self {
        Self {
            k: [car.k1, car.k2, car.k3, car.k4],
            c: [car.c1, car.c2, car.c3],
            kt: [car.kt1, car.kt2],
            damping: D::new(car.ct),
            form: PhantomData,
        }
    }

    /// Spring force alone, N.
    ///
    /// The polynomial is split in halves evaluated side by side (Estrin's scheme):
    /// `d ((k1 + k2 s) + s^2 (k3 + k4 s))`, three dependent operations shorter than
    /// Horner's form in the solvers' critical path.
    #[inline(always)]
    pub fn spring(&self, d: f64) -> f64 {
        let s = E::s(d);
        let k = &self.k;
        d * ((k[0] + s * k[1]) + (s * s) * (k[2] + s * k[3]))
    }

    /// Damper force alone, N: `w ((c1 + c2 s) + s^2 c3)`, split as the spring's.
    #[inline(always)]
    pub fn damper(&self, w: f64) -> f64 {
        let s = E::s(w);
        let c = &self.c;
        w * ((c[0] + s * c[1]) + (s * s) * c[2])
    }
}

impl<E: EvenPower, D: TyreDamping> ForceLaw for PolynomialForces<E, D> {
    const USES_ROAD_RATE: bool = D::PRESENT;
    #[inline(always)]
    fn suspension_parts(&self, d: f64, w: f64) -> (f64, f64) {
        (self.spring(d), self.damper(w))
    }
    #[inline(always)]
    fn tyre(&self, e: f64, e_rate: f64) -> f64 {
        e * (self.kt[0] + E::s(e) * self.kt[1]) + self.damping.force(e_rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::preset;

    fn laws() -> (
        PolynomialForces<Literal>,
        PolynomialForces<SignPreserving>,
        QuarterCar,
    ) {
        let c = preset("car-nl").unwrap().car;
        (PolynomialForces::new(&c), PolynomialForces::new(&c), c)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn literal_form_is_the_written_polynomial() {
        let (lit, _, c) = laws();
        for d in [-0.13, -0.02, 0.0, 0.04, 0.11] {
            let want = c.k1 * d + c.k2 * d.powi(2) + c.k3 * d.powi(3) + c.k4 * d.powi(4);
            assert!(close(lit.spring(d), want), "d = {d}");
        }
        for w in [-1.3, -0.2, 0.0, 0.5, 2.0] {
            let want = c.c1 * w + c.c2 * w.powi(2) + c.c3 * w.powi(3);
            assert!(close(lit.damper(w), want), "w = {w}");
        }
        for e in [-0.05, 0.0, 0.03] {
            let want = c.kt1 * e + c.kt2 * e.powi(2);
            assert!(close(lit.tyre(e, 0.7), want), "e = {e}");
        }
    }

    #[test]
    fn forms_agree_in_extension_and_differ_by_twice_the_even_terms_in_compression() {
        let (lit, sym, c) = laws();
        for x in [0.01, 0.07, 0.2] {
            // Positive argument: |x| = x, the two forms are the same polynomial.
            assert!(close(lit.spring(x), sym.spring(x)));
            assert!(close(lit.damper(x * 10.0), sym.damper(x * 10.0)));
            assert!(close(lit.tyre(x, 0.0), sym.tyre(x, 0.0)));
            // Negative argument: the literal even terms keep their sign, the
            // sign-preserving ones flip, so they differ by exactly twice the even terms.
            let d = -x;
            let even_k = c.k2 * d * d + c.k4 * d.powi(4);
            assert!(
                close(lit.spring(d) - sym.spring(d), 2.0 * even_k),
                "d = {d}"
            );
            let w = -10.0 * x;
            assert!(
                close(lit.damper(w) - sym.damper(w), 2.0 * c.c2 * w * w),
                "w = {w}"
            );
            assert!(
                close(lit.tyre(d, 0.0) - sym.tyre(d, 0.0), 2.0 * c.kt2 * d * d),
                "e = {d}"
            );
            // Sign-preserving laws are odd: symmetric elements.
            assert!(close(sym.spring(d), -sym.spring(x)));
            assert!(close(sym.damper(w), -sym.damper(-w)));
        }
        // The study's presets: k2 < 0 makes the literal spring firmer in bump (d < 0).
        assert!(lit.spring(-0.1).abs() > lit.spring(0.1).abs());
        // c2 > 0 makes the literal damper firmer in rebound (w > 0).
        assert!(lit.damper(1.0).abs() > lit.damper(-1.0).abs());
    }

    #[test]
    fn linear_law_ignores_higher_terms_and_damps_the_tyre_only_when_asked() {
        let mut c = preset("car-nl").unwrap().car;
        let undamped = LinearForces::<Undamped>::new(&c);
        assert_eq!(undamped.suspension(0.1, 0.5), c.k1 * 0.1 + c.c1 * 0.5);
        assert_eq!(undamped.tyre(0.01, 3.0), c.kt1 * 0.01);
        c.ct = 200.0;
        let damped = LinearForces::<Damped>::new(&c);
        assert_eq!(damped.tyre(0.01, 3.0), c.kt1 * 0.01 + 200.0 * 3.0);
        const { assert!(!LinearForces::<Undamped>::USES_ROAD_RATE) };
        const { assert!(PolynomialForces::<Literal, Damped>::USES_ROAD_RATE) };
    }
}

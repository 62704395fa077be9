//! Real suspension elements: a strut of spring, end stops, damper and friction in
//! parallel, with tabulated, digressive and polynomial laws.
//!
//! The sign convention is the model's (see [`crate::model`]): deflection `d = x1 - x2`
//! and relative velocity `w = v1 - v2` are positive in extension (rebound), and forces
//! are positive when they pull the masses together (resisting extension). Tables are
//! written in this convention: a damper's rebound forces at positive velocities, its
//! bump forces at negative ones.
//!
//! The strut's force is
//!
//! ```text
//! Fs(d, w) = [Fk(d) + Fbump(d, w) + Frebound(d, w)] + [Fc(w) + Ff(w)]
//! Fk(d)    = G(s0 + d) - G(s0)
//! ```
//!
//! where `G` is the spring's law about its reference and `s0` the static deflection
//! (see [`Reference`]): for a spring given about the static position `s0 = 0` and
//! `G(0) = 0`; for one given about its free length qcar solves the static equilibrium
//! `G(s0) = preload - Ms g` itself and reports it ([`Statics`]). Stop gaps are measured
//! from the static position (the clearance at ride height).
//!
//! [`StrutForces`] is the strut as a [`ForceLaw`]: a reference to the strut (whose tables
//! are shared behind [`std::sync::Arc`]), so that it stays a small `Copy` value, plus
//! the polynomial tyre.

mod elements;
mod lanes;
mod report;
mod spec;
mod table;

pub use elements::{Curve, Digressive, Friction, Stop, StopSide};
pub use lanes::StrutLanes;
pub use report::{ElementsSummary, StopSummary};
pub use spec::{
    swept_field, swept_fields, ElementKind, ElementSpec, StrutSpec, SweptField, KINDS, SWEPT_FIELDS,
};
pub use table::{Interpolation, Table, TableError};

use crate::error::{invalid, Error};
use crate::model::{ForceLaw, Model, PolynomialForm, QuarterCar, TyreDamping, GRAVITY};

/// Where a spring law's deflection is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Reference {
    /// From the static position: the law gives the force change from the static load,
    /// and passes through zero there (the study's convention).
    #[default]
    Static,
    /// From the spring's free (or installed) length: the law gives the spring's whole
    /// force, and qcar finds the static position under the sprung weight.
    FreeLength,
}

impl Reference {
    /// `static` or `free-length`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Static => "static",
            Self::FreeLength => "free-length",
        }
    }
}

/// The main spring: a law about a reference, with a preload.
#[derive(Debug, Clone, PartialEq)]
pub struct Spring {
    /// Force against deflection from the reference, N.
    pub law: Curve,
    /// Where the deflection is measured from.
    pub reference: Reference,
    /// Compressive force the spring carries at the reference (free-length reference
    /// only), N (>= 0).
    pub preload: f64,
}

/// The static equilibrium of a strut given about its free length.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Statics {
    /// Static deflection of the suspension from the spring's reference length, m
    /// (negative: compressed).
    pub suspension_deflection: f64,
    /// Static deflection of the tyre from its unloaded radius, m (negative: compressed).
    pub tyre_deflection: f64,
    /// Ride height: the sprung mass's height at rest above where it would be with the
    /// spring at its reference length and the tyre unloaded, m (negative: it sits lower).
    pub ride_height: f64,
    /// Spring force at rest, N (compressive, the sprung weight).
    pub spring_force: f64,
    /// Suspension stiffness at rest, dFk/dd, N/m.
    pub stiffness: f64,
}

/// The elements of a strut, before they are checked against a car.
#[derive(Debug, Clone, PartialEq)]
pub struct Elements {
    /// The main spring.
    pub spring: Spring,
    /// The damper's law of relative velocity.
    pub damper: Curve,
    /// The bump stop, if any.
    pub bump_stop: Option<Stop>,
    /// The rebound stop, if any.
    pub rebound_stop: Option<Stop>,
    /// Strut friction, if any.
    pub friction: Option<Friction>,
}

/// A strut: spring, optional bump and rebound stops, damper and optional friction, in
/// parallel. Build with [`Strut::new`], which validates it against the car.
#[derive(Debug, Clone, PartialEq)]
pub struct Strut {
    spring: Spring,
    damper: Curve,
    bump_stop: Option<Stop>,
    rebound_stop: Option<Stop>,
    friction: Option<Friction>,
    /// `s0`, the static deflection from the spring's reference, m.
    s0: f64,
    /// `G(s0)`, N.
    g0: f64,
    statics: Option<Statics>,
}

impl Strut {
    /// The strut of `elements` on `car` (whose sprung mass loads the spring and whose
    /// tyre, of polynomial `form`, carries the wheel). Errors name the field, under
    /// `prefix` (e.g. `vehicle`): no static equilibrium, a spring about the static
    /// position that does not pass through zero, a stop law that does not start from it.
    pub fn new(
        car: &QuarterCar,
        form: PolynomialForm,
        elements: Elements,
        prefix: &str,
    ) -> Result<Self, Error> {
        let Elements {
            spring,
            damper,
            bump_stop,
            rebound_stop,
            friction,
        } = elements;
        let field = |n: &str| crate::road::join(prefix, n);
        for stop in [&bump_stop, &rebound_stop].into_iter().flatten() {
            let name = format!("{}_stop", stop.side.name());
            let k0 = stop.stiffness.eval(0.0);
            if k0.abs() > 1e-9 * (1.0 + stop.stiffness.eval(stop.gap).abs()) {
                return Err(invalid(
                    field(&format!("{name}.points")),
                    format!("a force of {k0} N at zero penetration"),
                    "a stiffness law starting from (0, 0): a stop carries no force at engagement",
                ));
            }
        }
        let (s0, g0, statics) = match spring.reference {
            Reference::Static => {
                let g = spring.law.eval(0.0);
                let scale = spring
                    .law
                    .eval(0.05)
                    .abs()
                    .max(spring.law.eval(-0.05).abs());
                if g.abs() > 1e-6 * (1.0 + scale) {
                    return Err(invalid(
                        field("spring.points"),
                        format!("a force of {g} N at zero deflection"),
                        "a law through (0, 0) about the static position (or reference = \"free-length\" for the spring's whole force)",
                    ));
                }
                // -0, not 0: `-0 + d` is `d` for every `d`, zero's sign included, so
                // the spring's force skips the sum (`spring_force`) with the same bits.
                (-0.0, 0.0, None)
            }
            Reference::FreeLength => {
                let target = spring.preload - car.ms * GRAVITY;
                if target >= 0.0 {
                    return Err(invalid(
                        field("spring.preload"),
                        spring.preload,
                        format!(
                            "a preload below the sprung weight Ms g = {:.1} N (the strut would sit topped out)",
                            car.ms * GRAVITY
                        ),
                    ));
                }
                let s0 = solve_down(|s| spring.law.eval(s), target).ok_or_else(|| {
                    invalid(
                        field("spring"),
                        spring.law.describe(),
                        format!("a law that carries the sprung weight less the preload, {:.1} N, within 10 m of compression", -target),
                    )
                })?;
                let stiffness = spring.law.slope(s0);
                if stiffness.is_nan() || stiffness <= 0.0 {
                    return Err(invalid(
                        field("spring"),
                        format!("stiffness {stiffness} N/m at the static deflection {s0} m"),
                        "a spring stiffening under load (> 0 N/m at rest): the car would be unstable",
                    ));
                }
                let load = car.static_wheel_load();
                let e0 = solve_down(|e| tyre_force(car, form, e), -load).unwrap_or(-load / car.kt1);
                let statics = Statics {
                    suspension_deflection: s0,
                    tyre_deflection: e0,
                    ride_height: s0 + e0,
                    spring_force: spring.preload - spring.law.eval(s0),
                    stiffness,
                };
                (s0, target, Some(statics))
            }
        };
        Ok(Self {
            spring,
            damper,
            bump_stop,
            rebound_stop,
            friction,
            s0,
            g0,
            statics,
        })
    }

    /// The spring.
    pub fn spring(&self) -> &Spring {
        &self.spring
    }
    /// The damper's law of relative velocity.
    pub fn damper(&self) -> &Curve {
        &self.damper
    }
    /// The bump stop, if any.
    pub fn bump_stop(&self) -> Option<&Stop> {
        self.bump_stop.as_ref()
    }
    /// The rebound stop, if any.
    pub fn rebound_stop(&self) -> Option<&Stop> {
        self.rebound_stop.as_ref()
    }
    /// The friction, if any.
    pub fn friction(&self) -> Option<&Friction> {
        self.friction.as_ref()
    }
    /// The static equilibrium, for a spring given about its free length.
    pub fn statics(&self) -> Option<&Statics> {
        self.statics.as_ref()
    }

    /// The stops present.
    pub fn stops(&self) -> impl Iterator<Item = &Stop> {
        self.bump_stop.iter().chain(self.rebound_stop.iter())
    }

    /// The spring's force change from rest at deflection `d` from the static position, N.
    #[inline(always)]
    pub fn spring_force(&self, d: f64) -> f64 {
        match self.spring.reference {
            // `s0 = -0` and `g0 = 0` there: the sums below change no bit.
            Reference::Static => self.spring.law.eval(d),
            Reference::FreeLength => self.spring.law.eval(self.s0 + d) - self.g0,
        }
    }

    /// The stops' force at `d`, `w`, N.
    #[inline(always)]
    pub fn stop_force(&self, d: f64, w: f64) -> f64 {
        // The first stop's force itself, not `0 + force`: one dependent operation fewer.
        match (&self.bump_stop, &self.rebound_stop) {
            (Some(b), Some(r)) => b.force(d, w) + r.force(d, w),
            (Some(s), None) | (None, Some(s)) => s.force(d, w),
            (None, None) => 0.0,
        }
    }

    /// The damper and friction force at relative velocity `w`, N.
    #[inline(always)]
    pub fn damping_force(&self, w: f64) -> f64 {
        let f = self.damper.eval(w);
        match &self.friction {
            Some(fr) => f + fr.eval(w),
            None => f,
        }
    }

    /// The strut's force `(spring + stops, damper + friction)`, N.
    #[inline(always)]
    pub fn parts(&self, d: f64, w: f64) -> (f64, f64) {
        (
            self.spring_force(d) + self.stop_force(d, w),
            self.damping_force(w),
        )
    }

    /// Whether any element's slope jumps (stops, linear tables, digressive laws).
    pub fn has_kinks(&self) -> bool {
        self.bump_stop.is_some()
            || self.rebound_stop.is_some()
            || self.spring.law.has_kinks()
            || self.damper.has_kinks()
    }

    /// A continuous, dimensionless function of `(d, w)` whose sign changes exactly
    /// where an element's slope jumps: the product of each element's margin.
    #[inline]
    pub fn kink_margin(&self, d: f64, w: f64) -> f64 {
        let mut g = self.spring.law.kink_margin(self.s0 + d) * self.damper.kink_margin(w);
        if let Some(s) = &self.bump_stop {
            g *= s.kink_margin(d);
        }
        if let Some(s) = &self.rebound_stop {
            g *= s.kink_margin(d);
        }
        g
    }

    /// The suspension linearised about the static position: `k1 = dFs/dd` and
    /// `c1 = dFs/dw` at `d = w = 0` (where a slope jumps, the mean of the one-sided
    /// slopes; friction contributes `F0 / v0`), every higher coefficient zero; the
    /// masses and tyre are `car`'s.
    pub fn linearised(&self, car: &QuarterCar) -> QuarterCar {
        let mut k1 = self.spring.law.slope(self.s0);
        for s in self.stops() {
            // Engaged at rest only with a zero gap, which is refused: no contribution.
            if s.gap <= 0.0 {
                k1 += s.stiffness.slope(0.0);
            }
        }
        let mut c1 = self.damper.slope(0.0);
        if let Some(f) = &self.friction {
            c1 += f.force / f.velocity_scale;
        }
        QuarterCar {
            k1,
            k2: 0.0,
            k3: 0.0,
            k4: 0.0,
            c1,
            c2: 0.0,
            c3: 0.0,
            ..*car
        }
    }

    /// One line per element, for reports.
    pub fn describe(&self) -> Vec<String> {
        let mut lines = vec![
            format!(
                "spring: {} about the {}{}",
                self.spring.law.describe(),
                match self.spring.reference {
                    Reference::Static => "static position",
                    Reference::FreeLength => "free length",
                },
                if self.spring.preload != 0.0 {
                    format!(", preload {} N", self.spring.preload)
                } else {
                    String::new()
                }
            ),
            format!("damper: {}", self.damper.describe()),
        ];
        for s in self.stops() {
            lines.push(format!(
                "{} stop: gap {} m, {}{}",
                s.side.name(),
                s.gap,
                s.stiffness.describe(),
                if s.damping > 0.0 {
                    format!(", damping {} N s/m over {} m", s.damping, s.damping_depth)
                } else {
                    String::new()
                }
            ));
        }
        if let Some(f) = &self.friction {
            lines.push(format!(
                "friction: {} N, smoothed as tanh(w / {} m/s)",
                f.force, f.velocity_scale
            ));
        }
        lines
    }

    /// The strut on `model`'s tyre, as a force law; `D` is the tyre's damping
    /// ([`crate::model::Undamped`] when `ct = 0`, so that the road's rate is not needed).
    pub fn forces<'a, D: TyreDamping>(&'a self, model: &Model) -> StrutForces<'a, D> {
        StrutForces {
            strut: self,
            kt: [
                model.car.kt1,
                if model.kind == crate::model::ModelKind::Linear {
                    0.0
                } else {
                    model.car.kt2
                },
            ],
            damping: D::new(model.car.ct),
            sign_preserving: model.form == PolynomialForm::SignPreserving,
        }
    }
}

/// The tyre's polynomial force at deflection `e`, N.
fn tyre_force(car: &QuarterCar, form: PolynomialForm, e: f64) -> f64 {
    let s = if form == PolynomialForm::SignPreserving {
        e.abs()
    } else {
        e
    };
    e * (car.kt1 + s * car.kt2)
}

/// The `x <= 0` nearest zero with `f(x) = target < f(0)`, for a law that rises through
/// it: bracketed by doubling, then bisected to rounding.
fn solve_down(f: impl Fn(f64) -> f64, target: f64) -> Option<f64> {
    let (mut hi, mut lo) = (0.0f64, -1e-4f64);
    while f(lo) > target {
        hi = lo;
        lo *= 2.0;
        if lo < -10.0 {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if f(mid) > target {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let x = 0.5 * (lo + hi);
    x.is_finite().then_some(x)
}

/// A [`Strut`] on a polynomial tyre, as a [`ForceLaw`].
///
/// It declares [`ForceLaw::HAS_KINKS`]: the solvers see the strut's
/// [`Strut::kink_margin`] as (part of) the switching function, so DOPRI5 ends a step on
/// every stop engagement, knee and linear-table point and restarts there, as it does at
/// a wheel's lift-off.
#[derive(Debug, Clone, Copy)]
pub struct StrutForces<'a, D: TyreDamping> {
    strut: &'a Strut,
    kt: [f64; 2],
    damping: D,
    sign_preserving: bool,
}

impl<D: TyreDamping> StrutForces<'_, D> {
    /// The strut.
    pub fn strut(&self) -> &Strut {
        self.strut
    }
}

impl<D: TyreDamping> ForceLaw for StrutForces<'_, D> {
    const USES_ROAD_RATE: bool = D::PRESENT;
    const HAS_KINKS: bool = true;

    #[inline(always)]
    fn suspension_parts(&self, d: f64, w: f64) -> (f64, f64) {
        self.strut.parts(d, w)
    }

    #[inline(always)]
    fn tyre(&self, e: f64, e_rate: f64) -> f64 {
        let s = if self.sign_preserving { e.abs() } else { e };
        e * (self.kt[0] + s * self.kt[1]) + self.damping.force(e_rate)
    }

    #[inline(always)]
    fn kink_margin(&self, d: f64, w: f64) -> f64 {
        self.strut.kink_margin(d, w)
    }
}

#[cfg(test)]
mod tests;

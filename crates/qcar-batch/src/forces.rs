//! The force laws of [`qcar::model`] with one set of coefficients per lane.
//!
//! Each law performs the operations of its scalar counterpart, in the same order, with
//! its products-plus-sums formed by the law's [`MulAdd`]: under [`Separate`] lane `i`
//! reproduces the scalar force for case `i` bit for bit, under
//! [`qcar::simd::lanes::Fused`] to rounding. (The laws that form a tyre damping force
//! in every lane, [`LinearLanes`] and [`StrutLanes`], add `0 e'` where the scalar law for
//! `ct` = 0 adds nothing, [`qcar::model::Undamped`]: a zero force may differ in sign.)

use crate::Isa;
use qcar::model::{EvenPower, ModelKind, QuarterCar, TyreDamping, Undamped};
use qcar::simd::lanes::{Lanes, MulAdd, Separate};
use qcar::strut::Strut;
use std::marker::PhantomData;
use std::sync::Arc;

/// Suspension and tyre forces for `L` cases at once; see [`qcar::model::ForceLaw`].
pub trait LaneForces<const L: usize>: Sized {
    /// How the kernel running these laws forms `a * b + c`.
    type Arith: MulAdd;
    /// Whether the laws are linear, so the equations of motion are affine in the state
    /// (see [`qcar::model::ForceLaw::LINEAR`]).
    const LINEAR: bool = false;
    /// Whether the tyre can leave the road (see [`UnilateralLanes`] and
    /// [`qcar::model::ForceLaw::CAN_LEAVE_ROAD`]).
    const CAN_LEAVE_ROAD: bool = false;
    /// Whether the equations of motion are affine in the state, so the RK4 stages fold
    /// into one linear map: linear laws whose tyre cannot leave the road (as
    /// [`qcar::solver::OdeProblem::AFFINE`] for the scalar problem).
    const AFFINE: bool = Self::LINEAR && !Self::CAN_LEAVE_ROAD;
    /// The same laws with products-plus-sums never fused: for kernel code left out of
    /// line, which is compiled without the entry point's FMA.
    type Unfused: LaneForces<L, Arith = Separate>;
    /// These laws as [`LaneForces::Unfused`].
    fn unfused(&self) -> Self::Unfused;
    /// Spring and damper forces for deflection `d` and relative velocity `w`, N.
    fn suspension_parts(&self, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>);
    /// Dynamic tyre force for tyre deflection `e` and its rate, N.
    fn tyre(&self, e: Lanes<L>, e_rate: Lanes<L>) -> Lanes<L>;
    /// The tyre force and the force of the unclamped law (the same value unless the tyre
    /// can leave the road), N: the second judges lift-off, as
    /// [`qcar::metrics::road_holding`] does under a unilateral tyre.
    #[inline(always)]
    fn tyre_parts(&self, e: Lanes<L>, e_rate: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        let ft = self.tyre(e, e_rate);
        (ft, ft)
    }
}

/// Laws made from the cars' parameters alone (one car per lane).
pub trait FromCars<const L: usize> {
    /// The laws of `cars`.
    fn new(cars: &[QuarterCar; L]) -> Self;
}

fn lanes<const L: usize>(cars: &[QuarterCar; L], f: impl Fn(&QuarterCar) -> f64) -> Lanes<L> {
    Lanes::from_fn(|i| f(&cars[i]))
}

/// [`qcar::model::LinearForces`] per lane, with products-plus-sums formed by `M`.
#[derive(Debug, Clone, Copy)]
pub struct LinearLanes<const L: usize, M = Separate> {
    k1: Lanes<L>,
    c1: Lanes<L>,
    kt1: Lanes<L>,
    ct: Lanes<L>,
    arith: PhantomData<M>,
}

impl<const L: usize, M> FromCars<L> for LinearLanes<L, M> {
    fn new(cars: &[QuarterCar; L]) -> Self {
        Self {
            k1: lanes(cars, |c| c.k1),
            c1: lanes(cars, |c| c.c1),
            kt1: lanes(cars, |c| c.kt1),
            ct: lanes(cars, |c| c.ct),
            arith: PhantomData,
        }
    }
}

impl<const L: usize, M: MulAdd> LaneForces<L> for LinearLanes<L, M> {
    type Arith = M;
    type Unfused = LinearLanes<L, Separate>;
    const LINEAR: bool = true;
    fn unfused(&self) -> Self::Unfused {
        LinearLanes {
            k1: self.k1,
            c1: self.c1,
            kt1: self.kt1,
            ct: self.ct,
            arith: PhantomData,
        }
    }
    #[inline(always)]
    fn suspension_parts(&self, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        (self.k1 * d, self.c1 * w)
    }
    #[inline(always)]
    fn tyre(&self, e: Lanes<L>, e_rate: Lanes<L>) -> Lanes<L> {
        M::mul_add(self.kt1, e, self.ct * e_rate)
    }
}

/// [`qcar::model::PolynomialForces`] per lane, with even powers formed by `E`,
/// products-plus-sums by `M` and the tyre's damping by `D`: under
/// [`qcar::model::Undamped`] (every lane's `ct` is 0, as for the study's tyres) the law
/// forms no damping force and uses no deflection rate, the operations of the scalar law
/// under `Undamped`.
#[derive(Debug, Clone, Copy)]
pub struct PolynomialLanes<const L: usize, E: EvenPower, M = Separate, D = Undamped> {
    k: [Lanes<L>; 4],
    c: [Lanes<L>; 3],
    kt: [Lanes<L>; 2],
    /// The lanes' `ct`, used under [`qcar::model::Damped`] only.
    ct: Lanes<L>,
    form: PhantomData<(E, M, D)>,
}

impl<const L: usize, E: EvenPower, M, D> PolynomialLanes<L, E, M, D> {
    #[inline(always)]
    fn s(x: Lanes<L>) -> Lanes<L> {
        x.map(E::s)
    }
}

impl<const L: usize, E: EvenPower, M, D> FromCars<L> for PolynomialLanes<L, E, M, D> {
    fn new(cars: &[QuarterCar; L]) -> Self {
        Self {
            k: [
                lanes(cars, |c| c.k1),
                lanes(cars, |c| c.k2),
                lanes(cars, |c| c.k3),
                lanes(cars, |c| c.k4),
            ],
            c: [
                lanes(cars, |c| c.c1),
                lanes(cars, |c| c.c2),
                lanes(cars, |c| c.c3),
            ],
            kt: [lanes(cars, |c| c.kt1), lanes(cars, |c| c.kt2)],
            ct: lanes(cars, |c| c.ct),
            form: PhantomData,
        }
    }
}

impl<const L: usize, E: EvenPower, M: MulAdd, D: TyreDamping> LaneForces<L>
    for PolynomialLanes<L, E, M, D>
{
    type Arith = M;
    type Unfused = PolynomialLanes<L, E, Separate, D>;
    fn unfused(&self) -> Self::Unfused {
        PolynomialLanes {
            k: self.k,
            c: self.c,
            kt: self.kt,
            ct: self.ct,
            form: PhantomData,
        }
    }
    #[inline(always)]
    fn suspension_parts(&self, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        let (k, c) = (&self.k, &self.c);
        let s = Self::s(d);
        // (k0 + s k1) + s^2 (k2 + s k3), and the damper's and tyre's likewise.
        let low = M::mul_add(s, k[1], k[0]);
        let spring = d * M::mul_add(s * s, M::mul_add(s, k[3], k[2]), low);
        let s = Self::s(w);
        let damper = w * M::mul_add(s * s, c[2], M::mul_add(s, c[1], c[0]));
        (spring, damper)
    }
    #[inline(always)]
    fn tyre(&self, e: Lanes<L>, e_rate: Lanes<L>) -> Lanes<L> {
        let stiffness = M::mul_add(Self::s(e), self.kt[1], self.kt[0]);
        if D::PRESENT {
            M::mul_add(e, stiffness, self.ct * e_rate)
        } else {
            // The scalar law adds `Undamped::force`, -0.0, which changes nothing.
            e * stiffness
        }
    }
}

/// [`qcar::model::Unilateral`] per lane: the tyre force of `F` clamped at each lane's
/// static wheel load, `Ft = min(F::tyre, static)`, so the tyre never pulls the wheel
/// down. The clamp is one lane-wise `minpd` ([`Lanes::capped_at`]: the scalar `min`'s
/// bits, since the static load is never NaN), applied at every RK4 stage as the scalar
/// solver applies it.
#[derive(Debug, Clone, Copy)]
pub struct UnilateralLanes<const L: usize, F> {
    inner: F,
    static_load: Lanes<L>,
}

impl<const L: usize, F> UnilateralLanes<L, F> {
    /// The laws `inner` of `cars`, clamped at each car's static wheel load.
    pub fn wrap(inner: F, cars: &[QuarterCar; L]) -> Self {
        Self {
            inner,
            static_load: lanes(cars, QuarterCar::static_wheel_load),
        }
    }
}

impl<const L: usize, F: FromCars<L>> FromCars<L> for UnilateralLanes<L, F> {
    fn new(cars: &[QuarterCar; L]) -> Self {
        Self::wrap(F::new(cars), cars)
    }
}

impl<const L: usize, F: LaneForces<L>> LaneForces<L> for UnilateralLanes<L, F> {
    type Arith = F::Arith;
    type Unfused = UnilateralLanes<L, F::Unfused>;
    fn unfused(&self) -> Self::Unfused {
        UnilateralLanes {
            inner: self.inner.unfused(),
            static_load: self.static_load,
        }
    }
    const LINEAR: bool = F::LINEAR;
    const CAN_LEAVE_ROAD: bool = true;
    #[inline(always)]
    fn suspension_parts(&self, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        self.inner.suspension_parts(d, w)
    }
    #[inline(always)]
    fn tyre(&self, e: Lanes<L>, e_rate: Lanes<L>) -> Lanes<L> {
        self.inner.tyre(e, e_rate).capped_at(self.static_load)
    }
    #[inline(always)]
    fn tyre_parts(&self, e: Lanes<L>, e_rate: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        let free = self.inner.tyre(e, e_rate);
        (free.capped_at(self.static_load), free)
    }
}

/// [`qcar::strut::StrutForces`] per lane: the lanes' struts (spring, stops, damper,
/// friction) as [`qcar::strut::StrutLanes`], vectors when the lanes' struts are made of
/// the same elements (the cases of one sweep), with the polynomial tyre of `E`. Never
/// fused: every lane reproduces its single run bit for bit.
#[derive(Debug, Clone)]
pub struct StrutLanes<const L: usize, E> {
    struts: Arc<qcar::strut::StrutLanes<L>>,
    /// The instruction set their out-of-line evaluation is built for
    /// ([`qcar::strut::StrutLanes::parts_avx2`], [`qcar::strut::StrutLanes::parts_avx512`]):
    /// only one the CPU has.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    isa: Isa,
    kt: [Lanes<L>; 2],
    ct: Lanes<L>,
    form: PhantomData<E>,
}

impl<const L: usize, E: EvenPower> StrutLanes<L, E> {
    /// The struts of `cases` on their cars' tyres; `kind` decides, as for single runs,
    /// whether the tyre's quadratic term counts. The struts are evaluated with `isa` when
    /// the CPU has it, else with the baseline.
    pub fn new(cars: &[QuarterCar; L], struts: [&Strut; L], kind: ModelKind, isa: Isa) -> Self {
        let linear = kind == ModelKind::Linear;
        let isa = if isa.available() { isa } else { Isa::Portable };
        Self {
            struts: Arc::new(qcar::strut::StrutLanes::new(struts)),
            isa,
            kt: [
                lanes(cars, |c| c.kt1),
                lanes(cars, |c| if linear { 0.0 } else { c.kt2 }),
            ],
            ct: lanes(cars, |c| c.ct),
            form: PhantomData,
        }
    }
}

impl<const L: usize, E: EvenPower> LaneForces<L> for StrutLanes<L, E> {
    type Arith = Separate;
    type Unfused = Self;
    fn unfused(&self) -> Self {
        self.clone()
    }
    #[inline(always)]
    fn suspension_parts(&self, d: Lanes<L>, w: Lanes<L>) -> (Lanes<L>, Lanes<L>) {
        match self.isa {
            // SAFETY: `isa` is one the CPU has (`StrutLanes::new`).
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => unsafe { self.struts.parts_avx512(d, w) },
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { self.struts.parts_avx2(d, w) },
            _ => self.struts.parts(d, w),
        }
    }
    #[inline(always)]
    fn tyre(&self, e: Lanes<L>, e_rate: Lanes<L>) -> Lanes<L> {
        // The scalar law's order: e (kt1 + s kt2) + ct e_rate.
        e * (self.kt[0] + e.map(E::s) * self.kt[1]) + self.ct * e_rate
    }
}

//! A fixed number of `f64` lanes handled together: the vector type of the batch engine.
//!
//! [`Lanes<L>`] is a plain array with element-wise arithmetic written as loops over the
//! lanes. Every operation is `#[inline(always)]`, so when the kernel is instantiated
//! inside a function compiled with `#[target_feature(enable = "avx512f,fma")]` (or
//! `avx2,fma`), LLVM turns each loop into one or two vector instructions of that width;
//! in the portable build the same loops become SSE2 code.
//!
//! Rust never fuses a multiply and an add into an FMA unless `mul_add` is called, so
//! `a * b + c` on lanes rounds twice, as the scalar code does. The kernels form their
//! products-plus-sums through a [`MulAdd`] chosen at dispatch: [`Fused`] (one rounding,
//! fewer instructions) for the RK4 kernels built with FMA when the Wk-weighted metrics
//! are not wanted, [`Separate`] (two roundings, the scalar code's operations bit for bit)
//! for every other kernel. Fused lanes differ from the scalar solver by rounding alone,
//! well inside the engine's 1e-12 agreement (see `Job::fused` in qcar-batch on why not with the weighted
//! metrics).
//!
//! (A portable SIMD crate such as `wide` fixes the vector width at compile time per type;
//! the plain array lets one generic kernel serve every width chosen at run time.)

// Index loops over lanes read as the element-wise definitions they are.
#![allow(clippy::needless_range_loop, clippy::assign_op_pattern)]

use std::ops::{Add, Div, Mul, Neg, Sub};

/// `L` values of `f64`, one per case.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const L: usize>(pub [f64; L]);

/// How a kernel forms `a * b + c` on lanes: chosen at compile time with the
/// instruction set the kernel is built for.
pub trait MulAdd {
    /// `a * b + c` in every lane.
    fn mul_add<const L: usize>(a: Lanes<L>, b: Lanes<L>, c: Lanes<L>) -> Lanes<L>;
}

/// A multiply, then an add: two roundings, the operations of the scalar code. Every
/// kernel that must reproduce the scalar code bit for bit uses it, and so does every
/// kernel built without FMA, where `f64::mul_add` would be a slow library call.
#[derive(Debug, Clone, Copy, Default)]
pub struct Separate;

/// A fused multiply-add, one rounding: one instruction where [`Separate`] takes two,
/// inside code compiled with FMA. Only for kernels compiled with it (AVX2+FMA,
/// AVX-512F+FMA: inlined into an entry point, or a kernel function, built with the
/// features; see `target`): code of the kernel left out of line is compiled without the
/// feature, and there `f64::mul_add` is a library call.
#[derive(Debug, Clone, Copy, Default)]
pub struct Fused;

impl MulAdd for Separate {
    #[inline(always)]
    fn mul_add<const L: usize>(a: Lanes<L>, b: Lanes<L>, c: Lanes<L>) -> Lanes<L> {
        a * b + c
    }
}

impl MulAdd for Fused {
    #[inline(always)]
    fn mul_add<const L: usize>(a: Lanes<L>, b: Lanes<L>, c: Lanes<L>) -> Lanes<L> {
        let mut o = a.0;
        for i in 0..L {
            o[i] = o[i].mul_add(b.0[i], c.0[i]);
        }
        Lanes(o)
    }
}

/// How lanes are chosen by comparison, `x >= at ? a : b` in every lane: chosen at compile
/// time with the instruction set the code is built for. Both give the same values.
pub trait Pick: Copy {
    /// `x >= at ? a : b` lane by lane (a NaN compares false).
    fn ge_select<const L: usize>(
        self,
        x: Lanes<L>,
        at: Lanes<L>,
        a: Lanes<L>,
        b: Lanes<L>,
    ) -> Lanes<L>;
    /// `x <= at ? a : b` lane by lane.
    #[inline(always)]
    fn le_select<const L: usize>(
        self,
        x: Lanes<L>,
        at: Lanes<L>,
        a: Lanes<L>,
        b: Lanes<L>,
    ) -> Lanes<L> {
        self.ge_select(at, x, a, b)
    }
}

/// [`Pick`] by [`Lanes::ge`] and [`Lanes::select`], for any instruction set.
#[derive(Debug, Clone, Copy, Default)]
pub struct PortablePick;

impl Pick for PortablePick {
    #[inline(always)]
    fn ge_select<const L: usize>(
        self,
        x: Lanes<L>,
        at: Lanes<L>,
        a: Lanes<L>,
        b: Lanes<L>,
    ) -> Lanes<L> {
        Lanes::select(x.ge(at), a, b)
    }
}

/// [`Pick`] by AVX's compare and blend instructions, four lanes at a time: in a long
/// chain of selects (a table's segment chosen point by point) LLVM moved the lanes of
/// [`PortablePick`]'s masks of `bool`s in and out of the vector registers one by one.
/// Only for code compiled with AVX (see [`Avx2Pick::new`]).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub struct Avx2Pick(());

#[cfg(target_arch = "x86_64")]
impl Avx2Pick {
    /// The right to pick with AVX.
    ///
    /// # Safety
    /// The CPU must have AVX2, and the code using it should be compiled with it (inlined
    /// into a function with `#[target_feature(enable = "avx2")]`), or each pick is a call.
    #[inline(always)]
    pub unsafe fn new() -> Self {
        Self(())
    }
}

#[cfg(target_arch = "x86_64")]
impl Pick for Avx2Pick {
    #[inline(always)]
    fn ge_select<const L: usize>(
        self,
        x: Lanes<L>,
        at: Lanes<L>,
        a: Lanes<L>,
        b: Lanes<L>,
    ) -> Lanes<L> {
        use std::arch::x86_64::{
            _mm256_blendv_pd, _mm256_cmp_pd, _mm256_loadu_pd, _mm256_storeu_pd, _CMP_GE_OQ,
        };
        if !L.is_multiple_of(4) {
            return PortablePick.ge_select(x, at, a, b);
        }
        let mut o = [0.0; L];
        for k in (0..L).step_by(4) {
            // SAFETY: `self` exists only where the CPU has AVX2 (`Avx2Pick::new`), and
            // lanes `k..k + 4` are in bounds (`L` is a multiple of 4).
            unsafe {
                let v = |l: &Lanes<L>| _mm256_loadu_pd(l.0.as_ptr().add(k));
                // Ordered and quiet, as Rust's `>=`: false for a NaN.
                let m = _mm256_cmp_pd::<_CMP_GE_OQ>(v(&x), v(&at));
                _mm256_storeu_pd(o.as_mut_ptr().add(k), _mm256_blendv_pd(v(&b), v(&a), m));
            }
        }
        Lanes(o)
    }
}

/// [`Pick`] by AVX-512F's compares into mask registers and masked blends, eight lanes
/// at a time: half the instructions of [`Avx2Pick`] for the same values. Only for code
/// compiled with AVX-512F (see [`Avx512Pick::new`]).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub struct Avx512Pick(());

#[cfg(target_arch = "x86_64")]
impl Avx512Pick {
    /// The right to pick with AVX-512F.
    ///
    /// # Safety
    /// The CPU must have AVX-512F, and the code using it should be compiled with it
    /// (inlined into a function with `#[target_feature(enable = "avx512f")]`), or each
    /// pick is a call.
    #[inline(always)]
    pub unsafe fn new() -> Self {
        Self(())
    }
}

#[cfg(target_arch = "x86_64")]
impl Pick for Avx512Pick {
    #[inline(always)]
    fn ge_select<const L: usize>(
        self,
        x: Lanes<L>,
        at: Lanes<L>,
        a: Lanes<L>,
        b: Lanes<L>,
    ) -> Lanes<L> {
        use std::arch::x86_64::{
            _mm512_cmp_pd_mask, _mm512_loadu_pd, _mm512_mask_blend_pd, _mm512_storeu_pd, _CMP_GE_OQ,
        };
        // The loop over the lanes is written out as in `Avx2Pick`'s, not shared: a shared
        // one cost the AVX2 laws more instructions (docs/elements.md, "AVX-512 struts").
        if !L.is_multiple_of(8) {
            return PortablePick.ge_select(x, at, a, b);
        }
        let mut o = [0.0; L];
        for k in (0..L).step_by(8) {
            // SAFETY: `self` exists only where the CPU has AVX-512F (`Avx512Pick::new`),
            // and lanes `k..k + 8` are in bounds (`L` is a multiple of 8).
            unsafe {
                let v = |l: &Lanes<L>| _mm512_loadu_pd(l.0.as_ptr().add(k));
                // Ordered and quiet, as Rust's `>=`: false for a NaN.
                let m = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(v(&x), v(&at));
                _mm512_storeu_pd(o.as_mut_ptr().add(k), _mm512_mask_blend_pd(m, v(&b), v(&a)));
            }
        }
        Lanes(o)
    }
}

/// `L` booleans, one per case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(transparent)]
pub struct Mask<const L: usize>(pub [bool; L]);

impl<const L: usize> Lanes<L> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; L])
    }

    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }

    /// Element-wise map.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut o = self.0;
        for v in o.iter_mut() {
            *v = f(*v);
        }
        Self(o)
    }

    /// Element-wise combination of two vectors.
    #[inline(always)]
    pub fn zip(self, b: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut o = self.0;
        for (v, w) in o.iter_mut().zip(b.0) {
            *v = f(*v, w);
        }
        Self(o)
    }

    /// The smallest and the largest lane, by [`f64::min`] and [`f64::max`] (a NaN lane
    /// is passed over, as they pass it over; all NaN gives NaN).
    ///
    /// Four running bounds, lane `i` kept by bound `i mod 4`, so that each lane's
    /// compare is one element of a vector min or max: `v < lo` is false for a NaN `v`,
    /// which leaves the bound as it was, and that select is what the instruction does
    /// (the NaN-aware `f64::min` is a min, a NaN test and a blend, which LLVM left
    /// scalar). Then the four bounds, none NaN, by plain compares.
    #[inline(always)]
    pub fn bounds(self) -> (f64, f64) {
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        for (i, &v) in self.0.iter().enumerate() {
            let k = i % 4;
            lo[k] = if v < lo[k] { v } else { lo[k] };
            hi[k] = if v > hi[k] { v } else { hi[k] };
        }
        let least = |a: f64, b: f64| if a < b { a } else { b };
        let most = |a: f64, b: f64| if a > b { a } else { b };
        let lo = least(least(lo[0], lo[2]), least(lo[1], lo[3]));
        let hi = most(most(hi[0], hi[2]), most(hi[1], hi[3]));
        match lo <= hi {
            true => (lo, hi),
            // Every lane NaN.
            false => (f64::NAN, f64::NAN),
        }
    }

    /// Whether every lane is `<= b`, without branching lane by lane (NaN is not).
    #[inline(always)]
    pub fn all_le(self, b: f64) -> bool {
        self.0.iter().fold(true, |all, &v| all & (v <= b))
    }

    /// `|x|` in every lane.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// `f64::min` in every lane.
    #[inline(always)]
    pub fn min(self, b: Self) -> Self {
        self.zip(b, f64::min)
    }

    /// A running peak: `if x > peak { x } else { peak }` in every lane, so a NaN in `x`
    /// leaves the peak as it was, as the single-run analyses take their peaks.
    ///
    /// That select is the x86 `maxpd` instruction itself, one operation where
    /// [`f64::max`] takes three (it also passes over a NaN peak, which a peak that
    /// starts as a number never is). Keep the peak in a value of its own, not in a
    /// structure in memory: applied to a peak in memory, LLVM turned the select into a
    /// masked store (`vmaskmovpd` under AVX2), which AMD's cores run slowly and which
    /// stalls the next step's load of the peak.
    #[inline(always)]
    pub fn raise_to(self, x: Self) -> Self {
        self.zip(x, |p, x| if x > p { x } else { p })
    }

    /// `self` capped at `cap`: `if self < cap { self } else { cap }` in every lane, the
    /// x86 `minpd` instruction itself, so a NaN in `self` gives `cap`. The same as
    /// [`Lanes::min`] wherever `cap` is never NaN, in one operation where [`f64::min`]
    /// takes three (a min, a NaN test and a blend, which LLVM may leave partly scalar).
    #[inline(always)]
    pub fn capped_at(self, cap: Self) -> Self {
        self.zip(cap, |x, c| if x < c { x } else { c })
    }

    /// Lanes where `self <= b`.
    #[inline(always)]
    pub fn le(self, b: Self) -> Mask<L> {
        let mut m = [false; L];
        for i in 0..L {
            m[i] = self.0[i] <= b.0[i];
        }
        Mask(m)
    }

    /// Lanes where `self >= b`.
    #[inline(always)]
    pub fn ge(self, b: Self) -> Mask<L> {
        let mut m = [false; L];
        for i in 0..L {
            m[i] = self.0[i] >= b.0[i];
        }
        Mask(m)
    }

    /// `m ? a : b` lane by lane.
    #[inline(always)]
    pub fn select(m: Mask<L>, a: Self, b: Self) -> Self {
        let mut o = b.0;
        for i in 0..L {
            if m.0[i] {
                o[i] = a.0[i];
            }
        }
        Self(o)
    }
}

impl<const L: usize> Mask<L> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: bool) -> Self {
        Self([v; L])
    }

    /// Lane-wise and.
    #[inline(always)]
    pub fn and(self, b: Self) -> Self {
        let mut o = self.0;
        for i in 0..L {
            o[i] &= b.0[i];
        }
        Self(o)
    }

    /// Lane-wise and-not: `self && !b`.
    #[inline(always)]
    pub fn and_not(self, b: Self) -> Self {
        let mut o = self.0;
        for i in 0..L {
            o[i] &= !b.0[i];
        }
        Self(o)
    }

    /// `true` when every lane is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0.iter().all(|&b| b)
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: Self) -> Self {
                let mut o = self.0;
                for i in 0..L {
                    o[i] = o[i] $op b.0[i];
                }
                Self(o)
            }
        }
        impl<const L: usize> $tr<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: f64) -> Self {
                let mut o = self.0;
                for v in o.iter_mut() {
                    *v = *v $op b;
                }
                Self(o)
            }
        }
        impl<const L: usize> $tr<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $f(self, b: Lanes<L>) -> Lanes<L> {
                let mut o = b.0;
                for v in o.iter_mut() {
                    *v = self $op *v;
                }
                Lanes(o)
            }
        }
    };
}

binop!(Add, add, +);
binop!(Sub, sub, -);
binop!(Mul, mul, *);
binop!(Div, div, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|v| -v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `pick.ge_select` against `x >= at` lane by lane, for every window of `L` of the
    /// values, NaN, the infinities and equal values among them.
    fn check_ge_select<const L: usize, P: Pick>(pick: P) {
        let xs = [
            f64::NAN,
            f64::NEG_INFINITY,
            -1.0,
            -0.0,
            0.0,
            1.0,
            1.0,
            f64::INFINITY,
            2.5,
        ];
        let n = xs.len();
        for start in 0..n {
            let x = Lanes::<L>::from_fn(|i| xs[(start + i) % n]);
            let at = Lanes::<L>::from_fn(|i| xs[(start + 3 * i + 1) % n]);
            let a = Lanes::<L>::from_fn(|i| 10.0 + i as f64);
            let b = Lanes::<L>::from_fn(|i| -10.0 - i as f64);
            let got = pick.ge_select(x, at, a, b);
            for i in 0..L {
                let want = if x.0[i] >= at.0[i] { a.0[i] } else { b.0[i] };
                assert_eq!(got.0[i], want, "{L} lanes: {} >= {}", x.0[i], at.0[i]);
            }
        }
    }

    fn check_ge_selects<P: Pick>(pick: P) {
        check_ge_select::<4, P>(pick);
        check_ge_select::<8, P>(pick);
        check_ge_select::<16, P>(pick);
        check_ge_select::<5, P>(pick);
    }

    #[test]
    fn every_pick_selects_where_x_is_at_or_above_and_never_for_a_nan() {
        check_ge_selects(PortablePick);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            check_ge_selects(unsafe { Avx2Pick::new() });
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F.
            check_ge_selects(unsafe { Avx512Pick::new() });
        }
    }

    #[test]
    fn element_wise_operations() {
        let a = Lanes([1.0, -2.0, 3.0, f64::NAN]);
        let b = Lanes([0.5, 4.0, -1.0, 1.0]);
        assert_eq!((a + b).0[..3], [1.5, 2.0, 2.0]);
        assert_eq!((a * b).0[..3], [0.5, -8.0, -3.0]);
        assert_eq!((2.0 - a).0[..3], [1.0, 4.0, -1.0]);
        assert_eq!(a.abs().0[1], 2.0);
        // A running peak ignores NaN like `if x > p`.
        let p = Lanes::splat(1.0).raise_to(a);
        assert_eq!(p.0, [1.0, 1.0, 3.0, 1.0]);
        // A cap gives the cap for NaN, as `f64::min` does.
        let c = a.capped_at(Lanes::splat(2.0));
        assert_eq!(c.0, [1.0, -2.0, 2.0, 2.0]);
        assert_eq!(c.0, a.min(Lanes::splat(2.0)).0);
        let m = a.le(b);
        assert_eq!(m.0, [false, true, false, false]);
        assert_eq!(Lanes::select(m, a, b).0[..3], [0.5, -2.0, -1.0]);
    }

    #[test]
    fn bounds_and_all_le_pass_over_nan_as_min_and_max_do() {
        fn check<const L: usize>(x: [f64; L]) {
            let fold = x
                .iter()
                .fold((f64::NAN, f64::NAN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            let (lo, hi) = Lanes(x).bounds();
            assert_eq!(lo.to_bits(), fold.0.to_bits(), "{x:?}");
            assert_eq!(hi.to_bits(), fold.1.to_bits(), "{x:?}");
            assert_eq!(Lanes(x).all_le(0.5), x.iter().all(|&v| v <= 0.5), "{x:?}");
        }
        let values = [0.3, -1.0, f64::NAN, 2.5, -7.0, 0.5, f64::INFINITY, 0.1];
        for start in 0..values.len() {
            let at = |i: usize| values[(start + i) % values.len()];
            check::<1>(std::array::from_fn(at));
            check::<3>(std::array::from_fn(at));
            check::<5>(std::array::from_fn(at));
            check::<8>(std::array::from_fn(at));
            check::<16>(std::array::from_fn(at));
        }
        check([f64::NAN; 4]);
        check([-1.0, 0.0, 0.5, -3.0]);
    }

    #[test]
    fn fused_and_separate_products() {
        // 1 + 2^-30 squared is 1 + 2^-29 + 2^-60: the last term is lost when the product
        // is rounded before the add, kept when the add is fused.
        let x = Lanes::<2>::splat(1.0 + 2f64.powi(-30));
        let c = Lanes::splat(-(1.0 + 2f64.powi(-29)));
        assert_eq!(Separate::mul_add(x, x, c).0, [0.0; 2]);
        assert_eq!(Fused::mul_add(x, x, c).0, [2f64.powi(-60); 2]);
        let (a, b) = (Lanes([1.5, -2.0]), Lanes([4.0, 0.25]));
        assert_eq!(Fused::mul_add(a, b, Lanes([1.0, 1.0])).0, [7.0, 0.5]);
    }
}

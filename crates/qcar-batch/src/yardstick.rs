//! The yardstick the engine's speed is measured against: the plainest lock-step RK4 a
//! programmer would write for many cases at once.
//!
//! [`LANES`] cases advance together in plain `[f64; LANES]` arrays, one per state
//! component and parameter; the road is tabulated once, at every stage time, and shared
//! by all cases; there is no explicit SIMD, no fused multiply-add and no dispatch, only
//! loops over the lanes that the compiler vectorises, built (as the engine is) once per
//! instruction set and chosen at run time, so that each kernel of the engine is measured
//! against the plain loop compiled for the same instructions. It keeps the engine's unweighted metrics (peaks, r.m.s. values, the smallest wheel load,
//! lift-off) over the same samples, so that the two do the same work and agree to
//! rounding (tested). Benchmarks run both in the same process and state the engine's rate
//! as a ratio to this one, which holds across machines where absolute rates do not (see
//! `docs/performance.md`).
//!
//! It covers what the benchmarks run: the linear model and the non-linear one in its
//! literal form, with the study's undamped, bilateral tyre, at a fixed step that divides
//! the duration.

use crate::rk4::CacheAligned;
use crate::{Isa, Metrics};
use qcar::error::{invalid, Error};
use qcar::model::{ModelKind, QuarterCar};
use qcar::road::Road;

/// Cases advanced together.
pub const LANES: usize = 16;

type L = [f64; LANES];

/// What the yardstick runs. Defaults: the linear model, h = 0.005 s for 5 s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Yardstick {
    /// `Linear` or `Nonlinear` (literal form).
    pub kind: ModelKind,
    /// Fixed step, also the sample interval of the metrics, s.
    pub step: f64,
    /// Simulated time, s: a whole number of steps.
    pub duration: f64,
    /// Instruction set the loop is compiled for (default: the best this CPU has).
    pub isa: Option<Isa>,
}

impl Default for Yardstick {
    fn default() -> Self {
        Self {
            kind: ModelKind::Linear,
            step: 0.005,
            duration: 5.0,
            isa: None,
        }
    }
}

impl Yardstick {
    /// The metrics of every car over `road` (a_w and VDV NaN: not computed), in order.
    pub fn run(&self, cars: &[QuarterCar], road: &impl Road) -> Result<Vec<Metrics>, Error> {
        let h = self.step;
        if !(h.is_finite() && h > 0.0) {
            return Err(invalid("step", h, "a finite step > 0 s"));
        }
        if !(self.duration.is_finite() && self.duration >= h) {
            return Err(invalid(
                "duration",
                self.duration,
                "a finite time of at least one step",
            ));
        }
        qcar::solver::whole_steps("step", h, self.duration)?;
        if let Some(car) = cars.iter().find(|c| c.ct != 0.0) {
            return Err(invalid(
                "ct",
                car.ct,
                "0 (the yardstick's tyre is undamped)",
            ));
        }
        let n = (self.duration / h).round() as usize;
        // r at t = j h / 2: step k reads 2k (its start), 2k + 1 (its middle), 2k + 2.
        let table: Vec<f64> = (0..=2 * n)
            .map(|j| road.elevation(j as f64 * 0.5 * h))
            .collect();
        let isa = self.isa.unwrap_or_else(Isa::detect);
        if !isa.available() {
            return Err(invalid(
                "isa",
                isa.name(),
                Isa::supported_names().join(", "),
            ));
        }
        let out = match self.kind {
            ModelKind::Linear => groups::<Linear>(isa, cars, &table, h, n),
            ModelKind::Nonlinear => groups::<Polynomial>(isa, cars, &table, h, n),
            other => return Err(invalid("kind", other.name(), "linear or nonlinear")),
        };
        if let Some(m) = out
            .iter()
            .find(|m| !(m.peak_x1.is_finite() && m.peak_a1.is_finite()))
        {
            return Err(Error::NonFinite {
                quantity: "yardstick peak_a1".into(),
                value: m.peak_a1,
            });
        }
        Ok(out)
    }
}

/// Every group of `cars`, in the loop compiled for `isa` (available on this CPU).
fn groups<W: Law>(isa: Isa, cars: &[QuarterCar], table: &[f64], h: f64, n: usize) -> Vec<Metrics> {
    match isa {
        // SAFETY: the caller checked that this CPU has the instruction set.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { groups_avx512::<W>(cars, table, h, n) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { groups_avx2::<W>(cars, table, h, n) },
        _ => groups_plain::<W>(cars, table, h, n),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn groups_avx512<W: Law>(
    cars: &[QuarterCar],
    table: &[f64],
    h: f64,
    n: usize,
) -> Vec<Metrics> {
    groups_plain::<W>(cars, table, h, n)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn groups_avx2<W: Law>(
    cars: &[QuarterCar],
    table: &[f64],
    h: f64,
    n: usize,
) -> Vec<Metrics> {
    groups_plain::<W>(cars, table, h, n)
}

#[inline(always)]
fn groups_plain<W: Law>(cars: &[QuarterCar], table: &[f64], h: f64, n: usize) -> Vec<Metrics> {
    let mut out = Vec::with_capacity(cars.len());
    for group in cars.chunks(LANES) {
        let got = run_group::<W>(&Params::of(group), table, h, n);
        out.extend(got.into_iter().take(group.len()));
    }
    out
}

/// The parameters of one group of cases, lane by lane (a short group repeats its last
/// car). On a cache line of its own, as `run_group`'s arrays are.
#[repr(C, align(64))]
struct Params {
    inv_ms: L,
    inv_mus: L,
    k: [L; 4],
    c: [L; 3],
    kt: [L; 2],
    static_load: L,
}

impl Params {
    fn of(group: &[QuarterCar]) -> Self {
        let car = |i: usize| &group[i.min(group.len() - 1)];
        let lane = |f: &dyn Fn(&QuarterCar) -> f64| -> L { std::array::from_fn(|i| f(car(i))) };
        Self {
            inv_ms: lane(&|c| 1.0 / c.ms),
            inv_mus: lane(&|c| 1.0 / c.mus),
            k: [
                lane(&|c| c.k1),
                lane(&|c| c.k2),
                lane(&|c| c.k3),
                lane(&|c| c.k4),
            ],
            c: [lane(&|c| c.c1), lane(&|c| c.c2), lane(&|c| c.c3)],
            kt: [lane(&|c| c.kt1), lane(&|c| c.kt2)],
            static_load: lane(&|c| c.static_wheel_load()),
        }
    }
}

/// A force law of the yardstick: the suspension and tyre forces of lane `i`.
trait Law {
    fn forces(p: &Params, i: usize, d: f64, w: f64, e: f64) -> (f64, f64);
}

/// `k1 d + c1 w`, `kt1 e`.
struct Linear;

impl Law for Linear {
    #[inline(always)]
    fn forces(p: &Params, i: usize, d: f64, w: f64, e: f64) -> (f64, f64) {
        (p.k[0][i] * d + p.c[0][i] * w, p.kt[0][i] * e)
    }
}

/// The literal polynomials `k1 d + k2 d^2 + k3 d^3 + k4 d^4`, `c1 w + c2 w^2 + c3 w^3`,
/// `kt1 e + kt2 e^2`, in Horner form.
struct Polynomial;

impl Law for Polynomial {
    #[inline(always)]
    fn forces(p: &Params, i: usize, d: f64, w: f64, e: f64) -> (f64, f64) {
        let (k, c, kt) = (&p.k, &p.c, &p.kt);
        let spring = d * (k[0][i] + d * (k[1][i] + d * (k[2][i] + d * k[3][i])));
        let damper = w * (c[0][i] + w * (c[1][i] + w * c[2][i]));
        (spring + damper, e * (kt[0][i] + e * kt[1][i]))
    }
}

/// `dy = f(y)` over road elevation `r`, lane by lane, and the tyre force `ft`.
#[inline(always)]
fn rhs<W: Law>(p: &Params, y: &[L; 4], r: f64, dy: &mut [L; 4], ft: &mut L) {
    for i in 0..LANES {
        let (fs, f) = W::forces(p, i, y[0][i] - y[2][i], y[1][i] - y[3][i], y[2][i] - r);
        dy[0][i] = y[1][i];
        dy[1][i] = -fs * p.inv_ms[i];
        dy[2][i] = y[3][i];
        dy[3][i] = (fs - f) * p.inv_mus[i];
        ft[i] = f;
    }
}

/// `out = y + a k`, lane by lane.
#[inline(always)]
fn axpy(y: &[L; 4], a: f64, k: &[L; 4], out: &mut [L; 4]) {
    for c in 0..4 {
        for i in 0..LANES {
            out[c][i] = y[c][i] + a * k[c][i];
        }
    }
}

/// The running metrics of a group.
struct Running {
    /// |x1|, |v1|, |a1|, |x2|, |x1 - x2|, |Ft|.
    peak: [L; 6],
    /// Largest Ft (signed).
    max_ft: L,
    /// a1^2, travel^2, Ft^2.
    sum: [L; 3],
}

impl Running {
    #[inline(always)]
    fn take(&mut self, y: &[L; 4], dy: &[L; 4], ft: &L) {
        for i in 0..LANES {
            let travel = y[0][i] - y[2][i];
            let a1 = dy[1][i];
            let p = &mut self.peak;
            p[0][i] = p[0][i].max(y[0][i].abs());
            p[1][i] = p[1][i].max(y[1][i].abs());
            p[2][i] = p[2][i].max(a1.abs());
            p[3][i] = p[3][i].max(y[2][i].abs());
            p[4][i] = p[4][i].max(travel.abs());
            p[5][i] = p[5][i].max(ft[i].abs());
            self.max_ft[i] = self.max_ft[i].max(ft[i]);
            let s = &mut self.sum;
            s[0][i] += a1 * a1;
            s[1][i] += travel * travel;
            s[2][i] += ft[i] * ft[i];
        }
    }
}

/// `n` RK4 steps of one group from rest, sampling at every step's start and at the end.
#[inline(always)]
fn run_group<W: Law>(p: &Params, table: &[f64], h: f64, n: usize) -> Vec<Metrics> {
    // Every array on cache lines of its own (each is a whole number of lines), so that
    // no vector load or store spans two: where the stack put them otherwise moved the
    // loop's rate from run to run of the same binary by a fifth.
    let mut y = CacheAligned([[0.0; LANES]; 4]);
    let mut acc = CacheAligned(Running {
        peak: [[0.0; LANES]; 6],
        max_ft: [f64::NEG_INFINITY; LANES],
        sum: [[0.0; LANES]; 3],
    });
    let (y, acc) = (&mut y.0, &mut acc.0);
    let (half, sixth) = (0.5 * h, h / 6.0);
    let zero = || CacheAligned([[0.0; LANES]; 4]);
    let (mut k1, mut k2, mut k3, mut k4, mut stage) = (zero(), zero(), zero(), zero(), zero());
    let (k1, k2, k3, k4, stage) = (&mut k1.0, &mut k2.0, &mut k3.0, &mut k4.0, &mut stage.0);
    let mut ft = CacheAligned([0.0; LANES]);
    let ft = &mut ft.0;
    for k in 0..n {
        let (ra, rh, rb) = (table[2 * k], table[2 * k + 1], table[2 * k + 2]);
        rhs::<W>(p, y, ra, k1, ft);
        acc.take(y, k1, ft);
        axpy(y, half, k1, stage);
        rhs::<W>(p, stage, rh, k2, ft);
        axpy(y, half, k2, stage);
        rhs::<W>(p, stage, rh, k3, ft);
        axpy(y, h, k3, stage);
        rhs::<W>(p, stage, rb, k4, ft);
        for c in 0..4 {
            for i in 0..LANES {
                y[c][i] += sixth * (k1[c][i] + 2.0 * (k2[c][i] + k3[c][i]) + k4[c][i]);
            }
        }
    }
    rhs::<W>(p, y, table[2 * n], k1, ft);
    acc.take(y, k1, ft);
    let samples = (n + 1) as f64;
    (0..LANES)
        .map(|i| {
            let rms = |s: usize| (acc.sum[s][i] / samples).sqrt();
            let min_wheel_load = p.static_load[i] - acc.max_ft[i];
            Metrics {
                peak_x1: acc.peak[0][i],
                peak_v1: acc.peak[1][i],
                peak_a1: acc.peak[2][i],
                rms_a1: rms(0),
                peak_x2: acc.peak[3][i],
                peak_travel: acc.peak[4][i],
                rms_travel: rms(1),
                peak_tyre_load: acc.peak[5][i],
                rms_tyre_load: rms(2),
                min_wheel_load,
                lift_off: min_wheel_load <= 0.0,
                aw: f64::NAN,
                vdv: f64::NAN,
            }
        })
        .collect()
}

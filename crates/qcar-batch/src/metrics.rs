//! Per-case metrics, accumulated sample by sample while the cases run, so that no
//! trajectory is kept.
//!
//! Samples are the solver's output points: `t = 0` and the end of every step. Each
//! metric is defined exactly as [`qcar::response::summarise`] defines it on the same
//! samples (peak = largest |value|, r.m.s. = root of the mean square over all samples,
//! summed in time order), so the batch engine and a single run agree to rounding.

use qcar::error::{invalid, Error};
use qcar::metrics::iso2631::{DigitalWeighting, Weighting as IsoWeighting};
use qcar::metrics::{comfort, road_holding, ComfortOptions, WeightingMethod};
use qcar::response::{Response, Signal};
use qcar::simd::lanes::{Lanes, MulAdd};
use serde::Serialize;
use std::marker::PhantomData;

macro_rules! metrics {
    ($($variant:ident => $name:literal, $unit:literal, $desc:literal;)*) => {
        /// A metric the batch engine computes for every case.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
        #[serde(rename_all = "snake_case")]
        pub enum Metric {
            $(#[doc = $desc] $variant,)*
        }

        impl Metric {
            /// Every metric, in column order.
            pub const ALL: &'static [Metric] = &[$(Metric::$variant,)*];
            /// Column name, e.g. `peak_a1`.
            pub fn name(self) -> &'static str {
                match self { $(Metric::$variant => $name,)* }
            }
            /// SI unit (`1` for flags).
            pub fn unit(self) -> &'static str {
                match self { $(Metric::$variant => $unit,)* }
            }
            /// One-line description.
            pub fn description(self) -> &'static str {
                match self { $(Metric::$variant => $desc,)* }
            }
            /// Look a metric up by name.
            pub fn from_name(s: &str) -> Option<Metric> {
                Self::ALL.iter().copied().find(|m| m.name() == s)
            }
        }
    };
}

metrics! {
    PeakX1 => "peak_x1", "m", "peak |sprung displacement|";
    PeakV1 => "peak_v1", "m/s", "peak |sprung velocity|";
    PeakA1 => "peak_a1", "m/s^2", "peak |sprung acceleration|";
    RmsA1 => "rms_a1", "m/s^2", "r.m.s. sprung acceleration (unweighted)";
    PeakX2 => "peak_x2", "m", "peak |unsprung displacement|";
    PeakTravel => "peak_travel", "m", "peak |suspension travel x1 - x2|";
    RmsTravel => "rms_travel", "m", "r.m.s. suspension travel";
    PeakTyreLoad => "peak_tyre_load", "N", "peak |dynamic tyre load| (the tyre force Ft from the static load)";
    RmsTyreLoad => "rms_tyre_load", "N", "r.m.s. dynamic tyre load";
    MinWheelLoad => "min_wheel_load", "N", "smallest total wheel load, (ms + mus) g - Ft";
    LiftOff => "lift_off", "1", "1 when the total wheel load reached zero or below at a step (the tyre left the road), else 0";
    Aw => "aw", "m/s^2", "ISO 2631-1 frequency-weighted (Wk) r.m.s. sprung acceleration";
    Vdv => "vdv", "m/s^1.75", "ISO 2631-1 vibration dose value of the Wk-weighted sprung acceleration";
}

/// The metrics of one case.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Metrics {
    /// Peak |x1|, m.
    pub peak_x1: f64,
    /// Peak |v1|, m/s.
    pub peak_v1: f64,
    /// Peak |a1|, m/s^2.
    pub peak_a1: f64,
    /// R.m.s. a1, m/s^2.
    pub rms_a1: f64,
    /// Peak |x2|, m.
    pub peak_x2: f64,
    /// Peak |x1 - x2|, m.
    pub peak_travel: f64,
    /// R.m.s. x1 - x2, m.
    pub rms_travel: f64,
    /// Peak |Ft|, N.
    pub peak_tyre_load: f64,
    /// R.m.s. Ft, N.
    pub rms_tyre_load: f64,
    /// Smallest (ms + mus) g - Ft, N.
    pub min_wheel_load: f64,
    /// The wheel load was at or below zero at some sample.
    pub lift_off: bool,
    /// Wk-weighted r.m.s. a1, m/s^2.
    pub aw: f64,
    /// Vibration dose value of Wk-weighted a1, m/s^1.75.
    pub vdv: f64,
}

impl Metrics {
    /// The value of one metric (flags as 0 or 1).
    pub fn get(&self, m: Metric) -> f64 {
        match m {
            Metric::PeakX1 => self.peak_x1,
            Metric::PeakV1 => self.peak_v1,
            Metric::PeakA1 => self.peak_a1,
            Metric::RmsA1 => self.rms_a1,
            Metric::PeakX2 => self.peak_x2,
            Metric::PeakTravel => self.peak_travel,
            Metric::RmsTravel => self.rms_travel,
            Metric::PeakTyreLoad => self.peak_tyre_load,
            Metric::RmsTyreLoad => self.rms_tyre_load,
            Metric::MinWheelLoad => self.min_wheel_load,
            Metric::LiftOff => f64::from(u8::from(self.lift_off)),
            Metric::Aw => self.aw,
            Metric::Vdv => self.vdv,
        }
    }

    /// The metrics of a full response, computed by the single-run analyses
    /// ([`qcar::response::summarise`], [`qcar::metrics::road_holding`] and
    /// [`qcar::metrics::comfort()`] with the digital Wk filter): the definitions the
    /// batch engine reproduces.
    pub fn of_response(r: &Response) -> Result<Self, Error> {
        Self::of_response_weighted(r, true)
    }

    /// As [`Metrics::of_response`], with a_w and VDV only when `weighted` (NaN
    /// otherwise), as a batch with [`crate::BatchSpec::weighted`] gives them.
    pub fn of_response_weighted(r: &Response, weighted: bool) -> Result<Self, Error> {
        let s = |g| r.summary(g);
        let holding = road_holding(r);
        let (a_w, vdv) = if weighted {
            let opts = ComfortOptions {
                weighting: IsoWeighting::Wk,
                method: WeightingMethod::Digital,
                ..ComfortOptions::default()
            };
            let c = comfort(r, &opts)?;
            (c.a_w, c.vdv)
        } else {
            (f64::NAN, f64::NAN)
        };
        Ok(Self {
            peak_x1: s(Signal::SprungDisplacement).peak,
            peak_v1: s(Signal::SprungVelocity).peak,
            peak_a1: s(Signal::SprungAcceleration).peak,
            rms_a1: s(Signal::SprungAcceleration).rms,
            peak_x2: s(Signal::UnsprungDisplacement).peak,
            peak_travel: s(Signal::SuspensionTravel).peak,
            rms_travel: s(Signal::SuspensionTravel).rms,
            peak_tyre_load: holding.dynamic_load_peak,
            rms_tyre_load: holding.dynamic_load_rms,
            min_wheel_load: holding.min_total_load,
            // As the engine reads it, at the samples (a single run's located flights may
            // also hold one shorter than a step).
            lift_off: holding.min_total_load <= 0.0,
            aw: a_w,
            vdv,
        })
    }
}

/// The ISO 2631-1 Wk weighting as a cascade of second-order sections `[b0, b1, b2, a1,
/// a2]` at the batch's sample rate ([`DigitalWeighting`], bilinear transform), and how
/// a_w and VDV follow from the weighted samples (trapezoidal integrals, as
/// [`qcar::metrics::comfort::weighted_rms`] and [`qcar::metrics::comfort::vdv`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Weighting {
    /// The sections, in order (a fixed number, so the filter's state stays in registers;
    /// unused ones pass samples through unchanged).
    pub sections: [[f64; 5]; SECTIONS],
    /// Sample interval, s, as the single-run analysis derives it (`1 / (1 / step)`).
    pub dt: f64,
}

/// Sections of a [`Weighting`]: the ISO 2631-1 weightings have four.
pub const SECTIONS: usize = 4;

/// The delay-line state of a [`Weighting`] for `L` lanes (transposed direct form II).
#[derive(Debug, Clone, Copy)]
pub struct FilterState<const L: usize> {
    z: [[Lanes<L>; 2]; SECTIONS],
}

impl Weighting {
    /// The Wk weighting for samples every `step` seconds; too coarse a step for the
    /// weighting's band is an error naming `step`.
    pub fn wk(step: f64) -> Result<Self, Error> {
        let fs = 1.0 / step;
        let d = DigitalWeighting::new(IsoWeighting::Wk, fs).map_err(|e| match e {
            Error::Invalid { allowed, .. } => invalid("step", step, allowed),
            other => other,
        })?;
        if d.sections.len() > SECTIONS {
            return Err(invalid(
                "weighting",
                d.sections.len(),
                format!("at most {SECTIONS} filter sections"),
            ));
        }
        // Pass-through sections pad the cascade: y = 1 v + 0, exactly.
        let mut sections = [[1.0, 0.0, 0.0, 0.0, 0.0]; SECTIONS];
        for (o, b) in sections.iter_mut().zip(&d.sections) {
            *o = [b.b0, b.b1, b.b2, b.a1, b.a2];
        }
        Ok(Self {
            sections,
            dt: 1.0 / fs,
        })
    }

    /// a_w and VDV of `n` weighted samples from the sums of their squares and fourth
    /// powers and those of the first and last samples.
    pub fn finish(&self, sum: [f64; 2], first: [f64; 2], last: [f64; 2], n: usize) -> (f64, f64) {
        if n < 2 {
            return (0.0, 0.0);
        }
        let dt = self.dt;
        let trapz = |k: usize| dt * (sum[k] - 0.5 * (first[k] + last[k]));
        let t = dt * (n - 1) as f64;
        ((trapz(0) / t).sqrt(), trapz(1).powf(0.25))
    }
}

impl<const L: usize> FilterState<L> {
    /// Filter one sample of every lane, products-plus-sums formed by `M`.
    #[inline(always)]
    pub fn push<M: MulAdd>(&mut self, w: &Weighting, x: Lanes<L>) -> Lanes<L> {
        let mut v = x;
        for (s, z) in w.sections.iter().zip(self.z.iter_mut()) {
            // Splat one by one, not by `array::map`: that may stay an out-of-line call,
            // compiled without the instruction set of the kernel that calls it (it did
            // when the RK4 kernel grew, and took a quarter of a `car-nl` run).
            let [b0, b1, b2, a1, a2] = *s;
            let (b0, b1, b2) = (Lanes::splat(b0), Lanes::splat(b1), Lanes::splat(b2));
            let (a1, a2) = (Lanes::splat(a1), Lanes::splat(a2));
            // y = b0 v + z0; z0 = (b1 v - a1 y) + z1; z1 = b2 v - a2 y.
            let y = M::mul_add(b0, v, z[0]);
            z[0] = M::mul_add(-a1, y, b1 * v) + z[1];
            z[1] = M::mul_add(-a2, y, b2 * v);
            v = y;
        }
        v
    }
}

/// Samples of the sprung acceleration an [`Accumulator`] holding them collects before
/// the Wk filter runs over them.
pub const BLOCK: usize = 64;

/// A cascade that passes samples through unchanged: the placeholder an [`Accumulator`]
/// keeps when the weighted metrics are not wanted (it then runs no filter at all).
static PASS_THROUGH: Weighting = Weighting {
    sections: [[1.0, 0.0, 0.0, 0.0, 0.0]; SECTIONS],
    dt: 1.0,
};

/// The Wk-weighted sums of `L` cases, and what becomes of the cases once their running
/// peaks and sums ([`Running`]) are in.
///
/// The sprung acceleration is Wk-filtered in one of two ways, by `HOLD`:
/// - `HOLD = 0`: each sample as it comes. That suits a kernel bound by latency (the
///   polynomial model's), where the filter's independent operations fill idle slots.
///   When the weighted metrics are not wanted the filter does not run (a branch that
///   always goes the same way): at sixteen lanes a pass-through cascade in its place
///   took issue slots the kernel had come to use.
/// - `HOLD > 0` (use [`BLOCK`]): samples are held and filtered `HOLD` at a time in a
///   tight loop of their own. That suits a kernel bound by throughput (the linear
///   model's, whose live values would otherwise spill): the filter's state stays in
///   registers, and when the weighted metrics are not wanted it does not run at all.
///
/// Its sums are formed by `M`, the kernel's [`MulAdd`].
#[derive(Debug, Clone)]
pub struct Accumulator<const L: usize, const HOLD: usize, M = qcar::simd::lanes::Separate> {
    weighted: Weighted<L, HOLD, M>,
}

/// The peaks and plain sums of an [`Accumulator`]'s samples, which a kernel holds as a
/// value of its own while it runs ([`Running::new`], [`Accumulator::push`],
/// [`Accumulator::outcome`]).
///
/// Held apart from the accumulator, whose address the kernel passes on, they can live
/// in registers and their spill slots, and a running peak compiles into one `maxpd`
/// (see [`Lanes::raise_to`]); kept in the accumulator in memory, its select became a
/// masked store.
#[derive(Debug, Clone, Copy)]
pub struct Running<const L: usize> {
    peak: [Lanes<L>; 7],
    sum: [Lanes<L>; 3],
    /// Largest unclamped tyre force ([`Sample::ft_free`]).
    max_ft: Lanes<L>,
    samples: usize,
}

/// What became of `L` cases: their metrics, or `None` for a case that diverged.
#[derive(Debug, Clone)]
pub struct Outcome<const L: usize> {
    /// Lane by lane.
    pub lanes: [Option<Metrics>; L],
}

/// The Wk-weighted sums of [`Accumulator`].
#[derive(Debug, Clone)]
struct Weighted<const L: usize, const HOLD: usize, M> {
    /// The weighting ([`PASS_THROUGH`] when a_w and VDV are not wanted), copied in: a
    /// local copy is known not to change, so its coefficients stay in registers.
    weighting: Weighting,
    wanted: bool,
    filter: FilterState<L>,
    block: [Lanes<L>; HOLD],
    fill: usize,
    /// Sums of the squares and the fourth powers of the weighted samples.
    sum: [Lanes<L>; 2],
    first: [Lanes<L>; 2],
    last: [Lanes<L>; 2],
    filtered: usize,
    arith: PhantomData<M>,
}

impl<const L: usize, const HOLD: usize, M: MulAdd> Weighted<L, HOLD, M> {
    /// Hold one sample, filtering the block first when it is full; nothing when the
    /// weighted metrics are not wanted (a branch that always goes the same way, cheaper
    /// than the store and the count).
    #[inline(always)]
    fn hold(&mut self, a1: Lanes<L>) {
        if !self.wanted {
            return;
        }
        if self.fill == HOLD {
            self.flush();
        }
        self.block[self.fill] = a1;
        self.fill += 1;
    }

    /// Filter the samples held, in time order (nothing to do when not wanted).
    #[inline(always)]
    fn flush(&mut self) {
        let fill = std::mem::take(&mut self.fill);
        if !self.wanted {
            return;
        }
        let mut filter = self.filter;
        let (mut sum, mut last) = (self.sum, self.last);
        for k in 0..fill.min(HOLD) {
            let x = self.block[k];
            self.take(&mut filter, &mut sum, &mut last, x);
        }
        self.filter = filter;
        (self.sum, self.last) = (sum, last);
    }

    /// Filter one sample into the sums (state passed in so that it can stay in
    /// registers).
    #[inline(always)]
    fn take(
        &mut self,
        filter: &mut FilterState<L>,
        sum: &mut [Lanes<L>; 2],
        last: &mut [Lanes<L>; 2],
        x: Lanes<L>,
    ) {
        let aw = filter.push::<M>(&self.weighting, x);
        let aw2 = aw * aw;
        let aw4 = aw2 * aw2;
        if self.filtered == 0 {
            self.first = [aw2, aw4];
        }
        sum[0] = sum[0] + aw2;
        sum[1] = sum[1] + aw4;
        *last = [aw2, aw4];
        self.filtered += 1;
    }
}

/// One output sample of `L` cases: state, sprung acceleration and tyre force.
#[derive(Debug, Clone, Copy)]
pub struct Sample<const L: usize> {
    /// `[x1, v1, x2, v2]`.
    pub y: [Lanes<L>; 4],
    /// Sprung acceleration, m/s^2.
    pub a1: Lanes<L>,
    /// Dynamic tyre force, N.
    pub ft: Lanes<L>,
    /// The tyre force of the unclamped law, N: `ft` itself for a bilateral tyre; under a
    /// unilateral one, what the law would ask for, which judges lift-off.
    pub ft_free: Lanes<L>,
}

impl<const L: usize, const HOLD: usize, M: MulAdd> Accumulator<L, HOLD, M> {
    /// Nothing accumulated yet; the Wk-weighted sums only when `weighting` is given.
    pub fn new(weighting: Option<&Weighting>) -> Self {
        let zero = Lanes::splat(0.0);
        Self {
            weighted: Weighted {
                weighting: weighting.unwrap_or(&PASS_THROUGH).clone(),
                wanted: weighting.is_some(),
                filter: FilterState {
                    z: [[zero; 2]; SECTIONS],
                },
                block: [zero; HOLD],
                fill: 0,
                sum: [zero; 2],
                first: [zero; 2],
                last: [zero; 2],
                filtered: 0,
                arith: PhantomData,
            },
        }
    }
}

impl<const L: usize> Default for Running<L> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const L: usize> Running<L> {
    /// Nothing taken yet.
    pub fn new() -> Self {
        let zero = Lanes::splat(0.0);
        Self {
            peak: [zero; 7],
            sum: [zero; 3],
            max_ft: Lanes::splat(f64::NEG_INFINITY),
            samples: 0,
        }
    }

    /// `true` when lane `i`'s state left `[-bound, bound]` or stopped being finite at
    /// some sample: every step's end state is a sample, so the running peaks of the four
    /// state components catch an excursion, and a NaN spreads into the sums.
    fn diverged(&self, i: usize, bound: f64) -> bool {
        let peaks = [0, 1, 3, 6].map(|k| self.peak[k].0[i]);
        !(peaks.iter().all(|&p| p <= bound) && self.sum.iter().all(|s| s.0[i].is_finite()))
    }

    /// The peaks and plain sums of one sample, products-plus-sums formed by `M`.
    #[inline(always)]
    fn take<M: MulAdd>(&mut self, s: &Sample<L>) {
        let travel = s.y[0] - s.y[2];
        let p = &mut self.peak;
        p[0] = p[0].raise_to(s.y[0].abs());
        p[1] = p[1].raise_to(s.y[1].abs());
        p[2] = p[2].raise_to(s.a1.abs());
        p[3] = p[3].raise_to(s.y[2].abs());
        p[4] = p[4].raise_to(travel.abs());
        p[5] = p[5].raise_to(s.ft.abs());
        p[6] = p[6].raise_to(s.y[3].abs());
        self.max_ft = self.max_ft.raise_to(s.ft_free);
        let q = &mut self.sum;
        q[0] = M::mul_add(s.a1, s.a1, q[0]);
        q[1] = M::mul_add(travel, travel, q[1]);
        q[2] = M::mul_add(s.ft, s.ft, q[2]);
        self.samples += 1;
    }
}

impl<const L: usize, const HOLD: usize, M: MulAdd> Accumulator<L, HOLD, M> {
    /// Take one sample into `running` and the weighted sums.
    #[inline(always)]
    pub fn push(&mut self, running: &mut Running<L>, s: &Sample<L>) {
        running.take::<M>(s);
        let w = &mut self.weighted;
        if HOLD > 0 {
            w.hold(s.a1);
        } else if w.wanted {
            let (mut filter, mut sum, mut last) = (w.filter, w.sum, w.last);
            w.take(&mut filter, &mut sum, &mut last, s.a1);
            (w.filter, w.sum, w.last) = (filter, sum, last);
        }
    }

    /// Filter the samples still held: once, after the last [`Accumulator::push`].
    fn close(&mut self) {
        self.weighted.flush();
    }

    /// The metrics of lane `i` from its running values `r`, given its static wheel load
    /// and whether its tyre can leave the road (after [`Accumulator::close`]). Without a
    /// weighting, a_w and VDV are NaN.
    ///
    /// Under a unilateral tyre the smallest wheel load is that of the clamped force
    /// `min(Ft, static)`, and lift-off is judged on the unclamped law's load, as
    /// [`qcar::metrics::road_holding`] judges them. Both follow from the largest
    /// unclamped force alone: rounding is monotonic, so the smallest `static - min(Ft_i,
    /// static)` is `static - min(max Ft_i, static)`, and the smallest `static - Ft_i` is
    /// `static - max Ft_i`.
    fn finish(&self, r: &Running<L>, i: usize, static_load: f64, unilateral: bool) -> Metrics {
        let n = r.samples.max(1) as f64;
        let rms = |k: usize| (r.sum[k].0[i] / n).sqrt();
        let wd = &self.weighted;
        let (aw, vdv) = if wd.wanted {
            wd.weighting.finish(
                [wd.sum[0].0[i], wd.sum[1].0[i]],
                [wd.first[0].0[i], wd.first[1].0[i]],
                [wd.last[0].0[i], wd.last[1].0[i]],
                wd.filtered,
            )
        } else {
            (f64::NAN, f64::NAN)
        };
        let max_ft = r.max_ft.0[i];
        let (min_wheel_load, lift_off) = if unilateral {
            (
                static_load - max_ft.min(static_load),
                static_load - max_ft <= 0.0,
            )
        } else {
            let min = static_load - max_ft;
            (min, min <= 0.0)
        };
        Metrics {
            peak_x1: r.peak[0].0[i],
            peak_v1: r.peak[1].0[i],
            peak_a1: r.peak[2].0[i],
            rms_a1: rms(0),
            peak_x2: r.peak[3].0[i],
            peak_travel: r.peak[4].0[i],
            rms_travel: rms(1),
            peak_tyre_load: r.peak[5].0[i],
            rms_tyre_load: rms(2),
            min_wheel_load,
            lift_off,
            aw,
            vdv,
        }
    }
}

impl<const L: usize, const HOLD: usize, M: MulAdd> Accumulator<L, HOLD, M> {
    /// Filter the samples still held and finish every lane from `running` (the value
    /// [`Accumulator::push`] took the samples into), given the lanes' static
    /// wheel loads and whether their tyre can leave the road (under a unilateral tyre
    /// the smallest wheel load is the clamped force's, lift-off the unclamped law's, as
    /// [`qcar::metrics::road_holding`] judges them); a lane whose state left
    /// `[-bound, bound]` or stopped being finite gets `None`.
    ///
    /// The last call on an accumulator. It takes the accumulator by reference: by value,
    /// it (some 11 kB with sixteen lanes and a block of held samples) was copied to
    /// pass it, inlined or not. `running` comes by value, so that the kernel's copy
    /// never has its address taken.
    pub fn outcome(
        &mut self,
        running: Running<L>,
        static_load: &[f64; L],
        unilateral: bool,
        bound: f64,
    ) -> Outcome<L> {
        self.close();
        let mut lanes = [None; L];
        for (i, lane) in lanes.iter_mut().enumerate() {
            if !running.diverged(i, bound) {
                *lane = Some(self.finish(&running, i, static_load[i], unilateral));
            }
        }
        Outcome { lanes }
    }
}

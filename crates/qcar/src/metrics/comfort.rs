//! Ride comfort to ISO 2631-1: the figures of merit of a frequency-weighted acceleration.
//!
//! - weighted r.m.s. `a_w = sqrt(1/T int a_w(t)^2 dt)`, m/s^2;
//! - crest factor `max |a_w(t)| / a_w`;
//! - vibration dose value `VDV = (int a_w(t)^4 dt)^(1/4)`, m/s^1.75 (not divided by T);
//! - running r.m.s. over an integration time `tau` (1 s) and its maximum, the MTVV;
//! - the comfort reactions of Annex C (overlapping bands: every one that applies);
//! - whether the basic r.m.s. method suffices (crest factor <= 9, MTVV / a_w <= 1.5,
//!   VDV / (a_w T^(1/4)) <= 1.75).
//!
//! Integrals use the trapezoidal rule on the uniform output grid; the record is taken
//! to start from rest (zero before its first sample), as the simulations do.

use super::iso2631::{weight_exact, DigitalWeighting, Weighting};
use crate::error::{invalid, Error};
use crate::response::{Response, Signal};
use serde::{Deserialize, Serialize};

/// How a sampled acceleration is weighted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum WeightingMethod {
    /// The analogue weighting applied exactly in the frequency domain
    /// ([`weight_exact`]); right up to Nyquist.
    #[default]
    Exact,
    /// The bilinear digital filter ([`DigitalWeighting`]); within 1 % of the analogue
    /// weighting up to a twentieth of the sample rate only.
    Digital,
}

impl WeightingMethod {
    /// Name used in flags and files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Digital => "digital",
        }
    }
}

/// Options of [`comfort`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComfortOptions {
    /// Frequency weighting. Default `Wk` (vertical).
    pub weighting: Weighting,
    /// Weighting method. Default `Exact`.
    pub method: WeightingMethod,
    /// Integration time of the running r.m.s., s. Default 1 (ISO 2631-1's for MTVV).
    pub running_window: f64,
}

impl Default for ComfortOptions {
    fn default() -> Self {
        Self {
            weighting: Weighting::Wk,
            method: WeightingMethod::Exact,
            running_window: 1.0,
        }
    }
}

/// A comfort reaction of ISO 2631-1 Annex C. The bands overlap on purpose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Reaction {
    /// a_w < 0.315 m/s^2.
    NotUncomfortable,
    /// 0.315 to 0.63 m/s^2.
    ALittleUncomfortable,
    /// 0.5 to 1 m/s^2.
    FairlyUncomfortable,
    /// 0.8 to 1.6 m/s^2.
    Uncomfortable,
    /// 1.25 to 2.5 m/s^2.
    VeryUncomfortable,
    /// a_w > 2 m/s^2.
    ExtremelyUncomfortable,
}

impl Reaction {
    /// Every reaction with its band `(low, high)` of a_w, m/s^2.
    pub const BANDS: [(Reaction, f64, f64); 6] = [
        (Reaction::NotUncomfortable, 0.0, 0.315),
        (Reaction::ALittleUncomfortable, 0.315, 0.63),
        (Reaction::FairlyUncomfortable, 0.5, 1.0),
        (Reaction::Uncomfortable, 0.8, 1.6),
        (Reaction::VeryUncomfortable, 1.25, 2.5),
        (Reaction::ExtremelyUncomfortable, 2.0, f64::INFINITY),
    ];

    /// In words, e.g. `a little uncomfortable`.
    pub fn describe(self) -> &'static str {
        match self {
            Self::NotUncomfortable => "not uncomfortable",
            Self::ALittleUncomfortable => "a little uncomfortable",
            Self::FairlyUncomfortable => "fairly uncomfortable",
            Self::Uncomfortable => "uncomfortable",
            Self::VeryUncomfortable => "very uncomfortable",
            Self::ExtremelyUncomfortable => "extremely uncomfortable",
        }
    }
}

/// Every reaction whose band holds `a_w` (m/s^2): `low <= a_w <= high`, except that the
/// first band is open above (`a_w < 0.315`) and the last open below (`a_w > 2`).
pub fn reactions(a_w: f64) -> Vec<Reaction> {
    Reaction::BANDS
        .iter()
        .filter(|&&(r, lo, hi)| match r {
            Reaction::NotUncomfortable => a_w < hi,
            Reaction::ExtremelyUncomfortable => a_w > lo,
            _ => lo <= a_w && a_w <= hi,
        })
        .map(|&(r, _, _)| r)
        .collect()
}

/// The three checks of whether the basic r.m.s. method is enough.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BasicMethodCheck {
    /// Crest factor > 9.
    pub crest_factor_exceeds_9: bool,
    /// MTVV / a_w (dimensionless).
    pub mtvv_ratio: f64,
    /// MTVV / a_w > 1.5.
    pub mtvv_ratio_exceeds_1_5: bool,
    /// VDV / (a_w T^(1/4)) (dimensionless).
    pub vdv_ratio: f64,
    /// VDV / (a_w T^(1/4)) > 1.75.
    pub vdv_ratio_exceeds_1_75: bool,
    /// `true` when any criterion is exceeded: report MTVV and VDV besides a_w.
    pub basic_method_insufficient: bool,
}

/// ISO 2631-1 comfort figures of one weighted acceleration record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comfort {
    /// Weighting used.
    pub weighting: Weighting,
    /// Weighting method used.
    pub method: WeightingMethod,
    /// Length of the record T, s.
    pub duration: f64,
    /// Weighted r.m.s. acceleration a_w, m/s^2.
    pub a_w: f64,
    /// Largest |weighted acceleration|, m/s^2.
    pub peak: f64,
    /// Crest factor, peak / a_w (dimensionless; 0 for a zero record).
    pub crest_factor: f64,
    /// Vibration dose value, m/s^1.75.
    pub vdv: f64,
    /// Integration time of the running r.m.s., s.
    pub running_window: f64,
    /// Maximum transient vibration value, the largest running r.m.s., m/s^2.
    pub mtvv: f64,
    /// Time at which the running r.m.s. peaks (the end of its window), s.
    pub mtvv_time: f64,
    /// Comfort reactions whose band holds a_w.
    pub reactions: Vec<Reaction>,
    /// Whether the basic r.m.s. method is enough.
    pub check: BasicMethodCheck,
}

/// `int x^p dt` by the trapezoidal rule for uniform samples spaced `dt`.
fn trapz_pow(x: &[f64], dt: f64, p: i32) -> f64 {
    match x {
        [] | [_] => 0.0,
        [first, .., last] => {
            let inner: f64 = x.iter().map(|v| v.powi(p)).sum();
            dt * (inner - 0.5 * (first.powi(p) + last.powi(p)))
        }
    }
}

/// Weighted r.m.s. `sqrt(1/T int x^2 dt)` of uniform samples spaced `dt`.
pub fn weighted_rms(x: &[f64], dt: f64) -> f64 {
    let t = dt * x.len().saturating_sub(1) as f64;
    if t > 0.0 {
        (trapz_pow(x, dt, 2) / t).sqrt()
    } else {
        0.0
    }
}

/// Vibration dose value `(int x^4 dt)^(1/4)`, m/s^1.75 for x in m/s^2.
pub fn vdv(x: &[f64], dt: f64) -> f64 {
    trapz_pow(x, dt, 4).powf(0.25)
}

/// Running r.m.s. at every sample: `sqrt(1/tau int_{t - tau}^{t} x^2 dt)`, the signal
/// taken as zero before the record (so the first `tau` seconds ramp up from rest).
/// The window is `tau` rounded to whole samples.
pub fn running_rms(x: &[f64], dt: f64, tau: f64) -> Vec<f64> {
    let n = ((tau / dt).round() as usize).max(1);
    let tau_eff = n as f64 * dt;
    // Cumulative trapezoidal integral of x^2, starting at 0 at the first sample, with a
    // zero sample before it: the first interval contributes dt x0^2 / 2.
    let mut cum = Vec::with_capacity(x.len());
    let mut acc = 0.0;
    let mut prev = 0.0;
    for &v in x {
        let sq = v * v;
        acc += 0.5 * dt * (prev + sq);
        prev = sq;
        cum.push(acc);
    }
    (0..x.len())
        .map(|i| {
            let lo = if i >= n { cum[i - n] } else { 0.0 };
            ((cum[i] - lo).max(0.0) / tau_eff).sqrt()
        })
        .collect()
}

/// Comfort figures of an acceleration `a` (m/s^2) sampled at `sample_rate_hz`, weighted
/// as `opts` says.
pub fn comfort_of(a: &[f64], sample_rate_hz: f64, opts: &ComfortOptions) -> Result<Comfort, Error> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(invalid(
            "sample_rate_hz",
            sample_rate_hz,
            "a finite rate > 0 Hz",
        ));
    }
    if a.len() < 2 {
        return Err(invalid(
            "samples",
            a.len(),
            "at least 2 samples of acceleration for comfort figures",
        ));
    }
    let tau = opts.running_window;
    if !(tau.is_finite() && tau > 0.0) {
        return Err(invalid("running_window", tau, "a finite time > 0 s"));
    }
    let dt = 1.0 / sample_rate_hz;
    let aw = match opts.method {
        WeightingMethod::Exact => weight_exact(opts.weighting, a, sample_rate_hz)?,
        WeightingMethod::Digital => {
            DigitalWeighting::new(opts.weighting, sample_rate_hz)?.filter(a)
        }
    };
    let duration = dt * (a.len() - 1) as f64;
    let a_w = weighted_rms(&aw, dt);
    let peak = aw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let vdv = vdv(&aw, dt);
    let run = running_rms(&aw, dt, tau);
    let (imax, mtvv) =
        run.iter().copied().enumerate().fold(
            (0, 0.0),
            |(im, m), (i, v)| if v > m { (i, v) } else { (im, m) },
        );
    let ratio = |num: f64, den: f64| if den > 0.0 { num / den } else { 0.0 };
    let crest_factor = ratio(peak, a_w);
    let mtvv_ratio = ratio(mtvv, a_w);
    let vdv_ratio = ratio(vdv, a_w * duration.powf(0.25));
    let check = BasicMethodCheck {
        crest_factor_exceeds_9: crest_factor > 9.0,
        mtvv_ratio,
        mtvv_ratio_exceeds_1_5: mtvv_ratio > 1.5,
        vdv_ratio,
        vdv_ratio_exceeds_1_75: vdv_ratio > 1.75,
        basic_method_insufficient: crest_factor > 9.0 || mtvv_ratio > 1.5 || vdv_ratio > 1.75,
    };
    Ok(Comfort {
        weighting: opts.weighting,
        method: opts.method,
        duration,
        a_w,
        peak,
        crest_factor,
        vdv,
        running_window: tau,
        mtvv,
        mtvv_time: imax as f64 * dt,
        reactions: reactions(a_w),
        check,
    })
}

/// Comfort figures of a response's sprung-mass acceleration (the body, where people sit).
pub fn comfort(r: &Response, opts: &ComfortOptions) -> Result<Comfort, Error> {
    let dt = r.sample_interval();
    if dt <= 0.0 {
        return Err(invalid(
            "samples",
            r.len(),
            "at least 2 samples of acceleration for comfort figures",
        ));
    }
    // A response's sample rate is its output interval: an error about the rate is
    // about the scenario's `output_step`.
    let mut c =
        comfort_of(r.get(Signal::SprungAcceleration), 1.0 / dt, opts).map_err(|e| match e {
            Error::Invalid {
                field,
                value,
                allowed,
            } if field == "sample_rate_hz" => invalid(
                format!("output_step ({} weighting)", opts.method.name()),
                format!("{} s ({value} Hz)", crate::error::number(dt)),
                allowed,
            ),
            e => e,
        })?;
    c.mtvv_time += r.time[0];
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::super::iso2631::magnitude;
    use super::*;
    use std::f64::consts::PI;

    fn sine(amp: f64, f: f64, fs: f64, t: f64) -> Vec<f64> {
        let n = (t * fs).round() as usize;
        (0..=n)
            .map(|i| amp * (2.0 * PI * f * i as f64 / fs).sin())
            .collect()
    }

    #[test]
    fn a_w_of_a_pure_sine_is_its_amplitude_over_root_two_times_wk() {
        // A long record so the start-up transient of the 0.4 Hz high-pass is negligible
        // in the mean; whole periods of every frequency.
        let (amp, fs, t) = (1.7, 200.0, 200.0);
        for f in [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 80.0] {
            let c = comfort_of(&sine(amp, f, fs, t), fs, &ComfortOptions::default()).unwrap();
            let want = amp / 2f64.sqrt() * magnitude(Weighting::Wk, f);
            assert!(
                (c.a_w - want).abs() < 0.005 * want,
                "{f} Hz: {} vs {want}",
                c.a_w
            );
            // The peak is at least the steady amplitude (crest factor sqrt 2); the
            // start-up transient of a sine switched on from rest can raise it (by 14 %
            // at 2 Hz, where Wk's upward step passes the transient's higher content).
            assert!(
                c.crest_factor > 0.995 * 2f64.sqrt(),
                "{f} Hz: {}",
                c.crest_factor
            );
        }
        // The digital filter at 1 kHz agrees where it is accurate (f <= fs / 20).
        let opts = ComfortOptions {
            method: WeightingMethod::Digital,
            ..Default::default()
        };
        for f in [1.0, 4.0, 16.0, 31.5] {
            let c = comfort_of(&sine(amp, f, 1000.0, 100.0), 1000.0, &opts).unwrap();
            let want = amp / 2f64.sqrt() * magnitude(Weighting::Wk, f);
            assert!(
                (c.a_w - want).abs() < 0.01 * want,
                "{f} Hz: {} vs {want}",
                c.a_w
            );
        }
    }

    #[test]
    fn vdv_of_a_sine_matches_its_closed_form() {
        // int_0^T (A sin wt)^4 dt = 3 A^4 T / 8 over whole periods.
        let (amp, f, fs, t) = (2.0, 3.0, 500.0, 10.0);
        let x = sine(amp, f, fs, t);
        let want = (3.0 * amp.powi(4) * t / 8.0).powf(0.25);
        assert!((vdv(&x, 1.0 / fs) - want).abs() < 1e-12 * want);
        // And the ratio VDV / (a_w T^1/4) of a sine is (3/8)^(1/4) / (1/2)^(1/2) = 1.107.
        let rms = weighted_rms(&x, 1.0 / fs);
        assert!((rms - amp / 2f64.sqrt()).abs() < 1e-12);
        let ratio = vdv(&x, 1.0 / fs) / (rms * t.powf(0.25));
        assert!((ratio - (3.0f64 / 8.0).powf(0.25) * 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn running_rms_and_mtvv_on_a_burst() {
        // Zero except 2 m/s^2 on the samples of [3, 3.5] s. With the trapezoidal rule the
        // burst's square integrates to 4 (0.5 + dt) (a ramp of dt/2 at each edge).
        let dt = 0.01;
        let x: Vec<f64> = (0..1000)
            .map(|i| {
                let t = i as f64 * dt;
                if (3.0 - 1e-9..=3.5 + 1e-9).contains(&t) {
                    2.0
                } else {
                    0.0
                }
            })
            .collect();
        let run = running_rms(&x, dt, 1.0);
        let mtvv = run.iter().copied().fold(0.0, f64::max);
        assert!((mtvv - (4.0 * (0.5 + dt)).sqrt()).abs() < 1e-12, "{mtvv}");
        // Halfway through the burst: 4 (0.25 + dt/2) over the 1 s window.
        assert!((run[325] - (4.0 * (0.25 + dt / 2.0)).sqrt()).abs() < 1e-12);
        // Long after: zero; before: zero.
        assert_eq!(run[200], 0.0);
        assert_eq!(run[700], 0.0);
    }

    #[test]
    fn a_sine_needs_no_more_than_the_basic_method_but_a_shock_does() {
        let fs = 200.0;
        let c = comfort_of(&sine(1.0, 5.0, fs, 60.0), fs, &ComfortOptions::default()).unwrap();
        assert!(!c.check.basic_method_insufficient, "{:?}", c.check);
        // One sharp 4 Hz pulse in 60 s of calm: large crest factor and MTVV ratio.
        let mut x = vec![0.0; (60.0 * fs) as usize];
        for (i, v) in x.iter_mut().enumerate().skip(6000).take(50) {
            *v = 10.0 * (2.0 * PI * 4.0 * (i - 6000) as f64 / fs).sin();
        }
        let c = comfort_of(&x, fs, &ComfortOptions::default()).unwrap();
        assert!(c.check.crest_factor_exceeds_9, "{:?}", c);
        assert!(c.check.mtvv_ratio_exceeds_1_5 && c.check.vdv_ratio_exceeds_1_75);
        assert!(c.check.basic_method_insufficient);
    }

    #[test]
    fn reactions_follow_the_overlapping_bands() {
        use Reaction::*;
        assert_eq!(reactions(0.1), vec![NotUncomfortable]);
        assert_eq!(reactions(0.315), vec![ALittleUncomfortable]);
        assert_eq!(
            reactions(0.55),
            vec![ALittleUncomfortable, FairlyUncomfortable]
        );
        assert_eq!(reactions(0.9), vec![FairlyUncomfortable, Uncomfortable]);
        assert_eq!(reactions(1.3), vec![Uncomfortable, VeryUncomfortable]);
        assert_eq!(
            reactions(2.2),
            vec![VeryUncomfortable, ExtremelyUncomfortable]
        );
        assert_eq!(reactions(5.0), vec![ExtremelyUncomfortable]);
    }

    #[test]
    fn bad_options_are_rejected_with_the_field_named() {
        let x = sine(1.0, 5.0, 200.0, 2.0);
        let field = |r: Result<Comfort, Error>| match r {
            Err(Error::Invalid { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let bad = ComfortOptions {
            running_window: 0.0,
            ..Default::default()
        };
        assert_eq!(field(comfort_of(&x, 200.0, &bad)), "running_window");
        assert_eq!(
            field(comfort_of(&x, -1.0, &ComfortOptions::default())),
            "sample_rate_hz"
        );
        assert_eq!(
            field(comfort_of(&x[..1], 200.0, &ComfortOptions::default())),
            "samples"
        );
        let digital = ComfortOptions {
            method: WeightingMethod::Digital,
            ..Default::default()
        };
        assert_eq!(field(comfort_of(&x, 50.0, &digital)), "sample_rate_hz");
    }
}

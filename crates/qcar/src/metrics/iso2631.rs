//! ISO 2631-1:1997 whole-body vibration: frequency weightings and the comfort figures
//! of merit computed from a weighted acceleration.
//!
//! The weightings are products of four analogue sections (high-pass, low-pass,
//! acceleration-velocity transition and upward step), `W = Hh Hl Ht Hs`. [`magnitude`]
//! and [`response`] evaluate them exactly. Two ways of weighting a sampled record are
//! offered:
//!
//! - [`weight_exact`]: multiply the record's spectrum by the analogue `W(f)` (FFT of the
//!   zero-padded record, so the result is the causal analogue filter applied to a record
//!   that was at rest before it started). Exact at every frequency up to Nyquist; the
//!   default for [`super::comfort()`].
//! - [`DigitalWeighting`]: the analogue sections discretised one by one with the bilinear
//!   transform, each pre-warped at its own characteristic frequency. Streaming and cheap,
//!   accurate well below Nyquist, but like every bilinear design it compresses the
//!   frequency axis near Nyquist: at 200 Hz sampling (the study's 0.005 s step) its gain
//!   at 80 Hz is far below the analogue one (see the tests).

use crate::error::{invalid, Error};
use nalgebra::Complex;
use rustfft::FftPlanner;
use serde::Serialize;
use std::f64::consts::{PI, SQRT_2};

/// An ISO 2631-1 frequency weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Weighting {
    /// Vertical vibration of seated and standing people (the z axis).
    #[default]
    Wk,
    /// Horizontal vibration (x and y axes).
    Wd,
}

/// The corner frequencies (Hz) and quality factors of a weighting's analogue sections.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sections {
    f1: f64,
    f2: f64,
    f3: f64,
    f4: f64,
    q4: f64,
    /// `(f5, q5, f6, q6)` of the upward step, or `None` when `Hs = 1`.
    step: Option<(f64, f64, f64, f64)>,
}

impl Weighting {
    /// Name used in flags, files and tables: `wk` or `wd`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Wk => "wk",
            Self::Wd => "wd",
        }
    }

    fn sections(self) -> Sections {
        match self {
            Self::Wk => Sections {
                f1: 0.4,
                f2: 100.0,
                f3: 12.5,
                f4: 12.5,
                q4: 0.63,
                step: Some((2.37, 0.91, 3.35, 0.91)),
            },
            Self::Wd => Sections {
                f1: 0.4,
                f2: 100.0,
                f3: 2.0,
                f4: 2.0,
                q4: 0.63,
                step: None,
            },
        }
    }

    /// The analogue sections as rational functions of `p`, with the frequency (Hz) at
    /// which each is pre-warped when discretised.
    fn analogue(self) -> Vec<Rational> {
        let s = self.sections();
        let w = |f: f64| 2.0 * PI * f;
        let (w1, w2, w3, w4) = (w(s.f1), w(s.f2), w(s.f3), w(s.f4));
        let mut v = vec![
            // Hh = p^2 / (p^2 + sqrt2 w1 p + w1^2)
            Rational {
                num: [0.0, 0.0, 1.0],
                den: [w1 * w1, SQRT_2 * w1, 1.0],
                warp_hz: s.f1,
            },
            // Hl = w2^2 / (p^2 + sqrt2 w2 p + w2^2)
            Rational {
                num: [w2 * w2, 0.0, 0.0],
                den: [w2 * w2, SQRT_2 * w2, 1.0],
                warp_hz: s.f2,
            },
            // Ht = (1 + p/w3) / (1 + p/(Q4 w4) + p^2/w4^2)
            Rational {
                num: [1.0, 1.0 / w3, 0.0],
                den: [1.0, 1.0 / (s.q4 * w4), 1.0 / (w4 * w4)],
                warp_hz: s.f4,
            },
        ];
        if let Some((f5, q5, f6, q6)) = s.step {
            let (w5, w6) = (w(f5), w(f6));
            let g = (w5 / w6).powi(2);
            // Hs = (1 + p/(Q5 w5) + p^2/w5^2) / (1 + p/(Q6 w6) + p^2/w6^2) (w5/w6)^2
            v.push(Rational {
                num: [g, g / (q5 * w5), g / (w5 * w5)],
                den: [1.0, 1.0 / (q6 * w6), 1.0 / (w6 * w6)],
                warp_hz: (f5 * f6).sqrt(),
            });
        }
        v
    }

    /// Lowest sample rate, Hz, accepted by [`DigitalWeighting::new`]: eight times the
    /// highest frequency of the sections that shape the weighting's band (`f3`..`f6`), so
    /// those sit at or below a quarter of Nyquist, where the bilinear transform's warping
    /// of the frequencies between pre-warp points stays within a few per cent.
    pub fn min_sample_rate(self) -> f64 {
        let s = self.sections();
        let mut f = s.f3.max(s.f4);
        if let Some((f5, _, f6, _)) = s.step {
            f = f.max(f5).max(f6);
        }
        8.0 * f
    }
}

/// `(n0 + n1 p + n2 p^2) / (d0 + d1 p + d2 p^2)`.
#[derive(Debug, Clone, Copy)]
struct Rational {
    num: [f64; 3],
    den: [f64; 3],
    warp_hz: f64,
}

impl Rational {
    fn at(&self, p: Complex<f64>) -> Complex<f64> {
        let poly = |c: &[f64; 3]| Complex::new(c[0], 0.0) + p * c[1] + p * p * c[2];
        poly(&self.num) / poly(&self.den)
    }
}

/// The complex analogue weighting `W(j 2 pi f)`.
pub fn response(w: Weighting, f_hz: f64) -> Complex<f64> {
    let p = Complex::new(0.0, 2.0 * PI * f_hz);
    w.analogue()
        .iter()
        .fold(Complex::new(1.0, 0.0), |acc, s| acc * s.at(p))
}

/// `|W(f)|` from the analogue formulas of ISO 2631-1.
pub fn magnitude(w: Weighting, f_hz: f64) -> f64 {
    response(w, f_hz).norm()
}

/// A second-order digital section `(b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator coefficient of `z^0`.
    pub b0: f64,
    /// Numerator coefficient of `z^-1`.
    pub b1: f64,
    /// Numerator coefficient of `z^-2`.
    pub b2: f64,
    /// Denominator coefficient of `z^-1` (that of `z^0` is 1).
    pub a1: f64,
    /// Denominator coefficient of `z^-2`.
    pub a2: f64,
}

impl Biquad {
    /// Bilinear transform `p = K (1 - z^-1) / (1 + z^-1)` of an analogue section, with
    /// `K = wc / tan(wc T / 2)` so that the digital and analogue responses agree exactly
    /// at the pre-warp angular frequency `wc`.
    fn bilinear(s: &Rational, sample_rate_hz: f64, warp_hz: f64) -> Self {
        let wc = 2.0 * PI * warp_hz;
        let k = wc / (wc / (2.0 * sample_rate_hz)).tan();
        let map = |c: &[f64; 3]| {
            let (c0, c1, c2) = (c[0], c[1] * k, c[2] * k * k);
            [c0 + c1 + c2, 2.0 * (c0 - c2), c0 - c1 + c2]
        };
        let n = map(&s.num);
        let d = map(&s.den);
        Self {
            b0: n[0] / d[0],
            b1: n[1] / d[0],
            b2: n[2] / d[0],
            a1: d[1] / d[0],
            a2: d[2] / d[0],
        }
    }

    /// The section's gain at frequency `f_hz` for sample rate `sample_rate_hz`.
    pub fn response(&self, f_hz: f64, sample_rate_hz: f64) -> Complex<f64> {
        let z1 = Complex::new(0.0, -2.0 * PI * f_hz / sample_rate_hz).exp();
        let z2 = z1 * z1;
        (Complex::new(self.b0, 0.0) + z1 * self.b1 + z2 * self.b2)
            / (Complex::new(1.0, 0.0) + z1 * self.a1 + z2 * self.a2)
    }
}

/// A weighting discretised for one sample rate: a cascade of [`Biquad`] sections, one per
/// analogue section.
#[derive(Debug, Clone, PartialEq)]
pub struct DigitalWeighting {
    /// The sections, applied in order.
    pub sections: Vec<Biquad>,
    /// Which weighting.
    pub weighting: Weighting,
    /// Sample rate the sections were designed for, Hz.
    pub sample_rate_hz: f64,
}

impl DigitalWeighting {
    /// Discretise `w` for `sample_rate_hz` by the bilinear transform, each section
    /// pre-warped at its characteristic frequency, clamped to a quarter of the sample
    /// rate (half of Nyquist) so that `tan` stays finite: at 200 Hz the 100 Hz low-pass
    /// is therefore matched at 50 Hz, and its response above that is not the analogue one.
    ///
    /// Accuracy: the cascade's gain is within 1 % of the analogue `|W(f)|` for
    /// `f <= sample_rate_hz / 20` (tested at 200 Hz, 1 kHz and 2 kHz); the error grows as
    /// `(f / sample_rate_hz)^2` above that, and near Nyquist the gain is far too low (at
    /// 200 Hz sampling, 80 Hz comes out about 80 % low). [`weight_exact`] has no such limit.
    ///
    /// Sample rates below [`Weighting::min_sample_rate`] are rejected.
    pub fn new(w: Weighting, sample_rate_hz: f64) -> Result<Self, Error> {
        let min = w.min_sample_rate();
        if !(sample_rate_hz.is_finite() && sample_rate_hz >= min) {
            return Err(invalid(
                "sample_rate_hz",
                sample_rate_hz,
                format!(
                    "a sample rate >= {min} Hz for the {} weighting (output step <= {} s); \
                     below that its band is not represented",
                    w.name(),
                    1.0 / min
                ),
            ));
        }
        let sections = w
            .analogue()
            .iter()
            .map(|s| Biquad::bilinear(s, sample_rate_hz, s.warp_hz.min(0.25 * sample_rate_hz)))
            .collect();
        Ok(Self {
            sections,
            weighting: w,
            sample_rate_hz,
        })
    }

    /// The cascade's complex gain at `f_hz`.
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        self.sections.iter().fold(Complex::new(1.0, 0.0), |acc, s| {
            acc * s.response(f_hz, self.sample_rate_hz)
        })
    }

    /// Filter `x` (sampled at the design rate, starting from rest) through the cascade,
    /// each section in transposed direct form II.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for s in &self.sections {
            let (mut z1, mut z2) = (0.0, 0.0);
            for v in y.iter_mut() {
                let u = *v;
                let out = s.b0 * u + z1;
                z1 = s.b1 * u - s.a1 * out + z2;
                z2 = s.b2 * u - s.a2 * out;
                *v = out;
            }
        }
        y
    }
}

/// Seconds of zero padding appended by [`weight_exact`]: long enough for the slowest
/// pole of either weighting (the 0.4 Hz high-pass, decay rate `sqrt2/2 * 2 pi 0.4` per
/// second) to decay below 1e-9, so its ringing after the record's end never wraps round.
pub const EXACT_PADDING_S: f64 = 12.0;

/// Weight `x` (sampled at `sample_rate_hz`) exactly in the frequency domain: the record,
/// zero-padded by at least [`EXACT_PADDING_S`] (up to the next length whose prime
/// factors are 2, 3 and 5, for which the FFT is fast), is transformed, each bin multiplied by the analogue
/// `W(f)` and transformed back. This is the analogue weighting filter applied to the
/// record with the body at rest before it, for a signal band-limited to Nyquist.
///
/// The padded record may hold at most [`MAX_EXACT_POINTS`] samples (a record sampled
/// faster than about 1.4 MHz is refused, naming `sample_rate_hz`: use the digital filter).
pub fn weight_exact(w: Weighting, x: &[f64], sample_rate_hz: f64) -> Result<Vec<f64>, Error> {
    if x.is_empty() || !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Ok(vec![0.0; x.len()]);
    }
    let padded = x.len() as f64 + (EXACT_PADDING_S * sample_rate_hz).ceil();
    if padded > MAX_EXACT_POINTS as f64 {
        return Err(invalid(
            "sample_rate_hz",
            sample_rate_hz,
            format!(
                "a rate at which the record and {EXACT_PADDING_S} s of padding fit in \
                 {MAX_EXACT_POINTS} samples for the exact weighting (this needs {padded:.0}; \
                 use the digital weighting, or sample less often)"
            ),
        ));
    }
    // Cannot overflow or truncate: `padded` is at most MAX_EXACT_POINTS, a power of two.
    let n = smooth_length(padded as usize);
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .map(|&v| Complex::new(v, 0.0))
        .chain(std::iter::repeat(Complex::new(0.0, 0.0)))
        .take(n)
        .collect();
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(n).process(&mut buf);
    let df = sample_rate_hz / n as f64;
    buf[0] = Complex::new(0.0, 0.0); // W(0) = 0: the high-pass removes the mean.
    for k in 1..=n / 2 {
        let g = response(w, k as f64 * df);
        if 2 * k == n {
            // The Nyquist bin of a real signal is real; keep the output real.
            buf[k] *= g.re;
        } else {
            buf[k] *= g;
            buf[n - k] *= g.conj();
        }
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    let scale = 1.0 / n as f64;
    Ok(buf.iter().take(x.len()).map(|c| c.re * scale).collect())
}

/// The least `m >= n` with no prime factor but 2, 3 and 5. A longer padding changes
/// nothing but rounding (the ringing has decayed by then), while an FFT of a length with
/// a large prime factor (1001 + 2400 samples = 19 x 179) runs several times slower.
fn smooth_length(n: usize) -> usize {
    let mut best = n.next_power_of_two();
    let mut p5 = 1;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            // The least power-of-two multiple of p35 that is at least n.
            let mut m = p35;
            while m < n {
                m *= 2;
            }
            best = best.min(m);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// Most samples of a zero-padded record [`weight_exact`] transforms (2^24: 256 MiB of
/// complex samples).
pub const MAX_EXACT_POINTS: usize = 1 << 24;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fft_length_is_the_least_5_smooth_length_not_below_the_padded_record() {
        let smooth = |mut m: usize| {
            for p in [2, 3, 5] {
                while m.is_multiple_of(p) {
                    m /= p;
                }
            }
            m == 1
        };
        for n in 1..5000 {
            let m = smooth_length(n);
            assert!(m >= n && smooth(m), "{n} -> {m}");
            assert!((n..m).all(|k| !smooth(k)), "{n} -> {m}");
        }
        assert_eq!(smooth_length(1001 + 2400), 3456);
        assert_eq!(smooth_length(MAX_EXACT_POINTS), MAX_EXACT_POINTS);
    }

    /// standards.md's check table.
    const FREQ: [f64; 11] = [0.5, 1.0, 2.0, 4.0, 5.0, 6.3, 8.0, 10.0, 16.0, 31.5, 80.0];
    const WK: [f64; 11] = [
        0.418, 0.482, 0.531, 0.967, 1.039, 1.054, 1.036, 0.988, 0.769, 0.405, 0.132,
    ];
    const WD: [f64; 11] = [
        0.853, 1.011, 0.890, 0.512, 0.409, 0.323, 0.253, 0.202, 0.125, 0.063, 0.021,
    ];

    fn table(w: Weighting) -> &'static [f64; 11] {
        match w {
            Weighting::Wk => &WK,
            Weighting::Wd => &WD,
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn analogue_magnitude_matches_the_table() {
        for w in [Weighting::Wk, Weighting::Wd] {
            for (&f, &m) in FREQ.iter().zip(table(w)) {
                let got = magnitude(w, f);
                assert!(rel(got, m) < 0.01, "{w:?} at {f} Hz: {got} vs {m}");
            }
        }
    }

    /// Steady-state gain of the digital filter for a pure sine: filter a long record and
    /// compare the r.m.s. of its last whole periods with the input's.
    fn sine_gain(d: &DigitalWeighting, f: f64) -> f64 {
        let fs = d.sample_rate_hz;
        let settle = 20.0; // s: the 0.4 Hz high-pass decays as e^{-1.78 t}.
        let periods = (10.0 * f).ceil();
        let n_settle = (settle * fs) as usize;
        let n_keep = (periods / f * fs).round() as usize;
        let x: Vec<f64> = (0..n_settle + n_keep)
            .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
            .collect();
        let y = d.filter(&x);
        let ms = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64;
        (ms(&y[n_settle..]) / ms(&x[n_settle..])).sqrt()
    }

    #[test]
    fn digital_filter_matches_the_table_up_to_a_twentieth_of_the_sample_rate() {
        for fs in [200.0, 1000.0, 2000.0] {
            for w in [Weighting::Wk, Weighting::Wd] {
                let d = DigitalWeighting::new(w, fs).unwrap();
                let points = FREQ.iter().zip(table(w)).filter(|(&f, _)| f <= fs / 20.0);
                assert!(points.clone().count() >= 8);
                for (&f, &m) in points {
                    let g = sine_gain(&d, f);
                    assert!(rel(g, m) < 0.01, "{w:?} at {f} Hz, fs {fs}: {g} vs {m}");
                    // The filtered sine agrees with the cascade's own frequency response.
                    assert!(rel(g, d.response(f).norm()) < 2e-3);
                }
            }
        }
    }

    #[test]
    fn digital_filter_near_nyquist_is_not_the_analogue_weighting() {
        // The honest limit of a bilinear design: at the study's 200 Hz sampling the 80 Hz
        // point (0.8 Nyquist) is compressed far below the analogue gain; use weight_exact.
        for w in [Weighting::Wk, Weighting::Wd] {
            let d = DigitalWeighting::new(w, 200.0).unwrap();
            let g80 = sine_gain(&d, 80.0);
            assert!(rel(g80, magnitude(w, 80.0)) > 0.5, "{w:?}: {g80}");
        }
    }

    #[test]
    fn exact_weighting_of_a_sine_matches_the_table_even_near_nyquist() {
        let fs = 200.0;
        for w in [Weighting::Wk, Weighting::Wd] {
            for (&f, &m) in FREQ.iter().zip(table(w)) {
                let n_settle = (20.0 * fs) as usize;
                let n = n_settle + (20.0 * fs) as usize; // 20 s: whole periods of each f.
                let x: Vec<f64> = (0..n)
                    .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
                    .collect();
                let y = weight_exact(w, &x, fs).unwrap();
                let ms = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64;
                let g = (ms(&y[n_settle..]) / ms(&x[n_settle..])).sqrt();
                assert!(rel(g, m) < 0.01, "{w:?} at {f} Hz: {g} vs {m}");
            }
        }
    }

    #[test]
    fn exact_and_digital_weighting_agree_at_a_high_sample_rate() {
        // A transient (a decaying chirp from rest): both are the causal analogue filter
        // up to the bilinear transform's error, which is small at 2 kHz.
        let fs = 2000.0;
        let x: Vec<f64> = (0..(8.0 * fs) as usize)
            .map(|i| {
                let t = i as f64 / fs;
                (-0.3 * t).exp() * (2.0 * PI * (1.0 + 2.0 * t) * t).sin()
            })
            .collect();
        let a = weight_exact(Weighting::Wk, &x, fs).unwrap();
        let b = DigitalWeighting::new(Weighting::Wk, fs).unwrap().filter(&x);
        let norm = a.iter().map(|v| v * v).sum::<f64>().sqrt();
        let diff = a
            .iter()
            .zip(&b)
            .map(|(p, q)| (p - q) * (p - q))
            .sum::<f64>()
            .sqrt();
        assert!(diff / norm < 5e-3, "relative difference {}", diff / norm);
    }

    #[test]
    fn too_low_sample_rates_are_rejected_with_the_field_named() {
        for fs in [0.0, -5.0, f64::NAN, f64::INFINITY, 99.0] {
            match DigitalWeighting::new(Weighting::Wk, fs) {
                Err(Error::Invalid { field, .. }) => assert_eq!(field, "sample_rate_hz"),
                other => panic!("{fs}: {other:?}"),
            }
        }
        assert!(DigitalWeighting::new(Weighting::Wk, 100.0).is_ok());
        assert!(DigitalWeighting::new(Weighting::Wd, 16.0).is_ok());
    }
}

//! Power spectral density estimation by Welch's method, and the chi-square scatter of
//! the estimate.
//!
//! Written here on top of rustfft (no maintained Rust crate offers Welch's estimate with
//! its equivalent degrees of freedom): Hann-windowed segments overlapping by half,
//! periodograms averaged, scaled to a one-sided density.

use nalgebra::Complex;
use rustfft::FftPlanner;
use serde::Serialize;
use std::f64::consts::PI;

/// A one-sided PSD estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Psd {
    /// Frequencies of the estimate, in cycles per unit of the sample spacing (Hz for
    /// time series, cycles/m for profiles).
    pub frequency: Vec<f64>,
    /// One-sided density at each frequency, in (signal unit)^2 per frequency unit.
    pub density: Vec<f64>,
    /// Number of segments averaged.
    pub segments: usize,
    /// Equivalent degrees of freedom of each estimate (chi-square).
    pub dof: f64,
}

/// Welch's estimate of the one-sided PSD of `x` sampled every `dx`, with Hann segments of
/// `segment` samples overlapping by half. `None` if `x` is shorter than one segment or
/// `segment < 8`.
pub fn welch(x: &[f64], dx: f64, segment: usize) -> Option<Psd> {
    if segment < 8 || x.len() < segment || !(dx.is_finite() && dx > 0.0) {
        return None;
    }
    let hop = segment / 2;
    let count = (x.len() - segment) / hop + 1;
    let window: Vec<f64> = (0..segment)
        .map(|i| 0.5 * (1.0 - (2.0 * PI * i as f64 / segment as f64).cos()))
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::new().plan_fft_forward(segment);
    let half = segment / 2;
    let mut acc = vec![0.0; half + 1];
    let mut buf = vec![Complex::new(0.0, 0.0); segment];
    for s in 0..count {
        let seg = &x[s * hop..s * hop + segment];
        let mean = seg.iter().sum::<f64>() / segment as f64;
        for ((b, &v), &w) in buf.iter_mut().zip(seg).zip(&window) {
            *b = Complex::new((v - mean) * w, 0.0);
        }
        fft.process(&mut buf);
        for (a, b) in acc.iter_mut().zip(&buf) {
            *a += b.norm_sqr();
        }
    }
    let scale = dx / (power * count as f64);
    let density = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || 2 * k == segment { 1.0 } else { 2.0 };
            one_sided * a * scale
        })
        .collect();
    let df = 1.0 / (segment as f64 * dx);
    // Percival and Walden's equivalent degrees of freedom for Hann windows overlapping by
    // half: 36 K^2 / (19 K - 1), which is 2 for a single segment.
    let k = count as f64;
    Some(Psd {
        frequency: (0..=half).map(|i| i as f64 * df).collect(),
        density,
        segments: count,
        dof: 36.0 * k * k / (19.0 * k - 1.0),
    })
}

/// The central `coverage` interval of `chi2(dof) / dof`: the range a PSD estimate with
/// `dof` degrees of freedom falls in, relative to the true density. Wilson-Hilferty's
/// approximation of the chi-square quantiles, good to a fraction of a per cent for
/// `dof >= 10`.
pub fn chi_square_interval(dof: f64, coverage: f64) -> (f64, f64) {
    let z = normal_quantile(0.5 + 0.5 * coverage);
    let c = 2.0 / (9.0 * dof);
    let q = |z: f64| (1.0 - c + z * c.sqrt()).powi(3).max(0.0);
    (q(-z), q(z))
}

/// The standard normal quantile, by bisection on the normal distribution function
/// (simpler to trust than a rational approximation; 100 halvings reach rounding).
fn normal_quantile(p: f64) -> f64 {
    let cdf = |x: f64| 0.5 * (1.0 + erf(x / std::f64::consts::SQRT_2));
    let (mut lo, mut hi) = (-10.0, 10.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `erf(x)` from its Taylor series for |x| < 3 and from the continued fraction of erfc
/// beyond; accurate to about 1e-13.
fn erf(x: f64) -> f64 {
    let a = x.abs();
    let v = if a < 3.0 {
        // erf x = 2/sqrt(pi) sum (-1)^n x^(2n+1) / (n! (2n+1))
        let mut term = a;
        let mut sum = a;
        let x2 = a * a;
        let mut n = 0.0;
        while term.abs() > 1e-17 * sum.abs() {
            n += 1.0;
            term *= -x2 / n;
            sum += term / (2.0 * n + 1.0);
        }
        2.0 / PI.sqrt() * sum
    } else {
        // erfc x = e^{-x^2}/sqrt(pi) * 1/(x + 1/2/(x + 1/(x + 3/2/(x + ...))))
        let mut f = a;
        for k in (1..60).rev() {
            f = a + (k as f64 / 2.0) / f;
        }
        1.0 - (-a * a).exp() / (PI.sqrt() * f)
    };
    v.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welch_of_a_sine_integrates_to_its_power() {
        // Parseval: the density integrates to the variance, A^2 / 2.
        let dx = 0.01;
        let x: Vec<f64> = (0..100_000)
            .map(|i| 3.0 * (2.0 * PI * 7.3 * i as f64 * dx).sin())
            .collect();
        let p = welch(&x, dx, 4096).unwrap();
        let df = p.frequency[1];
        let total: f64 = p.density.iter().sum::<f64>() * df;
        assert!((total - 4.5).abs() < 0.01 * 4.5, "{total}");
        let peak = p
            .density
            .iter()
            .cloned()
            .enumerate()
            .fold((0, 0.0), |m, (i, v)| if v > m.1 { (i, v) } else { m });
        assert!((p.frequency[peak.0] - 7.3).abs() <= df);
    }

    #[test]
    fn chi_square_interval_matches_tables() {
        // chi2 quantiles for 20 dof: 9.591 (2.5 %) and 34.170 (97.5 %).
        let (lo, hi) = chi_square_interval(20.0, 0.95);
        assert!((lo * 20.0 - 9.591).abs() < 0.03, "{}", lo * 20.0);
        assert!((hi * 20.0 - 34.170).abs() < 0.03, "{}", hi * 20.0);
        assert!((normal_quantile(0.975) - 1.959964).abs() < 1e-6);
        assert!((erf(0.5) - 0.520_499_877_813_046_5).abs() < 1e-13);
        assert!((erf(3.5) - 0.999_999_256_901_627_7).abs() < 1e-13);
    }
}

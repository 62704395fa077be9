//! Suspension working space, and settling time and overshoot of the body after a
//! transient input (a step, bump, pothole or ramp).
//!
//! The transient figures need a road that ends flat: the input is taken to end at the
//! last output time where the road still differs from its final elevation, and the body
//! displacement is expected to settle at that final elevation (a step of h leaves the
//! body h higher; a bump leaves it where it was).

use crate::error::{invalid, Error};
use crate::response::{Response, Signal};
use serde::{Deserialize, Serialize};

/// Options of [`travel`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TravelOptions {
    /// Settling band, as a fraction of the input's size (its largest distance from its
    /// final elevation). Default 0.02 (2 %).
    pub settling_band: f64,
}

impl Default for TravelOptions {
    fn default() -> Self {
        Self {
            settling_band: 0.02,
        }
    }
}

/// Suspension working space and the body's transient response.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Travel {
    /// Largest |suspension travel x1 - x2|, m.
    pub peak: f64,
    /// Time of the largest |travel|, s.
    pub peak_time: f64,
    /// r.m.s. suspension travel, m.
    pub rms: f64,
    /// Largest extension (x1 - x2 > 0), m (0 if none).
    pub max_extension: f64,
    /// Largest compression, as a positive number, m (0 if none).
    pub max_compression: f64,
    /// The body's settling after the input, when the road ends flat.
    pub transient: Option<Transient>,
}

/// Settling of the body displacement x1 after a transient road input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Transient {
    /// Time at which the road reaches its final elevation, s.
    pub input_end: f64,
    /// The road's final elevation, where x1 settles, m.
    pub final_value: f64,
    /// Size of the input, the road's largest distance from its final elevation, m.
    pub input_size: f64,
    /// Settling band half-width, m.
    pub band: f64,
    /// Time from the input's end until x1 stays within the band, s; `None` when it
    /// has not settled by the end of the record.
    pub settling_time: Option<f64>,
    /// Largest excursion of x1 past its final value, on the side opposite to the one it
    /// approaches from when the input ends, m (0 if it never crosses).
    pub overshoot: f64,
    /// Overshoot as a percentage of the input size, %.
    pub overshoot_percent: f64,
}

impl TravelOptions {
    /// Check the options; errors name the field.
    pub fn validate(&self) -> Result<(), Error> {
        let b = self.settling_band;
        if b.is_finite() && b > 0.0 && b < 1.0 {
            Ok(())
        } else {
            Err(invalid(
                "settling_band",
                b,
                "a fraction between 0 and 1 (0.02 for 2 %)",
            ))
        }
    }
}

/// Working space and transient figures of response `r`.
pub fn travel(r: &Response, opts: &TravelOptions) -> Result<Travel, Error> {
    opts.validate()?;
    let s = r.summary(Signal::SuspensionTravel);
    Ok(Travel {
        peak: s.peak,
        peak_time: s.peak_time,
        rms: s.rms,
        max_extension: s.max.max(0.0),
        max_compression: (-s.min).max(0.0),
        transient: transient(
            &r.time,
            r.get(Signal::Road),
            r.get(Signal::SprungDisplacement),
            opts.settling_band,
        ),
    })
}

/// Settling of `x` after the road `road` (both at times `t`) reaches its final value.
/// `None` when the road is flat throughout or still changing at the last sample.
pub fn transient(t: &[f64], road: &[f64], x: &[f64], band_fraction: f64) -> Option<Transient> {
    let (&final_value, _) = road.split_last()?;
    let input_size = road
        .iter()
        .fold(0.0f64, |m, r| m.max((r - final_value).abs()));
    if input_size == 0.0 {
        return None;
    }
    let tol = 1e-9 * input_size;
    let last_change = road.iter().rposition(|r| (r - final_value).abs() > tol)?;
    let end = last_change + 1;
    if end + 1 >= road.len() {
        return None;
    }
    let band = band_fraction * input_size;
    let settling_time = match x.iter().rposition(|v| (v - final_value).abs() > band) {
        None => Some(0.0),
        Some(i) if i + 1 >= x.len() => None,
        Some(i) => Some((t[i + 1] - t[end]).max(0.0)),
    };
    // The side x approaches from: where it is when the input ends (for a step, below
    // the new level; after a bump, above or below 0), else opposite to the input.
    let mut side = (x[end] - final_value).signum();
    if x[end] == final_value {
        side = -(road[0] - final_value).signum();
    }
    let overshoot = x[end..]
        .iter()
        .fold(0.0f64, |m, v| m.max(-side * (v - final_value)));
    Some(Transient {
        input_end: t[end],
        final_value,
        input_size,
        band,
        settling_time,
        overshoot,
        overshoot_percent: 100.0 * overshoot / input_size,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_and_overshoot_of_a_damped_oscillator() {
        // The unit-step response of a damped oscillator, scaled by h, after a step at
        // t = 1 s: x = h (1 - e^{-zeta w s} (cos wd s + zeta/sqrt(1 - zeta^2) sin wd s)).
        // Its overshoot is h e^{-zeta pi / sqrt(1 - zeta^2)} (at wd s = pi), and its
        // envelope h e^{-zeta w s} / sqrt(1 - zeta^2) enters the band b at
        // s = ln(h / (b sqrt(1 - zeta^2))) / (zeta w).
        let (h, zeta, w) = (0.1, 0.2f64, 2.0 * std::f64::consts::PI);
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let dt = 1e-4;
        let t: Vec<f64> = (0..200_000).map(|i| i as f64 * dt).collect();
        let road: Vec<f64> = t.iter().map(|&t| if t >= 1.0 { h } else { 0.0 }).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                let s = t - 1.0;
                if s < 0.0 {
                    0.0
                } else {
                    let q = zeta / (1.0 - zeta * zeta).sqrt();
                    h * (1.0 - (-zeta * w * s).exp() * ((wd * s).cos() + q * (wd * s).sin()))
                }
            })
            .collect();
        let tr = transient(&t, &road, &x, 0.02).unwrap();
        assert!((tr.input_end - 1.0).abs() < 2e-4, "{}", tr.input_end);
        assert_eq!(tr.final_value, h);
        let want = h * (-zeta * w * std::f64::consts::PI / wd).exp();
        assert!(
            (tr.overshoot - want).abs() < 1e-9,
            "{} vs {want}",
            tr.overshoot
        );
        // Settling: the last band crossing lies within one half-period of the envelope's.
        let envelope = (1.0 / (0.02 * (1.0 - zeta * zeta).sqrt())).ln() / (zeta * w);
        let ts = tr.settling_time.unwrap();
        assert!(
            ts <= envelope && ts > envelope - std::f64::consts::PI / wd,
            "{ts}"
        );
        // Not settled: the record ends inside the ringing.
        let short = transient(&t[..12_000], &road[..12_000], &x[..12_000], 0.02).unwrap();
        assert_eq!(short.settling_time, None);
    }

    #[test]
    fn bad_settling_bands_are_rejected() {
        for b in [0.0, -0.1, 1.0, f64::NAN] {
            let e = TravelOptions { settling_band: b }.validate().unwrap_err();
            assert!(matches!(e, Error::Invalid { ref field, .. } if field == "settling_band"));
        }
    }

    #[test]
    fn no_transient_for_roads_that_never_end() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let road: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        assert_eq!(transient(&t, &road, &road, 0.02), None);
        assert_eq!(transient(&t, &vec![0.0; 100], &road, 0.02), None);
    }
}

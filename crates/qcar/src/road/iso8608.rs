//! An ISO 8608 random road of class A-H, synthesised by the sum of sinusoids and crossed
//! at a constant speed.
//!
//! The displacement PSD of class `c` is `Gd(n) = Gd(n0) (n / n0)^-2` (one-sided, n in
//! cycles/m, n0 = 0.1 cycles/m) with `Gd(n0)` the class's geometric mean (16e-6 m^3 for
//! A, times 4 per class). The profile is
//! `h(x) = sum_i sqrt(2 Gd(n_i) dn) cos(2 pi n_i x + phi_i)` with `n_i = i / L` over the
//! band `[n_min, n_max]` (`dn = 1/L`) and phases uniform in `[0, 2 pi)` drawn from a
//! ChaCha8 generator seeded with `seed`: the same seed gives the same road.
//!
//! Evaluating thousands of cosines at every stage of every step would dominate a run, so
//! the sum is evaluated once, exactly, on a fine spatial grid (at least 16 points per
//! shortest wavelength) with an inverse FFT, which is the same sum since every `n_i` is a
//! multiple of `1/L`. Values and slopes are stored and the road interpolates between grid
//! points with cubic Hermite polynomials (error `O(dx^4)`, tested against the direct sum).
//! The profile is periodic in `L`: beyond `L` metres the road repeats.

use super::registry::{Domain, RoadField, RoadKind};
use super::{join, positive, Road};
use crate::error::{invalid, Error};
use nalgebra::Complex;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::FftPlanner;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// Reference spatial frequency n0, cycles/m.
pub const N0: f64 = 0.1;
/// Road classes, in order.
pub const CLASSES: [&str; 8] = ["A", "B", "C", "D", "E", "F", "G", "H"];
/// Grid points per shortest wavelength of the synthesised profile.
pub const POINTS_PER_WAVELENGTH: f64 = 16.0;
/// Largest grid accepted (points): about 16 MB per stored column.
pub const MAX_GRID: usize = 1 << 24;

/// `Gd(n0)` of a class, m^3: the geometric mean of its limits.
pub fn class_gd_n0(class: usize) -> f64 {
    16e-6 * 4f64.powi(class as i32)
}

/// The ISO 8608 road in the registry of kinds.
/// Largest seed: 2^53, so that every seed is also exact as a double (a sweep's value,
/// a JSON number, a Python float).
pub const MAX_SEED: u64 = 1 << 53;

pub(super) const KIND: RoadKind = RoadKind {
    name: "iso8608",
    description: "an ISO 8608 random road of class A-H",
    fields: &[
        RoadField::names("class", &CLASSES, "C", "class, A (best) to H (either case)"),
        RoadField {
            name: "seed",
            unit: "",
            domain: Domain::Integer,
            default: "1",
            doc: "seed of the random phases",
        },
        RoadField::number("speed", "m/s", "20", "vehicle speed (> 0)"),
        RoadField::number(
            "length",
            "m",
            "250",
            "length L of the synthesised profile, which then repeats (> 0)",
        ),
        RoadField::number(
            "n_min",
            "cycles/m",
            "0.01",
            "lowest spatial frequency synthesised (> 0)",
        ),
        RoadField::number(
            "n_max",
            "cycles/m",
            "10",
            "highest spatial frequency synthesised (> n_min)",
        ),
        RoadField::number(
            "fade_in",
            "m",
            "5",
            "length over which the road fades in from 0 (>= 0)",
        ),
    ],
};

/// Description of an ISO 8608 random road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Iso8608Spec {
    /// Class, `A` (best) to `H`. Default `C`.
    #[serde(default = "default_class")]
    pub class: String,
    /// Vehicle speed, m/s (> 0). Default 20 (72 km/h).
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Length L of the synthesised profile, m (> 0); the road repeats after it, and
    /// `1/L` is the spacing of its spatial frequencies. Default 250.
    #[serde(default = "default_length")]
    pub length: f64,
    /// Seed of the random phases. Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Lowest spatial frequency synthesised, cycles/m (> 0). Default 0.01.
    #[serde(default = "default_n_min")]
    pub n_min: f64,
    /// Highest spatial frequency synthesised, cycles/m (> n_min). Default 10.
    #[serde(default = "default_n_max")]
    pub n_max: f64,
    /// Length over which the road fades in from 0 (a raised-cosine taper), m (>= 0), so
    /// the car, which starts at rest at zero elevation, meets no sudden offset. Default 5.
    #[serde(default = "default_fade_in")]
    pub fade_in: f64,
}

fn default_class() -> String {
    "C".into()
}
fn default_speed() -> f64 {
    20.0
}
fn default_length() -> f64 {
    250.0
}
fn default_seed() -> u64 {
    1
}
fn default_n_min() -> f64 {
    0.01
}
fn default_n_max() -> f64 {
    10.0
}
fn default_fade_in() -> f64 {
    5.0
}

impl Default for Iso8608Spec {
    fn default() -> Self {
        Self {
            class: default_class(),
            speed: default_speed(),
            length: default_length(),
            seed: default_seed(),
            n_min: default_n_min(),
            n_max: default_n_max(),
            fade_in: default_fade_in(),
        }
    }
}

impl Iso8608Spec {
    /// The class index 0..8 (A..H), or an error naming the field.
    pub fn class_index(&self, prefix: &str) -> Result<usize, Error> {
        let c = self.class.trim().to_ascii_uppercase();
        CLASSES.iter().position(|&k| k == c).ok_or_else(|| {
            invalid(
                join(prefix, "class"),
                &self.class,
                format!("one of {}", CLASSES.join(", ")),
            )
        })
    }

    /// Validate and build (synthesises the profile).
    pub fn build(&self, prefix: &str) -> Result<Iso8608, Error> {
        self.build_with(prefix, |s| Arc::new(s.synthesise()))
    }

    /// Validate and build, taking the synthesised profile from `profile`, which is given
    /// the validated parameters the profile depends on: a cache can hand out one shared
    /// profile to every road that differs only in speed or fade-in.
    pub fn build_with(
        &self,
        prefix: &str,
        profile: impl FnOnce(&Synthesis) -> Arc<RandomProfile>,
    ) -> Result<Iso8608, Error> {
        let synthesis = self.validate(prefix)?;
        Ok(Iso8608 {
            profile: profile(&synthesis),
            speed: self.speed,
            fade_in: self.fade_in,
        })
    }

    /// Check every field without synthesising the profile; returns what the profile
    /// depends on.
    pub fn validate(&self, prefix: &str) -> Result<Synthesis, Error> {
        let class = self.class_index(prefix)?;
        positive(join(prefix, "speed"), self.speed)?;
        let length = positive(join(prefix, "length"), self.length)?;
        let n_min = positive(join(prefix, "n_min"), self.n_min)?;
        let n_max = positive(join(prefix, "n_max"), self.n_max)?;
        if n_max <= n_min {
            return Err(invalid(
                join(prefix, "n_max"),
                n_max,
                format!("a frequency > n_min = {n_min} cycles/m"),
            ));
        }
        if n_min * length < 1.0 && n_max * length < 1.0 {
            return Err(invalid(
                join(prefix, "length"),
                length,
                format!(
                    "a length of at least 1/n_max = {} m, so the band holds a frequency",
                    1.0 / n_max
                ),
            ));
        }
        let points = POINTS_PER_WAVELENGTH * n_max * length;
        if points > MAX_GRID as f64 {
            return Err(invalid(
                join(prefix, "length"),
                length,
                format!(
                    "length * n_max <= {} (a grid of at most {MAX_GRID} points)",
                    MAX_GRID as f64 / POINTS_PER_WAVELENGTH
                ),
            ));
        }
        if self.seed > MAX_SEED {
            return Err(invalid(
                join(prefix, "seed"),
                self.seed,
                format!("a whole number from 0 to {MAX_SEED} (2^53)"),
            ));
        }
        let fade_in = self.fade_in;
        if !(fade_in.is_finite() && fade_in >= 0.0) {
            return Err(invalid(
                join(prefix, "fade_in"),
                fade_in,
                "a finite length >= 0 m",
            ));
        }
        Ok(Synthesis {
            class,
            length,
            n_min,
            n_max,
            seed: self.seed,
        })
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        format!(
            "ISO 8608 class {} road at {} m/s, L = {} m, seed {}",
            self.class.trim().to_ascii_uppercase(),
            self.speed,
            self.length,
            self.seed
        )
    }
}

/// The validated parameters a [`RandomProfile`] depends on (its class, length, band and
/// seed; not the speed or fade-in it is crossed with). Equal values synthesise equal
/// profiles, so it serves as a cache key (hashed and compared by the bits of its numbers,
/// which validation keeps finite and positive).
#[derive(Debug, Clone, Copy)]
pub struct Synthesis {
    /// Class index, 0..8 for A..H.
    pub class: usize,
    /// Length L, m.
    pub length: f64,
    /// Lowest spatial frequency, cycles/m.
    pub n_min: f64,
    /// Highest spatial frequency, cycles/m.
    pub n_max: f64,
    /// Seed of the phases.
    pub seed: u64,
}

impl Synthesis {
    /// Synthesise the profile (see the module docs).
    pub fn synthesise(&self) -> RandomProfile {
        RandomProfile::synthesise(
            class_gd_n0(self.class),
            self.length,
            self.n_min,
            self.n_max,
            self.seed,
        )
    }

    fn bits(&self) -> (usize, u64, u64, u64, u64) {
        (
            self.class,
            self.length.to_bits(),
            self.n_min.to_bits(),
            self.n_max.to_bits(),
            self.seed,
        )
    }

    /// Bytes the synthesised profile holds (its two grid columns and its components).
    pub fn bytes(&self) -> usize {
        let grid = ((POINTS_PER_WAVELENGTH * self.n_max * self.length).ceil() as usize)
            .max(2 * (self.n_max * self.length).floor() as usize + 2)
            .next_power_of_two();
        let components = (self.n_max * self.length).floor() as usize + 1;
        16 * grid + 24 * components
    }
}

impl PartialEq for Synthesis {
    fn eq(&self, other: &Self) -> bool {
        self.bits() == other.bits()
    }
}

impl Eq for Synthesis {}

impl std::hash::Hash for Synthesis {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.bits().hash(state);
    }
}

/// A synthesised profile `h(x)` on a uniform grid, with its components.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomProfile {
    /// `Gd(n0)` of the class, m^3.
    pub gd_n0: f64,
    /// Length L, m (the profile's period).
    pub length: f64,
    /// Grid spacing, m.
    pub dx: f64,
    /// `h` at `x_j = j dx`, m.
    pub values: Vec<f64>,
    /// `h'` at `x_j`, m/m.
    pub slopes: Vec<f64>,
    /// Components `(n_i cycles/m, amplitude m, phase rad)`.
    pub components: Vec<(f64, f64, f64)>,
}

impl RandomProfile {
    /// The class's PSD `Gd(n)`, m^3.
    pub fn psd(&self, n: f64) -> f64 {
        self.gd_n0 * (n / N0).powi(-2)
    }

    /// Synthesise by the sum of sinusoids (see the module docs).
    pub fn synthesise(gd_n0: f64, length: f64, n_min: f64, n_max: f64, seed: u64) -> Self {
        let dn = 1.0 / length;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (i0, i1) = (
            (n_min * length).ceil().max(1.0) as usize,
            (n_max * length).floor() as usize,
        );
        let components: Vec<(f64, f64, f64)> = (i0..=i1)
            .map(|i| {
                let n = i as f64 * dn;
                let amp = (2.0 * gd_n0 * (n / N0).powi(-2) * dn).sqrt();
                let phase = 2.0 * PI * rng.random::<f64>();
                (n, amp, phase)
            })
            .collect();
        let m = ((POINTS_PER_WAVELENGTH * n_max * length).ceil() as usize)
            .max(2 * i1 + 2)
            .next_power_of_two();
        let mut h = vec![Complex::new(0.0, 0.0); m];
        let mut dh = vec![Complex::new(0.0, 0.0); m];
        for (k, &(n, amp, phase)) in (i0..).zip(&components) {
            let c = Complex::from_polar(amp, phase);
            h[k] = c;
            dh[k] = c * Complex::new(0.0, 2.0 * PI * n);
        }
        // Unnormalised inverse DFT: sum_k c_k e^{+2 pi i k j / m}, whose real part is the
        // sum of cosines at x_j = j L / m.
        let ifft = FftPlanner::new().plan_fft_inverse(m);
        ifft.process(&mut h);
        ifft.process(&mut dh);
        Self {
            gd_n0,
            length,
            dx: length / m as f64,
            values: h.iter().map(|c| c.re).collect(),
            slopes: dh.iter().map(|c| c.re).collect(),
            components,
        }
    }

    /// `h(x)` and `h'(x)` by cubic Hermite interpolation of the grid (periodic in L).
    #[inline(always)]
    pub fn at(&self, x: f64) -> (f64, f64) {
        let m = self.values.len();
        let u = x.rem_euclid(self.length) / self.dx;
        let j = (u as usize).min(m - 1);
        let s = u - j as f64;
        let k = if j + 1 == m { 0 } else { j + 1 };
        let (y0, y1) = (self.values[j], self.values[k]);
        let (m0, m1) = (self.slopes[j] * self.dx, self.slopes[k] * self.dx);
        let (h, dh) = crate::interp::hermite(y0, y1, m0, m1, s);
        (h, dh / self.dx)
    }

    /// `h(x)` and `h'(x)` by summing every component: the reference for [`Self::at`].
    pub fn direct(&self, x: f64) -> (f64, f64) {
        self.components
            .iter()
            .fold((0.0, 0.0), |(h, d), &(n, a, p)| {
                let (s, c) = (2.0 * PI * n * x + p).sin_cos();
                (h + a * c, d - a * 2.0 * PI * n * s)
            })
    }
}

/// One frequency of a [`PsdCheck`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PsdBand {
    /// Spatial frequency n, cycles/m.
    pub n: f64,
    /// Welch estimate of Gd(n), m^3.
    pub estimate: f64,
    /// The class line Gd(n), m^3.
    pub class_value: f64,
    /// Whether the estimate lies within the expected chi-square scatter of the line.
    pub within: bool,
}

/// A generated profile's estimated PSD against its class line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PsdCheck {
    /// The full Welch estimate (frequencies in cycles/m, density in m^3).
    pub psd: crate::spectrum::Psd,
    /// Central probability of the scatter interval. 0.95.
    pub coverage: f64,
    /// The interval of estimate / class value expected with that probability.
    pub interval: (f64, f64),
    /// The checked frequencies: from ten estimate bins (where the window's leakage on
    /// the steep n^-2 line is below 1 %) and twice n_min, to 0.8 n_max.
    pub bands: Vec<PsdBand>,
    /// Fraction of checked frequencies within the interval (about `coverage` expected).
    pub fraction_within: f64,
    /// Mean of ln(estimate / class value) over the checked frequencies (about 0
    /// expected; ln 2 = 0.69 would be a factor-two error in level).
    pub mean_log_ratio: f64,
}

impl RandomProfile {
    /// Welch estimate of the profile's PSD with segments of `segment_length` m, checked
    /// against the class line. `None` if the profile is shorter than one segment or the
    /// checked band is empty.
    pub fn check_psd(&self, segment_length: f64) -> Option<PsdCheck> {
        let seg = (segment_length / self.dx).round() as usize;
        let psd = crate::spectrum::welch(&self.values, self.dx, seg)?;
        let coverage = 0.95;
        let interval = crate::spectrum::chi_square_interval(psd.dof, coverage);
        let (n_lo, n_hi) = self.band();
        let lo = (10.0 * psd.frequency.get(1)?).max(2.0 * n_lo);
        let hi = 0.8 * n_hi;
        let bands: Vec<PsdBand> = psd
            .frequency
            .iter()
            .zip(&psd.density)
            .filter(|(&n, _)| n >= lo && n <= hi)
            .map(|(&n, &estimate)| {
                let class_value = self.psd(n);
                let r = estimate / class_value;
                PsdBand {
                    n,
                    estimate,
                    class_value,
                    within: r >= interval.0 && r <= interval.1,
                }
            })
            .collect();
        if bands.is_empty() {
            return None;
        }
        let k = bands.len() as f64;
        let fraction_within = bands.iter().filter(|b| b.within).count() as f64 / k;
        let mean_log_ratio = bands
            .iter()
            .map(|b| (b.estimate / b.class_value).ln())
            .sum::<f64>()
            / k;
        Some(PsdCheck {
            psd,
            coverage,
            interval,
            bands,
            fraction_within,
            mean_log_ratio,
        })
    }

    /// Lowest and highest synthesised frequencies, cycles/m.
    pub fn band(&self) -> (f64, f64) {
        match (self.components.first(), self.components.last()) {
            (Some(a), Some(b)) => (a.0, b.0),
            _ => (0.0, 0.0),
        }
    }
}

/// An ISO 8608 road crossed at constant speed: `r(t) = w(V t) h(V t)` with the fade-in
/// taper `w`.
#[derive(Debug, Clone, PartialEq)]
pub struct Iso8608 {
    /// The synthesised profile (shared: cloning the road copies no profile data).
    pub profile: Arc<RandomProfile>,
    /// Speed V, m/s.
    pub speed: f64,
    /// Fade-in length, m.
    pub fade_in: f64,
}

impl Road for Iso8608 {
    #[inline(always)]
    fn elevation(&self, t: f64) -> f64 {
        self.sample(t).0
    }
    #[inline(always)]
    fn rate(&self, t: f64) -> f64 {
        self.sample(t).1
    }
    #[inline(always)]
    fn sample(&self, t: f64) -> (f64, f64) {
        let (r, slope) = self.at_distance(self.speed * t);
        (r, self.speed * slope)
    }
}

impl Iso8608 {
    /// The road as a run crosses it at distance `x`, m: the elevation `w(x) h(x)`, m,
    /// and its slope, m/m, where `h` is the synthesised profile and `w` the fade-in
    /// taper, `w = (1 - cos(pi x / fade_in)) / 2` for `0 <= x < fade_in` and 1 beyond.
    #[inline(always)]
    pub fn at_distance(&self, x: f64) -> (f64, f64) {
        let (h, dh) = self.profile.at(x);
        if x >= self.fade_in {
            (h, dh)
        } else if x <= 0.0 {
            (0.0, 0.0)
        } else {
            let (s, c) = (PI * x / self.fade_in).sin_cos();
            let w = 0.5 * (1.0 - c);
            let dw = 0.5 * PI / self.fade_in * s;
            (w * h, dw * h + w * dh)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolated_profile_matches_the_direct_sum() {
        let p = RandomProfile::synthesise(class_gd_n0(2), 100.0, 0.01, 10.0, 7);
        let rms = (p.values.iter().map(|v| v * v).sum::<f64>() / p.values.len() as f64).sqrt();
        let slope_rms =
            (p.slopes.iter().map(|v| v * v).sum::<f64>() / p.slopes.len() as f64).sqrt();
        let mut worst: (f64, f64) = (0.0, 0.0);
        for i in 0..500 {
            let x = 0.1973 * i as f64 + 0.0123;
            let (h, d) = p.at(x);
            let (hd, dd) = p.direct(x);
            worst = (worst.0.max((h - hd).abs()), worst.1.max((d - dd).abs()));
        }
        // Grid points themselves are the exact sum (to rounding).
        let (h0, _) = p.direct(37.0 * p.dx);
        assert!((p.values[37] - h0).abs() < 1e-12 * rms.max(1e-3));
        assert!(
            worst.0 < 1e-5 * rms,
            "elevation error {} vs rms {rms}",
            worst.0
        );
        assert!(
            worst.1 < 1e-3 * slope_rms,
            "slope error {} vs rms {slope_rms}",
            worst.1
        );
    }

    #[test]
    fn same_seed_same_road_other_seed_other_road() {
        let s = Iso8608Spec::default();
        let a = s.build("road").unwrap();
        let b = s.build("road").unwrap();
        assert_eq!(a, b);
        let c = Iso8608Spec {
            seed: 2,
            ..Iso8608Spec::default()
        }
        .build("road")
        .unwrap();
        assert_ne!(a.profile.values, c.profile.values);
    }

    #[test]
    fn welch_estimate_lies_on_the_class_line_within_its_scatter() {
        for (class, seed) in [(0usize, 11u64), (2, 12), (5, 13)] {
            let p = RandomProfile::synthesise(class_gd_n0(class), 2000.0, 0.01, 10.0, seed);
            let c = p.check_psd(250.0).unwrap();
            assert!(c.bands.len() > 1000, "{}", c.bands.len());
            assert!(c.psd.dof > 20.0, "{}", c.psd.dof);
            assert!(
                c.fraction_within >= 0.9,
                "class {class}: {}",
                c.fraction_within
            );
            assert!(
                c.mean_log_ratio.abs() < 0.05,
                "class {class}: {}",
                c.mean_log_ratio
            );
        }
    }

    #[test]
    fn class_values_are_the_geometric_means() {
        assert_eq!(class_gd_n0(0), 16e-6);
        assert!((class_gd_n0(7) - 262144e-6).abs() < 1e-12);
    }
}

//! A chirp (sine sweep): `A sin(phi(t))` whose frequency sweeps from `f_start` to `f_end`
//! over `sweep_time`, then stays at `f_end`.

use super::registry::{RoadField, RoadKind};
use super::{finite, join, positive, Road};
use crate::error::{invalid, Error};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the instantaneous frequency moves from start to end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Sweep {
    /// `f(t) = f0 + (f1 - f0) t / T`.
    #[default]
    Linear,
    /// `f(t) = f0 (f1 / f0)^(t / T)`: equal time per octave.
    Exponential,
}

impl Sweep {
    /// The sweep law called `name` (as [`SWEEPS`] lists them).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "linear" => Some(Self::Linear),
            "exponential" => Some(Self::Exponential),
            _ => None,
        }
    }
}

/// Names of the chirp's sweep laws, as files write them.
pub const SWEEPS: &[&str] = &["linear", "exponential"];

/// The chirp in the registry of kinds.
pub(super) const KIND: RoadKind = RoadKind {
    name: "chirp",
    description: "a sine sweep from f_start to f_end over sweep_time, then at f_end",
    fields: &[
        RoadField::number("amplitude", "m", "0.01", "amplitude A"),
        RoadField::number("f_start", "Hz", "0.5", "frequency at t = 0 (> 0)"),
        RoadField::number(
            "f_end",
            "Hz",
            "20",
            "frequency at the end of the sweep (> 0)",
        ),
        RoadField::number("sweep_time", "s", "20", "duration of the sweep T (> 0)"),
        RoadField::names("sweep", SWEEPS, "linear", "sweep law"),
    ],
};

/// Description of a chirp road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChirpSpec {
    /// Amplitude A, m. Default 0.01.
    #[serde(default = "default_amplitude")]
    pub amplitude: f64,
    /// Frequency at t = 0, Hz (> 0). Default 0.5.
    #[serde(default = "default_f_start")]
    pub f_start: f64,
    /// Frequency at the end of the sweep, Hz (> 0). Default 20.
    #[serde(default = "default_f_end")]
    pub f_end: f64,
    /// Duration of the sweep T, s (> 0). Default 20.
    #[serde(default = "default_sweep_time")]
    pub sweep_time: f64,
    /// Linear or exponential sweep. Default `linear`.
    #[serde(default)]
    pub sweep: Sweep,
}

fn default_amplitude() -> f64 {
    0.01
}
fn default_f_start() -> f64 {
    0.5
}
fn default_f_end() -> f64 {
    20.0
}
fn default_sweep_time() -> f64 {
    20.0
}

impl Default for ChirpSpec {
    fn default() -> Self {
        Self {
            amplitude: default_amplitude(),
            f_start: default_f_start(),
            f_end: default_f_end(),
            sweep_time: default_sweep_time(),
            sweep: Sweep::default(),
        }
    }
}

impl ChirpSpec {
    /// Validate and build.
    pub fn build(&self, prefix: &str) -> Result<Chirp, Error> {
        let amplitude = finite(join(prefix, "amplitude"), self.amplitude)?;
        let f0 = positive(join(prefix, "f_start"), self.f_start)?;
        let f1 = positive(join(prefix, "f_end"), self.f_end)?;
        let sweep_time = positive(join(prefix, "sweep_time"), self.sweep_time)?;
        // The phase must stay finite over the sweep: the exponential law's ratio of the
        // frequencies, the linear law's rate of change of frequency and the phase
        // reached at the sweep's end.
        let ratio = (f1 / f0).max(f0 / f1);
        if !ratio.is_finite() {
            return Err(invalid(
                join(prefix, "f_end"),
                f1,
                format!("a frequency whose ratio to f_start = {f0} Hz is finite"),
            ));
        }
        let top = f0.max(f1);
        if !((top / sweep_time).is_finite() && (2.0 * PI * top * sweep_time).is_finite()) {
            return Err(invalid(
                join(prefix, "sweep_time"),
                sweep_time,
                format!(
                    "a sweep time giving a finite sweep rate and phase for frequencies up \
                     to {top} Hz"
                ),
            ));
        }
        Ok(Chirp {
            amplitude,
            f0,
            f1,
            sweep_time,
            sweep: self.sweep,
        })
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        let kind = match self.sweep {
            Sweep::Linear => "linear",
            Sweep::Exponential => "exponential",
        };
        format!(
            "{kind} chirp, A = {} m, {} to {} Hz over {} s",
            self.amplitude, self.f_start, self.f_end, self.sweep_time
        )
    }
}

/// `A sin(phi(t))` with `phi' = 2 pi f(t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chirp {
    /// Amplitude, m.
    pub amplitude: f64,
    /// Start frequency, Hz.
    pub f0: f64,
    /// End frequency, Hz.
    pub f1: f64,
    /// Sweep duration, s.
    pub sweep_time: f64,
    /// Law of the sweep.
    pub sweep: Sweep,
}

impl Chirp {
    /// Phase phi(t), rad, and instantaneous frequency f(t), Hz.
    #[inline(always)]
    pub fn phase(&self, t: f64) -> (f64, f64) {
        let (f0, f1, tt) = (self.f0, self.f1, self.sweep_time);
        let s = t.min(tt);
        let (phi, f) = match self.sweep {
            Sweep::Linear => {
                let k = (f1 - f0) / tt;
                (2.0 * PI * (f0 * s + 0.5 * k * s * s), f0 + k * s)
            }
            Sweep::Exponential => {
                // phi = 2 pi f0 T (e^(l s / T) - 1) / l with l = ln(f1 / f0), through
                // exp_m1 so that it stays accurate as f1 nears f0; at f1 = f0 it is the
                // limit, a constant tone.
                let l = (f1 / f0).ln();
                let x = l * s / tt;
                let g = x.exp();
                let phi = if l == 0.0 {
                    2.0 * PI * f0 * s
                } else {
                    2.0 * PI * f0 * tt * (x.exp_m1() / l)
                };
                (phi, f0 * g)
            }
        };
        if t > tt {
            (phi + 2.0 * PI * f1 * (t - tt), f1)
        } else {
            (phi, f)
        }
    }
}

impl Road for Chirp {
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
        let (phi, f) = self.phase(t);
        let (s, c) = phi.sin_cos();
        (self.amplitude * s, self.amplitude * 2.0 * PI * f * c)
    }
}

//! The sine road `A sin(w t)`.

use super::registry::{RoadField, RoadKind, NONE};
use super::{finite, join, positive, Road};
use crate::error::{invalid, Error};
use crate::simd::lanes::Lanes;
use crate::simd::trig;
use serde::{Deserialize, Serialize};

/// The sine road in the registry of kinds.
pub(super) const KIND: RoadKind = RoadKind {
    name: "sine",
    description: "A sin(w t), w given as omega or as 2 pi speed / wavelength",
    fields: &[
        RoadField::number("amplitude", "m", "0.15", "amplitude A"),
        RoadField::number(
            "omega",
            "rad/s",
            "30",
            "angular frequency w (the default without speed and wavelength)",
        ),
        RoadField::number("speed", "m/s", NONE, "vehicle speed v, with wavelength"),
        RoadField::number("wavelength", "m", NONE, "road wavelength, with speed"),
    ],
};

/// Description of a sine road. The angular frequency is given either directly
/// (`omega`) or as a speed over a wavelength (`w = 2 pi v / lambda`), not both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Amplitude A, m. Default 0.15 (the study's).
    #[serde(default = "default_amplitude")]
    pub amplitude: f64,
    /// Angular frequency w, rad/s. Default 30 when neither `speed` nor `wavelength` is
    /// given (the study's runs; see the README on its stated 9.5 km/h).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// Vehicle speed v, m/s (with `wavelength`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// Road wavelength lambda, m (with `speed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wavelength: Option<f64>,
}

fn default_amplitude() -> f64 {
    0.15
}

impl Default for SineSpec {
    fn default() -> Self {
        Self {
            amplitude: default_amplitude(),
            omega: None,
            speed: None,
            wavelength: None,
        }
    }
}

/// The study's angular frequency, rad/s.
pub const STUDY_OMEGA: f64 = 30.0;

impl SineSpec {
    /// The angular frequency this description gives, rad/s (unvalidated).
    pub fn angular_frequency(&self) -> f64 {
        match (self.omega, self.speed, self.wavelength) {
            (Some(w), _, _) => w,
            (None, Some(v), Some(l)) => 2.0 * std::f64::consts::PI * v / l,
            _ => STUDY_OMEGA,
        }
    }

    /// Validate and build.
    pub fn build(&self, prefix: &str) -> Result<Sine, Error> {
        let amplitude = finite(join(prefix, "amplitude"), self.amplitude)?;
        let omega = match (self.omega, self.speed, self.wavelength) {
            (Some(w), None, None) => positive(join(prefix, "omega"), w)?,
            (None, Some(v), Some(l)) => {
                let v = positive(join(prefix, "speed"), v)?;
                let l = positive(join(prefix, "wavelength"), l)?;
                let w = 2.0 * std::f64::consts::PI * v / l;
                if !(w.is_finite() && w > 0.0) {
                    return Err(invalid(
                        join(prefix, "speed"),
                        v,
                        format!(
                            "a speed giving a finite angular frequency > 0 with wavelength {l} m \
                             (w = 2 pi speed / wavelength = {w} rad/s)"
                        ),
                    ));
                }
                w
            }
            (None, None, None) => STUDY_OMEGA,
            (Some(w), _, _) => {
                return Err(invalid(
                    join(prefix, "omega"),
                    w,
                    "either omega, or speed with wavelength, not both",
                ))
            }
            (None, Some(v), None) => {
                return Err(invalid(
                    join(prefix, "speed"),
                    v,
                    "a wavelength with it (w = 2 pi speed / wavelength)",
                ))
            }
            (None, None, Some(l)) => {
                return Err(invalid(
                    join(prefix, "wavelength"),
                    l,
                    "a speed with it (w = 2 pi speed / wavelength)",
                ))
            }
        };
        Ok(Sine { amplitude, omega })
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        format!(
            "sine, A = {} m, w = {:.4} rad/s",
            self.amplitude,
            self.angular_frequency()
        )
    }
}

/// `r(t) = A sin(w t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Amplitude A, m.
    pub amplitude: f64,
    /// Angular frequency w, rad/s.
    pub omega: f64,
}

impl Sine {
    /// `(sin, cos)` of `w t`: qcar's own branch-free kernel (within 2 ulp of the standard
    /// library, and several times cheaper than a libm call) over its accurate range, the
    /// standard library beyond it. The batch engine uses the same kernel.
    #[inline(always)]
    fn phase(&self, t: f64) -> (f64, f64) {
        let x = self.omega * t;
        if x.abs() <= trig::MAX_ARGUMENT {
            trig::sin_cos_one(x)
        } else {
            x.sin_cos()
        }
    }
}

impl Sine {
    /// [`Sine::phase`] at two times at once: the same kernel in a two-lane register, so
    /// the same values at about half the cost.
    #[inline(always)]
    fn phase2(&self, t: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let x = [self.omega * t[0], self.omega * t[1]];
        if x[0].abs() <= trig::MAX_ARGUMENT && x[1].abs() <= trig::MAX_ARGUMENT {
            let (s, c) = trig::sin_cos(Lanes(x));
            (s.0, c.0)
        } else {
            let [(s0, c0), (s1, c1)] = [self.phase(t[0]), self.phase(t[1])];
            ([s0, s1], [c0, c1])
        }
    }
}

impl Road for Sine {
    #[inline(always)]
    fn elevation(&self, t: f64) -> f64 {
        self.amplitude * self.phase(t).0
    }
    #[inline(always)]
    fn rate(&self, t: f64) -> f64 {
        self.amplitude * self.omega * self.phase(t).1
    }
    #[inline(always)]
    fn sample(&self, t: f64) -> (f64, f64) {
        let (s, c) = self.phase(t);
        (self.amplitude * s, self.amplitude * self.omega * c)
    }
    #[inline(always)]
    fn elevation2(&self, t: [f64; 2]) -> [f64; 2] {
        let (s, _) = self.phase2(t);
        [self.amplitude * s[0], self.amplitude * s[1]]
    }
    #[inline(always)]
    fn sample2(&self, t: [f64; 2]) -> [(f64, f64); 2] {
        let (s, c) = self.phase2(t);
        let ac = self.amplitude * self.omega;
        [
            (self.amplitude * s[0], ac * c[0]),
            (self.amplitude * s[1], ac * c[1]),
        ]
    }
}

//! Frequency response of the quarter car to road displacement: transmissibilities of
//! sprung displacement and acceleration, suspension travel and dynamic tyre force.
//!
//! For the linear model they come from the transfer function
//! [`StateSpace::harmonic`] with input `r = e^{i w t}` (so `r' = i w r`). For the
//! non-linear model they are amplitude dependent and found by stepped-sine simulation:
//! at each frequency the car is driven by `A sin(w t)` until the transient has decayed,
//! then the first-harmonic (describing-function) amplitude of each output over whole
//! periods is divided by `A`. Frequencies run in parallel (rayon).

use crate::error::{invalid, Error};
use crate::linear::StateSpace;
use crate::metrics::iso2631::{magnitude, Weighting};
use crate::model::Model;
use crate::response::Signal;
use crate::road::{BuiltRoad, Sine};
use crate::simulation::{Method, Simulation};
use crate::solver::{Dopri5, SolveError};
use nalgebra::{Complex, Vector2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Options of a frequency-response computation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrfOptions {
    /// Lowest frequency, Hz (> 0). Default 0.1.
    pub f_min: f64,
    /// Highest frequency, Hz (> f_min). Default 30.
    pub f_max: f64,
    /// Number of log-spaced frequencies (>= 2). Default 200.
    pub points: usize,
    /// Also give the Wk-weighted acceleration transmissibility. Default false.
    pub weighted: bool,
}

impl Default for FrfOptions {
    fn default() -> Self {
        Self {
            f_min: 0.1,
            f_max: 30.0,
            points: 200,
            weighted: false,
        }
    }
}

impl FrfOptions {
    /// Check the options; errors name the field.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.f_min.is_finite() && self.f_min > 0.0) {
            return Err(invalid("f_min", self.f_min, "a finite frequency > 0 Hz"));
        }
        if !(self.f_max.is_finite() && self.f_max > self.f_min) {
            return Err(invalid(
                "f_max",
                self.f_max,
                format!("a finite frequency > f_min = {} Hz", self.f_min),
            ));
        }
        if !(2..=100_000).contains(&self.points) {
            return Err(invalid("points", self.points, "2 to 100000 frequencies"));
        }
        Ok(())
    }

    /// The log-spaced frequencies, Hz.
    pub fn frequencies(&self) -> Vec<f64> {
        let (a, b) = (self.f_min.ln(), self.f_max.ln());
        let n = self.points;
        (0..n)
            .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
            .collect()
    }
}

/// Transmissibilities at one frequency, per metre of road amplitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrfPoint {
    /// Frequency, Hz.
    pub frequency: f64,
    /// |x1 / r|, sprung displacement transmissibility (dimensionless).
    pub sprung_displacement: f64,
    /// Phase of x1 relative to r, degrees (first harmonic for the non-linear model).
    pub sprung_phase_deg: f64,
    /// |a1 / r|, sprung acceleration per road displacement, (m/s^2)/m.
    pub sprung_acceleration: f64,
    /// |Wk(f)| |a1 / r|, the comfort-weighted acceleration, (m/s^2)/m (when asked for).
    pub weighted_acceleration: Option<f64>,
    /// |x2 / r|, unsprung (wheel) displacement transmissibility (dimensionless). Not
    /// among [`TRANSMISSIBILITIES`], the columns of `qcar frf`'s CSV and figure.
    pub unsprung_displacement: f64,
    /// |(x1 - x2) / r|, suspension travel (dimensionless).
    pub suspension_travel: f64,
    /// |Ft / r|, dynamic tyre force per road displacement, N/m.
    pub tyre_force: f64,
}

fn point(
    f: f64,
    x1: Complex<f64>,
    x2: Complex<f64>,
    a1: Complex<f64>,
    travel: Complex<f64>,
    ft: Complex<f64>,
    weighted: bool,
) -> FrfPoint {
    FrfPoint {
        frequency: f,
        sprung_displacement: x1.norm(),
        sprung_phase_deg: x1.arg().to_degrees(),
        sprung_acceleration: a1.norm(),
        weighted_acceleration: weighted.then(|| magnitude(Weighting::Wk, f) * a1.norm()),
        unsprung_displacement: x2.norm(),
        suspension_travel: travel.norm(),
        tyre_force: ft.norm(),
    }
}

impl FrfPoint {
    /// Every figure finite, else an [`Error::NonFinite`] naming it and the frequency.
    pub fn check_finite(&self) -> Result<(), Error> {
        let at = |what: &str| format!("{what} at {:.4} Hz", self.frequency);
        let figures = [
            (at("sprung displacement"), self.sprung_displacement),
            (at("sprung phase"), self.sprung_phase_deg),
            (at("sprung acceleration"), self.sprung_acceleration),
            (
                at("weighted acceleration"),
                self.weighted_acceleration.unwrap_or(0.0),
            ),
            (at("unsprung displacement"), self.unsprung_displacement),
            (at("suspension travel"), self.suspension_travel),
            (at("tyre force"), self.tyre_force),
        ];
        crate::error::all_finite(figures.iter().map(|(q, v)| (q.as_str(), *v)))
    }
}

/// Linear transmissibilities of `model`'s linear part over the options' frequencies.
/// A figure that is not finite (parameters beyond double precision) is an
/// [`Error::NonFinite`].
pub fn linear(model: &Model, opts: &FrfOptions) -> Result<Vec<FrfPoint>, Error> {
    opts.validate()?;
    linear_at(model, &opts.frequencies(), opts.weighted)
}

/// Linear transmissibilities of `model`'s linear part at the given frequencies, Hz (each
/// finite and > 0, else an [`Error::Invalid`] about `frequencies`), with the Wk-weighted
/// acceleration when `weighted`. An undamped natural frequency, where the response is
/// unbounded, gives no point.
pub fn linear_at(
    model: &Model,
    frequencies: &[f64],
    weighted: bool,
) -> Result<Vec<FrfPoint>, Error> {
    if let Some(&f) = frequencies.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(invalid("frequencies", f, "finite frequencies > 0 Hz"));
    }
    let car = model.car;
    let ss = StateSpace::of(&car);
    let points: Vec<FrfPoint> = frequencies
        .iter()
        .filter_map(|&f| {
            let w = 2.0 * PI * f;
            let iw = Complex::new(0.0, w);
            let y = ss.harmonic(w, Vector2::new(Complex::new(1.0, 0.0), iw))?;
            let e = y[2] - Complex::new(1.0, 0.0);
            let ft = e * car.kt1 + iw * e * car.ct;
            Some(point(
                f,
                y[0],
                y[2],
                -y[0] * w * w,
                y[0] - y[2],
                ft,
                weighted,
            ))
        })
        .collect();
    points.iter().try_for_each(FrfPoint::check_finite)?;
    Ok(points)
}

/// Options of the stepped-sine computation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SteppedSineOptions {
    /// Road amplitude A, m (> 0). Default 0.01.
    pub amplitude: f64,
    /// Periods averaged for the first harmonic (>= 1). Default 10.
    pub periods: usize,
    /// Transient decay to settle before measuring, as a factor of the initial size.
    /// Default 1e-6 (so a transient is ~14 slowest time constants gone).
    pub settle_to: f64,
    /// Output samples per period (>= 16). Default 64.
    pub samples_per_period: usize,
    /// DOPRI5 relative tolerance. Default 1e-8.
    pub rtol: f64,
}

impl Default for SteppedSineOptions {
    fn default() -> Self {
        Self {
            amplitude: 0.01,
            periods: 10,
            settle_to: 1e-6,
            samples_per_period: 64,
            rtol: 1e-8,
        }
    }
}

impl SteppedSineOptions {
    /// Check the options; errors name the field.
    pub fn validate(&self) -> Result<(), Error> {
        if !(self.amplitude.is_finite() && self.amplitude > 0.0) {
            return Err(invalid(
                "amplitude",
                self.amplitude,
                "a finite road amplitude > 0 m",
            ));
        }
        if self.periods == 0 {
            return Err(invalid("periods", self.periods, "at least 1 period"));
        }
        if !(self.settle_to > 0.0 && self.settle_to < 1.0) {
            return Err(invalid(
                "settle_to",
                self.settle_to,
                "a factor between 0 and 1",
            ));
        }
        if self.samples_per_period < 16 {
            return Err(invalid(
                "samples_per_period",
                self.samples_per_period,
                "at least 16",
            ));
        }
        if !(self.rtol.is_finite() && self.rtol > 0.0 && self.rtol < 1.0) {
            return Err(invalid("rtol", self.rtol, "a tolerance between 0 and 1"));
        }
        Ok(())
    }
}

/// Stepped-sine transmissibilities of `model` (linear or not) at road amplitude
/// `sine.amplitude`, by simulation to steady state with DOPRI5, frequencies in parallel.
///
/// The settling time is `ln(1 / settle_to) / sigma`, with `sigma` the slowest decay rate
/// of the linearised car's modes (the non-linear car's small-amplitude behaviour), and at
/// least 5 periods.
pub fn stepped_sine(
    model: &Model,
    opts: &FrfOptions,
    sine: &SteppedSineOptions,
) -> Result<Vec<FrfPoint>, Error> {
    stepped_sine_of(model, None, opts, sine)
}

/// [`stepped_sine`] of a car whose suspension is `strut` (see [`crate::strut`]) on
/// `model`'s masses and tyre: the response of the full non-linear strut, its stops and
/// friction included; the settling time is set from the strut linearised about the
/// static position.
pub fn stepped_sine_strut(
    model: &Model,
    strut: &crate::strut::Strut,
    opts: &FrfOptions,
    sine: &SteppedSineOptions,
) -> Result<Vec<FrfPoint>, Error> {
    stepped_sine_of(model, Some(strut), opts, sine)
}

fn stepped_sine_of(
    model: &Model,
    strut: Option<&crate::strut::Strut>,
    opts: &FrfOptions,
    sine: &SteppedSineOptions,
) -> Result<Vec<FrfPoint>, Error> {
    opts.validate()?;
    sine.validate()?;
    let linear = strut.map_or(model.car, |s| s.linearised(&model.car));
    let sigma = crate::modal::modes(&linear)?
        .iter()
        .map(|m| -m.eigenvalue_re)
        .fold(f64::INFINITY, f64::min);
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(invalid(
            "vehicle",
            "undamped",
            "a damped car (c1 > 0) for stepped-sine responses",
        ));
    }
    let settle = (1.0 / sine.settle_to).ln() / sigma;
    let results: Vec<Result<FrfPoint, Error>> = opts
        .frequencies()
        .into_par_iter()
        .map(|f| one_frequency(model, strut, f, settle, opts.weighted, sine))
        .collect();
    let points: Vec<FrfPoint> = results.into_iter().collect::<Result<_, _>>()?;
    points.iter().try_for_each(FrfPoint::check_finite)?;
    Ok(points)
}

fn one_frequency(
    model: &Model,
    strut: Option<&crate::strut::Strut>,
    f: f64,
    settle: f64,
    weighted: bool,
    o: &SteppedSineOptions,
) -> Result<FrfPoint, Error> {
    let period = 1.0 / f;
    let settle_periods = (settle / period).ceil().max(5.0);
    let total = (settle_periods + o.periods as f64) * period;
    let dt = period / o.samples_per_period as f64;
    let w = 2.0 * PI * f;
    let sim = Simulation {
        model: *model,
        road: BuiltRoad::Sine(Sine {
            amplitude: o.amplitude,
            omega: w,
        }),
        road_description: format!("sine, A = {} m, f = {f} Hz", o.amplitude),
        method: Method::Dopri5(Dopri5 {
            rtol: o.rtol,
            atol: 1e-10 * o.amplitude.max(1e-3),
            max_step: dt,
            ..Dopri5::default()
        }),
        duration: total,
        output_step: dt,
    };
    // A frequency too low or too high for a stepped-sine run is an input error naming
    // the end of the frequency range it comes from.
    let setup = crate::simulation::Setup {
        simulation: sim,
        strut: strut.cloned(),
    };
    let r = setup.run().map_err(|e| match e {
        Error::Solve(SolveError::TooManySteps { max_steps, .. }) => invalid(
            "f_min",
            f,
            format!(
                "a frequency whose stepped-sine run ({} s to settle and measure) DOPRI5 \
                 completes in {max_steps} steps: a higher f_min",
                crate::error::number(total)
            ),
        ),
        Error::Invalid { field, .. } if field == "output_step" => invalid(
            "f_max",
            f,
            format!(
                "a frequency whose stepped-sine run ({} s, {} samples per period) needs at \
                 most {} samples: a lower f_max",
                crate::error::number(total),
                o.samples_per_period,
                Simulation::MAX_SAMPLES
            ),
        ),
        other => other,
    })?;
    let n = o.periods * o.samples_per_period;
    // The run holds the settling periods and then the measured ones, so at least n + 1
    // samples; a shorter record (from rounding of the grid) is an error, not a panic.
    let start = r.len().checked_sub(n + 1).ok_or_else(|| {
        invalid(
            "samples_per_period",
            o.samples_per_period,
            format!("a count whose {n} samples fit the {} s run", total),
        )
    })?;
    // First harmonic over whole periods: (2 / N) sum x_j e^{-i w t_j}, referred to the
    // road's phase (r = A sin(w t) = Re(A e^{i (w t - pi/2)})).
    let harmonic = |s: Signal| -> Complex<f64> {
        let x = r.get(s);
        let sum = (start..start + n).fold(Complex::new(0.0, 0.0), |acc, j| {
            acc + Complex::from_polar(x[j], -w * r.time[j])
        });
        sum * (2.0 / n as f64) / Complex::from_polar(o.amplitude, -PI / 2.0)
    };
    Ok(point(
        f,
        harmonic(Signal::SprungDisplacement),
        harmonic(Signal::UnsprungDisplacement),
        harmonic(Signal::SprungAcceleration),
        harmonic(Signal::SuspensionTravel),
        harmonic(Signal::TyreForce),
        weighted,
    ))
}

/// One transmissibility of an [`FrfPoint`]: its name (the CSV column's), its unit, and
/// how to read it from a point.
#[derive(Debug, Clone, Copy)]
pub struct Transmissibility {
    /// Name, e.g. `sprung_acceleration`.
    pub name: &'static str,
    /// Unit, e.g. `(m/s^2)/m`; `-` for a ratio.
    pub unit: &'static str,
    /// Its value at a point; `None` where it was not computed (the weighted acceleration
    /// unless [`FrfOptions::weighted`]).
    pub value: fn(&FrfPoint) -> Option<f64>,
}

/// Every transmissibility of an [`FrfPoint`], in the order of the CSV columns.
pub static TRANSMISSIBILITIES: [Transmissibility; 5] = [
    Transmissibility {
        name: "sprung_displacement",
        unit: "-",
        value: |p| Some(p.sprung_displacement),
    },
    Transmissibility {
        name: "sprung_acceleration",
        unit: "(m/s^2)/m",
        value: |p| Some(p.sprung_acceleration),
    },
    Transmissibility {
        name: "weighted_acceleration",
        unit: "(m/s^2)/m",
        value: |p| p.weighted_acceleration,
    },
    Transmissibility {
        name: "suspension_travel",
        unit: "-",
        value: |p| Some(p.suspension_travel),
    },
    Transmissibility {
        name: "tyre_force",
        unit: "N/m",
        value: |p| Some(p.tyre_force),
    },
];

impl Transmissibility {
    /// Its value at `p`, NaN where it was not computed.
    pub fn at(&self, p: &FrfPoint) -> f64 {
        (self.value)(p).unwrap_or(f64::NAN)
    }

    /// Whether it was computed for `points` (at any of them).
    pub fn is_in(&self, points: &[FrfPoint]) -> bool {
        points.iter().any(|p| (self.value)(p).is_some())
    }
}

/// The transmissibilities computed for `points`, in the order of
/// [`TRANSMISSIBILITIES`].
pub fn computed(points: &[FrfPoint]) -> Vec<&'static Transmissibility> {
    TRANSMISSIBILITIES
        .iter()
        .filter(|c| c.is_in(points))
        .collect()
}

/// Write `points` as CSV: `frequency [Hz]`, `sprung_phase [deg]`, then each
/// transmissibility computed for them ([`computed`]) as `name [unit]`; one row per
/// frequency.
pub fn write_csv(points: &[FrfPoint], w: &mut impl std::io::Write) -> std::io::Result<()> {
    let cols = computed(points);
    write!(w, "frequency [Hz],sprung_phase [deg]")?;
    for c in &cols {
        write!(w, ",{} [{}]", c.name, c.unit)?;
    }
    writeln!(w)?;
    for p in points {
        write!(w, "{},{}", p.frequency, p.sprung_phase_deg)?;
        for c in &cols {
            write!(w, ",{}", c.at(p))?;
        }
        writeln!(w)?;
    }
    Ok(())
}

//! Simulation results as data: named signals with units on a time grid.

use crate::model::Model;
use crate::solver::SolverStats;
use crate::strut::ElementsSummary;
use serde::Serialize;

macro_rules! signals {
    ($($variant:ident => $name:literal, $symbol:literal, $unit:literal, $desc:literal;)*) => {
        /// A named signal of a [`Response`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
        #[serde(rename_all = "snake_case")]
        pub enum Signal {
            $(#[doc = $desc] $variant,)*
        }

        impl Signal {
            /// Every signal, in column order.
            pub const ALL: &'static [Signal] = &[$(Signal::$variant,)*];
            /// Number of signals.
            pub const COUNT: usize = Self::ALL.len();

            /// Column name, e.g. `sprung_displacement`.
            pub fn name(self) -> &'static str {
                match self { $(Signal::$variant => $name,)* }
            }
            /// Conventional symbol, e.g. `x1`.
            pub fn symbol(self) -> &'static str {
                match self { $(Signal::$variant => $symbol,)* }
            }
            /// SI unit.
            pub fn unit(self) -> &'static str {
                match self { $(Signal::$variant => $unit,)* }
            }
            /// One-line description with sign convention.
            pub fn description(self) -> &'static str {
                match self { $(Signal::$variant => $desc,)* }
            }
            /// Look a signal up by its name or symbol.
            pub fn from_name(s: &str) -> Option<Signal> {
                Self::ALL.iter().copied().find(|g| g.name() == s || g.symbol() == s)
            }
        }
    };
}

signals! {
    Road => "road", "r", "m", "road elevation under the tyre";
    SprungDisplacement => "sprung_displacement", "x1", "m", "sprung-mass displacement from static equilibrium, up positive";
    SprungVelocity => "sprung_velocity", "v1", "m/s", "sprung-mass velocity";
    SprungAcceleration => "sprung_acceleration", "a1", "m/s^2", "sprung-mass acceleration, from the equations of motion";
    UnsprungDisplacement => "unsprung_displacement", "x2", "m", "unsprung-mass displacement from static equilibrium, up positive";
    UnsprungVelocity => "unsprung_velocity", "v2", "m/s", "unsprung-mass velocity";
    UnsprungAcceleration => "unsprung_acceleration", "a2", "m/s^2", "unsprung-mass acceleration, from the equations of motion";
    SuspensionTravel => "suspension_travel", "x1-x2", "m", "suspension deflection x1 - x2, extension positive";
    TyreDeflection => "tyre_deflection", "x2-r", "m", "tyre deflection x2 - r, extension positive";
    SuspensionForce => "suspension_force", "Fs", "N", "spring plus damper force, positive when it pulls the masses together";
    TyreForce => "tyre_force", "Ft", "N", "dynamic tyre force from the static load, positive when the wheel load falls";
    TyreLoad => "tyre_load", "Fz", "N", "total load of the tyre on the road, static wheel load minus Ft (negative: the tyre would pull; 0: the wheel is off the road)";
}

impl Signal {
    /// Column header with unit, e.g. `sprung_displacement [m]`.
    pub fn header(self) -> String {
        format!("{} [{}]", self.name(), self.unit())
    }
}

/// A simulated response: every [`Signal`] on a common time grid, with how it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Output times, s.
    pub time: Vec<f64>,
    signals: Vec<Vec<f64>>,
    /// Model simulated.
    pub model: Model,
    /// Road, described.
    pub road: String,
    /// Solver, described.
    pub solver: String,
    /// Work the solver did.
    pub stats: SolverStats,
    /// Where the wheel left or met the road, s, ascending, as the solver located them
    /// (a unilateral tyre's contact changes); `None` when the run located none (a
    /// bilateral tyre, or a response assembled from samples alone).
    pub contact_changes: Option<Vec<f64>>,
    /// The strut's elements and what they did, for a run with real elements (see
    /// [`crate::strut`]); `None` for the polynomial laws.
    pub elements: Option<ElementsSummary>,
}

/// Peak, extremes and r.m.s. of one signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SignalSummary {
    /// Which signal.
    pub signal: Signal,
    /// Its unit.
    pub unit: &'static str,
    /// Largest |value|.
    pub peak: f64,
    /// Time of the peak, s (the first, if repeated).
    pub peak_time: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Root mean square over the output samples.
    pub rms: f64,
}

impl Response {
    /// Assemble a response from a time grid and one column per signal, in
    /// [`Signal::ALL`] order. Columns must all be as long as `time`.
    pub fn new(
        time: Vec<f64>,
        signals: Vec<Vec<f64>>,
        model: Model,
        road: String,
        solver: String,
        stats: SolverStats,
    ) -> Self {
        debug_assert_eq!(signals.len(), Signal::COUNT);
        debug_assert!(signals.iter().all(|s| s.len() == time.len()));
        Self {
            time,
            signals,
            model,
            road,
            solver,
            stats,
            contact_changes: None,
            elements: None,
        }
    }

    /// This response with the contact changes its solver located
    /// ([`Response::contact_changes`]).
    pub fn with_contact_changes(mut self, times: Vec<f64>) -> Self {
        self.contact_changes = Some(times);
        self
    }

    /// The samples of one signal.
    pub fn get(&self, s: Signal) -> &[f64] {
        &self.signals[s as usize]
    }

    /// Number of output samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// `true` when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Output interval, s (0 for a single sample).
    pub fn sample_interval(&self) -> f64 {
        if self.time.len() > 1 {
            self.time[1] - self.time[0]
        } else {
            0.0
        }
    }

    /// Summary of one signal.
    pub fn summary(&self, s: Signal) -> SignalSummary {
        summarise(s, &self.time, self.get(s))
    }

    /// Summaries of every signal.
    pub fn summaries(&self) -> Vec<SignalSummary> {
        Signal::ALL.iter().map(|&s| self.summary(s)).collect()
    }
}

/// Peak |x| with its time, min, max and r.m.s. of samples `x` at times `t`.
pub fn summarise(signal: Signal, t: &[f64], x: &[f64]) -> SignalSummary {
    let mut peak = 0.0;
    let mut peak_time = t.first().copied().unwrap_or(0.0);
    let mut min = f64::INFINITY;
    let mut max = f64::NEG_INFINITY;
    let mut sq = 0.0;
    for (&ti, &xi) in t.iter().zip(x) {
        if xi.abs() > peak {
            peak = xi.abs();
            peak_time = ti;
        }
        min = min.min(xi);
        max = max.max(xi);
        sq += xi * xi;
    }
    let rms = if x.is_empty() {
        0.0
    } else if sq.is_finite() {
        (sq / x.len() as f64).sqrt()
    } else {
        // The squares of values beyond 1e154 overflow: the same mean scaled by the peak,
        // finite whenever the samples are.
        let scaled: f64 = x.iter().map(|v| (v / peak) * (v / peak)).sum();
        peak * (scaled / x.len() as f64).sqrt()
    };
    SignalSummary {
        signal,
        unit: signal.unit(),
        peak,
        peak_time,
        min,
        max,
        rms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_a_sampled_sine() {
        // Whole periods of sin: r.m.s. 1/sqrt(2), peak 1 at a quarter period.
        let n = 4000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| (2.0 * std::f64::consts::PI * 2.0 * t).sin())
            .collect();
        let s = summarise(Signal::Road, &t, &x);
        assert!((s.rms - 0.5f64.sqrt()).abs() < 1e-12);
        assert!((s.peak - 1.0).abs() < 1e-12);
        assert!((s.peak_time - 0.125).abs() < 1e-12);
        assert!((s.min + 1.0).abs() < 1e-12 && (s.max - 1.0).abs() < 1e-12);
    }

    #[test]
    fn names_are_unique_and_found() {
        for &s in Signal::ALL {
            assert_eq!(Signal::from_name(s.name()), Some(s));
            assert_eq!(
                Signal::ALL.iter().filter(|g| g.name() == s.name()).count(),
                1
            );
        }
    }
}

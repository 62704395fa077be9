//! Independent evidence for a study's numbers: the exact peaks of linear cases, and how
//! the fixed-step peaks move as the step is refined.

use super::{Study, STUDY_SIGNALS};
use nalgebra::{Complex, Vector2};
use qcar::error::{invalid, Error};
use qcar::linear::{exact_sine, exact_step, StateSpace};
use qcar::model::{ModelKind, QuarterCar, TyreContact};
use qcar::road::BuiltRoad;
use qcar::simulation::{Method, Simulation};
use qcar::solver::Rk4;
use serde::Serialize;

/// The exact peaks of [`STUDY_SIGNALS`] of a linear simulation over a sine or step road,
/// sampled on its output grid (closed forms of [`qcar::linear`]); the sprung
/// acceleration comes from the equations of motion. `None` for a non-linear model, a
/// unilateral tyre, a road other than sine or step, or a
/// sine at an undamped eigenfrequency.
pub fn exact_peaks(sim: &Simulation) -> Option<[f64; 4]> {
    // The closed forms hold for the linear car whose tyre can pull (bilateral).
    if sim.model.kind != ModelKind::Linear || sim.model.tyre != TyreContact::Bilateral {
        return None;
    }
    let car = sim.model.car;
    let grid = sim.grid();
    let mut peaks = [0.0f64; 4];
    for i in 0..grid.len() {
        let t = grid.time(i);
        let y = match &sim.road {
            BuiltRoad::Sine(s) => exact_sine(&car, s.amplitude, s.omega, t)?,
            BuiltRoad::Step(s) => exact_step(&car, s.height, s.time, t),
            _ => return None, // no closed form for the other roads
        };
        let a1 = -(car.k1 * (y[0] - y[2]) + car.c1 * (y[1] - y[3])) / car.ms;
        // STUDY_SIGNALS order: x1, x2, v1, a1.
        for (p, v) in peaks.iter_mut().zip([y[0], y[2], y[1], a1]) {
            *p = p.max(v.abs());
        }
    }
    Some(peaks)
}

/// Amplitudes of [`STUDY_SIGNALS`] in the steady state of a linear simulation over a sine
/// road (its frequency response times the road amplitude), the level its peaks settle
/// to once the starting transient has died out. `None` unless linear over a sine.
pub fn steady_sine_amplitudes(sim: &Simulation) -> Option<[f64; 4]> {
    let BuiltRoad::Sine(s) = &sim.road else {
        return None;
    };
    if sim.model.kind != ModelKind::Linear || sim.model.tyre != TyreContact::Bilateral {
        return None;
    }
    let a = s.amplitude;
    // r = A sin wt = Re(-iA e^{iwt}), r' = Re(A w e^{iwt}).
    let u = Vector2::new(Complex::new(0.0, -a), Complex::new(a * s.omega, 0.0));
    let y = StateSpace::of(&sim.model.car).harmonic(s.omega, u)?;
    let a1 =
        -(sim.model.car.k1 * (y[0] - y[2]) + sim.model.car.c1 * (y[1] - y[3])) / sim.model.car.ms;
    Some([y[0].norm(), y[2].norm(), y[1].norm(), a1.norm()])
}

/// Undamped natural frequencies of the linear car, rad/s: the body (sprung-mass) mode
/// and the wheel-hop mode, the roots of
/// `w^4 - (k1/ms + (k1 + kt1)/mus) w^2 + k1 kt1 / (ms mus) = 0`.
pub fn natural_frequencies(car: &QuarterCar) -> [f64; 2] {
    let b = car.k1 / car.ms + (car.k1 + car.kt1) / car.mus;
    let c = car.k1 * car.kt1 / (car.ms * car.mus);
    let disc = (b * b - 4.0 * c).max(0.0).sqrt();
    // The smaller root from c / larger, which avoids cancellation.
    let hi = 0.5 * (b + disc);
    [(c / hi).sqrt(), hi.sqrt()]
}

/// The road frequency the reference study's stated speed and wavelength give, rad/s:
/// 9.5 km/h over 2 m, `w = 2 pi v / lambda` = 8.29 rad/s (its runs use 30 rad/s).
pub const STATED_OMEGA: f64 = 2.0 * std::f64::consts::PI * (9.5 / 3.6) / 2.0;

/// Peaks of one case with the method under study at a smaller step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Refinement {
    /// RK4 step, s.
    pub step: f64,
    /// Peaks of [`STUDY_SIGNALS`], in that order.
    pub peaks: Vec<f64>,
}

impl Study {
    /// Peaks of [`STUDY_SIGNALS`] of case `case` rerun, with the reference method, over
    /// its sine road at angular frequency `omega` instead (same amplitude). `None` when
    /// the case's road is not a sine or `case` is out of range.
    pub fn peaks_at_omega(&self, case: usize, omega: f64) -> Option<Result<Vec<f64>, Error>> {
        let c = self.cases.get(case)?;
        let BuiltRoad::Sine(s) = &c.reference.road else {
            return None;
        };
        if !(omega.is_finite() && omega > 0.0) {
            return Some(Err(invalid("omega", omega, "a finite number > 0")));
        }
        let road = qcar::road::Sine { omega, ..*s };
        let sim = Simulation {
            road: BuiltRoad::Sine(road),
            road_description: format!("sine, A = {} m, w = {omega:.4} rad/s", s.amplitude),
            ..c.reference.clone()
        };
        Some(
            sim.run()
                .map(|r| STUDY_SIGNALS.iter().map(|&s| r.summary(s).peak).collect()),
        )
    }

    /// Rerun case `case` with RK4 at `halvings` successively halved steps (h/2, h/4,
    /// ...) on the same output grid, to show whether its fixed-step peaks have
    /// converged. An error if the method under study is not RK4 or `case` is out of range.
    pub fn refine(&self, case: usize, halvings: usize) -> Result<Vec<Refinement>, Error> {
        let c = self
            .cases
            .get(case)
            .ok_or_else(|| invalid("case", case, format!("below {}", self.cases.len())))?;
        let Method::Rk4(rk4) = c.fixed.method else {
            return Err(invalid(
                "solver.method",
                "dopri5",
                "rk4 (only a fixed step can be refined)",
            ));
        };
        (1..=halvings)
            .map(|k| {
                let step = rk4.step / f64::from(1u32 << k.min(20));
                let sim = Simulation {
                    method: Method::Rk4(Rk4 { step, ..rk4 }),
                    ..c.fixed.clone()
                };
                let r = sim.run()?;
                Ok(Refinement {
                    step,
                    peaks: STUDY_SIGNALS.iter().map(|&s| r.summary(s).peak).collect(),
                })
            })
            .collect()
    }
}

//! Independent evidence for a study's numbers: the exact peaks of linear cases, and how
//! the fixed-step peaks move as the step is refined.

use super::{Study, STUDY_SIGNALS};
use crate::error::{invalid, Error};
use crate::linear::{exact_sine, exact_step};
use crate::model::ModelKind;
use crate::road::BuiltRoad;
use crate::simulation::{Method, Simulation};
use crate::solver::Rk4;
use serde::Serialize;

/// The exact peaks of [`STUDY_SIGNALS`] of a linear simulation over a sine or step road,
/// sampled on its output grid (closed forms of [`crate::linear`]); the sprung
/// acceleration comes from the equations of motion. `None` for a non-linear model, or a
/// sine at an undamped eigenfrequency.
pub fn exact_peaks(sim: &Simulation) -> Option<[f64; 4]> {
    if sim.model.kind != ModelKind::Linear {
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
        };
        let a1 = -(car.k1 * (y[0] - y[2]) + car.c1 * (y[1] - y[3])) / car.ms;
        // STUDY_SIGNALS order: x1, x2, v1, a1.
        for (p, v) in peaks.iter_mut().zip([y[0], y[2], y[1], a1]) {
            *p = p.max(v.abs());
        }
    }
    Some(peaks)
}

/// Peaks of one case with the method under study at a smaller step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Refinement {
    /// RK4 step, s.
    pub step: f64,
    /// Peaks of [`STUDY_SIGNALS`], in that order.
    pub peaks: Vec<f64>,
}

impl Study {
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

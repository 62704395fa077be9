//! The quarter car driven by a road, as an initial-value problem for the solvers.

use crate::model::ForceLaw;
use crate::road::Road;
use crate::solver::OdeProblem;

/// Index of each state component.
pub mod state {
    /// Sprung-mass displacement x1, m.
    pub const X1: usize = 0;
    /// Sprung-mass velocity v1, m/s.
    pub const V1: usize = 1;
    /// Unsprung-mass displacement x2, m.
    pub const X2: usize = 2;
    /// Unsprung-mass velocity v2, m/s.
    pub const V2: usize = 3;
}

/// A state `[x1, v1, x2, v2]`, from static equilibrium.
pub type State = [f64; 4];

/// Largest |displacement| (m) or |velocity| (m/s) accepted before a run is declared
/// diverged: far beyond anything a suspension can do.
pub const ABSURD_STATE: f64 = 1.0e3;

/// Every quantity of the quarter car at one instant, computed from its equations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Road elevation r, m.
    pub road: f64,
    /// Road rate r', m/s.
    pub road_rate: f64,
    /// Suspension force Fk + Fc, N.
    pub suspension_force: f64,
    /// Dynamic tyre force Ft, N.
    pub tyre_force: f64,
    /// Sprung acceleration a1, m/s^2.
    pub a1: f64,
    /// Unsprung acceleration a2, m/s^2.
    pub a2: f64,
}

/// A quarter car with force law `F` driven by road `R`.
#[derive(Debug, Clone, Copy)]
pub struct QuarterCarProblem<'r, F: ForceLaw, R: Road> {
    inv_ms: f64,
    inv_mus: f64,
    forces: F,
    road: &'r R,
}

impl<'r, F: ForceLaw, R: Road> QuarterCarProblem<'r, F, R> {
    /// The problem for masses `ms`, `mus` (kg), force law `forces` and `road`.
    pub fn new(ms: f64, mus: f64, forces: F, road: &'r R) -> Self {
        Self {
            inv_ms: 1.0 / ms,
            inv_mus: 1.0 / mus,
            forces,
            road,
        }
    }

    /// The force law.
    pub fn forces(&self) -> &F {
        &self.forces
    }

    /// The road.
    pub fn road(&self) -> &'r R {
        self.road
    }

    /// Road elevation and rate at `t`; the rate is evaluated only when the force law
    /// uses it (decided at compile time, see [`ForceLaw::USES_ROAD_RATE`]).
    #[inline(always)]
    pub fn road_at(&self, t: f64) -> RoadInput {
        if F::USES_ROAD_RATE {
            let (elevation, rate) = self.road.sample(t);
            RoadInput { elevation, rate }
        } else {
            RoadInput {
                elevation: self.road.elevation(t),
                rate: 0.0,
            }
        }
    }

    /// [`QuarterCarProblem::road_at`] at two times, through the road's paired evaluation.
    #[inline(always)]
    pub fn road_at2(&self, t: [f64; 2]) -> [RoadInput; 2] {
        if F::USES_ROAD_RATE {
            let [(e0, r0), (e1, r1)] = self.road.sample2(t);
            [
                RoadInput {
                    elevation: e0,
                    rate: r0,
                },
                RoadInput {
                    elevation: e1,
                    rate: r1,
                },
            ]
        } else {
            let [e0, e1] = self.road.elevation2(t);
            [
                RoadInput {
                    elevation: e0,
                    rate: 0.0,
                },
                RoadInput {
                    elevation: e1,
                    rate: 0.0,
                },
            ]
        }
    }

    /// Road, forces and accelerations at time `t` in state `y`.
    #[inline(always)]
    pub fn point(&self, t: f64, y: &State) -> Point {
        let road = self.road.elevation(t);
        let road_rate = self.road.rate(t);
        self.point_with(
            &RoadInput {
                elevation: road,
                rate: road_rate,
            },
            y,
        )
    }

    /// Forces and accelerations in state `y` over road input `u`: `a1 = -Fs / ms`,
    /// `a2 = (Fs - Ft) / mus` with `Fs = Fk + Fc`.
    #[inline(always)]
    pub fn point_with(&self, u: &RoadInput, y: &State) -> Point {
        let [x1, v1, x2, v2] = *y;
        let (road, road_rate) = (u.elevation, u.rate);
        let (spring, damper) = self.forces.suspension_parts(x1 - x2, v1 - v2);
        let ft = self.forces.tyre(x2 - road, v2 - road_rate);
        let fs = spring + damper;
        Point {
            road,
            road_rate,
            suspension_force: fs,
            tyre_force: ft,
            a1: -fs * self.inv_ms,
            // Summed so that the damper force, the last to be known in a solver's stage
            // (it depends on the velocities the previous stage just produced), enters
            // once, at the end.
            a2: (damper + (spring - ft)) * self.inv_mus,
        }
    }
}

/// The road under the tyre at one instant: the problem's input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadInput {
    /// Elevation r, m.
    pub elevation: f64,
    /// Rate r', m/s (0 when the force law does not use it).
    pub rate: f64,
}

impl<F: ForceLaw, R: Road> OdeProblem<4> for QuarterCarProblem<'_, F, R> {
    type Input = RoadInput;

    #[inline(always)]
    fn input(&self, t: f64) -> RoadInput {
        self.road_at(t)
    }

    #[inline(always)]
    fn input2(&self, t: [f64; 2]) -> [RoadInput; 2] {
        self.road_at2(t)
    }

    #[inline(always)]
    fn rhs_with(&self, _t: f64, u: &RoadInput, y: &State) -> State {
        let p = self.point_with(u, y);
        [y[1], p.a1, y[3], p.a2]
    }

    fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.road.discontinuities(t0, t1)
    }

    fn state_bound(&self) -> f64 {
        ABSURD_STATE
    }

    const HAS_EVENTS: bool = F::CAN_LEAVE_ROAD || F::HAS_KINKS;

    const AFFINE: bool = F::LINEAR && !F::CAN_LEAVE_ROAD && !F::HAS_KINKS;

    /// The tyre's contact margin (total load of the unclamped law, N), times the
    /// suspension's kink margin when its law has kinks: the product changes sign where
    /// either does.
    #[inline(always)]
    fn switch(&self, _t: f64, u: &RoadInput, y: &State) -> f64 {
        if F::HAS_KINKS {
            let kinks = self.forces.kink_margin(y[0] - y[2], y[1] - y[3]);
            if F::CAN_LEAVE_ROAD {
                self.forces
                    .contact_margin(y[2] - u.elevation, y[3] - u.rate)
                    * kinks
            } else {
                kinks
            }
        } else {
            self.forces
                .contact_margin(y[2] - u.elevation, y[3] - u.rate)
        }
    }
}

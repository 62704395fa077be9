//! The exact discrete-time propagator of the linear quarter car.
//!
//! Over one interval of length `h` with the road linear in between (first-order hold),
//! the linear model `y' = A y + b_r r + b_v r'` is solved exactly by
//!
//! ```text
//! y(t + h) = Phi y(t) + g0 r(t) + g1 r(t + h)
//! ```
//!
//! where `r` between the samples is the chord, so `r'` is its slope `(r(t+h) - r(t))/h`.
//! `Phi`, `g0` and `g1` come from one matrix exponential of the system augmented with the
//! road and its slope as states (`r' = s`, `s' = 0`):
//!
//! ```text
//!     | A  b_r  b_v |                   | Phi  G_r  G_s |
//! M = | 0   0    1  |,   exp(M h)  =    |  0    1    h  |
//!     | 0   0    0  |                   |  0    0    1  |
//! ```
//!
//! and `y(t+h) = Phi y + G_r r(t) + G_s s` with `s = (r(t+h) - r(t))/h`, that is
//! `g0 = G_r - G_s / h`, `g1 = G_s / h`. The result is exact (to rounding) at the samples
//! whenever the road is linear between them, including jumps placed on sample times
//! (the interval then sees the value after the jump at its start and the left limit at
//! its end); for a smooth road it converges at second order in `h`.

use crate::linear::StateSpace;
use crate::model::QuarterCar;
use crate::problem::{State, ABSURD_STATE};
use crate::road::Road;
use crate::solver::{OutputGrid, SolveError, SolverStats, Trajectory};
use nalgebra::{Matrix4, SMatrix, Vector4};

/// The propagator over one interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Propagator {
    /// Interval, s.
    pub h: f64,
    /// State transition `e^{A h}`.
    pub phi: Matrix4<f64>,
    /// Weight of the road at the interval's start.
    pub g0: Vector4<f64>,
    /// Weight of the road at the interval's end (left limit).
    pub g1: Vector4<f64>,
}

impl Propagator {
    /// The propagator of the linear part of `car` over `h > 0`.
    pub fn new(car: &QuarterCar, h: f64) -> Self {
        let ss = StateSpace::of(car);
        let mut m = SMatrix::<f64, 6, 6>::zeros();
        m.fixed_view_mut::<4, 4>(0, 0).copy_from(&ss.a);
        m.fixed_view_mut::<4, 2>(0, 4).copy_from(&ss.b);
        m[(4, 5)] = 1.0;
        let e = (m * h).exp();
        let phi: Matrix4<f64> = e.fixed_view::<4, 4>(0, 0).into();
        let gr: Vector4<f64> = e.fixed_view::<4, 1>(0, 4).into();
        let gs: Vector4<f64> = e.fixed_view::<4, 1>(0, 5).into();
        Self {
            h,
            phi,
            g0: gr - gs / h,
            g1: gs / h,
        }
    }

    /// One interval from state `y` with road `r0` at its start and `r1` at its end.
    #[inline]
    ///
    /// The sums are spelled out in a fixed order, which the batch engine repeats lane by
    /// lane, so both give the same bits.
    pub fn apply(&self, y: &State, r0: f64, r1: f64) -> State {
        let p = &self.phi;
        std::array::from_fn(|i| {
            p[(i, 0)] * y[0]
                + p[(i, 1)] * y[1]
                + p[(i, 2)] * y[2]
                + p[(i, 3)] * y[3]
                + self.g0[i] * r0
                + self.g1[i] * r1
        })
    }
}

/// The exact propagator as a solver choice for the linear model: a fixed sample step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exact {
    /// Sample interval of the road, s.
    pub step: f64,
}

impl Default for Exact {
    /// 0.005 s, the RK4 default.
    fn default() -> Self {
        Self { step: 0.005 }
    }
}

impl Exact {
    /// Propagate the linear part of `car` over `road` from rest, recording the state at
    /// every time of `grid` (whose spacing must be a whole multiple of the step). A road
    /// discontinuity strictly between two samples splits that interval there, so a
    /// piecewise-linear road with breaks anywhere is followed exactly.
    pub fn solve<R: Road>(
        &self,
        car: &QuarterCar,
        road: &R,
        grid: &OutputGrid,
    ) -> Result<Trajectory<4>, SolveError> {
        let (t0, t_end) = (grid.start(), grid.end());
        let steps = OutputGrid::new(t0, t_end, self.step);
        let per_output = if grid.len() > 1 {
            (grid.step() / self.step).round().max(1.0) as usize
        } else {
            1
        };
        let n = steps.len() - 1;
        let main = Propagator::new(car, self.step);
        let tol = 1e-12 * t_end.abs().max(1.0);
        let mut jumps = road.discontinuities(t0, t_end).into_iter().peekable();
        let mut y: State = [0.0; 4];
        let mut t_out = Vec::with_capacity(grid.len());
        let mut y_out = Vec::with_capacity(grid.len());
        t_out.push(t0);
        y_out.push(y);
        let mut splits = 0;
        for k in 0..n {
            let (t_a, t_b) = (steps.time(k), steps.time(k + 1));
            let mut t = t_a;
            while let Some(&d) = jumps.peek() {
                if d >= t_b - tol {
                    break;
                }
                jumps.next();
                if d > t + tol {
                    let p = Propagator::new(car, d - t);
                    y = p.apply(&y, road.elevation(t), road.elevation(d.next_down()));
                    t = d;
                    splits += 1;
                }
            }
            let h = t_b - t;
            // The road at the interval's end: its left limit when it jumps right there.
            let r1 = if jumps.peek().is_some_and(|&d| (d - t_b).abs() <= tol) {
                road.elevation(t_b.next_down())
            } else {
                road.elevation(t_b)
            };
            y = if t == t_a && (h - self.step).abs() <= 1e-12 * self.step {
                main.apply(&y, road.elevation(t), r1)
            } else {
                Propagator::new(car, h).apply(&y, road.elevation(t), r1)
            };
            if !y.iter().all(|v| v.abs() <= ABSURD_STATE) {
                return Err(SolveError::Diverged {
                    t: t_b,
                    state: y.to_vec(),
                });
            }
            if (k + 1) % per_output == 0 || k + 1 == n {
                t_out.push(t_b);
                y_out.push(y);
            }
        }
        Ok(Trajectory {
            t: t_out,
            y: y_out,
            stats: SolverStats {
                steps: n + splits,
                rejected: 0,
                rhs_evals: 0,
            },
        })
    }
}

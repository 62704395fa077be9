//! A validated simulation: model + road + solver + horizon, and running it.

use crate::error::{invalid, Error};
use crate::model::{ForceLaw, ForcesVisitor, Model, ModelKind};
use crate::problem::{QuarterCarProblem, State};
use crate::propagator::Exact;
use crate::response::{Response, Signal};
use crate::road::{BuiltRoad, Road, RoadVisitor};
use crate::solver::{Dopri5, OutputGrid, Rk4, SolveError, Trajectory};

/// A solver choice with its options.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Method {
    /// Fixed-step classical Runge-Kutta.
    Rk4(Rk4),
    /// Adaptive Dormand-Prince 5(4).
    Dopri5(Dopri5),
    /// The exact discrete-time propagator of the linear model (first-order hold of the
    /// road between samples); see [`crate::propagator`]. Linear model only.
    Exact(Exact),
}

impl Default for Method {
    /// The study's method: RK4 at 0.005 s.
    fn default() -> Self {
        Self::Rk4(Rk4::default())
    }
}

impl Method {
    /// The fixed step of RK4 or the exact propagator, s; `None` for an adaptive method.
    pub fn fixed_step(&self) -> Option<f64> {
        match self {
            Self::Rk4(m) => Some(m.step),
            Self::Exact(m) => Some(m.step),
            Self::Dopri5(_) => None,
        }
    }

    /// One line for tables and reports.
    pub fn describe(&self) -> String {
        match self {
            Self::Rk4(m) => format!("RK4, h = {} s", m.step),
            Self::Dopri5(m) => format!("DOPRI5, rtol = {:e}, atol = {:e}", m.rtol, m.atol),
            Self::Exact(m) => format!(
                "exact (matrix exponential, first-order hold), h = {} s",
                m.step
            ),
        }
    }
}

/// Everything needed to simulate one quarter car over one road, already validated (see
/// [`crate::scenario::Scenario::to_simulation`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Model and parameters.
    pub model: Model,
    /// The road.
    pub road: BuiltRoad,
    /// The road, described for people.
    pub road_description: String,
    /// Solver and options.
    pub method: Method,
    /// Simulated time from t = 0, s.
    pub duration: f64,
    /// Interval between output samples, s.
    pub output_step: f64,
}

impl Simulation {
    /// Cap on output samples: a guard against a mistyped step filling memory.
    pub const MAX_SAMPLES: usize = 2_000_000;

    /// The output grid.
    pub fn grid(&self) -> OutputGrid {
        OutputGrid::new(0.0, self.duration, self.output_step)
    }

    /// Run and return every signal on the output grid.
    pub fn run(&self) -> Result<Response, Error> {
        self.with_problem(RunResponse)
    }

    /// Run and return only the states `[x1, v1, x2, v2]` on the output grid.
    pub fn run_states(&self) -> Result<Trajectory<4>, Error> {
        self.with_problem(RunStates)
    }

    /// Calls `v` with this simulation's problem built from concrete force-law and road
    /// types, so that `v`'s code is compiled once per combination with no dispatch inside.
    pub fn with_problem<V: ProblemVisitor>(&self, v: V) -> V::Output {
        self.model.with_forces(Forces { sim: self, v })
    }

    /// Integrate `problem` with this simulation's method over its grid.
    pub fn solve<F: ForceLaw, R: Road>(
        &self,
        problem: &QuarterCarProblem<'_, F, R>,
    ) -> Result<Trajectory<4>, Error> {
        let grid = self.grid();
        if grid.len() > Self::MAX_SAMPLES {
            return Err(crate::error::invalid(
                "output_step",
                self.output_step,
                format!(
                    "an interval giving at most {} output samples over {} s",
                    Self::MAX_SAMPLES,
                    self.duration
                ),
            ));
        }
        let y0: State = [0.0; 4];
        let result = match self.method {
            Method::Rk4(m) => with_events(grid.len(), |sink, on_event| {
                m.solve_with_events(problem, y0, &grid, sink, on_event)
            }),
            Method::Dopri5(m) => with_events(grid.len(), |sink, on_event| {
                m.solve_with_events(problem, y0, &grid, sink, on_event)
            }),
            Method::Exact(m) => {
                if self.model.kind != ModelKind::Linear {
                    return Err(invalid(
                        "solver.method",
                        "exact",
                        "rk4 or dopri5 for the non-linear model (exact is for the linear model only)",
                    ));
                }
                m.solve(&self.model.car, problem.road(), &grid)
            }
        };
        result.map_err(|e| match e {
            SolveError::Diverged { t, state } if state.len() == 4 => {
                road_at_fault(problem.road(), &grid, t).unwrap_or(Error::Diverged {
                    t,
                    state: [state[0], state[1], state[2], state[3]],
                    bound: crate::problem::ABSURD_STATE,
                })
            }
            other => Error::Solve(other),
        })
    }
}

/// The solution of `solve(sink, on_event)` over `samples` output times, with the events
/// the solver located.
fn with_events(
    samples: usize,
    solve: impl FnOnce(
        &mut dyn FnMut(f64, &State),
        &mut dyn FnMut(f64, &State),
    ) -> Result<crate::solver::SolverStats, SolveError>,
) -> Result<Trajectory<4>, SolveError> {
    // Reserve up front, but never more than a modest amount before the solver has
    // checked its step budget.
    let reserve = samples.min(1 << 20);
    let (mut t, mut y) = (Vec::with_capacity(reserve), Vec::with_capacity(reserve));
    let mut events = Vec::new();
    let stats = solve(
        &mut |ti, yi| {
            t.push(ti);
            y.push(*yi);
        },
        &mut |te, _| events.push(te),
    )?;
    Ok(Trajectory {
        t,
        y,
        stats,
        events,
    })
}

/// The road as the cause of a divergence at `t_end`: its elevation or rate, at an output
/// time up to `t_end` or at `t_end` itself, beyond the bound the car's state is held to
/// (the car would follow it there), or not finite. `None` when the road stayed within it,
/// so that the car itself diverged.
fn road_at_fault<R: Road>(road: &R, grid: &OutputGrid, t_end: f64) -> Option<Error> {
    let bound = crate::problem::ABSURD_STATE;
    (0..grid.len())
        .map(|i| grid.time(i))
        .take_while(|&t| t <= t_end)
        .chain([t_end])
        .find_map(|t| {
            let (r, rate) = road.sample(t);
            let within = r.abs() <= bound && rate.abs() <= bound;
            (!within).then(|| {
                invalid(
                    "road",
                    format!("elevation {r:e} m, rate {rate:e} m/s at t = {t} s"),
                    format!(
                        "a road within |elevation| <= {bound} m and |rate| <= {bound} m/s \
                         (the bound beyond which a run is declared diverged)"
                    ),
                )
            })
        })
}

/// Code to run with a simulation's concrete problem; see [`Simulation::with_problem`].
pub trait ProblemVisitor {
    /// What the visit returns.
    type Output;
    /// Run with `problem`, built from `sim`.
    fn visit<F: ForceLaw, R: Road>(
        self,
        sim: &Simulation,
        problem: &QuarterCarProblem<'_, F, R>,
    ) -> Self::Output;
}

struct RunResponse;

impl ProblemVisitor for RunResponse {
    type Output = Result<Response, Error>;
    fn visit<F: ForceLaw, R: Road>(
        self,
        sim: &Simulation,
        problem: &QuarterCarProblem<'_, F, R>,
    ) -> Self::Output {
        let traj = sim.solve(problem)?;
        assemble(sim, problem, traj)
    }
}

struct RunStates;

impl ProblemVisitor for RunStates {
    type Output = Result<Trajectory<4>, Error>;
    fn visit<F: ForceLaw, R: Road>(
        self,
        sim: &Simulation,
        problem: &QuarterCarProblem<'_, F, R>,
    ) -> Self::Output {
        sim.solve(problem)
    }
}

struct Forces<'a, V> {
    sim: &'a Simulation,
    v: V,
}

impl<V: ProblemVisitor> ForcesVisitor for Forces<'_, V> {
    type Output = V::Output;
    fn visit<F: ForceLaw>(self, forces: F) -> Self::Output {
        self.sim.road.with_road(Roads {
            sim: self.sim,
            v: self.v,
            forces,
        })
    }
}

struct Roads<'a, F, V> {
    sim: &'a Simulation,
    v: V,
    forces: F,
}

impl<F: ForceLaw, V: ProblemVisitor> RoadVisitor for Roads<'_, F, V> {
    type Output = V::Output;
    fn visit<R: Road>(self, road: &R) -> Self::Output {
        let car = &self.sim.model.car;
        let problem = QuarterCarProblem::new(car.ms, car.mus, self.forces, road);
        self.v.visit(self.sim, &problem)
    }
}

/// Every signal at every output point, from the model's equations. A non-finite value
/// (possible at a last output the solver never evaluated forces at) is a divergence.
fn assemble<F: ForceLaw, R: Road>(
    sim: &Simulation,
    problem: &QuarterCarProblem<'_, F, R>,
    traj: Trajectory<4>,
) -> Result<Response, Error> {
    let n = traj.t.len();
    let static_load = sim.model.car.static_wheel_load();
    let mut cols: Vec<Vec<f64>> = (0..Signal::COUNT).map(|_| Vec::with_capacity(n)).collect();
    for (&t, y) in traj.t.iter().zip(&traj.y) {
        let p = problem.point(t, y);
        let row: [f64; Signal::COUNT] = [
            p.road,
            y[0],
            y[1],
            p.a1,
            y[2],
            y[3],
            p.a2,
            y[0] - y[2],
            y[2] - p.road,
            p.suspension_force,
            p.tyre_force,
            static_load - p.tyre_force,
        ];
        if !row.iter().all(|v| v.is_finite()) {
            return Err(
                road_at_fault(problem.road(), &sim.grid(), t).unwrap_or(Error::Diverged {
                    t,
                    state: *y,
                    bound: crate::problem::ABSURD_STATE,
                }),
            );
        }
        for (c, v) in cols.iter_mut().zip(row) {
            c.push(v);
        }
    }
    let response = Response::new(
        traj.t,
        cols,
        sim.model,
        sim.road_description.clone(),
        sim.method.describe(),
        traj.stats,
    );
    Ok(if F::CAN_LEAVE_ROAD {
        response.with_contact_changes(traj.events)
    } else {
        response
    })
}

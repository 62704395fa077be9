//! A validated simulation: model + road + solver + horizon, and running it.

use crate::error::{invalid, Error};
use crate::model::{ForceLaw, ForcesVisitor, Model, ModelKind};
use crate::problem::{QuarterCarProblem, State};
use crate::propagator::Exact;
use crate::response::{Response, Signal};
use crate::road::{BuiltRoad, Road, RoadVisitor};
use crate::solver::{Dopri5, OutputGrid, Rk4, SolveError, Trajectory};
use crate::strut::{ElementsSummary, StopSummary, Strut};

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

    /// Integrate `problem` with this simulation's method over its grid. The
    /// trajectory's events are the tyre's contact changes.
    pub fn solve<F: ForceLaw, R: Road>(
        &self,
        problem: &QuarterCarProblem<'_, F, R>,
    ) -> Result<Trajectory<4>, Error> {
        self.solve_classified(problem).map(|(traj, _)| traj)
    }

    /// [`Simulation::solve`], also returning where the suspension law changed form
    /// (a stop engaging or leaving, a knee passed), for laws with
    /// [`ForceLaw::HAS_KINKS`]. Each located event is put down to the switching factor
    /// nearest zero there: the tyre's contact margin over the static load, or the law's
    /// dimensionless kink margin.
    pub fn solve_classified<F: ForceLaw, R: Road>(
        &self,
        problem: &QuarterCarProblem<'_, F, R>,
    ) -> Result<(Trajectory<4>, Vec<f64>), Error> {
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
            // RK4 steps through a strut's kinks without stopping: locating them would
            // only report them, at the cost of probing every step. Contact changes are
            // still located.
            Method::Rk4(m) if F::HAS_KINKS && !F::CAN_LEAVE_ROAD => {
                with_events(grid.len(), |sink, _| {
                    crate::solver::Solver::solve_with(
                        &m,
                        &crate::solver::WithoutEvents(problem),
                        y0,
                        &grid,
                        sink,
                    )
                })
            }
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
                if F::HAS_KINKS {
                    return Err(invalid(
                        "solver.method",
                        "exact",
                        "rk4 or dopri5 for a strut with real elements (exact is for the linear model only)",
                    ));
                }
                m.solve(&self.model.car, problem.road(), &grid)
                    .map(|traj| (traj, Vec::new()))
            }
        };
        let static_load = self.model.car.static_wheel_load();
        let is_contact = |t: f64, y: &State| -> bool {
            if !F::HAS_KINKS {
                return true;
            }
            if !F::CAN_LEAVE_ROAD {
                return false;
            }
            let u = problem.road_at(t);
            let f = problem.forces();
            let contact = f.contact_margin(y[2] - u.elevation, y[3] - u.rate) / static_load;
            contact.abs() <= f.kink_margin(y[0] - y[2], y[1] - y[3]).abs()
        };
        let result = result.map(|(mut traj, located)| {
            let mut kinks = Vec::new();
            for (t, y) in located {
                if is_contact(t, &y) {
                    traj.events.push(t);
                } else {
                    kinks.push(t);
                }
            }
            (traj, kinks)
        });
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

/// The solution of `solve(sink, on_event)` over `samples` output times (with no events),
/// and the events the solver located with the state at each.
fn with_events(
    samples: usize,
    solve: impl FnOnce(
        &mut dyn FnMut(f64, &State),
        &mut dyn FnMut(f64, &State),
    ) -> Result<crate::solver::SolverStats, SolveError>,
) -> Result<(Trajectory<4>, Vec<(f64, State)>), SolveError> {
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
        &mut |te, ye| events.push((te, *ye)),
    )?;
    Ok((
        Trajectory {
            t,
            y,
            stats,
            events: Vec::new(),
        },
        events,
    ))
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

/// The response and where the suspension law changed form.
struct RunClassified;

impl ProblemVisitor for RunClassified {
    type Output = Result<(Response, Vec<f64>), Error>;
    fn visit<F: ForceLaw, R: Road>(
        self,
        sim: &Simulation,
        problem: &QuarterCarProblem<'_, F, R>,
    ) -> Self::Output {
        let (traj, kinks) = sim.solve_classified(problem)?;
        Ok((assemble(sim, problem, traj)?, kinks))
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

/// A simulation whose suspension may be a strut of real elements (see [`crate::strut`]):
/// what [`crate::scenario::Scenario::to_setup`] builds, and what front ends run.
///
/// Without a strut it runs exactly as its [`Simulation`] (the polynomial laws, the same
/// code and numbers); with one, the strut replaces the model's spring and damper and the
/// simulation supplies the masses, the tyre, the road, the method and the horizon.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// Masses, tyre, road, method and horizon (and the polynomial laws, without a strut).
    pub simulation: Simulation,
    /// The strut, when the vehicle has real elements.
    pub strut: Option<Strut>,
}

impl Setup {
    /// Run and return every signal on the output grid; with a strut, the response's
    /// [`Response::elements`] says what each element did.
    pub fn run(&self) -> Result<Response, Error> {
        let Some(strut) = &self.strut else {
            return self.simulation.run();
        };
        let (mut response, law_changes) = self.with_problem(RunClassified)?;
        response.elements = Some(ElementsSummary {
            description: strut.describe(),
            statics: strut.statics().copied(),
            stops: strut.stops().map(|s| stop_summary(s, &response)).collect(),
            law_changes,
        });
        Ok(response)
    }

    /// Run and return only the states `[x1, v1, x2, v2]` on the output grid.
    pub fn run_states(&self) -> Result<Trajectory<4>, Error> {
        self.with_problem(RunStates)
    }

    /// [`Simulation::with_problem`], with the strut's force law when there is one.
    pub fn with_problem<V: ProblemVisitor>(&self, v: V) -> V::Output {
        let sim = &self.simulation;
        let Some(strut) = &self.strut else {
            return sim.with_problem(v);
        };
        fn tyre<D: crate::model::TyreDamping, V: ProblemVisitor>(
            sim: &Simulation,
            strut: &Strut,
            v: V,
        ) -> V::Output {
            let forces = strut.forces::<D>(&sim.model);
            let visitor = Forces { sim, v };
            match sim.model.tyre {
                crate::model::TyreContact::Unilateral => visitor.visit(
                    crate::model::Unilateral::new(forces, sim.model.car.static_wheel_load()),
                ),
                _ => visitor.visit(forces),
            }
        }
        if sim.model.car.ct == 0.0 {
            tyre::<crate::model::Undamped, V>(sim, strut, v)
        } else {
            tyre::<crate::model::Damped, V>(sim, strut, v)
        }
    }

    /// The model the linear analyses (modes, frequency responses) see: the strut
    /// linearised about the static position ([`Strut::linearised`]), or the simulation's
    /// own model linearised.
    pub fn linearised(&self) -> Model {
        let car = match &self.strut {
            Some(strut) => strut.linearised(&self.simulation.model.car),
            None => self.simulation.model.car.linearised(),
        };
        Model {
            car,
            ..Model::linear(car)
        }
    }
}

/// What stop `s` did over `r`: contact from the suspension travel and relative
/// velocity samples, through the stop's own law.
fn stop_summary(s: &crate::strut::Stop, r: &Response) -> StopSummary {
    let d = r.get(Signal::SuspensionTravel);
    let (v1, v2) = (
        r.get(Signal::SprungVelocity),
        r.get(Signal::UnsprungVelocity),
    );
    let mut out = StopSummary {
        side: s.side.name(),
        gap: s.gap,
        engagements: 0,
        contact_time: 0.0,
        peak_penetration: 0.0,
        peak_force: 0.0,
        peak_force_time: r.time.first().copied().unwrap_or(0.0),
    };
    let mut prev: Option<(f64, f64)> = None;
    for (i, &t) in r.time.iter().enumerate() {
        let (p, rate) = s.penetration(d[i], v1[i] - v2[i]);
        let force = s.push(p, rate);
        if force > out.peak_force {
            out.peak_force = force;
            out.peak_force_time = t;
        }
        out.peak_penetration = out.peak_penetration.max(p);
        match prev {
            None if p > 0.0 => out.engagements += 1,
            Some((tp, pp)) => {
                if pp <= 0.0 && p > 0.0 {
                    out.engagements += 1;
                }
                // Time with p > 0 on this interval, p linear between the samples.
                let dt = t - tp;
                out.contact_time += match (pp > 0.0, p > 0.0) {
                    (true, true) => dt,
                    (false, false) => 0.0,
                    (true, false) => dt * pp / (pp - p),
                    (false, true) => dt * p / (p - pp),
                };
            }
            None => {}
        }
        prev = Some((t, p));
    }
    out
}

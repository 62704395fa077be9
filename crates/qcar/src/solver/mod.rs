//! Generic ODE solvers.
//!
//! A solver sees only an [`OdeProblem`]: a right-hand side over a fixed-size state and the
//! times where that right-hand side jumps. It knows nothing of vehicles or roads.
//!
//! Methods implement [`Solver`]. Two are provided:
//! - [`Rk4`]: classical fourth-order Runge-Kutta with a fixed step;
//! - [`Dopri5`]: adaptive Dormand-Prince 5(4) with error control and dense output.
//!
//! Both integrate segment by segment between the problem's discontinuities: a step never
//! straddles a jump, and stages at the right end of a segment see the left limit of the
//! right-hand side. Output is written on a uniform [`OutputGrid`].

mod dopri5;
mod rk4;

pub use dopri5::Dopri5;
pub use rk4::{FoldedStep, Rk4, FOLD_TOLERANCE};

/// An initial-value problem `y' = f(t, u(t), y)` over a state of `N` components, driven
/// by an input `u(t)` (for a vehicle, the road under the tyre).
///
/// The input is split from the right-hand side so that a solver evaluates it once per
/// distinct stage time and reuses it across stages and steps: evaluating a road can cost
/// more than the rest of the right-hand side. Problems with no input use `()`.
pub trait OdeProblem<const N: usize> {
    /// The input at one instant.
    type Input: Copy;

    /// The input `u(t)`.
    ///
    /// Where `u` jumps in `t`, it must be right-continuous: at a discontinuity `t_d`, the
    /// value after the jump. Solvers evaluate just before `t_d` to get the left limit.
    fn input(&self, t: f64) -> Self::Input;

    /// The input at two times, e.g. a step's mid and end stages: by default
    /// [`OdeProblem::input`] twice; a problem may compute both together (with the same
    /// values).
    #[inline(always)]
    fn input2(&self, t: [f64; 2]) -> [Self::Input; 2] {
        [self.input(t[0]), self.input(t[1])]
    }

    /// The right-hand side `f(t, u, y)`, with `u = self.input(t)`.
    fn rhs_with(&self, t: f64, u: &Self::Input, y: &[f64; N]) -> [f64; N];

    /// The right-hand side at `t`, evaluating the input there.
    #[inline(always)]
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        self.rhs_with(t, &self.input(t), y)
    }

    /// The times in the open interval `(t0, t1)` where `u` (or `f`) is discontinuous in
    /// `t`, ascending. Solvers stop exactly on each of them.
    fn discontinuities(&self, _t0: f64, _t1: f64) -> Vec<f64> {
        Vec::new()
    }

    /// A bound on `|y_i|` past which the state is physically absurd and the solution is
    /// declared diverged. Non-finite states are always declared diverged.
    fn state_bound(&self) -> f64 {
        f64::MAX
    }

    /// Whether the right-hand side is affine in the state with a constant matrix:
    /// `f(t, u, y) = A y + f(t, u, 0)` for one `A` whatever `t` and `u`. Known at compile
    /// time; [`Rk4`] then folds its four stages into matrices once per run.
    const AFFINE: bool = false;

    /// Whether the problem has state events: a switching function [`OdeProblem::switch`]
    /// whose sign changes mark where the right-hand side changes form (a tyre leaving or
    /// meeting the road). Known at compile time, so solvers compile event handling only
    /// for problems that have events.
    const HAS_EVENTS: bool = false;

    /// The switching function `g(t, u, y)`; the right-hand side changes form where `g`
    /// changes sign and must stay continuous there. [`Dopri5`] locates the crossings on
    /// its dense output and restarts there; [`Rk4`] steps straight through them.
    #[inline(always)]
    fn switch(&self, _t: f64, _u: &Self::Input, _y: &[f64; N]) -> f64 {
        1.0
    }
}

/// `P` with its state events ignored: for a method that would only report them (RK4
/// steps through events without stopping), so that it does not pay for locating them.
#[derive(Debug, Clone, Copy)]
pub struct WithoutEvents<'a, P>(pub &'a P);

impl<const N: usize, P: OdeProblem<N>> OdeProblem<N> for WithoutEvents<'_, P> {
    type Input = P::Input;
    #[inline(always)]
    fn input(&self, t: f64) -> Self::Input {
        self.0.input(t)
    }
    #[inline(always)]
    fn input2(&self, t: [f64; 2]) -> [Self::Input; 2] {
        self.0.input2(t)
    }
    #[inline(always)]
    fn rhs_with(&self, t: f64, u: &Self::Input, y: &[f64; N]) -> [f64; N] {
        self.0.rhs_with(t, u, y)
    }
    fn discontinuities(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.0.discontinuities(t0, t1)
    }
    fn state_bound(&self) -> f64 {
        self.0.state_bound()
    }
    const AFFINE: bool = P::AFFINE;
}

/// Why a solution could not be completed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// The state became non-finite or exceeded the problem's [`OdeProblem::state_bound`].
    #[error("solution diverged at t = {t} s: state = {state:?}")]
    Diverged {
        /// Time of the first bad state, s.
        t: f64,
        /// The bad state.
        state: Vec<f64>,
    },
    /// The adaptive step size fell below what floating point can resolve.
    #[error(
        "step size {h:e} s too small at t = {t} s (the problem is too stiff or singular here)"
    )]
    StepSizeTooSmall {
        /// Time where the step collapsed, s.
        t: f64,
        /// The rejected step size, s.
        h: f64,
    },
    /// A solver option or the output grid is out of range.
    #[error("invalid solver option {name} = {value}: expected {allowed}")]
    InvalidOption {
        /// The option, e.g. `step` or `rtol`.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// More steps were needed than allowed.
    #[error("more than {max_steps} steps needed; stopped at t = {t} s")]
    TooManySteps {
        /// Time reached, s.
        t: f64,
        /// The cap that was hit.
        max_steps: usize,
    },
}

/// A method for [`OdeProblem`]s: integrate from an initial state over an [`OutputGrid`].
pub trait Solver {
    /// Integrate `p` from `y0` at `grid.start()` to `grid.end()`, handing the state at
    /// every grid time to `sink` in order, and return the work done.
    fn solve_with<const N: usize, P: OdeProblem<N>, S: FnMut(f64, &[f64; N])>(
        &self,
        p: &P,
        y0: [f64; N],
        grid: &OutputGrid,
        sink: S,
    ) -> Result<SolverStats, SolveError>;

    /// Integrate and keep the state at every grid time.
    fn solve<const N: usize, P: OdeProblem<N>>(
        &self,
        p: &P,
        y0: [f64; N],
        grid: &OutputGrid,
    ) -> Result<Trajectory<N>, SolveError> {
        // Reserve up front, but never more than a modest amount before the solver has
        // checked its step budget.
        let reserve = grid.len().min(1 << 20);
        let mut t = Vec::with_capacity(reserve);
        let mut y = Vec::with_capacity(reserve);
        let stats = self.solve_with(p, y0, grid, |ti, yi| {
            t.push(ti);
            y.push(*yi);
        })?;
        Ok(Trajectory {
            t,
            y,
            stats,
            events: Vec::new(),
        })
    }
}

/// A uniform grid of output times `t0 + i dt` for `i = 0..len`, the last clamped to `t_end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputGrid {
    t0: f64,
    t_end: f64,
    dt: f64,
    len: usize,
}

impl OutputGrid {
    /// Relative slack under which a horizon counts as a whole number of output steps.
    const SNAP: f64 = 1e-9;

    /// Grid from `t0` to `t_end` every `dt`, ending exactly at `t_end` (the last interval
    /// is shorter when `t_end - t0` is not a whole number of `dt`).
    ///
    /// Callers validate inputs; `dt > 0` and `t_end > t0` are required here, otherwise a
    /// grid holding only `t0` is returned.
    pub fn new(t0: f64, t_end: f64, dt: f64) -> Self {
        let span = t_end - t0;
        let len = if dt > 0.0 && span > 0.0 && span.is_finite() {
            let steps = span / dt;
            let whole = steps.round();
            let steps = if (steps - whole).abs() <= Self::SNAP * steps.max(1.0) {
                whole
            } else {
                steps.ceil()
            };
            // Saturating: an absurd number of steps gives a huge length (refused by the
            // solvers' step caps), never an overflow.
            (steps as usize).saturating_add(1)
        } else {
            1
        };
        Self { t0, t_end, dt, len }
    }

    /// Number of output times (intervals + 1).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a grid holds at least its start.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Output time `i`.
    #[inline]
    pub fn time(&self, i: usize) -> f64 {
        if i + 1 >= self.len {
            self.t_end
        } else {
            self.t0 + i as f64 * self.dt
        }
    }

    /// First time.
    pub fn start(&self) -> f64 {
        self.t0
    }

    /// Last time.
    pub fn end(&self) -> f64 {
        self.t_end
    }

    /// Nominal spacing.
    pub fn step(&self) -> f64 {
        self.dt
    }
}

/// Counters describing the work a solver did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive methods only).
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
}

/// A solution sampled on an [`OutputGrid`].
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory<const N: usize> {
    /// Output times, s.
    pub t: Vec<f64>,
    /// State at each output time.
    pub y: Vec<[f64; N]>,
    /// Work done.
    pub stats: SolverStats,
    /// Times where the problem's switching function changed sign, located by the solver
    /// (for a quarter car, where the wheel left or met the road), ascending; empty for
    /// problems without events or when solved without locating them.
    pub events: Vec<f64>,
}

/// Boundaries of the smooth segments of `[t0, t_end]`: `t0`, the discontinuities strictly
/// inside (merged when closer than a rounding error), then `t_end`.
pub(crate) fn segments<const N: usize, P: OdeProblem<N>>(p: &P, t0: f64, t_end: f64) -> Vec<f64> {
    let mut b = Vec::with_capacity(4);
    b.push(t0);
    for d in p.discontinuities(t0, t_end) {
        let last = *b.last().unwrap_or(&t0);
        // Merge only jumps a few rounding errors apart (or from the ends).
        let tol = 8.0 * f64::EPSILON * d.abs().max(last.abs()).max(t_end.abs());
        if d > last + tol && d < t_end - tol {
            b.push(d);
        }
    }
    b.push(t_end);
    b
}

/// Check a solver option: `Ok` when `ok(value)`.
pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), SolveError> {
    if ok {
        Ok(())
    } else {
        Err(SolveError::InvalidOption {
            name,
            value,
            allowed,
        })
    }
}

/// Check the output grid: finite, increasing.
pub(crate) fn check_grid(grid: &OutputGrid) -> Result<(), SolveError> {
    let (a, b) = (grid.start(), grid.end());
    check("grid start", a, a.is_finite(), "a finite time")?;
    check(
        "grid end",
        b,
        b.is_finite() && b >= a,
        "a finite time >= the start",
    )?;
    let dt = grid.step();
    check(
        "grid step",
        dt,
        dt.is_finite() && dt > 0.0,
        "a finite interval > 0",
    )
}

/// `true` when every component is finite and within `bound`.
#[inline]
pub(crate) fn within(y: &[f64], bound: f64) -> bool {
    // `!(a > b)` is used so that NaN fails the test.
    y.iter().fold(true, |ok, v| ok & (v.abs() <= bound))
}

#[inline]
pub(crate) fn axpy<const N: usize>(y: &[f64; N], h: f64, k: &[f64; N]) -> [f64; N] {
    let mut o = *y;
    for i in 0..N {
        o[i] += h * k[i];
    }
    o
}

/// Check that fixed steps of `step` cover `duration` whole: a partial last step would
/// not be the step an output states. `field` names the step in the error, which
/// suggests the nearest steps and durations that fit. The slack is the output grid's
/// (1e-9 relative), so 5 s / 0.005 s counts as 1000 steps.
pub fn whole_steps(field: &str, step: f64, duration: f64) -> Result<(), crate::Error> {
    let steps = duration / step;
    if (steps - steps.round()).abs() <= 1e-9 * steps {
        return Ok(());
    }
    let six_digits = |x: f64| -> f64 { format!("{x:.5e}").parse().unwrap_or(x) };
    let (lo, hi) = (steps.floor().max(1.0), steps.ceil());
    Err(crate::error::invalid(
        field,
        step,
        format!(
            "a step that divides duration = {duration} s into whole steps ({steps:.3} here): \
             e.g. {} s ({hi} steps) or {} s ({lo} steps), or a duration of {} or {} s",
            six_digits(duration / hi),
            six_digits(duration / lo),
            six_digits(lo * step),
            six_digits(hi * step),
        ),
    ))
}

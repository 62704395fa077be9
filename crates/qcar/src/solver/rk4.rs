//! Classical fourth-order Runge-Kutta with a fixed step.

use super::{axpy, segments, within, OdeProblem, OutputGrid, SolveError, SolverStats, Trajectory};

/// Classical RK4 with a fixed step.
///
/// Steps sit on the grid `t0 + k h`; a discontinuity of the problem inside a step splits
/// it in two, so no step straddles a jump. The output grid's spacing must be a whole
/// multiple of the step (checked by [`Rk4::solve`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    /// Step size, s.
    pub step: f64,
    /// Cap on the number of steps, a guard against accidental huge runs.
    pub max_steps: usize,
}

impl Default for Rk4 {
    /// The study's step, 0.005 s; at most 10^8 steps.
    fn default() -> Self {
        Self {
            step: 0.005,
            max_steps: 100_000_000,
        }
    }
}

impl Rk4 {
    /// RK4 with the given step.
    pub fn with_step(step: f64) -> Self {
        Self {
            step,
            ..Self::default()
        }
    }

    /// One RK4 step from `t` to `t_end` starting with input `u0 = u(t)`; stage times are
    /// clamped to `t_max` (the left limit of the segment's end). Returns the new state and
    /// the input at the step's end, for reuse by the next step.
    #[inline(always)]
    fn step<const N: usize, P: OdeProblem<N>>(
        p: &P,
        t: f64,
        t_end: f64,
        y: &[f64; N],
        u0: &P::Input,
        t_max: f64,
    ) -> ([f64; N], P::Input) {
        let h = t_end - t;
        let th = (t + 0.5 * h).min(t_max);
        let tf = t_end.min(t_max);
        let uh = p.input(th);
        let u1 = p.input(tf);
        let k1 = p.rhs_with(t, u0, y);
        let k2 = p.rhs_with(th, &uh, &axpy(y, 0.5 * h, &k1));
        let k3 = p.rhs_with(th, &uh, &axpy(y, 0.5 * h, &k2));
        let k4 = p.rhs_with(tf, &u1, &axpy(y, h, &k3));
        let mut o = *y;
        let h6 = h / 6.0;
        for i in 0..N {
            o[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        (o, u1)
    }

    /// Integrate `p` from `y0` at `grid.start()` to `grid.end()`, recording the state at
    /// every grid time. Output spacing must be a whole multiple of the step.
    pub fn solve<const N: usize, P: OdeProblem<N>>(
        &self,
        p: &P,
        y0: [f64; N],
        grid: &OutputGrid,
    ) -> Result<Trajectory<N>, SolveError> {
        let mut t_out = Vec::with_capacity(grid.len());
        let mut y_out = Vec::with_capacity(grid.len());
        let stats = self.solve_with(p, y0, grid, |t, y| {
            t_out.push(t);
            y_out.push(*y);
        })?;
        Ok(Trajectory {
            t: t_out,
            y: y_out,
            stats,
        })
    }

    /// Like [`Rk4::solve`], but hands each output point to `sink` instead of storing it.
    pub fn solve_with<const N: usize, P: OdeProblem<N>, S: FnMut(f64, &[f64; N])>(
        &self,
        p: &P,
        y0: [f64; N],
        grid: &OutputGrid,
        mut sink: S,
    ) -> Result<SolverStats, SolveError> {
        let (t0, t_end) = (grid.start(), grid.end());
        let h = self.step;
        let per_output = if grid.len() > 1 {
            (grid.step() / h).round().max(1.0) as usize
        } else {
            1
        };
        let steps = OutputGrid::new(t0, t_end, h);
        let n = steps.len() - 1;
        if n > self.max_steps {
            return Err(SolveError::TooManySteps {
                t: t0,
                max_steps: self.max_steps,
            });
        }
        let bound = p.state_bound();
        let bounds = segments(p, t0, t_end);
        let tol = 1e-12 * t_end.abs().max(1.0);
        let mut seg = 1; // index of the current segment's right end in `bounds`
        let mut y = y0;
        let mut splits = 0;
        let mut u = p.input(t0);
        let mut until_output = per_output;
        sink(t0, &y);
        for k in 0..n {
            let t_a = steps.time(k);
            let t_b = steps.time(k + 1);
            let mut t = t_a;
            // Split the step at discontinuities strictly inside it.
            while seg + 1 < bounds.len() && bounds[seg] < t_b - tol {
                let td = bounds[seg];
                (y, _) = Self::step(p, t, td, &y, &u, td.next_down());
                t = td;
                u = p.input(t); // the right limit, after the jump
                seg += 1;
                splits += 1;
            }
            let at_jump = seg + 1 < bounds.len() && (bounds[seg] - t_b).abs() <= tol;
            let t_max = if at_jump { t_b.next_down() } else { t_b };
            (y, u) = Self::step(p, t, t_b, &y, &u, t_max);
            if at_jump {
                seg += 1;
                u = p.input(t_b);
            }
            if !within(&y, bound) {
                return Err(SolveError::Diverged {
                    t: t_b,
                    state: y.to_vec(),
                });
            }
            until_output -= 1;
            if until_output == 0 || k + 1 == n {
                sink(t_b, &y);
                until_output = per_output;
            }
        }
        Ok(SolverStats {
            steps: n + splits,
            rejected: 0,
            rhs_evals: 4 * (n + splits),
        })
    }
}

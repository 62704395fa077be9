//! Classical fourth-order Runge-Kutta with a fixed step.

use super::{
    axpy, check, check_grid, segments, within, OdeProblem, OutputGrid, SolveError, Solver,
    SolverStats,
};

/// Classical RK4 with a fixed step.
///
/// Steps sit on the grid `t0 + k h`; a discontinuity of the problem inside a step splits
/// it in two, so no step straddles a jump. The output grid's spacing must be a whole
/// multiple of the step (checked when solving).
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
}

impl Solver for Rk4 {
    fn solve_with<const N: usize, P: OdeProblem<N>, S: FnMut(f64, &[f64; N])>(
        &self,
        p: &P,
        y0: [f64; N],
        grid: &OutputGrid,
        mut sink: S,
    ) -> Result<SolverStats, SolveError> {
        check_grid(grid)?;
        let h = self.step;
        check("step", h, h.is_finite() && h > 0.0, "a finite step > 0")?;
        let (t0, t_end) = (grid.start(), grid.end());
        let per_output = if grid.len() > 1 {
            let ratio = grid.step() / h;
            let whole = ratio.round();
            check(
                "output spacing / step",
                ratio,
                whole >= 1.0 && (ratio - whole).abs() <= 1e-9 * whole,
                "a whole number: outputs fall on steps",
            )?;
            whole as usize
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
            // A jump at the step's end, to within rounding: the step sees its left limit and
            // the next one its right limit, whichever side of `t_b` it fell on.
            let at_jump = seg + 1 < bounds.len() && (bounds[seg] - t_b).abs() <= tol;
            let (t_max, t_right) = if at_jump {
                let td = bounds[seg];
                (t_b.min(td).next_down(), t_b.max(td))
            } else {
                (t_b, t_b)
            };
            (y, u) = Self::step(p, t, t_b, &y, &u, t_max);
            if at_jump {
                seg += 1;
                u = p.input(t_right);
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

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
///
/// For a problem whose right-hand side is affine in the state
/// ([`OdeProblem::AFFINE`]: `f = A y + g(t)`), the four stages of a step are one linear
/// map, `y' = P y + Q0 g(t) + Qh g(t + h/2) + (h/6) g(t + h)` with
/// `P = I + hA + (hA)^2/2 + (hA)^3/6 + (hA)^4/24`; [`FoldedStep`] forms these matrices
/// once and every full step applies them. These are RK4's iterates exactly in exact
/// arithmetic and agree with stage-by-stage evaluation to rounding (tested), at a
/// fraction of the dependent operations per step. Steps shortened by a discontinuity or
/// the end of the grid are taken stage by stage.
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

/// A step's length, its mid and end stage times (clamped to `t_max`) and the input there.
struct Stages<I> {
    h: f64,
    th: f64,
    tf: f64,
    uh: I,
    u1: I,
}

impl<I> Stages<I> {
    #[inline(always)]
    fn of<const N: usize, P: OdeProblem<N, Input = I>>(
        p: &P,
        t: f64,
        t_end: f64,
        t_max: f64,
    ) -> Self {
        let h = t_end - t;
        let th = (t + 0.5 * h).min(t_max);
        let tf = t_end.min(t_max);
        let [uh, u1] = p.input2([th, tf]);
        Self { h, th, tf, uh, u1 }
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
        Self::step_from_slope(p, t, t_end, y, &p.rhs_with(t, u0, y), t_max)
    }

    /// [`Rk4::step`] with its first stage `k1 = f(t, u0, y)` given.
    #[inline(always)]
    fn step_from_slope<const N: usize, P: OdeProblem<N>>(
        p: &P,
        t: f64,
        t_end: f64,
        y: &[f64; N],
        k1: &[f64; N],
        t_max: f64,
    ) -> ([f64; N], P::Input) {
        let Stages { h, th, tf, uh, u1 } = Stages::of(p, t, t_end, t_max);
        let k1 = *k1;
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

    /// [`Rk4::step`] for an affine problem through its folded matrices: the same stage
    /// times and inputs, the stages' sums replaced by `P y + forcing`.
    #[inline(always)]
    fn folded_step<const N: usize, P: OdeProblem<N>>(
        p: &P,
        folded: &FoldedStep<N>,
        t: f64,
        t_end: f64,
        y: &[f64; N],
        u0: &P::Input,
        t_max: f64,
    ) -> ([f64; N], P::Input) {
        let Stages { th, tf, uh, u1, .. } = Stages::of(p, t, t_end, t_max);
        let zero = [0.0; N];
        let w = folded.forcing(
            &p.rhs_with(t, u0, &zero),
            &p.rhs_with(th, &uh, &zero),
            &p.rhs_with(tf, &u1, &zero),
        );
        (folded.apply(y, &w), u1)
    }
}

/// Relative difference from the nominal step under which [`Rk4`] takes a step of an
/// affine problem folded ([`FoldedStep`]) rather than stage by stage: `|h_k - h| <=
/// FOLD_TOLERANCE h` for the step `h_k` between two computed grid times.
pub const FOLD_TOLERANCE: f64 = 1e-9;

/// The stages of an RK4 step of length `h` on `y' = A y + g(t)` folded into matrices:
/// `y(t + h) = P y + Q0 g(t) + Qh g(t + h/2) + (h/6) g(t + h)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoldedStep<const N: usize> {
    /// `I + H + H^2/2 + H^3/6 + H^4/24` with `H = hA`.
    pub p: [[f64; N]; N],
    /// `(h/6) (I + H + H^2/2 + H^3/4)`, the weight of `g(t)`.
    pub q0: [[f64; N]; N],
    /// `(h/6) (4I + 2H + H^2/2)`, the weight of `g(t + h/2)`.
    pub qh: [[f64; N]; N],
    /// `h/6`, the weight of `g(t + h)`.
    pub h6: f64,
}

/// `x y`, each entry summed from its first product on (as `Iterator::sum` sums it).
#[inline(always)]
fn mat_mul<const N: usize>(x: &[[f64; N]; N], y: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut o = [[0.0; N]; N];
    for (o_row, x_row) in o.iter_mut().zip(x) {
        for (j, o) in o_row.iter_mut().enumerate() {
            let mut s = x_row[0] * y[0][j];
            for k in 1..N {
                s += x_row[k] * y[k][j];
            }
            *o = s;
        }
    }
    o
}

impl<const N: usize> FoldedStep<N> {
    /// The folded step for state matrix `a` (row-major) and step `h`.
    pub fn new(a: &[[f64; N]; N], h: f64) -> Self {
        let h1 = a.map(|row| row.map(|v| h * v));
        let h2 = mat_mul(&h1, &h1);
        let h3 = mat_mul(&h2, &h1);
        let h4 = mat_mul(&h3, &h1);
        let h6 = h / 6.0;
        // The quotients first, each as a loop of its own over every entry (so that it
        // runs two entries per division instruction), then plain loops: as
        // `array::from_fn` closures they stayed calls, and the batch engine forms one
        // of these per case.
        let x3_6 = h3.map(|row| row.map(|v| v / 6.0));
        let x4_24 = h4.map(|row| row.map(|v| v / 24.0));
        let mut p = [[0.0; N]; N];
        let mut q0 = [[0.0; N]; N];
        let mut qh = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                let eye = if i == j { 1.0 } else { 0.0 };
                let (x1, x2, x3) = (h1[i][j], h2[i][j], h3[i][j]);
                p[i][j] = eye + x1 + x2 / 2.0 + x3_6[i][j] + x4_24[i][j];
                q0[i][j] = h6 * (eye + x1 + x2 / 2.0 + x3 / 4.0);
                qh[i][j] = h6 * (4.0 * eye + 2.0 * x1 + x2 / 2.0);
            }
        }
        Self { p, q0, qh, h6 }
    }

    /// The state matrix of an affine problem, column by column:
    /// `A e_j = f(t, u, e_j) - f(t, u, 0)`.
    pub fn state_matrix<P: OdeProblem<N>>(p: &P, t: f64, u: &P::Input) -> [[f64; N]; N] {
        let g = p.rhs_with(t, u, &[0.0; N]);
        let mut a = [[0.0; N]; N];
        for j in 0..N {
            let mut e = [0.0; N];
            e[j] = 1.0;
            let col = p.rhs_with(t, u, &e);
            for i in 0..N {
                a[i][j] = col[i] - g[i];
            }
        }
        a
    }

    /// The forcing part of the step, `Q0 g0 + Qh gh + (h/6) g1`: independent of the
    /// state, so it overlaps with the previous step's dependent operations.
    #[inline(always)]
    pub fn forcing(&self, g0: &[f64; N], gh: &[f64; N], g1: &[f64; N]) -> [f64; N] {
        // Plain loops, not `array::from_fn`: its closure can stay out of line, which
        // doubled the time of a linear run.
        let mut w = [0.0; N];
        for (i, wi) in w.iter_mut().enumerate() {
            let mut s = self.h6 * g1[i];
            for j in 0..N {
                s += self.q0[i][j] * g0[j] + self.qh[i][j] * gh[j];
            }
            *wi = s;
        }
        w
    }

    /// `P y + w`, with each row summed as two interleaved partial sums (shorter chains).
    #[inline(always)]
    pub fn apply(&self, y: &[f64; N], w: &[f64; N]) -> [f64; N] {
        let mut out = [0.0; N];
        for (i, (o, row)) in out.iter_mut().zip(&self.p).enumerate() {
            if N == 1 {
                *o = row[0] * y[0] + w[i];
                continue;
            }
            let (mut even, mut odd) = (row[0] * y[0], row[1] * y[1]);
            let mut j = 2;
            while j + 1 < N {
                even += row[j] * y[j];
                odd += row[j + 1] * y[j + 1];
                j += 2;
            }
            if j < N {
                even += row[j] * y[j];
            }
            *o = (even + odd) + w[i];
        }
        out
    }
}

impl Solver for Rk4 {
    fn solve_with<const N: usize, P: OdeProblem<N>, S: FnMut(f64, &[f64; N])>(
        &self,
        p: &P,
        y0: [f64; N],
        grid: &OutputGrid,
        sink: S,
    ) -> Result<SolverStats, SolveError> {
        self.solve_with_events(p, y0, grid, sink, |_, _| {})
    }
}

impl Rk4 {
    /// Like [`Solver::solve_with`], and for problems with [`OdeProblem::HAS_EVENTS`]
    /// also locates every sign change of the switching function, calling
    /// `on_event(t, y)` at each in time order. RK4 steps straight through the changes
    /// (its steps stay on the grid); each step's crossings are found on its cubic
    /// Hermite interpolant (from the states and right-hand sides at both ends), probed
    /// at quarter steps and bisected to 1e-13 s, so an event is placed to the accuracy of
    /// the solution itself, and a change of sign at a jump of the road is placed at the
    /// jump. A flight shorter than a quarter step between two probes of the same sign is
    /// not seen. The extra right-hand sides are counted in the statistics.
    pub fn solve_with_events<const N: usize, P, S, E>(
        &self,
        p: &P,
        y0: [f64; N],
        grid: &OutputGrid,
        mut sink: S,
        mut on_event: E,
    ) -> Result<SolverStats, SolveError>
    where
        P: OdeProblem<N>,
        S: FnMut(f64, &[f64; N]),
        E: FnMut(f64, &[f64; N]),
    {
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
        // Affine problems: the step folded into matrices (compiled out otherwise).
        let folded = if P::AFFINE {
            FoldedStep::new(&FoldedStep::state_matrix(p, t0, &u), h)
        } else {
            FoldedStep {
                p: [[0.0; N]; N],
                q0: [[0.0; N]; N],
                qh: [[0.0; N]; N],
                h6: 0.0,
            }
        };
        let full_tol = FOLD_TOLERANCE * h;
        let mut scan = EventScan::new(p, t0, &y);
        // With events, the slope at the current step's start when the scan of the step
        // before formed it (the same `f(t, u, y)` the step's first stage takes).
        let mut slope_next: Option<[f64; N]> = None;
        // First stages taken from `slope_next`, not evaluated again.
        let mut reused = 0;
        sink(t0, &y);
        for k in 0..n {
            let t_a = steps.time(k);
            let t_b = steps.time(k + 1);
            let mut t = t_a;
            // Split the step at discontinuities strictly inside it.
            while seg + 1 < bounds.len() && bounds[seg] < t_b - tol {
                let td = bounds[seg];
                let y_a = y;
                (y, _) = Self::step(p, t, td, &y, &u, td.next_down());
                if P::HAS_EVENTS {
                    let fa = p.rhs(t, &y_a);
                    scan.rhs_evals += 1;
                    scan.piece(p, (t, &y_a, &fa), (td, &y), td.next_down(), &mut on_event);
                }
                slope_next = None;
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
            let (t_piece, y_a) = (t, y);
            // Full steps clear of any jump take the folded form; the rest their stages.
            let mut slope_a = None;
            (y, u) = if P::AFFINE && t == t_a && !at_jump && (t_b - t_a - h).abs() <= full_tol {
                Self::folded_step(p, &folded, t, t_b, &y, &u, t_max)
            } else if P::HAS_EVENTS {
                let k1 = match slope_next.take() {
                    Some(k1) => {
                        reused += 1;
                        k1
                    }
                    None => p.rhs_with(t, &u, &y),
                };
                slope_a = Some(k1);
                Self::step_from_slope(p, t, t_b, &y, &k1, t_max)
            } else {
                Self::step(p, t, t_b, &y, &u, t_max)
            };
            if P::HAS_EVENTS && within(&y, bound) {
                // The scan's interpolant takes the slopes the steps take: this step's first
                // stage, and at its end the next step's, unless the input jumps there.
                let fa = slope_a.unwrap_or_else(|| {
                    scan.rhs_evals += 1;
                    p.rhs(t_piece, &y_a)
                });
                let fb = scan.piece(p, (t_piece, &y_a, &fa), (t_b, &y), t_max, &mut on_event);
                slope_next = (!at_jump).then_some(fb);
            }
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
            rhs_evals: 4 * (n + splits) + scan.rhs_evals - reused,
        })
    }
}

/// Probes per step for [`EventScan`]: a quarter step apart.
const EVENT_PROBES: usize = 4;
/// Time resolution of located events relative to `max(1, |t|)`, s (as DOPRI5's).
const EVENT_TOL: f64 = 1e-13;

/// Where a fixed-step solution's switching function changes sign: carried from step to
/// step, so that a change across a jump of the input (between one step's left limit and
/// the next step's right limit) is seen too.
struct EventScan {
    /// Whether the switching function was > 0 where the last piece ended.
    positive: bool,
    /// Right-hand sides evaluated for the interpolants.
    rhs_evals: usize,
}

impl EventScan {
    fn new<const N: usize, P: OdeProblem<N>>(p: &P, t0: f64, y0: &[f64; N]) -> Self {
        let positive = !P::HAS_EVENTS || p.switch(t0, &p.input(t0), y0) > 0.0;
        Self {
            positive,
            rhs_evals: 0,
        }
    }

    /// Scan one piece of a step, from `(ta, ya)` with slope `fa = f(ta, ya)` to `(tb, yb)`,
    /// whose stages read the input at most at `t_max` (the left limit of a jump at `tb`).
    /// Returns the slope at the end, `f(min(tb, t_max), yb)`: with no jump at `tb`, that is
    /// the next step's first stage.
    fn piece<const N: usize, P: OdeProblem<N>>(
        &mut self,
        p: &P,
        (ta, ya, fa): (f64, &[f64; N], &[f64; N]),
        (tb, yb): (f64, &[f64; N]),
        t_max: f64,
        on_event: &mut impl FnMut(f64, &[f64; N]),
    ) -> [f64; N] {
        let h = tb - ta;
        let t_b = tb.min(t_max);
        let fb = p.rhs_with(t_b, &p.input(t_b), yb);
        self.rhs_evals += 1;
        if h <= 0.0 {
            return fb;
        }
        // The end itself at `theta = 1`: `ta + (tb - ta)` may round away from `tb`.
        let at = |theta: f64| {
            if theta == 1.0 {
                t_b
            } else {
                (ta + theta * h).min(t_max)
            }
        };
        let g = |theta: f64, y: &[f64; N]| {
            let t = at(theta);
            p.switch(t, &p.input(t), y)
        };
        // A sign change at the piece's start: a jump of the input between pieces.
        if (g(0.0, ya) > 0.0) != self.positive {
            self.positive = !self.positive;
            on_event(ta, ya);
        }
        let dense = |theta: f64| -> [f64; N] {
            let (t2, t3) = (theta * theta, theta * theta * theta);
            let (h00, h10) = (2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + theta);
            let (h01, h11) = (3.0 * t2 - 2.0 * t3, t3 - t2);
            std::array::from_fn(|i| h00 * ya[i] + h * (h10 * fa[i] + h11 * fb[i]) + h01 * yb[i])
        };
        let scale = ta.abs().max(1.0);
        let mut lo_theta = 0.0;
        for j in 1..=EVENT_PROBES {
            let theta = j as f64 / EVENT_PROBES as f64;
            let y_j = if j == EVENT_PROBES { *yb } else { dense(theta) };
            if (g(theta, &y_j) > 0.0) == self.positive {
                lo_theta = theta;
                continue;
            }
            // Bisection on the interpolant for the crossing.
            let (mut lo, mut hi) = (lo_theta, theta);
            while (hi - lo) * h > EVENT_TOL * scale {
                let mid = 0.5 * (lo + hi);
                if (g(mid, &dense(mid)) > 0.0) == self.positive {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let mid = 0.5 * (lo + hi);
            on_event(ta + mid * h, &dense(mid));
            self.positive = !self.positive;
            lo_theta = theta;
        }
        fb
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A forced, damped oscillator `x'' = -4 x - 0.1 x' + sin(3 t)`, declared affine or
    /// not, so the two ways of taking an RK4 step can be compared.
    struct Oscillator<const AFFINE: bool>;

    impl<const A: bool> OdeProblem<2> for Oscillator<A> {
        type Input = f64;
        fn input(&self, t: f64) -> f64 {
            (3.0 * t).sin()
        }
        fn rhs_with(&self, _t: f64, u: &f64, y: &[f64; 2]) -> [f64; 2] {
            [y[1], -4.0 * y[0] - 0.1 * y[1] + u]
        }
        const AFFINE: bool = A;
    }

    #[test]
    fn folded_steps_equal_staged_steps_to_rounding() {
        let grid = OutputGrid::new(0.0, 10.0, 0.01);
        let rk4 = Rk4::with_step(0.01);
        let folded = rk4.solve(&Oscillator::<true>, [1.0, 0.0], &grid).unwrap();
        let staged = rk4.solve(&Oscillator::<false>, [1.0, 0.0], &grid).unwrap();
        assert_eq!(folded.t, staged.t);
        let scale = staged
            .y
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in folded.y.iter().zip(&staged.y) {
            for i in 0..2 {
                assert!((a[i] - b[i]).abs() <= 1e-13 * scale, "{a:?} vs {b:?}");
            }
        }
        assert_eq!(folded.stats, staged.stats);
    }

    #[test]
    fn the_folded_matrix_is_the_fourth_order_taylor_polynomial() {
        // For a scalar y' = a y, P = 1 + ha + (ha)^2/2 + (ha)^3/6 + (ha)^4/24.
        let (a, h) = (-3.0, 0.1);
        let f = FoldedStep::<1>::new(&[[a]], h);
        let x = h * a;
        let want = 1.0 + x + x * x / 2.0 + x.powi(3) / 6.0 + x.powi(4) / 24.0;
        assert!((f.p[0][0] - want).abs() < 1e-15);
        // And the forcing weights sum the stages: Q0 + Qh + h/6 = h (1 + x/2 + x^2/6 + x^3/24).
        let total = f.q0[0][0] + f.qh[0][0] + f.h6;
        let want = h * (1.0 + x / 2.0 + x * x / 6.0 + x.powi(3) / 24.0);
        assert!((total - want).abs() < 1e-15);
    }
}

//! Adaptive Dormand-Prince 5(4) with dense output.
//!
//! Written here rather than taken from a crate because qcar needs three things together
//! that the Rust ODE crates we looked at do not all offer over a fixed-size, allocation-free
//! state: steps that land exactly on the road's discontinuities with one-sided right-hand
//! sides, output on a uniform grid through the continuous extension, and typed errors
//! carrying the time and state of a divergence. The tableau, error estimate, dense output
//! and initial-step heuristic are those of Hairer, Norsett and Wanner, *Solving Ordinary
//! Differential Equations I*, section II.4-II.6.

use super::{
    axpy, check, check_grid, segments, within, OdeProblem, OutputGrid, SolveError, Solver,
    SolverStats,
};

/// Adaptive Dormand-Prince 5(4) with standard step-size control and dense output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5 {
    /// Relative tolerance on each state component.
    pub rtol: f64,
    /// Absolute tolerance on each state component (in the state's units).
    pub atol: f64,
    /// Largest step allowed, s.
    pub max_step: f64,
    /// Cap on the number of attempted steps.
    pub max_steps: usize,
}

impl Default for Dopri5 {
    /// rtol 1e-6, atol 1e-9, no step limit, at most 10^7 steps.
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-9,
            max_step: f64::INFINITY,
            max_steps: 10_000_000,
        }
    }
}

// Butcher tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: fifth-order minus embedded fourth-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Continuous extension (fourth order).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04; // PI (Lund) stabilisation, Hairer's default

impl Dopri5 {
    /// DOPRI5 with the given tolerances and the other options at their defaults.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            ..Self::default()
        }
    }

    #[inline]
    fn err_norm<const N: usize>(&self, y0: &[f64; N], y1: &[f64; N], e: &[f64; N]) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let sk = self.atol + self.rtol * y0[i].abs().max(y1[i].abs());
            let r = e[i] / sk;
            s += r * r;
        }
        (s / N as f64).sqrt()
    }

    /// Hairer's starting-step heuristic.
    fn initial_step<const N: usize, P: OdeProblem<N>>(
        &self,
        p: &P,
        t: f64,
        y: &[f64; N],
        f0: &[f64; N],
        t_max: f64,
        span: f64,
    ) -> f64 {
        let zero = [0.0; N];
        let d0 = self.err_norm(y, &zero, y).max(0.0);
        let d1 = self.err_norm(y, &zero, f0);
        let mut h0 = if d0 < 1e-10 || d1 < 1e-10 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(self.max_step).min(span);
        let y1 = axpy(y, h0, f0);
        let f1 = p.rhs((t + h0).min(t_max), &y1);
        let mut df = [0.0; N];
        for i in 0..N {
            df[i] = f1[i] - f0[i];
        }
        let d2 = self.err_norm(y, &zero, &df) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dm).powf(0.2)
        };
        let h = (100.0 * h0).min(h1).min(self.max_step).min(span);
        // Overflowing norms (tiny tolerances, huge rates) must not give a zero step.
        if h.is_finite() && h > 0.0 {
            h
        } else {
            (1e-6 * span).min(self.max_step)
        }
    }
}

impl Solver for Dopri5 {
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

/// Time resolution of located events relative to `max(1, |t|)`, s.
const EVENT_TOL: f64 = 1e-13;
/// Points per step at which the switching function is probed for a change of sign.
const EVENT_PROBES: usize = 4;
/// A root closer than this (relative to `max(1, |t|)`) to the start of a step is the
/// event just handled, seen again through rounding: it is not located a second time.
const EVENT_GAP: f64 = 1e-10;

impl Dopri5 {
    /// Like [`Solver::solve_with`], and for problems with [`OdeProblem::HAS_EVENTS`]
    /// also locates every sign change of the switching function: on an accepted step
    /// where it changes sign between quarter-step probes of the dense output, the first
    /// crossing is found by bisection there,
    /// the step is redone to end exactly there (so no stage straddles the change of form),
    /// `on_event(t, y)` is called, and integration restarts from the event with a fresh
    /// step-size history. A change of sign across a jump of the input is reported at the
    /// jump.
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
        let (r, a) = (self.rtol, self.atol);
        check(
            "rtol",
            r,
            r.is_finite() && r >= 0.0,
            "a finite tolerance >= 0",
        )?;
        // atol = 0 is refused: a component that is exactly zero (a state at rest) would
        // make its error ratio 0/0.
        check(
            "atol",
            a,
            a.is_finite() && a > 0.0,
            "a finite tolerance > 0",
        )?;
        let m = self.max_step;
        check("max_step", m, m > 0.0, "a step > 0 (infinity for no limit)")?;
        let (t0, t_end) = (grid.start(), grid.end());
        let bound = p.state_bound();
        let bounds = segments(p, t0, t_end);
        let mut stats = SolverStats::default();
        let mut y = y0;
        let mut next_out = 0usize;
        let n_out = grid.len();
        let mut attempts = 0usize;
        let mut h;
        sink(t0, &y);
        next_out += 1;

        // Sign of the switching function where the last segment ended (its left limit).
        let mut was_positive: Option<bool> = None;
        for seg in bounds.windows(2) {
            let (a, b) = (seg[0], seg[1]);
            let last_segment = b == t_end;
            let t_max = if last_segment { b } else { b.next_down() };
            let mut t = a;
            let mut k1 = p.rhs(t, &y);
            stats.rhs_evals += 1;
            // Restart the step-size sequence on every segment: the derivative jumps at a
            // discontinuity, so the previous segment's step says little about this one.
            h = self.initial_step(p, t, &y, &k1, t_max, b - a);
            stats.rhs_evals += 1;
            let mut fac_old: f64 = 1e-4;
            let mut last_rejected = false;
            // Event state: g at the step's start, and whether the step being attempted
            // was shortened to end on a located event.
            let mut g0 = if P::HAS_EVENTS {
                p.switch(t, &p.input(t.min(t_max)), &y)
            } else {
                1.0
            };
            if P::HAS_EVENTS && was_positive.is_some_and(|w| w != (g0 > 0.0)) {
                // The sign changed across the input's jump at the segment's start.
                on_event(t, &y);
            }
            let mut to_event = false;
            let mut h_resume = 0.0;
            while t < b {
                attempts += 1;
                if attempts > self.max_steps {
                    return Err(SolveError::TooManySteps {
                        t,
                        max_steps: self.max_steps,
                    });
                }
                h = h.min(self.max_step);
                // Land exactly on the segment end; avoid a sliver of a last step.
                let landing = if P::HAS_EVENTS && to_event {
                    t + h >= b
                } else {
                    t + 1.01 * h >= b
                };
                if landing {
                    h = b - t;
                } else if h <= 16.0 * f64::EPSILON * t.abs().max(b.abs()) {
                    return Err(SolveError::StepSizeTooSmall { t, h });
                }
                let st = |c: f64| (t + c * h).min(t_max);
                let k2 = p.rhs(st(C2), &axpy(&y, h * A21, &k1));
                let mut ys = [0.0; N];
                for i in 0..N {
                    ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
                }
                let k3 = p.rhs(st(C3), &ys);
                for i in 0..N {
                    ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
                }
                let k4 = p.rhs(st(C4), &ys);
                for i in 0..N {
                    ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
                }
                let k5 = p.rhs(st(C5), &ys);
                for i in 0..N {
                    ys[i] = y[i]
                        + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
                }
                let t1 = st(1.0);
                let u1 = p.input(t1);
                let k6 = p.rhs_with(t1, &u1, &ys);
                let mut y_new = [0.0; N];
                for i in 0..N {
                    y_new[i] = y[i]
                        + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
                }
                let k7 = p.rhs_with(t1, &u1, &y_new);
                stats.rhs_evals += 6;
                let mut e = [0.0; N];
                for i in 0..N {
                    e[i] = h
                        * (E1 * k1[i]
                            + E3 * k3[i]
                            + E4 * k4[i]
                            + E5 * k5[i]
                            + E6 * k6[i]
                            + E7 * k7[i]);
                }
                let err = self.err_norm(&y, &y_new, &e);
                if !err.is_finite() || !within(&y_new, bound) {
                    // A non-finite trial is treated as a failed step first; only a state
                    // that stays bad at a tiny step is reported as divergence.
                    if h < 1e-10 * (b - a).max(1e-300) || !within(&y, bound) {
                        return Err(SolveError::Diverged {
                            t: t + h,
                            state: y_new.to_vec(),
                        });
                    }
                    stats.rejected += 1;
                    h *= FAC_MIN;
                    last_rejected = true;
                    to_event = false; // the shorter step no longer ends on the event
                    continue;
                }
                // PI step-size controller.
                let fac11 = err.powf(0.2 - BETA * 0.75);
                let mut fac = fac11 / fac_old.powf(BETA);
                fac = (fac / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let h_new = h / fac;
                if err <= 1.0 {
                    let t_new = if landing { b } else { t + h };
                    let dense = |theta: f64| -> [f64; N] {
                        let th1 = 1.0 - theta;
                        let mut yo = [0.0; N];
                        for i in 0..N {
                            let r2 = y_new[i] - y[i];
                            let r3 = h * k1[i] - r2;
                            let r4 = r2 - h * k7[i] - r3;
                            let r5 = h
                                * (D1 * k1[i]
                                    + D3 * k3[i]
                                    + D4 * k4[i]
                                    + D5 * k5[i]
                                    + D6 * k6[i]
                                    + D7 * k7[i]);
                            yo[i] = y[i] + theta * (r2 + th1 * (r3 + theta * (r4 + th1 * r5)));
                        }
                        yo
                    };
                    let mut g1 = 1.0;
                    // A crossing bisected to the step's very end: the step already ends
                    // on it, so it is accepted as it is and the event reported there.
                    let mut event_at_end = false;
                    if P::HAS_EVENTS && !to_event {
                        let g = |theta: f64, yy: &[f64; N]| {
                            let tt = (t + theta * h).min(t_max);
                            p.switch(tt, &p.input(tt), yy)
                        };
                        g1 = g(1.0, &y_new);
                        // The first sign change among quarter-step probes of the dense
                        // output, so that a flight shorter than the step is seen.
                        let mut bracket = None;
                        let mut below = 0.0;
                        for j in 1..=EVENT_PROBES {
                            let theta = j as f64 / EVENT_PROBES as f64;
                            let gj = if j == EVENT_PROBES {
                                g1
                            } else {
                                g(theta, &dense(theta))
                            };
                            if g0 * gj < 0.0 {
                                bracket = Some((below, theta));
                                break;
                            }
                            below = theta;
                        }
                        if let Some((mut lo, mut hi)) = bracket {
                            // Bisection on the dense output for the crossing.
                            let scale = t.abs().max(1.0);
                            while (hi - lo) * h > EVENT_TOL * scale {
                                let mid = 0.5 * (lo + hi);
                                if g(mid, &dense(mid)) * g0 > 0.0 {
                                    lo = mid;
                                } else {
                                    hi = mid;
                                }
                            }
                            if hi * h > EVENT_GAP * scale && hi < 1.0 {
                                // Redo the step to end on the event.
                                h_resume = h_new;
                                h *= hi;
                                to_event = true;
                                continue;
                            }
                            event_at_end = hi * h > EVENT_GAP * scale;
                        }
                    }
                    fac_old = err.max(1e-4);
                    stats.steps += 1;
                    // Dense output for the grid times in (t, t_new].
                    while next_out < n_out && grid.time(next_out) <= t_new {
                        let to = grid.time(next_out);
                        if to == t_new {
                            sink(to, &y_new);
                        } else {
                            sink(to, &dense((to - t) / h));
                        }
                        next_out += 1;
                    }
                    y = y_new;
                    k1 = k7; // the right-hand side is continuous at an event: FSAL holds
                    t = t_new;
                    h = if last_rejected { h_new.min(h) } else { h_new };
                    last_rejected = false;
                    if P::HAS_EVENTS {
                        if event_at_end {
                            on_event(t, &y);
                        }
                        if to_event {
                            on_event(t, &y);
                            // Restart: the derivative of the right-hand side jumps here.
                            to_event = false;
                            fac_old = 1e-4;
                            h = h_resume.max(h);
                            // Past the crossing by definition: at the event itself g is
                            // zero to rounding and may still carry the old sign, which
                            // would report the same crossing again on the next step.
                            g1 = -g0.signum() * f64::MIN_POSITIVE;
                        }
                        g0 = g1;
                    }
                } else {
                    stats.rejected += 1;
                    h /= (fac11 / SAFETY).min(1.0 / FAC_MIN);
                    last_rejected = true;
                    to_event = false; // the shorter step no longer ends on the event
                }
            }
            was_positive = Some(g0 > 0.0);
        }
        Ok(stats)
    }
}

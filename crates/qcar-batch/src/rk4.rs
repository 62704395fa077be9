//! The lock-step RK4 kernel: `L` cases advance together through the same steps.
//!
//! The kernel repeats [`qcar::solver::Rk4`] operation for operation on every lane (its
//! products-plus-sums formed by the force laws' [`qcar::simd::lanes::MulAdd`]): the
//! same step grid, the same stage times (clamped to the left limit before a
//! discontinuity, the last stage at the step's end time itself), the same sums in the
//! same order. A lane whose road jumps strictly
//! inside a step splits that step in two, as the scalar solver does; the other lanes take
//! their whole step in the first half and a step of length zero (which leaves a state
//! unchanged exactly) in the second, so the lanes stay in lock-step.

use crate::forces::LaneForces;
use crate::metrics::{Accumulator, Outcome, Running, Sample, Weighting, BLOCK};
use crate::road::{LaneRoad, RoadLanes};
use qcar::problem::ABSURD_STATE;
use qcar::simd::lanes::{Lanes, Mask, MulAdd};
use qcar::solver::OutputGrid;
use qcar::solver::{FoldedStep, FOLD_TOLERANCE};

type State<const L: usize> = [Lanes<L>; 4];

/// The equations of motion of `L` cases.
pub(crate) struct System<'a, const L: usize, F, R> {
    pub forces: &'a F,
    pub road: &'a R,
    pub inv_ms: Lanes<L>,
    pub inv_mus: Lanes<L>,
}

impl<const L: usize, F: LaneForces<L>, R: LaneRoad<L>> System<'_, L, F, R> {
    /// Derivative and tyre force at times `t`.
    #[inline(always)]
    pub fn eval(&self, t: Lanes<L>, y: &State<L>) -> (State<L>, Lanes<L>) {
        let (r, rate) = self.road.at(t);
        let (d, ft, _) = self.forces_at(r, rate, y);
        (d, ft)
    }

    /// Derivative, tyre force and sprung acceleration for road `r` with rate `rate`:
    /// the operations of [`qcar::problem::QuarterCarProblem::point`].
    #[inline(always)]
    pub fn forces_at(
        &self,
        r: Lanes<L>,
        rate: Lanes<L>,
        y: &State<L>,
    ) -> (State<L>, Lanes<L>, Lanes<L>) {
        let (d, ft, _, a1) = self.point(r, rate, y);
        (d, ft, a1)
    }

    /// Derivative and output sample (with the unclamped tyre force, for lift-off) for
    /// road `r` with rate `rate`.
    #[inline(always)]
    pub fn sample_at(&self, r: Lanes<L>, rate: Lanes<L>, y: &State<L>) -> (State<L>, Sample<L>) {
        let (d, ft, ft_free, a1) = self.point(r, rate, y);
        (
            d,
            Sample {
                y: *y,
                a1,
                ft,
                ft_free,
            },
        )
    }

    /// Derivative, tyre force, unclamped tyre force and sprung acceleration.
    #[inline(always)]
    fn point(
        &self,
        r: Lanes<L>,
        rate: Lanes<L>,
        y: &State<L>,
    ) -> (State<L>, Lanes<L>, Lanes<L>, Lanes<L>) {
        let [x1, v1, x2, v2] = *y;
        let parts = self.forces.suspension_parts(x1 - x2, v1 - v2);
        self.point_with(parts, r, rate, y)
    }

    /// [`System::point`] with the suspension's spring and damper forces given.
    #[inline(always)]
    fn point_with(
        &self,
        (spring, damper): (Lanes<L>, Lanes<L>),
        r: Lanes<L>,
        rate: Lanes<L>,
        y: &State<L>,
    ) -> (State<L>, Lanes<L>, Lanes<L>, Lanes<L>) {
        let [_, v1, x2, v2] = *y;
        let (ft, ft_free) = self.forces.tyre_parts(x2 - r, v2 - rate);
        let fs = spring + damper;
        let a1 = -fs * self.inv_ms;
        let a2 = (damper + (spring - ft)) * self.inv_mus;
        ([v1, a1, v2, a2], ft, ft_free, a1)
    }

    /// One RK4 step from `t` over `h` with `k1` already known; `th`, `tf` are the
    /// (clamped) mid and end stage times.
    #[inline(always)]
    fn step(
        &self,
        y: &State<L>,
        k1: &State<L>,
        h: Lanes<L>,
        th: Lanes<L>,
        tf: Lanes<L>,
    ) -> State<L> {
        self.step_with(y, k1, h, self.road.at(th), self.road.at(tf))
    }

    /// One RK4 step over `h` with `k1` known and the road at the mid and end stages.
    #[inline(always)]
    fn step_with(
        &self,
        y: &State<L>,
        k1: &State<L>,
        h: Lanes<L>,
        mid: RoadLanes<L>,
        end: RoadLanes<L>,
    ) -> State<L> {
        let half = 0.5 * h;
        let k2 = self
            .forces_at(mid.0, mid.1, &axpy::<L, F::Arith>(y, half, k1))
            .0;
        let k3 = self
            .forces_at(mid.0, mid.1, &axpy::<L, F::Arith>(y, half, &k2))
            .0;
        let k4 = self
            .forces_at(end.0, end.1, &axpy::<L, F::Arith>(y, h, &k3))
            .0;
        let h6 = h / 6.0;
        let two = Lanes::splat(2.0);
        let mut o = *y;
        for i in 0..4 {
            // y + h/6 ((k1 + 2 (k2 + k3)) + k4)
            let slope = F::Arith::mul_add(two, k2[i] + k3[i], k1[i]) + k4[i];
            o[i] = F::Arith::mul_add(h6, slope, o[i]);
        }
        o
    }

    /// A step from per-lane times `t` to `end`, stage times clamped to `t_max`.
    #[inline(always)]
    fn step_from(&self, t: Lanes<L>, end: Lanes<L>, y: &State<L>, t_max: Lanes<L>) -> State<L> {
        let h = end - t;
        let th = (t + 0.5 * h).min(t_max);
        let tf = end.min(t_max);
        let k1 = self.eval(t, y).0;
        self.step(y, &k1, h, th, tf)
    }
}

/// [`qcar::solver::rk4::FoldedStep`] of every lane, for the linear model: RK4's step as
/// `P y + Q0 g0 + Qh gh + (h/6) g1`, formed lane by lane by the scalar code from the
/// same state matrix, so lanes repeat the scalar solver's full steps exactly (to
/// rounding when products-plus-sums are fused).
///
/// The quarter car's forcing `g(t) = f(t, u, 0)` has one non-zero component, the
/// wheel's (the others are the zero state's velocities and the sprung mass's zero
/// force), so only the last column of `Q0` and `Qh` is kept: the terms dropped are
/// exact zeros in the scalar sums too.
pub(crate) struct FoldedLanes<const L: usize> {
    p: [[Lanes<L>; 4]; 4],
    q0: [Lanes<L>; 4],
    qh: [Lanes<L>; 4],
    h6: Lanes<L>,
}

impl<const L: usize> FoldedLanes<L> {
    /// The folded step over `h` for the lanes of `sys`, with the state matrix taken as
    /// the scalar solver takes it: `A e_j = f(u0, e_j) - f(u0, 0)` at the first input.
    fn new<F: LaneForces<L>, R: LaneRoad<L>>(
        sys: &System<'_, L, F, R>,
        u0: RoadLanes<L>,
        h: f64,
    ) -> Self {
        let zero = [Lanes::splat(0.0); 4];
        let g = sys.forces_at(u0.0, u0.1, &zero).0;
        let cols: [State<L>; 4] = std::array::from_fn(|j| {
            let mut e = zero;
            e[j] = Lanes::splat(1.0);
            let c = sys.forces_at(u0.0, u0.1, &e).0;
            std::array::from_fn(|i| c[i] - g[i])
        });
        // Each lane's step written straight into its place: an array of the lanes'
        // steps, transposed afterwards, cost some 1 kB of copies per case (a tenth of a
        // microsecond).
        let unset = Lanes::splat(0.0);
        let mut out = Self {
            p: [[unset; 4]; 4],
            q0: [unset; 4],
            qh: [unset; 4],
            h6: unset,
        };
        for l in 0..L {
            let a: [[f64; 4]; 4] =
                std::array::from_fn(|i| std::array::from_fn(|j| cols[j][i].0[l]));
            let s = FoldedStep::new(&a, h);
            for i in 0..4 {
                for j in 0..4 {
                    out.p[i][j].0[l] = s.p[i][j];
                }
                out.q0[i].0[l] = s.q0[i][3];
                out.qh[i].0[l] = s.qh[i][3];
            }
            out.h6.0[l] = s.h6;
        }
        out
    }

    /// One full step from `y` with the wheel's forcing at the start, middle and end,
    /// products-plus-sums formed by `M`.
    #[inline(always)]
    fn step<M: MulAdd>(&self, y: &State<L>, g0: Lanes<L>, gh: Lanes<L>, g1: Lanes<L>) -> State<L> {
        // Plain loops, not `array::from_fn`: that may stay an out-of-line call, compiled
        // without the instruction set of the kernel that calls it.
        let mut o = *y;
        for (i, o) in o.iter_mut().enumerate() {
            // (P y)_i + Q0_i g0 + Qh_i gh (+ h/6 g1 for the wheel), summed as the scalar
            // `FoldedStep::apply` sums.
            let mut w = M::mul_add(self.q0[i], g0, self.qh[i] * gh);
            if i == 3 {
                w = M::mul_add(self.h6, g1, w);
            }
            let row = &self.p[i];
            let even = M::mul_add(row[0], y[0], row[2] * y[2]);
            let odd = M::mul_add(row[1], y[1], row[3] * y[3]);
            *o = (even + odd) + w;
        }
        o
    }
}

impl<const L: usize, F: LaneForces<L>, R: LaneRoad<L>> System<'_, L, F, R> {
    /// The suspension's forces at the zero state, which [`System::forcing`] takes: they
    /// do not change from step to step, so the kernel forms them once.
    #[inline(always)]
    fn rest(&self) -> (Lanes<L>, Lanes<L>) {
        // The zero state's deflection and rate, `0 - 0`, are +0 exactly.
        let zero = Lanes::splat(0.0);
        self.forces.suspension_parts(zero, zero)
    }

    /// The wheel's component of the forcing `f(u, 0)` for road `u`, given the
    /// suspension's forces at the zero state ([`System::rest`]): the operations of
    /// [`System::point`] at the zero state.
    #[inline(always)]
    fn forcing(&self, rest: (Lanes<L>, Lanes<L>), u: RoadLanes<L>) -> Lanes<L> {
        self.point_with(rest, u.0, u.1, &[Lanes::splat(0.0); 4]).0[3]
    }
}

impl<const L: usize, F: LaneForces<L>, R: LaneRoad<L>> System<'_, L, F, R> {
    /// A folded step from `y` with the wheel's forcing `g_a` at its start and the road
    /// at its middle and end: the new state and the forcing at the end.
    ///
    /// A method, not a closure in the kernel: a closure called from two places stayed
    /// an out-of-line function built without the kernel's instruction set (its
    /// products-plus-sums became library calls, at a tenth of the rate).
    #[inline(always)]
    fn folded_step(
        &self,
        f: &FoldedLanes<L>,
        rest: (Lanes<L>, Lanes<L>),
        y: &State<L>,
        g_a: Lanes<L>,
        (mid, end): (RoadLanes<L>, RoadLanes<L>),
    ) -> (State<L>, Lanes<L>) {
        let (g_h, g_b) = (self.forcing(rest, mid), self.forcing(rest, end));
        (f.step::<F::Arith>(y, g_a, g_h, g_b), g_b)
    }
}

/// How many of the leading steps of `steps` surely pass the folded step's test, `|h -
/// dt| <= FOLD_TOLERANCE dt` for the step `h` between two computed grid times: every
/// step but the last when the rounding of the times, a few ulp of the largest, is far
/// inside that tolerance; none otherwise (each step is then tested).
///
/// A grid time `t0 + k dt` is rounded twice, each time by at most half an ulp of a value
/// no larger than `|t0| + |t_end|`, so a step between two of them is off `dt` by at most
/// three such ulp; eight is the margin taken. The last step ends at `t_end` itself and
/// may be shorter: it is always tested.
fn nominal_steps(steps: &OutputGrid) -> usize {
    let n = steps.len() - 1;
    let scale = steps.start().abs() + steps.end().abs();
    if 8.0 * f64::EPSILON * scale <= FOLD_TOLERANCE * steps.step() {
        n.saturating_sub(1)
    } else {
        0
    }
}

/// `y + h k`.
#[inline(always)]
fn axpy<const L: usize, M: MulAdd>(y: &State<L>, h: Lanes<L>, k: &State<L>) -> State<L> {
    let mut o = *y;
    for i in 0..4 {
        o[i] = M::mul_add(h, k[i], o[i]);
    }
    o
}

/// Where a lane's road jumps relative to the step grid, found as the scalar solver finds
/// it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Event {
    /// No jump in the run.
    None,
    /// Strictly inside step `k`, at time `t`: the step is split there.
    Split(usize, f64),
    /// At time `t` on the end of step `k` (to within rounding): that step's last stage
    /// sees the left limit, the next step starts from the right limit.
    Clamp(usize, f64),
}

impl Event {
    /// The step the event falls in (`usize::MAX` for none).
    pub(crate) fn step(&self) -> usize {
        match *self {
            Event::None => usize::MAX,
            Event::Split(k, _) | Event::Clamp(k, _) => k,
        }
    }
}

/// Half-width of the margins at the run's ends, relative to its largest time `max(|t0|,
/// |t_end|, 1 s)`, within which a road's jump is ignored: it would leave a part of a
/// step a few rounding errors long, whose stages mean nothing, so the road is taken as
/// it is at the ends. (The scalar solvers' margins differ: [`qcar::solver::Rk4`] drops
/// only jumps within a few ulp of an end, `solver::segments`, and
/// [`qcar::propagator::Exact`] clamps its last step to a jump within [`STEP_TOLERANCE`]
/// of the end.)
pub(crate) const END_TOLERANCE: f64 = 1e-12;

/// How close to a step's end a jump counts as on it, relative to `max(|t_end|, 1 s)`: the
/// tolerance of [`qcar::solver::Rk4`] and [`qcar::propagator::Exact`] (`tol` in
/// `Rk4::solve_with` and `Exact::solve`), which the kernels share so as to give their
/// results bit for bit. A jump
/// within it of a step's end, on either side, clamps that step (its end sees the road's
/// left limit, the next step starts from the right limit) rather than splitting off a
/// part of a few rounding errors; a jump further inside splits the step there. It is
/// some thousands of ulp of `t_end`: more than the rounding of computed step ends and
/// jump times (`distance / speed`), far less than any step.
pub(crate) const STEP_TOLERANCE: f64 = 1e-12;

/// Where each lane's road jumps on `steps` (each lane's road has at most one jump), as
/// the scalar solvers find it: jumps in the margins at the run's ends
/// ([`END_TOLERANCE`]) are ignored, the others located with [`STEP_TOLERANCE`].
pub(crate) fn road_events<const L: usize, R: LaneRoad<L>>(
    road: &R,
    steps: &OutputGrid,
) -> [Event; L] {
    let (t0, t_end) = (steps.start(), steps.end());
    let end_tol = END_TOLERANCE * t_end.abs().max(t0.abs()).max(1.0);
    let step_tol = STEP_TOLERANCE * t_end.abs().max(1.0);
    let mut events = [Event::None; L];
    for (i, e) in events.iter_mut().enumerate() {
        if let Some(d) = road.discontinuity(i, t0, t_end) {
            if d > t0 + end_tol && d < t_end - end_tol {
                *e = locate(steps, d, step_tol);
            }
        }
    }
    events
}

/// Locate discontinuity `d` (already known to lie inside the run, clear of its end
/// margins) on `steps`, with the tests of [`qcar::solver::Rk4`]: `tol` is
/// [`STEP_TOLERANCE`] scaled to the run.
fn locate(steps: &OutputGrid, d: f64, tol: f64) -> Event {
    let n = steps.len() - 1;
    let guess = ((d - steps.start()) / steps.step()).floor();
    let mut k = if guess.is_finite() && guess > 2.0 {
        (guess as usize - 2).min(n.saturating_sub(1))
    } else {
        0
    };
    // The guess may be one or two late after rounding; step back to be safe.
    while k > 0 && steps.time(k) >= d - tol {
        k -= 1;
    }
    while k < n {
        let t_b = steps.time(k + 1);
        if d < t_b - tol {
            return Event::Split(k, d);
        }
        if (d - t_b).abs() <= tol {
            return Event::Clamp(k, d);
        }
        k += 1;
    }
    Event::None
}

/// Where the RK4 kernel keeps the values it carries from one step to the next: in
/// registers, or in memory.
///
/// In registers, a carried array of lanes saves a store and a reload at every step, but
/// LLVM may split it into scalars and reassemble it at a cost of many shuffles, or
/// schedule the step worse. Which way is faster depends on the kernel and the
/// instruction set, so each [`crate::target::Target`] chooses, by measurement
/// (`qcar bench-batch` on each instruction set and model; see docs/performance.md).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Carry {
    /// The state under the linear laws with the bilateral tyre.
    pub linear_state: bool,
    /// The state under the linear laws with the unilateral tyre.
    pub unilateral_state: bool,
    /// The linear model's wheel forcing at the step's start (for the folded step; the
    /// bilateral tyre only).
    pub forcing: bool,
    /// The state under the polynomial laws, with either tyre.
    pub polynomial_state: bool,
}

/// Run `L` cases from rest over `steps` (every step end is an output sample), given
/// their static wheel loads; `carry` says where the carried values live.
#[inline(always)]
pub(crate) fn run<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
    sys: &System<'_, L, F, R>,
    steps: &OutputGrid,
    weighting: Option<&Weighting>,
    static_load: &[f64; L],
    carry: Carry,
) -> Outcome<L> {
    // The linear lanes are bound by throughput, the polynomial ones by latency: see
    // `Accumulator` for the two ways to filter.
    if F::LINEAR {
        run_with::<L, F, R, BLOCK>(sys, steps, weighting, static_load, carry)
    } else {
        run_with::<L, F, R, 0>(sys, steps, weighting, static_load, carry)
    }
}

#[inline(always)]
fn run_with<const L: usize, F: LaneForces<L>, R: LaneRoad<L>, const HOLD: usize>(
    sys: &System<'_, L, F, R>,
    steps: &OutputGrid,
    weighting: Option<&Weighting>,
    static_load: &[f64; L],
    carry: Carry,
) -> Outcome<L> {
    let t0 = steps.start();
    let n = steps.len() - 1;
    let events: [Event; L] = road_events(sys.road, steps);
    let mut next_event = events.iter().map(Event::step).min().unwrap_or(usize::MAX);

    let mut acc = CacheAligned(Accumulator::<L, HOLD, F::Arith>::new(weighting));
    // A value of its own, never referred to from outside the loop (see `Running`).
    let mut running = Running::new();
    let mut y = CacheAligned::<State<L>>([Lanes::splat(0.0); 4]);
    let mut cursor = sys.road.cursor(steps);
    // The road at the current step's start: the previous step's end value, as the scalar
    // solver reuses it.
    let mut road_a = CacheAligned(sys.road.at(Lanes::splat(t0)));
    // Kept in memory in every kernel (see `Carry`): in registers it was split into
    // scalars.
    keep_in_memory(&mut road_a);
    let h_nominal = steps.step();
    // The linear model's folded step (compiled out for the others, the unilateral tyre
    // included, whose clamp makes the equations non-affine), used where the scalar
    // solver uses it: full steps clear of any jump.
    let folded = if F::AFFINE {
        Some(FoldedLanes::new(sys, road_a.0, h_nominal))
    } else {
        None
    };
    // The folded step's wheel forcing at the current step's start: the previous step's
    // end value, carried as the road is (dead, and compiled out, for the other models).
    let rest = sys.rest();
    let mut g_a = CacheAligned(sys.forcing(rest, road_a.0));
    // Steps known to pass the folded step's test without computing it (see
    // `nominal_steps`): on a shared road's table the step's times are then not needed.
    let nominal = nominal_steps(steps);
    let state_in_registers = if F::LINEAR && F::CAN_LEAVE_ROAD {
        carry.unilateral_state
    } else if F::LINEAR {
        carry.linear_state
    } else {
        carry.polynomial_state
    };
    if !state_in_registers {
        keep_in_memory(&mut y);
    }
    if F::AFFINE && !carry.forcing {
        keep_in_memory(&mut g_a);
    }
    for k in 0..n {
        let t_a = steps.time(k);
        let t_b = steps.time(k + 1);
        let (k1, sample) = sys.sample_at(road_a.0 .0, road_a.0 .1, &y.0);
        acc.0.push(&mut running, &sample);
        // The linear model's regular steps on their own path, whose times are read only
        // where the road reads them (a shared road's table does not): on the path below,
        // they were formed at every step for its tests.
        if let Some(f) = folded.as_ref().filter(|_| k < nominal && k != next_event) {
            let th = (t_a + 0.5 * (t_b - t_a)).min(t_b);
            let (mid, end) = sys.road.advance(&mut cursor, k, t_a, th, t_b);
            (y.0, g_a.0) = sys.folded_step(f, rest, &y.0, g_a.0, (mid, end));
            road_a.0 = end;
            continue;
        }
        if k != next_event {
            let h = t_b - t_a;
            let th = (t_a + 0.5 * h).min(t_b);
            let (mid, end) = sys.road.advance(&mut cursor, k, t_a, th, t_b);
            y.0 = match &folded {
                Some(f) if (h - h_nominal).abs() <= FOLD_TOLERANCE * h_nominal => {
                    let y_b;
                    (y_b, g_a.0) = sys.folded_step(f, rest, &y.0, g_a.0, (mid, end));
                    y_b
                }
                _ => {
                    if F::AFFINE {
                        g_a.0 = sys.forcing(rest, end);
                    }
                    sys.step_with(&y.0, &k1, Lanes::splat(h), mid, end)
                }
            };
            road_a.0 = end;
        } else {
            // The slopes formed again, not kept from the sample: kept, they were stored
            // at every step for this rare call. By value: a reference would keep the
            // state in memory at every step.
            let k1 = sys.forces_at(road_a.0 .0, road_a.0 .1, &y.0).0;
            y.0 = event_step_pair(sys, &events, k, t_a, t_b, y.0, k1);
            // The right limit: at the step's end, or just after it for a jump that
            // rounding put there (as the scalar solver takes it).
            let t_right = Lanes::from_fn(|i| match events[i] {
                Event::Clamp(j, d) if j == k => t_b.max(d),
                _ => t_b,
            });
            road_a.0 = sys.road.at(t_right);
            if F::AFFINE {
                g_a.0 = sys.forcing(rest, road_a.0);
            }
            sys.road.resync(&mut cursor, k + 1, t_b);
            next_event = events
                .iter()
                .map(Event::step)
                .filter(|&j| j > k)
                .min()
                .unwrap_or(usize::MAX);
        }
    }
    acc.0.push(
        &mut running,
        &sys.sample_at(road_a.0 .0, road_a.0 .1, &y.0).1,
    );
    acc.0
        .outcome(running, static_load, F::CAN_LEAVE_ROAD, ABSURD_STATE)
}

/// A value starting on a cache line (64 bytes), for what a kernel keeps in its stack
/// frame from step to step (the state, the road at a step's start, the forcing, the
/// metrics' running values).
///
/// A lane vector is an array of `f64`, aligned to 8 bytes only, so without this its
/// place in the frame decides whether each of its loads and stores spans two cache lines,
/// and the frame lies wherever the calling thread's stack put it: unaligned, a two-core
/// sweep took more CPU time per case than a one-core one (see docs/performance.md).
#[repr(C, align(64))]
pub(super) struct CacheAligned<T>(pub T);

/// Keep a value carried from step to step in memory rather than in registers (see
/// [`Carry`]).
#[inline(always)]
fn keep_in_memory<T>(v: &mut T) {
    std::hint::black_box(v);
}

/// Step `k` for a set of lanes of which some meet their road's discontinuity in it.
///
/// Out of line (rare, and large), so compiled without the entry point's instruction set:
/// it steps with the unfused laws ([`LaneForces::unfused`]), since a fused multiply-add
/// would be a library call here.
#[inline(never)]
fn event_step_pair<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
    sys: &System<'_, L, F, R>,
    events: &[Event; L],
    k: usize,
    t_a: f64,
    t_b: f64,
    y: State<L>,
    k1: State<L>,
) -> State<L> {
    let forces = sys.forces.unfused();
    let sys = &System {
        forces: &forces,
        road: sys.road,
        inv_ms: sys.inv_ms,
        inv_mus: sys.inv_mus,
    };
    // First part: up to the jump for split lanes, the whole step for the others.
    let h_full = t_b - t_a;
    let mut h1 = [h_full; L];
    let mut end1 = [t_b; L];
    let mut max1 = [t_b; L];
    let mut t2 = [t_b; L];
    let mut any_split = false;
    for i in 0..L {
        match events[i] {
            Event::Split(j, d) if j == k => {
                h1[i] = d - t_a;
                end1[i] = d;
                max1[i] = d.next_down();
                t2[i] = d;
                any_split = true;
            }
            Event::Clamp(j, d) if j == k => max1[i] = t_b.min(d).next_down(),
            _ => {}
        }
    }
    let (h1, end1, max1, t2) = (Lanes(h1), Lanes(end1), Lanes(max1), Lanes(t2));
    let t_a = Lanes::splat(t_a);
    let th = (t_a + 0.5 * h1).min(max1);
    let tf = end1.min(max1);
    let y1 = sys.step(&y, &k1, h1, th, tf);
    if !any_split {
        return y1;
    }
    // Second part: from the jump to the step's end; a step of zero length elsewhere.
    let t_b = Lanes::splat(t_b);
    let y2 = sys.step_from(t2, t_b, &y1, t_b);
    // A zero-length step is exact in exact arithmetic but not necessarily in floating
    // point when a derivative is not finite; keep the first part's state there.
    let split = Mask(std::array::from_fn(
        |i| matches!(events[i], Event::Split(j, _) if j == k),
    ));
    let mut o = y1;
    for i in 0..4 {
        o[i] = Lanes::select(split, y2[i], y1[i]);
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every step `nominal_steps` vouches for passes the folded step's test as the loop
    /// would compute it.
    fn vouched_steps_pass(steps: &OutputGrid) -> usize {
        let m = nominal_steps(steps);
        let dt = steps.step();
        for k in 0..m {
            let h = steps.time(k + 1) - steps.time(k);
            assert!(
                (h - dt).abs() <= FOLD_TOLERANCE * dt,
                "step {k} of {steps:?}"
            );
        }
        m
    }

    #[test]
    fn nominal_steps_vouch_only_for_steps_that_pass_the_test() {
        // All steps but the last, which is tested as it comes.
        let study = OutputGrid::new(0.0, 5.0, 0.005);
        assert_eq!(vouched_steps_pass(&study), study.len() - 2);
        // A shorter last step is left to the test, which it fails.
        let short = OutputGrid::new(0.0, 1.0025, 0.005);
        let m = vouched_steps_pass(&short);
        assert_eq!(m, short.len() - 2);
        let last = short.time(m + 1) - short.time(m);
        assert!((last - 0.005).abs() > FOLD_TOLERANCE * 0.005);
        // Far from zero the bound still holds for a coarse enough step.
        let late = OutputGrid::new(1000.0, 1010.0, 0.01);
        assert_eq!(vouched_steps_pass(&late), late.len() - 2);
        // Where rounding could reach the tolerance, every step is tested.
        let far = OutputGrid::new(1e9, 1e9 + 1.0, 1e-3);
        assert_eq!(nominal_steps(&far), 0);
        // A single step: none to vouch for.
        assert_eq!(nominal_steps(&OutputGrid::new(0.0, 0.01, 0.01)), 0);
    }
}

//! The exact discrete-time propagator of the linear model ([`qcar::propagator`]), for
//! `L` cases at once: each lane carries its own transition matrix and road weights.
//!
//! Per step the road is read once, at the step's end (the value is reused as the next
//! step's start); metrics are sampled exactly as in the RK4 kernel. A lane whose road
//! jumps strictly inside a step propagates that one step in two parts, on its own.

use crate::forces::LaneForces;
use crate::metrics::{Accumulator, Outcome, Running, Weighting, BLOCK};
use crate::rk4::{road_events, CacheAligned, Event, System};
use crate::road::{LaneRoad, RoadLanes};
use qcar::model::QuarterCar;
use qcar::problem::ABSURD_STATE;
use qcar::propagator::{augmented, exp_lanes, Propagator};
use qcar::simd::lanes::{Lanes, Mask, MulAdd};
use qcar::solver::OutputGrid;

/// One propagator per lane in structure-of-arrays form.
struct Packed<const L: usize> {
    phi: [[Lanes<L>; 4]; 4],
    g0: [Lanes<L>; 4],
    g1: [Lanes<L>; 4],
}

impl<const L: usize> Packed<L> {
    /// The propagators of `cars` over `h`, computed across lanes with the same
    /// operations as [`Propagator::new`].
    ///
    /// Inlined, so that the matrix exponential is compiled with the instruction set of
    /// the kernel that calls it: out of line it is built for the baseline, and took a
    /// quarter of an AVX2 run.
    #[inline(always)]
    fn new(cars: &[QuarterCar; L], h: f64) -> Self {
        let e = exp_lanes(&augmented::<L>(cars, h));
        Self {
            phi: std::array::from_fn(|r| std::array::from_fn(|c| e[r][c])),
            g0: std::array::from_fn(|r| e[r][4] - e[r][5] / h),
            g1: std::array::from_fn(|r| e[r][5] / h),
        }
    }

    /// Step `k` of `steps`, clear of any jump, from `y` with the road `r_a` at its
    /// start: the new state and the road at its end. The times are formed here, not
    /// before the branch to it: a shared road's table does not read them. (A method,
    /// not a closure in the kernel: a closure may stay an out-of-line function built
    /// without the kernel's instruction set.)
    #[inline(always)]
    fn regular<M: MulAdd, R: LaneRoad<L>>(
        &self,
        road: &R,
        cursor: &mut R::Cursor,
        steps: &OutputGrid,
        k: usize,
        y: &[Lanes<L>; 4],
        r_a: Lanes<L>,
    ) -> ([Lanes<L>; 4], RoadLanes<L>) {
        let t_a = steps.time(k);
        let t_b = steps.time(k + 1);
        let th = (t_a + 0.5 * (t_b - t_a)).min(t_b);
        let road_b = road.advance(cursor, k, t_a, th, t_b).1;
        (self.apply::<M>(y, r_a, road_b.0), road_b)
    }

    /// [`Propagator::apply`], lane by lane, in the same order of operations, its
    /// products-plus-sums formed by `M` (under [`qcar::simd::lanes::Separate`] bit for
    /// bit the scalar sums).
    #[inline(always)]
    fn apply<M: MulAdd>(&self, y: &[Lanes<L>; 4], r0: Lanes<L>, r1: Lanes<L>) -> [Lanes<L>; 4] {
        let p = &self.phi;
        // A plain loop, not `array::from_fn`: that may stay an out-of-line call, compiled
        // without the instruction set of the kernel that calls it.
        let mut o = *y;
        for (i, o) in o.iter_mut().enumerate() {
            let mut sum = p[i][0] * y[0];
            for j in 1..4 {
                sum = M::mul_add(p[i][j], y[j], sum);
            }
            sum = M::mul_add(self.g0[i], r0, sum);
            *o = M::mul_add(self.g1[i], r1, sum);
        }
        o
    }
}

/// Run `L` linear cases from rest over `steps`.
#[inline(always)]
pub(crate) fn run<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
    sys: &System<'_, L, F, R>,
    cars: &[QuarterCar; L],
    steps: &OutputGrid,
    weighting: Option<&Weighting>,
) -> Outcome<L> {
    let (t0, t_end) = (steps.start(), steps.end());
    let n = steps.len() - 1;
    let h = steps.step();
    let main = Packed::new(cars, h);
    let h_last = t_end - steps.time(n.saturating_sub(1));
    let last = ((h_last - h).abs() > 1e-12 * h).then(|| Packed::new(cars, h_last));
    let events: [Event; L] = road_events(sys.road, steps);
    // The next step in which some lane's road jumps, so that other steps test one index.
    let next_after = |k: Option<usize>| {
        events
            .iter()
            .map(Event::step)
            .filter(|&j| k.is_none_or(|k| j > k))
            .min()
            .unwrap_or(usize::MAX)
    };
    let mut next_event = next_after(None);

    let mut acc = CacheAligned(Accumulator::<L, BLOCK>::new(weighting));
    // A value of its own, never referred to from outside the loop (see `Running`).
    let mut running = Running::new();
    let mut y = [Lanes::splat(0.0); 4];
    let mut road_a = sys.road.at(Lanes::splat(t0));
    let mut cursor = sys.road.cursor(steps);
    for k in 0..n {
        let (r_a, rate_a) = road_a;
        acc.0.push(&mut running, &sys.sample_at(r_a, rate_a, &y).1);
        // The last step's propagator is chosen off the main path: chosen at every step,
        // it was a select of all its entries.
        if k != next_event && k + 1 < n {
            (y, road_a) = main.regular::<F::Arith, _>(sys.road, &mut cursor, steps, k, &y, r_a);
            continue;
        }
        let p = match &last {
            Some(p) if k + 1 == n => p,
            _ => &main,
        };
        if k != next_event {
            (y, road_a) = p.regular::<F::Arith, _>(sys.road, &mut cursor, steps, k, &y, r_a);
            continue;
        }
        let t_a = steps.time(k);
        let t_b = steps.time(k + 1);
        let road_b = sys.road.at(Lanes::splat(t_b));
        sys.road.resync(&mut cursor, k + 1, t_b);
        next_event = next_after(Some(k));
        let y_before = y;
        // A lane clamped at the step's end sees the road's left limit there.
        let left = sys.road.at(Lanes::splat(t_b.next_down())).0;
        let clamp = Mask(std::array::from_fn(
            |i| matches!(events[i], Event::Clamp(j, _) if j == k),
        ));
        let r_b = Lanes::select(clamp, left, road_b.0);
        y = p.apply::<F::Arith>(&y, r_a, r_b);
        for (i, e) in events.iter().enumerate() {
            if let Event::Split(j, d) = *e {
                if j == k {
                    split_lane(sys, &cars[i], i, t_a, d, t_b, &y_before, &mut y);
                }
            }
        }
        road_a = road_b;
    }
    acc.0
        .push(&mut running, &sys.sample_at(road_a.0, road_a.1, &y).1);
    let static_load: [f64; L] = std::array::from_fn(|i| cars[i].static_wheel_load());
    acc.0.outcome(running, &static_load, false, ABSURD_STATE)
}

/// Lane `i` over `[t_a, t_b]` in two parts split at its road's jump `d`, as
/// [`qcar::propagator::Exact::solve`] does.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn split_lane<const L: usize, F: LaneForces<L>, R: LaneRoad<L>>(
    sys: &System<'_, L, F, R>,
    car: &QuarterCar,
    i: usize,
    t_a: f64,
    d: f64,
    t_b: f64,
    before: &[Lanes<L>; 4],
    y: &mut [Lanes<L>; 4],
) {
    let r = |t: f64| sys.road.at(Lanes::splat(t)).0 .0[i];
    let y0 = [
        before[0].0[i],
        before[1].0[i],
        before[2].0[i],
        before[3].0[i],
    ];
    let y1 = Propagator::new(car, d - t_a).apply(&y0, r(t_a), r(d.next_down()));
    let y2 = Propagator::new(car, t_b - d).apply(&y1, r(d), r(t_b));
    for c in 0..4 {
        y[c].0[i] = y2[c];
    }
}

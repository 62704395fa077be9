//! Roads for `L` cases at once.
//!
//! A [`LaneRoad`] gives elevation and rate of every lane's road at per-lane times. The
//! sine and step roads are evaluated in registers ([`SineLanes`], [`StepLanes`]); any
//! other [`Road`] is served by [`ScalarLanes`], which asks each lane's road in turn.
//! A road that many cases of a batch share, of any kind, is evaluated once for all of
//! them at every stage time of the step grid ([`RoadTable`]) and read back by
//! [`TableLanes`].

use qcar::road::{BuiltRoad, Road, Sine, Step};
use qcar::simd::lanes::Lanes;
use qcar::simd::trig;
use qcar::solver::OutputGrid;
use std::sync::{Arc, Mutex};

/// Elevation and rate of `L` roads, as a pair of lanes.
pub type RoadLanes<const L: usize> = (Lanes<L>, Lanes<L>);

/// Elevation and rate of `L` roads.
pub trait LaneRoad<const L: usize> {
    /// What a road remembers from one step to the next (see [`LaneRoad::advance`]).
    type Cursor;

    /// `(r(t), r'(t))` lane by lane; right-continuous like [`Road`].
    fn at(&self, t: Lanes<L>) -> RoadLanes<L>;

    /// A cursor for stepping along `steps` from its start.
    fn cursor(&self, steps: &OutputGrid) -> Self::Cursor;

    /// The road at the mid time `th` and the end `t_b` of regular step `k` (from
    /// `t_a`), the same for every lane. By default [`LaneRoad::at`] at both times; a
    /// road may instead carry values along with its cursor.
    #[inline(always)]
    fn advance(
        &self,
        _cursor: &mut Self::Cursor,
        _k: usize,
        _t_a: f64,
        th: f64,
        t_b: f64,
    ) -> (RoadLanes<L>, RoadLanes<L>) {
        (self.at(Lanes::splat(th)), self.at(Lanes::splat(t_b)))
    }

    /// Re-anchor the cursor at the start `t` of step `k` after a step taken without it.
    fn resync(&self, _cursor: &mut Self::Cursor, _k: usize, _t: f64) {}

    /// The time inside `(t0, t1)` where lane `lane`'s road jumps, if any. The batch engine
    /// handles at most one per lane (every road kind so far has at most one).
    fn discontinuity(&self, lane: usize, t0: f64, t1: f64) -> Option<f64>;
}

/// `A sin(w t)` per lane, with [`trig::sin_cos`].
#[derive(Debug, Clone, Copy)]
pub struct SineLanes<const L: usize> {
    amplitude: Lanes<L>,
    omega: Lanes<L>,
    amplitude_omega: Lanes<L>,
}

impl<const L: usize> SineLanes<L> {
    /// The roads of `roads`, one per lane. Only valid while `|w t|` stays within
    /// [`trig::MAX_ARGUMENT`]; see [`SineLanes::fits`].
    pub fn new(roads: &[Sine; L]) -> Self {
        Self {
            amplitude: Lanes::from_fn(|i| roads[i].amplitude),
            omega: Lanes::from_fn(|i| roads[i].omega),
            // The scalar road computes `A * w * cos(w t)` as `(A * w) * cos(w t)`.
            amplitude_omega: Lanes::from_fn(|i| roads[i].amplitude * roads[i].omega),
        }
    }

    /// `true` when the vector sine is accurate for `road` up to time `t_end`.
    pub fn fits(road: &Sine, t_end: f64) -> bool {
        (road.omega * t_end).abs() <= trig::MAX_ARGUMENT
    }
}

/// The sine road's cursor: `sin(w t)`, `cos(w t)` at the current step's end.
#[derive(Debug, Clone, Copy)]
pub struct SineCursor<const L: usize> {
    s: Lanes<L>,
    c: Lanes<L>,
}

impl<const L: usize> SineLanes<L> {
    #[inline(always)]
    fn scale(&self, s: Lanes<L>, c: Lanes<L>) -> RoadLanes<L> {
        (self.amplitude * s, self.amplitude_omega * c)
    }
}

impl<const L: usize> LaneRoad<L> for SineLanes<L> {
    type Cursor = SineCursor<L>;

    #[inline(always)]
    fn at(&self, t: Lanes<L>) -> RoadLanes<L> {
        let (s, c) = trig::sin_cos(self.omega * t);
        self.scale(s, c)
    }

    fn cursor(&self, steps: &OutputGrid) -> SineCursor<L> {
        let (s, c) = trig::sin_cos(self.omega * steps.start());
        SineCursor { s, c }
    }

    /// A fresh [`trig::sin_cos`] at the step's middle and end: the same kernel, on the
    /// same arguments, as the scalar [`Sine`] road, so the lanes see bit-identical road
    /// values and reproduce single runs exactly. (Angle addition between evaluations was
    /// faster, but its rounding, amplified by the non-linear cars, broke the 1e-12
    /// agreement with single runs.)
    #[inline(always)]
    fn advance(
        &self,
        cur: &mut SineCursor<L>,
        _k: usize,
        _t_a: f64,
        th: f64,
        t_b: f64,
    ) -> (RoadLanes<L>, RoadLanes<L>) {
        let mid = trig::sin_cos(self.omega * Lanes::splat(th));
        let end = trig::sin_cos(self.omega * Lanes::splat(t_b));
        (cur.s, cur.c) = end;
        (self.scale(mid.0, mid.1), self.scale(end.0, end.1))
    }

    fn resync(&self, cur: &mut SineCursor<L>, _k: usize, t: f64) {
        (cur.s, cur.c) = trig::sin_cos(self.omega * Lanes::splat(t));
    }

    fn discontinuity(&self, _lane: usize, _t0: f64, _t1: f64) -> Option<f64> {
        None
    }
}

/// A step of height `h` at time `t0` per lane.
#[derive(Debug, Clone, Copy)]
pub struct StepLanes<const L: usize> {
    height: Lanes<L>,
    time: Lanes<L>,
}

impl<const L: usize> StepLanes<L> {
    /// The roads of `roads`, one per lane.
    pub fn new(roads: &[Step; L]) -> Self {
        Self {
            height: Lanes::from_fn(|i| roads[i].height),
            time: Lanes::from_fn(|i| roads[i].time),
        }
    }
}

impl<const L: usize> LaneRoad<L> for StepLanes<L> {
    type Cursor = ();
    fn cursor(&self, _steps: &OutputGrid) {}
    #[inline(always)]
    fn at(&self, t: Lanes<L>) -> RoadLanes<L> {
        (
            Lanes::select(t.ge(self.time), self.height, Lanes::splat(0.0)),
            Lanes::splat(0.0),
        )
    }
    fn discontinuity(&self, lane: usize, t0: f64, t1: f64) -> Option<f64> {
        let d = self.time.0[lane];
        (d > t0 && d < t1).then_some(d)
    }
}

/// Any [`Road`], one per lane, evaluated lane by lane through the trait.
#[derive(Debug, Clone, Copy)]
pub struct ScalarLanes<'a, R: Road, const L: usize> {
    roads: [&'a R; L],
}

impl<'a, R: Road, const L: usize> ScalarLanes<'a, R, L> {
    /// The roads, one per lane.
    pub fn new(roads: [&'a R; L]) -> Self {
        Self { roads }
    }
}

impl<R: Road, const L: usize> LaneRoad<L> for ScalarLanes<'_, R, L> {
    type Cursor = ();
    fn cursor(&self, _steps: &OutputGrid) {}
    #[inline(always)]
    fn at(&self, t: Lanes<L>) -> RoadLanes<L> {
        (
            Lanes::from_fn(|i| self.roads[i].elevation(t.0[i])),
            Lanes::from_fn(|i| self.roads[i].rate(t.0[i])),
        )
    }
    fn discontinuity(&self, lane: usize, t0: f64, t1: f64) -> Option<f64> {
        self.roads[lane].discontinuities(t0, t1).first().copied()
    }
}

/// One road's elevation and rate at the stage times of every regular step of a grid,
/// computed once and shared by every case that drives over it.
///
/// The times are those [`qcar::solver::Rk4`] evaluates the road at: for step `k` from
/// `t_a` to `t_b`, the mid stage `min(t_a + h/2, t_b)` with `h = t_b - t_a`, and the end
/// `t_b`. The values are the road's own ([`Road::sample`]), so lanes reading them see
/// exactly what a single run sees.
#[derive(Debug, Clone)]
pub struct RoadTable<'a> {
    road: &'a BuiltRoad,
    /// `(r, r')` at the mid stage of step `k`.
    mid: Values,
    /// `(r, r')` at the end of step `k`.
    end: Values,
}

/// A table's values, shared with [`TableCache`].
type Values = Arc<[(f64, f64)]>;

impl<'a> RoadTable<'a> {
    /// Tabulate `road` over `steps`.
    pub fn new(road: &'a BuiltRoad, steps: &OutputGrid) -> Self {
        let n = steps.len() - 1;
        let mut mid = Vec::with_capacity(n);
        let mut end = Vec::with_capacity(n);
        for k in 0..n {
            let t_a = steps.time(k);
            let t_b = steps.time(k + 1);
            let h = t_b - t_a;
            let th = (t_a + 0.5 * h).min(t_b);
            let [m, e] = road.sample2([th, t_b]);
            mid.push(m);
            end.push(e);
        }
        Self {
            road,
            mid: mid.into(),
            end: end.into(),
        }
    }

    /// Bytes of the tabulated values.
    fn bytes(&self) -> usize {
        table_bytes(&self.mid, &self.end)
    }
}

/// Bytes of the values of a table.
fn table_bytes(mid: &[(f64, f64)], end: &[(f64, f64)]) -> usize {
    std::mem::size_of_val(mid) + std::mem::size_of_val(end)
}

/// The [`RoadTable`]s of recent batch runs on one step grid, kept so that the many runs
/// of a sweep (one per slice of cases, most on the same road) tabulate a road once
/// rather than once a run: a table of the default 1000 steps costs about as much as
/// twenty linear cases.
///
/// Bounded: at most [`TableCache::MAX_TABLES`] tables and [`TableCache::MAX_BYTES`] of
/// values; a table that would go past either empties the cache first (as the sweep's
/// road store does), and one larger than the whole budget is never kept. A kept road
/// holds its profile, if it has one, by reference (shared with the cases, not copied).
#[derive(Default)]
pub struct TableCache {
    tables: Mutex<Vec<(BuiltRoad, Values, Values)>>,
}

impl std::fmt::Debug for TableCache {
    // The roads and their values would be thousands of numbers.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TableCache")
            .field("tables", &self.len())
            .finish()
    }
}

impl TableCache {
    /// Most tables kept.
    pub const MAX_TABLES: usize = 64;
    /// Most bytes of tabulated values kept.
    pub const MAX_BYTES: usize = 64 << 20;

    /// The table of `road` over `steps` (which must be the grid of every call on this
    /// cache): the one kept, else tabulated now and kept.
    pub fn get<'a>(&self, road: &'a BuiltRoad, steps: &OutputGrid) -> RoadTable<'a> {
        // A poisoned lock (a panic elsewhere while holding it) only loses the cache.
        if let Ok(tables) = self.tables.lock() {
            if let Some((_, mid, end)) = tables.iter().find(|(r, _, _)| r == road) {
                return RoadTable {
                    road,
                    mid: Arc::clone(mid),
                    end: Arc::clone(end),
                };
            }
        }
        // Tabulated outside the lock: another thread may tabulate the same road
        // meanwhile, and both tables are the same values.
        let table = RoadTable::new(road, steps);
        let bytes = table.bytes();
        if let Ok(mut tables) = self.tables.lock() {
            let kept: usize = tables.iter().map(|(_, m, e)| table_bytes(m, e)).sum();
            if bytes <= Self::MAX_BYTES && !tables.iter().any(|(r, _, _)| r == road) {
                if tables.len() >= Self::MAX_TABLES || kept + bytes > Self::MAX_BYTES {
                    tables.clear();
                }
                tables.push((road.clone(), Arc::clone(&table.mid), Arc::clone(&table.end)));
            }
        }
        table
    }

    /// Number of tables kept.
    pub fn len(&self) -> usize {
        self.tables.lock().map_or(0, |t| t.len())
    }

    /// `true` when no table is kept.
    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A [`RoadTable`] shared by every lane of a group: regular steps read the table (one
/// broadcast per value), anything else (the first sample, steps split by a jump) asks
/// the road itself.
#[derive(Debug, Clone, Copy)]
pub struct TableLanes<'t, 'a, const L: usize> {
    table: &'t RoadTable<'a>,
}

impl<'t, 'a, const L: usize> TableLanes<'t, 'a, L> {
    /// Every lane on `table`'s road.
    pub fn new(table: &'t RoadTable<'a>) -> Self {
        Self { table }
    }
}

impl<const L: usize> LaneRoad<L> for TableLanes<'_, '_, L> {
    type Cursor = ();
    fn cursor(&self, _steps: &OutputGrid) {}
    #[inline(always)]
    fn at(&self, t: Lanes<L>) -> RoadLanes<L> {
        let road = self.table.road;
        let v: [(f64, f64); L] = std::array::from_fn(|i| road.sample(t.0[i]));
        (Lanes::from_fn(|i| v[i].0), Lanes::from_fn(|i| v[i].1))
    }
    #[inline(always)]
    fn advance(
        &self,
        _cursor: &mut (),
        k: usize,
        _t_a: f64,
        _th: f64,
        _t_b: f64,
    ) -> (RoadLanes<L>, RoadLanes<L>) {
        let splat = |(r, rate): (f64, f64)| (Lanes::splat(r), Lanes::splat(rate));
        (splat(self.table.mid[k]), splat(self.table.end[k]))
    }
    fn discontinuity(&self, _lane: usize, t0: f64, t1: f64) -> Option<f64> {
        self.table.road.discontinuities(t0, t1).first().copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(omega: f64) -> BuiltRoad {
        BuiltRoad::Sine(Sine {
            amplitude: 0.05,
            omega,
        })
    }

    #[test]
    fn a_kept_table_is_the_one_tabulated_first_and_has_its_values() {
        let steps = OutputGrid::new(0.0, 1.0, 0.01);
        let cache = TableCache::default();
        let road = sine(20.0);
        let first = cache.get(&road, &steps);
        let same = road.clone();
        let again = cache.get(&same, &steps);
        assert!(Arc::ptr_eq(&first.mid, &again.mid) && Arc::ptr_eq(&first.end, &again.end));
        assert_eq!(cache.len(), 1);
        let fresh = RoadTable::new(&road, &steps);
        assert_eq!(again.mid, fresh.mid);
        assert_eq!(again.end, fresh.end);
        // Another road gets a table of its own.
        let road_b = sine(21.0);
        let other = cache.get(&road_b, &steps);
        assert_ne!(other.mid, first.mid);
        assert_eq!(cache.len(), 2);
    }

    #[test]
    fn the_cache_keeps_to_its_bounds() {
        let steps = OutputGrid::new(0.0, 1.0, 0.01);
        let cache = TableCache::default();
        for i in 0..TableCache::MAX_TABLES {
            cache.get(&sine(1.0 + i as f64), &steps);
        }
        assert_eq!(cache.len(), TableCache::MAX_TABLES);
        // One more empties it first.
        cache.get(&sine(1000.0), &steps);
        assert_eq!(cache.len(), 1);
        // A table larger than the whole budget is tabulated but not kept.
        let steps_over = TableCache::MAX_BYTES / 32 + 1;
        let fine = OutputGrid::new(0.0, 1.0, 1.0 / steps_over as f64);
        let road_big = sine(3.0);
        let big = cache.get(&road_big, &fine);
        assert!(big.bytes() > TableCache::MAX_BYTES);
        assert_eq!(cache.len(), 1);
        assert!(!cache.is_empty());
    }
}

//! Road holding: how much the tyre's load varies, and whether the wheel leaves the road.
//!
//! The tyre force `Ft` of a response is measured from the static load and is positive
//! when the wheel load falls, so the total load on the road is `static - Ft`, with the
//! static wheel load `(Ms + Mus) g`. The dynamic load coefficient is `rms(Ft) / static`.
//! The wheel lifts off where the total load would have to be negative (the tyre pulling
//! the wheel down); under a unilateral tyre, where the load its unclamped law would give
//! is negative (the clamped load is then exactly zero: the wheel is in the air).

use crate::model::{ForceLaw, ForcesVisitor, TyreContact};
use crate::response::{Response, Signal};
use serde::Serialize;

/// An interval of time, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// Start, s.
    pub start: f64,
    /// End, s.
    pub end: f64,
}

impl Interval {
    /// Length, s.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// Road-holding figures of one response.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoadHolding {
    /// Static wheel load (Ms + Mus) g, N.
    pub static_load: f64,
    /// r.m.s. of the dynamic tyre force Ft (its variation about the static load), N.
    pub dynamic_load_rms: f64,
    /// Dynamic load coefficient rms(Ft) / static load (dimensionless).
    pub dynamic_load_coefficient: f64,
    /// Largest |Ft|, N.
    pub dynamic_load_peak: f64,
    /// Largest |Ft| / static load (dimensionless).
    pub dynamic_load_peak_ratio: f64,
    /// Time of the largest |Ft|, s.
    pub dynamic_load_peak_time: f64,
    /// Smallest total tyre load, static - Ft, N (negative: the tyre would have to pull).
    pub min_total_load: f64,
    /// Intervals where the wheel is off the road (total load <= 0), s. Under a unilateral
    /// tyre their ends are the contact changes the solver located
    /// ([`Response::contact_changes`]); otherwise (a bilateral tyre, where the load would
    /// have to go negative) they are found by linear interpolation between output
    /// samples.
    pub lift_off: Vec<Interval>,
    /// Total time off the road, s.
    pub lift_off_time: f64,
}

/// Road-holding figures of response `r`.
pub fn road_holding(r: &Response) -> RoadHolding {
    let fz = r.model.car.static_wheel_load();
    let s = r.summary(Signal::TyreForce);
    let total = r.get(Signal::TyreLoad);
    let lift_off = match r.model.tyre {
        TyreContact::Bilateral => intervals_at_or_below_zero(&r.time, total),
        TyreContact::Unilateral => {
            match &r.contact_changes {
                // The solver's located contact changes: every flight, timed as
                // accurately as the solution. (The clamped load is 0 exactly where
                // the unclamped law's is <= 0, so it tells whether the run starts off.)
                Some(changes) => flights(&r.time, total, changes),
                // The clamped load is exactly 0 all through a flight, which would
                // place its ends only to within an output step; the unclamped law's
                // load crosses zero smoothly at the contact changes, so interpolate
                // that instead.
                None => intervals_at_or_below_zero(&r.time, &unclamped_load(r)),
            }
        }
    };
    RoadHolding {
        static_load: fz,
        dynamic_load_rms: s.rms,
        dynamic_load_coefficient: s.rms / fz,
        dynamic_load_peak: s.peak,
        dynamic_load_peak_ratio: s.peak / fz,
        dynamic_load_peak_time: s.peak_time,
        min_total_load: total.iter().copied().fold(f64::INFINITY, f64::min),
        lift_off_time: lift_off.iter().map(Interval::duration).sum(),
        lift_off,
    }
}

/// `static - Ft` of the tyre's unclamped law over the response's samples, N. The tyre
/// deflection rate is `v2 - r'`, with `r'` from central differences of the road samples
/// (used only by a damped tyre).
fn unclamped_load(r: &Response) -> Vec<f64> {
    struct Raw<'a>(&'a Response);
    impl ForcesVisitor for Raw<'_> {
        type Output = Vec<f64>;
        fn visit<F: ForceLaw>(self, f: F) -> Vec<f64> {
            let r = self.0;
            let (t, road) = (&r.time, r.get(Signal::Road));
            let (e, v2) = (
                r.get(Signal::TyreDeflection),
                r.get(Signal::UnsprungVelocity),
            );
            let n = t.len();
            let fz = r.model.car.static_wheel_load();
            (0..n)
                .map(|i| {
                    let rate = if F::USES_ROAD_RATE && n > 1 {
                        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                        v2[i] - (road[b] - road[a]) / (t[b] - t[a])
                    } else {
                        0.0
                    };
                    fz - f.tyre(e[i], rate)
                })
                .collect()
        }
    }
    r.model
        .with_tyre(TyreContact::Bilateral)
        .with_forces(Raw(r))
}

/// The flights between located contact changes: the wheel is off the road from the
/// start when the first sample's `load` (the total tyre load) is <= 0, and each change in `changes` (ascending)
/// turns contact over; a flight still on at the end of `t` ends there.
fn flights(t: &[f64], load: &[f64], changes: &[f64]) -> Vec<Interval> {
    let (Some(&t0), Some(&t_end)) = (t.first(), t.last()) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let mut start = (load[0] <= 0.0).then_some(t0);
    for &c in changes {
        match start.take() {
            Some(s) => out.push(Interval { start: s, end: c }),
            None => start = Some(c),
        }
    }
    if let Some(s) = start {
        out.push(Interval {
            start: s,
            end: t_end,
        });
    }
    out
}

/// The intervals where `y(t) <= 0`, merged over consecutive samples; each end is placed
/// where the straight line between the samples either side crosses zero.
pub fn intervals_at_or_below_zero(t: &[f64], y: &[f64]) -> Vec<Interval> {
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    let cross = |i: usize| {
        // Zero of the chord between samples i-1 (one side) and i (the other side).
        let (t0, t1, y0, y1) = (t[i - 1], t[i], y[i - 1], y[i]);
        if y1 == y0 {
            t1
        } else {
            t0 + (t1 - t0) * y0 / (y0 - y1)
        }
    };
    for (i, &yi) in y.iter().enumerate().take(t.len()) {
        let off = yi <= 0.0;
        match (start, off) {
            (None, true) => start = Some(if i == 0 { t[0] } else { cross(i) }),
            (Some(s), false) => {
                out.push(Interval {
                    start: s,
                    end: cross(i),
                });
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(&e)) = (start, t.last()) {
        out.push(Interval { start: s, end: e });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_are_merged_and_interpolated() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let y = [1.0, -1.0, -2.0, 1.0, 1.0, 0.0, 2.0, 2.0, -1.0, -1.0];
        let iv = intervals_at_or_below_zero(&t, &y);
        assert_eq!(iv.len(), 3);
        assert!((iv[0].start - 0.5).abs() < 1e-15 && (iv[0].end - (2.0 + 2.0 / 3.0)).abs() < 1e-15);
        // A single sample touching zero: from its own time to the next crossing.
        assert_eq!(iv[1].start, 5.0);
        assert_eq!(iv[1].end, 5.0);
        // Still off at the end of the record.
        assert!((iv[2].start - (7.0 + 2.0 / 3.0)).abs() < 1e-15 && iv[2].end == 9.0);
    }
}

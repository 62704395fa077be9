//! The exact discrete-time propagator of the linear quarter car.
//!
//! Over one interval of length `h` with the road linear in between (first-order hold),
//! the linear model `y' = A y + b_r r + b_v r'` is solved exactly by
//!
//! ```text
//! y(t + h) = Phi y(t) + g0 r(t) + g1 r(t + h)
//! ```
//!
//! where `r` between the samples is the chord, so `r'` is its slope `(r(t+h) - r(t))/h`.
//! `Phi`, `g0` and `g1` come from one matrix exponential of the system augmented with the
//! road and its slope as states (`r' = s`, `s' = 0`):
//!
//! ```text
//!     | A  b_r  b_v |                   | Phi  G_r  G_s |
//! M = | 0   0    1  |,   exp(M h)  =    |  0    1    h  |
//!     | 0   0    0  |                   |  0    0    1  |
//! ```
//!
//! and `y(t+h) = Phi y + G_r r(t) + G_s s` with `s = (r(t+h) - r(t))/h`, that is
//! `g0 = G_r - G_s / h`, `g1 = G_s / h`. The result is exact (to rounding) at the samples
//! whenever the road is linear between them, including jumps placed on sample times
//! (the interval then sees the value after the jump at its start and the left limit at
//! its end); for a smooth road it converges at second order in `h`.

use crate::linear::StateSpace;
use crate::model::QuarterCar;
use crate::problem::{State, ABSURD_STATE};
use crate::road::Road;
use crate::simd::lanes::Lanes;
use crate::solver::{OutputGrid, SolveError, SolverStats, Trajectory};
use nalgebra::{Matrix4, Vector4};

/// The propagator over one interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Propagator {
    /// Interval, s.
    pub h: f64,
    /// State transition `e^{A h}`.
    pub phi: Matrix4<f64>,
    /// Weight of the road at the interval's start.
    pub g0: Vector4<f64>,
    /// Weight of the road at the interval's end (left limit).
    pub g1: Vector4<f64>,
}

impl Propagator {
    /// The propagator of the linear part of `car` over `h > 0`.
    pub fn new(car: &QuarterCar, h: f64) -> Self {
        let e = exp_lanes::<1>(&augmented(std::slice::from_ref(car), h));
        Self {
            h,
            phi: Matrix4::from_fn(|r, c| e[r][c].0[0]),
            g0: Vector4::from_fn(|r, _| e[r][4].0[0] - e[r][5].0[0] / h),
            g1: Vector4::from_fn(|r, _| e[r][5].0[0] / h),
        }
    }

    /// One interval from state `y` with road `r0` at its start and `r1` at its end.
    ///
    /// The sums are spelled out in a fixed order, which the batch engine repeats lane by
    /// lane, so both give the same bits.
    #[inline]
    pub fn apply(&self, y: &State, r0: f64, r1: f64) -> State {
        let p = &self.phi;
        std::array::from_fn(|i| {
            p[(i, 0)] * y[0]
                + p[(i, 1)] * y[1]
                + p[(i, 2)] * y[2]
                + p[(i, 3)] * y[3]
                + self.g0[i] * r0
                + self.g1[i] * r1
        })
    }
}

/// The exact propagator as a solver choice for the linear model: a fixed sample step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exact {
    /// Sample interval of the road, s.
    pub step: f64,
}

impl Default for Exact {
    /// 0.005 s, the RK4 default.
    fn default() -> Self {
        Self { step: 0.005 }
    }
}

impl Exact {
    /// Propagate the linear part of `car` over `road` from rest, recording the state at
    /// every time of `grid` (whose spacing must be a whole multiple of the step). A road
    /// discontinuity strictly between two samples splits that interval there, so a
    /// piecewise-linear road with breaks anywhere is followed exactly.
    pub fn solve<R: Road>(
        &self,
        car: &QuarterCar,
        road: &R,
        grid: &OutputGrid,
    ) -> Result<Trajectory<4>, SolveError> {
        let (t0, t_end) = (grid.start(), grid.end());
        let steps = OutputGrid::new(t0, t_end, self.step);
        let per_output = if grid.len() > 1 {
            (grid.step() / self.step).round().max(1.0) as usize
        } else {
            1
        };
        let n = steps.len() - 1;
        let main = Propagator::new(car, self.step);
        let tol = 1e-12 * t_end.abs().max(1.0);
        let mut jumps = road.discontinuities(t0, t_end).into_iter().peekable();
        let mut y: State = [0.0; 4];
        let mut t_out = Vec::with_capacity(grid.len());
        let mut y_out = Vec::with_capacity(grid.len());
        t_out.push(t0);
        y_out.push(y);
        let mut splits = 0;
        for k in 0..n {
            let (t_a, t_b) = (steps.time(k), steps.time(k + 1));
            let mut t = t_a;
            while let Some(&d) = jumps.peek() {
                if d >= t_b - tol {
                    break;
                }
                jumps.next();
                if d > t + tol {
                    let p = Propagator::new(car, d - t);
                    y = p.apply(&y, road.elevation(t), road.elevation(d.next_down()));
                    t = d;
                    splits += 1;
                }
            }
            let h = t_b - t;
            // The road at the interval's end: its left limit when it jumps right there.
            let r1 = if jumps.peek().is_some_and(|&d| (d - t_b).abs() <= tol) {
                road.elevation(t_b.next_down())
            } else {
                road.elevation(t_b)
            };
            y = if t == t_a && (h - self.step).abs() <= 1e-12 * self.step {
                main.apply(&y, road.elevation(t), r1)
            } else {
                Propagator::new(car, h).apply(&y, road.elevation(t), r1)
            };
            if !y.iter().all(|v| v.abs() <= ABSURD_STATE) {
                return Err(SolveError::Diverged {
                    t: t_b,
                    state: y.to_vec(),
                });
            }
            if (k + 1) % per_output == 0 || k + 1 == n {
                t_out.push(t_b);
                y_out.push(y);
            }
        }
        Ok(Trajectory {
            t: t_out,
            y: y_out,
            stats: SolverStats {
                steps: n + splits,
                rejected: 0,
                rhs_evals: 0,
            },
            events: Vec::new(),
        })
    }
}

/// A 6 x 6 matrix per lane: the augmented system of one car in each lane.
pub type Mat6<const L: usize> = [[Lanes<L>; 6]; 6];

/// The augmented matrix `M h` (see the module docs) of each car, one per lane; lanes
/// beyond `cars` repeat the last car.
pub fn augmented<const L: usize>(cars: &[QuarterCar], h: f64) -> Mat6<L> {
    let ss: Vec<StateSpace> = (0..L)
        .map(|i| StateSpace::of(&cars[i.min(cars.len() - 1)]))
        .collect();
    std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            Lanes::from_fn(|i| {
                let v = match (r, c) {
                    (0..=3, 0..=3) => ss[i].a[(r, c)],
                    (0..=3, 4..=5) => ss[i].b[(r, c - 4)],
                    (4, 5) => 1.0,
                    _ => 0.0,
                };
                v * h
            })
        })
    })
}

/// Lanes with `|X| <= 2^-3` after scaling: the Taylor series then converges to well
/// below an ulp by its 10th term (`(1/8)^11 / 11! < 1e-17`).
const SCALED_NORM: f64 = 0.125;
/// Taylor terms.
const TERMS: usize = 10;

/// `exp(X)` of one 6 x 6 matrix per lane of the augmented form, `[[A, B], [0, N]]`
/// (4 + 2 rows and columns, as [`augmented`] makes it; the bottom-left 2 x 4 block is
/// taken as zero whatever it holds), by scaling and squaring with a Taylor
/// polynomial: `X / 2^s` with `s` chosen per lane from the largest row sum, Horner's
/// rule for the series, then `s` squarings. Every lane does exactly the operations it
/// would do alone (lanes needing fewer squarings keep their value through the extra
/// rounds), so a batch of cases gets the same bits as [`Propagator::new`].
///
/// Written out rather than calling nalgebra's `exp` so that it runs across lanes, which
/// makes the per-case set-up of the batch propagator a small part of its cost.
#[inline(always)]
pub fn exp_lanes<const L: usize>(x: &Mat6<L>) -> Mat6<L> {
    let mut x = *x;
    for row in &mut x[4..] {
        row[..4].fill(Lanes::splat(0.0));
    }
    let mut shifts = [0u32; L];
    let mut scale = [1.0f64; L];
    for i in 0..L {
        let norm = (0..6)
            .map(|r| (0..6).map(|c| x[r][c].0[i].abs()).sum::<f64>())
            .fold(0.0f64, f64::max);
        while norm * scale[i] > SCALED_NORM && shifts[i] < 1000 {
            scale[i] *= 0.5;
            shifts[i] += 1;
        }
    }
    let scale = Lanes(scale);
    // Plain loops throughout, not `array::from_fn`: its closures may stay out-of-line
    // calls, compiled without the instruction set of the batch kernel that inlines this.
    let mut xs = x;
    for v in xs.iter_mut().flatten() {
        *v = *v * scale;
    }
    let one = Lanes::splat(1.0);
    let mut e = [[Lanes::splat(0.0); 6]; 6];
    for (r, row) in e.iter_mut().enumerate() {
        row[r] = one;
    }
    // E = I + X/1 (I + X/2 (I + ... (I + X/TERMS))).
    for k in (1..=TERMS).rev() {
        let p = matmul(&xs, &e);
        let inv = 1.0 / k as f64;
        for r in 0..6 {
            for c in 0..6 {
                let identity = if r == c { one } else { Lanes::splat(0.0) };
                e[r][c] = identity + p[r][c] * inv;
            }
        }
    }
    let rounds = shifts.iter().copied().max().unwrap_or(0);
    for j in 0..rounds {
        let sq = matmul(&e, &e);
        let mut take = crate::simd::lanes::Mask([false; L]);
        for (t, &s) in take.0.iter_mut().zip(&shifts) {
            *t = j < s;
        }
        for r in 0..6 {
            for c in 0..6 {
                e[r][c] = Lanes::select(take, sq[r][c], e[r][c]);
            }
        }
    }
    e
}

/// `a b` for matrices of the augmented form `[[A, B], [0, N]]` (4 + 2 rows; every
/// power of `M h`, and so every partial sum of the series and every square, has it):
/// only the blocks that can be non-zero, 120 products instead of 216. The products
/// left out are each a zero factor times a finite one, so only the sign of a zero
/// could differ from the full sums; the zero block stays +0.
#[inline(always)]
fn matmul<const L: usize>(a: &Mat6<L>, b: &Mat6<L>) -> Mat6<L> {
    let mut o = [[Lanes::splat(0.0); 6]; 6];
    for r in 0..6 {
        // Rows 4 and 5 vanish in columns 0..4, and so do columns 0..4 of b below row 4.
        let first = if r < 4 { 0 } else { 4 };
        for c in first..6 {
            let end = if c < 4 { 4 } else { 6 };
            let mut acc = a[r][first] * b[first][c];
            for k in first + 1..end {
                acc = acc + a[r][k] * b[k][c];
            }
            o[r][c] = acc;
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    #[test]
    fn lane_exponential_matches_nalgebra_and_is_lane_independent() {
        // Random matrices of the augmented form: the bottom-left block zero.
        let mut state = 99u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for scale in [0.01, 1.0, 30.0] {
            let m: Mat6<4> = std::array::from_fn(|r| {
                std::array::from_fn(|c| {
                    Lanes::from_fn(|i| {
                        let v = next() * scale * (1.0 + i as f64);
                        if r >= 4 && c < 4 {
                            0.0
                        } else {
                            v
                        }
                    })
                })
            });
            let e = exp_lanes(&m);
            for i in 0..4 {
                let n = SMatrix::<f64, 6, 6>::from_fn(|r, c| m[r][c].0[i]);
                let want = n.exp();
                let size = want.abs().max();
                for r in 0..6 {
                    for c in 0..6 {
                        let got = e[r][c].0[i];
                        assert!(
                            (got - want[(r, c)]).abs() <= 1e-12 * size,
                            "scale {scale} lane {i} ({r},{c}): {got} vs {}",
                            want[(r, c)]
                        );
                    }
                }
                // Whatever the bottom-left block holds, it is taken as zero.
                let mut filled = m;
                for row in &mut filled[4..] {
                    for v in &mut row[..4] {
                        *v = Lanes::splat(next());
                    }
                }
                let ef = exp_lanes(&filled);
                for r in 0..6 {
                    for c in 0..6 {
                        assert_eq!(ef[r][c].0[i].to_bits(), e[r][c].0[i].to_bits());
                    }
                }
                // The same matrix alone gives the same bits.
                let alone: Mat6<1> =
                    std::array::from_fn(|r| std::array::from_fn(|c| Lanes([m[r][c].0[i]])));
                let e1 = exp_lanes(&alone);
                for r in 0..6 {
                    for c in 0..6 {
                        assert_eq!(e1[r][c].0[0].to_bits(), e[r][c].0[i].to_bits());
                    }
                }
            }
        }
    }
}

//! The linear quarter car as a state-space system `y' = A y + B u`, `u = [r, r']`, and
//! its exact responses.
//!
//! These closed forms are the oracle the numerical solvers are tested against, and the
//! basis of modal and frequency-response analysis.

use crate::model::QuarterCar;
use nalgebra::{Complex, Matrix4, Matrix4x2, Vector2, Vector4};

/// `y' = A y + B u` with state `y = [x1, v1, x2, v2]` and input `u = [r, r']`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateSpace {
    /// System matrix.
    pub a: Matrix4<f64>,
    /// Input matrix.
    pub b: Matrix4x2<f64>,
}

impl StateSpace {
    /// The linear part of `car` (`k1`, `c1`, `kt1`, `ct`).
    pub fn of(car: &QuarterCar) -> Self {
        let (ms, mus) = (car.ms, car.mus);
        let (k, c, kt, ct) = (car.k1, car.c1, car.kt1, car.ct);
        #[rustfmt::skip]
        let a = Matrix4::new(
            0.0,      1.0,      0.0,              0.0,
            -k / ms,  -c / ms,  k / ms,           c / ms,
            0.0,      0.0,      0.0,              1.0,
            k / mus,  c / mus,  -(k + kt) / mus,  -(c + ct) / mus,
        );
        #[rustfmt::skip]
        let b = Matrix4x2::new(
            0.0,       0.0,
            0.0,       0.0,
            0.0,       0.0,
            kt / mus,  ct / mus,
        );
        Self { a, b }
    }

    /// Complex amplitude `Y` of the steady state `Re(Y e^{i w t})` under the input
    /// `Re(U e^{i w t})`: `Y = (i w I - A)^{-1} B U`. `None` if `i w` is an eigenvalue.
    pub fn harmonic(&self, omega: f64, u: Vector2<Complex<f64>>) -> Option<Vector4<Complex<f64>>> {
        let a: Matrix4<Complex<f64>> = self.a.map(|v| Complex::new(v, 0.0));
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let m = Matrix4::<Complex<f64>>::identity() * Complex::new(0.0, omega) - a;
        m.lu().solve(&(b * u))
    }

    /// `e^{A t}`.
    pub fn transition(&self, t: f64) -> Matrix4<f64> {
        (self.a * t).exp()
    }
}

/// The exact response of the linear car, starting at rest at equilibrium at t = 0, to
/// the road `A sin(w t)`: steady state plus the decaying transient that meets `y(0) = 0`.
pub fn exact_sine(car: &QuarterCar, amplitude: f64, omega: f64, t: f64) -> Option<[f64; 4]> {
    let ss = StateSpace::of(car);
    // u = [A sin wt, A w cos wt] = Re(U e^{iwt}) with U = [-iA, A w].
    let u = Vector2::new(
        Complex::new(0.0, -amplitude),
        Complex::new(amplitude * omega, 0.0),
    );
    let y_amp = ss.harmonic(omega, u)?;
    let steady = |t: f64| -> Vector4<f64> {
        let e = Complex::new(0.0, omega * t).exp();
        y_amp.map(|c| (c * e).re)
    };
    let y = steady(t) + ss.transition(t) * (-steady(0.0));
    Some([y[0], y[1], y[2], y[3]])
}

/// The exact response of the linear car, at rest at equilibrium, to a step of height `h`
/// at time `t0`: zero before, then `h + e^{A (t - t0)} (y(t0) - h)` (every displacement
/// settles at `h`, velocities at 0).
pub fn exact_step(car: &QuarterCar, height: f64, t0: f64, t: f64) -> [f64; 4] {
    if t < t0 {
        return [0.0; 4];
    }
    let ss = StateSpace::of(car);
    let eq = Vector4::new(height, 0.0, height, 0.0);
    let y = eq + ss.transition(t - t0) * (-eq);
    [y[0], y[1], y[2], y[3]]
}

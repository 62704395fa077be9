//! Reference problems with known solutions, shared by every solver test.
//!
//! The exact solution of the linear quarter car is computed here by eigen-decomposition of
//! its 4x4 system matrix (written out independently of the library's state-space code):
//! the forced response in modal coordinates plus the homogeneous part that meets the
//! initial state at rest.

#![allow(dead_code)] // each test binary uses a different part

use nalgebra::{Complex, Matrix4, Vector4};
use qcar::model::{preset, QuarterCar};
use qcar::road::{RoadSpec, SineSpec, StepSpec};

type C = Complex<f64>;

/// Eigen-decomposition `A = V diag(l) V^-1` of a linear quarter car.
pub struct Modal {
    l: Vector4<C>,
    v: Matrix4<C>,
    v_inv: Matrix4<C>,
    /// Input column of the tyre: B = [0, 0, 0, kt/mus] for r, [0,0,0, ct/mus] for r'.
    b_r: Vector4<C>,
    b_rate: Vector4<C>,
}

impl Modal {
    pub fn of(car: &QuarterCar) -> Self {
        let (ms, mus, k, c, kt, ct) = (car.ms, car.mus, car.k1, car.c1, car.kt1, car.ct);
        // Rows: x1' = v1; ms v1' = -k(x1-x2) - c(v1-v2); x2' = v2;
        // mus v2' = k(x1-x2) + c(v1-v2) - kt x2 - ct v2 (+ road terms).
        let a = Matrix4::new(
            0.0,
            1.0,
            0.0,
            0.0,
            -k / ms,
            -c / ms,
            k / ms,
            c / ms,
            0.0,
            0.0,
            0.0,
            1.0,
            k / mus,
            c / mus,
            -(k + kt) / mus,
            -(c + ct) / mus,
        );
        let l = a.complex_eigenvalues();
        // Eigenvector for eigenvalue s: x1 = 1, v1 = s, x2 = q, v2 = s q, where the sprung
        // mass's equation gives q = (ms s^2 + c s + k) / (c s + k).
        let mut v = Matrix4::<C>::zeros();
        for j in 0..4 {
            let s = l[j];
            let q = (s * s * ms + s * c + k) / (s * c + k);
            v[(0, j)] = C::new(1.0, 0.0);
            v[(1, j)] = s;
            v[(2, j)] = q;
            v[(3, j)] = s * q;
        }
        let v_inv = v.try_inverse().expect("distinct eigenvalues");
        let z = C::new(0.0, 0.0);
        Self {
            l,
            v,
            v_inv,
            b_r: Vector4::new(z, z, z, C::new(kt / mus, 0.0)),
            b_rate: Vector4::new(z, z, z, C::new(ct / mus, 0.0)),
        }
    }

    /// Homogeneous solution at `t` from `y0` at 0.
    pub fn free(&self, y0: &Vector4<C>, t: f64) -> Vector4<C> {
        let alpha = self.v_inv * y0;
        let decayed = Vector4::from_fn(|i, _| alpha[i] * (self.l[i] * t).exp());
        self.v * decayed
    }

    /// Complex amplitude of the steady response to r = Re(R e^{iwt}), r' = Re(iwR e^{iwt}).
    pub fn forced(&self, omega: f64, r: C) -> Vector4<C> {
        let iw = C::new(0.0, omega);
        let u = self.b_r * r + self.b_rate * (iw * r);
        let modal = self.v_inv * u;
        let y = Vector4::from_fn(|i, _| modal[i] / (iw - self.l[i]));
        self.v * y
    }
}

/// Exact state at `t` for the road `A sin(w t)`, starting at rest.
pub fn sine(car: &QuarterCar, amplitude: f64, omega: f64, t: f64) -> [f64; 4] {
    let m = Modal::of(car);
    // A sin(wt) = Re(-iA e^{iwt}).
    let y_amp = m.forced(omega, C::new(0.0, -amplitude));
    let steady = |t: f64| y_amp.map(|c| c * C::new(0.0, omega * t).exp());
    let y = steady(t) + m.free(&(-steady(0.0)), t);
    [y[0].re, y[1].re, y[2].re, y[3].re]
}

/// Exact state at `t` for a step of `height` at `t0`, starting at rest.
pub fn step(car: &QuarterCar, height: f64, t0: f64, t: f64) -> [f64; 4] {
    if t < t0 {
        return [0.0; 4];
    }
    // Every displacement settles at the step height; the transient starts from -height.
    let m = Modal::of(car);
    let z = C::new(0.0, 0.0);
    let h = C::new(height, 0.0);
    let y = m.free(&Vector4::new(-h, z, -h, z), t - t0);
    [y[0].re + height, y[1].re, y[2].re + height, y[3].re]
}

/// A reference problem: a linear car, a road, a horizon and the exact solution.
pub struct Reference {
    pub name: &'static str,
    pub car: QuarterCar,
    pub road: RoadSpec,
    pub duration: f64,
}

impl Reference {
    pub fn exact(&self, t: f64) -> [f64; 4] {
        #[allow(unreachable_patterns)] // roads added later have no closed form here
        match &self.road {
            RoadSpec::Sine(s) => sine(&self.car, s.amplitude, s.angular_frequency(), t),
            RoadSpec::Step(s) => step(&self.car, s.height, s.time, t),
            other => panic!("no exact solution for {other:?}"),
        }
    }

    /// Is the road smooth (no discontinuities), so that fixed-step order can be checked?
    pub fn smooth(&self) -> bool {
        matches!(self.road, RoadSpec::Sine(_))
    }
}

fn car(name: &str) -> QuarterCar {
    preset(name).expect("preset").car
}

/// Every reference problem.
pub fn all() -> Vec<Reference> {
    let sine = |omega: f64| {
        RoadSpec::Sine(SineSpec {
            amplitude: 0.15,
            omega: Some(omega),
            ..SineSpec::default()
        })
    };
    let step = |time: f64| RoadSpec::Step(StepSpec { height: 0.15, time });
    let mut damped_tyre = car("car");
    damped_tyre.ct = 150.0;
    vec![
        Reference {
            name: "car, sine 30 rad/s",
            car: car("car"),
            road: sine(30.0),
            duration: 5.0,
        },
        Reference {
            name: "bus, sine 30 rad/s",
            car: car("bus"),
            road: sine(30.0),
            duration: 5.0,
        },
        Reference {
            name: "car, sine 8.29 rad/s (9.5 km/h over 2 m)",
            car: car("car"),
            road: RoadSpec::Sine(SineSpec {
                amplitude: 0.15,
                omega: None,
                speed: Some(9.5 / 3.6),
                wavelength: Some(2.0),
            }),
            duration: 5.0,
        },
        Reference {
            name: "car with tyre damping, sine 30 rad/s",
            car: damped_tyre,
            road: sine(30.0),
            duration: 5.0,
        },
        Reference {
            name: "car, step at 1 s",
            car: car("car"),
            road: step(1.0),
            duration: 5.0,
        },
        Reference {
            name: "bus, step at 1 s",
            car: car("bus"),
            road: step(1.0),
            duration: 5.0,
        },
        Reference {
            // 140 * 0.005 = 0.7000000000000001: the jump falls a rounding error before a
            // step end, which must still be treated as the step's end.
            name: "car, step a rounding error off the grid (0.7 s)",
            car: car("car"),
            road: step(0.7),
            duration: 3.0,
        },
        Reference {
            name: "damped-tyre car, step at 0.35 s",
            car: damped_tyre,
            road: step(0.35),
            duration: 3.0,
        },
        Reference {
            name: "car, step between grid points (1.0025 s)",
            car: car("car"),
            road: step(1.0025),
            duration: 5.0,
        },
    ]
}

//! Modes of the linear quarter car: natural frequencies, damping ratios and mode shapes
//! (body bounce and wheel hop).
//!
//! The eigenvalues are those of the state matrix [`crate::linear::StateSpace`]`::a`
//! (nalgebra's complex eigenvalues). Each mode shape `phi = [x1, x2]` solves the 2x2
//! quadratic eigenproblem `(lambda^2 M + lambda C + K) phi = 0` at its eigenvalue, with
//! `M = diag(Ms, Mus)`, `C = [[c, -c], [-c, c + ct]]`, `K = [[k, -k], [-k, k + kt]]`.

use crate::error::{all_finite, Error};
use crate::linear::StateSpace;
use crate::model::QuarterCar;
use nalgebra::Complex;
use serde::Serialize;

/// One component of a mode shape: amplitude (normalised so the larger is 1) and phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShapeComponent {
    /// Relative amplitude (dimensionless, the larger component is 1).
    pub amplitude: f64,
    /// Phase relative to the larger component, degrees.
    pub phase_deg: f64,
}

/// A mode of the linear quarter car.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// `body bounce` (sprung mass dominant) or `wheel hop` (unsprung mass dominant).
    pub name: &'static str,
    /// Undamped natural frequency |lambda| / 2 pi, Hz.
    pub natural_frequency: f64,
    /// Damped natural frequency Im(lambda) / 2 pi, Hz (0 when over-damped).
    pub damped_frequency: f64,
    /// Damping ratio -Re(lambda) / |lambda| (dimensionless).
    pub damping_ratio: f64,
    /// Eigenvalue (the one with Im >= 0), real part, 1/s.
    pub eigenvalue_re: f64,
    /// Eigenvalue, imaginary part, rad/s.
    pub eigenvalue_im: f64,
    /// Sprung-mass component x1 of the shape.
    pub sprung: ShapeComponent,
    /// Unsprung-mass component x2 of the shape.
    pub unsprung: ShapeComponent,
}

/// The two modes of `car`'s linear part, body bounce first. For an over-damped mode
/// (two real eigenvalues) the pair is reported with its geometric-mean frequency.
/// Parameters so extreme that a figure is not finite (a sprung mass of 1e-300 kg) are an
/// [`Error::NonFinite`] naming it.
pub fn modes(car: &QuarterCar) -> Result<Vec<Mode>, Error> {
    let ss = StateSpace::of(car);
    let eig = ss.a.complex_eigenvalues();
    let mut upper: Vec<Complex<f64>> = eig
        .iter()
        .copied()
        .filter(|l| l.im > 1e-9 * l.norm())
        .collect();
    let mut real: Vec<f64> = eig
        .iter()
        .filter(|l| l.im.abs() <= 1e-9 * l.norm())
        .map(|l| l.re)
        .collect();
    real.sort_by(|a, b| b.total_cmp(a));
    let mut out: Vec<Mode> = upper
        .drain(..)
        .map(|l| {
            let wn = l.norm();
            mode(car, l, wn, -l.re / wn)
        })
        .collect();
    for pair in real.chunks(2) {
        if let [a, b] = *pair {
            let wn = (a * b).abs().sqrt();
            // Shape of the slower of the two real roots.
            out.push(mode(car, Complex::new(a, 0.0), wn, -(a + b) / (2.0 * wn)));
        }
    }
    out.sort_by(|a, b| a.natural_frequency.total_cmp(&b.natural_frequency));
    out.sort_by_key(|m| m.sprung.amplitude < 1.0);
    for (i, m) in out.iter().enumerate() {
        let name = |what: &str| format!("mode {} ({}) {what}", i + 1, m.name);
        let figures = [
            (name("natural frequency"), m.natural_frequency),
            (name("damped frequency"), m.damped_frequency),
            (name("damping ratio"), m.damping_ratio),
            (name("eigenvalue"), m.eigenvalue_re),
            (name("eigenvalue"), m.eigenvalue_im),
            (name("sprung amplitude"), m.sprung.amplitude),
            (name("sprung phase"), m.sprung.phase_deg),
            (name("unsprung amplitude"), m.unsprung.amplitude),
            (name("unsprung phase"), m.unsprung.phase_deg),
        ];
        all_finite(figures.iter().map(|(q, v)| (q.as_str(), *v)))?;
    }
    Ok(out)
}

fn mode(car: &QuarterCar, l: Complex<f64>, wn: f64, zeta: f64) -> Mode {
    // First row of (l^2 M + l C + K) phi = 0: x2 / x1 = (l^2 Ms + l c + k) / (l c + k).
    let ratio = (l * l * car.ms + l * car.c1 + car.k1) / (l * car.c1 + car.k1);
    let (x1, x2) = if ratio.norm() <= 1.0 {
        (Complex::new(1.0, 0.0), ratio)
    } else {
        (ratio.inv(), Complex::new(1.0, 0.0))
    };
    let comp = |c: Complex<f64>| ShapeComponent {
        amplitude: c.norm(),
        phase_deg: c.arg().to_degrees(),
    };
    let sprung = comp(x1);
    Mode {
        name: if sprung.amplitude >= 1.0 {
            "body bounce"
        } else {
            "wheel hop"
        },
        natural_frequency: wn / (2.0 * std::f64::consts::PI),
        damped_frequency: l.im.abs() / (2.0 * std::f64::consts::PI),
        damping_ratio: zeta,
        eigenvalue_re: l.re,
        eigenvalue_im: l.im,
        sprung,
        unsprung: comp(x2),
    }
}

//! The passive 2-DOF quarter car: its parameters, force laws and presets.
//!
//! States are measured from static equilibrium (gravity is balanced out):
//! `x1`, `v1` the sprung mass's displacement and velocity, `x2`, `v2` the unsprung
//! mass's. With the suspension deflection `d = x1 - x2`, relative velocity `w = v1 - v2`
//! and tyre deflection `e = x2 - r` over road elevation `r`:
//!
//! ```text
//! Ms  a1 = -(Fk(d) + Fc(w))
//! Mus a2 =  (Fk(d) + Fc(w)) - Ft(e, e')
//! ```
//!
//! with polynomial spring `Fk = k1 d + k2 d^2 + k3 d^3 + k4 d^4`, damper
//! `Fc = c1 w + c2 w^2 + c3 w^3` and tyre `Ft = kt1 e + kt2 e^2 + ct e'`. The linear model
//! keeps only `k1`, `c1`, `kt1` and `ct`. Even powers follow a [`PolynomialForm`].

mod contact;
mod forces;
mod presets;

pub use contact::{TyreContact, Unilateral};
pub use forces::{
    Damped, EvenPower, ForceLaw, LinearForces, Literal, PolynomialForces, SignPreserving,
    TyreDamping, Undamped,
};
pub use presets::{preset, Preset, PRESETS};

use crate::error::{invalid, Error};
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s^2, used for static wheel loads.
pub const GRAVITY: f64 = 9.80665;

/// Physical parameters of a quarter car. Every field is in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QuarterCar {
    /// Sprung mass Ms, kg (> 0).
    pub ms: f64,
    /// Unsprung mass Mus, kg (> 0).
    pub mus: f64,
    /// Linear suspension stiffness k1 (the study's K), N/m (> 0).
    pub k1: f64,
    /// Quadratic spring coefficient k2, N/m^2.
    pub k2: f64,
    /// Cubic spring coefficient k3, N/m^3.
    pub k3: f64,
    /// Quartic spring coefficient k4, N/m^4.
    pub k4: f64,
    /// Linear damping c1 (the study's C), N s/m (>= 0).
    pub c1: f64,
    /// Quadratic damping coefficient c2, N s^2/m^2.
    pub c2: f64,
    /// Cubic damping coefficient c3, N s^3/m^3.
    pub c3: f64,
    /// Linear tyre stiffness kt1 (the study's Kt), N/m (> 0).
    pub kt1: f64,
    /// Quadratic tyre coefficient kt2, N/m^2.
    pub kt2: f64,
    /// Tyre damping ct, N s/m (>= 0; the study has none).
    pub ct: f64,
}

/// One named parameter of [`QuarterCar`], for overrides, sweeps and tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parameter {
    /// Name used in flags and scenario files.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// SI unit.
    pub unit: &'static str,
}

macro_rules! parameters {
    ($($field:ident: $desc:literal, $unit:literal;)*) => {
        /// Every parameter of [`QuarterCar`], in display order.
        pub const PARAMETERS: &[Parameter] = &[
            $(Parameter { name: stringify!($field), description: $desc, unit: $unit },)*
        ];

        impl QuarterCar {
            /// The value of a parameter by name.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name {
                    $(stringify!($field) => Some(self.$field),)*
                    _ => None,
                }
            }

            /// Set a parameter by name. Unknown names are an error listing the known
            /// ones; the value is checked by [`QuarterCar::validate`], not here.
            pub fn set(&mut self, name: &str, value: f64) -> Result<(), Error> {
                match name {
                    $(stringify!($field) => { self.$field = value; Ok(()) })*
                    _ => Err(invalid(
                        "parameter",
                        name,
                        format!("one of {}", PARAMETERS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")),
                    )),
                }
            }
        }
    };
}

parameters! {
    ms: "sprung mass", "kg";
    mus: "unsprung mass", "kg";
    k1: "suspension stiffness (linear)", "N/m";
    k2: "spring coefficient of d^2", "N/m^2";
    k3: "spring coefficient of d^3", "N/m^3";
    k4: "spring coefficient of d^4", "N/m^4";
    c1: "suspension damping (linear)", "N s/m";
    c2: "damper coefficient of w^2", "N s^2/m^2";
    c3: "damper coefficient of w^3", "N s^3/m^3";
    kt1: "tyre stiffness (linear)", "N/m";
    kt2: "tyre coefficient of e^2", "N/m^2";
    ct: "tyre damping", "N s/m";
}

impl QuarterCar {
    /// Check every parameter; `prefix` names the table the values came from (for
    /// instance `"vehicle"`), so errors read `vehicle.ms`.
    pub fn validate(&self, prefix: &str) -> Result<(), Error> {
        let field = |n: &str| {
            if prefix.is_empty() {
                n.to_string()
            } else {
                format!("{prefix}.{n}")
            }
        };
        // The fields themselves, not `get` by name: a sweep validates every case, and
        // matching the names took a tenth of building one.
        let positive = [
            ("ms", self.ms),
            ("mus", self.mus),
            ("k1", self.k1),
            ("kt1", self.kt1),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field(name), v, "a finite number > 0"));
            }
        }
        for (name, v) in [("c1", self.c1), ("ct", self.ct)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(field(name), v, "a finite number >= 0"));
            }
        }
        let coefficients = [
            ("k2", self.k2),
            ("k3", self.k3),
            ("k4", self.k4),
            ("c2", self.c2),
            ("c3", self.c3),
            ("kt2", self.kt2),
        ];
        for (name, v) in coefficients {
            if !v.is_finite() {
                return Err(invalid(field(name), v, "a finite number"));
            }
        }
        Ok(())
    }

    /// The same car with every higher-order coefficient set to zero.
    pub fn linearised(&self) -> Self {
        Self {
            k2: 0.0,
            k3: 0.0,
            k4: 0.0,
            c2: 0.0,
            c3: 0.0,
            kt2: 0.0,
            ..*self
        }
    }

    /// `true` when any higher-order coefficient is non-zero.
    pub fn has_nonlinear_terms(&self) -> bool {
        [self.k2, self.k3, self.k4, self.c2, self.c3, self.kt2]
            .iter()
            .any(|&v| v != 0.0)
    }

    /// Static load of the wheel on the road, (Ms + Mus) g, N.
    pub fn static_wheel_load(&self) -> f64 {
        (self.ms + self.mus) * GRAVITY
    }
}

/// How even powers of a polynomial force law are formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum PolynomialForm {
    /// The study's literal form: `k2 d^2`, `k4 d^4`, `c2 w^2`, `kt2 e^2` keep their sign for
    /// both directions of motion, so the element is asymmetric.
    #[default]
    Literal,
    /// `k2 d|d|`, `k4 d^3|d|`, `c2 w|w|`, `kt2 e|e|`: the element is symmetric.
    SignPreserving,
}

impl PolynomialForm {
    /// Name used in flags and files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Literal => "literal",
            Self::SignPreserving => "sign-preserving",
        }
    }
}

/// Which force laws a simulation uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ModelKind {
    /// Only `k1`, `c1`, `kt1` and `ct`; higher coefficients are ignored.
    Linear,
    /// The full polynomial force laws.
    Nonlinear,
}

impl ModelKind {
    /// Name used in flags and files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Nonlinear => "nonlinear",
        }
    }

    /// Name for tables and reports: `linear`, `non-linear`.
    pub fn label(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Nonlinear => "non-linear",
        }
    }
}

/// A quarter car with its choice of force laws: everything the equations of motion need.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Model {
    /// Parameters.
    pub car: QuarterCar,
    /// Linear or polynomial force laws.
    pub kind: ModelKind,
    /// Form of the even powers (non-linear model only).
    pub form: PolynomialForm,
    /// Whether the tyre can pull the wheel down (bilateral) or lets it fly (unilateral).
    pub tyre: TyreContact,
}

impl Model {
    /// The linear model of `car`.
    pub fn linear(car: QuarterCar) -> Self {
        Self {
            car,
            kind: ModelKind::Linear,
            form: PolynomialForm::Literal,
            tyre: TyreContact::Bilateral,
        }
    }

    /// The non-linear model of `car` with the given form of even powers.
    pub fn nonlinear(car: QuarterCar, form: PolynomialForm) -> Self {
        Self {
            car,
            kind: ModelKind::Nonlinear,
            form,
            tyre: TyreContact::Bilateral,
        }
    }

    /// Calls `v` with this model's force law as a concrete type, so that code generic over
    /// [`ForceLaw`] is monomorphised once per law rather than branching on each call.
    pub fn with_forces<V: ForcesVisitor>(&self, v: V) -> V::Output {
        match self.tyre {
            TyreContact::Bilateral => self.with_bilateral_forces(v),
            TyreContact::Unilateral => self.with_bilateral_forces(UnilateralVisitor {
                v,
                static_load: self.car.static_wheel_load(),
            }),
        }
    }

    /// The same model with a unilateral tyre.
    pub fn with_tyre(self, tyre: TyreContact) -> Self {
        Self { tyre, ..self }
    }

    fn with_bilateral_forces<V: ForcesVisitor>(&self, v: V) -> V::Output {
        fn damping<D: TyreDamping, V: ForcesVisitor>(m: &Model, v: V) -> V::Output {
            let c = &m.car;
            match (m.kind, m.form) {
                (ModelKind::Linear, _) => v.visit(LinearForces::<D>::new(c)),
                (ModelKind::Nonlinear, PolynomialForm::Literal) => {
                    v.visit(PolynomialForces::<Literal, D>::new(c))
                }
                (ModelKind::Nonlinear, PolynomialForm::SignPreserving) => {
                    v.visit(PolynomialForces::<SignPreserving, D>::new(c))
                }
            }
        }
        if self.car.ct == 0.0 {
            damping::<Undamped, V>(self, v)
        } else {
            damping::<Damped, V>(self, v)
        }
    }
}

/// Wraps the bilateral law in [`Unilateral`] before handing it on.
struct UnilateralVisitor<V> {
    v: V,
    static_load: f64,
}

impl<V: ForcesVisitor> ForcesVisitor for UnilateralVisitor<V> {
    type Output = V::Output;
    fn visit<F: ForceLaw>(self, f: F) -> V::Output {
        self.v.visit(Unilateral::new(f, self.static_load))
    }
}

/// Code to run with a concrete [`ForceLaw`]; see [`Model::with_forces`].
pub trait ForcesVisitor {
    /// What the visit returns.
    type Output;
    /// Run with force law `f`.
    fn visit<F: ForceLaw>(self, f: F) -> Self::Output;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_checks_every_parameter_by_its_rule() {
        let car = presets::preset("car-nl").expect("preset").car;
        assert!(car.validate("vehicle").is_ok());
        let positive = ["ms", "mus", "k1", "kt1"];
        let non_negative = ["c1", "ct"];
        for p in PARAMETERS {
            let rejects = |v: f64| {
                let mut c = car;
                c.set(p.name, v).expect("known");
                match c.validate("vehicle") {
                    Err(Error::Invalid { field, .. }) => {
                        assert_eq!(field, format!("vehicle.{}", p.name));
                        true
                    }
                    Err(other) => panic!("{other:?}"),
                    Ok(()) => false,
                }
            };
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(rejects(bad), "{} = {bad}", p.name);
            }
            let (zero, negative) = if positive.contains(&p.name) {
                (true, true)
            } else if non_negative.contains(&p.name) {
                (false, true)
            } else {
                (false, false)
            };
            assert_eq!(rejects(0.0), zero, "{} = 0", p.name);
            assert_eq!(rejects(-1.0), negative, "{} = -1", p.name);
        }
    }
}

//! Built-in vehicles: the study's Table 1 and qcar's documented non-linear choices.

use super::{ModelKind, QuarterCar};
use crate::error::{invalid, Error};

/// A named, documented parameter set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preset {
    /// Name used in flags and files.
    pub name: &'static str,
    /// One line saying what it is and where its numbers come from.
    pub description: &'static str,
    /// The model a run uses with this preset unless told otherwise.
    pub default_model: ModelKind,
    /// The parameters.
    pub car: QuarterCar,
}

const CAR: QuarterCar = QuarterCar {
    ms: 370.0,
    mus: 40.5,
    k1: 21_500.0,
    k2: 0.0,
    k3: 0.0,
    k4: 0.0,
    c1: 1_400.0,
    c2: 0.0,
    c3: 0.0,
    kt1: 190_900.0,
    kt2: 0.0,
    ct: 0.0,
};

const BUS: QuarterCar = QuarterCar {
    ms: 2_050.0,
    mus: 100.0,
    k1: 400_000.0,
    k2: 0.0,
    k3: 0.0,
    k4: 0.0,
    c1: 5_000.0,
    c2: 0.0,
    c3: 0.0,
    kt1: 2_000_000.0,
    kt2: 0.0,
    ct: 0.0,
};

/// qcar's non-linear choice over a linear car: each higher term is a stated fraction of
/// the linear term's force at a reference amplitude (deflection 0.1 m, relative velocity
/// 1 m/s, tyre deflection 0.1 m). Not the study's values: the study does not publish them.
const fn nonlinear(c: QuarterCar) -> QuarterCar {
    // Reference amplitudes d0 = 0.1 m, w0 = 1 m/s, e0 = 0.1 m; each factor below is the
    // stated fraction divided by the power of the amplitude, written so the products are
    // exact in floating point (0.5 / 0.1^2 = 50, 0.05 / 0.1^3 = 50, 0.1 / 0.1 = 1).
    QuarterCar {
        k2: -c.k1,       // -0.1 k1 / d0: firmer in bump (d < 0)
        k3: 50.0 * c.k1, // +0.5 k1 / d0^2: hardening
        k4: 50.0 * c.k1, // +0.05 k1 / d0^3
        c2: c.c1 / 5.0,  // +0.2 c1 / w0: firmer in rebound (w > 0)
        c3: c.c1 / 10.0, // +0.1 c1 / w0^2
        kt2: -c.kt1,     // -0.1 kt1 / e0: firmer in compression (e < 0)
        ..c
    }
}

/// Every built-in preset.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "car",
        description: "light-duty car, linear (the study's Table 1)",
        default_model: ModelKind::Linear,
        car: CAR,
    },
    Preset {
        name: "bus",
        description: "heavy-duty bus, linear (the study's Table 1)",
        default_model: ModelKind::Linear,
        car: BUS,
    },
    Preset {
        name: "car-nl",
        description: "car with polynomial spring, damper and tyre: linear terms from Table 1, higher terms qcar's own choice (the study does not publish them)",
        default_model: ModelKind::Nonlinear,
        car: nonlinear(CAR),
    },
    Preset {
        name: "bus-nl",
        description: "bus with polynomial spring, damper and tyre: linear terms from Table 1, higher terms qcar's own choice (the study does not publish them)",
        default_model: ModelKind::Nonlinear,
        car: nonlinear(BUS),
    },
];

/// Look a preset up by name.
pub fn preset(name: &str) -> Result<&'static Preset, Error> {
    PRESETS.iter().find(|p| p.name == name).ok_or_else(|| {
        invalid(
            "preset",
            name,
            format!(
                "one of {}",
                PRESETS
                    .iter()
                    .map(|p| p.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonlinear_presets_match_the_documented_table() {
        let c = preset("car-nl").unwrap().car;
        let expect = [
            21_500.0,
            -21_500.0,
            1_075_000.0,
            1_075_000.0,
            1_400.0,
            280.0,
            140.0,
            190_900.0,
            -190_900.0,
        ];
        let got = [c.k1, c.k2, c.k3, c.k4, c.c1, c.c2, c.c3, c.kt1, c.kt2];
        for (g, e) in got.iter().zip(expect) {
            assert_eq!(*g, e);
        }
        let b = preset("bus-nl").unwrap().car;
        let expect = [
            400_000.0, -400_000.0, 2e7, 2e7, 5_000.0, 1_000.0, 500.0, 2e6, -2e6,
        ];
        let got = [b.k1, b.k2, b.k3, b.k4, b.c1, b.c2, b.c3, b.kt1, b.kt2];
        for (g, e) in got.iter().zip(expect) {
            assert_eq!(*g, e);
        }
    }

    #[test]
    fn unknown_preset_lists_the_known_ones() {
        let e = preset("truck").unwrap_err().to_string();
        assert!(e.contains("truck") && e.contains("car-nl"), "{e}");
    }
}

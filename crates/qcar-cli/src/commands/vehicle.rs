//! The vehicle flags of every command that takes a vehicle (`run`, `sweep`, `modes`,
//! `frf`), declared once.

use super::{parse_assignment, scenario};
use clap::ValueEnum;
use qcar::model::{Model, ModelKind, PolynomialForm, TyreContact};
use qcar::Overrides;
use std::path::PathBuf;

/// Which vehicle: a preset, its force laws and tyre contact, parameter overrides.
#[derive(Debug, clap::Args)]
pub struct VehicleArgs {
    /// Vehicle preset: car, bus, car-nl, bus-nl (see `qcar presets`).
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// Force laws. Default: the preset's.
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Form of the even powers of the non-linear laws.
    #[arg(long, value_enum)]
    form: Option<FormArg>,
    /// Tyre contact: bilateral (can pull the wheel down) or unilateral (the wheel flies).
    #[arg(long, value_enum)]
    tyre: Option<TyreArg>,
    /// Override one vehicle parameter, e.g. --set k1=25000 (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    set: Vec<(String, f64)>,
}

/// `--model`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ModelArg {
    Linear,
    Nonlinear,
}

impl From<ModelArg> for ModelKind {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Linear => ModelKind::Linear,
            ModelArg::Nonlinear => ModelKind::Nonlinear,
        }
    }
}

/// `--form`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum FormArg {
    Literal,
    SignPreserving,
}

impl From<FormArg> for PolynomialForm {
    fn from(f: FormArg) -> Self {
        match f {
            FormArg::Literal => PolynomialForm::Literal,
            FormArg::SignPreserving => PolynomialForm::SignPreserving,
        }
    }
}

/// `--tyre`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TyreArg {
    Bilateral,
    Unilateral,
}

impl From<TyreArg> for TyreContact {
    fn from(t: TyreArg) -> Self {
        match t {
            TyreArg::Bilateral => TyreContact::Bilateral,
            TyreArg::Unilateral => TyreContact::Unilateral,
        }
    }
}

impl VehicleArgs {
    /// The overrides these flags give (the vehicle's; every other field empty).
    pub fn overrides(&self) -> Overrides {
        Overrides {
            preset: self.preset.clone(),
            model: self.model.map(Into::into),
            form: self.form.map(Into::into),
            tyre: self.tyre.map(Into::into),
            set: self.set.clone(),
            ..Overrides::default()
        }
    }
}

/// The vehicle of a command that analyses one (`modes`, `frf`): a scenario file's, or
/// the default scenario's, with the vehicle flags applied.
#[derive(Debug, clap::Args)]
pub struct ScenarioVehicle {
    /// Scenario file (TOML), checked whole, whose vehicle is used; flags override it.
    #[arg(long, short, value_name = "FILE")]
    config: Option<PathBuf>,
    #[command(flatten)]
    vehicle: VehicleArgs,
}

impl ScenarioVehicle {
    /// The vehicle's model (masses, tyre) and strut, when it has real elements.
    pub fn strut(&self) -> anyhow::Result<Option<(Model, qcar::strut::Strut)>> {
        let s = scenario(self.config.as_deref(), &self.vehicle.overrides())?;
        let setup = s.to_setup()?;
        Ok(setup.strut.map(|strut| (setup.simulation.model, strut)))
    }

    /// The model of the validated scenario, with its preset's name for display; for a
    /// vehicle with real elements, the strut linearised about the static position, and
    /// a note saying so.
    pub fn model(&self) -> anyhow::Result<(Model, String, Option<String>)> {
        let s = scenario(self.config.as_deref(), &self.vehicle.overrides())?;
        let setup = s.to_setup()?;
        let name = s.vehicle.preset_name().to_string();
        Ok(match &setup.strut {
            None => (setup.simulation.model, name, None),
            Some(strut) => {
                let m = setup.linearised();
                let note = format!(
                    "the strut ({}) linearised about the static position: k1 = {} N/m, c1 = {} N s/m{}",
                    strut.describe().join("; "),
                    qcar_present::table::num(m.car.k1),
                    qcar_present::table::num(m.car.c1),
                    if strut.friction().is_some() {
                        " (friction counts as its slope at rest, F0/v0)"
                    } else {
                        ""
                    }
                );
                (m, name, Some(note))
            }
        })
    }
}

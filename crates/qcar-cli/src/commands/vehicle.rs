//! The vehicle flags shared by the analysis commands (`modes`, `frf`).

use super::{parse_assignment, read_input};
use clap::ValueEnum;
use qcar::model::{Model, ModelKind, PolynomialForm, TyreContact};
use qcar::Scenario;
use std::path::PathBuf;

/// Which vehicle to analyse: a scenario file's `[vehicle]`, a preset, overrides.
#[derive(Debug, clap::Args)]
pub struct VehicleArgs {
    /// Scenario file (TOML) whose `[vehicle]` table is used; flags override it.
    #[arg(long, short, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Vehicle preset: car, bus, car-nl, bus-nl (see `qcar presets`).
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// Force laws. Default: the preset's.
    #[arg(long, value_enum)]
    model: Option<KindArg>,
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

#[derive(Debug, Clone, Copy, ValueEnum)]
enum TyreArg {
    Bilateral,
    Unilateral,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum KindArg {
    Linear,
    Nonlinear,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FormArg {
    Literal,
    SignPreserving,
}

impl VehicleArgs {
    /// The validated model, with the preset's name for display.
    pub fn model(&self) -> anyhow::Result<(Model, String)> {
        let mut s = match &self.config {
            Some(p) => Scenario::from_toml(&read_input(p)?, &p.display().to_string())?,
            None => Scenario::default(),
        };
        let v = &mut s.vehicle;
        if let Some(p) = &self.preset {
            v.preset = Some(p.clone());
        }
        if let Some(m) = self.model {
            v.model = Some(match m {
                KindArg::Linear => ModelKind::Linear,
                KindArg::Nonlinear => ModelKind::Nonlinear,
            });
        }
        if let Some(f) = self.form {
            v.form = Some(match f {
                FormArg::Literal => PolynomialForm::Literal,
                FormArg::SignPreserving => PolynomialForm::SignPreserving,
            });
        }
        if let Some(t) = self.tyre {
            v.tyre = Some(match t {
                TyreArg::Bilateral => TyreContact::Bilateral,
                TyreArg::Unilateral => TyreContact::Unilateral,
            });
        }
        for (k, val) in &self.set {
            v.set(k, *val).map_err(|e| e.for_field("--set"))?;
        }
        let name = v.preset.clone().unwrap_or_else(|| "car".into());
        Ok((v.to_model("vehicle")?, name))
    }
}

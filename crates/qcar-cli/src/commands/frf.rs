//! `qcar frf`: transmissibility curves of the quarter car, linear from its transfer
//! functions or non-linear by stepped-sine simulation.

use super::vehicle::ScenarioVehicle;
use crate::output::{figure_format, output_file, write_figure, writing};
use anyhow::Context;
use qcar::frf::{self, FrfOptions, FrfPoint, SteppedSineOptions};
use qcar::model::{Model, ModelKind};
use qcar_present::recipes;
use qcar_present::table::{num, Table};
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  qcar frf --csv car-frf.csv --plot car-frf.png
  qcar frf --preset bus --weighted --f-max 50
  qcar frf --preset car-nl --amplitude 0.05 --points 40 --plot nl.png
      (non-linear: stepped-sine simulation at 0.05 m, drawn over the linear curves)";

/// Arguments of `qcar frf`.
#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    vehicle: ScenarioVehicle,
    /// Lowest frequency, Hz.
    #[arg(long, default_value_t = 0.1, value_name = "HZ")]
    f_min: f64,
    /// Highest frequency, Hz.
    #[arg(long, default_value_t = 30.0, value_name = "HZ")]
    f_max: f64,
    /// Number of log-spaced frequencies.
    #[arg(long, default_value_t = 200)]
    points: usize,
    /// Also give the ISO 2631-1 Wk-weighted acceleration transmissibility.
    #[arg(long)]
    weighted: bool,
    /// Road amplitude of the stepped-sine runs of a non-linear model, m.
    #[arg(long, default_value_t = 0.01, value_name = "M")]
    amplitude: f64,
    /// Use stepped-sine simulation even for the linear model (a check of the solver).
    #[arg(long)]
    stepped: bool,
    /// Write the curves to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw the curves to this PNG or SVG file.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Print nothing to the terminal.
    #[arg(long, short)]
    quiet: bool,
}

/// Run `qcar frf`.
pub fn main(args: Args) -> anyhow::Result<()> {
    for (flag, p) in [("--csv", &args.csv), ("--plot", &args.plot)] {
        if let Some(p) = p {
            output_file(flag, p)?;
        }
    }
    if let Some(p) = &args.plot {
        figure_format("--plot", p)?;
    }
    let (model, name, note) = args.vehicle.model()?;
    let strut = args.vehicle.strut()?;
    let opts = FrfOptions {
        f_min: args.f_min,
        f_max: args.f_max,
        points: args.points,
        weighted: args.weighted,
    };
    // The options' fields are this command's flags.
    let flagged = |e: qcar::Error| match e.field() {
        Some(field) => {
            let flag = format!("--{}", field.replace('_', "-"));
            e.for_field(flag)
        }
        None => e,
    };
    let linear = frf::linear(&Model::linear(model.car), &opts).map_err(flagged)?;
    let stepped = args.stepped || model.kind == ModelKind::Nonlinear || strut.is_some();
    let curves = if stepped {
        let s = SteppedSineOptions {
            amplitude: args.amplitude,
            ..SteppedSineOptions::default()
        };
        match &strut {
            Some((m, strut)) => frf::stepped_sine_strut(m, strut, &opts, &s),
            None => frf::stepped_sine(&model, &opts, &s),
        }
        .map_err(flagged)?
    } else {
        linear.clone()
    };
    if curves.is_empty() {
        // Only when every frequency is an undamped eigenfrequency (c1 = ct = 0).
        return Err(qcar::error::invalid(
            "--f-min",
            args.f_min,
            "a frequency range not made only of undamped natural frequencies",
        )
        .into());
    }
    let what = if strut.is_some() {
        format!(
            "the strut with every element, stepped sine at A = {} m; the reference curve is the strut linearised about the static position",
            args.amplitude
        )
    } else if stepped {
        format!(
            "{} model, stepped sine at A = {} m",
            model.kind.name(),
            args.amplitude
        )
    } else {
        "linear model, transfer function".to_string()
    };
    if let Some(p) = &args.csv {
        qcar::io::write_atomic(p, |w| frf::write_csv(&curves, w)).with_context(writing("--csv"))?;
    }
    if let Some(p) = &args.plot {
        let reference = stepped.then_some(linear.as_slice());
        let title = format!("{name}: {what}");
        write_figure(&recipes::frf(&title, &curves, reference), p)?;
    }
    if !args.quiet {
        if let Some(n) = &note {
            println!("{n}");
        }
        print!("{}", render(&name, &what, &curves));
        for (p, w) in [(&args.csv, "curves"), (&args.plot, "plot")] {
            if let Some(p) = p {
                println!("wrote {w}: {}", p.display());
            }
        }
    }
    Ok(())
}

fn render(name: &str, what: &str, pts: &[FrfPoint]) -> String {
    let mut t = Table::new([
        "transmissibility",
        "unit",
        "peak",
        "at [Hz]",
        &format!("at {} Hz", num(pts[0].frequency)),
    ]);
    for c in frf::computed(pts) {
        let peak = pts.iter().max_by(|a, b| c.at(a).total_cmp(&c.at(b)));
        if let Some(pk) = peak {
            t.row([
                c.name.to_string(),
                c.unit.to_string(),
                num(c.at(pk)),
                num(pk.frequency),
                num(c.at(&pts[0])),
            ]);
        }
    }
    format!(
        "frequency response of {name} to road displacement ({what}), {} frequencies from {} to {} Hz\n{}",
        pts.len(),
        num(pts[0].frequency),
        num(pts[pts.len() - 1].frequency),
        t.render()
    )
}

//! `qcar frf`: transmissibility curves of the quarter car, linear from its transfer
//! functions or non-linear by stepped-sine simulation.

use super::vehicle::VehicleArgs;
use crate::output::{figure_format, output_file, write_figure, writing};
use anyhow::Context;
use qcar::frf::{self, FrfOptions, FrfPoint, SteppedSineOptions};
use qcar::model::{Model, ModelKind};
use qcar_present::figure::{Figure, Panel, Series, Style};
use qcar_present::table::{num, Table};
use std::io::Write;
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
    vehicle: VehicleArgs,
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
    let (model, name) = args.vehicle.model()?;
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
    let stepped = args.stepped || model.kind == ModelKind::Nonlinear;
    let curves = if stepped {
        let s = SteppedSineOptions {
            amplitude: args.amplitude,
            ..SteppedSineOptions::default()
        };
        frf::stepped_sine(&model, &opts, &s).map_err(flagged)?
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
    let what = if stepped {
        format!(
            "{} model, stepped sine at A = {} m",
            model.kind.name(),
            args.amplitude
        )
    } else {
        "linear model, transfer function".to_string()
    };
    if let Some(p) = &args.csv {
        qcar::io::write_atomic(p, |w| write_csv(&curves, w)).with_context(writing("--csv"))?;
    }
    if let Some(p) = &args.plot {
        let reference = stepped.then_some(linear.as_slice());
        write_figure(&figure(&format!("{name}: {what}"), &curves, reference), p)?;
    }
    if !args.quiet {
        print!("{}", render(&name, &what, &curves));
        for (p, w) in [(&args.csv, "curves"), (&args.plot, "plot")] {
            if let Some(p) = p {
                println!("wrote {w}: {}", p.display());
            }
        }
    }
    Ok(())
}

type Column = (&'static str, &'static str, fn(&FrfPoint) -> f64);

const COLUMNS: [Column; 5] = [
    ("sprung_displacement", "-", |p| p.sprung_displacement),
    ("sprung_acceleration", "(m/s^2)/m", |p| {
        p.sprung_acceleration
    }),
    ("weighted_acceleration", "(m/s^2)/m", |p| {
        p.weighted_acceleration.unwrap_or(f64::NAN)
    }),
    ("suspension_travel", "-", |p| p.suspension_travel),
    ("tyre_force", "N/m", |p| p.tyre_force),
];

fn write_csv(pts: &[FrfPoint], w: &mut impl Write) -> std::io::Result<()> {
    let weighted = pts.iter().any(|p| p.weighted_acceleration.is_some());
    let cols: Vec<&Column> = COLUMNS
        .iter()
        .filter(|c| weighted || c.0 != "weighted_acceleration")
        .collect();
    write!(w, "frequency [Hz],sprung_phase [deg]")?;
    for c in &cols {
        write!(w, ",{} [{}]", c.0, c.1)?;
    }
    writeln!(w)?;
    for p in pts {
        write!(w, "{},{}", p.frequency, p.sprung_phase_deg)?;
        for c in &cols {
            write!(w, ",{}", (c.2)(p))?;
        }
        writeln!(w)?;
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
    for c in &COLUMNS {
        if c.0 == "weighted_acceleration" && pts[0].weighted_acceleration.is_none() {
            continue;
        }
        let peak = pts.iter().max_by(|a, b| (c.2)(a).total_cmp(&(c.2)(b)));
        if let Some(pk) = peak {
            t.row([
                c.0.to_string(),
                c.1.to_string(),
                num((c.2)(pk)),
                num(pk.frequency),
                num((c.2)(&pts[0])),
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

fn figure(title: &str, pts: &[FrfPoint], linear: Option<&[FrfPoint]>) -> Figure {
    let f: Vec<f64> = pts.iter().map(|p| p.frequency).collect();
    let panel = |title: &str, y_label: &str, cols: &[usize]| {
        let mut series = Vec::new();
        for (i, &c) in cols.iter().enumerate() {
            let col = &COLUMNS[c];
            if col.0 == "weighted_acceleration" && pts[0].weighted_acceleration.is_none() {
                continue;
            }
            let label = if linear.is_some() {
                format!("{} (simulated)", col.0)
            } else {
                col.0.to_string()
            };
            series.push(Series::line(label, f.clone(), pts.iter().map(col.2).collect()).colored(i));
            if let Some(l) = linear {
                series.push(
                    Series::line(
                        format!("{} (linear)", col.0),
                        l.iter().map(|p| p.frequency).collect(),
                        l.iter().map(col.2).collect(),
                    )
                    .styled(Style::Dashed)
                    .colored(i),
                );
            }
        }
        Panel {
            title: title.into(),
            x_label: "frequency [Hz]".into(),
            y_label: y_label.into(),
            series,
            log_x: true,
            log_y: true,
        }
    };
    Figure {
        title: title.into(),
        panels: vec![
            panel("sprung displacement / road", "|x1/r| [-]", &[0]),
            panel("sprung acceleration / road", "|a1/r| [(m/s^2)/m]", &[1, 2]),
            panel("suspension travel / road", "|(x1-x2)/r| [-]", &[3]),
            panel("dynamic tyre force / road", "|Ft/r| [N/m]", &[4]),
        ],
        columns: 2,
        ..Figure::default()
    }
}

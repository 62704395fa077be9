//! `qcar fit`: force laws fitted to measured data (a damper dyno, a spring rig).

use super::read_input;
use crate::output::{figure_format, output_file, write_figure, writing};
use anyhow::Context;
use clap::ValueEnum;
use qcar::fit::{fit, Element, Fit, FitOptions};
use qcar::model::PolynomialForm;
use qcar_present::table::{num, Table};
use std::path::PathBuf;

const EXAMPLES: &str = "\
The CSV holds one x,force row per line (a header line and # comments are skipped), in
qcar's convention: extension (rebound) positive, force positive resisting extension;
--compression-positive flips both columns of data written the other way.

Examples:
  qcar fit damper examples/dyno.csv
  qcar fit damper examples/dyno.csv --table-points 12 --table --toml damper.toml --plot fit.svg
  qcar fit spring examples/rig.csv --form sign-preserving --terms 3";

/// Arguments of `qcar fit`.
#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES, allow_negative_numbers = true)]
pub struct Args {
    /// What the data measure: damper (velocity m/s, force N) or spring (deflection m,
    /// force N).
    #[arg(value_enum)]
    element: ElementArg,
    /// CSV file of x,force rows.
    data: PathBuf,
    /// Form of the even powers the model will use.
    #[arg(long, value_enum, default_value = "literal")]
    form: FormArg,
    /// Coefficients to fit, from the linear one (damper 1-3, spring 1-4; default all).
    #[arg(long, value_name = "N")]
    terms: Option<usize>,
    /// Also fit a smoothed table on this many evenly spaced knots.
    #[arg(long, value_name = "N", default_value_t = 0)]
    table_points: usize,
    /// Write the smoothed table, not the coefficients, to --toml (needs --table-points).
    #[arg(long)]
    table: bool,
    /// The data are written compression positive: flip both columns.
    #[arg(long)]
    compression_positive: bool,
    /// Write a ready-to-use [vehicle] fragment to this TOML file.
    #[arg(long, value_name = "FILE")]
    toml: Option<PathBuf>,
    /// Plot the data, the fit and the residuals to this file (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Write the fit (coefficients, standard errors, residuals) to this JSON file.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Print nothing to the terminal.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ElementArg {
    Damper,
    Spring,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FormArg {
    Literal,
    SignPreserving,
}

/// Run `qcar fit`.
pub fn main(args: Args) -> anyhow::Result<()> {
    for (flag, p) in [
        ("--toml", &args.toml),
        ("--plot", &args.plot),
        ("--json", &args.json),
    ] {
        if let Some(p) = p {
            output_file(flag, p)?;
        }
    }
    if let Some(p) = &args.plot {
        figure_format("--plot", p)?;
    }
    if args.table && args.table_points == 0 {
        return Err(qcar::error::invalid(
            "--table",
            "given",
            "--table-points N as well (the table to write is fitted on N knots)",
        )
        .into());
    }
    let element = match args.element {
        ElementArg::Damper => Element::Damper,
        ElementArg::Spring => Element::Spring,
    };
    let (what, unit) = element.abscissa();
    let text = read_input(&args.data)?;
    let (mut x, mut force) =
        qcar::input::parse_pairs(&text, &args.data, [what, "force"], unit, false)?;
    if args.compression_positive {
        x.iter_mut().for_each(|v| *v = -*v);
        force.iter_mut().for_each(|v| *v = -*v);
    }
    let opts = FitOptions {
        form: match args.form {
            FormArg::Literal => PolynomialForm::Literal,
            FormArg::SignPreserving => PolynomialForm::SignPreserving,
        },
        terms: args.terms,
        table_points: args.table_points,
    };
    let origin = args.data.display().to_string();
    let result = fit(element, &x, &force, &opts).map_err(|e| {
        // The library names the data and its options; here they are the file and flags.
        match e.field().map(str::to_string) {
            Some(f) if f.starts_with("data") => e.for_field(format!("{origin} ({f})")),
            Some(f) => e.for_field(format!("--{}", f.replace('_', "-"))),
            None => e,
        }
    })?;
    if let Some(p) = &args.toml {
        qcar::io::write_text(p, &result.vehicle_toml(&origin, args.table))
            .with_context(writing("--toml"))?;
    }
    if let Some(p) = &args.json {
        qcar::io::write_text(p, &serde_json::to_string_pretty(&result)?)
            .with_context(writing("--json"))?;
    }
    if let Some(p) = &args.plot {
        let title = format!("{} fitted to {origin}", element.name());
        write_figure(&qcar_present::recipes::fit(&title, &result), p)?;
    }
    if !args.quiet {
        print!("{}", render(&result, &origin));
        for (p, w) in [
            (&args.toml, "vehicle fragment"),
            (&args.plot, "plot"),
            (&args.json, "fit"),
        ] {
            if let Some(p) = p {
                println!("wrote {w}: {}", p.display());
            }
        }
    }
    Ok(())
}

fn render(f: &Fit, origin: &str) -> String {
    let (what, unit) = f.element.abscissa();
    let mut t = Table::new(["coefficient", "value", "std. error", "unit"]).left_aligned(3);
    for c in &f.coefficients {
        t.row([
            c.name.to_string(),
            num(c.value),
            num(c.standard_error),
            c.unit.to_string(),
        ]);
    }
    let mut out = format!(
        "{} force against {what} [{unit}] from {origin}: {} points, {} form\n{}",
        f.element.name(),
        f.points,
        f.form.name(),
        t.render()
    );
    out.push_str(&format!(
        "residual r.m.s. {} N (standard deviation {} N), R^2 = {}\n",
        num(f.residual_rms),
        num(f.residual_sd),
        num(f.r_squared)
    ));
    if !f.rises_over_the_data() {
        out.push_str(&format!(
            "warning: the fitted polynomial's slope is positive only from {} to {} {unit}, inside \
             the data's range: beyond, its force falls with {what}, which no real {} does; a \
             smoothed table (--table-points) follows the data\n",
            num(f.rising.0),
            num(f.rising.1),
            f.element.name()
        ));
    }
    if let Some(tb) = &f.table {
        out.push_str(&format!(
            "smoothed table: {} knots from {} to {} {unit}, residual r.m.s. {} N\n",
            tb.x.len(),
            num(tb.x[0]),
            num(tb.x[tb.x.len() - 1]),
            num(tb.residual_rms)
        ));
    }
    out
}

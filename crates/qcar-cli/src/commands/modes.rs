//! `qcar modes`: natural frequencies, damping ratios and mode shapes of the linear model.

use super::vehicle::ScenarioVehicle;
use crate::output::{output_file, writing};
use anyhow::Context;
use qcar::io;
use qcar::modal::{modes, Mode};
use qcar_present::table::{num, Table};
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  qcar modes                          the study's car
  qcar modes --preset bus --set c1=8000
  qcar modes --preset car-nl --json modes.json   (the linear part of a non-linear car)";

/// Arguments of `qcar modes`.
#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    vehicle: ScenarioVehicle,
    /// Write the modes to this JSON file.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Print nothing to the terminal.
    #[arg(long, short)]
    quiet: bool,
}

/// Run `qcar modes`.
pub fn main(args: Args) -> anyhow::Result<()> {
    if let Some(p) = &args.json {
        output_file("--json", p)?;
    }
    let (model, name, note) = args.vehicle.model()?;
    let m = modes(&model.car)?;
    if let Some(p) = &args.json {
        let text = serde_json::to_string_pretty(&m)?;
        io::write_text(p, &text).with_context(writing("--json"))?;
    }
    if !args.quiet {
        if let Some(n) = &note {
            println!("{n}");
        }
        print!("{}", render(&name, &m));
        if let Some(p) = &args.json {
            println!("wrote modes: {}", p.display());
        }
    }
    Ok(())
}

fn render(name: &str, modes: &[Mode]) -> String {
    let mut t = Table::new([
        "mode",
        "f_n [Hz]",
        "f_d [Hz]",
        "damping ratio",
        "eigenvalue [1/s]",
        "x1 shape",
        "x2 shape",
    ]);
    let shape =
        |c: &qcar::modal::ShapeComponent| format!("{} at {:.1} deg", num(c.amplitude), c.phase_deg);
    for m in modes {
        t.row([
            m.name.to_string(),
            num(m.natural_frequency),
            num(m.damped_frequency),
            num(m.damping_ratio),
            format!(
                "{} {} {}i",
                num(m.eigenvalue_re),
                if m.eigenvalue_im < 0.0 { "-" } else { "+" },
                num(m.eigenvalue_im.abs())
            ),
            shape(&m.sprung),
            shape(&m.unsprung),
        ]);
    }
    format!(
        "modes of {name} (linear part: k1, c1, kt1, ct)\n{}",
        t.render()
    )
}

//! `qcar presets`: the built-in vehicles.

use qcar::model::{PARAMETERS, PRESETS};
use qcar_present::table::{num, Table};

/// Arguments of `qcar presets`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Run `qcar presets`.
pub fn main(args: Args) -> anyhow::Result<()> {
    if args.json {
        let v: Vec<_> = PRESETS
            .iter()
            .map(|p| {
                serde_json::json!({
                    "name": p.name,
                    "description": p.description,
                    "default_model": p.default_model.name(),
                    "parameters": p.car,
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    let mut header = vec!["parameter".to_string(), "unit".to_string()];
    header.extend(PRESETS.iter().map(|p| p.name.to_string()));
    let mut t = Table::new(header);
    for par in PARAMETERS {
        let mut row = vec![
            format!("{} ({})", par.name, par.description),
            par.unit.to_string(),
        ];
        row.extend(
            PRESETS
                .iter()
                .map(|p| num(p.car.get(par.name).unwrap_or(f64::NAN))),
        );
        t.row(row);
    }
    let mut model = vec!["default model".to_string(), String::new()];
    model.extend(PRESETS.iter().map(|p| p.default_model.name().to_string()));
    t.row(model);
    print!("{}", t.render());
    println!();
    for p in PRESETS {
        println!("{:<7} {}", p.name, p.description);
    }
    println!(
        "\nOverride any parameter with --set NAME=VALUE (qcar run) or in a scenario's [vehicle] table."
    );
    Ok(())
}

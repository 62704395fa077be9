//! `qcar road`: generate a road and write it; for an ISO 8608 road, check the estimated
//! PSD of the generated profile against its class line.

use super::parse_road;
use crate::output::{figure_format, output_file, write_figure, writing};
use anyhow::Context;
use qcar::road::iso8608::PsdCheck;
use qcar::road::{BuiltRoad, Road, RoadSpec};
use qcar_present::recipes;
use qcar_present::table::{num, Table};
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  qcar road --road iso8608:class=D,length=1000,seed=7 --csv road-d.csv --plot psd.png
  qcar road --road bump:height=0.08,length=0.6,speed=8 --duration 2 --csv bump.csv

An ISO 8608 road is written as its spatial profile (distance, elevation) and its Welch
PSD estimate is checked against the class line; any other road is written as elevation
and rate against time.";

/// Most samples written for a road other than ISO 8608.
const MAX_SAMPLES: usize = 10_000_000;

/// Arguments of `qcar road`.
#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Road: TYPE[:key=value,...].
    #[arg(long, value_name = "ROAD", default_value = "iso8608")]
    road: String,
    /// Welch segment length for the PSD check, m (ISO 8608 only). Default: an eighth of
    /// the profile.
    #[arg(long, value_name = "M")]
    segment: Option<f64>,
    /// Time span written for roads other than ISO 8608, s. Default: 5.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Time step written for roads other than ISO 8608, s. Default: 0.001.
    #[arg(long, value_name = "S")]
    step: Option<f64>,
    /// Write the road to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw the PSD check (ISO 8608) or the road (others) to this PNG or SVG file.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Print nothing to the terminal.
    #[arg(long, short)]
    quiet: bool,
}

/// Run `qcar road`.
pub fn main(args: Args) -> anyhow::Result<()> {
    for (flag, p) in [("--csv", &args.csv), ("--plot", &args.plot)] {
        if let Some(p) = p {
            output_file(flag, p)?;
        }
    }
    if let Some(p) = &args.plot {
        figure_format("--plot", p)?;
    }
    let spec = parse_road(&args.road)?;
    let road = spec.build("road")?;
    // Everything is checked before the first byte of any output is written.
    match (&spec, &road) {
        (RoadSpec::Iso8608(_), BuiltRoad::Iso8608(r)) => {
            for (flag, given) in [("--duration", args.duration), ("--step", args.step)] {
                if let Some(v) = given {
                    return Err(qcar::error::invalid(
                        flag,
                        v,
                        "no value for an ISO 8608 road, which is written as its spatial profile",
                    )
                    .into());
                }
            }
            let p = &r.profile;
            let seg = args.segment.unwrap_or(p.length / 8.0);
            if !(seg.is_finite() && seg > 0.0 && seg <= p.length) {
                return Err(qcar::error::invalid(
                    "--segment",
                    seg,
                    format!("a length > 0 m and <= the profile's {} m", p.length),
                )
                .into());
            }
            let check = p.check_psd(seg).ok_or_else(|| {
                qcar::error::invalid(
                    "--segment",
                    seg,
                    "a segment long enough that ten estimate bins fit below 0.8 n_max",
                )
            })?;
            if let Some(path) = &args.csv {
                qcar::io::write_atomic(path, |w| qcar::io::write_profile_csv(r, w))
                    .with_context(writing("--csv"))?;
            }
            if !args.quiet {
                print!("{}", render_check(&spec.describe(), p, &check));
            }
            if let Some(path) = &args.plot {
                write_figure(&recipes::psd_check(&spec.describe(), p, &check), path)?;
            }
        }
        _ => {
            if let Some(seg) = args.segment {
                return Err(qcar::error::invalid(
                    "--segment",
                    seg,
                    "no value for this road (the PSD check is made for ISO 8608 roads only)",
                )
                .into());
            }
            let (duration, step) = (args.duration.unwrap_or(5.0), args.step.unwrap_or(0.001));
            for (v, name) in [(duration, "--duration"), (step, "--step")] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(qcar::error::invalid(name, v, "a finite time > 0 s").into());
                }
            }
            let n = (duration / step).ceil();
            if n > MAX_SAMPLES as f64 {
                // The flag given is at fault: a long span at the default step, or a fine
                // step over the default span; when both are given, the span.
                let (flag, value, allowed) = if args.step.is_some() && args.duration.is_none() {
                    (
                        "--step",
                        step,
                        format!("a step of at least {duration} s / {MAX_SAMPLES}"),
                    )
                } else {
                    (
                        "--duration",
                        duration,
                        format!("a span of at most {MAX_SAMPLES} steps of {step} s"),
                    )
                };
                return Err(qcar::error::invalid(flag, value, allowed).into());
            }
            let t: Vec<f64> = (0..=n as usize)
                .map(|i| (i as f64 * step).min(duration))
                .collect();
            let rs: Vec<(f64, f64)> = t.iter().map(|&ti| road.sample(ti)).collect();
            if let Some(path) = &args.csv {
                qcar::io::write_atomic(path, |w| qcar::io::write_road_csv(&t, &rs, w))
                    .with_context(writing("--csv"))?;
            }
            let jumps = road.discontinuities(0.0, duration);
            let (lo, hi) = rs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (r, _)| {
                    (a.min(*r), b.max(*r))
                });
            if !args.quiet {
                println!("road            {}", spec.describe());
                println!(
                    "elevation       {} to {} m over {} s",
                    num(lo),
                    num(hi),
                    num(duration)
                );
                let j: Vec<String> = jumps.iter().map(|v| format!("{v:.4}")).collect();
                println!(
                    "discontinuities {}",
                    if j.is_empty() {
                        "none".into()
                    } else {
                        format!("{} s", j.join(", "))
                    }
                );
            }
            if let Some(path) = &args.plot {
                write_figure(&recipes::road(&spec.describe(), &t, &rs), path)?;
            }
        }
    }
    if !args.quiet {
        for (p, w) in [(&args.csv, "road"), (&args.plot, "plot")] {
            if let Some(p) = p {
                println!("wrote {w}: {}", p.display());
            }
        }
    }
    Ok(())
}

fn render_check(desc: &str, p: &qcar::road::RandomProfile, c: &PsdCheck) -> String {
    let rms = (p.values.iter().map(|v| v * v).sum::<f64>() / p.values.len() as f64).sqrt();
    let (n_lo, n_hi) = p.band();
    let mut t = Table::new(["", "value", "unit"]);
    t.row(["Gd(n0 = 0.1 cycles/m)", &num(p.gd_n0), "m^3"]);
    t.row([
        "components".to_string(),
        format!("{} from {} to {}", p.components.len(), num(n_lo), num(n_hi)),
        "cycles/m".into(),
    ]);
    t.row(["grid spacing", &num(p.dx), "m"]);
    t.row(["r.m.s. elevation", &num(rms), "m"]);
    t.row([
        "Welch segments (Hann, 50 %)".to_string(),
        format!(
            "{} of {} m",
            c.psd.segments,
            num(p.dx * 2.0 * (c.psd.frequency.len() - 1) as f64)
        ),
        String::new(),
    ]);
    t.row(["degrees of freedom", &num(c.psd.dof), ""]);
    t.row([
        format!("{} % scatter of estimate / line", 100.0 * c.coverage),
        format!("{} to {}", num(c.interval.0), num(c.interval.1)),
        String::new(),
    ]);
    let (b0, b1) = (c.bands[0].n, c.bands[c.bands.len() - 1].n);
    t.row([
        "checked band".to_string(),
        format!("{} to {} ({} bins)", num(b0), num(b1), c.bands.len()),
        "cycles/m".into(),
    ]);
    t.row([
        "bins within the scatter".to_string(),
        format!("{:.1} %", 100.0 * c.fraction_within),
        "".into(),
    ]);
    t.row([
        "mean ln(estimate / line)",
        &format!("{:+.4}", c.mean_log_ratio),
        "",
    ]);
    format!("road  {desc}\n{}", t.render())
}

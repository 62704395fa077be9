//! `qcar study`: the reference study redone, with its tables, figures and a report.

use super::read_input;
use crate::output::{output_dir, writing};
use anyhow::Context;
use qcar_study::{StudyRun, StudySpec};
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  qcar study                              the study's 8 cases, report in ./qcar-study/
  qcar study --out /tmp/study             the same, written elsewhere
  qcar study --print-config > my.toml     the study's file, to edit into a variant
  qcar study --config my.toml             run the variant

Writes report.html (self-contained), comparison.csv, accuracy.csv, study.json,
figures/*.svg and *.png, and series/*.csv (every signal of every case). Files already
there are replaced.";

/// Arguments of `qcar study`.
#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Study file (TOML). Default: the reference study, as in scenarios/study.toml.
    #[arg(long, short, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Folder for the report, tables, figures and time series.
    #[arg(long, short, value_name = "DIR", default_value = "qcar-study")]
    out: PathBuf,
    /// Print nothing to the terminal.
    #[arg(long, short)]
    quiet: bool,
    /// Print the reference study's file (scenarios/study.toml), to copy and edit, and exit.
    #[arg(long, conflicts_with_all = ["config", "quiet"])]
    print_config: bool,
}

/// Run `qcar study`.
pub fn main(args: Args) -> anyhow::Result<()> {
    if args.print_config {
        print!("{}", qcar_study::BUILTIN_TOML);
        return Ok(());
    }
    let spec = match &args.config {
        Some(p) => {
            let mut spec = StudySpec::from_toml(&read_input(p)?, &p.display().to_string())?;
            // Element tables' files are named from the study file's folder.
            if let Some(dir) = p.parent() {
                spec.resolve_files(dir);
            }
            spec
        }
        None => StudySpec::builtin()?,
    };
    let study = spec.to_study()?;
    output_dir("--out", &args.out)?;
    let run = StudyRun::of(spec, study)?;
    let written = run
        .write(&args.out)
        .with_context(writing("the study's files"))?;
    if !args.quiet {
        print!("{}", qcar_study::text::render(&run.results));
        println!(
            "\nwrote {} (open it in a browser) and {} more files in {}: tables (CSV, JSON), \
             figures (SVG, PNG), time series",
            written.report.display(),
            written.files.len(),
            args.out.display()
        );
    }
    Ok(())
}

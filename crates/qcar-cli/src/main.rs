//! `qcar`: the command-line front of the qcar library. It parses, calls the library and
//! presents; it holds no physics.

mod commands;
mod errors;
mod output;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Quarter-car suspension ride dynamics.
#[derive(Debug, Parser)]
#[command(name = "qcar", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Redo the reference study: its tables beside qcar's, figures, accuracy, HTML report.
    Study(commands::study::Args),
    /// Simulate one quarter car over one road and summarise every signal.
    Run(Box<commands::run::Args>),
    /// List the built-in vehicles with their parameters and units.
    Presets(commands::presets::Args),
    /// Natural frequencies, damping ratios and mode shapes of the linear model.
    Modes(commands::modes::Args),
    /// Transmissibility curves: linear transfer functions, or stepped sine.
    Frf(Box<commands::frf::Args>),
    /// Generate a road, write it, and check an ISO 8608 road's PSD against its class.
    Road(commands::road::Args),
    /// Fit a damper's or spring's force law to measured data: polynomial coefficients
    /// with standard errors, a smoothed table, a [vehicle] fragment, a figure.
    Fit(Box<commands::fit::Args>),
    /// Run many cases (a grid, a list or a sample of parameters) through the batch
    /// engine; one CSV row of metrics per case, a trade-off map with its Pareto front.
    Sweep(Box<commands::sweep::Args>),
    /// The interactive explorer: a local web page whose plots, ride numbers and
    /// animation follow every slider.
    Explore(commands::explore::Args),
    /// Batch engine throughput as JSON (for bench/compare.py).
    #[command(hide = true)]
    BenchBatch(commands::bench::Args),
}

/// Exit code for input that was rejected before any work (usage, values, files).
pub const EXIT_USAGE: u8 = 2;
/// Exit code for a run that failed while computing (divergence, I/O).
pub const EXIT_FAILURE: u8 = 1;

/// Die quietly when the reader of our output goes away (`qcar run | head`), as command-line
/// tools do, instead of panicking on the failed write: Rust ignores SIGPIPE by default.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to the default before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    restore_sigpipe();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { EXIT_USAGE } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match cli.command {
        Command::Run(a) => commands::run::main(*a).map(|()| 0),
        Command::Presets(a) => commands::presets::main(a).map(|()| 0),
        Command::Modes(a) => commands::modes::main(a).map(|()| 0),
        Command::Frf(a) => commands::frf::main(*a).map(|()| 0),
        Command::Road(a) => commands::road::main(a).map(|()| 0),
        Command::Study(a) => commands::study::main(a).map(|()| 0),
        Command::Sweep(a) => commands::sweep::main(*a),
        Command::Explore(a) => commands::explore::main(a).map(|()| 0),
        Command::Fit(a) => commands::fit::main(*a).map(|()| 0),
        Command::BenchBatch(a) => commands::bench::main(a).map(|()| 0),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {}", errors::message(&e));
            ExitCode::from(errors::exit_code(&e))
        }
    }
}

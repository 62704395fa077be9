//! `qcar explore`: the interactive suspension explorer in the browser.

use qcar_explore::{open_browser, serve, ExploreOptions, ServeError};
use std::net::IpAddr;

const EXAMPLES: &str = "\
Examples:
  qcar explore                       serve on 127.0.0.1:8421 (or a free port) and open the page
  qcar explore --port 0 --no-open    any free port; print the address only
  qcar explore --host 0.0.0.0        reachable from other machines (no measured profiles then)

The page: every vehicle parameter as a slider, the preset, linear or non-linear model,
form and tyre contact; every road kind with its fields; the solver. Time histories, the
frequency response with the modes, the ride numbers and an animation of the quarter car
follow every change; \"pin\" keeps a design to compare against, \"export\" writes the
scenario as TOML for `qcar run -c`, and the address holds the page's state.";

/// Arguments of `qcar explore`.
#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Port to listen on; 0 picks a free one [default: 8421, or a free one when taken].
    #[arg(long)]
    port: Option<u16>,
    /// Address to listen on. Anything but loopback lets other machines use the
    /// explorer (and refuses measured-profile roads, which read this machine's files).
    #[arg(long, default_value = "127.0.0.1", value_name = "ADDR")]
    host: IpAddr,
    /// Do not open the page in the default browser.
    #[arg(long)]
    no_open: bool,
    /// Requests answered at once.
    #[arg(long, default_value_t = 4, value_name = "N")]
    threads: usize,
}

/// Run `qcar explore` until interrupted.
pub fn main(args: Args) -> anyhow::Result<()> {
    if args.threads == 0 {
        return Err(qcar::error::invalid("--threads", 0usize, "at least 1 thread").into());
    }
    if !args.host.is_loopback() {
        eprintln!(
            "warning: listening on {}, not loopback: anyone who can reach this machine can use \
             the explorer (measured-profile roads are refused)",
            args.host
        );
    }
    let mut options = ExploreOptions {
        host: args.host,
        port: args.port.unwrap_or(ExploreOptions::DEFAULT_PORT),
        threads: args.threads,
        ..ExploreOptions::default()
    };
    let server = match serve(&options) {
        Err(ServeError::Bind { in_use: true, .. }) if args.port.is_none() => {
            options.port = 0;
            serve(&options)?
        }
        other => other?,
    };
    let mut url = server.url();
    if server.addr().ip().is_unspecified() {
        // Every address of this machine: this one reaches it from here.
        let local = std::net::SocketAddr::new([127, 0, 0, 1].into(), server.addr().port());
        println!("qcar explore: listening on {}", server.addr());
        url = format!("http://{local}/");
    }
    println!("qcar explore: {url}  (Ctrl-C to stop)");
    if !args.no_open {
        if let Err(why) = open_browser(&url) {
            println!("could not open a browser ({why}): open {url} yourself");
        }
    }
    server.run()?;
    Ok(())
}

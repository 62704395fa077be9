//! `qcar run`: one quarter car over one road.

use super::vehicle::VehicleArgs;
use super::{parse_road, scenario};
use crate::output::{figure_format, output_file, write_figure, writing};
use anyhow::Context;
use clap::ValueEnum;
use qcar::metrics::iso2631::Weighting;
use qcar::metrics::{analyse, MetricsOptions, RideMetrics, WeightingMethod};
use qcar::model::{ModelKind, TyreContact};
use qcar::scenario::{MethodKind, Overrides, Scenario};
use qcar::{io, Response};
use qcar_present::recipes::{time_histories, TimeHistories};
use qcar_present::table::{num, Table};
use std::path::PathBuf;

const EXAMPLES: &str = "\
Examples:
  qcar run                                   the study's car, linear, sine road, RK4 0.005 s
  qcar run --preset car-nl --road step       qcar's non-linear car over the 0.15 m step at 1 s
  qcar run --preset bus --road sine:speed=9.5,wavelength=2
  qcar run --set k1=25000 --set c1=1800 --solver dopri5 --rtol 1e-9 --csv car.csv
  qcar run --config scenarios/car-sine.toml --json summary.json
  qcar run --road bump:height=0.1,speed=10 --tyre unilateral --solver dopri5
  qcar run --road iso8608:class=D,speed=25,seed=7 --duration 20 --solver dopri5";

const RIDE: &str = "\
After the signal table comes a ride section: ISO 2631-1 comfort (a_w, crest factor,
VDV, MTVV, reaction, whether the basic method suffices), dynamic tyre load and wheel
lift-off, suspension working space and the body's settling; --json includes it.";

/// The help's closing text: the examples, every road kind with its defaults (from the
/// registry of road kinds), and what the ride section holds.
fn after_help() -> String {
    let roads: Vec<String> = qcar::road::KINDS
        .iter()
        .map(|k| format!("  {}", k.example()))
        .collect();
    format!(
        "{EXAMPLES}\n\nFlags override the scenario file. Road parameters go after the road \
         type;\neach kind at its defaults (`qcar sweep --help` lists every field):\n{}\n\n{RIDE}",
        roads.join("\n")
    )
}

/// Arguments of `qcar run`.
#[derive(Debug, clap::Args)]
#[command(after_help = after_help(), allow_negative_numbers = true)]
pub struct Args {
    /// Scenario file (TOML); flags given too override it.
    #[arg(long, short, value_name = "FILE")]
    config: Option<PathBuf>,

    #[command(flatten)]
    vehicle: VehicleArgs,

    /// Road: TYPE[:key=value,...], e.g. step:height=0.1,time=0.5.
    #[arg(long, value_name = "ROAD")]
    road: Option<String>,

    /// Solver.
    #[arg(long, value_enum)]
    solver: Option<Solver>,
    /// RK4 step, s.
    #[arg(long, value_name = "S")]
    step: Option<f64>,
    /// DOPRI5 relative tolerance.
    #[arg(long)]
    rtol: Option<f64>,
    /// DOPRI5 absolute tolerance.
    #[arg(long)]
    atol: Option<f64>,
    /// DOPRI5 largest step, s.
    #[arg(long, value_name = "S")]
    max_step: Option<f64>,

    /// Simulated time, s.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Interval between output samples, s.
    #[arg(long, value_name = "S")]
    output_step: Option<f64>,

    /// ISO 2631-1 weighting of the sprung acceleration for the comfort figures.
    #[arg(long, value_enum, default_value = "wk")]
    weighting: WeightingArg,
    /// How the acceleration is weighted: exact (FFT, right up to Nyquist) or digital
    /// (bilinear filter, accurate to a twentieth of the sample rate).
    #[arg(long, value_enum, default_value = "exact")]
    weighting_method: MethodArg,

    /// Write every signal at every output time to this CSV file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the summary (peaks, min, max, r.m.s. per signal) to this JSON file.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Plot x1, v1, a1, x2, suspension travel and tyre force against time, the road
    /// beneath x1 and x2, to this file (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Plot the strut's force laws (spring with stops against deflection, damper with
    /// friction against velocity) to this file (.svg or .png); for a vehicle with real
    /// elements ([vehicle.spring], [vehicle.damper], ...).
    #[arg(long, value_name = "FILE")]
    elements_plot: Option<PathBuf>,
    /// Print nothing to the terminal.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum WeightingArg {
    Wk,
    Wd,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum MethodArg {
    Exact,
    Digital,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Solver {
    /// Fixed-step classical Runge-Kutta.
    Rk4,
    /// Adaptive Dormand-Prince 5(4).
    Dopri5,
    /// Exact discrete-time propagator (linear model only; uses --step).
    Exact,
}

impl From<Solver> for MethodKind {
    fn from(s: Solver) -> Self {
        match s {
            Solver::Rk4 => MethodKind::Rk4,
            Solver::Dopri5 => MethodKind::Dopri5,
            Solver::Exact => MethodKind::Exact,
        }
    }
}

impl Args {
    /// The scenario the file and flags describe, not yet validated.
    fn scenario(&self) -> anyhow::Result<Scenario> {
        let overrides = Overrides {
            road: self.road.as_deref().map(parse_road).transpose()?,
            method: self.solver.map(Into::into),
            step: self.step,
            rtol: self.rtol,
            atol: self.atol,
            max_step: self.max_step,
            duration: self.duration,
            output_step: self.output_step,
            ..self.vehicle.overrides()
        };
        scenario(self.config.as_deref(), &overrides)
    }
}

/// Run `qcar run`.
pub fn main(args: Args) -> anyhow::Result<()> {
    for (flag, p) in [
        ("--csv", &args.csv),
        ("--json", &args.json),
        ("--plot", &args.plot),
        ("--elements-plot", &args.elements_plot),
    ] {
        if let Some(p) = p {
            output_file(flag, p)?;
        }
    }
    for (flag, p) in [
        ("--plot", &args.plot),
        ("--elements-plot", &args.elements_plot),
    ] {
        if let Some(p) = p {
            figure_format(flag, p)?;
        }
    }
    let scenario = args.scenario()?;
    let setup = scenario.to_setup()?;
    let strut_plot = match (&args.elements_plot, &setup.strut) {
        (Some(p), Some(strut)) => Some((p, strut)),
        (Some(p), None) => {
            return Err(qcar::error::invalid(
                "--elements-plot",
                p.display(),
                "a vehicle with real elements ([vehicle.spring], [vehicle.damper], [vehicle.bump_stop], [vehicle.rebound_stop] or [vehicle.friction])",
            )
            .into())
        }
        (None, _) => None,
    };
    let response = setup.run()?;
    let mut opts = MetricsOptions::default();
    opts.comfort.weighting = match args.weighting {
        WeightingArg::Wk => Weighting::Wk,
        WeightingArg::Wd => Weighting::Wd,
    };
    opts.comfort.method = match args.weighting_method {
        MethodArg::Exact => WeightingMethod::Exact,
        MethodArg::Digital => WeightingMethod::Digital,
    };
    let metrics = analyse(&response, &opts)?;
    if let Some(p) = &args.csv {
        io::write_atomic(p, |w| io::write_csv(&response, w)).with_context(writing("--csv"))?;
    }
    if let Some(p) = &args.json {
        let mut v = io::summary_json(&response, scenario.name.as_deref());
        v["metrics"] = serde_json::to_value(&metrics)?;
        io::write_text(p, &serde_json::to_string_pretty(&v)?).with_context(writing("--json"))?;
    }
    if let Some(p) = &args.plot {
        let title = scenario.name.clone().unwrap_or_else(|| {
            format!(
                "{} ({}), {}",
                scenario.vehicle.preset_name(),
                response.model.kind.name(),
                response.road
            )
        });
        let spec = TimeHistories {
            title: &title,
            ..TimeHistories::default()
        };
        write_figure(&time_histories(&spec, &[("", &response)]), p)?;
    }
    if let Some((p, strut)) = strut_plot {
        let title = scenario
            .name
            .clone()
            .unwrap_or_else(|| format!("the strut of {}", scenario.vehicle.preset_name()));
        write_figure(&qcar_present::recipes::elements(&title, strut), p)?;
    }
    if !args.quiet {
        print!("{}", render(&scenario, &response));
        print!("{}", render_metrics(&metrics));
        for (p, what) in [
            (&args.csv, "time series"),
            (&args.json, "summary"),
            (&args.plot, "plot"),
            (&args.elements_plot, "elements plot"),
        ] {
            if let Some(p) = p {
                println!("wrote {what}: {}", p.display());
            }
        }
    }
    Ok(())
}

/// The terminal summary of a run.
pub fn render(scenario: &Scenario, r: &Response) -> String {
    let m = &r.model;
    let preset = scenario.vehicle.preset_name();
    let mut out = String::new();
    if let Some(n) = &scenario.name {
        out.push_str(&format!("{n}\n"));
    }
    let form = if m.kind == ModelKind::Nonlinear {
        format!(", {} form", m.form.name())
    } else {
        String::new()
    };
    let tyre = if m.tyre == TyreContact::Unilateral {
        ", unilateral tyre"
    } else {
        ""
    };
    if r.elements.is_some() {
        // The strut replaces the polynomial spring and damper; masses and tyre stay.
        out.push_str(&format!(
            "vehicle  {preset} (a strut of real elements on the {} model's masses and tyre{tyre})\n",
            m.kind.name()
        ));
    } else {
        out.push_str(&format!(
            "vehicle  {preset} ({} model{form}{tyre})\n",
            m.kind.name()
        ));
    }
    out.push_str(&format!("road     {}\n", r.road));
    out.push_str(&format!(
        "solver   {}: {} steps, {} rejected, {} evaluations\n",
        r.solver, r.stats.steps, r.stats.rejected, r.stats.rhs_evals
    ));
    out.push_str(&format!(
        "output   {} samples every {} s over {} s\n\n",
        r.len(),
        num(r.sample_interval()),
        num(r.time.last().copied().unwrap_or(0.0))
    ));
    if let Some(e) = &r.elements {
        out.push_str(&render_elements(e));
    }
    let mut t = Table::new([
        "signal", "unit", "min", "max", "peak |x|", "at t [s]", "r.m.s.",
    ]);
    for s in r.summaries() {
        t.row([
            s.signal.name().to_string(),
            s.unit.to_string(),
            num(s.min),
            num(s.max),
            num(s.peak),
            format!("{:.3}", s.peak_time),
            num(s.rms),
        ]);
    }
    out.push_str(&t.render());
    out
}

/// The strut's elements, its static position and what each stop did.
pub fn render_elements(e: &qcar::strut::ElementsSummary) -> String {
    let mut out = String::from("strut    (replaces the model's spring and damper)\n");
    for line in &e.description {
        out.push_str(&format!("  {line}\n"));
    }
    if let Some(s) = &e.statics {
        out.push_str(&format!(
            "  static: suspension {} m and tyre {} m from free, ride height {} m, spring force {} N, stiffness {} N/m\n",
            num(s.suspension_deflection),
            num(s.tyre_deflection),
            num(s.ride_height),
            num(s.spring_force),
            num(s.stiffness)
        ));
    }
    if !e.stops.is_empty() {
        let mut t = Table::new([
            "stop",
            "gap [m]",
            "engagements",
            "contact [s]",
            "peak penetration [m]",
            "peak force [N]",
            "at t [s]",
        ]);
        for s in &e.stops {
            t.row([
                s.side.to_string(),
                num(s.gap),
                s.engagements.to_string(),
                num(s.contact_time),
                num(s.peak_penetration),
                num(s.peak_force),
                format!("{:.3}", s.peak_force_time),
            ]);
        }
        out.push_str(&t.render());
    }
    out.push_str(&format!(
        "  the solver located {} change(s) of the strut's law (stop contacts, knees, table \
         points; DOPRI5 locates them, RK4 steps through)\n\n",
        e.law_changes.len()
    ));
    out
}

/// The comfort, road-holding and travel sections printed after the signal table.
pub fn render_metrics(m: &RideMetrics) -> String {
    let c = &m.comfort;
    let h = &m.road_holding;
    let tr = &m.travel;
    let mut t = Table::new(["metric", "value", "unit", "note"])
        .left_aligned(2)
        .left_aligned(3);
    let reactions: Vec<&str> = c.reactions.iter().map(|r| r.describe()).collect();
    t.row([
        "a_w (weighted r.m.s.)",
        &num(c.a_w),
        "m/s^2",
        &reactions.join(" / "),
    ]);
    t.row(["crest factor", &num(c.crest_factor), "-", ""]);
    t.row(["VDV", &num(c.vdv), "m/s^1.75", ""]);
    let at = format!("at t = {:.3} s", c.mtvv_time);
    t.row([
        format!("MTVV ({} s)", c.running_window),
        num(c.mtvv),
        "m/s^2".into(),
        at,
    ]);
    let k = &c.check;
    let mut why = Vec::new();
    if k.crest_factor_exceeds_9 {
        why.push("crest factor > 9");
    }
    if k.mtvv_ratio_exceeds_1_5 {
        why.push("MTVV/a_w > 1.5");
    }
    if k.vdv_ratio_exceeds_1_75 {
        why.push("VDV/(a_w T^1/4) > 1.75");
    }
    let (verdict, note) = if why.is_empty() {
        ("enough", "every criterion met".to_string())
    } else {
        (
            "not enough",
            format!("{}: see MTVV and VDV", why.join(", ")),
        )
    };
    t.row(["basic r.m.s. method", verdict, "", &note]);
    t.row(["static wheel load", &num(h.static_load), "N", ""]);
    let ratio = format!("{} of static", num(h.dynamic_load_coefficient));
    t.row([
        "dynamic tyre load r.m.s.",
        &num(h.dynamic_load_rms),
        "N",
        &ratio,
    ]);
    let ratio = format!(
        "{} of static, t = {:.3} s",
        num(h.dynamic_load_peak_ratio),
        h.dynamic_load_peak_time
    );
    t.row([
        "dynamic tyre load peak",
        &num(h.dynamic_load_peak),
        "N",
        &ratio,
    ]);
    t.row(["least total tyre load", &num(h.min_total_load), "N", ""]);
    let lift = if h.lift_off.is_empty() {
        "none".to_string()
    } else {
        let first: Vec<String> = h
            .lift_off
            .iter()
            .take(3)
            .map(|i| format!("{:.3}-{:.3} s", i.start, i.end))
            .collect();
        let more = if h.lift_off.len() > 3 { ", ..." } else { "" };
        format!(
            "{} interval(s): {}{more}",
            h.lift_off.len(),
            first.join(", ")
        )
    };
    t.row(["wheel lift-off", &num(h.lift_off_time), "s", &lift]);
    let at = format!("at t = {:.3} s", tr.peak_time);
    t.row(["suspension travel peak", &num(tr.peak), "m", &at]);
    t.row(["suspension travel r.m.s.", &num(tr.rms), "m", ""]);
    t.row(["largest extension", &num(tr.max_extension), "m", ""]);
    t.row(["largest compression", &num(tr.max_compression), "m", ""]);
    if let Some(x) = &tr.transient {
        let after = format!("after the input ends at {:.3} s", x.input_end);
        match x.settling_time {
            Some(ts) => t.row(["body settling time (2 %)", &num(ts), "s", &after]),
            None => t.row(["body settling time (2 %)", "not settled", "", &after]),
        }
        let pct = format!("{} % of the input", num(x.overshoot_percent));
        t.row(["body overshoot", &num(x.overshoot), "m", &pct]);
    }
    format!(
        "\nride ({} weighting, {} method)\n{}",
        c.weighting.name(),
        c.method.name(),
        t.render()
    )
}

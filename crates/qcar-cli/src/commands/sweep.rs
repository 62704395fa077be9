//! `qcar sweep`: many cases through the batch engine, one CSV or Parquet row per case.

use super::vehicle::VehicleArgs;
use super::{apply, parse_road, read_input, read_scenario, InputError};
use crate::output::{figure_format, output_file, write_figure};
use clap::ValueEnum;
use qcar::io::Target;
use qcar::scenario::{MethodKind, Overrides};
use qcar_batch::{Isa, Metric};
use qcar_present::figure::{Figure, Panel, Series, Style};
use qcar_present::table::{num, Table};
use qcar_sweep::{Design, Format, Plan, RunOptions, Sampling, SweepFile, Writer};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

const EXAMPLES: &str = "\
Examples:
  qcar sweep --grid c1=500:3000:11 --grid k1=10000,20000,30000 -o grid.csv
  qcar sweep --preset car-nl --road sine:amplitude=0.05 --sample lhs --n 100000 --seed 1 \\
             --range c1=500:3000 --range k1=1e4:4e4 --range road.omega=5:60 -o lhs.csv \\
             --map map.svg --check 20
  qcar sweep study.toml -o study.csv --resume      continue an interrupted sweep
  qcar sweep study.toml -o study.parquet           the same rows as Parquet
  qcar sweep --grid road.type=sine,step --grid ms=200,300,400 --metrics aw,peak_tyre_load,lift_off
  qcar sweep --tyre unilateral --road sine:amplitude=0.15,omega=30 --grid c1=500:3000:6 \
             --metrics min_wheel_load,lift_off,peak_a1    the wheel may leave the road
  qcar sweep --road iso8608:speed=20 --grid road.class=A,B,C,D --grid road.seed=1:20:20 \\
             --grid c1=800,1600 -o rough.csv          20 random roads of each class
  qcar sweep --road iso8608 --sample lhs --n 10000 --range road.seed=0:9999 --range c1=500:3000

";

/// After the examples, the road's fields (from the library's registry of road kinds),
/// then the rest of the help.
const MORE: &str = "\
They are listed as NAME=a,b,... in grids and lists, not sampled. road.seed takes whole
numbers >= 0; a sampled range LOW:HIGH of seeds draws whole seeds, each equally likely. A
case whose road lacks a varied field is an error. road.type keeps the base road when it is
of that kind, else starts from the kind's defaults.
Grid values: NAME=v1,v2,... or NAME=FROM:TO:STEPS (STEPS computed one by one, never
stored). Ranges: NAME=LOW:HIGH. At most 2^40 cases, and steps per axis.
Output: one row per case (case, parameters, metrics, status), as CSV, or as Parquet for
-o FILE.parquet or --format parquet (any other name is CSV). Rows go to a temporary file
beside FILE, renamed onto it when the run ends or stops on Ctrl-C (a hard kill leaves
FILE as it was); a resumed CSV is appended to in place. One sweep at a time per FILE:
it is locked (.FILE.lock) for the run, and a second sweep on it is refused. Parquet
columns: case INT64, numbers DOUBLE, road.seed INT64, names UTF8, metrics optional DOUBLE
(null for a diverged case), status UTF8; units in the metadata key qcar.units.
Resume: --resume continues FILE only if the same sweep wrote it: the same columns, each
row's parameter values those of the design's case, and the same plan (base scenario,
design, metrics, method, step), whose record is kept in the Parquet metadata (qcar.plan)
or, for CSV, in FILE.plan beside it. Anything else is refused, naming what differs, and
FILE is left as it was.
{METRICS}
Tyre: --tyre unilateral (or vehicle.tyre = \"unilateral\" in the base scenario) clamps
the tyre force so the wheel load never goes below zero; it needs --solver rk4. Tyre loads
are of the clamped force (min_wheel_load is then >= 0); lift_off is 1 when the wheel load
reached zero at a step (`qcar run` also finds a flight shorter than a step). RK4 steps
through the contact changes (about second order there); --check re-runs with DOPRI5,
which stops on each.";

/// The help after the flags: examples, the parameters (the road's by kind, from the
/// library), then designs, output, resume, metrics and tyre.
fn after_help() -> String {
    let more = MORE.replace("{METRICS}", &metrics_text());
    format!(
        "{EXAMPLES}Parameters: any vehicle parameter (ms, mus, k1..k4, c1..c3, kt1, kt2, ct) \
         and any field\nof the road, by kind:\n{}{more}",
        qcar_sweep::road::parameters_text()
    )
}

/// `Metrics: ...` from the engine's list of metrics, wrapped as the rest of the help.
fn metrics_text() -> String {
    let words = Metric::ALL
        .iter()
        .map(|m| m.name())
        .chain(["(default: all)."]);
    let (mut text, mut line) = (String::new(), String::from("Metrics:"));
    for w in words {
        if line.len() + 1 + w.len() > 88 {
            text.push_str(&line);
            text.push('\n');
            line = w.to_string();
        } else {
            line.push(' ');
            line.push_str(w);
        }
    }
    text + &line
}

/// Arguments of `qcar sweep`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = after_help(),
    allow_negative_numbers = true,
    // The vehicle flags in a sweep's words: they set its base case.
    mut_arg("preset", |a| a.help("Vehicle preset of the base case")),
    mut_arg("model", |a| a.help("Force laws of every case")),
    mut_arg("tyre", |a| a.help(
        "Tyre contact of every case: bilateral (can pull the wheel down) or unilateral \
         (the wheel flies; RK4 only)"
    )),
    mut_arg("set", |a| a.help(
        "Override a base vehicle parameter, e.g. --set k3=1e6 (repeatable)"
    )),
)]
pub struct Args {
    /// Sweep file (TOML: [base] scenario, metrics, and one of [grid], [list], [sample]).
    #[arg(value_name = "FILE")]
    file: Option<PathBuf>,
    /// Base scenario file (TOML, as for `qcar run`); replaces the sweep file's [base].
    #[arg(long, value_name = "FILE")]
    base: Option<PathBuf>,

    #[command(flatten)]
    vehicle: VehicleArgs,
    /// Base road: TYPE[:key=value,...].
    #[arg(long, value_name = "ROAD")]
    road: Option<String>,
    /// Method: rk4, or exact (the linear model's discrete-time propagator).
    #[arg(long, value_enum)]
    solver: Option<SolverArg>,
    /// Fixed step, s (also the metrics' sample interval).
    #[arg(long, value_name = "S")]
    step: Option<f64>,
    /// Simulated time, s.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,

    /// Grid axis NAME=v1,v2,... or NAME=FROM:TO:STEPS (repeatable; every combination).
    #[arg(long, value_name = "NAME=VALUES")]
    grid: Vec<String>,
    /// Sampled design: lhs (Latin hypercube) or random, over the --range boxes.
    #[arg(long, value_enum)]
    sample: Option<SampleArg>,
    /// Number of sampled cases.
    #[arg(long, value_name = "N")]
    n: Option<i64>,
    /// Seed of the sampled design (not of a random road: vary that as road.seed).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Range NAME=LOW:HIGH of a sampled parameter (repeatable).
    #[arg(long, value_name = "NAME=LOW:HIGH")]
    range: Vec<String>,

    /// Metrics to report, comma-separated (default: the file's, else all).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    metrics: Vec<String>,
    /// Output file (default: sweep.csv, or sweep.parquet with --format parquet).
    #[arg(long, short, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Output format (default: parquet for a FILE ending in .parquet, else csv).
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
    /// Continue an interrupted sweep in the output file; refused unless the same sweep
    /// wrote it (same columns, rows, base, design, metrics, method and step).
    #[arg(long)]
    resume: bool,
    /// Re-run this many cases (spread over the design) with DOPRI5 and report the worst
    /// difference from the fixed-step results.
    #[arg(long, value_name = "N")]
    check: Option<usize>,
    /// Plot the trade-off map (.svg or .png): --map-y against --map-x with the Pareto
    /// front marked, and list the front's cases.
    #[arg(long, value_name = "FILE")]
    map: Option<PathBuf>,
    /// Metric on the map's x axis.
    #[arg(long, default_value = "rms_tyre_load")]
    map_x: String,
    /// Metric on the map's y axis.
    #[arg(long, default_value = "aw")]
    map_y: String,
    /// Instruction set: avx512, avx2 or portable (default: the best this CPU has).
    #[arg(long, value_name = "ISA")]
    isa: Option<String>,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress bar or summary.
    #[arg(long, short)]
    quiet: bool,
    /// Seconds between progress lines when standard error is not a terminal (a log
    /// file, a pipe); on a terminal a live bar is drawn instead.
    #[arg(long, value_name = "S", default_value_t = 5.0)]
    progress_every: f64,
}

/// How a run's progress is shown on standard error.
enum Meter {
    /// `--quiet`.
    Quiet,
    /// A terminal: a live bar.
    Bar(indicatif::ProgressBar),
    /// Anything else: a plain line every so often, which a log keeps readable.
    Lines(ProgressLines),
}

impl Meter {
    /// The meter for a run from case `start` of `total`: a bar on a terminal, else a
    /// line every `every`.
    fn new(start: usize, total: usize, every: Duration) -> Meter {
        if !std::io::stderr().is_terminal() {
            let now = Instant::now();
            return Meter::Lines(ProgressLines {
                every,
                start,
                total,
                t0: now,
                last: now,
            });
        }
        let b = indicatif::ProgressBar::new(total as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {human_pos}/{human_len} cases  {per_sec}  elapsed {elapsed}  ETA {eta}",
        ) {
            b.set_style(style);
        }
        b.set_position(start as u64);
        b.reset_eta();
        Meter::Bar(b)
    }

    /// `done` cases are done (called after each chunk).
    fn update(&mut self, done: usize) {
        match self {
            Meter::Quiet => {}
            Meter::Bar(b) => b.set_position(done as u64),
            Meter::Lines(l) => l.update(done),
        }
    }

    /// The run is over: the bar is cleared (the summary follows).
    fn finish(&self) {
        if let Meter::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}

/// Progress lines: `progress: D of T cases (P %), R cases/s, ETA E`, at most one every
/// `every` (rows arrive a chunk at a time, so a line waits for a chunk's end).
struct ProgressLines {
    every: Duration,
    /// The first case of this run (a resumed run's rate counts its own cases only).
    start: usize,
    total: usize,
    t0: Instant,
    last: Instant,
}

impl ProgressLines {
    fn update(&mut self, done: usize) {
        let now = Instant::now();
        if now.duration_since(self.last) < self.every || done >= self.total {
            return;
        }
        self.last = now;
        let rate = (done - self.start) as f64 / now.duration_since(self.t0).as_secs_f64();
        let eta = match rate > 0.0 {
            true => clock((self.total - done) as f64 / rate),
            false => "unknown".into(),
        };
        eprintln!(
            "progress: {done} of {} cases ({:.1} %), {rate:.0} cases/s, ETA {eta}",
            self.total,
            100.0 * done as f64 / self.total as f64
        );
    }
}

/// A duration in seconds as `1 h 02 min`, `3 min 05 s` or `12 s`.
fn clock(secs: f64) -> String {
    let s = secs.round().min(1e12) as u64;
    match (s / 3600, s / 60 % 60, s % 60) {
        (0, 0, s) => format!("{s} s"),
        (0, m, s) => format!("{m} min {s:02} s"),
        (h, m, _) => format!("{h} h {m:02} min"),
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum SolverArg {
    Rk4,
    Exact,
}

impl From<SolverArg> for MethodKind {
    fn from(s: SolverArg) -> Self {
        match s {
            SolverArg::Rk4 => MethodKind::Rk4,
            SolverArg::Exact => MethodKind::Exact,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FormatArg {
    Csv,
    Parquet,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum SampleArg {
    Lhs,
    Random,
}

/// Most worker threads `--threads` accepts: far more than any machine's cores, few
/// enough that starting them cannot exhaust the process's resources.
const MAX_THREADS: usize = 1024;

/// Exit code after Ctrl-C (128 + SIGINT), the file holding the finished rows.
const EXIT_INTERRUPTED: u8 = 130;

fn input(msg: String) -> anyhow::Error {
    InputError(msg).into()
}

impl Args {
    /// The sweep file's contents with the flags applied.
    fn sweep_file(&self) -> anyhow::Result<SweepFile> {
        let mut f = match &self.file {
            Some(p) => SweepFile::from_toml(&read_input(p)?, &p.display().to_string())?,
            None => SweepFile::default(),
        };
        if let Some(p) = &self.base {
            f.base = read_scenario(p)?;
        }
        let overrides = Overrides {
            road: self.road.as_deref().map(parse_road).transpose()?,
            method: self.solver.map(Into::into),
            step: self.step,
            duration: self.duration,
            ..self.vehicle.overrides()
        };
        apply(&overrides, &mut f.base)?;
        if !self.metrics.is_empty() {
            f.metrics = Some(self.metrics.clone());
        }
        Ok(f)
    }

    /// The design from the flags, if any design flag is given.
    fn flag_design(&self, base_kind: &str) -> anyhow::Result<Option<Design>> {
        let sampled = self.sample.is_some() || self.n.is_some() || !self.range.is_empty();
        if !self.grid.is_empty() && sampled {
            return Err(input(
                "give either --grid axes or a sampled design (--sample, --n, --range), not both"
                    .into(),
            ));
        }
        if !self.grid.is_empty() {
            let d = Design::grid_from_text(&self.grid, base_kind).map_err(flag_words)?;
            return Ok(Some(d));
        }
        if sampled {
            let n = self
                .n
                .ok_or_else(|| input("a sampled design needs --n N".into()))?;
            let method = match self.sample.unwrap_or(SampleArg::Lhs) {
                SampleArg::Lhs => Sampling::LatinHypercube,
                SampleArg::Random => Sampling::Random,
            };
            let d = Design::sample_from_text(&self.range, n, method, self.seed, base_kind)
                .map_err(flag_words)?;
            return Ok(Some(d));
        }
        Ok(None)
    }
}

/// An error of a design given by flags, about the flag it came from: the library names
/// the sweep file's fields (`grid.c1`, `sample.ranges.c1`, `sample.n`), this program its
/// flags (`--grid c1`, `--range c1`, `--n`).
fn flag_words(e: qcar::Error) -> qcar::Error {
    let Some(field) = e.field() else {
        return e;
    };
    let flag = match field {
        "grid" => "--grid".to_string(),
        "sample.ranges" => "--range".to_string(),
        "sample.n" => "--n".to_string(),
        f => match (f.strip_prefix("grid."), f.strip_prefix("sample.ranges.")) {
            (Some(name), _) => format!("--grid {name}"),
            (_, Some(name)) => format!("--range {name}"),
            _ => return e,
        },
    };
    e.for_field(flag)
}

pub fn main(args: Args) -> anyhow::Result<u8> {
    let file = args.sweep_file()?;
    let design = match args.flag_design(file.base.road.kind())? {
        Some(d) => {
            if file.grid.is_some() || file.list.is_some() || file.sample.is_some() {
                return Err(input(
                    "the design is given twice: in the sweep file and by flags".into(),
                ));
            }
            d
        }
        None => {
            if file.grid.is_none() && file.list.is_none() && file.sample.is_none() {
                return Err(qcar::error::invalid(
                    "design",
                    "none",
                    "a design: --grid NAME=..., --sample with --n and --range, or a sweep file with [grid], [list] or [sample]",
                )
                .into());
            }
            file.design()?
        }
    };
    let plan = Plan::new(&file.base, design, file.metrics()?)?;
    let isa =
        match &args.isa {
            None => None,
            Some(name) => Some(Isa::from_name(name).filter(|i| i.available()).ok_or_else(
                || {
                    qcar::error::invalid(
                        "--isa",
                        name,
                        format!("one this CPU has: {}", Isa::supported_names().join(", ")),
                    )
                },
            )?),
        };
    let map_metrics = match &args.map {
        Some(_) => Some(map_axes(&plan, &args.map_x, &args.map_y)?),
        None => None,
    };
    let every = Duration::try_from_secs_f64(args.progress_every)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| {
            qcar::error::invalid(
                "--progress-every",
                args.progress_every,
                "a number of seconds > 0",
            )
        })?;
    if let Some(n) = args.check.filter(|&n| n > qcar_sweep::MAX_CHECKED) {
        // Found before the sweep runs, not after it.
        return Err(qcar::error::invalid(
            "--check",
            n,
            format!("at most {} cases", qcar_sweep::MAX_CHECKED),
        )
        .into());
    }
    if let Some(t) = args.threads {
        if !(1..=MAX_THREADS).contains(&t) {
            return Err(qcar::error::invalid(
                "--threads",
                t,
                format!("1 to {MAX_THREADS} worker threads"),
            )
            .into());
        }
        // Only fails when a global pool exists already, which nothing here creates.
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global();
    }

    let format = match args.format {
        Some(FormatArg::Csv) => Format::Csv,
        Some(FormatArg::Parquet) => Format::Parquet,
        None => args.out.as_deref().map(Format::of_path).unwrap_or_default(),
    };
    let out_path = &args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("sweep.{}", format.name())));
    check_outputs(out_path, format, args.map.as_deref())?;
    // The writer's only field is its path: --out here.
    let (mut out, start) =
        Writer::create(out_path, format, &plan, args.resume).map_err(|e| e.for_field("--out"))?;

    let opts = RunOptions {
        isa,
        ..RunOptions::default()
    };
    let cancel = opts.cancel.clone();
    // A second Ctrl-C while the chunk being written finishes is ignored; the handler can only be set
    // once per process, which this is.
    let _ = ctrlc::set_handler(move || cancel.store(true, Ordering::Relaxed));

    let total = plan.design.len();
    let mut meter = match args.quiet {
        true => Meter::Quiet,
        false => Meter::new(start, total, every),
    };
    let t0 = Instant::now();
    let run = qcar_sweep::run_rows(&plan, start, &opts, |rows, p| {
        out.write(rows)?;
        meter.update(p.done);
        Ok(())
    });
    // Closed whether the run ended, was cancelled or failed: the file then holds every
    // finished row.
    let closed = out.finish();
    let progress = run?;
    closed?;
    meter.finish();
    let secs = t0.elapsed().as_secs_f64();
    let ran = progress.done - start;
    let isa_used = isa.unwrap_or_else(Isa::detect);
    if !args.quiet {
        eprintln!(
            "{} of {} cases in {:.2} s ({:.0} cases/s, {} threads, {}, {} h = {} s){}",
            ran,
            total,
            secs,
            ran as f64 / secs.max(1e-9),
            rayon::current_num_threads(),
            isa_used.name(),
            plan.spec.method.name(),
            plan.spec.step,
            if start > 0 {
                format!(", resumed at case {start}")
            } else {
                String::new()
            }
        );
        if progress.failed > 0 {
            eprintln!("{} cases diverged (status column)", progress.failed);
        }
        eprintln!("rows in {}", out_path.display());
    }
    if progress.cancelled {
        eprintln!(
            "interrupted: {} of {} cases are in {}; continue with the same command and --resume",
            progress.done,
            total,
            out_path.display()
        );
        return Ok(EXIT_INTERRUPTED);
    }
    if let Some(n) = args.check {
        let c = qcar_sweep::check(&plan, n, isa)?;
        report_check(&plan, &c);
    }
    if let (Some(path), Some((x, y))) = (&args.map, map_metrics) {
        let text = trade_off_map(&plan, out_path, format, path, x, y)?;
        if !args.quiet {
            print!("{text}");
        }
    }
    Ok(0)
}

/// Every file the sweep writes, checked before any case runs: its rows (and a CSV's
/// plan record beside them) and the map, each where a file can be written
/// ([`output_file`]), the map's format known, and the map none of the others.
fn check_outputs(out: &Path, format: Format, map: Option<&Path>) -> anyhow::Result<()> {
    output_file("--out", out)?;
    // Rows written to a device or a pipe get no record.
    let record = (format == Format::Csv && qcar::io::target("--out", out)? != Target::Stream)
        .then(|| qcar_sweep::output::plan_path(out));
    if let Some(r) = &record {
        output_file("--out", r)?;
    }
    let Some(map) = map else {
        return Ok(());
    };
    output_file("--map", map)?;
    figure_format("--map", map)?;
    let same = |a: &Path, b: &Path| std::path::absolute(a).ok() == std::path::absolute(b).ok();
    if same(map, out) || record.is_some_and(|r| same(map, &r)) {
        return Err(qcar::error::invalid(
            "--map",
            map.display(),
            "a file other than the sweep's rows (-o) and their plan record",
        )
        .into());
    }
    Ok(())
}

fn report_check(plan: &Plan, c: &qcar_sweep::Check) {
    match c.at {
        Some((case, m, a, b)) => {
            println!(
                "accuracy check: {} cases re-run with DOPRI5 (rtol 1e-10); worst difference {:.3e} (relative) in {} at case {}: {} vs {}",
                c.cases,
                c.worst,
                m.name(),
                case,
                num(a),
                num(b)
            );
            if c.worst > 1e-2 {
                println!(
                    "warning: the fixed step {} s is too coarse for some cases (over 1 % off); rerun with a smaller --step",
                    plan.spec.step
                );
            }
        }
        None => println!(
            "accuracy check: {} cases re-run with DOPRI5; no difference",
            c.cases
        ),
    }
    if c.failed > 0 {
        println!(
            "{} checked cases failed in one solver or the other",
            c.failed
        );
    }
}

fn map_axes(plan: &Plan, x: &str, y: &str) -> anyhow::Result<(Metric, Metric)> {
    let axis = |name: &str, flag: &str| -> anyhow::Result<Metric> {
        let m = qcar_sweep::parse_metrics(&[name], flag)?
            .into_iter()
            .next()
            .ok_or_else(|| qcar::error::invalid(flag, name, "a metric"))?;
        if !plan.metrics.contains(&m) {
            return Err(qcar::error::invalid(
                flag,
                m.name(),
                "a metric the sweep reports (add it to --metrics)",
            )
            .into());
        }
        Ok(m)
    };
    Ok((axis(x, "--map-x")?, axis(y, "--map-y")?))
}

/// Most points drawn on the map; larger sweeps are thinned evenly (the front is always
/// drawn whole).
const MAP_POINTS: usize = 50_000;

/// Read the sweep's rows back (streaming, either format), plot `y` against `x` with the
/// Pareto front and return the front's cases as a table.
fn trade_off_map(
    plan: &Plan,
    rows: &Path,
    format: Format,
    out: &Path,
    x: Metric,
    y: Metric,
) -> anyhow::Result<String> {
    let map = qcar_sweep::trade_off(plan, rows, format, x, y, MAP_POINTS)?;
    let front = &map.front;
    let label = |m: Metric| format!("{} [{}]", m.name(), m.unit());
    let fig = Figure {
        title: format!("trade-off map: {} against {}", y.name(), x.name()),
        panels: vec![Panel {
            title: format!("{} cases, {} on the Pareto front", map.cases, front.len()),
            x_label: label(x),
            y_label: label(y),
            series: vec![
                Series::line("cases", map.xs, map.ys).styled(Style::Points),
                Series::line(
                    "Pareto front",
                    front.iter().map(|p| p.x).collect(),
                    front.iter().map(|p| p.y).collect(),
                )
                .colored(1),
            ],
            log_x: false,
            log_y: false,
        }],
        columns: 1,
        ..Figure::default()
    };
    write_figure(&fig, out)?;
    let mut headers = vec!["case".to_string()];
    headers.extend(plan.design.params().iter().map(|p| p.name()));
    headers.push(label(x));
    headers.push(label(y));
    let mut t = Table::new(headers);
    for p in front {
        let mut row = vec![p.case.to_string()];
        row.extend(p.values.iter().cloned());
        row.push(num(p.x));
        row.push(num(p.y));
        t.row(row);
    }
    Ok(format!(
        "Pareto front ({} cases, lower is better on both axes; map in {}):\n{}",
        front.len(),
        out.display(),
        t.render()
    ))
}

//! `qcar study`: the reference study redone, with its tables, figures and a report.

use super::{output_dir, read_input, writing};
use crate::plot::{Figure, Panel, Series, Style};
use crate::report::{self, RenderedFigure, Report};
use crate::table::{num, Table};
use anyhow::Context;
use qcar::model::ModelKind;
use qcar::study::{
    relative_difference, CaseResult, Change, Comparison, ComparisonRow, ReportedValues,
    StudyResults, StudySpec, STATED_OMEGA, STUDY_SIGNALS,
};
use qcar::{io, Response, Signal};
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};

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

/// A peak of the method under study further than this from the reference's (relative) is
/// flagged in the tables, and its case gets a convergence check and a figure.
pub const FLAG: f64 = 0.01;

/// How many times a flagged case's step is halved to show convergence.
const HALVINGS: usize = 4;

/// Run `qcar study`.
pub fn main(args: Args) -> anyhow::Result<()> {
    if args.print_config {
        print!("{}", qcar::study::BUILTIN_TOML);
        return Ok(());
    }
    let spec = match &args.config {
        Some(p) => StudySpec::from_toml(&read_input(p)?, &p.display().to_string())?,
        None => StudySpec::builtin()?,
    };
    let study = spec.to_study()?;
    output_dir("--out", &args.out)?;
    let reported = ReportedValues::embedded()?;
    let results = study.run(&reported)?;

    // Cases the method under study gets wrong by more than FLAG: rerun at finer steps.
    let flagged: Vec<usize> = results
        .cases
        .iter()
        .enumerate()
        .filter(|(_, c)| c.worst().is_some_and(|w| w.relative_difference > FLAG))
        .map(|(i, _)| i)
        .collect();
    let refinements = flagged
        .par_iter()
        // A task per flagged case (a few, of uneven cost).
        .with_max_len(1)
        .filter(|&&i| {
            study
                .cases
                .get(i)
                .is_some_and(|c| matches!(c.fixed.method, qcar::Method::Rk4(_)))
        })
        .map(|&i| Ok((i, study.refine(i, HALVINGS)?)))
        .collect::<Result<Vec<_>, qcar::Error>>()?;

    // The linear sine cases the study reports values for, rerun at the frequency its
    // stated speed gives, to show whether that would explain its numbers.
    let at_stated_speed = results
        .cases
        .iter()
        .enumerate()
        .filter(|(_, c)| {
            c.model == ModelKind::Linear
                && results.comparison(&c.vehicle, &c.road).is_some_and(|t| {
                    t.rows
                        .iter()
                        .any(|r| r.reported.as_ref().is_some_and(|x| x.linear.is_some()))
                })
        })
        .filter_map(|(i, _)| {
            study
                .peaks_at_omega(i, STATED_OMEGA)
                .map(|r| r.map(|p| (i, p)))
        })
        .collect::<Result<Vec<_>, qcar::Error>>()?;

    let figures = render_figures(&results, &flagged)?;
    let out = &args.out;
    let files = write_outputs(out, &spec, &results, &refinements, &figures)?;
    let html = report::html(&Report {
        spec: &spec,
        study: &study,
        results: &results,
        refinements: &refinements,
        at_stated_speed: &at_stated_speed,
        figures: &figures,
        files: &files,
        flag: FLAG,
    });
    let path = out.join("report.html");
    io::write_text(&path, &html).with_context(writing("the report"))?;

    if !args.quiet {
        print!("{}", render(&results));
        println!(
            "\nwrote {} (open it in a browser) and {} more files in {}: tables (CSV, JSON), \
             figures (SVG, PNG), time series",
            path.display(),
            files.len(),
            out.display()
        );
    }
    Ok(())
}

/// The terminal output: one table per vehicle and road, then the accuracy table.
pub fn render(r: &StudyResults) -> String {
    let mut out = String::new();
    if let Some(n) = &r.name {
        out.push_str(&format!("{n}\n"));
    }
    out.push_str(&format!(
        "{} cases: {} vehicles x {} roads x linear / non-linear\nmethod     {}\nreference  {}\nstudy      {}\n",
        r.cases.len(),
        r.vehicles.len(),
        r.roads.len(),
        r.method,
        r.reference_method,
        qcar::study::SOURCE_SHORT
    ));
    for c in &r.comparisons {
        out.push('\n');
        out.push_str(&format!(
            "{} on the {} road ({}): peaks\n",
            titled(&c.vehicle),
            c.road.name,
            c.road.description
        ));
        let (table, notes) = comparison_table(c);
        out.push_str(&table.render());
        for n in notes {
            out.push_str(&format!("{n}\n"));
        }
    }
    out.push('\n');
    out.push_str(&format!(
        "numerical accuracy: relative difference of each peak, {} against {}\n",
        r.method, r.reference_method
    ));
    out.push_str(&accuracy_table(r).render());
    let n = r
        .cases
        .iter()
        .filter(|c| c.worst().is_some_and(|w| w.relative_difference > FLAG))
        .count();
    if n > 0 {
        out.push_str(&format!(
            "! {n} case(s) off by more than {} % at the study's step: see the report's accuracy section\n",
            FLAG * 100.0
        ));
    }
    out
}

/// `name (label)`, or the name alone when the label says nothing more.
pub fn titled(e: &qcar::study::Entry) -> String {
    if e.label == e.name {
        e.name.clone()
    } else {
        format!("{} ({})", e.name, e.label)
    }
}

/// A signal's name for tables, e.g. `sprung displacement`.
pub fn quantity(s: Signal) -> String {
    s.name().replace('_', " ")
}

/// A value exactly as the study prints it, or `-`.
pub fn as_reported(v: Option<f64>) -> String {
    v.map(|v| format!("{v}")).unwrap_or_else(|| "-".into())
}

/// The study's stated change, with a `*` where its direction disagrees with the
/// study's own two peaks.
pub fn stated_change(row: &qcar::study::ComparisonRow) -> (String, bool) {
    let Some(rep) = &row.reported else {
        return ("-".into(), false);
    };
    let Some(p) = rep.stated_change_percent else {
        return ("-".into(), false);
    };
    let dir = rep.stated_direction.map(|d| d.name()).unwrap_or("");
    let mismatch = match (row.reported_change, rep.stated_direction) {
        (Some(c), Some(d)) => c.direction != d,
        _ => false,
    };
    let mark = if mismatch { " *" } else { "" };
    (
        format!("{p} % {dir}{mark}").trim_end().to_string(),
        mismatch,
    )
}

/// The table of one vehicle on one road, in the layout of the study's Tables 2 and 3,
/// with notes for rows where the study contradicts itself.
pub fn comparison_table(c: &Comparison) -> (Table, Vec<String>) {
    let mut t = Table::new([
        "quantity",
        "unit",
        "linear",
        "non-linear",
        "change",
        "study linear",
        "study non-linear",
        "study change",
    ]);
    let mut notes = Vec::new();
    for row in &c.rows {
        let rep = row.reported.as_ref();
        let (stated, mismatch) = stated_change(row);
        if mismatch {
            if let (Some(ch), Some(r)) = (row.reported_change, rep) {
                notes.push(format!(
                    "  * the study's own {} peaks ({} -> {} {}) are a {}",
                    quantity(row.signal),
                    as_reported(r.linear),
                    as_reported(r.nonlinear),
                    row.unit,
                    ch.describe()
                ));
            }
        }
        let change = match inaccurate(row) {
            Some(reference) => {
                notes.push(format!(
                    "  ! {}: the study's step is more than {} % off here; the reference gives \
                     {} -> {} {}, a {}",
                    quantity(row.signal),
                    FLAG * 100.0,
                    num(row.reference_linear),
                    num(row.reference_nonlinear),
                    row.unit,
                    reference.describe()
                ));
                format!("{} !", row.change.describe())
            }
            None => row.change.describe(),
        };
        t.row([
            quantity(row.signal),
            row.unit.to_string(),
            num(row.linear),
            num(row.nonlinear),
            change,
            as_reported(rep.and_then(|r| r.linear)),
            as_reported(rep.and_then(|r| r.nonlinear)),
            stated,
        ]);
    }
    (t, notes)
}

/// The change by the reference method, when either peak of the method under study is
/// more than [`FLAG`] from the reference's.
pub fn inaccurate(row: &ComparisonRow) -> Option<Change> {
    let off = relative_difference(row.linear, row.reference_linear) > FLAG
        || relative_difference(row.nonlinear, row.reference_nonlinear) > FLAG;
    off.then(|| Change::between(row.reference_linear, row.reference_nonlinear))
}

/// Relative difference for tables: `1.2e-5`, or `63.5 %` past 1 %.
pub fn rel(v: f64) -> String {
    if !v.is_finite() {
        "inf".into()
    } else if v >= 0.01 {
        format!("{:.1} %", v * 100.0)
    } else {
        format!("{v:.1e}")
    }
}

/// A case's name for tables, e.g. `bus step non-linear`.
pub fn case_name(c: &CaseResult) -> String {
    let model = match c.model {
        ModelKind::Linear => "linear",
        ModelKind::Nonlinear => "non-linear",
    };
    format!("{} {} {model}", c.vehicle, c.road)
}

fn accuracy_table(r: &StudyResults) -> Table {
    let mut head = vec!["case".to_string()];
    head.extend(STUDY_SIGNALS.iter().map(|s| s.symbol().to_string()));
    head.push("worst: method vs reference".into());
    let mut t = Table::new(head);
    for c in &r.cases {
        let mut row = vec![case_name(c)];
        row.extend(c.peaks.iter().map(|p| rel(p.relative_difference)));
        row.push(match c.worst() {
            Some(w) => {
                let flag = if w.relative_difference > FLAG {
                    " !"
                } else {
                    ""
                };
                format!(
                    "{} {} vs {} {}{flag}",
                    w.signal.symbol(),
                    num(w.fixed),
                    num(w.reference),
                    w.unit
                )
            }
            None => "-".into(),
        });
        t.row(row);
    }
    t
}

/// Every figure of the report, rendered once as SVG and PNG.
fn render_figures(r: &StudyResults, flagged: &[usize]) -> anyhow::Result<Vec<RenderedFigure>> {
    let mut jobs: Vec<(String, String, Figure)> = Vec::new();
    for c in &r.comparisons {
        let (Some(lin), Some(nl)) = (
            r.case(&c.vehicle.name, &c.road.name, ModelKind::Linear),
            r.case(&c.vehicle.name, &c.road.name, ModelKind::Nonlinear),
        ) else {
            continue;
        };
        let title = format!(
            "{}, {} road: linear and non-linear, {}",
            titled(&c.vehicle),
            c.road.name,
            r.method
        );
        let fig = time_histories(
            &title,
            &[("linear", &lin.response), ("non-linear", &nl.response)],
            None,
        );
        jobs.push((format!("{}-{}", c.vehicle.name, c.road.name), title, fig));
    }
    for c in flagged.iter().filter_map(|&i| r.cases.get(i)) {
        let Some(w) = c.worst() else { continue };
        let duration = c.reference.time.last().copied().unwrap_or(0.0);
        let width = duration.min(1.0);
        // A window of up to 1 s around the worst peak, starting on a round 0.05 s.
        let start = ((w.reference_time - 0.2 * width) / 0.05).floor() * 0.05;
        let start = start.clamp(0.0, (duration - width).max(0.0));
        let title = format!(
            "{}: {} against the reference, {:.2} to {:.2} s",
            case_name(c),
            r.method,
            start,
            start + width
        );
        let fig = time_histories(
            &title,
            &[(&r.method, &c.response), ("reference", &c.reference)],
            Some((start, start + width)),
        );
        jobs.push((format!("accuracy-{}", c.id()), title, fig));
    }
    jobs.into_par_iter()
        // A task per figure (a few, of uneven cost), not rayon's few splits.
        .with_max_len(1)
        .map(|(name, title, fig)| {
            Ok(RenderedFigure {
                svg: fig.to_svg()?,
                png: fig.to_png()?,
                name,
                title,
            })
        })
        .collect()
}

/// Four panels like the study's figures: x1, v1, a1 and x2 against time, one series per
/// response, the road on the displacement panels. `window` limits the time shown.
pub fn time_histories(
    title: &str,
    responses: &[(&str, &Response)],
    window: Option<(f64, f64)>,
) -> Figure {
    let keep = |t: f64| window.is_none_or(|(a, b)| t >= a - 1e-12 && t <= b + 1e-12);
    let cut = |r: &Response, s: Signal| -> (Vec<f64>, Vec<f64>) {
        r.time
            .iter()
            .zip(r.get(s))
            .filter(|(t, _)| keep(**t))
            .map(|(t, v)| (*t, *v))
            .unzip()
    };
    let panels = [
        Signal::SprungDisplacement,
        Signal::SprungVelocity,
        Signal::SprungAcceleration,
        Signal::UnsprungDisplacement,
    ]
    .iter()
    .map(|&s| {
        let mut series = Vec::with_capacity(responses.len() + 1);
        // The road first, so that the responses are drawn over it.
        if matches!(s, Signal::SprungDisplacement | Signal::UnsprungDisplacement) {
            if let Some((_, r)) = responses.first() {
                let (x, y) = cut(r, Signal::Road);
                series.push(Series::line("road", x, y).styled(Style::Dashed).colored(6));
            }
        }
        series.extend(responses.iter().enumerate().map(|(i, (label, r))| {
            let (x, y) = cut(r, s);
            let style = if i == 0 { Style::Line } else { Style::Dashed };
            Series::line(*label, x, y).styled(style).colored(i)
        }));
        Panel {
            title: format!("{} {}", quantity(s), s.symbol()),
            x_label: "time [s]".into(),
            y_label: format!("{} [{}]", s.symbol(), s.unit()),
            series,
            ..Panel::default()
        }
    })
    .collect();
    Figure {
        title: title.to_string(),
        panels,
        columns: 2,
        panel_size: (560, 340),
    }
}

/// Write the tables, figures and time series into `out`; returns the files written,
/// relative to `out`, with what each holds.
fn write_outputs(
    out: &Path,
    spec: &StudySpec,
    r: &StudyResults,
    refinements: &[(usize, Vec<qcar::study::Refinement>)],
    figures: &[RenderedFigure],
) -> anyhow::Result<Vec<(String, String)>> {
    let mut files = Vec::new();
    let mut put =
        |name: String, what: &str, fill: &dyn Fn(&mut dyn Write) -> std::io::Result<()>| {
            let path = out.join(&name);
            io::write_atomic(&path, |w| fill(w)).with_context(writing("the study's files"))?;
            files.push((name, what.to_string()));
            anyhow::Ok(())
        };
    put(
        "comparison.csv".into(),
        "the peak tables, linear against non-linear, with the study's values",
        &|w| write_comparison_csv(r, w),
    )?;
    put(
        "accuracy.csv".into(),
        "every peak by the method under study and by the reference",
        &|w| write_accuracy_csv(r, w),
    )?;
    let refined: Vec<_> = refinements
        .iter()
        .filter_map(|(i, steps)| {
            let c = r.cases.get(*i)?;
            Some(serde_json::json!({
                "case": c.id(),
                "reference": c.peaks,
                "steps": steps,
            }))
        })
        .collect();
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "spec": spec,
        "results": r,
        "refinements": refined,
    }))?;
    put(
        "study.json".into(),
        "everything above as JSON, with the study file that was run",
        &|w| w.write_all(json.as_bytes()),
    )?;
    for f in figures {
        put(format!("figures/{}.svg", f.name), &f.title, &|w| {
            w.write_all(f.svg.as_bytes())
        })?;
        put(format!("figures/{}.png", f.name), &f.title, &|w| {
            w.write_all(&f.png)
        })?;
    }
    for c in &r.cases {
        put(
            format!("series/{}.csv", c.id()),
            &format!("every signal of {}, {}", case_name(c), r.method),
            &|mut w| io::write_csv(&c.response, &mut w),
        )?;
    }
    Ok(files)
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

fn write_comparison_csv(r: &StudyResults, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        w,
        "vehicle,road,quantity,unit,linear,nonlinear,change_percent,change_direction,\
         reference_linear,reference_nonlinear,study_linear,study_nonlinear,\
         study_stated_change_percent,study_stated_direction,study_implied_change_percent,\
         study_implied_direction"
    )?;
    for c in &r.comparisons {
        for row in &c.rows {
            let rep = row.reported.as_ref();
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                c.vehicle.name,
                c.road.name,
                row.signal.name(),
                row.unit,
                row.linear,
                row.nonlinear,
                opt(row.change.percent),
                row.change.direction.name(),
                row.reference_linear,
                row.reference_nonlinear,
                opt(rep.and_then(|r| r.linear)),
                opt(rep.and_then(|r| r.nonlinear)),
                opt(rep.and_then(|r| r.stated_change_percent)),
                rep.and_then(|r| r.stated_direction)
                    .map(|d| d.name())
                    .unwrap_or(""),
                opt(row.reported_change.and_then(|c| c.percent)),
                row.reported_change
                    .map(|c| c.direction.name())
                    .unwrap_or(""),
            )?;
        }
    }
    Ok(())
}

fn write_accuracy_csv(r: &StudyResults, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        w,
        "vehicle,road,model,quantity,unit,peak,peak_time,reference_peak,reference_peak_time,\
         relative_difference,history_difference,exact_peak"
    )?;
    for c in &r.cases {
        for p in &c.peaks {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                c.vehicle,
                c.road,
                c.model.name(),
                p.signal.name(),
                p.unit,
                p.fixed,
                p.fixed_time,
                p.reference,
                p.reference_time,
                p.relative_difference,
                p.history_difference,
                opt(p.exact),
            )?;
        }
    }
    Ok(())
}

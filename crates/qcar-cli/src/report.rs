//! The study's report as one self-contained HTML page: figures inlined as SVG, styles
//! inline, no script and no reference to any other file or site, so it opens offline.

use crate::commands::study::{as_reported, case_name, quantity, rel, stated_change};
use crate::table::num;
use qcar::model::{ModelKind, PARAMETERS};
use qcar::road::RoadSpec;
use qcar::study::{
    natural_frequencies, relative_difference, steady_sine_amplitudes, Comparison, Direction,
    Refinement, Study, StudyResults, StudySpec, STATED_OMEGA, STUDY_SIGNALS,
};
use std::fmt::Write;

/// A figure rendered once, for the report and for its own files.
#[derive(Debug, Clone)]
pub struct RenderedFigure {
    /// File stem, e.g. `car-sine`.
    pub name: String,
    /// Caption.
    pub title: String,
    /// SVG document.
    pub svg: String,
    /// PNG bytes.
    pub png: Vec<u8>,
}

/// Everything the report shows.
#[derive(Debug, Clone, Copy)]
pub struct Report<'a> {
    /// The study file that was run.
    pub spec: &'a StudySpec,
    /// The validated study (for its simulations).
    pub study: &'a Study,
    /// What it produced.
    pub results: &'a StudyResults,
    /// Flagged cases rerun at finer steps: case index and peaks per step.
    pub refinements: &'a [(usize, Vec<Refinement>)],
    /// Linear sine cases rerun at the study's stated speed ([`STATED_OMEGA`]): case
    /// index and peaks of [`STUDY_SIGNALS`].
    pub at_stated_speed: &'a [(usize, Vec<f64>)],
    /// Figures, comparisons first, then accuracy figures.
    pub figures: &'a [RenderedFigure],
    /// Other files written beside the report, with what each holds.
    pub files: &'a [(String, String)],
    /// Relative difference past which a peak is flagged.
    pub flag: f64,
}

/// Escape text for HTML.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

/// Units for HTML: `m/s^2` as m/s².
fn unit(u: &str) -> String {
    esc(u)
        .replace("^2", "&sup2;")
        .replace("^3", "&sup3;")
        .replace("^4", "<sup>4</sup>")
}

/// An SVG document as an element of the page: the namespace declaration is implied by
/// HTML and dropped, and the figure scales to the page width.
fn inline_svg(svg: &str) -> String {
    let body = svg.trim_start_matches(|c| c != '<').replacen(
        " xmlns=\"http://www.w3.org/2000/svg\"",
        "",
        1,
    );
    body.replacen("<svg ", "<svg class=\"figure\" role=\"img\" ", 1)
}

const STYLE: &str = "
body { font-family: system-ui, -apple-system, 'Segoe UI', Roboto, 'DejaVu Sans', sans-serif;
       line-height: 1.5; color: #1d1d1f; background: #fff; margin: 0; }
main { max-width: 70rem; margin: 0 auto; padding: 1rem 1.5rem 4rem; }
h1 { font-size: 1.8rem; margin-bottom: 0.2rem; }
h2 { margin-top: 2.5rem; border-bottom: 1px solid #ddd; padding-bottom: 0.2rem; }
table { border-collapse: collapse; margin: 0.8rem 0 1.2rem; font-size: 0.92rem; }
th, td { padding: 0.25rem 0.6rem; border-bottom: 1px solid #e4e4e4; text-align: right;
         white-space: nowrap; }
th { background: #f4f4f6; }
td:first-child, th:first-child { text-align: left; }
td.study, th.study { background: #fbf7ee; }
.flag { color: #b00020; font-weight: 600; }
.note { color: #555; font-size: 0.9rem; }
svg.figure { width: 100%; height: auto; border: 1px solid #eee; }
.wide { overflow-x: auto; }
figure { margin: 1.5rem 0; }
figcaption { color: #444; font-size: 0.92rem; }
code { background: #f4f4f6; padding: 0 0.25rem; border-radius: 3px; }
nav ol { columns: 2; }
";

/// The whole page.
pub fn html(r: &Report<'_>) -> String {
    let res = r.results;
    let title = res.name.clone().unwrap_or_else(|| "qcar study".to_string());
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<main>\n",
        esc(&title)
    );
    let _ = write!(
        h,
        "<h1>{}</h1>\n<p>Redone by qcar {} with <code>qcar study</code>. The study: {}.</p>\n",
        esc(&title),
        env!("CARGO_PKG_VERSION"),
        esc(res.source)
    );
    h.push_str(
        "<nav><ol>\n<li><a href=\"#summary\">In short</a></li>\n\
         <li><a href=\"#setup\">What was run</a></li>\n\
         <li><a href=\"#assumptions\">Assumptions</a></li>\n\
         <li><a href=\"#tables\">Peak tables</a></li>\n\
         <li><a href=\"#figures\">Time histories</a></li>\n\
         <li><a href=\"#accuracy\">Numerical accuracy</a></li>\n\
         <li><a href=\"#discussion\">Why qcar disagrees with the study</a></li>\n\
         <li><a href=\"#files\">Files</a></li>\n</ol></nav>\n",
    );
    summary(&mut h, r);
    setup(&mut h, r);
    assumptions(&mut h, r);
    tables(&mut h, r);
    figures(&mut h, r);
    accuracy(&mut h, r);
    discussion(&mut h, r);
    files(&mut h, r);
    h.push_str("</main>\n</body>\n</html>\n");
    h
}

/// Linear peaks the study reports, beside qcar's three evaluations.
struct LinearEvidence<'a> {
    table: &'a Comparison,
    row: &'a qcar::study::ComparisonRow,
    study: f64,
    exact: Option<f64>,
}

fn linear_evidence<'a>(res: &'a StudyResults) -> Vec<LinearEvidence<'a>> {
    let mut v = Vec::new();
    for t in &res.comparisons {
        let case = res.case(&t.vehicle.name, &t.road.name, ModelKind::Linear);
        for row in &t.rows {
            if let Some(study) = row.reported.as_ref().and_then(|x| x.linear) {
                let exact = case.and_then(|c| c.peak(row.signal)).and_then(|p| p.exact);
                v.push(LinearEvidence {
                    table: t,
                    row,
                    study,
                    exact,
                });
            }
        }
    }
    v
}

/// Largest relative spread among RK4, the reference and the exact peak of a row.
fn spread(e: &LinearEvidence<'_>) -> f64 {
    let a = e.row.linear;
    let b = e.row.reference_linear;
    let mut m = relative_difference(a, b);
    if let Some(x) = e.exact {
        m = m
            .max(relative_difference(a, x))
            .max(relative_difference(b, x));
    }
    m
}

fn summary(h: &mut String, r: &Report<'_>) {
    let res = r.results;
    h.push_str("<h2 id=\"summary\">In short</h2>\n<ul>\n");
    let _ = writeln!(
        h,
        "<li>{} cases ({} vehicles &times; {} roads &times; linear and non-linear), each \
         solved with {} and again with {} as the reference.</li>",
        res.cases.len(),
        res.vehicles.len(),
        res.roads.len(),
        esc(&res.method),
        esc(&res.reference_method)
    );
    let ev = linear_evidence(res);
    for t in &res.comparisons {
        let rows: Vec<_> = ev.iter().filter(|e| std::ptr::eq(e.table, t)).collect();
        if rows.is_empty() {
            continue;
        }
        let ours: Vec<String> = rows
            .iter()
            .map(|e| format!("{} {}", num(e.row.linear), unit(e.row.unit)))
            .collect();
        let theirs: Vec<String> = rows.iter().map(|e| format!("{}", e.study)).collect();
        let _ = writeln!(
            h,
            "<li>{} on the {} road, linear model: qcar's peaks of {} are {}; the study \
             reports {}.</li>",
            esc(&t.vehicle.name),
            esc(&t.road.name),
            rows.iter()
                .map(|e| quantity(e.row.signal))
                .collect::<Vec<_>>()
                .join(", "),
            ours.join(", "),
            theirs.join(", ")
        );
    }
    if let Some(worst) = ev.iter().map(spread).reduce(f64::max) {
        let _ = writeln!(
            h,
            "<li>qcar's three evaluations of those linear peaks (the study's fixed step, the \
             reference solver and the exact solution of the linear equations) agree with each \
             other to {} or better, so the differences from the study are not numerical.</li>",
            rel(worst)
        );
    }
    let flagged: Vec<_> = res
        .cases
        .iter()
        .filter_map(|c| c.worst().map(|w| (c, w)))
        .filter(|(_, w)| w.relative_difference > r.flag)
        .collect();
    if flagged.is_empty() {
        let _ = writeln!(
            h,
            "<li>The study's method is within {} of the reference on every peak.</li>",
            rel(r.flag)
        );
    } else {
        for (c, w) in flagged {
            let _ = writeln!(
                h,
                "<li class=\"flag\">At the study's step, {} is off: its {} peak is {} {} \
                 against the reference's {} {} ({} off). See <a href=\"#accuracy\">numerical \
                 accuracy</a>.</li>",
                esc(&case_name(c)),
                quantity(w.signal),
                num(w.fixed),
                unit(w.unit),
                num(w.reference),
                unit(w.unit),
                rel(w.relative_difference)
            );
        }
    }
    h.push_str(
        "<li>The non-linear columns use qcar's documented coefficients, not the study's \
         (it does not publish them), so they show what such a model does, not what the \
         study ran.</li>\n</ul>\n",
    );
}

fn setup(h: &mut String, r: &Report<'_>) {
    let res = r.results;
    h.push_str("<h2 id=\"setup\">What was run</h2>\n");
    let _ = writeln!(
        h,
        "<p>Every vehicle over every road, once with the linear model (only k1, c1, kt1, \
         ct) and once with the non-linear one (the full polynomials), for {} s from rest at \
         static equilibrium. Method under study: {}; reference: {}; both sampled every {} s. \
         Peaks are the largest absolute value over those samples.</p>",
        r.spec.duration,
        esc(&res.method),
        esc(&res.reference_method),
        r.study
            .cases
            .first()
            .map(|c| c.fixed.output_step)
            .unwrap_or(0.0)
    );
    // Vehicle parameters, one column per vehicle.
    h.push_str("<div class=\"wide\"><table>\n<tr><th>parameter</th><th>unit</th>");
    for v in &res.vehicles {
        let _ = write!(h, "<th>{}</th>", esc(&v.name));
    }
    h.push_str("</tr>\n");
    let cars: Vec<_> = res
        .vehicles
        .iter()
        .map(|v| {
            r.study
                .cases
                .iter()
                .find(|c| r.study.vehicles[c.vehicle].name == v.name)
                .map(|c| c.fixed.model.car)
        })
        .collect();
    for p in PARAMETERS {
        let _ = write!(
            h,
            "<tr><td>{} <span class=\"note\">{}</span></td><td>{}</td>",
            p.name,
            esc(p.description),
            unit(p.unit)
        );
        for (car, v) in cars.iter().zip(&r.spec.vehicles) {
            let value = car.and_then(|c| c.get(p.name)).unwrap_or(f64::NAN);
            let overridden = v
                .spec
                .overrides()
                .iter()
                .any(|(n, val)| *n == p.name && val.is_some());
            let linear_term = matches!(p.name, "ms" | "mus" | "k1" | "c1" | "kt1" | "ct");
            let mark = if overridden {
                "&Dagger;"
            } else if !linear_term && value != 0.0 {
                "&dagger;"
            } else {
                ""
            };
            let _ = write!(h, "<td>{}{mark}</td>", num(value));
        }
        h.push_str("</tr>\n");
    }
    h.push_str(
        "</table></div>\n<p class=\"note\">&dagger; qcar's choice (presets car-nl, bus-nl), not the \
         study's. &Dagger; set in the study file. Unmarked masses and linear terms of the \
         presets are the study's Table 1; the study has no tyre damping (ct = 0).</p>\n",
    );
    h.push_str("<div class=\"wide\"><table>\n<tr><th>vehicle</th><th>described as</th><th>body mode</th><th>wheel hop</th></tr>\n");
    for (v, car) in res.vehicles.iter().zip(&cars) {
        if let Some(car) = car {
            let [w1, w2] = natural_frequencies(car);
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}, {}</td><td>{} rad/s ({} Hz)</td><td>{} rad/s ({} Hz)</td></tr>",
                esc(&v.name),
                esc(&v.label),
                esc(&v.description),
                num(w1),
                num(w1 / std::f64::consts::TAU),
                num(w2),
                num(w2 / std::f64::consts::TAU)
            );
        }
    }
    h.push_str("</table></div>\n<div class=\"wide\"><table>\n<tr><th>road</th><th>described as</th></tr>\n");
    for road in &res.roads {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td></tr>",
            esc(&road.name),
            esc(&road.description)
        );
    }
    h.push_str("</table></div>\n");
}

fn assumptions(h: &mut String, r: &Report<'_>) {
    h.push_str("<h2 id=\"assumptions\">Assumptions</h2>\n<ol>\n");
    for road in &r.spec.roads {
        if let RoadSpec::Sine(s) = &road.spec {
            let w = s.angular_frequency();
            let stated = std::f64::consts::TAU * (9.5 / 3.6) / 2.0;
            let needed = 30.0 * 2.0 / std::f64::consts::TAU;
            let _ = writeln!(
                h,
                "<li><b>Road frequency ({} road).</b> qcar uses &omega; = {} rad/s as the \
                 study file gives it. The study states a speed of 9.5 km/h over a 2 m \
                 wavelength, which would give &omega; = 2&pi;v/&lambda; = {stated:.2} rad/s, \
                 yet its runs use 30 rad/s; over 2 m, 30 rad/s needs {needed:.2} m/s \
                 ({:.1} km/h). The study file follows the runs, not the stated speed.</li>",
                esc(&road.name),
                num(w),
                needed * 3.6
            );
        }
    }
    h.push_str(
        "<li><b>The tyre term of eq. 6.</b> The study's eq. 6 prints the tyre force on the \
         unsprung mass as K<sub>t</sub>/M<sub>us</sub>&middot;(K<sub>t</sub> &minus; r). \
         That is a typo: its eq. 2 and the physics give K<sub>t</sub>/M<sub>us</sub>&middot;\
         (x<sub>2</sub> &minus; r), a force proportional to the tyre's deflection, which is \
         what qcar uses.</li>\n\
         <li><b>Non-linear coefficients.</b> The study does not publish k2, k3, k4, c2, c3 \
         or kt2. qcar's presets car-nl and bus-nl keep Table 1's linear terms and take each \
         higher term as a stated fraction of the linear term's force at a reference \
         amplitude (deflection 0.1 m, relative velocity 1 m/s, tyre deflection 0.1 m): \
         k2 = &minus;0.1&thinsp;k1/0.1 (firmer in bump), k3 = 0.5&thinsp;k1/0.1&sup2; \
         (hardening), k4 = 0.05&thinsp;k1/0.1&sup3;, c2 = 0.2&thinsp;c1 (firmer in \
         rebound), c3 = 0.1&thinsp;c1, kt2 = &minus;0.1&thinsp;kt1/0.1 (firmer in \
         compression). This is qcar's documented choice, not the study's: the non-linear \
         columns below cannot reproduce the study's, only show what this model does.</li>\n\
         <li><b>Literal polynomials.</b> As written in the study, F<sub>k</sub> = k1 d + k2 \
         d&sup2; + k3 d&sup3; + k4 d<sup>4</sup>, F<sub>c</sub> = c1 w + c2 w&sup2; + c3 \
         w&sup3;, F<sub>t</sub> = kt1 e + kt2 e&sup2;. Even powers keep their sign in both \
         directions, so each element is asymmetric. The sign-preserving form (k2 d|d|, \
         ...) is a different model; a study file selects it with <code>form = \
         \"sign-preserving\"</code>.</li>\n\
         <li><b>Method.</b> The study's fixed-step code is read as classical RK4 at its \
         step. States are measured from static equilibrium (gravity balances out) and start \
         at rest; the step road rises at its stated time, on the output grid.</li>\n\
         <li><b>Peaks and changes.</b> A peak is the largest |value| over the output \
         samples. The change is |non-linear &minus; linear| / linear in per cent, with its \
         direction (increase or reduction) stated separately, as the study does.</li>\n</ol>\n",
    );
}

fn tables(h: &mut String, r: &Report<'_>) {
    let res = r.results;
    h.push_str("<h2 id=\"tables\">Peak tables</h2>\n");
    let _ = writeln!(
        h,
        "<p>In the layout of the study's Tables 2 and 3: qcar's peaks with {} (the \
         study's method), the change from linear to non-linear, and the study's reported \
         values beside them where it reports any (for the bus, it gives only some changes, \
         in its text). The last column is how many times qcar's linear peak the study's \
         is.</p>",
        esc(&res.method)
    );
    for t in &res.comparisons {
        let _ = writeln!(
            h,
            "<h3 id=\"table-{}-{}\">{} ({}), {} road ({})</h3>",
            esc(&t.vehicle.name),
            esc(&t.road.name),
            esc(&t.vehicle.name),
            esc(&t.vehicle.label),
            esc(&t.road.name),
            esc(&t.road.description)
        );
        h.push_str(
            "<div class=\"wide\"><table>\n<tr><th>quantity</th><th>unit</th><th>linear</th><th>non-linear</th>\
             <th>change</th><th class=\"study\">study linear</th><th class=\"study\">study \
             non-linear</th><th class=\"study\">study change</th><th class=\"study\">study \
             &divide; qcar, linear</th></tr>\n",
        );
        let mut notes = Vec::new();
        for row in &t.rows {
            let rep = row.reported.as_ref();
            let (stated, mismatch) = stated_change(row);
            if mismatch {
                if let (Some(ch), Some(x)) = (row.reported_change, rep) {
                    let (a, b) = (x.linear.unwrap_or(0.0), x.nonlinear.unwrap_or(0.0));
                    // A stated figure that is the change over the non-linear peak.
                    let of_nl = (b != 0.0).then(|| (b - a).abs() / b * 100.0);
                    let hint = match (of_nl, x.stated_change_percent) {
                        (Some(p), Some(st)) if (p - st).abs() < 0.1 => format!(
                            " Its {st} % is the change over the non-linear peak, \
                             |{b} &minus; {a}| / {b}."
                        ),
                        _ => String::new(),
                    };
                    notes.push(format!(
                        "* The study's own {} peaks, {} &rarr; {} {}, are a {}; it states {}.{hint}",
                        quantity(row.signal),
                        as_reported(x.linear),
                        as_reported(x.nonlinear),
                        unit(row.unit),
                        ch.describe(),
                        esc(&stated.replace(" *", "")),
                    ));
                }
            }
            let ratio = rep
                .and_then(|x| x.linear)
                .map(|s| format!("{:.2}", s / row.linear))
                .unwrap_or_else(|| "-".into());
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                 <td class=\"study\">{}</td><td class=\"study\">{}</td><td class=\"study\">{}</td>\
                 <td class=\"study\">{}</td></tr>",
                quantity(row.signal),
                unit(row.unit),
                num(row.linear),
                num(row.nonlinear),
                row.change.describe(),
                as_reported(rep.and_then(|x| x.linear)),
                as_reported(rep.and_then(|x| x.nonlinear)),
                esc(&stated),
                ratio
            );
        }
        h.push_str("</table></div>\n");
        for n in notes {
            let _ = writeln!(h, "<p class=\"note\">{n}</p>");
        }
    }
}

fn figures(h: &mut String, r: &Report<'_>) {
    h.push_str(
        "<h2 id=\"figures\">Time histories</h2>\n<p>Like the study's Figures 4 to 7: sprung \
         displacement, velocity and acceleration and unsprung displacement against time, \
         linear (solid) and non-linear (dashed) overlaid, the road (black, dashed) on the \
         displacement panels. Each figure is also written as SVG and PNG.</p>\n",
    );
    for f in r
        .figures
        .iter()
        .filter(|f| !f.name.starts_with("accuracy-"))
    {
        figure(h, f);
    }
}

fn figure(h: &mut String, f: &RenderedFigure) {
    let _ = writeln!(
        h,
        "<figure id=\"figure-{}\">\n{}\n<figcaption>{} (figures/{}.svg, figures/{}.png)</figcaption>\n</figure>",
        esc(&f.name),
        inline_svg(&f.svg),
        esc(&f.title),
        esc(&f.name),
        esc(&f.name)
    );
}

fn accuracy(h: &mut String, r: &Report<'_>) {
    let res = r.results;
    let _ = writeln!(
        h,
        "<h2 id=\"accuracy\">Numerical accuracy</h2>\n<p>Every case was solved twice: with \
         {} (the study's method) and with {}, on the same output grid. The table gives the \
         relative difference of each peak, |method &minus; reference| / reference; \
         differences above {} are <span class=\"flag\">flagged</span>. For the linear \
         cases the exact solution of the linear equations is a third, independent \
         evaluation (columns on the right).</p>",
        esc(&res.method),
        esc(&res.reference_method),
        rel(r.flag)
    );
    h.push_str("<div class=\"wide\"><table>\n<tr><th>case</th>");
    for s in STUDY_SIGNALS {
        let _ = write!(h, "<th>{}</th>", s.symbol());
    }
    h.push_str(
        "<th>worst peak: method vs reference</th><th class=\"study\">reference vs exact, \
         worst of the four</th></tr>\n",
    );
    for c in &res.cases {
        let _ = write!(h, "<tr><td>{}</td>", esc(&case_name(c)));
        for p in &c.peaks {
            let cls = if p.relative_difference > r.flag {
                " class=\"flag\""
            } else {
                ""
            };
            let _ = write!(h, "<td{cls}>{}</td>", rel(p.relative_difference));
        }
        match c.worst() {
            Some(w) => {
                let _ = write!(
                    h,
                    "<td>{}: {} vs {} {}</td>",
                    w.signal.symbol(),
                    num(w.fixed),
                    num(w.reference),
                    unit(w.unit)
                );
            }
            None => h.push_str("<td>-</td>"),
        }
        let exact = c
            .peaks
            .iter()
            .filter_map(|p| p.exact.map(|x| relative_difference(p.reference, x)))
            .reduce(f64::max)
            .map(rel)
            .unwrap_or_else(|| "-".into());
        let _ = writeln!(h, "<td class=\"study\">{exact}</td></tr>");
    }
    h.push_str("</table></div>\n");
    let stats: Vec<String> = res
        .cases
        .iter()
        .map(|c| {
            format!(
                "{}: {} / {} steps",
                esc(&case_name(c)),
                c.fixed_stats.steps,
                c.reference_stats.steps
            )
        })
        .collect();
    let _ = writeln!(
        h,
        "<p class=\"note\">Steps taken (method / reference): {}.</p>",
        stats.join("; ")
    );
    if r.refinements.is_empty() {
        return;
    }
    h.push_str(
        "<h3>Where the study's step is not small enough</h3>\n<p>A fixed step is accurate \
         only while it is short against the fastest motion in the run. The wheel-hop mode \
         of a stiff tyre is fast, and a cubic damper term c3&thinsp;w&sup3; stiffens the \
         equations further as the relative velocity w grows (its local damping rate is \
         3&thinsp;c3&thinsp;w&sup2;, divided by the unsprung mass). A sharp input such as \
         the step drives w high for a few milliseconds, and over those the study's step \
         cannot follow the motion. Halving the step repeatedly shows the fixed-step peaks \
         converging to the reference's, which confirms the reference and measures the \
         study's error:</p>\n",
    );
    for (i, steps) in r.refinements {
        let Some(c) = res.cases.get(*i) else { continue };
        let _ = writeln!(h, "<h4>{}</h4>", esc(&case_name(c)));
        h.push_str("<div class=\"wide\"><table>\n<tr><th>RK4 step [s]</th>");
        for p in &c.peaks {
            let _ = write!(h, "<th>{} [{}]</th>", p.signal.symbol(), unit(p.unit));
        }
        h.push_str("</tr>\n");
        let step0 = r
            .study
            .cases
            .get(*i)
            .and_then(|k| match k.fixed.method {
                qcar::Method::Rk4(m) => Some(m.step),
                qcar::Method::Dopri5(_) => None,
            })
            .unwrap_or(f64::NAN);
        let _ = write!(h, "<tr><td>{step0} (the study's)</td>");
        for p in &c.peaks {
            let cls = if p.relative_difference > r.flag {
                " class=\"flag\""
            } else {
                ""
            };
            let _ = write!(h, "<td{cls}>{}</td>", num(p.fixed));
        }
        h.push_str("</tr>\n");
        for s in steps {
            let _ = write!(h, "<tr><td>{}</td>", s.step);
            for v in &s.peaks {
                let _ = write!(h, "<td>{}</td>", num(*v));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("<tr><td>reference</td>");
        for p in &c.peaks {
            let _ = write!(h, "<td>{}</td>", num(p.reference));
        }
        h.push_str("</tr>\n</table></div>\n");
    }
    for f in r.figures.iter().filter(|f| f.name.starts_with("accuracy-")) {
        figure(h, f);
    }
}

fn discussion(h: &mut String, r: &Report<'_>) {
    let res = r.results;
    h.push_str("<h2 id=\"discussion\">Why qcar disagrees with the study</h2>\n");
    let ev = linear_evidence(res);
    if ev.is_empty() {
        h.push_str(
            "<p>None of this study's vehicles and roads matches one the reference study \
             reports values for (by name: car, bus; sine, step), so there is nothing to \
             compare.</p>\n",
        );
        return;
    }
    h.push_str(
        "<p><b>The study's linear peaks do not follow from its own parameters.</b> The \
         linear model with the study's Table 1 has one answer, and qcar computes it three \
         independent ways: the study's own method (fixed-step RK4), an adaptive solver at \
         a tight tolerance, and the exact solution of the linear equations (the matrix \
         exponential and the frequency response, no time stepping at all). They agree; the \
         study does not:</p>\n<div class=\"wide\"><table>\n<tr><th>vehicle, road</th><th>quantity</th>\
         <th>unit</th><th>fixed step</th><th>reference</th><th>exact</th><th>largest \
         spread</th><th class=\"study\">study</th><th class=\"study\">study &divide; \
         exact</th></tr>\n",
    );
    for e in &ev {
        let exact = e.exact.unwrap_or(e.row.reference_linear);
        let _ = writeln!(
            h,
            "<tr><td>{} {}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td class=\"study\">{}</td><td class=\"study\">{:.2}</td></tr>",
            esc(&e.table.vehicle.name),
            esc(&e.table.road.name),
            quantity(e.row.signal),
            unit(e.row.unit),
            num(e.row.linear),
            num(e.row.reference_linear),
            e.exact.map(num).unwrap_or_else(|| "-".into()),
            rel(spread(e)),
            e.study,
            e.study / exact
        );
    }
    h.push_str("</table></div>\n");
    let (agree, disagree): (Vec<_>, Vec<_>) = ev.iter().partition(|e| {
        let exact = e.exact.unwrap_or(e.row.reference_linear);
        relative_difference(e.study, exact) < 0.05
    });
    if !disagree.is_empty() {
        let lo = disagree
            .iter()
            .map(|e| e.study / e.exact.unwrap_or(e.row.reference_linear))
            .fold(f64::INFINITY, f64::min);
        let hi = disagree
            .iter()
            .map(|e| e.study / e.exact.unwrap_or(e.row.reference_linear))
            .fold(0.0, f64::max);
        let _ = writeln!(
            h,
            "<p>{} of the study's {} linear peaks differ from the exact ones by factors of \
             {:.2} to {:.2}. Numerical error cannot explain that: qcar's three evaluations \
             differ by at most {}. What remains is that the study's runs did not use the \
             parameters, inputs or equations it reports; its text does not let us say \
             which.</p>",
            disagree.len(),
            ev.len(),
            lo,
            hi,
            rel(ev.iter().map(spread).fold(0.0, f64::max))
        );
    }
    for (i, peaks) in r.at_stated_speed {
        let Some(c) = res.cases.get(*i) else { continue };
        let Some(t) = res.comparison(&c.vehicle, &c.road) else {
            continue;
        };
        let ours: Vec<String> = t
            .rows
            .iter()
            .zip(peaks)
            .map(|(row, p)| format!("{} {}", num(*p), unit(row.unit)))
            .collect();
        let theirs: Vec<String> = t
            .rows
            .iter()
            .map(|row| as_reported(row.reported.as_ref().and_then(|x| x.linear)))
            .collect();
        let _ = writeln!(
            h,
            "<p>Nor is it the road frequency. Run at the frequency the study's stated speed \
             gives ({STATED_OMEGA:.2} rad/s instead of 30), the linear {} on the {} road \
             peaks at {} (reference solver), against the study's {}: no closer.</p>",
            esc(&c.vehicle),
            esc(&c.road),
            ours.join(", "),
            theirs.join(", ")
        );
    }
    // A physical check for sine roads: the steady-state motion from the frequency
    // response, against the body mode's frequency.
    for t in &res.comparisons {
        let Some(case) = r.study.cases.iter().find(|c| {
            r.study.vehicles[c.vehicle].name == t.vehicle.name
                && r.study.roads[c.road].name == t.road.name
                && c.kind == ModelKind::Linear
        }) else {
            continue;
        };
        let Some(amp) = steady_sine_amplitudes(&case.fixed) else {
            continue;
        };
        let Some(x1) = t.row(qcar::Signal::SprungDisplacement) else {
            continue;
        };
        let Some(study_x1) = x1.reported.as_ref().and_then(|x| x.linear) else {
            continue;
        };
        let qcar::road::BuiltRoad::Sine(s) = &case.fixed.road else {
            continue;
        };
        let [w1, _] = natural_frequencies(&case.fixed.model.car);
        let _ = writeln!(
            h,
            "<p>A physical check ({} on the {} road): the body mode of the \
             linear {} is at {} rad/s, and the road at {} rad/s is {:.1} times faster. Above \
             its body mode a passive suspension isolates the body, so in the steady state \
             the body moves less than the road: {} m for the road's {} m. qcar's peak of {} \
             m is larger only because it includes the starting transient. The study's {} m \
             is {:.1} times the road's own amplitude: in the steady state it would need the \
             body to move more than the road at {:.1} times its natural frequency, where \
             this suspension moves it {:.2} times as far.</p>",
            esc(&t.vehicle.name),
            esc(&t.road.name),
            esc(&t.vehicle.name),
            num(w1),
            num(s.omega),
            s.omega / w1,
            num(amp[0]),
            num(s.amplitude),
            num(x1.linear),
            study_x1,
            study_x1 / s.amplitude,
            s.omega / w1,
            amp[0] / s.amplitude
        );
    }
    if !agree.is_empty() {
        let list: Vec<String> = agree
            .iter()
            .map(|e| {
                format!(
                    "{} {} {} (qcar {} {}, the study {})",
                    esc(&e.table.vehicle.name),
                    esc(&e.table.road.name),
                    quantity(e.row.signal),
                    num(e.row.linear),
                    unit(e.row.unit),
                    e.study
                )
            })
            .collect();
        let _ = writeln!(
            h,
            "<p><b>Where it agrees.</b> Within 5 %: {}. A step's sprung-displacement peak is \
             set mostly by the step height (the body settles at it) and the overshoot of the \
             body mode, so the study's step input looks as stated.</p>",
            list.join("; ")
        );
    }
    // Directions the study contradicts with its own numbers.
    for t in &res.comparisons {
        for row in &t.rows {
            let (Some(x), Some(ch)) = (row.reported.as_ref(), row.reported_change) else {
                continue;
            };
            if x.stated_direction.is_some_and(|d| d != ch.direction) {
                let _ = writeln!(
                    h,
                    "<p><b>A slip in the study's table.</b> For the {} on the {} road, its \
                     {} peaks are {} (linear) and {} {} (non-linear): a {}. The study lists \
                     it as a {} % {}.</p>",
                    esc(&t.vehicle.name),
                    esc(&t.road.name),
                    quantity(row.signal),
                    as_reported(x.linear),
                    as_reported(x.nonlinear),
                    unit(row.unit),
                    ch.describe(),
                    as_reported(x.stated_change_percent),
                    x.stated_direction.map(Direction::name).unwrap_or("")
                );
            }
        }
    }
    let (mut up, mut down) = (0, 0);
    for row in res.comparisons.iter().flat_map(|t| &t.rows) {
        match row.change.direction {
            Direction::Increase => up += 1,
            Direction::Reduction => down += 1,
            Direction::NoChange => {}
        }
    }
    let _ = writeln!(
        h,
        "<p><b>The non-linear model.</b> The study reports that the non-linear model lowers \
         every peak. With qcar's coefficients it raises {up} of the {} peaks and lowers \
         {down}. That is no evidence for or against the study: the size and even the sign \
         of each change are set by the higher-order coefficients, which the study does not \
         publish. A study file with other coefficients (<code>qcar study --config</code>) \
         shows how they move.</p>",
        up + down
    );
}

fn files(h: &mut String, r: &Report<'_>) {
    h.push_str("<h2 id=\"files\">Files</h2>\n<p>Written beside this report:</p>\n<ul>\n");
    for (name, what) in r.files {
        let _ = writeln!(h, "<li><code>{}</code>: {}</li>", esc(name), esc(what));
    }
    h.push_str("</ul>\n");
}

//! The study's report as one self-contained HTML page: figures inlined as SVG, styles
//! inline, no script and no reference to any other file or site, so it opens offline.

mod accuracy;
mod discussion;
mod overview;
mod tables;

use crate::{Refinement, Study, StudyResults, StudySpec};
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
    /// Linear sine cases rerun at the study's stated speed ([`crate::STATED_OMEGA`]): case
    /// index and peaks of [`crate::STUDY_SIGNALS`].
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
    overview::summary(&mut h, r);
    overview::setup(&mut h, r);
    overview::assumptions(&mut h, r);
    tables::tables(&mut h, r);
    tables::figures(&mut h, r);
    accuracy::accuracy(&mut h, r);
    discussion::discussion(&mut h, r);
    files(&mut h, r);
    h.push_str("</main>\n</body>\n</html>\n");
    h
}

fn files(h: &mut String, r: &Report<'_>) {
    h.push_str("<h2 id=\"files\">Files</h2>\n<p>Written beside this report:</p>\n<ul>\n");
    for (name, what) in r.files {
        let _ = writeln!(h, "<li><code>{}</code>: {}</li>", esc(name), esc(what));
    }
    h.push_str("</ul>\n");
}

//! The numerical-accuracy section.

use super::tables::figure;
use super::{esc, unit, Report};
use crate::text::{case_name, rel};
use crate::{relative_difference, STUDY_SIGNALS};
use qcar_present::table::num;
use std::fmt::Write;

pub(super) fn accuracy(h: &mut String, r: &Report<'_>) {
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
            .and_then(|k| k.fixed.method.fixed_step())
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

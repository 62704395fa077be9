//! The peak tables and the time-history figures.

use super::{esc, inline_svg, unit, RenderedFigure, Report};
use crate::text::{as_reported, inaccurate, quantity, rel, stated_change, titled};
use qcar_present::table::num;
use std::fmt::Write;

pub(super) fn tables(h: &mut String, r: &Report<'_>) {
    let res = r.results;
    h.push_str("<h2 id=\"tables\">Peak tables</h2>\n");
    let _ = writeln!(
        h,
        "<p>In the layout of the study's Tables 2 and 3: qcar's peaks with {} (the \
         study's method), the change from linear to non-linear, and the study's reported \
         values beside them where it reports any (for the bus, it gives only some changes, \
         in its text). The last column divides the study's linear peak by qcar's. A \
         <span class=\"flag\">!</span> marks a change the study's step gets wrong.</p>",
        esc(&res.method)
    );
    for t in &res.comparisons {
        let _ = writeln!(
            h,
            "<h3 id=\"table-{}-{}\">{}, {} road ({})</h3>",
            esc(&t.vehicle.name),
            esc(&t.road.name),
            esc(&titled(&t.vehicle)),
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
            let change = match inaccurate(row) {
                Some(reference) => {
                    notes.push(format!(
                        "<span class=\"flag\">!</span> {}: the study's step is more than {} \
                         from the reference here (see <a href=\"#accuracy\">numerical \
                         accuracy</a>). The reference gives {} &rarr; {} {}, a {}.",
                        quantity(row.signal),
                        rel(r.flag),
                        num(row.reference_linear),
                        num(row.reference_nonlinear),
                        unit(row.unit),
                        reference.describe()
                    ));
                    format!("{} <span class=\"flag\">!</span>", row.change.describe())
                }
                None => row.change.describe(),
            };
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
                change,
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

pub(super) fn figures(h: &mut String, r: &Report<'_>) {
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

pub(super) fn figure(h: &mut String, f: &RenderedFigure) {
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

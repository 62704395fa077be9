//! The report's opening sections: in short, what was run, assumptions.

use super::discussion::{linear_evidence, spread};
use super::{esc, unit, Report};
use crate::natural_frequencies;
use crate::text::{case_name, inaccurate, quantity, rel};
use qcar::model::PARAMETERS;
use qcar::road::RoadSpec;
use qcar_present::table::num;
use std::fmt::Write;

pub(super) fn summary(h: &mut String, r: &Report<'_>) {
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
    for t in &res.comparisons {
        for row in &t.rows {
            let Some(reference) = inaccurate(row) else {
                continue;
            };
            if reference.direction != row.change.direction {
                let _ = writeln!(
                    h,
                    "<li class=\"flag\">The study's step even reverses a change: for the {} on \
                     the {} road, it has the non-linear model give a {} of the {} peak; the \
                     reference gives a {}.</li>",
                    esc(&t.vehicle.name),
                    esc(&t.road.name),
                    row.change.describe(),
                    quantity(row.signal),
                    reference.describe()
                );
            }
        }
    }
    h.push_str(
        "<li>The non-linear columns use qcar's documented coefficients, not the study's \
         (it does not publish them), so they show what such a model does, not what the \
         study ran.</li>\n</ul>\n",
    );
}

pub(super) fn setup(h: &mut String, r: &Report<'_>) {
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
                .find(|c| r.study.vehicles.get(c.vehicle) == Some(v))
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

pub(super) fn assumptions(h: &mut String, r: &Report<'_>) {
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

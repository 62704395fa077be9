//! Why qcar disagrees with the study, with the evidence.

use super::{esc, unit, Report};
use crate::text::{as_reported, quantity, rel};
use crate::{
    natural_frequencies, relative_difference, steady_sine_amplitudes, Comparison, ComparisonRow,
    Direction, StudyResults, STATED_OMEGA,
};
use qcar::model::ModelKind;
use qcar_present::table::num;
use std::fmt::Write;

/// Linear peaks the study reports, beside qcar's three evaluations.
pub(super) struct LinearEvidence<'a> {
    /// The table the row is in.
    pub table: &'a Comparison,
    /// The row.
    pub row: &'a ComparisonRow,
    /// The study's linear peak.
    pub study: f64,
    /// The exact linear peak, where known.
    pub exact: Option<f64>,
}

/// Every row with a linear peak reported by the study.
pub(super) fn linear_evidence<'a>(res: &'a StudyResults) -> Vec<LinearEvidence<'a>> {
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
pub(super) fn spread(e: &LinearEvidence<'_>) -> f64 {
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

pub(super) fn discussion(h: &mut String, r: &Report<'_>) {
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
            r.study.vehicles.get(c.vehicle) == Some(&t.vehicle)
                && r.study.roads.get(c.road) == Some(&t.road)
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

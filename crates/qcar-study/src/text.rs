//! The study's tables as text: the terminal's tables in the layout of the study's
//! Tables 2 and 3, and the cell formats the HTML report shares with them.

use crate::{
    relative_difference, CaseResult, Change, Comparison, ComparisonRow, Entry, StudyResults, FLAG,
    STUDY_SIGNALS,
};
pub use qcar_present::recipes::quantity;
use qcar_present::table::{num, Table};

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
        crate::SOURCE_SHORT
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
pub fn titled(e: &Entry) -> String {
    if e.label == e.name {
        e.name.clone()
    } else {
        format!("{} ({})", e.name, e.label)
    }
}

/// A value exactly as the study prints it, or `-`.
pub fn as_reported(v: Option<f64>) -> String {
    v.map(|v| format!("{v}")).unwrap_or_else(|| "-".into())
}

/// The study's stated change, with a `*` where its direction disagrees with the
/// study's own two peaks.
pub fn stated_change(row: &ComparisonRow) -> (String, bool) {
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
    format!("{} {} {}", c.vehicle, c.road, c.model.label())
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

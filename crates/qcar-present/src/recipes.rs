//! Figure recipes shared by every front end: the same data always drawn the same way.

use crate::figure::{Figure, Panel, Series, Style};
use qcar::{Response, Signal};

/// The panels of a run's plot: body and wheel motion, travel and tyre load.
pub const RIDE_PANELS: [Signal; 6] = [
    Signal::SprungDisplacement,
    Signal::SprungVelocity,
    Signal::SprungAcceleration,
    Signal::UnsprungDisplacement,
    Signal::SuspensionTravel,
    Signal::TyreForce,
];

/// What a figure of time histories shows.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeHistories<'a> {
    /// Title across the top.
    pub title: &'a str,
    /// One panel per signal, filled row by row, two to a row. The road is drawn
    /// (dashed, beneath the responses) on the displacement panels.
    pub signals: &'a [Signal],
    /// Only the samples within `(start, end)`, s; `None`: the whole run.
    pub window: Option<(f64, f64)>,
    /// Size of one panel in pixels (width, height).
    pub panel_size: (u32, u32),
}

impl Default for TimeHistories<'_> {
    fn default() -> Self {
        Self {
            title: "",
            signals: &RIDE_PANELS,
            window: None,
            panel_size: (560, 320),
        }
    }
}

/// A signal's name for titles and tables, e.g. `sprung displacement`.
pub fn quantity(s: Signal) -> String {
    s.name().replace('_', " ")
}

/// Time histories of one or more responses over the same road, one series per response
/// (the first solid, the others dashed), labelled as given; the road of the first.
pub fn time_histories(spec: &TimeHistories<'_>, responses: &[(&str, &Response)]) -> Figure {
    let keep = |t: f64| {
        spec.window
            .is_none_or(|(a, b)| t >= a - 1e-12 && t <= b + 1e-12)
    };
    let cut = |r: &Response, s: Signal| -> (Vec<f64>, Vec<f64>) {
        r.time
            .iter()
            .zip(r.get(s))
            .filter(|(t, _)| keep(**t))
            .map(|(t, v)| (*t, *v))
            .unzip()
    };
    let panels = spec
        .signals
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
        title: spec.title.to_string(),
        panels,
        columns: 2,
        panel_size: spec.panel_size,
    }
}

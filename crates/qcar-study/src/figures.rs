//! The study's figures: like its Figures 4 to 7, one per vehicle and road with the
//! linear and the non-linear response, and a close-up of each case its method gets wrong.

use crate::report::RenderedFigure;
use crate::text::{case_name, titled};
use crate::StudyResults;
use qcar::model::ModelKind;
use qcar::{Response, Signal};
use qcar_present::figure::{Figure, FigureError};
use qcar_present::recipes::{self, TimeHistories};
use rayon::prelude::*;

/// The panels of the study's figures: body displacement, velocity and acceleration, and
/// wheel displacement.
pub const STUDY_PANELS: [Signal; 4] = [
    Signal::SprungDisplacement,
    Signal::SprungVelocity,
    Signal::SprungAcceleration,
    Signal::UnsprungDisplacement,
];

/// The study's four panels of `responses` (labelled), within `window` if given.
pub fn time_histories(
    title: &str,
    responses: &[(&str, &Response)],
    window: Option<(f64, f64)>,
) -> Figure {
    recipes::time_histories(
        &TimeHistories {
            title,
            signals: &STUDY_PANELS,
            window,
            panel_size: (560, 340),
        },
        responses,
    )
}

/// Every figure of the report, rendered once as SVG and PNG: one per vehicle and road,
/// then a close-up of each of the `flagged` cases around its worst peak.
pub(crate) fn render(
    r: &StudyResults,
    flagged: &[usize],
) -> Result<Vec<RenderedFigure>, FigureError> {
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

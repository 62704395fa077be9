//! What a study run returns: each case's responses and peaks, the accuracy of the
//! method under study, and the linear-versus-non-linear comparison tables.

use super::{Entry, ReportedRow, ReportedValues, Study, SOURCE, STUDY_SIGNALS};
use qcar::model::ModelKind;
use qcar::response::{Response, Signal};
use qcar::solver::SolverStats;
use serde::Serialize;

/// Which way a peak moved from the linear to the non-linear model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Direction {
    /// The non-linear peak is higher.
    Increase,
    /// The non-linear peak is lower.
    Reduction,
    /// The peaks are equal.
    NoChange,
}

impl Direction {
    /// `increase`, `reduction` or `no change`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Increase => "increase",
            Self::Reduction => "reduction",
            Self::NoChange => "no change",
        }
    }
}

/// A change between two peaks as the study states it: a magnitude in per cent of the
/// first, and a direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Change {
    /// `|to - from| / from * 100`; `None` when `from` is 0 and `to` is not.
    pub percent: Option<f64>,
    /// Which way.
    pub direction: Direction,
}

impl Change {
    /// The change from peak `from` to peak `to`.
    pub fn between(from: f64, to: f64) -> Self {
        let direction = if to > from {
            Direction::Increase
        } else if to < from {
            Direction::Reduction
        } else {
            Direction::NoChange
        };
        let percent = if from != 0.0 {
            Some((to - from).abs() / from.abs() * 100.0)
        } else if to == from {
            Some(0.0)
        } else {
            None
        };
        Self { percent, direction }
    }

    /// E.g. `50.0 % reduction`.
    pub fn describe(&self) -> String {
        match (self.percent, self.direction) {
            (_, Direction::NoChange) => "no change".into(),
            (Some(p), d) => format!("{p:.1} % {}", d.name()),
            (None, d) => format!("{} from 0", d.name()),
        }
    }
}

/// `|a - b| / |b|`: 0 when both are 0, infinite when only `b` is.
pub fn relative_difference(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs()
    }
}

/// One peak of one case by both methods.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PeakAccuracy {
    /// The signal.
    pub signal: Signal,
    /// Its unit.
    pub unit: &'static str,
    /// Peak |x| by the method under study.
    pub fixed: f64,
    /// When it occurs, s.
    pub fixed_time: f64,
    /// Peak |x| by the reference method.
    pub reference: f64,
    /// When it occurs, s.
    pub reference_time: f64,
    /// `|fixed - reference| / reference`.
    pub relative_difference: f64,
    /// The exact peak on the same grid, for linear cases over a sine or step road.
    pub exact: Option<f64>,
    /// Largest difference between the two time histories over the reference peak:
    /// `max_i |x_fixed(t_i) - x_ref(t_i)| / reference`. It also catches phase errors that
    /// leave the peak alone.
    pub history_difference: f64,
}

/// One case's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseResult {
    /// Vehicle name.
    pub vehicle: String,
    /// Road name.
    pub road: String,
    /// Linear or non-linear.
    pub model: ModelKind,
    /// Every signal by the method under study.
    #[serde(skip)]
    pub response: Response,
    /// Every signal by the reference method.
    #[serde(skip)]
    pub reference: Response,
    /// Work of the method under study.
    pub fixed_stats: SolverStats,
    /// Work of the reference method.
    pub reference_stats: SolverStats,
    /// Peaks of [`STUDY_SIGNALS`] by both methods.
    pub peaks: Vec<PeakAccuracy>,
}

impl CaseResult {
    /// Summarise a case's two responses (on the same output grid), with the exact peaks
    /// of [`STUDY_SIGNALS`] where known.
    pub fn new(
        vehicle: &str,
        road: &str,
        model: ModelKind,
        response: Response,
        reference: Response,
        exact: Option<[f64; 4]>,
    ) -> Self {
        let peaks = STUDY_SIGNALS
            .iter()
            .enumerate()
            .map(|(i, &s)| {
                let f = response.summary(s);
                let r = reference.summary(s);
                let gap = response
                    .get(s)
                    .iter()
                    .zip(reference.get(s))
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                PeakAccuracy {
                    signal: s,
                    unit: s.unit(),
                    fixed: f.peak,
                    fixed_time: f.peak_time,
                    reference: r.peak,
                    reference_time: r.peak_time,
                    relative_difference: relative_difference(f.peak, r.peak),
                    exact: exact.map(|e| e[i]),
                    history_difference: if gap == 0.0 { 0.0 } else { gap / r.peak.abs() },
                }
            })
            .collect();
        Self {
            vehicle: vehicle.to_string(),
            road: road.to_string(),
            model,
            fixed_stats: response.stats,
            reference_stats: reference.stats,
            response,
            reference,
            peaks,
        }
    }

    /// `vehicle-road-model`, e.g. `car-sine-linear`: unique within a study, usable as a
    /// file name.
    pub fn id(&self) -> String {
        format!("{}-{}-{}", self.vehicle, self.road, self.model.name())
    }

    /// The peak of one signal.
    pub fn peak(&self, s: Signal) -> Option<&PeakAccuracy> {
        self.peaks.iter().find(|p| p.signal == s)
    }

    /// The peak the method under study gets most wrong.
    pub fn worst(&self) -> Option<&PeakAccuracy> {
        self.peaks
            .iter()
            .max_by(|a, b| a.relative_difference.total_cmp(&b.relative_difference))
    }
}

/// One row of a comparison table: one quantity, linear against non-linear.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonRow {
    /// The quantity.
    pub signal: Signal,
    /// Its unit.
    pub unit: &'static str,
    /// Linear peak by the method under study.
    pub linear: f64,
    /// Non-linear peak by the method under study.
    pub nonlinear: f64,
    /// From linear to non-linear.
    pub change: Change,
    /// Linear peak by the reference method.
    pub reference_linear: f64,
    /// Non-linear peak by the reference method.
    pub reference_nonlinear: f64,
    /// What the study reports for this row, if anything.
    pub reported: Option<ReportedRow>,
    /// The change implied by the study's own two peaks, where it reports both.
    pub reported_change: Option<Change>,
}

/// The comparison table of one vehicle on one road, like the study's Tables 2 and 3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Vehicle.
    pub vehicle: Entry,
    /// Road.
    pub road: Entry,
    /// One row per quantity of [`STUDY_SIGNALS`].
    pub rows: Vec<ComparisonRow>,
}

impl Comparison {
    /// The row of one quantity.
    pub fn row(&self, s: Signal) -> Option<&ComparisonRow> {
        self.rows.iter().find(|r| r.signal == s)
    }
}

/// Everything a study run produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyResults {
    /// Title.
    pub name: Option<String>,
    /// The method under study, described.
    pub method: String,
    /// The reference method, described.
    pub reference_method: String,
    /// Where the reported values come from.
    pub source: &'static str,
    /// Vehicles, in file order.
    pub vehicles: Vec<Entry>,
    /// Roads, in file order.
    pub roads: Vec<Entry>,
    /// Every case, in the study's order.
    pub cases: Vec<CaseResult>,
    /// One table per vehicle and road, vehicle-major.
    pub comparisons: Vec<Comparison>,
}

impl StudyResults {
    /// Build the tables from the cases of `study`.
    pub(super) fn tabulate(
        study: &Study,
        cases: Vec<CaseResult>,
        reported: &ReportedValues,
    ) -> Self {
        let mut comparisons = Vec::new();
        for v in &study.vehicles {
            for r in &study.roads {
                let find = |k: ModelKind| {
                    cases
                        .iter()
                        .find(|c| c.vehicle == v.name && c.road == r.name && c.model == k)
                };
                let (Some(lin), Some(nl)) = (find(ModelKind::Linear), find(ModelKind::Nonlinear))
                else {
                    continue;
                };
                let rows = lin
                    .peaks
                    .iter()
                    .zip(&nl.peaks)
                    .map(|(l, n)| {
                        let rep = reported.find(&v.name, &r.name, l.signal).cloned();
                        let reported_change =
                            rep.as_ref().and_then(|x| match (x.linear, x.nonlinear) {
                                (Some(a), Some(b)) => Some(Change::between(a, b)),
                                _ => None,
                            });
                        ComparisonRow {
                            signal: l.signal,
                            unit: l.unit,
                            linear: l.fixed,
                            nonlinear: n.fixed,
                            change: Change::between(l.fixed, n.fixed),
                            reference_linear: l.reference,
                            reference_nonlinear: n.reference,
                            reported: rep,
                            reported_change,
                        }
                    })
                    .collect();
                comparisons.push(Comparison {
                    vehicle: v.clone(),
                    road: r.clone(),
                    rows,
                });
            }
        }
        Self {
            name: study.name.clone(),
            method: study.method.clone(),
            reference_method: study.reference_method.clone(),
            source: SOURCE,
            vehicles: study.vehicles.clone(),
            roads: study.roads.clone(),
            cases,
            comparisons,
        }
    }

    /// The table of one vehicle on one road.
    pub fn comparison(&self, vehicle: &str, road: &str) -> Option<&Comparison> {
        self.comparisons
            .iter()
            .find(|c| c.vehicle.name == vehicle && c.road.name == road)
    }

    /// One case.
    pub fn case(&self, vehicle: &str, road: &str, model: ModelKind) -> Option<&CaseResult> {
        self.cases
            .iter()
            .find(|c| c.vehicle == vehicle && c.road == road && c.model == model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changes_state_magnitude_and_direction() {
        let c = Change::between(0.2, 0.1);
        assert_eq!(c.direction, Direction::Reduction);
        assert!((c.percent.unwrap() - 50.0).abs() < 1e-12);
        assert_eq!(c.describe(), "50.0 % reduction");
        let c = Change::between(0.25, 0.29);
        assert_eq!(c.direction, Direction::Increase);
        assert!((c.percent.unwrap() - 16.0).abs() < 1e-9);
        assert_eq!(Change::between(1.0, 1.0).describe(), "no change");
        assert_eq!(Change::between(0.0, 1.0).percent, None);
    }

    #[test]
    fn relative_differences() {
        assert_eq!(relative_difference(0.0, 0.0), 0.0);
        assert!((relative_difference(1.01, 1.0) - 0.01).abs() < 1e-12);
        assert!(relative_difference(1.0, 0.0).is_infinite());
    }
}

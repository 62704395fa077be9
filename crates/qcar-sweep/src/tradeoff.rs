//! The data of a trade-off map: a sweep's rows read back from its file, two metrics of
//! each case, thinned to a number of points that can be drawn, and the Pareto front of
//! every case with its parameter values. Drawing it is left to the front end.

use crate::output::{read_rows, Cell, Format};
use crate::pareto::StreamingFront;
use crate::plan::Plan;
use qcar::error::{invalid, Error};
use qcar_batch::Metric;
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// A case on the Pareto front.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontCase {
    /// Its case number (its row in the file, from 0).
    pub case: usize,
    /// Its value of the map's x metric.
    pub x: f64,
    /// Its value of the map's y metric.
    pub y: f64,
    /// Its parameter values, in the design's column order, as the CSV writes them.
    pub values: Vec<String>,
}

/// What a trade-off map shows.
#[derive(Debug, Clone, PartialEq)]
pub struct TradeOff {
    /// The metric on the x axis.
    pub x: Metric,
    /// The metric on the y axis.
    pub y: Metric,
    /// Cases in the design.
    pub cases: usize,
    /// The x values of the points drawn: every case's, or of evenly spaced cases when
    /// there are more than the map's largest number of points.
    pub xs: Vec<f64>,
    /// Their y values.
    pub ys: Vec<f64>,
    /// The Pareto front of every case (both metrics lower is better), by increasing x:
    /// never thinned.
    pub front: Vec<FrontCase>,
}

/// Read `plan`'s rows back from `rows`, a file written in `format` (streaming: memory is
/// bounded by the front, whatever the number of cases), and gather the map of metric `y`
/// against metric `x`: at most about `max_points` points (every `n`th case), and the
/// Pareto front of all of them. Cases whose metrics are missing (diverged) or NaN are
/// left out.
pub fn trade_off(
    plan: &Plan,
    rows: &Path,
    format: Format,
    x: Metric,
    y: Metric,
    max_points: usize,
) -> Result<TradeOff, Error> {
    let params = plan.design.params().len();
    let col = |m: Metric| {
        plan.metrics
            .iter()
            .position(|k| *k == m)
            .map(|k| 1 + params + k)
            .ok_or_else(|| {
                invalid(
                    "metric",
                    m.name(),
                    format!(
                        "a metric the sweep reports: {}",
                        plan.metrics
                            .iter()
                            .map(|m| m.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
    };
    let (cx, cy) = (col(x)?, col(y)?);
    let cases = plan.design.len();
    let stride = cases.div_ceil(max_points.max(1)).max(1);
    let mut front = StreamingFront::new();
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    // The parameter values of the rows on the front so far, as text.
    let mut values: HashMap<usize, Vec<String>> = HashMap::new();
    let mut case = 0;
    read_rows(rows, format, |_, cells| {
        let i = case;
        case += 1;
        let (Some(a), Some(b)) = (
            cells.get(cx).and_then(Cell::number),
            cells.get(cy).and_then(Cell::number),
        ) else {
            return Ok(());
        };
        if i % stride == 0 {
            xs.push(a);
            ys.push(b);
        }
        front.push(a, b, i);
        let row = cells.iter().skip(1).take(params).map(|c| c.to_string());
        values.insert(i, row.collect());
        if values.len() > 4 * max_points {
            // Keep only rows still on the front: bounded memory.
            let keep: HashSet<usize> = front
                .clone()
                .into_sorted()
                .into_iter()
                .map(|p| p.2)
                .collect();
            values.retain(|k, _| keep.contains(k));
        }
        Ok(())
    })?;
    let front = front
        .into_sorted()
        .into_iter()
        .map(|(x, y, case)| FrontCase {
            case,
            x,
            y,
            // Every row on the final front was on the front since it was read, so its
            // values were kept.
            values: values.remove(&case).unwrap_or_default(),
        })
        .collect();
    Ok(TradeOff {
        x,
        y,
        cases,
        xs,
        ys,
        front,
    })
}

//! The peak values the reference study reports, shipped as data
//! (`crates/qcar/data/reported-values.csv`) and parsed when first needed.

use super::{Direction, STUDY_SIGNALS};
use qcar::error::Error;
use qcar::response::Signal;
use serde::Serialize;

/// The study's reported values as shipped with qcar.
pub const EMBEDDED_CSV: &str = include_str!("../data/reported-values.csv");

/// The publication the values come from.
pub const SOURCE: &str = "A. J. Santhosh, B. A. Abebe, N. Ashok et al., \"Study of light and \
heavy-duty vehicle suspension model performance under different road profiles\", AIP Conference \
Proceedings 2413, 020015 (2022), doi 10.1063/5.0079102";

/// [`SOURCE`] in short, for table headings.
pub const SOURCE_SHORT: &str = "Santhosh et al., AIP Conf. Proc. 2413, 020015 (2022)";

/// The header the data must carry, column by column.
pub const HEADER: [&str; 8] = [
    "vehicle",
    "road",
    "quantity",
    "unit",
    "linear",
    "nonlinear",
    "stated_change_percent",
    "stated_direction",
];

/// What the study reports for one quantity of one vehicle on one road. Any value may be
/// missing: for the bus the study gives only some percentage changes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportedRow {
    /// Vehicle name, e.g. `car`.
    pub vehicle: String,
    /// Road name, e.g. `sine`.
    pub road: String,
    /// The quantity, one of [`STUDY_SIGNALS`].
    pub signal: Signal,
    /// The study's linear peak, in the signal's unit.
    pub linear: Option<f64>,
    /// The study's non-linear peak, in the signal's unit.
    pub nonlinear: Option<f64>,
    /// The change the study states, per cent (a magnitude).
    pub stated_change_percent: Option<f64>,
    /// The direction the study attaches to that change.
    pub stated_direction: Option<Direction>,
}

/// A table of [`ReportedRow`]s.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ReportedValues {
    /// The rows, in file order.
    pub rows: Vec<ReportedRow>,
}

impl ReportedValues {
    /// The values shipped with qcar ([`EMBEDDED_CSV`]).
    pub fn embedded() -> Result<Self, Error> {
        Self::parse(EMBEDDED_CSV, "reported-values.csv")
    }

    /// Parse the CSV format of [`EMBEDDED_CSV`]: `#` comment lines and blank lines are
    /// skipped, the first other line is [`HEADER`], each further line one row. Any
    /// malformed row is an error naming its line.
    ///
    /// The format has no quoting (no cell holds a comma), so a split on commas is the
    /// whole parser; a CSV crate would add nothing here.
    pub fn parse(text: &str, origin: &str) -> Result<Self, Error> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let fail = |line: usize, message: String| Error::Parse {
            origin: format!("{origin}:{line}"),
            message,
        };
        let (hl, header) = lines
            .next()
            .ok_or_else(|| fail(1, "no header line".into()))?;
        let got: Vec<&str> = header.split(',').map(str::trim).collect();
        if got != HEADER {
            return Err(fail(
                hl,
                format!("header is {header:?}, expected {:?}", HEADER.join(",")),
            ));
        }
        let mut rows: Vec<ReportedRow> = Vec::new();
        for (ln, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != HEADER.len() {
                return Err(fail(
                    ln,
                    format!(
                        "{} cells, expected {} ({})",
                        cells.len(),
                        HEADER.len(),
                        HEADER.join(",")
                    ),
                ));
            }
            let row = parse_row(&cells).map_err(|m| fail(ln, m))?;
            if rows
                .iter()
                .any(|r| r.vehicle == row.vehicle && r.road == row.road && r.signal == row.signal)
            {
                return Err(fail(
                    ln,
                    format!(
                        "a second row for {} / {} / {}",
                        row.vehicle,
                        row.road,
                        row.signal.name()
                    ),
                ));
            }
            rows.push(row);
        }
        Ok(Self { rows })
    }

    /// The row for `vehicle`, `road` and `signal`, if the study reports one.
    pub fn find(&self, vehicle: &str, road: &str, signal: Signal) -> Option<&ReportedRow> {
        self.rows
            .iter()
            .find(|r| r.vehicle == vehicle && r.road == road && r.signal == signal)
    }
}

fn parse_row(c: &[&str]) -> Result<ReportedRow, String> {
    let name = |i: usize| -> Result<String, String> {
        if c[i].is_empty() {
            Err(format!("{} is empty", HEADER[i]))
        } else {
            Ok(c[i].to_string())
        }
    };
    let signal = Signal::from_name(c[2])
        .filter(|s| STUDY_SIGNALS.contains(s))
        .ok_or_else(|| {
            format!(
                "quantity {:?} is not one of {}",
                c[2],
                STUDY_SIGNALS.map(|s| s.name()).join(", ")
            )
        })?;
    if c[3] != signal.unit() {
        return Err(format!(
            "unit {:?} of {} should be {:?}",
            c[3],
            signal.name(),
            signal.unit()
        ));
    }
    let number = |i: usize| -> Result<Option<f64>, String> {
        if c[i].is_empty() {
            return Ok(None);
        }
        match c[i].parse::<f64>() {
            Ok(v) if v.is_finite() && v >= 0.0 => Ok(Some(v)),
            _ => Err(format!(
                "{} = {:?} is not a finite number >= 0 (or empty)",
                HEADER[i], c[i]
            )),
        }
    };
    let stated_direction = match c[7] {
        "" => None,
        "increase" => Some(Direction::Increase),
        "reduction" => Some(Direction::Reduction),
        other => {
            return Err(format!(
                "stated_direction = {other:?} is not increase, reduction or empty"
            ))
        }
    };
    Ok(ReportedRow {
        vehicle: name(0)?,
        road: name(1)?,
        signal,
        linear: number(4)?,
        nonlinear: number(5)?,
        stated_change_percent: number(6)?,
        stated_direction,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str =
        "vehicle,road,quantity,unit,linear,nonlinear,stated_change_percent,stated_direction\n";

    #[test]
    fn embedded_values_parse_with_every_row() {
        let v = ReportedValues::embedded().unwrap();
        assert_eq!(v.rows.len(), 12);
        let r = v.find("car", "sine", Signal::SprungAcceleration).unwrap();
        assert_eq!((r.linear, r.nonlinear), (Some(149.0), Some(50.0)));
        assert_eq!(r.stated_change_percent, Some(66.4));
        let b = v.find("bus", "step", Signal::UnsprungDisplacement).unwrap();
        assert_eq!((b.linear, b.nonlinear), (None, None));
        assert_eq!(b.stated_change_percent, Some(40.74));
        assert!(v.find("bus", "sine", Signal::SprungVelocity).is_none());
    }

    #[test]
    fn malformed_rows_are_errors_naming_the_line() {
        let cases = [
            (
                "car,sine,sprung_displacement,m,0.2,0.1,50\n",
                "7 cells, expected 8",
            ),
            ("car,sine,road,m,0.2,0.1,50,reduction\n", "quantity"),
            (
                "car,sine,sprung_displacement,m/s,0.2,0.1,50,reduction\n",
                "unit",
            ),
            (
                "car,sine,sprung_displacement,m,abc,0.1,50,reduction\n",
                "linear",
            ),
            (
                "car,sine,sprung_displacement,m,0.2,0.1,50,down\n",
                "stated_direction",
            ),
            (
                ",sine,sprung_displacement,m,0.2,0.1,50,reduction\n",
                "vehicle is empty",
            ),
        ];
        for (row, what) in cases {
            let text = format!("# comment\n{HEAD}{row}");
            let e = ReportedValues::parse(&text, "f.csv")
                .unwrap_err()
                .to_string();
            assert!(e.contains("f.csv:3") && e.contains(what), "{e}");
        }
        let e = ReportedValues::parse("a,b\n", "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("header"), "{e}");
        let dup = format!(
            "{HEAD}car,sine,sprung_displacement,m,1,,,\ncar,sine,sprung_displacement,m,2,,,\n"
        );
        let e = ReportedValues::parse(&dup, "f.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("f.csv:3") && e.contains("second row"), "{e}");
        assert!(ReportedValues::parse("", "f.csv").is_err());
    }
}

//! Figure recipes shared by every front end: the same data always drawn the same way.
//! Time histories of responses ([`time_histories`]), transmissibility curves ([`frf`]),
//! an ISO 8608 road's PSD check ([`psd_check`]), a road against time ([`road`]), a fitted
//! law ([`fit`]) and a strut's force laws ([`elements`]).

use crate::figure::{Figure, Panel, Series, Style};
use qcar::frf::{FrfPoint, TRANSMISSIBILITIES};
use qcar::road::iso8608::PsdCheck;
use qcar::road::RandomProfile;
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

/// Transmissibility curves, one log-log panel per quantity: sprung displacement, sprung
/// acceleration (with the weighted one when computed), suspension travel and dynamic
/// tyre force, each per metre of road. With `linear`, `points` are simulated (stepped
/// sine) and the linear curves are drawn dashed beside them.
pub fn frf(title: &str, points: &[FrfPoint], linear: Option<&[FrfPoint]>) -> Figure {
    let f: Vec<f64> = points.iter().map(|p| p.frequency).collect();
    let panel = |title: &str, y_label: &str, cols: &[usize]| {
        let mut series = Vec::new();
        for (i, &c) in cols.iter().enumerate() {
            let col = &TRANSMISSIBILITIES[c];
            if !col.is_in(points) {
                continue;
            }
            let label = if linear.is_some() {
                format!("{} (simulated)", col.name)
            } else {
                col.name.to_string()
            };
            let y = points.iter().map(|p| col.at(p)).collect();
            series.push(Series::line(label, f.clone(), y).colored(i));
            if let Some(l) = linear {
                series.push(
                    Series::line(
                        format!("{} (linear)", col.name),
                        l.iter().map(|p| p.frequency).collect(),
                        l.iter().map(|p| col.at(p)).collect(),
                    )
                    .styled(Style::Dashed)
                    .colored(i),
                );
            }
        }
        Panel {
            title: title.into(),
            x_label: "frequency [Hz]".into(),
            y_label: y_label.into(),
            series,
            log_x: true,
            log_y: true,
        }
    };
    Figure {
        title: title.into(),
        panels: vec![
            panel("sprung displacement / road", "|x1/r| [-]", &[0]),
            panel("sprung acceleration / road", "|a1/r| [(m/s^2)/m]", &[1, 2]),
            panel("suspension travel / road", "|(x1-x2)/r| [-]", &[3]),
            panel("dynamic tyre force / road", "|Ft/r| [N/m]", &[4]),
        ],
        columns: 2,
        ..Figure::default()
    }
}

/// An ISO 8608 profile's PSD check: the Welch estimate over the checked band against
/// the class line, with the expected scatter of the estimate dashed about it.
pub fn psd_check(title: &str, profile: &RandomProfile, check: &PsdCheck) -> Figure {
    let n: Vec<f64> = check.bands.iter().map(|b| b.n).collect();
    let line = |k: f64| n.iter().map(|&v| k * profile.psd(v)).collect::<Vec<f64>>();
    Figure {
        title: title.into(),
        panels: vec![Panel {
            title: "displacement PSD: Welch estimate against the class line".into(),
            x_label: "spatial frequency n [cycles/m]".into(),
            y_label: "Gd(n) [m^3]".into(),
            series: vec![
                Series::line(
                    "Welch estimate",
                    n.clone(),
                    check.bands.iter().map(|b| b.estimate).collect(),
                )
                .colored(0),
                Series::line("class line", n.clone(), line(1.0)).colored(6),
                Series::line(
                    format!("{} % scatter", 100.0 * check.coverage),
                    n.clone(),
                    line(check.interval.0),
                )
                .styled(Style::Dashed)
                .colored(1),
                Series::line("", n.clone(), line(check.interval.1))
                    .styled(Style::Dashed)
                    .colored(1),
            ],
            log_x: true,
            log_y: true,
        }],
        columns: 1,
        panel_size: (900, 600),
    }
}

/// A road against time: its elevation and its rate side by side, `road` holding
/// `(elevation, rate)` at each of `time` (as `qcar::road::Road::sample` gives them).
pub fn road(title: &str, time: &[f64], road: &[(f64, f64)]) -> Figure {
    let panel = |title: &str, y_label: &str, label: &str, y: Vec<f64>| Panel {
        title: title.into(),
        x_label: "time [s]".into(),
        y_label: y_label.into(),
        series: vec![Series::line(label, time.to_vec(), y)],
        ..Panel::default()
    };
    Figure {
        title: title.into(),
        panels: vec![
            panel(
                "elevation",
                "r [m]",
                "r",
                road.iter().map(|v| v.0).collect(),
            ),
            panel("rate", "r' [m/s]", "r'", road.iter().map(|v| v.1).collect()),
        ],
        columns: 2,
        ..Figure::default()
    }
}

/// A force law fitted to measured data: the data, the fitted polynomial (and smoothed
/// table, when there is one) against the abscissa, and the residuals beside.
pub fn fit(title: &str, f: &qcar::fit::Fit) -> Figure {
    let (what, unit) = f.element.abscissa();
    let x_label = format!("{what} [{unit}]");
    let lo = f.x.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = f.x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let grid: Vec<f64> = (0..=200)
        .map(|i| lo + (hi - lo) * i as f64 / 200.0)
        .collect();
    let curve: Vec<f64> = grid.iter().map(|&x| f.eval(x)).collect();
    let mut series = vec![
        Series::line("measured", f.x.clone(), f.force.clone())
            .styled(Style::Points)
            .colored(6),
        Series::line("polynomial fit", grid, curve).colored(0),
    ];
    let mut residuals = vec![Series::line(
        "polynomial",
        f.x.clone(),
        f.x.iter()
            .zip(&f.force)
            .map(|(&x, &y)| y - f.eval(x))
            .collect(),
    )
    .styled(Style::Points)
    .colored(0)];
    if let Some(t) = &f.table {
        series.push(
            Series::line("smoothed table", t.x.clone(), t.force.clone())
                .styled(Style::Dashed)
                .colored(1),
        );
        let at = |x: f64| {
            let j = t.x.partition_point(|&k| k <= x).clamp(1, t.x.len() - 1) - 1;
            let s = (x - t.x[j]) / (t.x[j + 1] - t.x[j]);
            t.force[j] + s * (t.force[j + 1] - t.force[j])
        };
        residuals.push(
            Series::line(
                "table",
                f.x.clone(),
                f.x.iter().zip(&f.force).map(|(&x, &y)| y - at(x)).collect(),
            )
            .styled(Style::Points)
            .colored(1),
        );
    }
    Figure {
        title: title.into(),
        panels: vec![
            Panel {
                title: format!("{} force: data and fit", f.element.name()),
                x_label: x_label.clone(),
                y_label: "force [N]".into(),
                series,
                ..Panel::default()
            },
            Panel {
                title: format!("residuals (r.m.s. {} N)", crate::table::num(f.residual_rms)),
                x_label,
                y_label: "measured - fitted [N]".into(),
                series: residuals,
                ..Panel::default()
            },
        ],
        columns: 2,
        panel_size: (640, 440),
    }
}

/// A strut's force laws: the spring with the stops against deflection from the static
/// position (extension positive), and the damper with the friction against relative
/// velocity (rebound positive), each also drawn alone (dashed) where something adds to
/// it. The deflection runs 4 cm past each stop's gap (±10 cm without one), the velocity
/// over ±1 m/s, the span of a damper dyno.
pub fn elements(title: &str, strut: &qcar::strut::Strut) -> Figure {
    let grid = |lo: f64, hi: f64| -> Vec<f64> {
        (0..=400)
            .map(|i| lo + (hi - lo) * i as f64 / 400.0)
            .collect()
    };
    let d = grid(
        strut.bump_stop().map_or(-0.1, |s| -(s.gap + 0.04)),
        strut.rebound_stop().map_or(0.1, |s| s.gap + 0.04),
    );
    let w = grid(-1.0, 1.0);
    let mut elastic = vec![Series::line(
        "spring and stops",
        d.clone(),
        d.iter()
            .map(|&d| strut.spring_force(d) + strut.stop_force(d, 0.0))
            .collect(),
    )
    .colored(0)];
    if strut.stops().next().is_some() {
        elastic.push(
            Series::line(
                "spring alone",
                d.clone(),
                d.iter().map(|&d| strut.spring_force(d)).collect(),
            )
            .styled(Style::Dashed)
            .colored(1),
        );
    }
    let mut damping = vec![Series::line(
        if strut.friction().is_some() {
            "damper and friction"
        } else {
            "damper"
        },
        w.clone(),
        w.iter().map(|&w| strut.damping_force(w)).collect(),
    )
    .colored(2)];
    if strut.friction().is_some() {
        damping.push(
            Series::line(
                "damper alone",
                w.clone(),
                w.iter().map(|&w| strut.damper().eval(w)).collect(),
            )
            .styled(Style::Dashed)
            .colored(3),
        );
    }
    Figure {
        title: title.into(),
        panels: vec![
            Panel {
                title: format!("spring: {}", short(&strut.spring().law.describe())),
                x_label: "deflection from the static position [m] (extension +)".into(),
                y_label: "force [N]".into(),
                series: elastic,
                ..Panel::default()
            },
            Panel {
                title: format!("damper: {}", short(&strut.damper().describe())),
                x_label: "relative velocity [m/s] (rebound +)".into(),
                y_label: "force [N]".into(),
                series: damping,
                ..Panel::default()
            },
        ],
        columns: 2,
        panel_size: (640, 440),
    }
}

/// A law's description up to its parenthesis: `table of 7 points`, `digressive`.
fn short(description: &str) -> &str {
    description.split(" (").next().unwrap_or(description)
}

//! Figures: panels of x-y series, rendered to SVG and PNG with an embedded font.
//!
//! Built on plotters. Text is measured and rasterised with DejaVu Sans compiled into the
//! binary, so rendering never looks up system fonts and works on a bare machine.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FigureError {
    /// Drawing or encoding failed (plotters' or the PNG encoder's message).
    #[error("rendering a figure: {0}")]
    Render(String),
    /// Writing the figure's file failed.
    #[error(transparent)]
    Write(#[from] qcar::Error),
}

type Result<T> = std::result::Result<T, FigureError>;

fn render_error(what: &str) -> impl Fn(&dyn std::fmt::Display) -> FigureError + '_ {
    move |e| FigureError::Render(format!("{what}: {e}"))
}

/// Font family name the figures use; registered from embedded bytes.
const FONT: &str = "sans-serif";

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Style {
    /// Solid line.
    #[default]
    Line,
    /// Dashed line.
    Dashed,
    /// Markers only (scatter plots).
    Points,
}

/// One labelled x-y series.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates, as many as `x`.
    pub y: Vec<f64>,
    /// Line or markers.
    pub style: Style,
    /// Palette index; `None` takes the series' position in its panel.
    pub color: Option<usize>,
}

impl Series {
    /// A solid line series.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            ..Self::default()
        }
    }

    /// The same series drawn in `style`.
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// The same series in palette colour `i`.
    pub fn colored(mut self, i: usize) -> Self {
        self.color = Some(i);
        self
    }
}

/// One chart: axes with labels (units in brackets by convention) and its series.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// X-axis label, e.g. `time [s]`.
    pub x_label: String,
    /// Y-axis label, e.g. `x1 [m]`.
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Logarithmic x axis (non-positive x values are skipped).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive y values are skipped).
    pub log_y: bool,
}

/// A figure: a title and panels laid out in a grid.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Title across the top (empty: none).
    pub title: String,
    /// Panels, filled row by row.
    pub panels: Vec<Panel>,
    /// Panels per row (at least 1).
    pub columns: usize,
    /// Size of one panel in pixels (width, height).
    pub panel_size: (u32, u32),
}

impl Default for Figure {
    fn default() -> Self {
        Self {
            title: String::new(),
            panels: Vec::new(),
            columns: 1,
            panel_size: (640, 400),
        }
    }
}

/// Colour-blind-safe palette (Okabe-Ito).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded DejaVu faces are valid TrueType; a failure here would only mean
        // text falls back to nothing, so it is ignored rather than aborting.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

impl Figure {
    /// Overall size in pixels.
    pub fn size(&self) -> (u32, u32) {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let title = if self.title.is_empty() { 0 } else { 40 };
        (
            self.panel_size.0 * cols as u32,
            self.panel_size.1 * rows as u32 + title,
        )
    }

    /// Render as an SVG document.
    pub fn to_svg(&self) -> Result<String> {
        register_font();
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, self.size()).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(|e| render_error("SVG")(&e))?;
        }
        Ok(s)
    }

    /// Render as PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        register_font();
        let (w, h) = self.size();
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(|e| render_error("PNG")(&e))?;
        }
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Best);
            let mut wr = enc
                .write_header()
                .map_err(|e| render_error("encoding PNG")(&e))?;
            wr.write_image_data(&buf)
                .map_err(|e| render_error("encoding PNG")(&e))?;
        }
        Ok(out)
    }

    /// Write as SVG, atomically.
    pub fn write_svg(&self, path: &Path) -> Result<()> {
        let svg = self.to_svg()?;
        qcar::io::write_text(path, &svg)?;
        Ok(())
    }

    /// Write as PNG, atomically.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let png = self.to_png()?;
        qcar::io::write_atomic(path, |w| std::io::Write::write_all(w, &png))?;
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| render_error("drawing")(&e);
        root.fill(&WHITE).map_err(err)?;
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            root.titled(&self.title, (FONT, 24).into_font().style(FontStyle::Bold))
                .map_err(err)?
        };
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let areas = body.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(panel, area)?;
        }
        Ok(())
    }
}

/// Data range of a panel's axis, padded, with log handling.
fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (-1.0, 1.0) };
    }
    if log {
        if hi <= lo {
            return (lo / 2.0, hi * 2.0);
        }
        return (lo, hi);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
        let d = hi.abs().max(1.0) * 0.05;
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A tick label: up to four significant digits, no trailing zeros, no "-0"; values
/// within a rounding error of zero, relative to the axis `span`, are zero.
fn tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.1e}").replace(".0e", "e");
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// The corner of the plot area where the legend covers the fewest data points.
fn legend_corner(p: &Panel) -> SeriesLabelPosition {
    let scale = |v: f64, log: bool| {
        if log {
            v.max(f64::MIN_POSITIVE).log10()
        } else {
            v
        }
    };
    let xs = p
        .series
        .iter()
        .flat_map(|s| s.x.iter().map(|&v| scale(v, p.log_x)));
    let ys = p
        .series
        .iter()
        .flat_map(|s| s.y.iter().map(|&v| scale(v, p.log_y)));
    let (x0, x1) = range(xs, false);
    let (y0, y1) = range(ys, false);
    let mut counts = [0usize; 4]; // upper right, upper left, lower right, lower left
    for s in &p.series {
        for (&x, &y) in s.x.iter().zip(&s.y) {
            let fx = (scale(x, p.log_x) - x0) / (x1 - x0);
            let fy = (scale(y, p.log_y) - y0) / (y1 - y0);
            let (right, left, up, down) = (fx > 0.6, fx < 0.4, fy > 0.7, fy < 0.3);
            counts[0] += usize::from(right && up);
            counts[1] += usize::from(left && up);
            counts[2] += usize::from(right && down);
            counts[3] += usize::from(left && down);
        }
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][best]
        .clone()
}

fn draw_panel<DB: DrawingBackend>(p: &Panel, area: &DrawingArea<DB, Shift>) -> Result<()> {
    let xs = p.series.iter().flat_map(|s| s.x.iter().copied());
    let ys = p.series.iter().flat_map(|s| s.y.iter().copied());
    let (x0, x1) = range(xs, p.log_x);
    let (y0, y1) = range(ys, p.log_y);
    let x_plain = if p.log_x { 0.0..1.0 } else { x0..x1 };
    let y_plain = if p.log_y { 0.0..1.0 } else { y0..y1 };
    let spans = (x1.abs().max(x0.abs()), y1.abs().max(y0.abs()));
    match (p.log_x, p.log_y) {
        (false, false) => draw_in(p, area, x_plain, y_plain, spans),
        (true, false) => draw_in(p, area, (x0..x1).log_scale(), y_plain, spans),
        (false, true) => draw_in(p, area, x_plain, (y0..y1).log_scale(), spans),
        (true, true) => draw_in(p, area, (x0..x1).log_scale(), (y0..y1).log_scale(), spans),
    }
}

fn draw_in<DB, X, Y>(
    p: &Panel,
    area: &DrawingArea<DB, Shift>,
    x: X,
    y: Y,
    spans: (f64, f64),
) -> Result<()>
where
    DB: DrawingBackend,
    X: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    X::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
    Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| render_error("drawing")(&e);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .x_label_formatter(&|v| tick(*v, spans.0))
        .y_label_formatter(&|v| tick(*v, spans.1))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    let mut labelled = false;
    for (i, s) in p.series.iter().enumerate() {
        let color = PALETTE[s.color.unwrap_or(i) % PALETTE.len()];
        let pts =
            s.x.iter()
                .zip(&s.y)
                .map(|(&a, &b)| (a, b))
                .filter(|&(a, b)| {
                    a.is_finite() && b.is_finite() && (!p.log_x || a > 0.0) && (!p.log_y || b > 0.0)
                });
        let style = color.stroke_width(2);
        let anno = match s.style {
            Style::Line => chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(err)?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                .map_err(err)?,
            Style::Points => chart
                .draw_series(pts.map(|c| Circle::new(c, 3, color.filled())))
                .map_err(err)?,
        };
        if !s.label.is_empty() {
            labelled = true;
            let dashed = s.style == Style::Dashed;
            anno.label(&s.label).legend(move |(x, y)| {
                if dashed {
                    PathElement::new(vec![(x, y), (x + 8, y)], color.stroke_width(2))
                } else {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                }
            });
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(legend_corner(p))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font((FONT, 13))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure(log: bool) -> Figure {
        let x: Vec<f64> = (1..200).map(|i| i as f64 * 0.05).collect();
        let y: Vec<f64> = x.iter().map(|v| v.sin() + 1.5).collect();
        Figure {
            title: "test".into(),
            panels: vec![
                Panel {
                    title: "sine".into(),
                    x_label: "time [s]".into(),
                    y_label: "r [m]".into(),
                    series: vec![
                        Series::line("a", x.clone(), y.clone()),
                        Series::line("b", x.clone(), y.iter().map(|v| v * 0.5).collect())
                            .styled(Style::Dashed),
                    ],
                    log_x: log,
                    log_y: log,
                },
                Panel {
                    title: "points".into(),
                    series: vec![Series::line("p", x, y).styled(Style::Points)],
                    ..Panel::default()
                },
            ],
            columns: 2,
            panel_size: (400, 300),
        }
    }

    #[test]
    fn renders_svg_and_png_without_system_fonts() {
        for log in [false, true] {
            let f = figure(log);
            let svg = f.to_svg().unwrap();
            assert!(svg.starts_with("<svg") && svg.contains("time [s]"));
            let png = f.to_png().unwrap();
            let dec = png::Decoder::new(std::io::Cursor::new(png));
            let reader = dec.read_info().unwrap();
            assert_eq!((reader.info().width, reader.info().height), f.size());
        }
    }

    #[test]
    fn tick_labels_are_clean() {
        assert_eq!(tick(-0.0, 1.0), "0");
        assert_eq!(tick(-1e-17, 1.0), "0");
        assert_eq!(tick(-1e-17, 1e-15), "-1e-17");
        assert_eq!(tick(2.5e-4, 1e-3), "2.5e-4");
        assert_eq!(tick(0.25, 1.0), "0.25");
        assert_eq!(tick(-10.0, 10.0), "-10");
        assert_eq!(tick(5000.0, 1e4), "5000");
        assert_eq!(tick(1.5e6, 1e6), "1.5e6");
    }

    #[test]
    fn legend_avoids_the_data() {
        // A decaying curve fills the upper left: the legend goes elsewhere.
        let x: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| (-v / 10.0).exp()).collect();
        let p = Panel {
            series: vec![Series::line("decay", x, y)],
            ..Panel::default()
        };
        assert!(!matches!(legend_corner(&p), SeriesLabelPosition::UpperLeft));
    }

    #[test]
    fn empty_and_degenerate_panels_render() {
        let f = Figure {
            panels: vec![
                Panel::default(),
                Panel {
                    series: vec![Series::line("flat", vec![0.0, 1.0], vec![2.0, 2.0])],
                    ..Panel::default()
                },
            ],
            ..Figure::default()
        };
        assert!(f.to_svg().is_ok());
        assert!(f.to_png().is_ok());
    }
}

//! Charts as inline SVG, drawn by plotters' SVG backend from the typed result data (not from
//! the report's Vega-Lite specs): line charts with optional log axes, gaps where a value is
//! missing, markers for points that must not be joined into a curve, shaded x-ranges
//! (excitation bands) and vertical markers (natural frequencies); and stacked bars.
//!
//! Log axes are drawn as linear axes of `log10` of the data with labels `10^v`: one code
//! path for every chart, and non-positive values simply leave a gap.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::fmt::sig;

/// Six colours, one per DOF in DOF order (surge … yaw), reused for the n-th series.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    Solid,
    Dashed,
    /// Separate crosses, never joined (e.g. points that are not period-1 steady states).
    Crosses,
    /// Separate circles.
    Dots,
}

/// One series; `None` breaks the line.
#[derive(Debug, Clone)]
pub struct Line {
    pub name: String,
    pub colour: RGBColor,
    pub stroke: Stroke,
    pub points: Vec<Option<(f64, f64)>>,
}

#[derive(Debug, Clone)]
pub struct Axis {
    pub label: String,
    pub log: bool,
}

impl Axis {
    pub fn lin(label: &str) -> Axis {
        Axis {
            label: label.into(),
            log: false,
        }
    }
    pub fn log(label: &str) -> Axis {
        Axis {
            label: label.into(),
            log: true,
        }
    }
    fn map(&self, v: f64) -> Option<f64> {
        if !v.is_finite() {
            None
        } else if self.log {
            (v > 0.0).then(|| v.log10())
        } else {
            Some(v)
        }
    }
    fn label_of(&self, v: f64) -> String {
        if self.log {
            sig(10f64.powf(v), 2)
        } else {
            sig(v, 3)
        }
    }
}

/// A line chart.
#[derive(Debug, Clone)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub lines: Vec<Line>,
    /// Vertical markers `(x, label)` (e.g. natural frequencies).
    pub vlines: Vec<(f64, String)>,
    /// Shaded x-ranges `(lo, hi)` (e.g. excitation bands).
    pub bands: Vec<(f64, f64)>,
}

impl Chart {
    pub fn new(title: &str, x: Axis, y: Axis) -> Chart {
        Chart {
            title: title.into(),
            x,
            y,
            lines: Vec::new(),
            vlines: Vec::new(),
            bands: Vec::new(),
        }
    }
}

pub const WIDTH_PX: u32 = 720;
pub const HEIGHT_PX: u32 = 360;

/// The SVG of a chart, or a note saying why it could not be drawn (never a panic: a
/// report is still readable without one plot).
pub fn line_chart(c: &Chart) -> String {
    let mut buf = String::new();
    match draw_lines(c, &mut buf) {
        Ok(true) => inline(buf),
        Ok(false) => format!(
            r#"<p class="no-plot">{}: no values to draw.</p>"#,
            crate::fmt::esc(&c.title)
        ),
        Err(e) => format!(
            r#"<p class="no-plot">{}: the plot could not be drawn ({}).</p>"#,
            crate::fmt::esc(&c.title),
            crate::fmt::esc(&e)
        ),
    }
}

/// The data range of the finite (mapped) values, padded 4 %; a single value gets ±1 (or
/// ±10 % of itself) so the axis has a width.
fn range(vals: impl Iterator<Item = f64>, pad: bool) -> Option<(f64, f64)> {
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return None;
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return Some((lo - d, hi + d));
    }
    let p = if pad { 0.04 * (hi - lo) } else { 0.0 };
    Some((lo - p, hi + p))
}

/// The legend entry of a series, drawn as the series is (line, cross or dot). A macro, not
/// a function: the annotation borrows the chart, and its lifetimes are plotters' own.
macro_rules! legend {
    ($anno:expr, $line:expr $(,)?) => {{
        let (col, stroke) = ($line.colour, $line.stroke);
        $anno
            .label($line.name.as_str())
            .legend(move |(x, y)| match stroke {
                Stroke::Crosses => Cross::new((x + 10, y), 4, col.stroke_width(1)).into_dyn(),
                Stroke::Dots => Circle::new((x + 10, y), 3, col.filled()).into_dyn(),
                _ => PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)).into_dyn(),
            });
    }};
}

/// The plotters chart every line chart draws on: both axes `f64` (log axes already mapped).
type Plot<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the chart into `buf`; `Ok(false)` when no value can be drawn (nothing written).
fn draw_lines(c: &Chart, buf: &mut String) -> Result<bool, String> {
    let mapped = mapped_points(c);
    let Some((xr, yr)) = ranges(c, &mapped) else {
        return Ok(false);
    };
    {
        let root = SVGBackend::with_string(buf, (WIDTH_PX, HEIGHT_PX)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = frame(&root, c, xr, yr)?;
        draw_bands(&mut chart, c, xr, yr)?;
        draw_vlines(&mut chart, c, yr)?;
        for (l, pts) in c.lines.iter().zip(&mapped) {
            draw_line(&mut chart, l, pts)?;
        }
        if c.lines.iter().any(|l| !l.name.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(true)
}

/// Every series' points through the axes' mapping (`log10` on a log axis; `None` where a
/// value cannot be drawn).
fn mapped_points(c: &Chart) -> Vec<Vec<Option<(f64, f64)>>> {
    c.lines
        .iter()
        .map(|l| {
            l.points
                .iter()
                .map(|p| p.and_then(|(x, y)| Some((c.x.map(x)?, c.y.map(y)?))))
                .collect()
        })
        .collect()
}

/// The x range (the points and the vertical markers, unpadded) and the y range (padded);
/// none when either has no finite value.
fn ranges(c: &Chart, mapped: &[Vec<Option<(f64, f64)>>]) -> Option<((f64, f64), (f64, f64))> {
    let all = || mapped.iter().flatten().flatten();
    let xr = range(
        all()
            .map(|p| p.0)
            .chain(c.vlines.iter().filter_map(|v| c.x.map(v.0))),
        false,
    )?;
    let yr = range(all().map(|p| p.1), true)?;
    Some((xr, yr))
}

/// The chart area on `root`: title, margins, and the mesh with the axes' labels.
fn frame<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    c: &Chart,
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<Plot<'a, 'b>, String> {
    let mut chart = ChartBuilder::on(root)
        .caption(&c.title, ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(62)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| e.to_string())?;
    let xf = |v: &f64| c.x.label_of(*v);
    let yf = |v: &f64| c.y.label_of(*v);
    chart
        .configure_mesh()
        .x_desc(c.x.label.as_str())
        .y_desc(c.y.label.as_str())
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_labels(8)
        .y_labels(8)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(chart)
}

/// The shaded x-ranges, clipped to the x range (a band outside it is not drawn).
fn draw_bands(chart: &mut Plot, c: &Chart, xr: (f64, f64), yr: (f64, f64)) -> Result<(), String> {
    for &(lo, hi) in &c.bands {
        if let (Some(a), Some(b)) = (c.x.map(lo), c.x.map(hi)) {
            let (a, b) = (a.max(xr.0), b.min(xr.1));
            if a < b {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(a, yr.0), (b, yr.1)],
                        RGBColor(255, 200, 120).mix(0.35).filled(),
                    )))
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    Ok(())
}

/// The vertical markers, dashed over the whole y range.
fn draw_vlines(chart: &mut Plot, c: &Chart, yr: (f64, f64)) -> Result<(), String> {
    for (x, _) in &c.vlines {
        if let Some(x) = c.x.map(*x) {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x, yr.0), (x, yr.1)],
                    5,
                    4,
                    RGBColor(90, 90, 90).stroke_width(1),
                ))
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// One series as its stroke says, with its legend entry.
fn draw_line<'a, 'b: 'a>(
    chart: &mut Plot<'a, 'b>,
    l: &Line,
    pts: &[Option<(f64, f64)>],
) -> Result<(), String> {
    let col = l.colour;
    match l.stroke {
        Stroke::Solid | Stroke::Dashed => {
            // One polyline per run of present values: a gap is never bridged. The
            // first run carries the legend entry.
            let runs = pts.split(|p| p.is_none()).filter(|r| !r.is_empty());
            for (i, run) in runs.enumerate() {
                let run = run.iter().flatten().copied();
                let a = if l.stroke == Stroke::Solid {
                    chart.draw_series(LineSeries::new(run, col.stroke_width(2)))
                } else {
                    chart.draw_series(DashedLineSeries::new(run, 6, 4, col.stroke_width(2)))
                }
                .map_err(|e| e.to_string())?;
                if i == 0 {
                    legend!(a, l);
                }
            }
        }
        Stroke::Crosses => legend!(
            chart
                .draw_series(
                    pts.iter()
                        .flatten()
                        .map(|&p| Cross::new(p, 4, col.stroke_width(1))),
                )
                .map_err(|e| e.to_string())?,
            l,
        ),
        Stroke::Dots => legend!(
            chart
                .draw_series(
                    pts.iter()
                        .flatten()
                        .map(|&p| Circle::new(p, 3, col.filled())),
                )
                .map_err(|e| e.to_string())?,
            l,
        ),
    }
    Ok(())
}

/// Stacked bars: one bar per category, one segment per entry of `stacks` (in order, e.g.
/// the six DOFs), each segment `values[category][stack]`.
pub fn stacked_bars(
    title: &str,
    categories: &[String],
    stacks: &[&str],
    values: &[Vec<f64>],
    y_label: &str,
) -> String {
    let mut buf = String::new();
    let r = (|| -> Result<(), String> {
        let n = categories.len().max(1);
        let ymax = values
            .iter()
            .map(|v| v.iter().filter(|x| x.is_finite()).sum::<f64>())
            .fold(0.0, f64::max)
            .max(1e-12);
        let root = SVGBackend::with_string(&mut buf, (WIDTH_PX, HEIGHT_PX)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(38)
            .y_label_area_size(52)
            .build_cartesian_2d(0.0..n as f64, 0.0..ymax * 1.05)
            .map_err(|e| e.to_string())?;
        let xf = |v: &f64| {
            let i = v.floor() as usize;
            if (v - v.floor() - 0.5).abs() < 1e-6 && i < categories.len() {
                categories[i].clone()
            } else {
                String::new()
            }
        };
        let yf = |v: &f64| sig(*v, 3);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("")
            .y_desc(y_label)
            .x_labels(n * 2 + 1)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .draw()
            .map_err(|e| e.to_string())?;
        for (s, name) in stacks.iter().enumerate() {
            let col = colour(s);
            let rects = values.iter().enumerate().map(|(i, v)| {
                let below: f64 = v[..s].iter().filter(|x| x.is_finite()).sum();
                let h = if v[s].is_finite() { v[s] } else { 0.0 };
                Rectangle::new(
                    [(i as f64 + 0.15, below), (i as f64 + 0.85, below + h)],
                    col.filled(),
                )
            });
            chart
                .draw_series(rects)
                .map_err(|e| e.to_string())?
                .label(*name)
                .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 12, y + 4)], col.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
        Ok(())
    })();
    match r {
        Ok(()) => inline(buf),
        Err(e) => format!(
            r#"<p class="no-plot">{}: the plot could not be drawn ({}).</p>"#,
            crate::fmt::esc(title),
            crate::fmt::esc(&e)
        ),
    }
}

/// plotters' document as an inline element of an HTML page: without the XML namespace
/// attribute (HTML puts `<svg>` in it; the report then names no URL at all) and scaled to
/// the page width by the stylesheet.
fn inline(svg: String) -> String {
    let s = svg.replacen(r#" xmlns="http://www.w3.org/2000/svg""#, "", 1);
    let s = match s.find("<svg") {
        Some(i) => s[i..].to_string(),
        None => s,
    };
    s.replacen("<svg", r#"<svg class="plot" role="img""#, 1)
}

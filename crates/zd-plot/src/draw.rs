//! Drawing a [`Figure`] with plotters, on its SVG or bitmap backend: the
//! same layout for both, text in DejaVu Sans (bundled, so a machine
//! without fonts draws the same picture).

use std::path::Path;
use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::axis::{robust_floor, Axis};
use crate::{Figure, Panel, PlotError, Scale};

/// One panel's cell (px).
const CELL: (u32, u32) = (780, 500);
/// The figure title's strip (px).
const TITLE_H: u32 = 46;
/// The legend's strip beside a panel (px).
const LEGEND_W: u32 = 190;
/// Axis label areas and the margin of a chart (px).
const Y_AREA: u32 = 78;
const X_AREA: u32 = 48;
const MARGIN: u32 = 14;
const CAPTION_H: u32 = 28;

const FONT: &str = "sans-serif";

/// Registers the bundled font once.
fn fonts() -> Result<(), PlotError> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        for (style, bytes) in [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
        ] {
            if plotters::style::register_font(FONT, style, bytes).is_err() {
                result = Err(PlotError("the bundled font could not be read".into()));
            }
        }
    });
    result
}

fn size(figure: &Figure) -> (u32, u32) {
    let columns = figure.columns.max(1);
    let rows = figure.panels.len().div_ceil(columns).max(1);
    let title = if figure.title.is_empty() { 0 } else { TITLE_H };
    (
        CELL.0 * columns.min(figure.panels.len().max(1)) as u32,
        CELL.1 * rows as u32 + title,
    )
}

fn err(e: impl std::fmt::Display) -> PlotError {
    PlotError(format!("drawing the plot: {e}"))
}

pub(crate) fn svg(figure: &Figure) -> Result<String, PlotError> {
    fonts()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size(figure)).into_drawing_area();
        draw_figure(&root, figure)?;
        root.present().map_err(err)?;
    }
    Ok(out)
}

pub(crate) fn png(figure: &Figure, path: &Path) -> Result<(), PlotError> {
    fonts()?;
    let root = BitMapBackend::new(path, size(figure)).into_drawing_area();
    draw_figure(&root, figure)?;
    root.present()
        .map_err(|e| PlotError(format!("{}: {e}", path.display())))
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(err)?;
    let body = if figure.title.is_empty() {
        root.clone()
    } else {
        root.titled(&figure.title, (FONT, 20).into_font().style(FontStyle::Bold))
            .map_err(err)?
    };
    let columns = figure.columns.max(1).min(figure.panels.len().max(1));
    let rows = figure.panels.len().div_ceil(columns).max(1);
    let cells = body.split_evenly((rows, columns));
    for (panel, cell) in figure.panels.iter().zip(&cells) {
        draw_panel(cell, panel)?;
    }
    Ok(())
}

/// `#rrggbb` as a colour (grey if malformed).
fn color(hex: &str) -> RGBColor {
    let h = hex.trim_start_matches('#');
    let byte = |i: usize| u8::from_str_radix(h.get(i..i + 2).unwrap_or("80"), 16).unwrap_or(128);
    RGBColor(byte(0), byte(2), byte(4))
}

/// What a panel draws, in drawn coordinates.
struct Mapped {
    series: Vec<Vec<(f64, f64)>>,
    marks: Vec<Vec<(f64, f64)>>,
    levels: Vec<f64>,
    /// Points below a log axis's robust floor, drawn on the axis.
    clipped: Vec<(f64, f64)>,
    x: Axis,
    y: Axis,
}

fn map_points(points: &[[f64; 2]], p: &Panel) -> Vec<(f64, f64)> {
    points
        .iter()
        .filter_map(|q| Some((p.x_scale.map(q[0])?, p.y_scale.map(q[1])?)))
        .collect()
}

impl Mapped {
    fn new(p: &Panel, plot_px: (f64, f64)) -> Self {
        let mut series: Vec<Vec<(f64, f64)>> =
            p.series.iter().map(|s| map_points(&s.points, p)).collect();
        let mut marks: Vec<Vec<(f64, f64)>> =
            p.marks.iter().map(|m| map_points(&m.points, p)).collect();
        let levels: Vec<f64> = p
            .levels
            .iter()
            .filter_map(|l| p.y_scale.map(l.value))
            .collect();
        let all = || series.iter().chain(&marks).flatten();
        // The horizontal extent of every point, also where its value cannot
        // be drawn (a zero error at t = 0 still starts the time axis at 0).
        let xs: Vec<f64> = p
            .series
            .iter()
            .flat_map(|s| &s.points)
            .chain(p.marks.iter().flat_map(|m| &m.points))
            .filter_map(|q| p.x_scale.map(q[0]))
            .collect();
        let mut ys: Vec<f64> = all().map(|q| q.1).collect();
        let mut clipped = Vec::new();
        if p.y_scale == Scale::Log {
            if let Some(floor) = robust_floor(&ys) {
                ys.retain(|&y| y >= floor);
                for q in series.iter_mut().chain(&mut marks).flatten() {
                    if q.1 < floor {
                        clipped.push((q.0, floor));
                        q.1 = floor;
                    }
                }
            }
        }
        ys.extend(&levels);
        let pad = if p.equal_aspect { 0.05 } else { 0.0 };
        let mut x = Axis::fit(&xs, p.x_scale, pad);
        let mut y = Axis::fit(&ys, p.y_scale, 0.05);
        if p.equal_aspect {
            (x, y) = equal_scales(x, y, plot_px);
        }
        // Every point inside the panel: a value beyond the axes (a clipped
        // outlier, an error of 0 on a log axis) is drawn at its edge.
        for q in series
            .iter_mut()
            .chain(&mut marks)
            .flatten()
            .chain(&mut clipped)
        {
            *q = (q.0.clamp(x.lo, x.hi), q.1.clamp(y.lo, y.hi));
        }
        for pts in series.iter_mut().chain(&mut marks) {
            *pts = per_column(std::mem::take(pts), x, plot_px.0);
            // A segment of length 0 (two points clamped to the same edge)
            // gives a thick line no direction, which the bitmap backend
            // draws as a stripe across the figure.
            pts.dedup();
        }
        Self {
            series,
            marks,
            levels,
            clipped,
            x,
            y,
        }
    }
}

/// A series whose abscissae only grow (a time series), reduced to the
/// first, smallest, largest and last point of each pixel column, in order:
/// what a picture `width` pixels wide can show, whatever the run's length.
/// Any other series (a path in the plane) is kept whole.
fn per_column(points: Vec<(f64, f64)>, x: Axis, width: f64) -> Vec<(f64, f64)> {
    let columns = width.max(1.0);
    if points.len() <= 4 * columns as usize || points.windows(2).any(|w| w[1].0 < w[0].0) {
        return points;
    }
    let column = |q: &(f64, f64)| ((q.0 - x.lo) / (x.hi - x.lo) * columns).floor() as i64;
    let mut out = Vec::with_capacity(4 * columns as usize + 4);
    let mut start = 0;
    while start < points.len() {
        let c = column(&points[start]);
        let end = points[start..]
            .iter()
            .position(|q| column(q) != c)
            .map_or(points.len(), |i| start + i);
        let group = &points[start..end];
        let lo = group
            .iter()
            .copied()
            .fold(group[0], |a, q| if q.1 < a.1 { q } else { a });
        let hi = group
            .iter()
            .copied()
            .fold(group[0], |a, q| if q.1 > a.1 { q } else { a });
        let (first, last) = (group[0], group[group.len() - 1]);
        let mut keep = [first, lo, hi, last];
        keep[1..3].sort_by(|a, b| a.0.total_cmp(&b.0));
        for q in keep {
            if out.last() != Some(&q) {
                out.push(q);
            }
        }
        start = end;
    }
    out
}

/// Both axes at the larger of their scales, centred (metres per pixel).
fn equal_scales(x: Axis, y: Axis, (w, h): (f64, f64)) -> (Axis, Axis) {
    let k = ((x.hi - x.lo) / w).max((y.hi - y.lo) / h);
    let (cx, cy) = (0.5 * (x.lo + x.hi), 0.5 * (y.lo + y.hi));
    (
        Axis::with_range(cx - 0.5 * k * w, cx + 0.5 * k * w, x.scale),
        Axis::with_range(cy - 0.5 * k * h, cy + 0.5 * k * h, y.scale),
    )
}

/// A panel's chart on plotters' Cartesian axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One panel: its chart with the mesh, then its levels, series, marks and
/// clipped points, and its legend beside it.
fn draw_panel<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> Result<(), PlotError> {
    let (w, h) = cell.dim_in_pixel();
    let (plot, legend) = cell.split_horizontally(w.saturating_sub(LEGEND_W));
    let plot_px = (
        f64::from(w.saturating_sub(LEGEND_W + Y_AREA + 2 * MARGIN).max(10)),
        f64::from(h.saturating_sub(X_AREA + CAPTION_H + 2 * MARGIN).max(10)),
    );
    let m = Mapped::new(p, plot_px);
    let mut chart = ChartBuilder::on(&plot)
        .caption(&p.title, (FONT, 15))
        .margin(MARGIN)
        .x_label_area_size(X_AREA)
        .y_label_area_size(Y_AREA)
        .build_cartesian_2d(m.x.lo..m.x.hi, m.y.lo..m.y.hi)
        .map_err(err)?;
    draw_mesh(&mut chart, p, &m)?;
    for (level, &y) in p.levels.iter().zip(&m.levels) {
        let style = color(level.color).stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(
                [(m.x.lo, y), (m.x.hi, y)],
                8,
                5,
                style,
            ))
            .map_err(err)?;
    }
    for (s, pts) in p.series.iter().zip(&m.series) {
        draw_one_series(&mut chart, s, pts)?;
    }
    for (mk, pts) in p.marks.iter().zip(&m.marks) {
        let c = color(mk.color);
        chart
            .draw_series(pts.iter().map(|&q| TriangleMarker::new(q, 4, c.filled())))
            .map_err(err)?;
    }
    if !m.clipped.is_empty() {
        chart
            .draw_series(
                m.clipped
                    .iter()
                    .map(|&q| Cross::new(q, 4, RGBColor(90, 90, 90).stroke_width(1))),
            )
            .map_err(err)?;
    }
    draw_legend(&legend, p, m.clipped.len())
}

/// The grid, the tick labels and the axis titles.
fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    p: &Panel,
    m: &Mapped,
) -> Result<(), PlotError> {
    let (xa, ya) = (m.x, m.y);
    chart
        .configure_mesh()
        .x_labels(xa.label_count())
        .y_labels(ya.label_count())
        .x_label_formatter(&|v| xa.label(*v))
        .y_label_formatter(&|v| ya.label(*v))
        .x_desc(axis_desc(&p.x_label, p.x_scale))
        .y_desc(axis_desc(&p.y_label, p.y_scale))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .bold_line_style(RGBColor(205, 205, 205))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(err)
}

/// One series as a line (solid or dashed), with its dots if it has them.
fn draw_one_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    s: &crate::Series,
    pts: &[(f64, f64)],
) -> Result<(), PlotError> {
    // A long time series spikes up and down within a pixel; a thick
    // line's mitred joins there reach across the figure in a bitmap,
    // so it is drawn one pixel wide.
    let spiky = pts.len() > 64 && pts.windows(2).all(|w| w[1].0 >= w[0].0);
    let width = if spiky {
        1
    } else {
        s.width.round().max(1.0) as u32
    };
    let style = color(s.color).stroke_width(width);
    if s.dash.is_empty() {
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), style))
            .map_err(err)?;
    } else {
        chart
            .draw_series(DashedLineSeries::new(pts.iter().copied(), 7, 5, style))
            .map_err(err)?;
    }
    if s.dots {
        chart
            .draw_series(
                pts.iter()
                    .map(|&q| Circle::new(q, 2, color(s.color).filled())),
            )
            .map_err(err)?;
    }
    Ok(())
}

/// The axis title, saying when it is logarithmic.
fn axis_desc(label: &str, scale: Scale) -> String {
    match scale {
        Scale::Linear => label.to_string(),
        Scale::Log => format!("{label} (log scale)"),
    }
}

/// The legend in its strip beside the plot: a sample of each labelled
/// series, level and mark.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    clipped: usize,
) -> Result<(), PlotError> {
    let text = (FONT, 13).into_font();
    let mut y = i32::try_from(MARGIN + CAPTION_H + 8).unwrap_or(50);
    let mut entry = |label: &str, sample: Sample| -> Result<(), PlotError> {
        let (x0, x1) = (6, 34);
        match sample {
            Sample::Line(c, dashed, width) => {
                let style = c.stroke_width(width);
                if dashed {
                    area.draw(&PathElement::new(vec![(x0, y), (x0 + 10, y)], style))
                        .map_err(err)?;
                    area.draw(&PathElement::new(vec![(x0 + 17, y), (x1, y)], style))
                        .map_err(err)?;
                } else {
                    area.draw(&PathElement::new(vec![(x0, y), (x1, y)], style))
                        .map_err(err)?;
                }
            }
            Sample::Mark(c) => {
                area.draw(&TriangleMarker::new((20, y), 4, c.filled()))
                    .map_err(err)?;
            }
            Sample::Cross => {
                area.draw(&Cross::new(
                    (20, y),
                    4,
                    RGBColor(90, 90, 90).stroke_width(1),
                ))
                .map_err(err)?;
            }
        }
        area.draw(&Text::new(label.to_string(), (x1 + 8, y - 7), text.clone()))
            .map_err(err)?;
        y += 22;
        Ok(())
    };
    for s in p.series.iter().filter(|s| !s.label.is_empty()) {
        let width = s.width.round().max(1.0) as u32;
        entry(
            &s.label,
            Sample::Line(color(s.color), !s.dash.is_empty(), width),
        )?;
    }
    for l in p.levels.iter().filter(|l| !l.label.is_empty()) {
        entry(&l.label, Sample::Line(color(l.color), true, 1))?;
    }
    for mk in p.marks.iter().filter(|m| !m.label.is_empty()) {
        entry(&mk.label, Sample::Mark(color(mk.color)))?;
    }
    if clipped > 0 {
        entry(&format!("{clipped} below the axis"), Sample::Cross)?;
    }
    Ok(())
}

enum Sample {
    Line(RGBColor, bool, u32),
    Mark(RGBColor),
    Cross,
}

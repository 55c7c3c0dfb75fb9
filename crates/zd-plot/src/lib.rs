#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod axis;
mod draw;

use std::path::Path;

pub use axis::{nice_step, Scale};

/// One drawn series.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Points in data coordinates (non-finite ones, and on a log axis the
    /// non-positive ones, are skipped).
    pub points: Vec<[f64; 2]>,
    /// Stroke colour, `#rrggbb`.
    pub color: &'static str,
    /// Non-empty for a dashed line.
    pub dash: &'static str,
    /// Stroke width (px).
    pub width: f64,
    /// Legend label ("" for none).
    pub label: String,
    /// Mark every vertex with a small dot.
    pub dots: bool,
}

impl Series {
    /// A solid line of width 1.5 in `color`, labelled `label`.
    pub fn line(points: Vec<[f64; 2]>, color: &'static str, label: impl Into<String>) -> Self {
        Self {
            points,
            color,
            dash: "",
            width: 1.5,
            label: label.into(),
            dots: false,
        }
    }
}

/// A horizontal reference line across a panel (a limit, a tolerance).
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// Its height in data coordinates.
    pub value: f64,
    /// Colour, `#rrggbb`.
    pub color: &'static str,
    /// Legend label ("" for none).
    pub label: String,
}

/// Marked points (clamped or damped steps, clipped outliers).
#[derive(Clone, Debug, PartialEq)]
pub struct Marks {
    /// Where, in data coordinates.
    pub points: Vec<[f64; 2]>,
    /// Colour, `#rrggbb`.
    pub color: &'static str,
    /// Legend label ("" for none).
    pub label: String,
}

/// A framed panel: axes, grid, series, reference levels, marks and a legend
/// beside the plot (never over the curves).
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// Same scale on both axes (a path drawn in space).
    pub equal_aspect: bool,
    /// Horizontal axis scale.
    pub x_scale: Scale,
    /// Vertical axis scale. A log axis is fitted to the data's robust range:
    /// values more than a decade below the 1st percentile are clipped to
    /// the axis and marked.
    pub y_scale: Scale,
    /// What to draw.
    pub series: Vec<Series>,
    /// Horizontal reference lines.
    pub levels: Vec<Level>,
    /// Marked points.
    pub marks: Vec<Marks>,
}

impl Panel {
    /// An empty panel with linear axes.
    pub fn new(title: impl Into<String>, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            equal_aspect: false,
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: Vec::new(),
            levels: Vec::new(),
            marks: Vec::new(),
        }
    }
}

/// A titled grid of panels.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Title over the whole figure.
    pub title: String,
    /// The panels, filled row by row.
    pub panels: Vec<Panel>,
    /// Panels per row (at least 1).
    pub columns: usize,
}

/// The file formats a figure is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Portable Network Graphics (a bitmap).
    Png,
    /// Scalable Vector Graphics.
    Svg,
}

impl Format {
    /// The format a file name asks for, by its extension (`.png`, `.svg`).
    ///
    /// # Errors
    /// [`PlotError`] naming the extension otherwise.
    pub fn from_path(path: &Path) -> Result<Self, PlotError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            other => Err(PlotError(format!(
                "{}: a plot is written as .png or .svg, not {}",
                path.display(),
                other.map_or("a file without an extension".to_string(), |e| format!(
                    ".{e}"
                ))
            ))),
        }
    }
}

/// Why a figure could not be drawn or written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PlotError {}

/// The figure as an SVG document.
///
/// # Errors
/// [`PlotError`] when the drawing fails.
pub fn render_svg(figure: &Figure) -> Result<String, PlotError> {
    draw::svg(figure)
}

/// Writes the figure to `path`, as PNG or SVG by its extension.
///
/// # Errors
/// [`PlotError`] for another extension, a drawing or a write that fails.
pub fn write(figure: &Figure, path: &Path) -> Result<(), PlotError> {
    let io = |e: std::io::Error| PlotError(format!("{}: {e}", path.display()));
    match Format::from_path(path)? {
        Format::Svg => std::fs::write(path, render_svg(figure)?).map_err(io),
        Format::Png => draw::png(figure, path),
    }
}

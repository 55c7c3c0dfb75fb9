#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

use std::fmt::Write;

/// One drawn series.
pub struct Series {
    /// Points in data coordinates.
    pub points: Vec<[f64; 2]>,
    /// Stroke colour.
    pub color: &'static str,
    /// SVG dash pattern ("" for solid).
    pub dash: &'static str,
    /// Stroke width (px).
    pub width: f64,
    /// Legend label ("" for none).
    pub label: String,
    /// Mark every vertex with a small dot.
    pub dots: bool,
}

/// A framed panel of series.
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// Same scale on both axes.
    pub equal_aspect: bool,
    /// What to draw.
    pub series: Vec<Series>,
}

const W: f64 = 720.0;
const H: f64 = 540.0;
const MARGIN: f64 = 72.0;

/// Renders panels side by side into one SVG document.
pub fn render(panels: &[Panel]) -> String {
    let total_w = W * panels.len() as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{total_w}" height="{H}" viewBox="0 0 {total_w} {H}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (i, p) in panels.iter().enumerate() {
        render_panel(&mut s, p, i as f64 * W);
    }
    s.push_str("</svg>\n");
    s
}

fn render_panel(s: &mut String, p: &Panel, x0: f64) {
    let view = View::fit(p, x0);
    frame(s, p, &view);
    for se in &p.series {
        series(s, se, &view);
    }
    legend(s, p, x0);
}

/// Where a panel's data land on the page.
struct View {
    x0: f64,
    xmin: f64,
    xmax: f64,
    ymin: f64,
    ymax: f64,
    sx: f64,
    sy: f64,
}

impl View {
    /// Bounds of the finite points, padded by 5 %, equal scales if asked.
    fn fit(p: &Panel, x0: f64) -> Self {
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for q in p.series.iter().flat_map(|se| finite(&se.points)) {
            xmin = xmin.min(q[0]);
            xmax = xmax.max(q[0]);
            ymin = ymin.min(q[1]);
            ymax = ymax.max(q[1]);
        }
        if !xmin.is_finite() {
            (xmin, xmax, ymin, ymax) = (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |lo: f64, hi: f64| {
            let d = (hi - lo).max(1e-9) * 0.05;
            (lo - d, hi + d)
        };
        (xmin, xmax) = pad(xmin, xmax);
        (ymin, ymax) = pad(ymin, ymax);
        let (pw, ph) = (W - 2.0 * MARGIN, H - 2.0 * MARGIN);
        let (mut sx, mut sy) = (pw / (xmax - xmin), ph / (ymax - ymin));
        if p.equal_aspect {
            let k = sx.min(sy);
            let (cx, cy) = (0.5 * (xmin + xmax), 0.5 * (ymin + ymax));
            (sx, sy) = (k, k);
            xmin = cx - 0.5 * pw / k;
            xmax = cx + 0.5 * pw / k;
            ymin = cy - 0.5 * ph / k;
            ymax = cy + 0.5 * ph / k;
        }
        Self {
            x0,
            xmin,
            xmax,
            ymin,
            ymax,
            sx,
            sy,
        }
    }

    fn map(&self, q: &[f64; 2]) -> (f64, f64) {
        (
            self.x0 + MARGIN + (q[0] - self.xmin) * self.sx,
            H - MARGIN - (q[1] - self.ymin) * self.sy,
        )
    }
}

fn finite(points: &[[f64; 2]]) -> impl Iterator<Item = &[f64; 2]> {
    points
        .iter()
        .filter(|q| q[0].is_finite() && q[1].is_finite())
}

/// The box, the title, the axis labels and five ticks per axis.
fn frame(s: &mut String, p: &Panel, v: &View) {
    let (x0, pw, ph) = (v.x0, W - 2.0 * MARGIN, H - 2.0 * MARGIN);
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{MARGIN}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##,
        x0 + MARGIN
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle" font-size="15">{}</text>"#,
        x0 + W / 2.0,
        MARGIN - 25.0,
        escape(&p.title)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        x0 + W / 2.0,
        H - 15.0,
        escape(&p.x_label)
    );
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})">{}</text>"#,
        x0 + 14.0,
        H / 2.0,
        x0 + 14.0,
        H / 2.0,
        escape(&p.y_label)
    );
    for k in 0..=4 {
        let fx = v.xmin + (v.xmax - v.xmin) * k as f64 / 4.0;
        let fy = v.ymin + (v.ymax - v.ymin) * k as f64 / 4.0;
        let (px, _) = v.map(&[fx, v.ymin]);
        let (_, py) = v.map(&[v.xmin, fy]);
        let _ = writeln!(
            s,
            r#"<text x="{px:.1}" y="{}" text-anchor="middle" font-size="11">{}</text>"#,
            H - MARGIN + 15.0,
            tick(fx)
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{py:.1}" text-anchor="end" font-size="11">{}</text>"#,
            x0 + MARGIN - 5.0,
            tick(fy)
        );
    }
}

fn dash_attr(dash: &str) -> String {
    if dash.is_empty() {
        String::new()
    } else {
        format!(r#" stroke-dasharray="{dash}""#)
    }
}

/// One series: its polyline, and its vertices when it has dots.
fn series(s: &mut String, se: &Series, v: &View) {
    let mut d = String::new();
    for q in finite(&se.points) {
        let (a, b) = v.map(q);
        let _ = write!(d, "{a:.2},{b:.2} ");
    }
    let _ = writeln!(
        s,
        r#"<polyline points="{d}" fill="none" stroke="{}" stroke-width="{}"{}/>"#,
        se.color,
        se.width,
        dash_attr(se.dash)
    );
    if se.dots {
        for q in finite(&se.points) {
            let (a, b) = v.map(q);
            // A lone point is a marker: draw it large.
            let r = if se.points.len() == 1 { 6 } else { 2 };
            let _ = writeln!(
                s,
                r#"<circle cx="{a:.2}" cy="{b:.2}" r="{r}" fill="{}"/>"#,
                se.color
            );
        }
    }
}

/// The labelled series, top left.
fn legend(s: &mut String, p: &Panel, x0: f64) {
    let mut ly = MARGIN + 18.0;
    for se in p.series.iter().filter(|se| !se.label.is_empty()) {
        let lx = x0 + MARGIN + 10.0;
        let _ = writeln!(
            s,
            r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{}" stroke-width="2"{}/><text x="{}" y="{}">{}</text>"#,
            lx + 30.0,
            se.color,
            dash_attr(se.dash),
            lx + 36.0,
            ly + 4.0,
            escape(&se.label)
        );
        ly += 18.0;
    }
}

fn tick(v: f64) -> String {
    if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-3) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_a_valid_looking_document() {
        let svg = render(&[Panel {
            title: "a < b".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            equal_aspect: true,
            series: vec![Series {
                points: vec![[0.0, 0.0], [1.0, 2.0], [f64::NAN, 1.0]],
                color: "blue",
                dash: "4 2",
                width: 1.5,
                label: "actual".into(),
                dots: true,
            }],
        }]);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("a &lt; b") && svg.contains("polyline") && svg.contains("actual"));
        assert!(!svg.contains("NaN"));
    }
}

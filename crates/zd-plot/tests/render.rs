//! Every plot kind renders to PNG and SVG: the PNG's signature and size,
//! a well-formed SVG, ticks and labels a reader can trust.

use zd_plot::{render_svg, write, Figure, Format, Level, Marks, Panel, Scale, Series};

fn figure() -> Figure {
    let t: Vec<f64> = (0..=400).map(|k| k as f64 * 0.02).collect();
    let mut motion = Panel::new("motion", "x (m)", "y (m)");
    motion.equal_aspect = true;
    let circle = |r: f64| {
        t.iter()
            .map(|&s| [r * s.cos() - 0.133, r * s.sin()])
            .collect()
    };
    motion
        .series
        .push(Series::line(circle(0.05), "#d62728", "desired"));
    motion.series.push(Series {
        dash: "6 4",
        ..Series::line(circle(0.0501), "#1f77b4", "actual")
    });
    let mut error = Panel::new("error", "t (s)", "error (m)");
    error.y_scale = Scale::Log;
    let mut e: Vec<[f64; 2]> = t.iter().map(|&s| [s, 1e-4 * (-s).exp() + 1e-9]).collect();
    e[0][1] = 1e-19; // the outlier at t = 0
    error.series.push(Series::line(e, "#2ca02c", "ZD-III"));
    let mut joints = Panel::new("joints", "t (s)", "q (rad)");
    joints.series.push(Series::line(
        t.iter().map(|&s| [s, s.sin()]).collect(),
        "#9467bd",
        "q1",
    ));
    joints.levels.push(Level {
        value: 0.9,
        color: "#7f7f7f",
        label: "upper limit".into(),
    });
    joints.marks.push(Marks {
        points: vec![[1.2, 0.9]],
        color: "#d62728",
        label: "clamped".into(),
    });
    Figure {
        title: "panda, pose task, tau = 1 ms".into(),
        panels: vec![motion, error, joints],
        columns: 2,
    }
}

#[test]
fn a_figure_renders_to_png_and_svg() {
    let dir = std::env::temp_dir().join(format!("zd-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("figure.png");
    write(&figure(), &png).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, after the signature and chunk header.
    let dim = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    assert_eq!((dim(16), dim(20)), (1560, 1046));
    let svg_path = dir.join("figure.svg");
    write(&figure(), &svg_path).unwrap();
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<svg").count(), svg.matches("</svg>").count());
    // Nice ticks in one format, 10^k on the log axis, the outlier clipped.
    for label in [
        "-0.10",
        "0.04",
        "10⁻⁸",
        "10⁻⁴",
        "1 below the axis",
        "clamped",
        "upper limit",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    assert!(!svg.contains("10⁻¹⁹"), "the outlier does not set the axis");
    assert!(!svg.contains("-0.133"));
    assert!(write(&figure(), &dir.join("figure.pdf"))
        .unwrap_err()
        .to_string()
        .contains(".png or .svg, not .pdf"));
    assert_eq!(
        Format::from_path(std::path::Path::new("a.PNG")).unwrap(),
        Format::Png
    );
    let _ = render_svg(&figure()).unwrap();
}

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

/// A long error series spiking across six decades within single pixels,
/// with zeros a log axis cannot show: in a PNG every pixel of its colour
/// stays inside the panel (a thick line's mitred joins once striped the
/// whole figure), and in an SVG it takes two points a pixel column at most.
#[test]
fn a_long_spiky_series_stays_inside_its_panel() {
    let mut p = Panel::new("error", "t (s)", "error (m)");
    p.y_scale = Scale::Log;
    let e: Vec<[f64; 2]> = (0..200_000)
        .map(|k| {
            let v = match k % 7 {
                0 => 0.0,
                1 | 4 => 1e-3,
                _ => 1e-12 * (1.0 + (k % 5) as f64),
            };
            [k as f64 * 1e-3, v]
        })
        .collect();
    p.series.push(Series::line(e, "#2ca02c", "spiky"));
    let fig = Figure {
        title: "spikes".into(),
        panels: vec![p],
        columns: 1,
    };
    let dir = std::env::temp_dir().join(format!("zd-plot-spikes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("spikes.png");
    write(&fig, &path).unwrap();
    let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let (w, h) = (info.width as usize, info.height as usize);
    let channels = info.line_size / w;
    let green = |x: usize, y: usize| {
        let i = y * info.line_size + x * channels;
        buf[i] == 0x2c && buf[i + 1] == 0xa0 && buf[i + 2] == 0x2c
    };
    // The title band and the caption above the panel, the x-axis labels
    // below it: no pixel of the series there.
    let outside = (0..w)
        .flat_map(|x| (0..60).chain(h - 40..h).map(move |y| (x, y)))
        .filter(|&(x, y)| green(x, y))
        .count();
    assert_eq!(
        outside, 0,
        "{outside} pixels of the series outside its panel"
    );
    let inside = (0..w)
        .flat_map(|x| (60..h - 40).map(move |y| (x, y)))
        .filter(|&(x, y)| green(x, y))
        .count();
    assert!(inside > 1000, "the series is drawn ({inside} pixels)");
    let svg = render_svg(&fig).unwrap();
    assert!(
        svg.len() < 300_000,
        "SVG of {} bytes for 200 000 points",
        svg.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

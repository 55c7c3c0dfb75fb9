//! Every plot kind of `zd` renders to PNG and to SVG: the PNG's signature
//! and size, a well-formed SVG with the panels a reader expects.

mod common;
use common::{repo, zd};

fn dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("zd-plots-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The PNG at `path`: its signature, and its width and height.
fn png_size(path: &std::path::Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    assert!(
        bytes.len() > 20_000,
        "{} is {} bytes",
        path.display(),
        bytes.len()
    );
    let dim = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (dim(16), dim(20))
}

/// The SVG at `path`, checked well-formed: one root, balanced elements.
fn svg_text(path: &std::path::Path) -> String {
    let svg = std::fs::read_to_string(path).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for tag in ["svg", "text"] {
        let open =
            svg.matches(&format!("<{tag} ")).count() + svg.matches(&format!("<{tag}>")).count();
        assert_eq!(
            open,
            svg.matches(&format!("</{tag}>")).count(),
            "<{tag}> in {}",
            path.display()
        );
    }
    assert_eq!(svg.matches('<').count(), svg.matches('>').count());
    svg
}

/// Both formats of one plot command; the SVG's text.
fn both(args: &[&str], stem: &str) -> ((u32, u32), String) {
    let mut out = Vec::new();
    for ext in ["png", "svg"] {
        let file = dir().join(format!("{stem}.{ext}"));
        let mut a: Vec<&str> = args.to_vec();
        let f = file.to_str().unwrap().to_string();
        a.extend(["--plot", &f]);
        let o = zd(&a);
        assert!(
            o.status.code().unwrap() <= 1,
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        out.push(file);
    }
    (png_size(&out[0]), svg_text(&out[1]))
}

#[test]
fn track_plots_of_an_arm_a_pose_task_and_a_platform() {
    let scenario = |n: &str| repo().join("scenarios").join(n).display().to_string();
    let planar = scenario("example1.toml");
    let (size, svg) = both(&["track", &planar, "--plot-run", "ZD-III@0.001"], "planar");
    assert_eq!(size, (1560, 1046));
    for text in [
        "ZD-III arm and tip path",
        "position error at tau = 1 ms",
        "ZD-III joints within their limits",
        "drawn: ZD-III at tau = 1 ms",
        "tolerance 5.0e-3",
    ] {
        assert!(svg.contains(text), "{text}");
    }
    let pose = scenario("panda-pose-circle.toml");
    let (size, svg) = both(&["track", &pose], "pose");
    assert_eq!(size, (1560, 1546));
    for text in [
        "NI tip path, top view",
        "NI tip path, side view",
        "orientation error at tau = 1 ms",
        "panda_joint7",
        "pose task",
    ] {
        assert!(svg.contains(text), "{text}");
    }
    let stewart = scenario("stewart-example2.toml");
    let (_, svg) = both(
        &["track", &stewart, "--plot-run", "zd-iii@0.001"],
        "stewart",
    );
    for text in ["ZD-III leg lengths", "leg 6", "drawn: ZD-III at tau = 1 ms"] {
        assert!(svg.contains(text), "{text}");
    }
}

#[test]
fn the_formula_family_plot() {
    let (size, svg) = both(
        &[
            "formula",
            "family",
            "--instants",
            "5",
            "--order",
            "3",
            "--mark",
            "lzlm-2018",
        ],
        "family",
    );
    assert_eq!(size, (1560, 546));
    for text in [
        "largest parasitic root modulus",
        "lzlm-2018 (h_max 0.2808)",
        "|eta| = 1",
    ] {
        assert!(svg.contains(text), "{text}");
    }
}

//! The picture of `cargo xtask verify-order --plot FILE`: MSSTE against τ
//! per example, mode and plant, drawn from the report of
//! `zd_scenario::verify_order`.

use zd_scenario::verify_order::{Report, ROUNDING_FLOOR};

/// One colour per algorithm.
fn color_of(name: &str) -> &'static str {
    match name {
        "NI" => "#d62728",
        "DIK" => "#8c564b",
        "ZD-I" => "#ff7f0e",
        "ZD-II" => "#2ca02c",
        "ZD-III" => "#1f77b4",
        _ => "#9467bd",
    }
}

/// The paper's Tables I and II as one picture: for each example (and the
/// servo plant), MSSTE against τ on log-log axes per algorithm, with a
/// dashed line of the theory's slope through each series' finest point.
pub fn figure(report: &Report) -> zd_plot::Figure {
    use zd_plot::{Figure, Panel, Scale, Series};
    let mut panels: Vec<Panel> = Vec::new();
    let tracking = report
        .sections
        .iter()
        .filter(|s| s.key[0] == "examples" || s.key[0] == "real_plant");
    for section in tracking {
        let title = panel_title(&section.key);
        let mut panel = match panels.iter_mut().position(|p| p.title == title) {
            Some(i) => panels.remove(i),
            None => {
                let mut p = Panel::new(title, "tau (s)", "MSSTE (m)");
                p.x_scale = Scale::Log;
                p.y_scale = Scale::Log;
                p
            }
        };
        for s in &section.series {
            let points: Vec<[f64; 2]> = s
                .taus
                .iter()
                .zip(&s.errors)
                .map(|(t, e)| [*t, *e])
                .collect();
            let color = color_of(&s.name);
            let slope = s.slope.map_or("n/a".into(), |v| format!("{v:.2}"));
            panel.series.push(Series {
                dots: true,
                width: 2.0,
                ..Series::line(points.clone(), color, format!("{} (slope {slope})", s.name))
            });
            // The theory line through the finest point above rounding level.
            if let Some(&[t0, e0]) = points.iter().rev().find(|q| q[1] >= ROUNDING_FLOOR) {
                let line = s
                    .taus
                    .iter()
                    .map(|&t| [t, e0 * (t / t0).powf(s.expected)])
                    .collect();
                panel.series.push(Series {
                    dash: "4 4",
                    width: 1.0,
                    ..Series::line(line, color, "")
                });
            }
        }
        panels.push(panel);
    }
    if let Some(first) = panels.first_mut() {
        first.series.push(Series {
            dash: "4 4",
            width: 1.0,
            ..Series::line(Vec::new(), "#555555", "theory slope (dashed)")
        });
    }
    Figure {
        title: "cargo xtask verify-order: MSSTE against tau (the paper's Tables I and II), theory slopes dashed".into(),
        panels,
        columns: 2,
    }
}

/// The panel of a section: its example, derivative mode and plant.
fn panel_title(key: &[String]) -> String {
    let example = |k: &str| match k {
        "example1" => "Example 1 (planar arm, clover)",
        "example2" => "Example 2 (Stewart platform, rose)",
        _ => "Example 1 through a servo (kp = 0.1)",
    };
    match key {
        [root, ex, mode] if root == "examples" => format!(
            "{}, derivative {}",
            example(ex),
            if mode == "derivative_known" {
                "known"
            } else {
                "unknown"
            }
        ),
        [_, table, told] if table == "example1_second_order" => format!(
            "Example 1 through a second-order servo (PD), law {}",
            match told.as_str() {
                "untold" => "told nothing",
                "model_known" => "told the actuator",
                _ => "identifying it online",
            }
        ),
        [_, _, told] => format!(
            "Example 1 through a servo (kp = 0.1), law {}",
            match told.as_str() {
                "untold" => "told nothing",
                "gain_known" => "told the gain",
                _ => "estimating the gain",
            }
        ),
        _ => key.join(" "),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zd_scenario::verify_order::{Section, SlopeSeries};

    fn section(key: [&str; 3], slope: f64) -> Section {
        Section {
            title: key.join(" "),
            key: key.iter().map(|k| k.to_string()).collect(),
            error_key: "msste",
            series: vec![SlopeSeries {
                name: "ZD-III".into(),
                expected: 3.0,
                taus: vec![0.01, 0.005],
                errors: vec![8e-6, 1e-6],
                slope: Some(slope),
                fit_max_tau: 0.01,
                actpu_ns: None,
            }],
        }
    }

    #[test]
    fn one_panel_per_example_mode_and_plant_in_both_formats() {
        let mut formulas = section(["formulas", "x", "y"], 3.0);
        formulas.key = vec!["formulas".into()];
        let report = Report {
            sections: vec![
                formulas,
                section(["examples", "example1", "derivative_known"], 3.0),
                section(["examples", "example2", "derivative_unknown"], 3.01),
                section(["real_plant", "example1_servo", "untold"], 1.0),
                section(["real_plant", "example1_second_order", "untold"], 0.0),
            ],
        };
        let fig = figure(&report);
        // The two plants' untold sections are two panels, not one.
        assert_eq!(fig.panels.len(), 4);
        // Each panel: the series and its theory line; the first also the legend's dashed entry.
        assert_eq!(fig.panels[0].series.len(), 3);
        assert_eq!(fig.panels[1].series.len(), 2);
        let dir = std::env::temp_dir().join(format!("xtask-vo-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for ext in ["png", "svg"] {
            let path = dir.join(format!("verify-order.{ext}"));
            zd_plot::write(&fig, &path).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            if ext == "png" {
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            } else {
                let svg = String::from_utf8(bytes).unwrap();
                assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
                assert!(svg.contains("Example 2 (Stewart platform, rose), derivative unknown"));
                assert!(svg.contains("Example 1 through a servo (kp = 0.1), law told nothing"));
                assert!(
                    svg.contains("Example 1 through a second-order servo (PD), law told nothing")
                );
                assert!(svg.contains("ZD-III (slope 3.01)"));
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! `cargo xtask bench [--quick] [--json FILE]`: runs the criterion benchmarks
//! of zd-bench and prints a summary table of medians.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use serde_json::Value;

/// One benchmark's median.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Criterion's full id, e.g. `serial-update/example1-planar5/ZD-III`.
    pub id: String,
    /// Median time (ns).
    pub median_ns: f64,
}

/// Reads every `new/estimates.json` criterion left under `dir`.
pub fn collect(dir: &Path) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n == "new") {
                    if let Some(row) = read_row(&p)? {
                        rows.push(row);
                    }
                } else {
                    stack.push(p);
                }
            }
        }
    }
    rows.sort_by(|a, b| a.id.cmp(&b.id));
    Ok(rows)
}

fn read_row(new_dir: &Path) -> Result<Option<Row>> {
    let (bench, est) = (
        new_dir.join("benchmark.json"),
        new_dir.join("estimates.json"),
    );
    if !bench.exists() || !est.exists() {
        return Ok(None);
    }
    let b: Value = serde_json::from_str(&std::fs::read_to_string(&bench)?)
        .with_context(|| bench.display().to_string())?;
    let e: Value = serde_json::from_str(&std::fs::read_to_string(&est)?)
        .with_context(|| est.display().to_string())?;
    let id = b["full_id"]
        .as_str()
        .context("benchmark.json without full_id")?
        .to_string();
    let median_ns = e["median"]["point_estimate"]
        .as_f64()
        .context("estimates.json without a median")?;
    Ok(Some(Row { id, median_ns }))
}

/// `cargo xtask bench [--quick] [--json FILE]`.
/// Options of `cargo xtask bench`.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct Options {
    /// Shorter warm-up and measurement (noisier).
    #[arg(long)]
    pub quick: bool,
    /// Write the medians to this file as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Draw the scaling benchmarks (update time against joints) as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Read the last results without running the benchmarks.
    #[arg(long)]
    pub report_only: bool,
}

pub fn main(opts: &Options) -> Result<bool> {
    let (quick, json, plot, run) = (
        opts.quick,
        opts.json.clone(),
        opts.plot.clone(),
        !opts.report_only,
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&root)
        .args(["bench", "-p", "zd-bench", "--benches", "--"]);
    if quick {
        cmd.args(["--warm-up-time", "0.5", "--measurement-time", "1"]);
    }
    if run {
        let status = crate::progress::run_child(
            &mut cmd,
            "bench:",
            crate::progress::Stream::Stdout,
            |line| line.starts_with("Benchmarking "),
        )
        .context("running cargo bench")?;
        if !status.success() {
            bail!("cargo bench failed ({status})");
        }
    }
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let rows = collect(&target.join("criterion"))?;
    println!("\n{:<52} {:>12}", "benchmark", "median");
    for r in &rows {
        let t = if r.median_ns >= 1000.0 {
            format!("{:.3} us", r.median_ns / 1000.0)
        } else {
            format!("{:.1} ns", r.median_ns)
        };
        println!("{:<52} {:>12}", r.id, t);
    }
    if let Some(path) = json {
        let v: Vec<Value> = rows
            .iter()
            .map(|r| serde_json::json!({"id": r.id, "median_ns": r.median_ns}))
            .collect();
        std::fs::write(&path, serde_json::to_string_pretty(&v)? + "\n")
            .with_context(|| path.display().to_string())?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = plot {
        zd_plot::write(&scaling_plot(&rows), &path).map_err(|e| anyhow::anyhow!("--plot: {e}"))?;
        println!("wrote {}", path.display());
    }
    Ok(true)
}

/// The scaling benchmarks (`scaling-*/<series>/<n>`) as time against n.
pub fn scaling_plot(rows: &[Row]) -> zd_plot::Figure {
    use zd_plot::{Figure, Panel, Series};
    const COLORS: [&str; 3] = ["#1f77b4", "#2ca02c", "#d62728"];
    let mut series: Vec<Series> = Vec::new();
    for row in rows.iter().filter(|r| r.id.starts_with("scaling-")) {
        let mut parts = row.id.rsplitn(2, '/');
        let (Some(n), Some(name)) = (parts.next(), parts.next()) else {
            continue;
        };
        let Ok(n) = n.parse::<f64>() else { continue };
        // "scaling-planar/planar" → "planar", "scaling-spatial/pose" → "spatial pose".
        let (group, series_name) = name
            .trim_start_matches("scaling-")
            .split_once('/')
            .unwrap_or((name, ""));
        let label = if group == series_name {
            group.to_string()
        } else {
            format!("{group} {series_name}")
        };
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push([n, row.median_ns / 1000.0]),
            None => {
                let color = COLORS[series.len() % COLORS.len()];
                series.push(Series {
                    points: vec![[n, row.median_ns / 1000.0]],
                    color,
                    dash: "",
                    width: 2.0,
                    label,
                    dots: true,
                });
            }
        }
    }
    for s in &mut series {
        s.points
            .sort_by(|a, b| a[0].partial_cmp(&b[0]).unwrap_or(std::cmp::Ordering::Equal));
    }
    let mut panel = Panel::new(
        "ZD-III update time against the number of joints",
        "joints n",
        "median update (us)",
    );
    panel.series = series;
    Figure {
        title: "cargo xtask bench: scaling".into(),
        panels: vec![panel],
        columns: 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collects_criterion_medians() {
        let dir = std::env::temp_dir().join(format!("xtask-bench-{}", std::process::id()));
        let new = dir.join("group/fn/new");
        std::fs::create_dir_all(&new).unwrap();
        std::fs::write(new.join("benchmark.json"), r#"{"full_id":"group/fn"}"#).unwrap();
        std::fs::write(
            new.join("estimates.json"),
            r#"{"median":{"point_estimate":123.5}}"#,
        )
        .unwrap();
        std::fs::create_dir_all(dir.join("group/fn/base")).unwrap();
        let rows = collect(&dir).unwrap();
        assert_eq!(
            rows,
            vec![Row {
                id: "group/fn".into(),
                median_ns: 123.5
            }]
        );
        let figure = scaling_plot(&[
            Row {
                id: "scaling-planar/planar/2".into(),
                median_ns: 100.0,
            },
            Row {
                id: "scaling-planar/planar/4".into(),
                median_ns: 200.0,
            },
        ]);
        let svg = zd_plot::render_svg(&figure).unwrap();
        assert!(svg.contains("planar") && svg.contains("<polyline"));
        let png = dir.join("scaling.png");
        zd_plot::write(&figure, &png).unwrap();
        assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
        std::fs::write(new.join("estimates.json"), "{}").unwrap();
        assert!(collect(&dir).is_err());
    }
}

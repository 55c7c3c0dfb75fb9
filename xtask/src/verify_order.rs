//! `cargo xtask verify-order [--json FILE] [--quick] [--plot FILE]`: the
//! checks of `zd_scenario::verify_order`, printed, written and judged.

use std::path::PathBuf;

use anyhow::{Context, Result};
use zd_scenario::verify_order::{run, runs};

use crate::figure::figure;

/// Options of one run.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct Options {
    /// Write every number to this file as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// A coarser, faster grid (used by the test suite).
    #[arg(long)]
    pub quick: bool,
    /// Draw MSSTE against tau on log-log axes for each example and
    /// algorithm, with the theory slopes (PNG or SVG by the extension).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// The runs done so far, on a progress bar (stderr, terminals only).
pub struct Progress(zd_scenario::progress::ProgressBar);

impl Progress {
    fn new(total: usize, enabled: bool) -> Self {
        Self(if enabled {
            crate::progress::bar(total as u64, "verify-order: runs")
        } else {
            zd_scenario::progress::ProgressBar::hidden()
        })
    }

    fn tick(&self, what: &str) {
        self.0.set_message(what.to_string());
        self.0.inc(1);
        if self.0.position() >= self.0.length().unwrap_or(0) {
            self.0.finish_and_clear();
        }
    }
}

/// `cargo xtask verify-order [--json FILE] [--quick]`; `Ok(false)` when a check fails.
pub fn main(opts: &Options) -> Result<bool> {
    if let Some(p) = &opts.plot {
        zd_plot::Format::from_path(p).map_err(|e| anyhow::anyhow!("--plot: {e}"))?;
    }
    let progress = Progress::new(runs(opts.quick), !opts.quick);
    let report = run(opts.quick, &|what| {
        progress.tick(what);
        false
    })?;
    print!("{}", report.text());
    if let Some(path) = &opts.plot {
        zd_plot::write(&figure(&report), path).map_err(|e| anyhow::anyhow!("--plot: {e}"))?;
        println!("\nwrote {}", path.display());
    }
    if let Some(path) = &opts.json {
        std::fs::write(
            path,
            serde_json::to_string_pretty(&report.to_json())? + "\n",
        )
        .with_context(|| format!("writing {}", path.display()))?;
        println!("\nwrote {}", path.display());
    }
    let pass = report.passes();
    println!(
        "\nverify-order: {}",
        if pass {
            "all slopes within tolerance"
        } else {
            "FAILED"
        }
    );
    Ok(pass)
}

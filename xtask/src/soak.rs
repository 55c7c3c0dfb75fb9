//! `cargo xtask soak [--steps N]`: a long run of Example 1 with ZD-III at
//! τ = 1 ms — the error must stay at its MSSTE level, nothing may drift to
//! NaN, and the redundant arm's joints must stay bounded.

use std::ops::ControlFlow;

use anyhow::{bail, Context, Result};
use zd_control::path::{DesiredPath, PathSample};
use zd_control::run::TraceRow;
use zd_control::{
    example1, run_closed_loop_controlled, Algorithm, ControlError, Derivative, RunOptions,
    SerialTracker,
};

/// What a soak run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Soak {
    /// Updates made.
    pub steps: u64,
    /// Largest position error in each window of `window` steps (after the first).
    pub window_max: Vec<f64>,
    /// Steps per window.
    pub window: u64,
    /// Null-space drift: the largest change of `θ` between instants at the
    /// same phase of the (10 s periodic) path, after the first window (rad).
    pub drift: f64,
    /// Smallest and largest joint angle seen (rad).
    pub theta_range: (f64, f64),
}

/// Example 1's clover sampled at its phase: the instant `t = kτ` is read
/// back as its step `k`, and the sample taken at `(k mod K_P)·τ`, `K_P` the
/// steps per 10 s period, so that time stays exact over hours of motion
/// (`kτ` itself would be off by `~kτ·1e-16`).
struct PhaseLocked {
    path: zd_control::path::Clover,
    tau: f64,
    period_steps: u64,
}

impl DesiredPath for PhaseLocked {
    fn sample(&self, t: f64) -> PathSample {
        let k = (t / self.tau).round() as u64;
        self.path.sample((k % self.period_steps) as f64 * self.tau)
    }
    fn name(&self) -> &str {
        self.path.name()
    }
    fn size(&self) -> Option<f64> {
        self.path.size()
    }
    fn period(&self) -> Option<f64> {
        self.path.period()
    }
}

/// What the observer gathers instant by instant.
struct Watch {
    steps: u64,
    window: u64,
    period_steps: u64,
    window_max: Vec<f64>,
    current: f64,
    reference: Option<Vec<f64>>,
    drift: f64,
    range: (f64, f64),
}

impl Watch {
    /// Instant `k` (`x_k`, its error); `Break` when a value is not finite.
    fn observe(&mut self, row: &TraceRow<'_>) -> ControlFlow<()> {
        let k = row.step as u64;
        if !row.position_error.is_finite() || row.input.iter().any(|v| !v.is_finite()) {
            return ControlFlow::Break(());
        }
        // The error at each update's measured input, windows after the first.
        if k < self.steps && k >= self.window {
            self.current = self.current.max(row.position_error);
            if (k + 1).is_multiple_of(self.window) {
                self.window_max.push(self.current);
                self.current = 0.0;
            }
        }
        if k > 0 && k.is_multiple_of(self.period_steps) && k >= self.window {
            match &self.reference {
                None => self.reference = Some(row.input.to_vec()),
                Some(r) => {
                    for (a, b) in row.input.iter().zip(r) {
                        self.drift = self.drift.max((a - b).abs());
                    }
                }
            }
        }
        if k > 0 {
            for &v in row.input {
                self.range = (self.range.0.min(v), self.range.1.max(v));
            }
        }
        ControlFlow::Continue(())
    }
}

/// Runs `steps` updates through the closed-loop runner (ideal plant).
pub fn run(steps: u64, progress: &zd_scenario::progress::ProgressBar) -> Result<Soak> {
    if steps < 1000 {
        bail!("--steps must be at least 1000");
    }
    let tau = 0.001;
    let cfg = example1::config(
        "ZD-III".parse::<Algorithm>().context("ZD-III")?,
        Derivative::Known,
        tau,
    );
    let mut tracker = SerialTracker::new(example1::chain(), cfg)?;
    let period_steps = (example1::PERIOD / tau).round() as u64;
    let path = PhaseLocked {
        path: example1::path(),
        tau,
        period_steps,
    };
    let window = (steps / 10).max(1);
    let mut watch = Watch {
        steps,
        window,
        period_steps,
        window_max: Vec::new(),
        current: 0.0,
        reference: None,
        drift: 0.0,
        range: (f64::INFINITY, f64::NEG_INFINITY),
    };
    let options = RunOptions::new(steps as f64 * tau);
    let result = run_closed_loop_controlled(
        &mut tracker,
        &path,
        &example1::theta0(),
        options,
        &mut |row| {
            if (row.step as u64 + 1).is_multiple_of(100_000) {
                progress.inc(100_000);
            }
            watch.observe(row)
        },
    );
    progress.finish_and_clear();
    match result {
        Err(ControlError::Interrupted { step, .. }) => bail!("not finite at step {step}"),
        other => other.context("the soak run")?,
    };
    Ok(Soak {
        steps,
        window_max: watch.window_max,
        window,
        drift: watch.drift,
        theta_range: watch.range,
    })
}

/// `cargo xtask soak [--steps N]`; `Ok(false)` when the error grew or drifted.
/// Options of `cargo xtask soak`.
#[derive(Clone, Debug, clap::Args)]
pub struct Options {
    /// Updates to run.
    #[arg(long, default_value_t = 10_000_000)]
    pub steps: u64,
}

pub fn main(opts: &Options) -> Result<bool> {
    let steps = opts.steps;
    let start = std::time::Instant::now();
    let s = run(steps, &crate::progress::bar(steps, "soak: updates"))?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "soak: Example 1, ZD-III, tau = 1 ms, {} updates ({:.1} h of motion) in {secs:.1} s",
        s.steps,
        s.steps as f64 * 1e-3 / 3600.0
    );
    for (i, m) in s.window_max.iter().enumerate() {
        println!(
            "  window {:>2} (steps {:>9}..{:>9}): max error {:.3e} m",
            i + 2,
            (i as u64 + 1) * s.window,
            (i as u64 + 2) * s.window,
            m
        );
    }
    println!("  joint angles within [{:.4}, {:.4}] rad; null-space drift (same path phase, after the first window) {:.3e} rad", s.theta_range.0, s.theta_range.1, s.drift);
    let first = s.window_max.first().copied().unwrap_or(0.0);
    let worst = s.window_max.iter().copied().fold(0.0f64, f64::max);
    let ok = worst <= 10.0 * first.max(1e-13);
    println!(
        "soak: {}",
        if ok {
            "error stayed at its steady-state level"
        } else {
            "FAILED: the error grew"
        }
    );
    Ok(ok)
}

#[cfg(test)]
mod tests {
    #[test]
    fn short_soak_stays_at_steady_state() {
        let s = super::run(200_000, &zd_scenario::progress::ProgressBar::hidden()).unwrap();
        assert_eq!(s.window_max.len(), 9);
        let first = s.window_max[0];
        assert!(first < 1e-10, "{first}");
        assert!(s.window_max.iter().all(|m| *m <= 10.0 * first));
        // The redundant arm drifts slowly in its null space (0.05 rad here,
        // 0.09 rad over 10^7 steps): bounded, reported, not zero.
        assert!(s.drift < 0.5, "{}", s.drift);
        assert!(s.theta_range.0 > -std::f64::consts::PI && s.theta_range.1 < std::f64::consts::PI);
    }
}

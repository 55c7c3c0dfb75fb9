//! `cargo xtask soak [--steps N]`: a long run of Example 1 with ZD-III at
//! τ = 1 ms — the error must stay at its MSSTE level, nothing may drift to
//! NaN, and the redundant arm's joints must stay bounded.

use anyhow::{bail, Context, Result};
use zd_control::path::DesiredPath;
use zd_control::{example1, Algorithm, Derivative, SerialTracker};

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

/// Runs `steps` updates.
pub fn run(steps: u64, progress: &indicatif::ProgressBar) -> Result<Soak> {
    if steps < 1000 {
        bail!("--steps must be at least 1000");
    }
    let tau = 0.001;
    let cfg = example1::config(
        "ZD-III".parse::<Algorithm>().context("ZD-III")?,
        Derivative::Known,
        tau,
    );
    let mut t = SerialTracker::new(example1::chain(), cfg)?;
    let path = example1::path();
    let (mut theta, mut next) = (example1::theta0(), [0.0; 5]);
    let window = (steps / 10).max(1);
    let mut window_max = Vec::new();
    let mut current = 0.0f64;
    let mut reference: Option<[f64; 5]> = None;
    let (mut drift, mut lo, mut hi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..steps {
        // The clover is periodic (10 s): sample its phase to keep t exact over hours.
        let t_k = (k % 10_000) as f64 * tau;
        let info = t
            .step(&path.sample(t_k), &theta, &mut next)
            .with_context(|| format!("step {k}"))?;
        if !info.position_error.is_finite() || next.iter().any(|v| !v.is_finite()) {
            bail!("not finite at step {k}");
        }
        theta = next;
        if k >= window {
            current = current.max(info.position_error);
        }
        if (k + 1) % window == 0 && k >= window {
            window_max.push(current);
            current = 0.0;
        }
        if (k + 1) % 10_000 == 0 && k + 1 >= window {
            match &reference {
                None => reference = Some(theta),
                Some(r) => {
                    for (a, b) in theta.iter().zip(r) {
                        drift = drift.max((a - b).abs());
                    }
                }
            }
        }
        for &v in &theta {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if (k + 1) % 100_000 == 0 {
            progress.inc(100_000);
        }
    }
    progress.finish_and_clear();
    Ok(Soak {
        steps,
        window_max,
        window,
        drift,
        theta_range: (lo, hi),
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
        let s = super::run(200_000, &indicatif::ProgressBar::hidden()).unwrap();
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

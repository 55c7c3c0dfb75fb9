//! Stepping at period τ against the wall clock.

use std::time::{Duration, Instant};

use super::{at_step, checked_steps, Timing};
use crate::error::Result;
use crate::path::DesiredPath;
use crate::tracker::Tracker;

/// What a wall-clock run measured.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WallClockSummary {
    /// Updates made.
    pub steps: usize,
    /// Updates whose computation took longer than τ, or that started after
    /// their successor's deadline had passed.
    pub deadline_misses: usize,
    /// The most deadline misses in a row (libfranka stops a robot after
    /// twenty).
    #[cfg_attr(feature = "serde", serde(default))]
    pub longest_miss_streak: usize,
    /// Start-time jitter (actual start − scheduled start).
    pub jitter: Timing,
    /// Compute time per update.
    pub compute: Timing,
    /// Largest position error an update measured at its input (against the
    /// sample it was handed: ahead of the input by the tracker's lead steps).
    pub max_error: f64,
}

/// Steps the tracker at period τ for `duration` seconds: each update starts
/// at `t_0 + kτ` (sleeping, then spinning for the last 100 µs), and one whose
/// computation overruns τ is counted as a deadline miss — never hidden.
///
/// # Errors
/// As [`super::run_closed_loop`].
pub fn run_wall_clock<T: Tracker + ?Sized>(
    tracker: &mut T,
    path: &dyn DesiredPath,
    theta0: &[f64],
    duration: f64,
) -> Result<WallClockSummary> {
    let tau = tracker.tau();
    let steps = checked_steps(duration, tau)?;
    let n = tracker.input_dim();
    zd_core::check_input("theta0", theta0, n)?;
    let period = Duration::from_secs_f64(tau);
    let mut theta = theta0.to_vec();
    let mut next = vec![0.0; n];
    let mut compute = super::TimingSketch::new();
    let mut jitter = super::TimingSketch::new();
    let (mut misses, mut streak, mut longest) = (0, 0, 0);
    let mut max_error = 0.0f64;
    let t0 = Instant::now();
    for k in 0..steps {
        let deadline = t0 + period * k as u32;
        loop {
            let now = Instant::now();
            if now >= deadline {
                break;
            }
            let left = deadline - now;
            if left > Duration::from_micros(100) {
                std::thread::sleep(left - Duration::from_micros(100));
            } else {
                std::hint::spin_loop();
            }
        }
        let start = Instant::now();
        jitter.push((start - deadline).as_nanos() as u64);
        // The sample the tracker steps toward (ahead by its lead steps).
        let desired = path.sample((k + tracker.lead_steps()) as f64 * tau);
        let info = tracker
            .step(&desired, &theta, &mut next)
            .map_err(|e| at_step(e, k, k as f64 * tau))?;
        let end = Instant::now();
        let took = end - start;
        compute.push(took.as_nanos() as u64);
        if took > period || end > t0 + period * (k as u32 + 1) {
            misses += 1;
            streak += 1;
            longest = usize::max(longest, streak);
        } else {
            streak = 0;
        }
        max_error = max_error.max(info.position_error);
        std::mem::swap(&mut theta, &mut next);
    }
    Ok(WallClockSummary {
        steps,
        deadline_misses: misses,
        longest_miss_streak: longest,
        jitter: jitter.timing(),
        compute: compute.timing(),
        max_error,
    })
}

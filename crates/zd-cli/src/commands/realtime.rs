//! `zd bench --wall-clock SECONDS`: a tracker stepped at 1/τ against the
//! wall clock, as a real-time controller steps it (docs/real-time.md): the
//! step time's and the start jitter's quantiles, the overruns of the
//! period and the longest run of them, optionally under SCHED_FIFO with the
//! process's memory locked.

use anyhow::{ensure, Result};
use serde::Serialize;
use zd_control::run::{Timing, WallClockSummary};
use zd_control::run_wall_clock;

use super::bench::Bench;

/// What the wall-clock run is asked for.
pub struct Settings {
    /// How long (s).
    pub seconds: f64,
    /// SCHED_FIFO at this priority, if asked.
    pub fifo: Option<i32>,
    /// Lock the process's memory.
    pub lock_memory: bool,
    /// Print JSON.
    pub json: bool,
}

/// The most updates a wall-clock run makes (10⁷: 2.8 hours at 1 kHz).
const MAX_UPDATES: f64 = 1e7;

#[derive(Serialize)]
struct Report<'a> {
    algorithm: &'a str,
    task: &'a str,
    n: usize,
    tau: f64,
    seconds: f64,
    updates: usize,
    /// The step's compute time (ns).
    step: Timing,
    /// How late each step started (ns).
    start_jitter: Timing,
    overruns: usize,
    longest_overrun_streak: usize,
    scheduler: String,
    memory: String,
}

/// Runs the bench's tracker against the wall clock.
pub fn run(settings: &Settings, bench: &mut Bench) -> Result<()> {
    let tau = bench.tracker.tau();
    let s = settings.seconds;
    ensure!(
        s.is_finite() && s > 0.0 && s / tau >= 100.0 && s / tau <= MAX_UPDATES,
        "--wall-clock {s}: give seconds for 100 to 10000000 updates at tau = {tau} s"
    );
    let scheduler = match settings.fifo {
        Some(p) => {
            ensure!(
                (1..=99).contains(&p),
                "--fifo {p}: a SCHED_FIFO priority is 1 to 99"
            );
            match set_fifo(p) {
                Ok(()) => format!("SCHED_FIFO priority {p}"),
                Err(e) => format!("normal (SCHED_FIFO {p} refused: {e})"),
            }
        }
        None => "normal".to_string(),
    };
    let memory = match settings.lock_memory {
        true => match lock_memory() {
            Ok(()) => "locked".to_string(),
            Err(e) => format!("not locked (mlockall refused: {e})"),
        },
        false => "not locked".to_string(),
    };
    let summary = run_wall_clock(&mut *bench.tracker, &*bench.path, &bench.start, s)?;
    let report = Report {
        algorithm: bench.tracker.algorithm().name(),
        task: &bench.task,
        n: bench.n,
        tau,
        seconds: s,
        updates: summary.steps,
        step: summary.compute,
        start_jitter: summary.jitter,
        overruns: summary.deadline_misses,
        longest_overrun_streak: summary.longest_miss_streak,
        scheduler,
        memory,
    };
    if settings.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report, &summary)?;
    }
    Ok(())
}

fn print_report(r: &Report<'_>, s: &WallClockSummary) -> Result<()> {
    let us = |t: &Timing| {
        format!(
            "p50 {:.1}, p99 {:.1}, p99.9 {:.1}, max {:.1} us",
            t.median_ns / 1e3,
            t.p99_ns / 1e3,
            t.p999_ns / 1e3,
            t.max_ns / 1e3
        )
    };
    outln!(
        "{} on a {}-input {} task against the wall clock, one update every {} s for {} s ({} updates; scheduler {}, memory {}):",
        r.algorithm, r.n, r.task, r.tau, r.seconds, r.updates, r.scheduler, r.memory
    );
    outln!("  step time     {}", us(&s.compute));
    outln!("  start jitter  {}", us(&s.jitter));
    outln!(
        "  overruns of the {} us period: {} ({:.4} %), at most {} in a row{}",
        r.tau * 1e6,
        r.overruns,
        100.0 * r.overruns as f64 / r.updates.max(1) as f64,
        r.longest_overrun_streak,
        if r.longest_overrun_streak >= 20 {
            " - a libfranka robot stops after 20 in a row"
        } else {
            ""
        }
    );
    Ok(())
}

/// SCHED_FIFO at `priority` for this process.
#[allow(unsafe_code)]
fn set_fifo(priority: i32) -> std::result::Result<(), String> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is a valid sched_param that lives across the call;
    // pid 0 is this process.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error().to_string())
    }
}

/// All of this process's memory, now and later, locked in RAM.
#[allow(unsafe_code)]
fn lock_memory() -> std::result::Result<(), String> {
    // SAFETY: mlockall takes flags only and touches no Rust memory.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error().to_string())
    }
}

//! `zd bench`: per-update cost of a tracker on the user's own robot, to know
//! whether it fits their control rate.

use std::path::PathBuf;

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use serde::Serialize;
use zd_control::path::{Circle, DesiredPath, FixedOrientation};
use zd_control::{
    run_closed_loop, Algorithm, RunOptions, SerialTracker, StewartConfig, StewartTracker, Tracker,
    TrackerConfig,
};
use zd_kinematics::stewart::{PlatformPose, StewartGeometry};
use zd_kinematics::Task;

use super::kinematics::{load_chain, parse_list};

/// Arguments of `zd bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// `stewart` for the default Stewart platform; omit and give --urdf for a serial arm.
    target: Option<String>,
    /// The arm's URDF file.
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Base link.
    #[arg(long)]
    base: Option<String>,
    /// Tip link.
    #[arg(long)]
    tip: Option<String>,
    /// planar, position or pose.
    #[arg(long, default_value = "position")]
    task: String,
    /// NI, a catalogue tracker (ZD-III) or formula name.
    #[arg(long, default_value = "ZD-III")]
    algorithm: String,
    /// Sampling gap (s).
    #[arg(long, default_value_t = 0.001)]
    tau: f64,
    /// Gain h = lambda * tau.
    #[arg(long, default_value_t = 0.1)]
    h: f64,
    /// Start joints (default: the middle of each joint's limits, 0 where unlimited).
    #[arg(long, allow_hyphen_values = true)]
    q0: Option<String>,
    /// Updates to time, each one measured with the monotonic clock.
    #[arg(long, default_value_t = 20_000)]
    updates: usize,
    /// Accept a task with more rows than the arm has joints (least squares).
    #[arg(long)]
    underactuated: bool,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Step against the wall clock for this many seconds, one update every
    /// tau (docs/real-time.md): the step time's and the start jitter's
    /// p50, p99, p99.9 and maximum, and the overruns of the period.
    #[arg(long, value_name = "SECONDS")]
    wall_clock: Option<f64>,
    /// With --wall-clock: run under SCHED_FIFO at this priority (1 to 99),
    /// where the process may.
    #[arg(long, value_name = "PRIORITY")]
    fifo: Option<i32>,
    /// With --wall-clock: lock the process's memory (mlockall), where it may.
    #[arg(long)]
    lock_memory: bool,
}

/// What a bench drives: a tracker, its path and its start.
pub(super) struct Bench {
    pub tracker: Box<dyn Tracker>,
    pub path: Box<dyn DesiredPath>,
    pub start: Vec<f64>,
    pub task: String,
    pub n: usize,
}

#[derive(Serialize)]
struct Report {
    algorithm: String,
    task: String,
    n: usize,
    updates: usize,
    median_ns: f64,
    p99_ns: f64,
    max_ns: f64,
    mean_ns: f64,
    tau: f64,
    fits_tau: bool,
}

/// The default Stewart platform on a 2 cm circle from home.
fn stewart(args: &BenchArgs, algorithm: Algorithm) -> Result<Bench> {
    let mut c = StewartConfig::new(algorithm, args.tau);
    c.law.h = args.h;
    let home = PlatformPose::home();
    let mut t = StewartTracker::new(StewartGeometry::default(), c, home)?;
    let legs = t.legs_at(&home)?;
    let path = FixedOrientation {
        path: Circle::through(home.position, 0.02, 2.0)?,
        rotation: home.rotation,
    };
    Ok(Bench {
        tracker: Box::new(t),
        path: Box::new(path),
        start: legs.to_vec(),
        task: "pose".into(),
        n: 6,
    })
}

/// The user's arm on a 2 cm circle from `--q0` (or mid-range), holding
/// its start orientation.
fn serial(args: &BenchArgs, algorithm: Algorithm) -> Result<Bench> {
    let urdf = args
        .urdf
        .as_deref()
        .context("--urdf is required (or use `zd bench stewart`)")?;
    let chain = load_chain(urdf, args.base.as_deref(), args.tip.as_deref())?;
    let task: Task = args.task.parse().map_err(|e| anyhow!("--task: {e}"))?;
    let n = chain.dof();
    let q0 = match &args.q0 {
        Some(text) => {
            let q = parse_list("--q0", text)?;
            anyhow::ensure!(
                q.len() == n,
                "--q0 has {} values but the chain has {n} actuated joints",
                q.len()
            );
            q
        }
        None => chain.middle_configuration(),
    };
    chain
        .check_limits(&q0)
        .map_err(|e| anyhow::anyhow!("--q0: {e}"))?;
    let mut data = chain.data();
    chain.forward_kinematics(&mut data, &q0)?;
    let path = FixedOrientation {
        path: Circle::through(data.tip_position(), 0.02, 2.0)?,
        rotation: *data.tip_rotation(),
    };
    let mut c = TrackerConfig::new(algorithm, task, args.tau);
    c.law.h = args.h;
    c.law.underactuated = args.underactuated;
    let t = SerialTracker::new(chain, c).map_err(|e| match e {
        zd_control::ControlError::Underactuated { .. } => {
            anyhow::anyhow!("--task: {e} (--underactuated accepts it)")
        }
        other => other.into(),
    })?;
    Ok(Bench {
        tracker: Box::new(t),
        path: Box::new(path),
        start: q0,
        task: task.name().to_string(),
        n,
    })
}

impl BenchArgs {
    /// The wall-clock run's settings.
    fn realtime(&self, seconds: f64) -> super::realtime::Settings {
        super::realtime::Settings {
            seconds,
            fifo: self.fifo,
            lock_memory: self.lock_memory,
            json: self.json,
        }
    }
}

/// Runs `zd bench`.
pub fn run(args: BenchArgs) -> Result<()> {
    let algorithm: Algorithm = args
        .algorithm
        .parse()
        .map_err(|e| anyhow!("--algorithm: {e}"))?;
    anyhow::ensure!(
        (100..=10_000_000).contains(&args.updates),
        "--updates must be between 100 and 10000000"
    );
    anyhow::ensure!(
        args.tau.is_finite() && args.tau > 0.0,
        "--tau must be finite and positive"
    );
    let mut bench = match args.target.as_deref() {
        Some("stewart") => {
            if args.urdf.is_some() {
                bail!("--urdf: not used with `zd bench stewart`");
            }
            stewart(&args, algorithm)?
        }
        Some(other) => bail!(
            "unknown bench target {other:?}; use `zd bench stewart` or `zd bench --urdf FILE`"
        ),
        None => serial(&args, algorithm)?,
    };
    if let Some(seconds) = args.wall_clock {
        return super::realtime::run(&args.realtime(seconds), &mut bench);
    }
    if args.fifo.is_some() || args.lock_memory {
        bail!("--fifo and --lock-memory: only with --wall-clock");
    }
    let options = RunOptions {
        duration: args.updates as f64 * args.tau,
        record_trace: false,
        tolerance: None,
        ..RunOptions::default()
    };
    let summary = run_closed_loop(&mut *bench.tracker, &*bench.path, &bench.start, options)?;
    let timing = summary.timing;
    let report = Report {
        algorithm: summary.algorithm.clone(),
        task: bench.task,
        n: bench.n,
        updates: summary.steps,
        median_ns: timing.median_ns,
        p99_ns: timing.p99_ns,
        max_ns: timing.max_ns,
        mean_ns: timing.mean_ns,
        tau: args.tau,
        fits_tau: timing.p99_ns < args.tau * 1e9,
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        outln!(
            "{} on a {}-input {} task: {} updates, median {:.0} ns, p99 {:.0} ns, max {:.0} ns (mean {:.0} ns)",
            report.algorithm, report.n, report.task, report.updates, report.median_ns, report.p99_ns, report.max_ns, report.mean_ns
        );
        outln!(
            "at tau = {} s the p99 update uses {:.4} % of the period{}",
            args.tau,
            100.0 * report.p99_ns / (args.tau * 1e9),
            if report.fits_tau {
                ""
            } else {
                " - it does NOT fit"
            }
        );
    }
    Ok(())
}

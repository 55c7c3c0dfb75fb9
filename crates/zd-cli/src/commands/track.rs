//! `zd track SCENARIO.toml [--json] [--csv FILE] [--plot FILE.svg]`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use serde::Serialize;
use zd_control::run::{Trace, TraceRow};
use zd_control::{run_closed_loop_observed, RunOptions, RunSummary, Tolerance, Verdict};
use zd_kinematics::stewart::StewartGeometry;
use zd_kinematics::SerialChain;
use zd_kinematics::Task;

use zd_cli::scenario::{Robot, Scenario};
use zd_plot::{self as plot, Panel, Series};

/// Arguments of `zd track`.
#[derive(Args)]
pub struct TrackArgs {
    /// The scenario file (TOML; see docs/tracking.md).
    scenario: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Write the traces of all runs as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Draw the first run (robot motion, actual and desired path) and every
    /// algorithm's error at the first tau, as SVG.
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Serialize)]
struct RunJson {
    algorithm: String,
    tau: f64,
    verdict: &'static str,
    warnings: Vec<String>,
    steps: Option<usize>,
    msste: Option<f64>,
    msste_orientation: Option<f64>,
    max_error: Option<f64>,
    actpu_ns: Option<f64>,
    median_ns: Option<f64>,
    p99_ns: Option<f64>,
    clamps: Option<u64>,
    damped_steps: Option<u64>,
    min_sigma: Option<f64>,
    h: Option<f64>,
    spectral_radius: Option<f64>,
    edge_of_range: Option<bool>,
    zero_unstable: Option<bool>,
    /// The servo gain the law made up for at the end (its estimate when
    /// the model identifies it online).
    servo_gain: Option<f64>,
    /// Per input: the command stream's largest speed, acceleration, jerk.
    peak_velocity: Option<Vec<f64>>,
    peak_acceleration: Option<Vec<f64>>,
    peak_jerk: Option<Vec<f64>>,
    /// Updates whose command the motion limits changed.
    limit_events: Option<u64>,
}

/// One run of the scenario: its summary, or the error it ended in.
struct Run {
    algorithm: String,
    tau: f64,
    outcome: std::result::Result<RunSummary, String>,
}

impl Run {
    fn verdict(&self) -> Verdict {
        self.outcome.as_ref().map_or(Verdict::Failed, |r| r.verdict)
    }

    fn warnings(&self) -> Vec<String> {
        match &self.outcome {
            Ok(r) => r.warnings.clone(),
            Err(e) => vec![format!("the run ended in an error: {e}")],
        }
    }

    fn json(&self) -> RunJson {
        let r = self.outcome.as_ref().ok();
        RunJson {
            algorithm: self.algorithm.to_string(),
            tau: self.tau,
            verdict: self.verdict().name(),
            warnings: self.warnings(),
            steps: r.map(|r| r.steps),
            msste: r.map(|r| r.msste),
            msste_orientation: r.map(|r| r.msste_orientation),
            max_error: r.map(|r| r.max_error),
            actpu_ns: r.map(|r| r.timing.mean_ns),
            median_ns: r.map(|r| r.timing.median_ns),
            p99_ns: r.map(|r| r.timing.p99_ns),
            clamps: r.map(|r| r.clamps),
            damped_steps: r.map(|r| r.damped_steps),
            min_sigma: r.map(|r| r.min_sigma).filter(|s| s.is_finite()),
            h: r.map(|r| r.gain.h),
            spectral_radius: r.map(|r| r.gain.spectral_radius),
            edge_of_range: r.map(|r| r.gain.edge_of_range),
            zero_unstable: r.map(|r| r.gain.zero_unstable),
            servo_gain: r.and_then(|r| r.servo_gain),
            peak_velocity: r.map(|r| r.peak_velocity.clone()),
            peak_acceleration: r.map(|r| r.peak_acceleration.clone()),
            peak_jerk: r.map(|r| r.peak_jerk.clone()),
            limit_events: r.map(|r| r.limit_events),
        }
    }
}

/// The failure exit (1): at least one run did not track. Its table is
/// already printed, so it carries no message of its own.
#[derive(Debug)]
pub struct RunsFailed;

impl std::fmt::Display for RunsFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a run did not track")
    }
}

impl std::error::Error for RunsFailed {}

/// Runs `zd track`.
pub fn run(args: TrackArgs) -> Result<()> {
    if let Some(p) = &args.plot {
        if p.extension().and_then(|e| e.to_str()) != Some("svg") {
            bail!("--plot {}: only .svg output is supported", p.display());
        }
    }
    let mut scenario = Scenario::load(&args.scenario)?;
    // Open the output files first: a missing or read-only folder fails now,
    // not after the runs.
    let mut csv = args.csv.as_deref().map(CsvSink::create).transpose()?;
    let plot_file = args
        .plot
        .as_deref()
        .map(|p| {
            std::fs::File::create(p).with_context(|| format!("--plot: cannot create {}", shown(p)))
        })
        .transpose()?;
    let runs = run_all(&mut scenario, csv.as_mut(), plot_file.is_some());
    // The results first, so that a failed write never loses them.
    if args.json {
        print_json(&scenario, &runs)?;
    } else {
        print_table(&scenario, &runs, scenario.tolerance());
    }
    if let Some(c) = csv {
        c.finish()?;
    }
    if let (Some(file), Some(path)) = (plot_file, &args.plot) {
        write_plot(&scenario, &runs, file, path)?;
    }
    if runs.iter().any(|r| r.verdict() == Verdict::Failed) {
        return Err(RunsFailed.into());
    }
    Ok(())
}

/// Every run of the scenario, streaming rows to the CSV and keeping a
/// decimated trace of the runs at the first τ when a plot is asked for.
fn run_all(scenario: &mut Scenario, mut csv: Option<&mut CsvSink>, plot: bool) -> Vec<Run> {
    let options = RunOptions {
        duration: scenario.duration,
        record_trace: false,
        tolerance: Some(scenario.tolerance()),
        plant: scenario.plant,
    };
    let first_tau = scenario.taus[0];
    let mut runs = Vec::new();
    for mut prepared in scenario.take_runs() {
        let (name, tau) = (prepared.algorithm.name().to_string(), prepared.tau);
        let mut keep = (plot && tau == first_tau).then(|| Decimator::new(options.duration / tau));
        let mut outcome = run_closed_loop_observed(
            prepared.tracker.as_mut(),
            &*scenario.path,
            &prepared.x0,
            options,
            &mut |row| {
                if let Some(c) = csv.as_deref_mut() {
                    c.row(&name, tau, row);
                }
                if let Some(d) = &mut keep {
                    d.push(row);
                }
            },
        )
        .map_err(|e| format!("{}: {e}", shown(&scenario.file)));
        if let (Some(d), Ok(r)) = (keep, &mut outcome) {
            r.trace = Some(d.trace);
        }
        runs.push(Run {
            algorithm: name,
            tau,
            outcome,
        });
    }
    runs
}

fn print_json(scenario: &Scenario, runs: &[Run]) -> Result<()> {
    let tolerance = scenario.tolerance();
    let rows: Vec<RunJson> = runs.iter().map(Run::json).collect();
    println!(
        "{}",
        serde_json::to_string_pretty(&serde_json::json!({
            "scenario": shown(&scenario.file),
            "tolerance": tolerance.position,
            "tolerance_rad": tolerance.orientation,
            "plant": scenario.plant.to_string(),
            "model": scenario.model.to_string(),
            "limits": limits_shown(scenario),
            "start_ramp": scenario.start_ramp,
            "warnings": scenario.warnings(),
            "runs": rows,
        }))?
    );
    Ok(())
}

fn write_plot(
    scenario: &Scenario,
    runs: &[Run],
    mut file: std::fs::File,
    path: &Path,
) -> Result<()> {
    let drawn: Vec<RunSummary> = runs
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok())
        .filter(|r| r.trace.is_some())
        .cloned()
        .collect();
    if drawn.is_empty() {
        bail!("--plot: no run at the first tau finished; nothing to draw");
    }
    let svg = figure(scenario, &drawn)?;
    std::io::Write::write_all(&mut file, svg.as_bytes())
        .with_context(|| format!("--plot: writing {}", shown(path)))
}

fn print_table(scenario: &Scenario, runs: &[Run], tolerance: Tolerance) {
    println!("{}", scenario.describe());
    let ori = scenario.task() == Task::Pose;
    print!("tolerance {:.3e} m", tolerance.position);
    if ori {
        print!(", {:.3e} rad", tolerance.orientation);
    }
    println!(" (steady-state window, the second half of the run)");
    println!("plant: {}; model: {}", scenario.plant, scenario.model);
    println!("limits: {}", limits_shown(scenario));
    for w in scenario.warnings() {
        println!("warning: {w}");
    }
    print!(
        "{:<10} {:>9} {:>9} {:>12} {:>12}",
        "algorithm", "tau (ms)", "verdict", "MSSTE (m)", "max err (m)"
    );
    if ori {
        print!(" {:>12}", "MSSTE (rad)");
    }
    println!(
        " {:>11} {:>10} {:>10} {:>7} {:>7} {:>10}",
        "ACTPU (us)", "median", "p99", "clamps", "damped", "min sigma"
    );
    for run in runs {
        print!(
            "{:<10} {:>9} {:>9}",
            run.algorithm,
            run.tau * 1e3,
            run.verdict().name()
        );
        let Ok(r) = &run.outcome else {
            println!(" (ended in an error)");
            continue;
        };
        print!(" {:>12.3e} {:>12.3e}", r.msste, r.max_error);
        if ori {
            print!(" {:>12.3e}", r.msste_orientation);
        }
        // The smallest scaled sigma_min of the task Jacobian (a Stewart
        // platform does not measure it: "-").
        let sigma = if r.min_sigma.is_finite() {
            format!("{:.3e}", r.min_sigma)
        } else {
            "-".into()
        };
        println!(
            " {:>11.3} {:>10.3} {:>10.3} {:>7} {:>7} {:>10}",
            r.timing.mean_ns * 1e-3,
            r.timing.median_ns * 1e-3,
            r.timing.p99_ns * 1e-3,
            r.clamps,
            r.damped_steps,
            sigma
        );
    }
    if scenario.motion.is_some() {
        print_peaks(scenario, runs);
    }
    if matches!(
        scenario.model.servo_gain,
        Some(zd_core::ServoGain::Estimate(_))
    ) {
        for run in runs {
            if let Ok(RunSummary {
                servo_gain: Some(kp),
                ..
            }) = &run.outcome
            {
                println!(
                    "{} at tau = {} s: servo gain estimated {kp:.6}",
                    run.algorithm, run.tau
                );
            }
        }
    }
    for run in runs {
        for w in run.warnings() {
            println!("warning: {} at tau = {} s: {w}", run.algorithm, run.tau);
        }
    }
}

/// The motion limits and the start ramp in words.
fn limits_shown(scenario: &Scenario) -> String {
    let mut parts = Vec::new();
    if let Some(m) = &scenario.motion {
        let named = [
            ("velocity", &m.velocity),
            ("acceleration", &m.acceleration),
            ("jerk", &m.jerk),
        ];
        let given: Vec<&str> = named
            .iter()
            .filter(|(_, v)| v.iter().any(|x| x.is_finite()))
            .map(|(n, _)| *n)
            .collect();
        parts.push(format!("{} ({})", given.join(", "), m.policy));
    }
    if scenario.start_ramp > 0.0 {
        parts.push(format!("start ramp {} s", scenario.start_ramp));
    }
    if parts.is_empty() {
        "none".into()
    } else {
        parts.join("; ")
    }
}

/// Per run: the limit events and the largest ratio of each peak to its limit.
fn print_peaks(scenario: &Scenario, runs: &[Run]) {
    let Some(m) = &scenario.motion else { return };
    let ratio = |peaks: &[f64], limits: &[f64]| {
        peaks
            .iter()
            .zip(limits)
            .map(|(p, l)| p / l)
            .fold(0.0f64, f64::max)
    };
    for run in runs {
        if let Ok(r) = &run.outcome {
            println!(
                "{} at tau = {} s: {} limit events; peak/limit velocity {:.3}, acceleration {:.3}, jerk {:.3}",
                run.algorithm,
                run.tau,
                r.limit_events,
                ratio(&r.peak_velocity, &m.velocity),
                ratio(&r.peak_acceleration, &m.acceleration),
                ratio(&r.peak_jerk, &m.jerk),
            );
        }
    }
}

/// The CSV trace of every run, streamed to its file row by row.
struct CsvSink {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    header: bool,
    error: Option<std::io::Error>,
}

impl CsvSink {
    fn create(path: &Path) -> Result<Self> {
        let file = std::fs::File::create(path)
            .with_context(|| format!("--csv: cannot create {}", shown(path)))?;
        Ok(Self {
            path: path.to_path_buf(),
            out: std::io::BufWriter::new(file),
            header: false,
            error: None,
        })
    }

    fn row(&mut self, algorithm: &str, tau: f64, row: &TraceRow<'_>) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.write_row(algorithm, tau, row) {
            self.error = Some(e);
        }
    }

    fn write_row(&mut self, algorithm: &str, tau: f64, row: &TraceRow<'_>) -> std::io::Result<()> {
        use std::io::Write;
        if !self.header {
            self.header = true;
            write!(self.out, "algorithm,tau,")?;
            zd_control::run::csv_header(&mut self.out, row.input.len())?;
        }
        write!(self.out, "{algorithm},{tau},")?;
        row.write_csv(&mut self.out)
    }

    fn finish(mut self) -> Result<()> {
        use std::io::Write;
        let flushed = self.out.flush();
        match self.error.take().map_or(flushed, Err) {
            Ok(()) => Ok(()),
            Err(e) => Err(anyhow::anyhow!("--csv: writing {}: {e}", shown(&self.path))),
        }
    }
}

/// Keeps about [`Decimator::ROWS`] rows of a run for a plot: every
/// `stride`-th row, with the largest error of the rows it stands for.
struct Decimator {
    stride: usize,
    worst: f64,
    trace: Trace,
}

impl Decimator {
    /// Rows a plot keeps per run (more than a screen's pixels across).
    const ROWS: f64 = 4000.0;

    fn new(steps: f64) -> Self {
        Self {
            stride: ((steps / Self::ROWS).ceil() as usize).max(1),
            worst: 0.0,
            trace: Trace::default(),
        }
    }

    fn push(&mut self, row: &TraceRow<'_>) {
        self.worst = self.worst.max(row.position_error);
        if row.step.is_multiple_of(self.stride) {
            self.trace.push(&TraceRow {
                position_error: self.worst,
                ..*row
            });
            self.worst = 0.0;
        }
    }
}

fn shown(p: &Path) -> String {
    p.display().to_string().escape_debug().to_string()
}

/// The paper's Fig. 1 (serial arms) or Fig. 2 (Stewart platform) for the
/// first run, beside the error over time of every algorithm at the first τ.
fn figure(scenario: &Scenario, runs: &[RunSummary]) -> Result<String> {
    let run = &runs[0];
    let trace = run.trace.as_ref().context("no trace recorded")?;
    let left = match &scenario.robot {
        Robot::Serial { chain, task, .. } => arm_panel(chain, *task, run, trace)?,
        Robot::Stewart { geometry, .. } => stewart_panel(geometry, run, trace),
    };
    let mut panels = vec![left];
    if let Robot::Stewart { .. } = &scenario.robot {
        panels.push(legs_panel(run, trace));
    }
    panels.push(error_panel(runs, run.tau));
    Ok(plot::render(&panels))
}

const COLORS: [&str; 6] = [
    "#d62728", "#ff7f0e", "#2ca02c", "#1f77b4", "#9467bd", "#8c564b",
];

/// The arm at 24 instants with the actual and desired tip paths (top view for spatial arms).
fn arm_panel(chain: &SerialChain, task: Task, run: &RunSummary, trace: &Trace) -> Result<Panel> {
    let mut data = chain.data();
    let n = trace.dof;
    let rows = trace.times.len();
    let mut series = Vec::new();
    for k in (0..rows).step_by((rows / 24).max(1)) {
        chain.forward_kinematics(&mut data, &trace.thetas[k * n..(k + 1) * n])?;
        let mut pts = vec![[0.0, 0.0]];
        for j in 0..chain.joints().len() {
            if let Some(iso) = data.joint_isometry(j) {
                pts.push([iso.translation.x, iso.translation.y]);
            }
        }
        let tip = data.tip_position();
        pts.push([tip.x, tip.y]);
        series.push(Series {
            points: pts,
            color: "#9a9a9a",
            dash: "",
            width: 1.0,
            label: if series.is_empty() {
                "arm".into()
            } else {
                String::new()
            },
            dots: true,
        });
    }
    let xy = |v: &[f64]| {
        (0..rows)
            .map(|k| [v[3 * k], v[3 * k + 1]])
            .collect::<Vec<_>>()
    };
    series.extend(paths(xy(&trace.desired), xy(&trace.actual)));
    let view = if task == Task::Planar {
        ""
    } else {
        " (top view)"
    };
    Ok(Panel {
        title: format!(
            "{} at tau = {} ms: arm and tip path{view}",
            run.algorithm,
            run.tau * 1e3
        ),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        equal_aspect: true,
        series,
    })
}

fn paths(desired: Vec<[f64; 2]>, actual: Vec<[f64; 2]>) -> [Series; 2] {
    [
        Series {
            points: desired,
            color: "#d62728",
            dash: "6 4",
            width: 2.0,
            label: "desired".into(),
            dots: false,
        },
        Series {
            points: actual,
            color: "#1f77b4",
            dash: "2 3",
            width: 2.0,
            label: "actual".into(),
            dots: false,
        },
    ]
}

/// An oblique view of the platform (base, legs and platform at the start
/// and at the end) and of the desired and actual 3-D paths.
fn stewart_panel(geometry: &StewartGeometry, run: &RunSummary, trace: &Trace) -> Panel {
    // Oblique projection: x right, y receding at 30°, z up (exaggerated ×4 so the path's height shows).
    let proj = |p: [f64; 3]| {
        [
            p[0] + 0.5 * p[1] * 0.866,
            4.0 * (p[2] - 1.0) + 0.5 * p[1] * 0.5,
        ]
    };
    let rows = trace.times.len();
    let pt = |v: &[f64], k: usize| [v[3 * k], v[3 * k + 1], v[3 * k + 2]];
    let desired = (0..rows).map(|k| proj(pt(&trace.desired, k))).collect();
    let actual = (0..rows).map(|k| proj(pt(&trace.actual, k))).collect();
    let mut series: Vec<Series> = paths(desired, actual).into();
    let ring = |pts: Vec<[f64; 2]>, color: &'static str, label: &str| Series {
        points: pts,
        color,
        dash: "",
        width: 1.0,
        label: label.into(),
        dots: true,
    };
    let base: Vec<[f64; 2]> = geometry
        .base_anchors()
        .iter()
        .chain(std::iter::once(&geometry.base_anchors()[0]))
        .map(|a| proj([a.x, a.y, 1.0 - 0.05]))
        .collect();
    series.push(ring(base, "#555555", "base (lowered for view)"));
    for (k, label) in [(0, "platform at t = 0"), (rows - 1, "platform at the end")] {
        let p = pt(&trace.actual, k);
        let ring_pts: Vec<[f64; 2]> = geometry
            .platform_anchors()
            .iter()
            .chain(std::iter::once(&geometry.platform_anchors()[0]))
            .map(|b| proj([p[0] + b.x, p[1] + b.y, p[2]]))
            .collect();
        series.push(ring(
            ring_pts,
            if k == 0 { "#9a9a9a" } else { "#2ca02c" },
            label,
        ));
    }
    Panel {
        title: format!(
            "{} at tau = {} ms: platform path (oblique view, z x4)",
            run.algorithm,
            run.tau * 1e3
        ),
        x_label: "x + 0.43 y (m)".into(),
        y_label: "4 (z - 1) + 0.25 y (m)".into(),
        equal_aspect: true,
        series,
    }
}

/// The six leg lengths over time.
fn legs_panel(run: &RunSummary, trace: &Trace) -> Panel {
    let series = (0..6)
        .map(|leg| Series {
            points: trace
                .times
                .iter()
                .enumerate()
                .map(|(k, t)| [*t, trace.thetas[k * 6 + leg]])
                .collect(),
            color: COLORS[leg],
            dash: "",
            width: 1.2,
            label: format!("leg {}", leg + 1),
            dots: false,
        })
        .collect();
    Panel {
        title: format!("{}: leg lengths", run.algorithm),
        x_label: "t (s)".into(),
        y_label: "l (m)".into(),
        equal_aspect: false,
        series,
    }
}

/// log10 of the position error over time, one curve per algorithm at `tau`.
fn error_panel(runs: &[RunSummary], tau: f64) -> Panel {
    let series = runs
        .iter()
        .filter(|r| r.tau == tau)
        .enumerate()
        .filter_map(|(i, r)| {
            let tr = r.trace.as_ref()?;
            // Thin long traces to about 4000 points, keeping each window's largest error.
            let chunk = (tr.errors.len() / 4000).max(1);
            let points = tr
                .times
                .chunks(chunk)
                .zip(tr.errors.chunks(chunk))
                .map(|(t, e)| [t[0], e.iter().fold(0.0f64, |m, v| m.max(*v))])
                .filter(|q| q[1] > 0.0)
                .map(|q| [q[0], q[1].log10()])
                .collect();
            Some(Series {
                points,
                color: COLORS[i % COLORS.len()],
                dash: "",
                width: 1.5,
                label: format!("{} (MSSTE {:.2e} m)", r.algorithm, r.msste),
                dots: false,
            })
        })
        .collect();
    Panel {
        title: format!("tracking error at tau = {} ms", tau * 1e3),
        x_label: "t (s)".into(),
        y_label: "log10 position error (m)".into(),
        equal_aspect: false,
        series,
    }
}

//! `zd track SCENARIO.toml [--json] [--csv FILE] [--plot FILE.png|FILE.svg] [--plot-run ALGORITHM@TAU] [--html FILE]`.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use zd_control::run::{Trace, TraceRow};
use zd_control::{RunSummary, Tolerance, Verdict};
use zd_kinematics::Task;

use super::{outputs, track_plot};
use zd_scenario::report::replay::{Frames, Recorder};
use zd_scenario::report::track::{limits_shown, report_json, run_one, run_options, Run};
use zd_scenario::scenario::{shown, Scenario};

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
    /// Draw a run (the tip's path in a top and a side view, its inputs
    /// against their limits) and every algorithm's error at its tau, as PNG
    /// or SVG by the file's extension.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// The run --plot draws, as ALGORITHM@TAU (ZD-III@0.001); default: the
    /// first algorithm at the first tau.
    #[arg(long, value_name = "ALGORITHM@TAU", requires = "plot")]
    plot_run: Option<String>,
    /// Write the replay page: one self-contained HTML file with the robot
    /// in 3-D, the paths and every run's error on one time slider
    /// (docs/replay.md).
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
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
        zd_plot::Format::from_path(p).map_err(|e| anyhow::anyhow!("--plot: {e}"))?;
    }
    let choice = args
        .plot_run
        .as_deref()
        .map(track_plot::parse_plot_run)
        .transpose()?;
    let mut scenario = Scenario::load(&args.scenario)?;
    let drawn = track_plot::chosen(&scenario, choice.as_ref())?;
    if let Some(p) = &args.html {
        zd_scenario::report::replay::check_page_path("--html", p)?;
    }
    if args.html.is_some() && !zd_replay::has_viewer() {
        zd_replay::page("", &serde_json::Value::Null)
            .map_err(|e| anyhow::anyhow!("--html: {e}"))?;
    }
    let outputs: Vec<(&str, &Path)> = [
        ("--csv", &args.csv),
        ("--plot", &args.plot),
        ("--html", &args.html),
    ]
    .into_iter()
    .filter_map(|(flag, p)| p.as_deref().map(|p| (flag, p)))
    .collect();
    outputs::check_distinct(&scenario.input_files(), &outputs)?;
    // Open the output files first: a missing or read-only folder fails now,
    // not after the runs.
    let mut csv = args
        .csv
        .as_deref()
        .map(|p| CsvSink::create(p, &scenario))
        .transpose()?;
    let plot = args
        .plot
        .as_deref()
        .map(|p| outputs::Staged::create("--plot", p))
        .transpose()?
        .map(|(staged, _)| staged);
    let html = args
        .html
        .as_deref()
        .map(|p| outputs::Staged::create("--html", p))
        .transpose()?;
    let plot_tau = plot.is_some().then_some(drawn.1);
    let (runs, frames) = run_all(&mut scenario, csv.as_mut(), plot_tau, html.is_some());
    // The results first, so that a failed write never loses them.
    if args.json {
        print_json(&scenario, &runs)?;
    } else {
        print_table(&scenario, &runs, scenario.tolerance())?;
    }
    if let (Some(c), Some(path)) = (csv, &args.csv) {
        c.finish()?;
        eprintln!("wrote {}", shown(path));
    }
    if let (Some(staged), Some(path)) = (plot, &args.plot) {
        if write_plot(&scenario, &runs, &drawn, staged.path())? {
            staged.commit()?;
            eprintln!("wrote {}", shown(path));
        }
    }
    if let (Some((staged, mut file)), Some(path)) = (html, &args.html) {
        let kept: Vec<_> = runs.iter().zip(frames).collect();
        let page = zd_scenario::report::replay::html(&scenario, &kept)?;
        std::io::Write::write_all(&mut file, page.as_bytes())
            .map_err(|e| anyhow::anyhow!("--html: cannot write {}: {e}", shown(path)))?;
        drop(file);
        staged.commit()?;
        eprintln!("wrote {} ({} bytes)", shown(path), page.len());
    }
    if runs.iter().any(|r| r.verdict() == Verdict::Failed) {
        return Err(RunsFailed.into());
    }
    Ok(())
}

/// Every run of the scenario, streaming rows to the CSV, keeping a
/// decimated trace of the runs at the first τ when a plot is asked for,
/// and each run's frames when a replay is.
fn run_all(
    scenario: &mut Scenario,
    mut csv: Option<&mut CsvSink>,
    plot_tau: Option<f64>,
    replay: bool,
) -> (Vec<Run>, Vec<Frames>) {
    let options = run_options(scenario);
    let mut runs = Vec::new();
    let mut kept = Vec::new();
    let prepared_runs = scenario.take_runs();
    let total: u64 = prepared_runs
        .iter()
        .map(|p| (options.duration / p.tau).round() as u64 + 1)
        .sum();
    let mut bar = Progress::new(total, total - prepared_runs.len() as u64);
    for prepared in prepared_runs {
        let (name, tau) = (prepared.algorithm.name().to_string(), prepared.tau);
        bar.set_message(format!("{name} at tau = {tau} s"));
        let start = bar.position();
        let mut keep = (plot_tau == Some(tau)).then(|| Decimator::new(options.duration / tau));
        let mut frames = replay.then(|| Recorder::new(options.duration, tau));
        let mut run = run_one(scenario, prepared, options, &mut |row| {
            if let Some(c) = csv.as_deref_mut() {
                c.row(&name, tau, row);
            }
            if let Some(d) = &mut keep {
                d.push(row);
            }
            if let Some(f) = &mut frames {
                f.push(row);
            }
            if row.step % PROGRESS_STRIDE == 0 {
                bar.set_position(start + row.step as u64);
            }
            std::ops::ControlFlow::Continue(())
        });
        if let (Some(d), Ok(r)) = (keep, &mut run.outcome) {
            r.trace = Some(d.trace);
        }
        bar.set_position(start + (options.duration / tau).round() as u64 + 1);
        runs.push(run);
        kept.push(frames.map(Recorder::finish).unwrap_or_default());
    }
    bar.finish_and_clear();
    (runs, kept)
}

/// Steps between two updates of the progress bar.
const PROGRESS_STRIDE: usize = 4096;

/// Progress on stderr over `total` steps: a bar on a terminal for runs of
/// more than about a second (half a million steps); into a pipe or a log,
/// for runs of more than a million steps, a line every five seconds;
/// nothing otherwise.
enum Progress {
    Bar(zd_scenario::progress::ProgressBar),
    Lines(LineProgress),
}

/// The lines of [`Progress`] into a pipe.
struct LineProgress {
    total: u64,
    position: u64,
    message: String,
    started: std::time::Instant,
    last: std::time::Instant,
}

impl Progress {
    /// Over `total` instants, which are `updates` updates.
    fn new(total: u64, updates: u64) -> Self {
        let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
        if !terminal {
            let now = std::time::Instant::now();
            return Progress::Lines(LineProgress {
                total: if updates > 1_000_000 { total } else { 0 },
                position: 0,
                message: String::new(),
                started: now,
                last: now,
            });
        }
        if total < 500_000 {
            return Progress::Bar(zd_scenario::progress::ProgressBar::hidden());
        }
        Progress::Bar(zd_scenario::progress::bar(total, "zd track"))
    }

    fn set_message(&mut self, message: String) {
        match self {
            Progress::Bar(b) => b.set_message(message),
            Progress::Lines(l) => l.message = message,
        }
    }

    fn position(&self) -> u64 {
        match self {
            Progress::Bar(b) => b.position(),
            Progress::Lines(l) => l.position,
        }
    }

    fn set_position(&mut self, position: u64) {
        match self {
            Progress::Bar(b) => b.set_position(position),
            Progress::Lines(l) => l.set_position(position),
        }
    }

    fn finish_and_clear(&self) {
        if let Progress::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}

impl LineProgress {
    /// A line when five seconds have passed since the last (runs of more
    /// than a million steps only).
    fn set_position(&mut self, position: u64) {
        self.position = position;
        if self.total == 0 || self.last.elapsed() < std::time::Duration::from_secs(5) {
            return;
        }
        self.last = std::time::Instant::now();
        let done = position as f64 / self.total as f64;
        let elapsed = self.started.elapsed().as_secs_f64();
        let left = if done > 0.0 {
            elapsed * (1.0 - done) / done
        } else {
            0.0
        };
        eprintln!(
            "zd track: {:.0}% ({}), {elapsed:.0} s, about {left:.0} s left",
            100.0 * done,
            self.message
        );
    }
}

fn print_json(scenario: &Scenario, runs: &[Run]) -> Result<()> {
    outln!(
        "{}",
        serde_json::to_string_pretty(&report_json(scenario, runs))?
    );
    Ok(())
}

/// Draws the chosen run into `path` (or, when it ended in an error, the
/// first that finished at its τ, or at all, saying so on stderr); false
/// when no run finished, so that there is nothing to draw and no file.
fn write_plot(
    scenario: &Scenario,
    runs: &[Run],
    drawn: &(String, f64),
    path: &Path,
) -> Result<bool> {
    let finished: Vec<RunSummary> = runs
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok())
        .filter(|r| r.trace.is_some())
        .cloned()
        .collect();
    let chosen = finished
        .iter()
        .find(|r| r.algorithm == drawn.0 && r.tau == drawn.1)
        .or_else(|| finished.iter().find(|r| r.tau == drawn.1))
        .or_else(|| finished.first());
    let Some(run) = chosen else {
        eprintln!("--plot: no run finished; nothing to draw, no file written");
        return Ok(false);
    };
    if run.algorithm != drawn.0 || run.tau != drawn.1 {
        eprintln!(
            "--plot: the run {}@{} ended in an error; drawing {}@{} instead",
            drawn.0, drawn.1, run.algorithm, run.tau
        );
    }
    let figure = track_plot::figure(scenario, &finished, run)?;
    zd_plot::write(&figure, path).map_err(|e| anyhow::anyhow!("--plot: {e}"))?;
    Ok(true)
}

/// The lines above the table: the scenario, tolerance, plant and limits.
fn print_preamble(scenario: &Scenario, tolerance: Tolerance, ori: bool) -> Result<()> {
    outln!("{}", scenario.describe());
    out!("tolerance {:.3e} m", tolerance.position);
    if ori {
        out!(", {:.3e} rad", tolerance.orientation);
    }
    outln!(" (steady-state window, the second half of the run)");
    outln!("plant: {}; model: {}", scenario.plant, scenario.model);
    outln!("limits: {}", limits_shown(scenario));
    if scenario.redundancy.is_active() {
        outln!("redundancy: {}", redundancy_shown(&scenario.redundancy));
    }
    for w in scenario.warnings() {
        outln!("warning: {w}");
    }
    for n in scenario.notes() {
        outln!("note: {n}");
    }
    Ok(())
}

/// The secondary objectives in words.
fn redundancy_shown(r: &zd_control::Redundancy) -> String {
    let mut parts = Vec::new();
    if r.posture > 0.0 {
        parts.push(format!("posture at {} /s", r.posture));
    }
    if r.limit_avoidance > 0.0 {
        parts.push(format!(
            "limit avoidance at {} /s within {} of each range",
            r.limit_avoidance, r.limit_margin
        ));
    }
    if r.manipulability > 0.0 {
        parts.push(format!("manipulability at {} rad/s", r.manipulability));
    }
    parts.join(", ")
}

/// Per run of a serial arm on a periodic path: the drift over the last
/// period and the joint that came closest to a limit.
fn print_inputs(scenario: &Scenario, runs: &[Run]) -> Result<()> {
    let names = scenario.input_names();
    if let Some(note) = scenario.cycle_note() {
        outln!("{note}");
    }
    for run in runs {
        let Ok(r) = &run.outcome else { continue };
        let Some(drift) = r.cycle_drift else { continue };
        let closest = r
            .min_limit_distance
            .iter()
            .enumerate()
            .filter(|(_, d)| d.is_finite())
            .min_by(|a, b| a.1.total_cmp(b.1));
        out!(
            "{} at tau = {} s: cycle drift {drift:.3e}",
            run.algorithm,
            run.tau
        );
        match closest {
            Some((i, d)) => outln!(", closest to a limit {d:.3e} ({})", names[i]),
            None => outln!(),
        }
    }
    Ok(())
}

fn print_table(scenario: &Scenario, runs: &[Run], tolerance: Tolerance) -> Result<()> {
    let ori = scenario.task() == Task::Pose;
    print_preamble(scenario, tolerance, ori)?;
    print_header(ori)?;
    for run in runs {
        print_row(run, ori)?;
    }
    print_inputs(scenario, runs)?;
    if scenario.motion.is_some() {
        print_peaks(scenario, runs)?;
    }
    let estimates = matches!(
        scenario.model.servo_gain,
        Some(zd_core::ServoGain::Estimate(_))
    ) || matches!(
        scenario.model.second_order,
        Some(zd_core::SecondOrderModel::Identified(_))
    );
    if estimates {
        print_estimates(runs)?;
    }
    for run in runs {
        for w in run.warnings() {
            outln!("warning: {} at tau = {} s: {w}", run.algorithm, run.tau);
        }
    }
    Ok(())
}

/// The table's column titles (the orientation's MSSTE for a pose task).
fn print_header(ori: bool) -> Result<()> {
    out!(
        "{:<10} {:>9} {:>9} {:>12} {:>12}",
        "algorithm",
        "tau (ms)",
        "verdict",
        "MSSTE (m)",
        "max err (m)"
    );
    if ori {
        out!(" {:>12}", "MSSTE (rad)");
    }
    outln!(
        " {:>11} {:>10} {:>10} {:>7} {:>7} {:>10}",
        "ACTPU (us)",
        "median",
        "p99",
        "clamps",
        "damped",
        "min sigma"
    );
    Ok(())
}

/// One run's row of the table.
fn print_row(run: &Run, ori: bool) -> Result<()> {
    out!(
        "{:<10} {:>9} {:>9}",
        run.algorithm,
        zd_control::run::number_shown(run.tau * 1e3),
        run.verdict().name()
    );
    let Ok(r) = &run.outcome else {
        outln!(" (ended in an error)");
        return Ok(());
    };
    out!(" {:>12.3e} {:>12.3e}", r.msste, r.max_error);
    if ori {
        out!(" {:>12.3e}", r.msste_orientation);
    }
    // The smallest scaled sigma_min of the task Jacobian (a Stewart
    // platform does not measure it: "-").
    let sigma = if r.min_sigma.is_finite() {
        format!("{:.3e}", r.min_sigma)
    } else {
        "-".into()
    };
    outln!(
        " {:>11.3} {:>10.3} {:>10.3} {:>7} {:>7} {:>10}",
        r.timing.mean_ns * 1e-3,
        r.timing.median_ns * 1e-3,
        r.timing.p99_ns * 1e-3,
        r.clamps,
        r.damped_steps,
        sigma
    );
    Ok(())
}

/// Per run, the servo gain the law estimated ("not identified" when no
/// estimate was accepted), or the second-order servo it identified.
fn print_estimates(runs: &[Run]) -> Result<()> {
    for run in runs {
        if let Ok(RunSummary { identified, .. }) = &run.outcome {
            if !identified.is_empty() {
                let fits: Vec<String> = identified
                    .iter()
                    .map(|f| match f {
                        Some(f) => format!("{:.4e}", f.arx.steady_gain()),
                        None => "not identified".into(),
                    })
                    .collect();
                outln!(
                    "{} at tau = {} s: second-order servo identified, steady gain per joint {} (the fraction of the gap the identified servo closes per step in steady motion, (b0 + b1)/(2 + a1 - b0) of its difference equation)",
                    run.algorithm,
                    run.tau,
                    fits.join(", ")
                );
                continue;
            }
        }
        if let Ok(RunSummary { servo_gain, .. }) = &run.outcome {
            let gain = servo_gain.map_or("not identified".to_string(), |kp| {
                format!("estimated {kp:.6}")
            });
            outln!(
                "{} at tau = {} s: servo gain {gain}",
                run.algorithm,
                run.tau
            );
        }
    }
    Ok(())
}

/// Per run: the limit events (under `qp`, the steps a bound was active
/// on and those it kept from meeting the task) and the largest ratio of
/// each peak to its limit.
fn print_peaks(scenario: &Scenario, runs: &[Run]) -> Result<()> {
    let Some(m) = &scenario.motion else {
        return Ok(());
    };
    // The largest peak over its limit; "-" where no input has the limit.
    let ratio = |peaks: &[f64], limits: &[f64]| {
        if limits.iter().all(|l| l.is_infinite()) {
            return "-".to_string();
        }
        short_ratio(worst_ratio(peaks, limits).map_or(0.0, |(_, r)| r.max(0.0)))
    };
    let names = scenario.input_names();
    let units = input_units(scenario);
    let qp = m.policy == zd_core::MotionPolicy::Qp;
    for run in runs {
        if let Ok(r) = &run.outcome {
            let events = if qp {
                format!(
                    "a bound active on {} of {} steps, {} of them short of the task",
                    r.bound_steps, r.steps, r.broken_steps
                )
            } else {
                format!("{} limit events", r.limit_events)
            };
            outln!(
                "{} at tau = {} s: {events}; peak/limit velocity {}, acceleration {}, jerk {}",
                run.algorithm,
                run.tau,
                ratio(&r.peak_velocity, &m.velocity),
                ratio(&r.peak_acceleration, &m.acceleration),
                ratio(&r.peak_jerk, &m.jerk),
            );
            for (what, per, peaks, limits) in [
                ("velocity", "/s", &r.peak_velocity, &m.velocity),
                (
                    "acceleration",
                    "/s^2",
                    &r.peak_acceleration,
                    &m.acceleration,
                ),
                ("jerk", "/s^3", &r.peak_jerk, &m.jerk),
            ] {
                let named = Named {
                    what,
                    per,
                    names: &names,
                    units: &units,
                };
                broken_limit(run, qp, &named, peaks, limits)?;
            }
        }
    }
    Ok(())
}

/// The unit of each input's position: `m` for a prismatic joint or a leg,
/// `rad` otherwise.
fn input_units(scenario: &Scenario) -> Vec<&'static str> {
    match &scenario.robot {
        zd_scenario::scenario::Robot::Serial { chain, .. } => chain
            .actuated_joints()
            .map(|j| match j.kind {
                zd_kinematics::serial::JointKind::Prismatic => "m",
                _ => "rad",
            })
            .collect(),
        zd_scenario::scenario::Robot::Stewart { .. } => vec!["m"; 6],
    }
}

/// A limit's name, the unit its rate adds (`/s^2`), and the inputs' names
/// and units, for a warning.
struct Named<'a> {
    what: &'a str,
    per: &'a str,
    names: &'a [String],
    units: &'a [&'static str],
}

/// A warning when a command broke a limit anyway (limits that conflict:
/// a scaled step cannot meet a jerk bound that a velocity bound forces),
/// with the ratio and the peak and limit themselves (a ratio of 1e6 may be
/// an overshoot of 2e-6 over a limit of 1e-12). The advice to try `qp` is
/// for the other policies.
fn broken_limit(run: &Run, qp: bool, n: &Named<'_>, peaks: &[f64], limits: &[f64]) -> Result<()> {
    // More than rounding (0.1 %) over the limit.
    if let Some((i, r)) = worst_ratio(peaks, limits).filter(|(_, r)| *r > 1.001) {
        let unit = format!("{}{}", n.units.get(i).copied().unwrap_or(""), n.per);
        let advice = if qp {
            "the QP could not hold every bound at once, or held this one only to its solver's tolerance"
        } else {
            "limits that conflict, or a policy that does not hold them together: try \"qp\""
        };
        outln!(
            "warning: {} at tau = {} s: the commands' {} reached {} times its limit on {} (peak {:.4e} {unit}, limit {:.4e} {unit}, over by {:.4e} {unit}; {advice})",
            run.algorithm,
            run.tau,
            n.what,
            short_ratio(r),
            n.names.get(i).map_or("an input", |n| n.as_str()),
            peaks[i],
            limits[i],
            peaks[i] - limits[i],
        );
    }
    Ok(())
}

/// A ratio for a message: three decimals below 1000, else 4 significant
/// digits in e-notation.
fn short_ratio(r: f64) -> String {
    if r < 1e3 {
        format!("{r:.3}")
    } else {
        format!("{r:.3e}")
    }
}

/// The input whose peak is the largest multiple of its limit, and that multiple.
fn worst_ratio(peaks: &[f64], limits: &[f64]) -> Option<(usize, f64)> {
    peaks
        .iter()
        .zip(limits)
        .enumerate()
        .map(|(i, (p, l))| (i, p / l))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// The CSV trace of every run, streamed to its file row by row through
/// the csv crate: `algorithm,tau,t`, the inputs by name (the URDF's joint
/// names, or `leg1..leg6`), the actual and desired position and the error,
/// for a pose task the actual and desired rotation vectors and the
/// orientation error, then `damped` (0/1), `clamped` (inputs clamped), the
/// update's `status` (`zd_control::StepStatus::name`, empty on the last
/// row) and the command each input was sent (`command_<name>`, empty on
/// the last row).
struct CsvSink {
    path: PathBuf,
    staged: outputs::Staged,
    out: csv::Writer<std::fs::File>,
    pose: bool,
    /// Whether the scenario has collision constraints (a `min_distance`
    /// column after `status`).
    collision: bool,
    /// How many inputs (and command columns).
    inputs: usize,
    header: Vec<String>,
    float: ryu::Buffer,
    error: Option<csv::Error>,
}

impl CsvSink {
    fn create(path: &Path, scenario: &Scenario) -> Result<Self> {
        let (staged, file) = outputs::Staged::create("--csv", path)?;
        let pose = scenario.task() == Task::Pose;
        let mut header: Vec<String> = ["algorithm", "tau", "t"].map(String::from).to_vec();
        header.extend(scenario.input_names());
        header.extend(["x", "y", "z", "x_d", "y_d", "z_d", "error"].map(String::from));
        if pose {
            header.extend(
                [
                    "rx",
                    "ry",
                    "rz",
                    "rx_d",
                    "ry_d",
                    "rz_d",
                    "orientation_error",
                ]
                .map(String::from),
            );
        }
        header.extend(["damped", "clamped", "status"].map(String::from));
        let collision = scenario.collision.is_some();
        if collision {
            header.push("min_distance".into());
        }
        header.extend(
            scenario
                .input_names()
                .iter()
                .map(|n| format!("command_{n}")),
        );
        Ok(Self {
            inputs: scenario.input_names().len(),
            staged,
            path: path.to_path_buf(),
            out: csv::Writer::from_writer(file),
            pose,
            collision,
            header,
            float: ryu::Buffer::new(),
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

    fn write_row(&mut self, algorithm: &str, tau: f64, row: &TraceRow<'_>) -> csv::Result<()> {
        if !self.header.is_empty() {
            self.out.write_record(&self.header)?;
            self.header.clear();
        }
        self.out.write_field(algorithm)?;
        let values = [tau, row.time]
            .into_iter()
            .chain(row.input.iter().copied())
            .chain(row.position.iter().copied())
            .chain(row.desired.position.iter().copied())
            .chain(std::iter::once(row.position_error));
        for v in values {
            self.out.write_field(self.float.format(v))?;
        }
        if self.pose {
            for v in rotation_vector(&row.rotation) {
                self.out.write_field(self.float.format(v))?;
            }
            match &row.desired.orientation {
                Some(o) => {
                    for v in rotation_vector(&o.rotation) {
                        self.out.write_field(self.float.format(v))?;
                    }
                }
                None => {
                    for _ in 0..3 {
                        self.out.write_field("")?;
                    }
                }
            }
            self.out
                .write_field(self.float.format(row.orientation_error))?;
        }
        self.out.write_field(if row.damped { "1" } else { "0" })?;
        let mut count = [0u8; 20];
        let len = {
            let mut cursor = std::io::Cursor::new(&mut count[..]);
            std::io::Write::write_fmt(&mut cursor, format_args!("{}", row.clamped))?;
            cursor.position() as usize
        };
        self.out.write_field(&count[..len])?;
        self.out
            .write_field(row.status.map_or("", zd_control::StepStatus::name))?;
        if self.collision {
            // Empty when no pair is within its influence distance.
            if row.min_distance.is_finite() {
                self.out.write_field(self.float.format(row.min_distance))?;
            } else {
                self.out.write_field("")?;
            }
        }
        match row.command {
            Some(c) => {
                for &v in c {
                    self.out.write_field(self.float.format(v))?;
                }
            }
            None => {
                for _ in 0..self.inputs {
                    self.out.write_field("")?;
                }
            }
        }
        self.out.write_record(None::<&[u8]>)
    }

    fn finish(mut self) -> Result<()> {
        let flushed = self.out.flush().map_err(csv::Error::from);
        let Err(e) = self.error.take().map_or(flushed, Err) else {
            drop(self.out);
            return self.staged.commit();
        };
        let context = format!("--csv: writing {}", shown(&self.path));
        // A write error stays an io::Error, so that a closed pipe ends quietly.
        Err(if e.is_io_error() {
            match e.into_kind() {
                csv::ErrorKind::Io(io) => anyhow::Error::new(io).context(context),
                _ => anyhow::anyhow!("{context}"),
            }
        } else {
            anyhow::anyhow!("{context}: {e}")
        })
    }
}

/// The rotation vector (axis times angle, rad, angle in `[0, π]`) of a
/// rotation matrix, exact also at π (the Panda's hand pointing down).
fn rotation_vector(r: &nalgebra::Matrix3<f64>) -> [f64; 3] {
    let v = zd_control::tracker::rotation_log(r);
    [v.x, v.y, v.z]
}

/// Keeps about [`Decimator::ROWS`] rows of a run for a plot: every
/// `stride`-th row, with the largest error of the rows it stands for, and
/// every row of the last [`Decimator::TAIL`].
struct Decimator {
    /// The run's last instant.
    steps: usize,
    stride: usize,
    worst: f64,
    worst_orientation: f64,
    damped: bool,
    clamped: usize,
    bounded: bool,
    trace: Trace,
}

impl Decimator {
    /// Rows a plot keeps per run (more than a screen's pixels across).
    const ROWS: f64 = 4000.0;
    /// The last rows kept whole (a period of the Panda circle at 1 kHz).
    const TAIL: usize = 4000;

    fn new(steps: f64) -> Self {
        Self {
            steps: steps.round() as usize,
            stride: ((steps / Self::ROWS).ceil() as usize).max(1),
            worst: 0.0,
            worst_orientation: 0.0,
            damped: false,
            clamped: 0,
            bounded: false,
            trace: Trace::default(),
        }
    }

    /// Keeps every `stride`-th row, with the largest errors and any damped,
    /// clamped or bounded step of the rows it stands for.
    fn push(&mut self, row: &TraceRow<'_>) {
        self.worst = self.worst.max(row.position_error);
        self.worst_orientation = self.worst_orientation.max(row.orientation_error);
        self.damped |= row.damped;
        self.clamped = self.clamped.max(row.clamped);
        self.bounded |= row.bounded;
        // Every row of the last TAIL: the path views keep their shape.
        let tail = row.step + Self::TAIL > self.steps;
        if tail || row.step.is_multiple_of(self.stride) {
            self.trace.push(&TraceRow {
                position_error: self.worst,
                orientation_error: self.worst_orientation,
                damped: self.damped,
                clamped: self.clamped,
                bounded: self.bounded,
                ..*row
            });
            self.worst = 0.0;
            self.worst_orientation = 0.0;
            self.damped = false;
            self.clamped = 0;
            self.bounded = false;
        }
    }
}

//! `zd track SCENARIO.toml [--json] [--csv FILE] [--plot FILE.svg]`.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use serde::Serialize;
use zd_control::run::Trace;
use zd_control::{run_closed_loop, RunOptions, RunSummary};
use zd_kinematics::stewart::StewartGeometry;
use zd_kinematics::SerialChain;
use zd_kinematics::Task;

use zd_cli::plot::{self, Panel, Series};
use zd_cli::scenario::{Robot, Scenario};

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
    steps: usize,
    msste: f64,
    msste_orientation: f64,
    max_error: f64,
    actpu_ns: f64,
    median_ns: f64,
    p99_ns: f64,
    clamps: u64,
    damped_steps: u64,
    h: f64,
    spectral_radius: f64,
    edge_of_range: bool,
    zero_unstable: bool,
    cautions: Vec<String>,
}

/// Runs `zd track`.
pub fn run(args: TrackArgs) -> Result<()> {
    if let Some(p) = &args.plot {
        if p.extension().and_then(|e| e.to_str()) != Some("svg") {
            bail!("--plot {}: only .svg output is supported", p.display());
        }
    }
    let scenario = Scenario::load(&args.scenario)?;
    let record = args.csv.is_some() || args.plot.is_some();
    let mut runs = Vec::new();
    for algorithm in &scenario.algorithms {
        for &tau in &scenario.taus {
            let (mut tracker, x0) = scenario.tracker(*algorithm, tau)?;
            let r = run_closed_loop(
                tracker.as_mut(),
                &*scenario.path,
                &x0,
                RunOptions {
                    duration: scenario.duration,
                    record_trace: record,
                },
            )
            .with_context(|| format!("{} at tau = {tau}", algorithm.name()))?;
            runs.push(r);
        }
    }
    if let Some(path) = &args.csv {
        std::fs::write(path, csv(&runs)).with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.plot {
        std::fs::write(path, figure(&scenario, &runs)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if args.json {
        let rows: Vec<RunJson> = runs
            .iter()
            .map(|r| RunJson {
                algorithm: r.algorithm.clone(),
                tau: r.tau,
                steps: r.steps,
                msste: r.msste,
                msste_orientation: r.msste_orientation,
                max_error: r.max_error,
                actpu_ns: r.timing.mean_ns,
                median_ns: r.timing.median_ns,
                p99_ns: r.timing.p99_ns,
                clamps: r.clamps,
                damped_steps: r.damped_steps,
                h: r.gain.h,
                spectral_radius: r.gain.spectral_radius,
                edge_of_range: r.gain.edge_of_range,
                zero_unstable: r.gain.zero_unstable,
                cautions: r.gain.cautions(),
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({ "runs": rows }))?
        );
    } else {
        println!("{}", scenario.describe());
        let ori = scenario.task() == Task::Pose;
        print!(
            "{:<10} {:>9} {:>12} {:>12}",
            "algorithm", "tau (ms)", "MSSTE (m)", "max err (m)"
        );
        if ori {
            print!(" {:>12}", "MSSTE (rad)");
        }
        println!(
            " {:>11} {:>10} {:>10} {:>7} {:>7}",
            "ACTPU (us)", "median", "p99", "clamps", "damped"
        );
        for r in &runs {
            print!(
                "{:<10} {:>9} {:>12.3e} {:>12.3e}",
                r.algorithm,
                r.tau * 1e3,
                r.msste,
                r.max_error
            );
            if ori {
                print!(" {:>12.3e}", r.msste_orientation);
            }
            println!(
                " {:>11.3} {:>10.3} {:>10.3} {:>7} {:>7}",
                r.timing.mean_ns * 1e-3,
                r.timing.median_ns * 1e-3,
                r.timing.p99_ns * 1e-3,
                r.clamps,
                r.damped_steps
            );
        }
        for r in &runs {
            for c in r.gain.cautions() {
                println!("note: {} at tau = {}: {c}", r.algorithm, r.tau);
            }
        }
    }
    Ok(())
}

fn csv(runs: &[RunSummary]) -> String {
    let mut out = String::new();
    for (i, r) in runs.iter().enumerate() {
        let Some(trace) = &r.trace else { continue };
        let body = trace.to_csv();
        let mut lines = body.lines();
        let header = lines.next().unwrap_or_default();
        if i == 0 {
            out.push_str("algorithm,tau,");
            out.push_str(header);
            out.push('\n');
        }
        for line in lines {
            out.push_str(&format!("{},{},{line}\n", r.algorithm, r.tau));
        }
    }
    out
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

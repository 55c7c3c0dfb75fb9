//! `zd track SCENARIO.toml [--json] [--csv FILE] [--plot FILE.svg]`.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use serde::Serialize;
use zd_control::{run_closed_loop, RunOptions, RunSummary, SerialTracker, TrackerConfig};
use zd_kinematics::Task;

use crate::plot::{self, Panel, Series};
use crate::scenario::Scenario;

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
    /// Draw the first run (arm motion, actual and desired path) as SVG.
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
            let mut c = TrackerConfig::new(*algorithm, scenario.task, tau);
            c.h = scenario.h;
            c.derivative = scenario.derivative;
            c.joint_limits = scenario.limits;
            let mut tracker = SerialTracker::new(scenario.chain.clone(), c)?;
            let r = run_closed_loop(
                &mut tracker,
                &*scenario.path,
                &scenario.theta0,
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
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({ "runs": rows }))?
        );
    } else {
        println!(
            "{} ({} joints, task {}, path {}, derivative {:?}, h = {})",
            scenario.urdf.display(),
            scenario.chain.dof(),
            scenario.task.name(),
            scenario.path.name(),
            scenario.derivative,
            scenario.h
        );
        let ori = scenario.task == Task::Pose;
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

/// Fig. 1 of the paper for the first run: the arm at regular instants and
/// the actual against the desired tip path (top view for spatial arms); and
/// the error over time of every algorithm at the first τ.
fn figure(scenario: &Scenario, runs: &[RunSummary]) -> Result<String> {
    let run = &runs[0];
    let trace = run.trace.as_ref().context("no trace recorded")?;
    let chain = &scenario.chain;
    let mut data = chain.data();
    let n = trace.dof;
    let rows = trace.times.len();
    let mut arms = Vec::new();
    let every = (rows / 24).max(1);
    for k in (0..rows).step_by(every) {
        chain.forward_kinematics(&mut data, &trace.thetas[k * n..(k + 1) * n])?;
        let mut pts = vec![[0.0, 0.0]];
        for j in 0..chain.joints().len() {
            if let Some(iso) = data.joint_isometry(j) {
                pts.push([iso.translation.x, iso.translation.y]);
            }
        }
        let tip = data.tip_position();
        pts.push([tip.x, tip.y]);
        arms.push(Series {
            points: pts,
            color: "#9a9a9a",
            dash: "",
            width: 1.0,
            label: if arms.is_empty() {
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
    let mut motion = arms;
    motion.push(Series {
        points: xy(&trace.desired),
        color: "#d62728",
        dash: "6 4",
        width: 2.0,
        label: "desired".into(),
        dots: false,
    });
    motion.push(Series {
        points: xy(&trace.actual),
        color: "#1f77b4",
        dash: "2 3",
        width: 2.0,
        label: "actual".into(),
        dots: false,
    });
    let view = if scenario.task == Task::Planar {
        ""
    } else {
        " (top view)"
    };
    const COLORS: [&str; 6] = [
        "#d62728", "#ff7f0e", "#2ca02c", "#1f77b4", "#9467bd", "#8c564b",
    ];
    let errors: Vec<Series> = runs
        .iter()
        .filter(|r| r.tau == run.tau)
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
    Ok(plot::render(&[
        Panel {
            title: format!(
                "{} at tau = {} ms: arm and tip path{view}",
                run.algorithm,
                run.tau * 1e3
            ),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            equal_aspect: true,
            series: motion,
        },
        Panel {
            title: format!("tracking error at tau = {} ms", run.tau * 1e3),
            x_label: "t (s)".into(),
            y_label: "log10 |g(theta) - r_d| (m)".into(),
            equal_aspect: false,
            series: errors,
        },
    ]))
}

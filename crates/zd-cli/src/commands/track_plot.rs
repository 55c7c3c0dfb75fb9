//! The figure of `zd track --plot` (docs/tracking.md): the drawn run's
//! motion in a top and a side view, the position (and orientation) error
//! of every algorithm at its τ, and its inputs against their limits with
//! the clamped, damped and bound-active steps marked.

use anyhow::{bail, Context, Result};
use zd_control::run::Trace;
use zd_control::RunSummary;
use zd_kinematics::{SerialChain, Task};
use zd_plot::{Figure, Level, Marks, Panel, Scale, Series};

use zd_scenario::scenario::{Robot, Scenario};

/// One colour per algorithm, in run order.
pub(crate) const COLORS: [&str; 8] = [
    "#d62728", "#ff7f0e", "#2ca02c", "#1f77b4", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// `ALGORITHM@TAU` (`ZD-III@0.001`) of `--plot-run`.
pub(crate) fn parse_plot_run(text: &str) -> Result<(String, f64)> {
    let (name, tau) = text
        .rsplit_once('@')
        .with_context(|| format!("--plot-run {text:?}: expected ALGORITHM@TAU, as ZD-III@0.001"))?;
    let tau: f64 = tau
        .trim()
        .parse()
        .ok()
        .filter(|t: &f64| t.is_finite() && *t > 0.0)
        .with_context(|| {
            format!("--plot-run {text:?}: {tau:?} is not a sampling gap in seconds")
        })?;
    Ok((name.trim().to_string(), tau))
}

/// The run `--plot-run` names among the scenario's, or the first one.
pub(crate) fn chosen(scenario: &Scenario, choice: Option<&(String, f64)>) -> Result<(String, f64)> {
    let names: Vec<String> = scenario
        .algorithms
        .iter()
        .map(|a| a.name().to_string())
        .collect();
    let Some((name, tau)) = choice else {
        return Ok((names[0].clone(), scenario.taus[0]));
    };
    // A run's label, or another name of its algorithm (`lzlm-2018` for ZD-III).
    let alias = name
        .parse::<zd_control::Algorithm>()
        .ok()
        .map(|a| a.name().to_string());
    let found = names.iter().find(|n| {
        n.eq_ignore_ascii_case(name) || alias.as_deref().is_some_and(|a| n.eq_ignore_ascii_case(a))
    });
    let close = scenario
        .taus
        .iter()
        .find(|t| (**t - tau).abs() <= 1e-9 * tau);
    match (found, close) {
        (Some(n), Some(t)) => Ok((n.clone(), *t)),
        (None, _) => bail!(
            "--plot-run: {name:?} is not one of the scenario's algorithms ({})",
            names.join(", ")
        ),
        (_, None) => bail!(
            "--plot-run: tau = {tau} is not one of the scenario's ({})",
            scenario
                .taus
                .iter()
                .map(|t| t.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The whole figure for `drawn`, with every run at its τ beside it.
pub(crate) fn figure(
    scenario: &Scenario,
    runs: &[RunSummary],
    drawn: &RunSummary,
) -> Result<Figure> {
    let trace = drawn.trace.as_ref().context("no trace recorded")?;
    let task = scenario.task();
    let mut panels = match &scenario.robot {
        Robot::Serial { chain, .. } if task == Task::Planar => {
            vec![planar_view(chain, drawn, trace)?]
        }
        _ => path_views(drawn, trace).to_vec(),
    };
    let same_tau: Vec<&RunSummary> = runs.iter().filter(|r| r.tau == drawn.tau).collect();
    panels.push(error_panel(&same_tau, scenario.tolerance().position, false));
    if task == Task::Pose {
        panels.push(error_panel(
            &same_tau,
            scenario.tolerance().orientation,
            true,
        ));
    }
    panels.push(match &scenario.robot {
        Robot::Serial { chain, .. } => joints_panel(chain, drawn, trace),
        Robot::Stewart { geometry, .. } => legs_panel(geometry.leg_limits(), drawn, trace),
    });
    let name = scenario
        .file
        .file_stem()
        .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
    Ok(Figure {
        title: format!(
            "{name}: {} task, h = {}, derivative {}; drawn: {} at tau = {} ms",
            task.name(),
            scenario.h,
            scenario.derivative,
            drawn.algorithm,
            trim(drawn.tau * 1e3)
        ),
        panels,
        columns: 2,
    })
}

fn trim(v: f64) -> String {
    let s = format!("{v:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Rows of a trace's 3-vectors as `(a, b)` points of coordinates `i, j`.
fn plane(v: &[f64], i: usize, j: usize) -> Vec<[f64; 2]> {
    v.chunks_exact(3).map(|p| [p[i], p[j]]).collect()
}

/// The rows a path view draws: the trace's last [`PATH_ROWS`], where a
/// long run's trace is dense (its earlier rows are sparse, laps drawn over
/// each other as polygons, and every dash is an element of an SVG); a
/// shorter run's every row.
const PATH_ROWS: usize = 4000;

fn desired_actual(trace: &Trace, i: usize, j: usize) -> [Series; 2] {
    let recent = |v: &[f64]| {
        let points = plane(v, i, j);
        points[points.len().saturating_sub(PATH_ROWS)..].to_vec()
    };
    [
        // The desired path wide and light, the actual one narrow and
        // dashed on top: where they agree both still show.
        Series {
            width: 4.0,
            ..Series::line(recent(&trace.desired), "#f4a3a3", "desired")
        },
        Series {
            dash: "6 4",
            width: 2.0,
            ..Series::line(recent(&trace.actual), "#1f4e9c", "actual")
        },
    ]
}

/// The tip's desired and actual paths from above and from the side (of a
/// long run, its last stretch).
fn path_views(run: &RunSummary, trace: &Trace) -> [Panel; 2] {
    let view = |title: &str, j: usize, y: &str| {
        let mut p = Panel::new(format!("{} tip path, {title}", run.algorithm), "x (m)", y);
        p.equal_aspect = true;
        p.series.extend(desired_actual(trace, 0, j));
        p
    };
    [view("top view", 1, "y (m)"), view("side view", 2, "z (m)")]
}

/// A planar arm at 24 instants with the tip's desired and actual paths.
fn planar_view(chain: &SerialChain, run: &RunSummary, trace: &Trace) -> Result<Panel> {
    let mut data = chain.data();
    let (n, rows) = (trace.dof, trace.times.len());
    let mut p = Panel::new(
        format!("{} arm and tip path", run.algorithm),
        "x (m)",
        "y (m)",
    );
    p.equal_aspect = true;
    for (i, k) in (0..rows).step_by((rows / 24).max(1)).enumerate() {
        chain.forward_kinematics(&mut data, &trace.thetas[k * n..(k + 1) * n])?;
        let mut pts = vec![[0.0, 0.0]];
        for j in 0..chain.joints().len() {
            if let Some(iso) = data.joint_isometry(j) {
                pts.push([iso.translation.x, iso.translation.y]);
            }
        }
        let tip = data.tip_position();
        pts.push([tip.x, tip.y]);
        p.series.push(Series {
            dots: true,
            width: 1.0,
            ..Series::line(pts, "#9a9a9a", if i == 0 { "arm" } else { "" })
        });
    }
    p.series.extend(desired_actual(trace, 0, 1));
    Ok(p)
}

/// The position (or orientation) error of every run at one τ, log scale,
/// with the tolerance.
fn error_panel(runs: &[&RunSummary], tolerance: f64, orientation: bool) -> Panel {
    let (title, unit) = if orientation {
        ("orientation error", "error (rad)")
    } else {
        ("position error", "error (m)")
    };
    let mut p = Panel::new(
        format!("{title} at tau = {} ms", trim(runs[0].tau * 1e3)),
        "t (s)",
        unit,
    );
    p.y_scale = Scale::Log;
    for (i, r) in runs.iter().enumerate() {
        let Some(tr) = &r.trace else { continue };
        let (e, msste) = if orientation {
            (&tr.orientation_errors, r.msste_orientation)
        } else {
            (&tr.errors, r.msste)
        };
        let points = tr.times.iter().zip(e).map(|(t, v)| [*t, *v]).collect();
        p.series.push(Series::line(
            points,
            COLORS[i % COLORS.len()],
            format!("{} ({msste:.2e})", r.algorithm),
        ));
    }
    p.levels.push(Level {
        value: tolerance,
        color: "#555555",
        label: format!("tolerance {tolerance:.1e}"),
    });
    p
}

/// Steps of a trace that were clamped, damped or held by an active bound
/// of the step's QP, drawn at height `y`.
fn flagged(trace: &Trace, y: f64) -> Vec<Marks> {
    let bounded = trace
        .times
        .iter()
        .zip(&trace.bounded)
        .filter(|(_, b)| **b)
        .map(|(t, _)| [*t, y])
        .collect();
    let clamped = trace
        .times
        .iter()
        .zip(&trace.clamped)
        .filter(|(_, c)| **c > 0)
        .map(|(t, _)| [*t, y])
        .collect();
    let damped = trace
        .times
        .iter()
        .zip(&trace.damped)
        .filter(|(_, d)| **d)
        .map(|(t, _)| [*t, y])
        .collect();
    vec![
        Marks {
            points: clamped,
            color: "#d62728",
            label: "clamped step".into(),
        },
        Marks {
            points: damped,
            color: "#ff7f0e",
            label: "damped step".into(),
        },
        Marks {
            points: bounded,
            color: "#9467bd",
            label: "bound active (QP)".into(),
        },
    ]
    .into_iter()
    .filter(|m| !m.points.is_empty())
    .collect()
}

/// Each joint of the drawn run within its limits (0 at the lower, 1 at the
/// upper), or in radians when a joint has none.
fn joints_panel(chain: &SerialChain, run: &RunSummary, trace: &Trace) -> Panel {
    let limits = chain.joint_limits();
    let names = chain.joint_names();
    let spans: Option<Vec<(f64, f64)>> = limits
        .iter()
        .map(|l| Some((l.lower?, l.upper? - l.lower?)).filter(|(_, s)| *s > 0.0))
        .collect();
    let n = trace.dof;
    let (title, y) = if spans.is_some() {
        ("joints within their limits", "(q - lower)/(upper - lower)")
    } else {
        ("joint angles", "q (rad)")
    };
    let mut p = Panel::new(format!("{} {title}", run.algorithm), "t (s)", y);
    for j in 0..n {
        let points = trace
            .times
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let q = trace.thetas[k * n + j];
                let v = spans.as_ref().map_or(q, |s| (q - s[j].0) / s[j].1);
                [*t, v]
            })
            .collect();
        let label = names
            .get(j)
            .map_or(format!("joint {}", j + 1), |s| s.to_string());
        p.series
            .push(Series::line(points, COLORS[j % COLORS.len()], label));
    }
    if spans.is_some() {
        for (value, label) in [(0.0, "limits"), (1.0, "")] {
            p.levels.push(Level {
                value,
                color: "#555555",
                label: label.into(),
            });
        }
        p.marks = flagged(trace, 1.04);
    } else {
        let top = trace
            .thetas
            .iter()
            .fold(f64::NEG_INFINITY, |m, v| m.max(*v));
        p.marks = flagged(trace, top);
    }
    p
}

/// The six legs of the drawn run against the platform's leg limits.
fn legs_panel(
    limits: Option<zd_kinematics::stewart::LegLimits>,
    run: &RunSummary,
    trace: &Trace,
) -> Panel {
    let mut p = Panel::new(format!("{} leg lengths", run.algorithm), "t (s)", "l (m)");
    for (leg, &color) in COLORS.iter().enumerate().take(6) {
        let points = trace
            .times
            .iter()
            .enumerate()
            .map(|(k, t)| [*t, trace.thetas[k * 6 + leg]])
            .collect();
        p.series
            .push(Series::line(points, color, format!("leg {}", leg + 1)));
    }
    let top = trace
        .thetas
        .iter()
        .fold(f64::NEG_INFINITY, |m, v| m.max(*v));
    if let Some(l) = limits {
        for (value, label) in [(l.min, "leg limits"), (l.max, "")] {
            p.levels.push(Level {
                value,
                color: "#555555",
                label: label.into(),
            });
        }
    }
    p.marks = flagged(trace, top);
    p
}

//! `zd track` as data: one run of a scenario and the document that
//! `zd track --json` prints (docs/tracking.md).

use std::path::Path;

use anyhow::Result;
use serde::Serialize;
use serde_json::{json, Value};
use std::ops::ControlFlow;
use zd_control::run::TraceRow;

use zd_control::{run_closed_loop_controlled, RunOptions, RunSummary, Verdict};

use super::replay::{Frames, Recorder};
use crate::scenario::{read_file, shown, PreparedRun, Scenario};

/// One run as `zd track --json` prints it (docs/tracking.md).
#[derive(Serialize)]
struct RunJson {
    algorithm: String,
    /// A user formula's coefficients (`"8/18"`, …), which its label
    /// (`user`, `user-1`, …) stands for; absent for NI, DIK and the
    /// catalogue's.
    #[serde(skip_serializing_if = "Option::is_none")]
    coefficients: Option<Vec<String>>,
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
    /// Per input, the second-order servo identified online (null where
    /// not identified); null unless the model identifies one.
    identified_servo: Option<Vec<Value>>,
    /// Per input: the command stream' largest speed, acceleration, jerk.
    peak_velocity: Option<Vec<f64>>,
    peak_acceleration: Option<Vec<f64>>,
    peak_jerk: Option<Vec<f64>>,
    /// Updates whose command the motion limits changed.
    limit_events: Option<u64>,
    /// Per input, the closest it came to a limit (null where it has none).
    min_limit_distance: Option<Vec<Option<f64>>>,
    /// The largest change of an input over the last period of a periodic path.
    cycle_drift: Option<f64>,
    /// Updates with a bound active in their QP (`[limits] policy = "qp"`).
    bound_steps: Option<u64>,
    /// How many updates ended in each status (`tracking`, `damped`, …).
    status_steps: Option<std::collections::BTreeMap<String, u64>>,
    /// Updates whose task the bounds held.
    broken_steps: Option<u64>,
    /// With collision constraints: the smallest distance of a collision
    /// pair over the run (m; null when no pair came within its influence
    /// distance), its two names, and the updates a pair held.
    #[serde(skip_serializing_if = "Option::is_none")]
    min_distance: Option<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    min_distance_pair: Option<Option<(String, String)>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    collision_steps: Option<u64>,
}

/// One run of the scenario: its summary, or the error it ended in.
pub struct Run {
    /// The algorithm's name.
    pub algorithm: String,
    /// A user formula's coefficients, as exact fractions.
    pub coefficients: Option<Vec<String>>,
    /// The sampling gap (s).
    pub tau: f64,
    /// The run's summary, or the error it ended in.
    pub outcome: std::result::Result<RunSummary, String>,
    /// Whether the run had collision constraints (its JSON then gives the
    /// smallest distance).
    pub collision: bool,
}

impl Run {
    /// The run's verdict (`failed` when it ended in an error).
    pub fn verdict(&self) -> Verdict {
        self.outcome.as_ref().map_or(Verdict::Failed, |r| r.verdict)
    }

    /// Its warnings, with the error it ended in.
    pub fn warnings(&self) -> Vec<String> {
        match &self.outcome {
            Ok(r) => r.warnings.clone(),
            Err(e) => vec![format!("the run ended in an error: {e}")],
        }
    }

    /// The run as `zd track --json` prints it.
    fn json(&self) -> RunJson {
        let r = self.outcome.as_ref().ok();
        RunJson {
            algorithm: self.algorithm.to_string(),
            coefficients: self.coefficients.clone(),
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
            // NI and DIK have no gain h.
            h: r.map(|r| r.gain.h).filter(|&h| h > 0.0),
            spectral_radius: r.map(|r| r.gain.spectral_radius),
            edge_of_range: r.map(|r| r.gain.edge_of_range),
            zero_unstable: r.map(|r| r.gain.zero_unstable),
            servo_gain: r.and_then(|r| r.servo_gain),
            identified_servo: r
                .filter(|r| !r.identified.is_empty())
                .map(|r| r.identified.iter().map(identified_json).collect()),
            peak_velocity: r.map(|r| r.peak_velocity.clone()),
            peak_acceleration: r.map(|r| r.peak_acceleration.clone()),
            peak_jerk: r.map(|r| r.peak_jerk.clone()),
            limit_events: r.map(|r| r.limit_events),
            min_limit_distance: r.map(|r| {
                let finite = |d: &f64| d.is_finite().then_some(*d);
                r.min_limit_distance.iter().map(finite).collect()
            }),
            cycle_drift: r.and_then(|r| r.cycle_drift),
            bound_steps: r.map(|r| r.bound_steps),
            broken_steps: r.map(|r| r.broken_steps),
            status_steps: r.map(|r| r.status_steps.clone()),
            min_distance: self.collision.then(|| r.and_then(|r| r.min_distance)),
            min_distance_pair: self
                .collision
                .then(|| r.and_then(|r| r.min_distance_pair.clone())),
            collision_steps: r.filter(|_| self.collision).map(|r| r.collision_steps),
        }
    }
}

/// The options every run of `scenario` shares.
pub fn run_options(scenario: &Scenario) -> RunOptions {
    RunOptions {
        duration: scenario.duration,
        record_trace: false,
        tolerance: Some(scenario.tolerance()),
        plant: scenario.plant,
    }
}

/// Runs one prepared run of `scenario`, handing every row to `observe`.
/// An error is kept in the run (its verdict is then `failed`), prefixed
/// with the scenario's file.
pub fn run_one(
    scenario: &Scenario,
    mut prepared: PreparedRun,
    options: RunOptions,
    observe: &mut dyn FnMut(&TraceRow<'_>) -> ControlFlow<()>,
) -> Run {
    let outcome = run_closed_loop_controlled(
        prepared.tracker.as_mut(),
        &*scenario.path,
        &prepared.x0,
        options,
        observe,
    )
    .map_err(|e| format!("{}: {e}", shown(&scenario.file)));
    let coefficients = prepared
        .algorithm
        .user_formula()
        .map(|f| f.coefficients().iter().map(|c| c.to_string()).collect());
    Run {
        algorithm: prepared.algorithm.name().to_string(),
        coefficients,
        tau: prepared.tau,
        outcome,
        collision: scenario.collision.is_some(),
    }
}

/// Reads the scenario at `path` and runs every algorithm at every τ: the
/// runs of `zd track` without its outputs.
///
/// # Errors
/// A scenario that cannot be read, as a one-line message naming the field.
pub fn track(path: &Path) -> Result<(Scenario, Vec<Run>)> {
    track_until(path, &mut || false)
}

/// [`track`], asking `stop` every few thousand steps whether to stop (a
/// user's interrupt): then it ends at once with an error.
///
/// # Errors
/// As [`track`], and "interrupted" when `stop` said so.
pub fn track_until(path: &Path, stop: &mut dyn FnMut() -> bool) -> Result<(Scenario, Vec<Run>)> {
    track_scenario(Scenario::load(path)?, stop)
}

/// [`track_until`] with `overrides` set in the file's table before it is
/// read: each key a dotted path into it (`"tau"`, `"path.radius"`), each
/// value what the file would hold there (docs/sweeps.md). A key through a
/// value that is not a table is an error naming it; a key the scenario does
/// not know is refused as in the file.
///
/// # Errors
/// As [`track_until`], and for a bad key.
pub fn track_with(
    path: &Path,
    overrides: &toml::Table,
    stop: &mut dyn FnMut() -> bool,
) -> Result<(Scenario, Vec<Run>)> {
    track_scenario(scenario_with(path, overrides)?, stop)
}

/// The scenario at `path` with `overrides` set in the file's table before
/// it is read, as [`track_with`] takes them; checked, not run.
///
/// # Errors
/// A scenario that cannot be read, and a bad key.
pub fn scenario_with(path: &Path, overrides: &toml::Table) -> Result<Scenario> {
    let text = read_file(path, zd_core::FileCap::SCENARIO, "scenario")?;
    let table: toml::Table = match toml::from_str(&text) {
        Ok(table) => table,
        // The file's own error, with its line.
        Err(_) => {
            return Err(Scenario::parse(&text, path).err().map_or_else(
                || anyhow::anyhow!("{}: not a TOML table", shown(path)),
                Into::into,
            ))
        }
    };
    if overrides.is_empty() {
        return Ok(Scenario::parse(&text, path)?);
    }
    scenario_of_table(table, path, overrides)
}

/// The scenario of `table` (a scenario file's keys, files named in it
/// relative to `file`'s folder) with `overrides` set in it.
///
/// # Errors
/// As [`scenario_with`].
pub fn scenario_of_table(
    mut table: toml::Table,
    file: &Path,
    overrides: &toml::Table,
) -> Result<Scenario> {
    for (key, value) in overrides {
        set_dotted(&mut table, key, value.clone())?;
    }
    let text = toml::to_string(&table)
        .map_err(|e| anyhow::anyhow!("{}: the scenario with its overrides: {e}", shown(file)))?;
    let keys: Vec<&str> = overrides.keys().map(String::as_str).collect();
    Scenario::parse(&text, file).map_err(|e| {
        // Line numbers would be of the file rewritten with the overrides,
        // not of the file: left out.
        let msg = format!("{e:#}");
        let at = format!("{} line ", shown(file));
        let msg = match msg.strip_prefix(&at).and_then(|rest| rest.split_once(": ")) {
            Some((_, rest)) => format!("{}: {rest}", shown(file)),
            None => msg,
        };
        if keys.is_empty() {
            anyhow::anyhow!(msg)
        } else {
            anyhow::anyhow!("{msg} (with the overrides {})", keys.join(", "))
        }
    })
}

/// `value` at the dotted `key` of `table`, making the tables on the way.
pub(crate) fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<()> {
    if key.split('.').any(str::is_empty) {
        anyhow::bail!("override {key:?}: an empty part of the key");
    }
    let (parents, last) = key.rsplit_once('.').unwrap_or(("", key));
    let mut at = table;
    for part in parents.split('.').filter(|p| !p.is_empty()) {
        let next = at
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        at = next
            .as_table_mut()
            .ok_or_else(|| anyhow::anyhow!("override {key:?}: {part:?} is not a table"))?;
    }
    at.insert(last.to_string(), value);
    Ok(())
}

/// Every run of a read scenario, `stop` asked every few thousand steps.
///
/// # Errors
/// "interrupted" when `stop` said so.
pub fn track_scenario(
    scenario: Scenario,
    stop: &mut dyn FnMut() -> bool,
) -> Result<(Scenario, Vec<Run>)> {
    track_recorded(scenario, stop, false).map(|(s, runs, _)| (s, runs))
}

/// [`track_scenario`], keeping each run's frames for its replay when
/// `replay` (empty frames otherwise).
///
/// # Errors
/// As [`track_scenario`].
pub fn track_recorded(
    mut scenario: Scenario,
    stop: &mut dyn FnMut() -> bool,
    replay: bool,
) -> Result<(Scenario, Vec<Run>, Vec<Frames>)> {
    let options = run_options(&scenario);
    let (mut runs, mut kept) = (Vec::new(), Vec::new());
    for p in scenario.take_runs() {
        let mut stopped = false;
        let mut frames = replay.then(|| Recorder::new(options.duration, p.tau));
        let run = run_one(&scenario, p, options, &mut |row| {
            if let Some(f) = &mut frames {
                f.push(row);
            }
            if row.step % 4096 == 0 && stop() {
                stopped = true;
                return ControlFlow::Break(());
            }
            ControlFlow::Continue(())
        });
        if stopped {
            anyhow::bail!("interrupted");
        }
        runs.push(run);
        kept.push(frames.map(Recorder::finish).unwrap_or_default());
    }
    Ok((scenario, runs, kept))
}

/// One input's identified second-order servo: its difference equation,
/// steady gain, command pole and the law's trust in it; null when none.
fn identified_json(fit: &Option<zd_core::IdentifiedServo>) -> Value {
    match fit {
        None => Value::Null,
        Some(f) => json!({
            "a1": f.arx.a1, "a2": f.arx.a2, "b0": f.arx.b0, "b1": f.arx.b1, "e": f.arx.e,
            "steady_gain": f.arx.steady_gain(),
            "command_pole": f.arx.command_pole(),
            "trust": f.trust,
        }),
    }
}

/// The `[plant]` a scenario's runs closed their loop through, with the keys
/// of its table (null where not given) and the sentence `zd track` prints.
fn plant_json(scenario: &Scenario) -> Value {
    let p = &scenario.plant;
    let (gain, time_constant) = match p.servo {
        zd_control::Servo::Ideal => (None, None),
        zd_control::Servo::Gain(k) => (Some(k), None),
        zd_control::Servo::TimeConstant(t) => (None, Some(t)),
        zd_control::Servo::Pd(_) => (None, None),
    };
    let pd = match p.servo {
        zd_control::Servo::Pd(pd) => Some(pd),
        _ => None,
    };
    json!({
        "servo_kp": pd.map(|p| p.kp),
        "servo_kv": pd.map(|p| p.kv),
        "servo_inertia": pd.map(|p| p.inertia),
        "servo_load": pd.map(|p| p.load),
        "servo_gain": gain,
        "servo_time_constant": time_constant,
        "latency": p.latency,
        "noise_sigma": p.noise_sigma,
        "seed": p.seed,
        "quantization": p.quantization,
        "description": p.to_string(),
    })
}

/// What the law knew of its plant, with the keys of `[model]`.
fn model_json(scenario: &Scenario) -> Value {
    let m = &scenario.model;
    let (gain, window) = match m.servo_gain {
        None => (Value::Null, None),
        Some(zd_core::ServoGain::Known(k)) => (json!(k), None),
        Some(zd_core::ServoGain::Estimate(e)) => (json!("estimate"), Some(e.window)),
    };
    json!({
        "history": match m.history {
            zd_core::HistorySource::Measured => "measured",
            zd_core::HistorySource::Commanded => "commanded",
        },
        "servo_gain": gain,
        "estimate_window": window,
        "second_order": match &m.second_order {
            None => Value::Null,
            Some(zd_core::SecondOrderModel::Known(ps)) => ps
                .iter()
                .map(|p| json!({"kp": p.kp, "kv": p.kv, "inertia": p.inertia, "load": p.load}))
                .collect::<Vec<_>>()
                .into(),
            Some(zd_core::SecondOrderModel::Identified(e)) => json!({
                "identify": true, "window": e.window, "forgetting": e.forgetting,
                "floor": e.floor, "initial_gain": e.initial_gain,
            }),
            Some(zd_core::SecondOrderModel::Rigid(r)) => json!({
                "rigid": true, "kp": r.kp, "kv": r.kv,
                "euler_substeps": r.euler_substeps, "gravity": r.gravity,
            }),
        },
        "latency": m.latency,
        "description": m.to_string(),
    })
}

/// The `[limits]` of the runs: per input (null where none), the policy,
/// the margin and the start ramp.
fn limits_json(scenario: &Scenario) -> Value {
    let per_input = |v: &[f64]| -> Value {
        if v.iter().all(|x| x.is_infinite()) {
            return Value::Null;
        }
        v.iter()
            .map(|x| x.is_finite().then_some(*x))
            .collect::<Vec<_>>()
            .into()
    };
    let m = scenario.motion.as_ref();
    json!({
        "velocity": m.map_or(Value::Null, |m| per_input(&m.velocity)),
        "acceleration": m.map_or(Value::Null, |m| per_input(&m.acceleration)),
        "jerk": m.map_or(Value::Null, |m| per_input(&m.jerk)),
        "policy": m.map(|m| m.policy.to_string()),
        "position_margin": m.map(|m| m.position_margin),
        "start_ramp": scenario.start_ramp,
        "description": limits_shown(scenario),
    })
}

/// The document `zd track --json` prints for these runs of `scenario`.
pub fn report_json(scenario: &Scenario, runs: &[Run]) -> Value {
    let tolerance = scenario.tolerance();
    let rows: Vec<RunJson> = runs.iter().map(Run::json).collect();
    json!({
        "scenario": shown(&scenario.file),
        "tolerance": tolerance.position,
        "tolerance_rad": tolerance.orientation,
        "plant": plant_json(scenario),
        "model": model_json(scenario),
        "limits": limits_json(scenario),
        "start_ramp": scenario.start_ramp,
        "warnings": scenario.warnings(),
        "notes": scenario.notes(),
        "cycle_drift_note": scenario.cycle_note(),
        "runs": rows,
    })
}

/// What the `qp` policy bounds the inputs' positions by, in words: a
/// platform's leg lengths, an arm's joint positions (those of its joints
/// that have position limits; none for continuous joints).
fn position_bounds(scenario: &Scenario) -> String {
    let chain = match &scenario.robot {
        crate::scenario::Robot::Stewart { .. } => return "leg lengths".into(),
        crate::scenario::Robot::Serial { chain, .. } => chain,
    };
    let limits = chain.joint_limits();
    let limited = limits
        .iter()
        .filter(|l| l.lower.is_some() || l.upper.is_some())
        .count();
    match limited {
        0 => String::new(),
        k if k == limits.len() => "joint positions".into(),
        k => format!(
            "joint positions ({k} of {} joints have limits)",
            limits.len()
        ),
    }
}

/// The motion limits and the start ramp in words.
pub fn limits_shown(scenario: &Scenario) -> String {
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
        let mut given = given.join(", ");
        if m.policy == zd_core::MotionPolicy::Qp {
            let margin = match m.position_margin {
                0.0 => String::new(),
                d => format!(" ({d} inside)"),
            };
            given = [format!("{}{margin}", position_bounds(scenario)), given]
                .into_iter()
                .filter(|g| !g.is_empty())
                .collect::<Vec<_>>()
                .join(", ");
        }
        if given.is_empty() {
            given = "none given".into();
        }
        parts.push(format!("{given} ({})", m.policy));
    }
    let objectives_qp = scenario.redundancy.is_active()
        && scenario.limits == zd_control::LimitPolicy::Clamp
        && scenario.motion.is_none();
    if objectives_qp {
        parts.push("joint positions (qp, the default with [redundancy])".into());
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

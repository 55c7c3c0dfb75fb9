//! From the file as written to a scenario ready to run: every field checked
//! and named in its error, the robot loaded, the path built, and every
//! tracker built once (task size, gain range, formula stability) before
//! anything runs.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Result};
use nalgebra::{Matrix3, Vector3};
use zd_control::path::{DesiredPath, StartRamp};
use zd_control::run::{number_shown, steps_shown, MAX_STEPS, MAX_TOTAL_STEPS, MIN_STEPS};
use zd_control::{Algorithm, ControlError, Derivative, LimitPolicy};
use zd_core::Damping;
use zd_kinematics::stewart::{PlatformPose, StewartData};
use zd_kinematics::{ChainSpec, SerialChain, Task};

use super::path::{build_path, check_aliasing};
use super::schema::ScenarioFile;
use super::{ObstaclePath, PreparedRun, Robot, Scenario};

/// The robot with the pose its paths start from.
struct Start {
    robot: Robot,
    limits: LimitPolicy,
    position: Vector3<f64>,
    rotation: Matrix3<f64>,
    task: Task,
}

/// The scenario's desired path from where the robot starts, behind its
/// start ramp (`[limits] start_ramp`, s; 0 for none), and whether the
/// path gives its velocity.
fn ramped_path(
    s: &ScenarioFile,
    dir: &Path,
    start: &Start,
    stewart: bool,
) -> Result<(Box<dyn DesiredPath>, f64, bool)> {
    let start_ramp = s.limits.as_ref().and_then(|l| l.start_ramp).unwrap_or(0.0);
    if start_ramp.is_finite() && start_ramp > 0.5 * s.duration {
        bail!(
            "limits.start_ramp = {} s: the ramp must end by the steady-state window, the second half of the {} s run (start_ramp <= {} s)",
            number_shown(start_ramp),
            number_shown(s.duration),
            number_shown(0.5 * s.duration)
        );
    }
    let (path, velocity_known) = build_path(
        &s.path,
        dir,
        (start.task, s.duration),
        start.position,
        start.rotation,
        stewart,
    )?;
    if start_ramp == 0.0 {
        return Ok((path, start_ramp, velocity_known));
    }
    let ramped = StartRamp::new(path, start_ramp).map_err(|e| match e {
        ControlError::Path { reason } => anyhow!("limits.{reason}"),
        other => anyhow!("limits: {other}"),
    })?;
    Ok((Box::new(ramped), start_ramp, velocity_known))
}

impl Scenario {
    pub(super) fn from_file(s: ScenarioFile, dir: &Path) -> Result<Self> {
        let taus = taus_of(&s.tau)?;
        check_run_length(&taus, s.duration, s.algorithms.len())?;
        let h = s.h.unwrap_or(zd_core::DEFAULT_H);
        if !h.is_finite() || h <= 0.0 {
            bail!("h = {h}: must be finite and positive");
        }
        let algorithms = algorithms_of(&s.algorithms)?;
        let start = match s.robot.as_deref() {
            None | Some("serial") => serial_robot(&s, dir)?,
            Some("stewart") => stewart_robot(&s)?,
            Some(other) => bail!("robot: {other:?} is not one of serial, stewart"),
        };
        let stewart = matches!(start.robot, Robot::Stewart { .. });
        let motion = motion_limits(&s, &start.robot)?;
        let (path, start_ramp, velocity_known) = ramped_path(&s, dir, &start, stewart)?;
        check_aliasing(&*path, &taus)?;
        if stewart && (s.underactuated.is_some() || s.damping.is_some() || s.redundancy.is_some()) {
            bail!("underactuated, [damping], [redundancy]: only for serial arms");
        }
        if stewart && (s.collision.is_some() || s.obstacles.is_some()) {
            bail!("[collision], [[obstacles]]: only for serial arms");
        }
        let (collision, collision_note) = collision_model(&s, dir, &start.robot)?;
        let obstacle_paths = obstacle_paths(&s, dir)?;
        let (redundancy, posture) = match (&s.redundancy, &start.robot) {
            (Some(r), Robot::Serial { chain, .. }) => r.build(chain.dof())?,
            _ => (zd_control::Redundancy::default(), None),
        };
        let mut scenario = Self {
            robot: start.robot,
            taus,
            duration: s.duration,
            h,
            algorithms,
            derivative: derivative_of(s.derivative.as_deref(), velocity_known)?,
            limits: start.limits,
            path,
            tolerance: (
                positive("tolerance", s.tolerance)?,
                positive("tolerance_rad", s.tolerance_rad)?,
            ),
            underactuated: s.underactuated.unwrap_or(false),
            damping: s
                .damping
                .map(|d| d.build())
                .transpose()?
                .unwrap_or(Damping::DEFAULT),
            exact_within_limits: s.damping.and_then(|d| d.exact_within_limits),
            plant: s.plant.map(|p| p.build()).transpose()?.unwrap_or_default(),
            model: s
                .model
                .as_ref()
                .map(|m| m.build("model."))
                .transpose()?
                .unwrap_or_default(),
            motion,
            watch: watch(s.watch)?,
            start_ramp,
            redundancy,
            posture,
            collision,
            obstacle_paths,
            file: PathBuf::new(),
            read: s
                .urdf
                .iter()
                .chain(s.path.file.iter())
                .map(|f| dir.join(f))
                .collect(),
            prepared: Vec::new(),
            notes: Vec::new(),
        };
        scenario.notes = no_effect_notes(&s, &scenario.robot);
        scenario.notes.extend(collision_note);
        check_plant(&scenario.plant, &scenario.taus, s.duration)?;
        scenario.prepared = scenario.prepare(&s.algorithms)?;
        Ok(scenario)
    }

    /// Every tracker of the scenario, built once, in run order.
    fn prepare(&self, names: &[String]) -> Result<Vec<PreparedRun>> {
        let mut runs = Vec::new();
        for (&algorithm, name) in self.algorithms.iter().zip(names) {
            for &tau in &self.taus {
                let (tracker, x0) = self.tracker(algorithm, tau).map_err(|e| match e {
                    ControlError::Underactuated { .. } => anyhow!("task: {e}"),
                    ControlError::InvalidConfig {
                        field: "position_margin",
                        ..
                    } => anyhow!("limits.{e}"),
                    ControlError::InvalidConfig {
                        field: "posture", ..
                    } => anyhow!("redundancy.{e}"),
                    ControlError::Core(_) => anyhow!("h: {name}: {e}"),
                    other => anyhow!("{name}: {other}"),
                })?;
                runs.push(PreparedRun {
                    algorithm,
                    tau,
                    tracker,
                    x0,
                });
            }
        }
        Ok(runs)
    }
}

/// Settings that are valid but do nothing for this robot, each said in a
/// note that `zd track` prints: `[redundancy]` on an arm with no more
/// joints than its task has rows (no null space, docs/redundancy.md), and
/// `[damping] exact_within_limits = true` on a chain none of whose joints
/// has a velocity limit (docs/tracking.md).
fn no_effect_notes(s: &ScenarioFile, robot: &Robot) -> Vec<String> {
    let Robot::Serial { chain, task, .. } = robot else {
        return Vec::new();
    };
    let mut notes = Vec::new();
    if s.redundancy.is_some() && chain.dof() <= task.dim() {
        notes.push(format!(
            "[redundancy] has no effect here: the {} task has {} rows and the chain {} joints, so there is no null space for secondary objectives",
            task.name(),
            task.dim(),
            chain.dof()
        ));
    }
    let exact = s.damping.and_then(|d| d.exact_within_limits) == Some(true);
    if exact && chain.joint_limits().iter().all(|l| l.velocity.is_none()) {
        notes.push(
            "[damping] exact_within_limits = true has no effect here: no joint of the chain has a velocity limit in the URDF, so every step below the threshold is damped".into(),
        );
    }
    notes
}

/// The sampling gaps as written: one number or a list of numbers.
fn taus_of(v: &toml::Value) -> Result<Vec<f64>> {
    let number = |v: &toml::Value, at: &str| match v {
        toml::Value::Float(x) => Ok(*x),
        toml::Value::Integer(i) => Ok(*i as f64),
        other => bail!(
            "tau{at}: expected a number of seconds, got a {}",
            other.type_str()
        ),
    };
    let taus = match v {
        toml::Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(i, x)| number(x, &format!("[{i}]")))
            .collect::<Result<Vec<_>>>()?,
        one => vec![number(one, "")?],
    };
    if taus.is_empty() {
        bail!("tau: the list is empty");
    }
    for (i, t) in taus.iter().enumerate() {
        if !t.is_finite() || *t <= 0.0 {
            bail!("tau[{i}] = {t}: must be finite and positive (seconds)");
        }
    }
    Ok(taus)
}

/// The duration, and the update counts per run and in all.
fn check_run_length(taus: &[f64], duration: f64, algorithms: usize) -> Result<()> {
    if !duration.is_finite() || duration <= 0.0 {
        bail!("duration = {duration}: must be finite and positive (seconds)");
    }
    let mut total = 0.0;
    for &t in taus {
        let steps = (duration / t).round();
        if !(MIN_STEPS..=MAX_STEPS).contains(&steps) {
            bail!(
                "duration / tau = {} updates for tau = {t:e} s: need between {MIN_STEPS} (a steady-state window of 10) and {MAX_STEPS:e}",
                steps_shown(duration / t)
            );
        }
        total += steps;
    }
    let total = total * algorithms as f64;
    if total > MAX_TOTAL_STEPS {
        bail!(
            "the scenario asks for {} updates in all ({algorithms} algorithms x {} values of tau); the most is {MAX_TOTAL_STEPS:e}: shorten duration or the lists",
            steps_shown(total),
            taus.len()
        );
    }
    Ok(())
}

/// The simulated plant against every run: a servo that moves, a latency
/// shorter than the run.
fn check_plant(plant: &zd_control::SimulatedActuator, taus: &[f64], duration: f64) -> Result<()> {
    for &tau in taus {
        if let zd_control::Servo::Pd(p) = plant.servo {
            let gain = plant.servo.gain(tau);
            if p.checked_arx(tau).is_err()
                || gain.is_nan()
                || gain < zd_control::run::MIN_SERVO_GAIN
            {
                bail!(
                    "plant.servo_kp = {}, servo_kv = {}, servo_inertia = {}: at tau = {} s the servo cannot be sampled to finite numbers closing at least 1e-9 of the gap per step (kp/inertia or kv/inertia too large or too small)",
                    number_shown(p.kp),
                    number_shown(p.kv),
                    number_shown(p.inertia),
                    number_shown(tau)
                );
            }
        }
        if let zd_control::Servo::TimeConstant(t) = plant.servo {
            let gain = plant.servo.gain(tau);
            if gain.is_nan() || gain < zd_control::run::MIN_SERVO_GAIN {
                bail!(
                    "plant.servo_time_constant = {} s: at tau = {} s the servo closes under 1e-9 of the gap per step, and the arm would never move",
                    number_shown(t),
                    number_shown(tau)
                );
            }
        }
        let steps = (duration / tau).round();
        if plant.latency as f64 >= steps {
            bail!(
                "plant.latency = {} steps: not shorter than the run at tau = {} s ({steps} steps), so no command would act",
                plant.latency,
                number_shown(tau)
            );
        }
    }
    Ok(())
}

/// The algorithms as written, every one different: two entries that are
/// the same law (`"NI"` twice, `"lzlm-2018"` beside `"ZD-III"`) are
/// refused, naming both, and user formulas are labelled `user-1`,
/// `user-2`, … in order when there are several, so that every run's label
/// is its own.
fn algorithms_of(names: &[String]) -> Result<Vec<Algorithm>> {
    if names.is_empty() {
        bail!("algorithms: the list is empty");
    }
    let mut algorithms: Vec<Algorithm> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            name.parse::<Algorithm>()
                .map_err(|e| anyhow!("algorithms[{i}]: {e}"))
        })
        .collect::<Result<_>>()?;
    for (i, a) in algorithms.iter().enumerate() {
        if let Some(j) = algorithms[..i].iter().position(|b| b == a) {
            bail!(
                "algorithms[{i}] = {:?} is the same algorithm as algorithms[{j}] = {:?} ({a}): give each once",
                names[i],
                names[j]
            );
        }
    }
    let users = algorithms
        .iter()
        .filter(|a| a.user_formula().is_some())
        .count();
    if users > 1 {
        let user = |a: &&mut Algorithm| a.user_formula().is_some();
        for (k, a) in algorithms.iter_mut().filter(user).enumerate() {
            if let Algorithm::Zd(f) = a {
                *f = f.with_name(&format!("user-{}", k + 1))?;
            }
        }
    }
    Ok(algorithms)
}

fn limit_policy(field: &str, v: Option<&str>) -> Result<LimitPolicy> {
    v.map_or(Ok(LimitPolicy::Clamp), |text| {
        text.parse().map_err(|e| anyhow!("{field}: {e}"))
    })
}

fn derivative_of(v: Option<&str>, velocity_known: bool) -> Result<Derivative> {
    match v {
        None if velocity_known => Ok(Derivative::Known),
        None => Ok(Derivative::Estimated),
        Some(text) => text.parse().map_err(|e| anyhow!("derivative: {e}")),
    }
}

/// The `[limits]` table's motion limits for the robot's inputs.
fn motion_limits(s: &ScenarioFile, robot: &Robot) -> Result<Option<zd_core::MotionLimits>> {
    let Some(spec) = &s.limits else {
        return Ok(None);
    };
    match robot {
        Robot::Serial { chain, .. } => {
            let m = spec.for_chain(chain)?;
            if m.as_ref().map(|m| m.policy) == Some(zd_core::MotionPolicy::Qp) {
                refuse_locked_joints(chain)?;
            }
            Ok(m)
        }
        Robot::Stewart { .. } => spec.build(6, None),
    }
}

/// Under `policy = "qp"` every bounded joint needs a range to move in
/// (docs/redundancy.md): a joint whose lower and upper limits are equal is
/// refused, naming it.
fn refuse_locked_joints(chain: &SerialChain) -> Result<()> {
    let names = chain.joint_names();
    for (name, l) in names.iter().zip(chain.joint_limits()) {
        if let (Some(lo), Some(hi)) = (l.lower, l.upper) {
            if lo == hi {
                bail!(
                    "limits.policy = \"qp\": joint {name:?} is locked (lower = upper = {}): the QP has no range to move it in; widen its limits in the URDF or make it a fixed joint",
                    number_shown(lo)
                );
            }
        }
    }
    Ok(())
}

/// Keys that belong to the other kind of robot.
fn refuse(fields: &[(&str, bool)], why: &str) -> Result<()> {
    match fields.iter().find(|(_, given)| *given) {
        Some((field, _)) => bail!("{field}: {why}"),
        None => Ok(()),
    }
}

/// The paths of the obstacles that move (`[obstacles.path]`), by the
/// obstacle's index, each from the obstacle's `xyz` where its kind starts
/// at a start point.
fn obstacle_paths(s: &ScenarioFile, dir: &Path) -> Result<Vec<(usize, ObstaclePath)>> {
    let mut paths = Vec::new();
    for (i, table) in s.obstacles.iter().flatten().enumerate() {
        let Some(p) = &table.path else { continue };
        let start = Vector3::from(table.spec.xyz);
        let path = super::path::obstacle_path(p, dir, s.duration, start)
            .map_err(|e| anyhow!("obstacles[{i}].{e}"))?;
        paths.push((i, path));
    }
    Ok(paths)
}

/// The collision model of `[collision]` and `[[obstacles]]` (either
/// alone turns it on), with a note when `theta0` is already closer than
/// `d_safe`: the runs then start by moving the pair apart.
fn collision_model(
    s: &ScenarioFile,
    dir: &Path,
    robot: &Robot,
) -> Result<(Option<zd_collision::CollisionModel>, Option<String>)> {
    let Robot::Serial {
        chain,
        urdf,
        theta0,
        ..
    } = robot
    else {
        return Ok((None, None));
    };
    if s.collision.is_none() && s.obstacles.is_none() {
        return Ok((None, None));
    }
    let mut config = s.collision.clone().unwrap_or_default();
    config.srdf = config.srdf.map(|p| dir.join(p));
    config.package_path = config.package_path.iter().map(|p| dir.join(p)).collect();
    let mut obstacles = Vec::new();
    for (i, table) in s.obstacles.iter().flatten().enumerate() {
        let mut spec = table.spec.clone();
        if let Some(f) = spec.filename.as_mut() {
            if !f.starts_with("package://") && Path::new(f.as_str()).is_relative() {
                *f = dir.join(&*f).display().to_string();
            }
        }
        obstacles.push(spec.obstacle(i).map_err(|e| anyhow!("{e}"))?);
    }
    let model = zd_collision::CollisionModel::from_urdf_file(chain, urdf, &config, &obstacles)
        .map_err(|e| anyhow!("collision: {e}"))?;
    let mut data = model.data(chain);
    model
        .update(chain, theta0, &mut data)
        .map_err(|e| anyhow!("collision: {e}"))?;
    let note = data
        .nearest()
        .filter(|n| n.distance < config.d_safe)
        .map(|n| {
            let (a, b) = model.pair_names(n.pair).unwrap_or(("?", "?"));
            format!(
                "theta0 starts in collision: {a:?} and {b:?} are {:.6} m apart, under d_safe = {} m; the runs first move them apart",
                n.distance, config.d_safe
            )
        });
    Ok((Some(model), note))
}

fn serial_robot(s: &ScenarioFile, dir: &Path) -> Result<Start> {
    refuse(
        &[
            ("pose0", s.pose0.is_some()),
            ("geometry", s.geometry.is_some()),
            ("leg_limits", s.leg_limits.is_some()),
        ],
        "only for robot = \"stewart\"",
    )?;
    let urdf = dir.join(
        s.urdf
            .as_deref()
            .ok_or_else(|| anyhow!("urdf: required for a serial arm"))?,
    );
    let chain =
        SerialChain::from_urdf_file(&urdf, &ChainSpec::new(s.base.as_deref(), s.tip.as_deref()))
            .map_err(|e| anyhow!("urdf: {e}"))?;
    let task_name = s
        .task
        .as_deref()
        .ok_or_else(|| anyhow!("task: required for a serial arm (planar, position or pose)"))?;
    let task: Task = task_name.parse().map_err(|e| anyhow!("task: {e}"))?;
    let theta0 = theta0_of(s, &chain)?;
    // The tip's start pose anchors paths without an explicit centre.
    let mut data = chain.data();
    chain
        .forward_kinematics(&mut data, &theta0)
        .map_err(|e| anyhow!("theta0: {e}"))?;
    Ok(Start {
        position: data.tip_position(),
        rotation: *data.tip_rotation(),
        limits: limit_policy("joint_limits", s.joint_limits.as_deref())?,
        robot: Robot::Serial {
            chain: chain.into(),
            task,
            theta0,
            urdf,
        },
        task,
    })
}

/// The start joints: given (one per actuated joint, finite, within the
/// limits unless they are ignored) or the middle of the limits.
fn theta0_of(s: &ScenarioFile, chain: &SerialChain) -> Result<Vec<f64>> {
    let n = chain.dof();
    if n == 0 {
        bail!(
            "urdf: the chain from {:?} to {:?} has no actuated joints; name another base or tip",
            chain.base_link(),
            chain.tip_link()
        );
    }
    let theta0 = match &s.theta0 {
        Some(t) if t.len() != n => bail!(
            "theta0: has {} values but the chain has {n} actuated joints ({})",
            t.len(),
            chain.joint_names().join(", ")
        ),
        Some(t) => {
            if let Some(i) = t.iter().position(|v| !v.is_finite()) {
                bail!("theta0[{i}] is not finite");
            }
            t.clone()
        }
        None => chain.middle_configuration(),
    };
    if s.joint_limits.as_deref() != Some("ignore") {
        chain
            .check_limits(&theta0)
            .map_err(|e| anyhow!("theta0: {e} (joint_limits = \"ignore\" accepts it)"))?;
    }
    Ok(theta0)
}

fn stewart_robot(s: &ScenarioFile) -> Result<Start> {
    refuse(
        &[
            ("urdf", s.urdf.is_some()),
            ("base", s.base.is_some()),
            ("tip", s.tip.is_some()),
            ("task", s.task.is_some()),
            ("theta0", s.theta0.is_some()),
            ("joint_limits", s.joint_limits.is_some()),
        ],
        "not used for robot = \"stewart\" (the task is the platform pose; use pose0, [geometry], leg_limits)",
    )?;
    let geometry = s
        .geometry
        .clone()
        .unwrap_or_default()
        .build()
        .map_err(|e| anyhow!("geometry.{e}"))?;
    let pose0 = pose0_of(s.pose0.as_deref())?;
    geometry
        .inverse_kinematics(&pose0, &mut StewartData::default())
        .map_err(|e| anyhow!("pose0: {e}"))?;
    Ok(Start {
        robot: Robot::Stewart { geometry, pose0 },
        limits: limit_policy("leg_limits", s.leg_limits.as_deref())?,
        position: pose0.position,
        rotation: pose0.rotation,
        task: Task::Pose,
    })
}

/// `[x, y, z]` or `[x, y, z, roll, pitch, yaw]`; absent: the home pose.
fn pose0_of(v: Option<&[f64]>) -> Result<PlatformPose> {
    v.map_or(Ok(PlatformPose::home()), |v| {
        PlatformPose::from_values(v).map_err(|e| anyhow!("pose0: {e}"))
    })
}

/// A `tolerance` or `tolerance_rad` key.
fn positive(field: &str, v: Option<f64>) -> Result<Option<f64>> {
    match v {
        Some(x) if !x.is_finite() || x <= 0.0 => {
            bail!("{field} = {x}: must be finite and positive")
        }
        other => Ok(other),
    }
}

/// The `[watch]` table, checked.
fn watch(given: Option<zd_control::WatchConfig>) -> Result<zd_control::WatchConfig> {
    let w = given.unwrap_or_default();
    w.check().map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(w)
}

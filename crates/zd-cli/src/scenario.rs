//! Scenario files for `zd track` (TOML): what to track, with what, how long.
//!
//! Every field is checked when the file is read, and a bad one is a
//! one-line error naming it.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::Deserialize;
use zd_control::path::{
    Circle, Clover, CylinderRose, DesiredPath, FixedOrientation, Line, Lissajous, Waypoints,
};
use zd_control::run::{steps_shown, MAX_STEPS, MAX_TOTAL_STEPS};
use zd_control::{
    Algorithm, Derivative, LimitPolicy, SerialTracker, StewartConfig, StewartTracker, Tolerance,
    Tracker, TrackerConfig,
};
use zd_core::Damping;
use zd_kinematics::stewart::{PlatformPose, StewartGeometry};
use zd_kinematics::{ChainSpec, SerialChain, Task};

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
    match v {
        toml::Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(i, x)| number(x, &format!("[{i}]")))
            .collect(),
        one => Ok(vec![number(one, "")?]),
    }
}

/// The scenario file as written.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// `serial` (default) or `stewart`.
    pub robot: Option<String>,
    /// Serial arms: URDF file, relative to the scenario file.
    pub urdf: Option<String>,
    /// Base link.
    pub base: Option<String>,
    /// Tip link.
    pub tip: Option<String>,
    /// Serial arms: `planar`, `position` or `pose`.
    pub task: Option<String>,
    /// Serial arms: initial joint values (default: the middle of each joint's limits, 0 where unlimited).
    pub theta0: Option<Vec<f64>>,
    /// Stewart platforms: initial pose `[x, y, z]` or `[x, y, z, roll, pitch, yaw]` (default: home).
    pub pose0: Option<Vec<f64>>,
    /// Stewart platforms: anchors and leg limits (default: the paper's geometry, docs/tracking.md).
    pub geometry: Option<GeometrySpec>,
    /// Sampling gap(s) in seconds: a number or a list.
    pub tau: toml::Value,
    /// Run length in seconds.
    pub duration: f64,
    /// Gain h = λτ (default 0.1).
    pub h: Option<f64>,
    /// Algorithms: `NI`, catalogue trackers (`ZD-III`) or formula names.
    pub algorithms: Vec<String>,
    /// `known` or `unknown` (default: known for analytic paths, unknown for waypoints).
    pub derivative: Option<String>,
    /// `ignore`, `clamp` (default) or `error`, for joint limits.
    pub joint_limits: Option<String>,
    /// The same for a Stewart platform's leg limits.
    pub leg_limits: Option<String>,
    /// Largest steady-state position error (m) that still counts as
    /// tracking (default: 1 % of the path's size).
    pub tolerance: Option<f64>,
    /// The same for the orientation (rad, pose tasks; default 0.01).
    pub tolerance_rad: Option<f64>,
    /// Accept a task with more rows than the arm has joints (tracked in
    /// the least-squares sense).
    pub underactuated: Option<bool>,
    /// Damped least squares near singularities.
    pub damping: Option<DampingSpec>,
    /// The desired path.
    pub path: PathSpec,
}

/// The `[damping]` table: damped least squares engages when the smallest
/// singular value of the task Jacobian, position rows divided by the
/// chain's length, falls below `threshold`.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Unit-free `σ_min` threshold (default 0.05).
    pub threshold: Option<f64>,
    /// The damping reached at `σ_min = 0` (default 0.05).
    pub max_damping: Option<f64>,
}

impl DampingSpec {
    fn build(&self) -> Result<Damping> {
        let d = Damping::DEFAULT;
        let threshold = self.threshold.unwrap_or(d.threshold);
        let max_damping = self.max_damping.unwrap_or(d.max_damping);
        for (field, v) in [("threshold", threshold), ("max_damping", max_damping)] {
            if !v.is_finite() || v < 0.0 {
                bail!("damping.{field} = {v}: must be finite and at least 0");
            }
        }
        Ok(Damping {
            threshold,
            max_damping,
        })
    }
}

/// A Stewart geometry table: `[geometry]` in a scenario, or a file for `zd stewart`.
#[derive(Deserialize, Debug, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// Six base anchors `[x, y, z]` (base frame, m).
    pub base_anchors: Option<Vec<Vec<f64>>>,
    /// Six platform anchors `[x, y, z]` (platform frame, m).
    pub platform_anchors: Option<Vec<Vec<f64>>>,
    /// `[min, max]` leg length (m).
    pub leg_limits: Option<Vec<f64>>,
}

impl GeometrySpec {
    /// Reads a geometry file (TOML with the keys of the `[geometry]` table).
    pub fn load(file: &Path) -> Result<StewartGeometry> {
        let text = std::fs::read_to_string(file)
            .with_context(|| format!("cannot read geometry {}", shown(file)))?;
        let spec: GeometrySpec = toml::from_str(&text).map_err(|e| toml_error(file, &text, &e))?;
        spec.build("").with_context(|| shown(file))
    }

    /// The geometry; `prefix` names the table in messages (`"geometry."`).
    pub fn build(&self, prefix: &str) -> Result<StewartGeometry> {
        let default = StewartGeometry::default();
        let anchors = |field: &str,
                       v: &Option<Vec<Vec<f64>>>,
                       fallback: &[Vector3<f64>; 6]|
         -> Result<[Vector3<f64>; 6]> {
            let Some(v) = v else { return Ok(*fallback) };
            if v.len() != 6 {
                bail!("{prefix}{field}: needs 6 anchors, got {}", v.len());
            }
            let mut out = [Vector3::zeros(); 6];
            for (i, a) in v.iter().enumerate() {
                if a.len() != 3 {
                    bail!(
                        "{prefix}{field}[{i}]: needs [x, y, z], got {} values",
                        a.len()
                    );
                }
                if a.iter().any(|x| !x.is_finite()) {
                    bail!("{prefix}{field}[{i}] is not finite");
                }
                out[i] = Vector3::new(a[0], a[1], a[2]);
            }
            Ok(out)
        };
        let base = anchors("base_anchors", &self.base_anchors, default.base_anchors())?;
        let platform = anchors(
            "platform_anchors",
            &self.platform_anchors,
            default.platform_anchors(),
        )?;
        let g =
            StewartGeometry::new(base, platform).map_err(|e| anyhow!("{prefix}anchors: {e}"))?;
        match &self.leg_limits {
            None => Ok(g),
            Some(l) if l.len() == 2 => g
                .with_leg_limits(l[0], l[1])
                .map_err(|e| anyhow!("{prefix}leg_limits: {e}")),
            Some(l) => bail!(
                "{prefix}leg_limits: needs [min, max], got {} values",
                l.len()
            ),
        }
    }
}

/// The `[path]` table.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// `circle`, `clover`, `lissajous`, `line` or `waypoints`.
    pub kind: String,
    /// Circle and clover size (m).
    pub radius: Option<f64>,
    /// Period of circle, clover, Lissajous (s).
    pub period: Option<f64>,
    /// Centre `[x, y]` or `[x, y, z]`; absent: chosen so that r_d(0) is the tip's start.
    pub center: Option<Vec<f64>>,
    /// Lissajous amplitudes `[a_x, a_y]` (m).
    pub amplitude: Option<Vec<f64>>,
    /// Lissajous frequencies `[f_x, f_y]` (per period).
    pub frequency: Option<Vec<f64>>,
    /// Lissajous phase of x (rad).
    pub phase: Option<f64>,
    /// Line end point.
    pub end: Option<Vec<f64>>,
    /// Line travel time (s).
    pub time: Option<f64>,
    /// Waypoints CSV file (`t,x,y[,z]` rows), relative to the scenario file.
    pub file: Option<String>,
    /// Cylinder rose: angular speed ω (rad/s), default 0.6.
    pub speed: Option<f64>,
    /// Cylinder rose: petal factor k, default 2.5.
    pub petals: Option<f64>,
    /// Cylinder rose: base height z₀ (m), default 1.
    pub height: Option<f64>,
    /// Pose tasks: held orientation as roll, pitch, yaw (rad); default: the tip's start orientation.
    pub rpy: Option<Vec<f64>>,
}

/// The robot of a scenario.
pub enum Robot {
    /// A serial arm from URDF.
    Serial {
        /// The chain.
        chain: SerialChain,
        /// The task.
        task: Task,
        /// Initial joints.
        theta0: Vec<f64>,
        /// Where the URDF came from.
        urdf: PathBuf,
    },
    /// A Stewart platform.
    Stewart {
        /// Its geometry.
        geometry: StewartGeometry,
        /// Initial pose.
        pose0: PlatformPose,
    },
}

/// A scenario ready to run.
pub struct Scenario {
    /// What is tracked with.
    pub robot: Robot,
    /// Sampling gaps.
    pub taus: Vec<f64>,
    /// Run length.
    pub duration: f64,
    /// Gain.
    pub h: f64,
    /// Algorithms in order.
    pub algorithms: Vec<Algorithm>,
    /// Derivative mode.
    pub derivative: Derivative,
    /// Joint- or leg-limit policy.
    pub limits: LimitPolicy,
    /// The desired path.
    pub path: Box<dyn DesiredPath>,
    /// The `tolerance` and `tolerance_rad` keys as given.
    tolerance: (Option<f64>, Option<f64>),
    /// Least-squares tracking of a task with more rows than joints accepted.
    pub underactuated: bool,
    /// Damped least squares near singularities.
    pub damping: Damping,
    /// Where the scenario came from, for messages.
    pub file: PathBuf,
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn load(file: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(file)
            .with_context(|| format!("cannot read scenario {}", shown(file)))?;
        Self::parse(&text, file)
    }

    /// Reads and checks scenario text; `file` names it in errors and files
    /// it refers to (URDF, waypoints) are relative to its folder.
    ///
    /// # Errors
    /// A one-line error naming the field (and the line, for TOML syntax).
    pub fn parse(text: &str, file: &Path) -> Result<Self> {
        let parsed: ScenarioFile = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        let dir = file.parent().unwrap_or(Path::new("."));
        let mut scenario = Self::from_file(parsed, dir).with_context(|| shown(file))?;
        scenario.file = file.to_path_buf();
        Ok(scenario)
    }

    fn from_file(s: ScenarioFile, dir: &Path) -> Result<Self> {
        let taus = taus_of(&s.tau)?;
        if taus.is_empty() {
            bail!("tau: the list is empty");
        }
        for (i, t) in taus.iter().enumerate() {
            if !t.is_finite() || *t <= 0.0 {
                bail!("tau[{i}] = {t}: must be finite and positive (seconds)");
            }
        }
        if !s.duration.is_finite() || s.duration <= 0.0 {
            bail!(
                "duration = {}: must be finite and positive (seconds)",
                s.duration
            );
        }
        let mut total = 0.0;
        for &t in &taus {
            let steps = (s.duration / t).round();
            if !(2.0..=MAX_STEPS).contains(&steps) {
                bail!(
                    "duration / tau = {} updates for tau = {t:e} s: need between 2 and {MAX_STEPS:e}",
                    steps_shown(s.duration / t)
                );
            }
            total += steps;
        }
        let total = total * s.algorithms.len() as f64;
        if total > MAX_TOTAL_STEPS {
            bail!(
                "the scenario asks for {} updates in all ({} algorithms x {} values of tau); the most is {MAX_TOTAL_STEPS:e}: shorten duration or the lists",
                steps_shown(total),
                s.algorithms.len(),
                taus.len()
            );
        }
        let h = s.h.unwrap_or(0.1);
        if !h.is_finite() || h <= 0.0 {
            bail!("h = {h}: must be finite and positive");
        }
        if s.algorithms.is_empty() {
            bail!("algorithms: the list is empty");
        }
        let algorithms = s
            .algorithms
            .iter()
            .enumerate()
            .map(|(i, name)| {
                Algorithm::parse(name).ok_or_else(|| {
                    let known: Vec<&str> = std::iter::once("NI")
                        .chain(
                            zd_core::CATALOGUE
                                .iter()
                                .flat_map(|e| [e.algorithm, e.name]),
                        )
                        .collect();
                    anyhow!(
                        "algorithms[{i}]: unknown algorithm {name:?}; known: {}",
                        known.join(", ")
                    )
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let policy = |field: &str, v: &Option<String>| -> Result<LimitPolicy> {
            Ok(match v.as_deref() {
                None | Some("clamp") => LimitPolicy::Clamp,
                Some("ignore") => LimitPolicy::Ignore,
                Some("error") => LimitPolicy::Error,
                Some(other) => bail!("{field}: {other:?} is not one of ignore, clamp, error"),
            })
        };
        let (robot, limits, start, start_rotation, task) = match s.robot.as_deref() {
            None | Some("serial") => {
                for (field, given) in [
                    ("pose0", s.pose0.is_some()),
                    ("geometry", s.geometry.is_some()),
                    ("leg_limits", s.leg_limits.is_some()),
                ] {
                    if given {
                        bail!("{field}: only for robot = \"stewart\"");
                    }
                }
                let urdf = dir.join(
                    s.urdf
                        .as_deref()
                        .ok_or_else(|| anyhow!("urdf: required for a serial arm"))?,
                );
                let chain = SerialChain::from_urdf_file(
                    &urdf,
                    &ChainSpec::new(s.base.as_deref(), s.tip.as_deref()),
                )
                .map_err(|e| anyhow!("urdf: {e}"))?;
                let task_name = s.task.as_deref().ok_or_else(|| {
                    anyhow!("task: required for a serial arm (planar, position or pose)")
                })?;
                let task = Task::parse(task_name).ok_or_else(|| {
                    anyhow!("task: {task_name:?} is not one of planar, position, pose")
                })?;
                let n = chain.dof();
                if n == 0 {
                    bail!(
                        "urdf: the chain from {:?} to {:?} has no actuated joints; name another base or tip",
                        chain.base_link(),
                        chain.tip_link()
                    );
                }
                let theta0 = match &s.theta0 {
                    Some(t) => {
                        if t.len() != n {
                            bail!(
                                "theta0: has {} values but the chain has {} actuated joints ({})",
                                t.len(),
                                n,
                                chain.joint_names().join(", ")
                            );
                        }
                        if let Some(i) = t.iter().position(|v| !v.is_finite()) {
                            bail!("theta0[{i}] is not finite");
                        }
                        t.clone()
                    }
                    None => chain.middle_configuration(),
                };
                if s.joint_limits.as_deref() != Some("ignore") {
                    chain.check_limits(&theta0).map_err(|e| {
                        anyhow!("theta0: {e} (joint_limits = \"ignore\" accepts it)")
                    })?;
                }
                // The tip's start pose anchors paths without an explicit centre.
                let mut data = chain.data();
                chain
                    .forward_kinematics(&mut data, &theta0)
                    .map_err(|e| anyhow!("theta0: {e}"))?;
                let (p, r) = (data.tip_position(), *data.tip_rotation());
                let limits = policy("joint_limits", &s.joint_limits)?;
                (
                    Robot::Serial {
                        chain,
                        task,
                        theta0,
                        urdf,
                    },
                    limits,
                    p,
                    r,
                    task,
                )
            }
            Some("stewart") => {
                for (field, given) in [
                    ("urdf", s.urdf.is_some()),
                    ("base", s.base.is_some()),
                    ("tip", s.tip.is_some()),
                    ("task", s.task.is_some()),
                    ("theta0", s.theta0.is_some()),
                    ("joint_limits", s.joint_limits.is_some()),
                ] {
                    if given {
                        bail!("{field}: not used for robot = \"stewart\" (the task is the platform pose; use pose0, [geometry], leg_limits)");
                    }
                }
                let geometry = s.geometry.clone().unwrap_or_default().build("geometry.")?;
                let pose0 = match &s.pose0 {
                    None => PlatformPose::home(),
                    Some(v) if v.len() == 3 || v.len() == 6 => {
                        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                            bail!("pose0[{i}] is not finite");
                        }
                        let rpy = if v.len() == 6 {
                            [v[3], v[4], v[5]]
                        } else {
                            [0.0; 3]
                        };
                        PlatformPose::from_xyz_rpy([v[0], v[1], v[2]], rpy)
                            .map_err(|e| anyhow!("pose0: {e}"))?
                    }
                    Some(v) => bail!(
                        "pose0: needs [x, y, z] or [x, y, z, roll, pitch, yaw], got {} values",
                        v.len()
                    ),
                };
                let limits = policy("leg_limits", &s.leg_limits)?;
                let mut data = zd_kinematics::stewart::StewartData::default();
                geometry
                    .inverse_kinematics(&pose0, &mut data)
                    .map_err(|e| anyhow!("pose0: {e}"))?;
                (
                    Robot::Stewart { geometry, pose0 },
                    limits,
                    pose0.position,
                    pose0.rotation,
                    Task::Pose,
                )
            }
            Some(other) => bail!("robot: {other:?} is not one of serial, stewart"),
        };
        let (path, velocity_known) = build_path(
            &s.path,
            dir,
            (task, s.duration),
            start,
            start_rotation,
            matches!(robot, Robot::Stewart { .. }),
        )?;
        let derivative = match s.derivative.as_deref() {
            None if velocity_known => Derivative::Known,
            None => Derivative::Estimated,
            Some("known") => Derivative::Known,
            Some("unknown" | "estimated") => Derivative::Estimated,
            Some(other) => {
                bail!("derivative: {other:?} is not one of known, unknown (or estimated)")
            }
        };
        check_aliasing(&*path, &taus)?;
        let tolerance = (
            positive("tolerance", s.tolerance)?,
            positive("tolerance_rad", s.tolerance_rad)?,
        );
        if matches!(robot, Robot::Stewart { .. })
            && (s.underactuated.is_some() || s.damping.is_some())
        {
            bail!("underactuated, [damping]: only for serial arms");
        }
        let scenario = Self {
            robot,
            taus,
            duration: s.duration,
            h,
            algorithms,
            derivative,
            limits,
            path,
            tolerance,
            underactuated: s.underactuated.unwrap_or(false),
            damping: s
                .damping
                .map(|d| d.build())
                .transpose()?
                .unwrap_or(Damping::DEFAULT),
            file: PathBuf::new(),
        };
        // Build every tracker once (task size, gain range, formula
        // stability) before running any.
        for (a, name) in scenario.algorithms.iter().zip(&s.algorithms) {
            for &tau in &scenario.taus {
                scenario.tracker(*a, tau).map_err(|e| match e {
                    zd_control::ControlError::Underactuated { .. } => anyhow!("task: {e}"),
                    zd_control::ControlError::Core(_) => anyhow!("h: {name}: {e}"),
                    other => anyhow!("{name}: {other}"),
                })?;
            }
        }
        Ok(scenario)
    }

    /// A tracker for `algorithm` at `tau`, with the input it starts from.
    pub fn tracker(
        &self,
        algorithm: Algorithm,
        tau: f64,
    ) -> zd_control::Result<(Box<dyn Tracker>, Vec<f64>)> {
        match &self.robot {
            Robot::Serial {
                chain,
                task,
                theta0,
                ..
            } => {
                let mut c = TrackerConfig::new(algorithm, *task, tau);
                c.h = self.h;
                c.derivative = self.derivative;
                c.joint_limits = self.limits;
                c.underactuated = self.underactuated;
                c.damping = self.damping;
                Ok((
                    Box::new(SerialTracker::new(chain.clone(), c)?),
                    theta0.clone(),
                ))
            }
            Robot::Stewart { geometry, pose0 } => {
                let mut c = StewartConfig::new(algorithm, tau);
                c.h = self.h;
                c.derivative = self.derivative;
                c.leg_limits = self.limits;
                let mut t = StewartTracker::new(*geometry, c, *pose0)?;
                let legs = t.legs_at(pose0)?.to_vec();
                Ok((Box::new(t), legs))
            }
        }
    }

    /// The tolerance every run is judged against: the scenario's keys, or
    /// 1 % of the path's size and 0.01 rad.
    pub fn tolerance(&self) -> Tolerance {
        let default = Tolerance::for_size(self.path.size().unwrap_or(0.0));
        Tolerance {
            position: self.tolerance.0.unwrap_or(default.position),
            orientation: self.tolerance.1.unwrap_or(default.orientation),
        }
    }

    /// What loading the robot noticed and tolerated (the URDF's warnings).
    pub fn warnings(&self) -> &[String] {
        match &self.robot {
            Robot::Serial { chain, .. } => chain.warnings(),
            Robot::Stewart { .. } => &[],
        }
    }

    /// One line describing the robot and the task.
    pub fn describe(&self) -> String {
        match &self.robot {
            Robot::Serial {
                chain, task, urdf, ..
            } => format!(
                "{} ({} joints, task {}, path {}, derivative {:?}, h = {})",
                shown(urdf),
                chain.dof(),
                task.name(),
                self.path.name(),
                self.derivative,
                self.h
            ),
            Robot::Stewart { .. } => format!(
                "Stewart platform (6 legs, pose task, path {}, derivative {:?}, h = {})",
                self.path.name(),
                self.derivative,
                self.h
            ),
        }
    }

    /// The task the trackers control.
    pub fn task(&self) -> Task {
        match &self.robot {
            Robot::Serial { task, .. } => *task,
            Robot::Stewart { .. } => Task::Pose,
        }
    }
}

/// A periodic path must be sampled at least 20 times a period.
fn check_aliasing(path: &dyn DesiredPath, taus: &[f64]) -> Result<()> {
    let Some(period) = path.period() else {
        return Ok(());
    };
    if let Some(t) = taus.iter().find(|&&t| period < 20.0 * t) {
        bail!(
            "tau = {t:e} s samples the {} path's period of {period:e} s fewer than 20 times: the samples alias; use tau <= {:e} s",
            path.name(),
            period / 20.0
        );
    }
    Ok(())
}

/// Waypoints for a 3-D task need z, and must cover `[0, duration]`.
fn check_waypoints(w: &Waypoints, task: Task, duration: f64) -> Result<()> {
    if task.position_dim() == 3 && w.dimension() == 2 {
        bail!(
            "path.file: the rows are t,x,y without z, but the {} task is 3-D: give t,x,y,z",
            task.name()
        );
    }
    let (first, last) = w.time_range();
    if first > 0.0 || last < duration {
        bail!(
            "path.file: the waypoints run from t = {first} s to t = {last} s, but the run needs [0, {duration}] s"
        );
    }
    Ok(())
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

fn vec3(field: &str, v: &[f64], task: Task) -> Result<Vector3<f64>> {
    let ok_len = if task == Task::Planar {
        v.len() == 2 || v.len() == 3
    } else {
        v.len() == 3
    };
    if !ok_len {
        bail!(
            "path.{field}: needs {} values, got {}",
            if task == Task::Planar { "2 or 3" } else { "3" },
            v.len()
        );
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        bail!("path.{field}[{i}] is not finite");
    }
    Ok(Vector3::new(v[0], v[1], v.get(2).copied().unwrap_or(0.0)))
}

fn need(field: &str, v: Option<f64>) -> Result<f64> {
    v.ok_or_else(|| anyhow!("path.{field} is required for this path kind"))
}

fn pair(field: &str, v: &Option<Vec<f64>>) -> Result<[f64; 2]> {
    match v {
        Some(v) if v.len() == 2 => Ok([v[0], v[1]]),
        Some(v) => bail!("path.{field}: needs 2 values, got {}", v.len()),
        None => bail!("path.{field} is required for kind = \"lissajous\""),
    }
}

fn build_path(
    p: &PathSpec,
    dir: &Path,
    (task, duration): (Task, f64),
    start: Vector3<f64>,
    start_rotation: Matrix3<f64>,
    stewart: bool,
) -> Result<(Box<dyn DesiredPath>, bool)> {
    let start = if task == Task::Planar {
        Vector3::new(start.x, start.y, 0.0)
    } else {
        start
    };
    let center = p
        .center
        .as_deref()
        .map(|c| vec3("center", c, task))
        .transpose()?;
    let path_err = |e: zd_control::ControlError| anyhow!("{e}");
    let translational: Box<dyn DesiredPath> = match p.kind.as_str() {
        "circle" => {
            let (r, t) = (need("radius", p.radius)?, need("period", p.period)?);
            Box::new(
                match center {
                    Some(c) => Circle::new(c, r, t),
                    None => Circle::through(start, r, t),
                }
                .map_err(path_err)?,
            )
        }
        "clover" => {
            let (r, t) = (need("radius", p.radius)?, need("period", p.period)?);
            Box::new(
                match center {
                    Some(c) => Clover::new(c, r, t),
                    None => Clover::through(start, r, t),
                }
                .map_err(path_err)?,
            )
        }
        "lissajous" => {
            let (a, f) = (
                pair("amplitude", &p.amplitude)?,
                pair("frequency", &p.frequency)?,
            );
            let (phase, t) = (p.phase.unwrap_or(0.0), need("period", p.period)?);
            Box::new(
                match center {
                    Some(c) => Lissajous::new(c, a, f, phase, t),
                    None => Lissajous::through(start, a, f, phase, t),
                }
                .map_err(path_err)?,
            )
        }
        "line" => {
            let end = vec3(
                "end",
                p.end
                    .as_deref()
                    .ok_or_else(|| anyhow!("path.end is required for kind = \"line\""))?,
                task,
            )?;
            Box::new(Line::new(start, end, need("time", p.time)?).map_err(path_err)?)
        }
        "waypoints" => {
            let file = p
                .file
                .as_deref()
                .ok_or_else(|| anyhow!("path.file is required for kind = \"waypoints\""))?;
            let w = Waypoints::from_csv_file(&dir.join(file)).map_err(path_err)?;
            check_waypoints(&w, task, duration)?;
            Box::new(w)
        }
        "cylinder-rose" => {
            let rose = CylinderRose::new(
                p.speed.unwrap_or(0.6),
                p.radius.unwrap_or(0.2),
                p.petals.unwrap_or(2.5),
                p.height.unwrap_or(1.0),
            )
            .map_err(path_err)?;
            Box::new(rose)
        }
        other => bail!(
            "path.kind: {other:?} is not one of circle, clover, lissajous, line, waypoints, cylinder-rose"
        ),
    };
    let known = translational.velocity_known();
    if task != Task::Pose {
        if p.rpy.is_some() {
            bail!("path.rpy: only pose tasks have an orientation");
        }
        return Ok((translational, known));
    }
    let rotation = match &p.rpy {
        // A platform holds R_d = I unless told otherwise (Example 2); an arm its start orientation.
        None if stewart => Matrix3::identity(),
        None => start_rotation,
        Some(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
            *Rotation3::from_euler_angles(v[0], v[1], v[2]).matrix()
        }
        Some(_) => bail!("path.rpy: needs 3 finite values (roll, pitch, yaw in rad)"),
    };
    Ok((
        Box::new(FixedOrientation {
            path: translational,
            rotation,
        }),
        known,
    ))
}

/// A path as typed, with control characters (a newline in a file name)
/// escaped so that every message stays on one line.
fn shown(path: &Path) -> String {
    path.display().to_string().escape_debug().to_string()
}

/// One line: "FILE line L: message".
fn toml_error(file: &Path, text: &str, e: &toml::de::Error) -> anyhow::Error {
    let msg = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            anyhow!("{} line {line}: {msg}", shown(file))
        }
        None => anyhow!("{}: {msg}", shown(file)),
    }
}

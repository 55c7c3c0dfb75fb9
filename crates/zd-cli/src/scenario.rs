//! Scenario files for `zd track` (TOML): what to track, with what, how long.
//!
//! Every field is checked when the file is read, and a bad one is a
//! one-line error naming it.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::Deserialize;
use zd_control::path::{Circle, Clover, DesiredPath, FixedOrientation, Line, Lissajous, Waypoints};
use zd_control::{Algorithm, Derivative, LimitPolicy, SerialTracker, TrackerConfig};
use zd_kinematics::{ChainSpec, SerialChain, Task};

/// One value or a list (for `tau`).
#[derive(Deserialize, Debug, Clone)]
#[serde(untagged)]
pub enum OneOrMany {
    /// A single value.
    One(f64),
    /// A list.
    Many(Vec<f64>),
}

/// The scenario file as written.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// URDF file, relative to the scenario file.
    pub urdf: String,
    /// Base link.
    pub base: Option<String>,
    /// Tip link.
    pub tip: Option<String>,
    /// `planar`, `position` or `pose`.
    pub task: String,
    /// Initial joint values (default: the middle of each joint's limits, 0 where unlimited).
    pub theta0: Option<Vec<f64>>,
    /// Sampling gap(s) in seconds.
    pub tau: OneOrMany,
    /// Run length in seconds.
    pub duration: f64,
    /// Gain h = λτ (default 0.1).
    pub h: Option<f64>,
    /// Algorithms: `NI`, catalogue trackers (`ZD-III`) or formula names.
    pub algorithms: Vec<String>,
    /// `known` or `unknown` (default: known for analytic paths, unknown for waypoints).
    pub derivative: Option<String>,
    /// `ignore`, `clamp` (default) or `error`.
    pub joint_limits: Option<String>,
    /// The desired path.
    pub path: PathSpec,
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
    /// Pose tasks: held orientation as roll, pitch, yaw (rad); default: the tip's start orientation.
    pub rpy: Option<Vec<f64>>,
}

/// A scenario ready to run.
pub struct Scenario {
    /// The chain.
    pub chain: SerialChain,
    /// The task.
    pub task: Task,
    /// Initial joints.
    pub theta0: Vec<f64>,
    /// Sampling gaps.
    pub taus: Vec<f64>,
    /// Run length.
    pub duration: f64,
    /// Gain.
    pub h: f64,
    /// Algorithms in order, with their names as written.
    pub algorithms: Vec<Algorithm>,
    /// Derivative mode.
    pub derivative: Derivative,
    /// Joint-limit policy.
    pub limits: LimitPolicy,
    /// The desired path.
    pub path: Box<dyn DesiredPath>,
    /// Where the URDF came from.
    pub urdf: PathBuf,
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn load(file: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(file)
            .with_context(|| format!("cannot read scenario {}", file.display()))?;
        let parsed: ScenarioFile =
            toml::from_str(&text).map_err(|e| toml_error(file, &text, &e))?;
        let dir = file.parent().unwrap_or(Path::new("."));
        Self::from_file(parsed, dir).with_context(|| file.display().to_string())
    }

    fn from_file(s: ScenarioFile, dir: &Path) -> Result<Self> {
        let urdf = dir.join(&s.urdf);
        let chain = SerialChain::from_urdf_file(
            &urdf,
            &ChainSpec::new(s.base.as_deref(), s.tip.as_deref()),
        )
        .map_err(|e| anyhow!("urdf: {e}"))?;
        let task = Task::parse(&s.task)
            .ok_or_else(|| anyhow!("task: {:?} is not one of planar, position, pose", s.task))?;
        let n = chain.dof();
        let theta0 = match s.theta0 {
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
                t
            }
            None => chain.joint_limits().iter().map(|l| l.middle()).collect(),
        };
        let taus = match s.tau {
            OneOrMany::One(t) => vec![t],
            OneOrMany::Many(v) => v,
        };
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
        for &t in &taus {
            let steps = s.duration / t;
            if !(2.0..=1e8).contains(&steps) {
                bail!("duration / tau = {steps:.0} updates for tau = {t}: need between 2 and 1e8");
            }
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
        let limits = match s.joint_limits.as_deref() {
            None | Some("clamp") => LimitPolicy::Clamp,
            Some("ignore") => LimitPolicy::Ignore,
            Some("error") => LimitPolicy::Error,
            Some(other) => bail!("joint_limits: {other:?} is not one of ignore, clamp, error"),
        };
        // The tip's start pose anchors paths without an explicit centre.
        let mut data = chain.data();
        chain
            .forward_kinematics(&mut data, &theta0)
            .map_err(|e| anyhow!("theta0: {e}"))?;
        let start = data.tip_position();
        let start_rotation = *data.tip_rotation();
        let (path, velocity_known) = build_path(&s.path, dir, task, start, start_rotation)?;
        let derivative = match s.derivative.as_deref() {
            None if velocity_known => Derivative::Known,
            None => Derivative::Unknown,
            Some("known") => Derivative::Known,
            Some("unknown") => Derivative::Unknown,
            Some(other) => bail!("derivative: {other:?} is not one of known, unknown"),
        };
        // Check every tracker can be built (gain range, formula stability) before running any.
        for (a, name) in algorithms.iter().zip(&s.algorithms) {
            for &tau in &taus {
                let mut c = TrackerConfig::new(*a, task, tau);
                c.h = h;
                c.derivative = derivative;
                c.joint_limits = limits;
                SerialTracker::new(chain.clone(), c).map_err(|e| anyhow!("h: {name}: {e}"))?;
            }
        }
        Ok(Self {
            chain,
            task,
            theta0,
            taus,
            duration: s.duration,
            h,
            algorithms,
            derivative,
            limits,
            path,
            urdf,
        })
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
    task: Task,
    start: Vector3<f64>,
    start_rotation: Matrix3<f64>,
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
            Box::new(Waypoints::from_csv_file(&dir.join(file)).map_err(path_err)?)
        }
        other => {
            bail!("path.kind: {other:?} is not one of circle, clover, lissajous, line, waypoints")
        }
    };
    let known = translational.velocity_known();
    if task != Task::Pose {
        if p.rpy.is_some() {
            bail!("path.rpy: only pose tasks have an orientation");
        }
        return Ok((translational, known));
    }
    let rotation = match &p.rpy {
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

/// One line: "FILE line L: message".
fn toml_error(file: &Path, text: &str, e: &toml::de::Error) -> anyhow::Error {
    let msg = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            anyhow!("{} line {line}: {msg}", file.display())
        }
        None => anyhow!("{}: {msg}", file.display()),
    }
}

//! Scenario files for `zd track` (TOML): what to track, with what, how long.
//!
//! Every field is checked when the file is read, and a bad one is a
//! one-line error naming it. `schema` is the file as written, `build` turns
//! it into a [`Scenario`], `path` builds and checks the desired path.

mod build;
mod path;
mod schema;

pub use schema::{
    json_schema, load_geometry, DampingSpec, LimitsSpec, ListOrWord, ModelSpec, NumberOrWord,
    PlantSpec, ScenarioFile,
};

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use zd_control::path::DesiredPath;
use zd_control::run::number_shown;
use zd_control::{
    Algorithm, Derivative, LimitPolicy, SerialTracker, StewartConfig, StewartTracker, Tolerance,
    Tracker, TrackerConfig,
};
use zd_core::Damping;
use zd_kinematics::stewart::{PlatformPose, StewartGeometry};
use zd_kinematics::{SerialChain, Task};

/// A scenario that cannot be used: one line naming the file, the field
/// (or the TOML line) and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError {
    message: String,
}

impl std::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ScenarioError {}

impl From<anyhow::Error> for ScenarioError {
    /// The chain of causes on one line.
    fn from(e: anyhow::Error) -> Self {
        Self {
            message: format!("{e:#}").replace('\n', " "),
        }
    }
}

/// One run of a scenario, its tracker built when the scenario was read.
pub struct PreparedRun {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The sampling gap.
    pub tau: f64,
    /// The tracker, fresh.
    pub tracker: Box<dyn Tracker>,
    /// The input it starts from (joints, or legs).
    pub x0: Vec<f64>,
}

/// The robot of a scenario.
// One value per scenario: boxing the Stewart geometry would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum Robot {
    /// A serial arm from URDF.
    Serial {
        /// The chain, one model shared by every run's tracker.
        chain: std::sync::Arc<SerialChain>,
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

/// The path an obstacle's origin follows.
pub type ObstaclePath = std::sync::Arc<dyn DesiredPath>;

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
    /// Below the damping threshold, the exact step when the joints can
    /// take it ([`zd_control::ArmConfig::exact_within_limits`]; `None`:
    /// the arm's default).
    pub exact_within_limits: Option<bool>,
    /// The simulated plant every run closes its loop through.
    pub plant: zd_control::SimulatedActuator,
    /// What every run's law knows of the plant.
    pub model: zd_core::ActuatorModel,
    /// Velocity, acceleration and jerk limits on every run's commands.
    pub motion: Option<zd_core::MotionLimits>,
    /// What every run's health watch is told.
    pub watch: zd_control::WatchConfig,
    /// The start ramp the path was warped with (s; 0: none).
    pub start_ramp: f64,
    /// Serial arms: the secondary objectives in the task's null space.
    pub redundancy: zd_control::Redundancy,
    /// The posture they return to, when given (default: `theta0`).
    pub posture: Option<Vec<f64>>,
    /// Serial arms: the collision model every run keeps apart
    /// (`[collision]`, `[[obstacles]]`; docs/collision.md).
    pub collision: Option<zd_collision::CollisionModel>,
    /// Serial arms: the obstacles that move (`[obstacles.path]`), by their
    /// index in the collision model.
    pub obstacle_paths: Vec<(usize, ObstaclePath)>,
    /// Where the scenario came from, for messages.
    pub file: PathBuf,
    /// The other files it read (URDF, waypoints).
    pub(crate) read: Vec<PathBuf>,
    /// Every run's tracker, built once when the file was read.
    prepared: Vec<PreparedRun>,
    /// Settings that have no effect on this robot ([`Scenario::notes`]).
    notes: Vec<String>,
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn load(file: &Path) -> std::result::Result<Self, ScenarioError> {
        let text = read_file(file, zd_core::FileCap::SCENARIO, "scenario")?;
        Self::parse(&text, file)
    }

    /// Reads and checks scenario text; `file` names it in errors and files
    /// it refers to (URDF, waypoints) are relative to its folder.
    ///
    /// # Errors
    /// A one-line error naming the field (and the line, for TOML syntax).
    pub fn parse(text: &str, file: &Path) -> std::result::Result<Self, ScenarioError> {
        let parsed: ScenarioFile = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        let dir = file.parent().unwrap_or(Path::new("."));
        let mut scenario = Self::from_file(parsed, dir).with_context(|| shown(file))?;
        scenario.file = file.to_path_buf();
        Ok(scenario)
    }

    /// The runs in order (every algorithm at every τ), each with the
    /// tracker built when the file was read; taking them leaves none.
    pub fn take_runs(&mut self) -> Vec<PreparedRun> {
        std::mem::take(&mut self.prepared)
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
                c.law.h = self.h;
                c.law.derivative = Some(self.derivative);
                c.law.limits = self.limits;
                c.law.underactuated = self.underactuated;
                c.arm.damping = self.damping;
                if let Some(exact) = self.exact_within_limits {
                    c.arm.exact_within_limits = exact;
                }
                c.law.model = self.model.clone();
                c.law.watch = self.watch;
                c.arm.redundancy = self.redundancy;
                let mut t = SerialTracker::new(std::sync::Arc::clone(chain), c)?;
                if let Some(m) = &self.motion {
                    t = t.with_motion_limits(m)?;
                }
                if let Some(p) = &self.posture {
                    t = t.with_posture_reference(p)?;
                }
                if let Some(m) = &self.collision {
                    t = t.with_collision(m.clone())?;
                }
                for (index, path) in &self.obstacle_paths {
                    t = t.with_obstacle_path(*index, std::sync::Arc::clone(path))?;
                }
                Ok((Box::new(t), theta0.clone()))
            }
            Robot::Stewart { geometry, pose0 } => {
                let mut c = StewartConfig::new(algorithm, tau);
                c.law.h = self.h;
                c.law.derivative = Some(self.derivative);
                c.law.limits = self.limits;
                c.law.model = self.model.clone();
                c.law.watch = self.watch;
                let mut t = StewartTracker::new(*geometry, c, *pose0)?;
                if let Some(m) = &self.motion {
                    t = t.with_motion_limits(m)?;
                }
                let legs = t.legs_at(pose0)?.to_vec();
                Ok((Box::new(t), legs))
            }
        }
    }

    /// The names of the robot's inputs, for trace columns: the URDF's
    /// actuated joints, or `leg1` to `leg6`.
    pub fn input_names(&self) -> Vec<String> {
        match &self.robot {
            Robot::Serial { chain, .. } => {
                chain.joint_names().iter().map(|s| s.to_string()).collect()
            }
            Robot::Stewart { .. } => (1..=6).map(|i| format!("leg{i}")).collect(),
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

    /// Why the runs report no cycle drift although the path repeats: its
    /// parts have no common period ([`zd_control::path::common_period`],
    /// docs/redundancy.md). `None` when the drift is measured or the path
    /// does not repeat at all.
    pub fn cycle_note(&self) -> Option<String> {
        let period = self.path.period()?;
        if self.path.lap().is_some() {
            return None;
        }
        Some(format!(
            "no cycle drift: the {} path's motions (the fastest repeating every {period:.6} s) have no common period (their periods' ratio is no fraction with a denominator of at most {})",
            self.path.name(),
            zd_control::path::MAX_PERIOD_DENOMINATOR
        ))
    }

    /// Settings of the file that are valid but have no effect on this
    /// robot, each in a line naming it (`[redundancy] has no effect here:
    /// …`).
    pub fn notes(&self) -> &[String] {
        &self.notes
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
                "{} ({} joints, task {}, path {}, derivative {}, h = {})",
                shown(urdf),
                chain.dof(),
                task.name(),
                self.path.name(),
                self.derivative,
                number_shown(self.h)
            ),
            Robot::Stewart { .. } => format!(
                "Stewart platform (6 legs, pose task, path {}, derivative {}, h = {})",
                self.path.name(),
                self.derivative,
                number_shown(self.h)
            ),
        }
    }

    /// Every file the scenario was read from: itself, its URDF, its
    /// waypoints (what no output may overwrite).
    pub fn input_files(&self) -> Vec<PathBuf> {
        std::iter::once(self.file.clone())
            .chain(self.read.iter().cloned())
            .collect()
    }

    /// The task the trackers control.
    pub fn task(&self) -> Task {
        match &self.robot {
            Robot::Serial { task, .. } => *task,
            Robot::Stewart { .. } => Task::Pose,
        }
    }
}

/// The text of `file`, a `kind` of file (`scenario`, `geometry`) of at most
/// `cap` bytes (docs/tracking.md): "cannot read scenario FILE: …" when it
/// cannot be read, "FILE is larger than the 16 MiB a scenario may be" past
/// the cap.
pub(crate) fn read_file(
    file: &Path,
    cap: zd_core::FileCap,
    kind: &str,
) -> std::result::Result<String, ScenarioError> {
    zd_core::read_text(file, cap).map_err(|e| {
        let msg = match e {
            zd_core::FileError::Io { message, .. } => {
                format!("cannot read {kind} {}: {message}", shown(file))
            }
            too_large => too_large.to_string(),
        };
        ScenarioError::from(anyhow::anyhow!(msg))
    })
}

/// A path as typed, with control characters (a newline in a file name)
/// escaped so that every message stays on one line.
pub fn shown(path: &Path) -> String {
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

//! The one error type of zd-control.

use zd_core::{CoreError, InputError, InputName, LimitViolation};
use zd_kinematics::KinematicsError;

/// Everything that can go wrong building a tracker, stepping it or running it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A bad input (a wrong length, a non-finite value, a parameter out of
    /// its domain), in the workspace's shared words, whichever layer found it.
    #[error(transparent)]
    Input(#[from] InputError),
    /// From the formulas, the stepper or the linear algebra.
    #[error(transparent)]
    Core(CoreError),
    /// From the kinematics.
    #[error(transparent)]
    Kinematics(KinematicsError),
    /// A collision model that cannot be built or queried (a mesh, an SRDF,
    /// an obstacle; docs/collision.md).
    #[error(transparent)]
    Collision(zd_collision::CollisionError),
    /// A commanded input (a joint, a leg) outside its limits under
    /// `LimitPolicy::Error`, or a given joint value outside them.
    #[error(transparent)]
    Limit(LimitViolation),
    /// A command beyond a velocity, acceleration or jerk limit under
    /// `MotionPolicy::Error`.
    #[error("{input} would move with {quantity} {value:.6}, beyond its limit {limit:.6}")]
    MotionLimit {
        /// The input, named (`joint "panda_joint1"`, `leg 3`).
        input: InputName,
        /// `velocity`, `acceleration` or `jerk`.
        quantity: &'static str,
        /// The commanded value (per second, second², second³).
        value: f64,
        /// Its limit.
        limit: f64,
    },
    /// A task with more rows than the chain has joints, without the opt-in.
    #[error("the {task} task has {rows} rows but the chain has only {joints} actuated joints: it cannot be tracked exactly (opt in to underactuated tracking for least squares)")]
    Underactuated {
        /// The task's name.
        task: &'static str,
        /// Its rows.
        rows: usize,
        /// The chain's actuated joints.
        joints: usize,
    },
    /// A configuration value that cannot be used.
    #[error("{field}: {reason}")]
    InvalidConfig {
        /// Which setting.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A desired rotation that is not a rotation (not orthonormal, or a
    /// reflection): an all-zero matrix, a typo, an unnormalised product.
    #[error("{what} is not a rotation: max |RᵀR − I| = {orthogonality:.3e}, det R = {determinant:.6} (need an orthonormal matrix with det +1)")]
    NotARotation {
        /// Which argument.
        what: &'static str,
        /// Largest entry of `|RᵀR − I|`.
        orthogonality: f64,
        /// Its determinant.
        determinant: f64,
    },
    /// A desired path that cannot be built (bad waypoints, parameters).
    #[error("path: {reason}")]
    Path {
        /// What is wrong, with where (e.g. the CSV line).
        reason: String,
    },
    /// A written path ([`crate::path::PathSpec`]) with a key missing or
    /// malformed, named.
    #[error("path.{key}: {reason}")]
    PathKey {
        /// The key (`radius`, `center[1]`).
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A tracking run produced a non-finite state.
    #[error("run diverged at step {step} (t = {time:.6} s): the state is not finite")]
    Diverged {
        /// Step index.
        step: usize,
        /// Time.
        time: f64,
    },
    /// The loop is running away (a model that does not match the actuator,
    /// an untold latency): the tracker's health watch saw one of the causes
    /// of [`DivergingCause`] (docs/reliability.md, "The health watch").
    /// Unlike the other errors of a step it comes after the step was taken:
    /// the tracker's state has moved on, and the loop should stop.
    #[error("the loop diverges: {} (is the actuator model or its latency wrong?)", diverging_text(*error, *gap, *cause))]
    Diverging {
        /// The largest task error (m or rad) of the last two windows.
        error: f64,
        /// The gap `‖x_{k+1} − x_k‖_∞` the last command asked for.
        gap: f64,
        /// Which rule of the watch ended the loop.
        cause: DivergingCause,
    },
    /// A run its observer stopped (a user's interrupt, say).
    #[error("run stopped at step {step} (t = {time:.6} s)")]
    Interrupted {
        /// Step index.
        step: usize,
        /// Time.
        time: f64,
    },
    /// An update inside a run failed: the error, with the step it happened at.
    // Not `source`: the message already holds the inner error, and a source
    // would print it twice in a chain of causes.
    #[error("step {step} (t = {time:.6} s): {error}")]
    AtStep {
        /// Step index.
        step: usize,
        /// Time.
        time: f64,
        /// What the update reported.
        error: Box<ControlError>,
    },
}

impl ControlError {
    /// Whether this is a divergence: a next state that came out non-finite
    /// from finite inputs ([`zd_core::CoreError::Diverged`]) or a run that
    /// diverged ([`ControlError::Diverged`]).
    pub fn is_divergence(&self) -> bool {
        match self {
            ControlError::Diverged { .. }
            | ControlError::Diverging { .. }
            | ControlError::Core(CoreError::Diverged { .. }) => true,
            ControlError::AtStep { error, .. } => error.is_divergence(),
            _ => false,
        }
    }
}

/// Which rule of the health watch ended a loop ([`ControlError::Diverging`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DivergingCause {
    /// The task error and the command gap both grew tenfold in each of two
    /// windows in a row.
    Growth,
    /// Every command of a window was held at its gap bound from the
    /// measurement, and the error did not shrink meanwhile.
    Held,
    /// The task error rose past `bound` (m or rad, the watch's tolerance)
    /// and stayed there for the watch's `diverge_after`, its commands held
    /// at their gap bound or at the inputs' limits.
    Excess {
        /// The bound it stayed past.
        bound: f64,
    },
    /// A value of the actuator model's own state (its predicted velocity,
    /// the arm's dynamics there) came out non-finite.
    ModelState {
        /// Which value.
        what: &'static str,
    },
}

/// What [`ControlError::Diverging`] saw, in words.
fn diverging_text(error: f64, gap: f64, cause: DivergingCause) -> String {
    match cause {
        DivergingCause::Held => format!(
            "every command of the last 0.025 s was held at its gap bound from the measurement, and the task error did not shrink (the last command asked for a gap of {gap:.3e}; task error up to {error:.3e})"
        ),
        DivergingCause::Growth => format!(
            "the task error ({error:.3e}) and the command's gap from the measurement ({gap:.3e}) grew tenfold in each of the last two windows of 0.025 s"
        ),
        DivergingCause::ModelState { what } => format!(
            "the actuator model's own state is no longer finite ({what})"
        ),
        DivergingCause::Excess { bound } => format!(
            "the task error rose window after window past {bound:.3e} and stayed there, the commands held at their limits (task error up to {error:.3e})"
        ),
    }
}

/// Shorthand for `Result<T, ControlError>`.
pub type Result<T> = std::result::Result<T, ControlError>;

/// Input errors keep their one name at this layer, wherever they were found.
impl From<CoreError> for ControlError {
    fn from(e: CoreError) -> Self {
        match e {
            CoreError::Input(i) => ControlError::Input(i),
            CoreError::Limit(v) => ControlError::Limit(v),
            other => ControlError::Core(other),
        }
    }
}

impl From<zd_collision::CollisionError> for ControlError {
    fn from(e: zd_collision::CollisionError) -> Self {
        match e {
            zd_collision::CollisionError::Input(i) => ControlError::Input(i),
            zd_collision::CollisionError::Kinematics(k) => k.into(),
            other => ControlError::Collision(other),
        }
    }
}

impl From<KinematicsError> for ControlError {
    fn from(e: KinematicsError) -> Self {
        match e {
            KinematicsError::Input(i) => ControlError::Input(i),
            KinematicsError::Limit(v) => ControlError::Limit(v),
            other => ControlError::Kinematics(other),
        }
    }
}

//! Look-ahead trackers: NI and ZD over any formula for serial arms
//! and Stewart platforms (docs/tracking.md), one stepping law for all.

mod algorithm;
mod bounds;
mod law;
mod orientation;
mod plant;
mod redundancy;
mod serial;
mod stats;
mod stewart;

pub use algorithm::{Algorithm, ParseAlgorithmError};
pub use bounds::BrokenBound;
pub use law::{check_rotation, ROTATION_TOLERANCE};
pub use stats::{StepInfo, TrackerStats};

pub use orientation::rotation_log;
pub use plant::{LawConfig, MapInfo, Measured, Plant, ZdTracker};
pub use redundancy::{Redundancy, RedundancyOptions};
pub use serial::{SerialArm, SerialTracker, TrackerConfig};
pub use stewart::{StewartConfig, StewartPlatform, StewartTracker};

pub use zd_core::{
    ActuatorModel, Derivative, GainReport, HistorySource, LimitPolicy, MotionLimits, MotionPolicy,
    ServoEstimate, ServoGain,
};

use crate::error::Result;
use crate::path::PathSample;

/// What every tracker offers a runner: one real-time update and the error
/// and tip pose at a given input. [`ZdTracker`] has the same methods under
/// the same names, so a tracker is used alike with or without the trait.
pub trait Tracker {
    /// Length of the input vector (joints or legs).
    fn input_dim(&self) -> usize;
    /// Sampling gap τ.
    fn tau(&self) -> f64;
    /// The algorithm (its [`Algorithm::name`] goes into reports).
    fn algorithm(&self) -> &Algorithm;
    /// One update: from the desired sample at `t_k` and the measured input
    /// `x_k`, writes `x_{k+1}`.
    ///
    /// # Errors
    /// The tracker's own; the state is unchanged on error.
    fn step(&mut self, desired: &PathSample, x_k: &[f64], x_next: &mut [f64]) -> Result<StepInfo>;
    /// `(‖p − p_d‖, ‖log(R R_dᵀ)‖)` at input `x`.
    ///
    /// # Errors
    /// Kinematics errors.
    fn task_error(&mut self, x: &[f64], desired: &PathSample) -> Result<(f64, f64)>;
    /// The effector's pose (position and rotation) at input `x`.
    ///
    /// # Errors
    /// Kinematics errors.
    fn tip_pose(&mut self, x: &[f64]) -> Result<Measured>;
    /// The effector's pose at input `x` with the task error there (what a
    /// runner judges a true input by): [`Tracker::tip_pose`] and
    /// [`Tracker::task_error`] at once, which a tracker may do with one
    /// forward kinematics.
    ///
    /// # Errors
    /// Kinematics errors.
    fn pose_and_error(&mut self, x: &[f64], desired: &PathSample) -> Result<(Measured, f64, f64)> {
        let (p, o) = self.task_error(x, desired)?;
        Ok((self.tip_pose(x)?, p, o))
    }
    /// Counters so far.
    fn stats(&self) -> TrackerStats;
    /// How many steps ahead the desired sample handed to [`Tracker::step`]
    /// must be: the latency in the law's model of its plant, plus one for
    /// DIK, which steps toward the next sample (0 by default).
    fn lead_steps(&self) -> usize {
        0
    }
    /// `(lower, upper)` per input, ±∞ where there is none (what a run's
    /// [`crate::RunSummary::min_limit_distance`] is measured against;
    /// none by default).
    fn input_limits(&self) -> Vec<(f64, f64)> {
        Vec::new()
    }
    /// The input the first clamp of its life held, in words (`joint
    /// "panda_joint2"`); none by default.
    fn first_clamped(&self) -> Option<String> {
        None
    }
    /// Why the bounds held the task, in words, when they did on any step
    /// (bounds as constraints; a run is then at best degraded).
    fn bounds_note(&self) -> Option<String> {
        None
    }
    /// The servo gain the law makes up for now: the known one, or its
    /// accepted online estimate (`None` without a servo in its model, or
    /// while no estimate has been accepted: "not identified").
    fn servo_gain(&self) -> Option<f64> {
        None
    }
    /// Where the gain sits in the formula's stability analysis.
    fn gain_report(&self) -> GainReport;
    /// A note when the tracker follows its task only in the least-squares
    /// sense (fewer inputs than task rows, accepted by opt-in); `None` otherwise.
    fn least_squares_note(&self) -> Option<String> {
        None
    }
}

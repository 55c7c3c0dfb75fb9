//! Look-ahead trackers: NI and ZD over any formula for serial arms
//! and Stewart platforms (docs/tracking.md), one stepping law for all.

mod algorithm;
mod bounds;
mod health;
mod law;
mod orientation;
mod plant;
mod redundancy;
mod serial;
mod stats;
mod stewart;

pub use algorithm::{Algorithm, ParseAlgorithmError};
pub use bounds::{BrokenBound, ConstraintRows};
pub use health::{
    HealthFlags, WatchConfig, GAP_FACTOR, HEALTH_ERROR_FLOOR, HEALTH_GAP_FLOOR, HEALTH_GROWTH,
    HEALTH_WINDOW, HOLD_SHRINK, MISMATCH_SHARE, MODEL_MISS_NOTE, MODEL_MISS_WINDOWS, RISE_FACTOR,
};
pub use law::{check_rotation, ROTATION_TOLERANCE};
pub use stats::{StepInfo, StepStatus, TrackerStats};

pub use orientation::rotation_log;
pub use plant::{LawConfig, MapInfo, Measured, Plant, ZdTracker};
pub use redundancy::{Redundancy, RedundancyOptions};
pub use serial::{ArmConfig, SerialArm, SerialTracker, TrackerConfig};
pub use stewart::{StewartConfig, StewartPlatform, StewartTracker};

pub use zd_core::{
    ActuatorModel, Derivative, GainReport, HistorySource, LimitPolicy, MotionLimits, MotionPolicy,
    ServoEstimate, ServoGain,
};

use crate::error::Result;
use crate::path::PathSample;

/// What a runner needs of a tracker: one real-time update, the error and
/// tip pose at a true input, and at the end of the run its report. The
/// trackers' other methods ([`ZdTracker::task_error`],
/// [`ZdTracker::tip_pose`], [`ZdTracker::stats`], …) are their own.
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
    /// The effector's pose at input `x` with the task error there,
    /// `(‖p − p_d‖, ‖log(R R_dᵀ)‖)`: what a runner judges a true input by.
    ///
    /// # Errors
    /// Kinematics errors.
    fn pose_and_error(&mut self, x: &[f64], desired: &PathSample) -> Result<(Measured, f64, f64)>;
    /// How many steps ahead the desired sample handed to [`Tracker::step`]
    /// must be: the latency in the law's model of its plant, plus one for
    /// DIK, which steps toward the next sample (0 by default).
    fn lead_steps(&self) -> usize {
        0
    }
    /// The world moves on to time `t` (s) before the step at `t`: the
    /// obstacles given paths move along them (nothing by default). A run
    /// ([`crate::run_closed_loop`]) calls it before each step.
    ///
    /// # Errors
    /// As [`crate::Plant::advance`].
    fn advance(&mut self, t: f64) -> Result<()> {
        let _ = t;
        Ok(())
    }
    /// `(lower, upper)` per input, ±∞ where there is none (what a run's
    /// [`crate::RunSummary::min_limit_distance`] is measured against;
    /// none by default).
    fn input_limits(&self) -> Vec<(f64, f64)> {
        Vec::new()
    }
    /// What the tracker reports of its run so far: counters, gain, servo
    /// gain, and the notes a verdict weighs.
    fn report(&self) -> TrackerReport;
}

/// What a tracker reports of its run, for the run's summary and verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackerReport {
    /// Counters so far.
    pub stats: TrackerStats,
    /// Where the gain sits in the formula's stability analysis.
    pub gain: GainReport,
    /// The servo gain the law makes up for now: the known one, or its
    /// accepted online estimate (`None` without a servo in its model, or
    /// while no estimate has been accepted: "not identified").
    pub servo_gain: Option<f64>,
    /// The input the first clamp of its life held, in words (`joint
    /// "panda_joint2"`).
    pub first_clamped: Option<String>,
    /// Why the bounds held the task, in words, when they did on any step
    /// (bounds as constraints; a run is then at best degraded).
    pub bounds: Option<String>,
    /// Why collision pairs held the task, in words, when they did on any
    /// step (the run is then at best degraded).
    pub collision: Option<String>,
    /// The two names of the collision pair that came closest
    /// ([`TrackerStats::min_distance`]).
    pub min_distance_pair: Option<(String, String)>,
    /// A note when the tracker follows its task only in the least-squares
    /// sense (fewer inputs than task rows, accepted by opt-in).
    pub least_squares: Option<String>,
    /// A note when the null-space objectives asked for more than the
    /// joints' rate caps and were scaled down (a run is then at best
    /// degraded).
    pub objectives: Option<String>,
    /// Per input, a second-order servo's fit identified online (`None`
    /// where none was accepted: "not identified"); empty unless the law's
    /// model identifies one.
    pub identified: Vec<Option<zd_core::IdentifiedServo>>,
}

impl TrackerReport {
    /// Counters and gain alone, no notes (a tracker with nothing more to say).
    pub fn new(stats: TrackerStats, gain: GainReport) -> Self {
        Self {
            stats,
            gain,
            servo_gain: None,
            first_clamped: None,
            bounds: None,
            collision: None,
            min_distance_pair: None,
            least_squares: None,
            objectives: None,
            identified: Vec::new(),
        }
    }
}

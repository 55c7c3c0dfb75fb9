//! Look-ahead trackers: NI and ZD over any formula for serial arms
//! and Stewart platforms (docs/tracking.md), one stepping law for all.

mod law;
mod orientation;
mod plant;
mod serial;
mod stewart;

pub use orientation::rotation_log;
pub use plant::{LawConfig, MapInfo, Measured, Plant, ZdTracker};
pub use serial::{SerialArm, SerialTracker, TrackerConfig};
pub use stewart::{StewartConfig, StewartPlatform, StewartTracker};

use nalgebra::Vector3;
pub use zd_core::{Derivative, GainReport, LimitPolicy};
use zd_core::{Formula, CATALOGUE};

use crate::error::Result;
use crate::path::PathSample;

/// A tracking algorithm.
// A formula is a few hundred bytes of exact data; the enum is a `Copy`
// configuration value built once, so boxing it would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Algorithm {
    /// Newton iteration, the conventional method: `θ_{k+1} = θ_k − J⁺(g(θ_k) − r_d,k)`; error O(τ).
    Newton,
    /// Zeroing dynamics discretized by a formula of precision `p`; error O(τ^{p+1}).
    Zd(Formula),
}

impl Algorithm {
    /// `"NI"`, a catalogue tracker (`"ZD-III"`) or a catalogue formula name
    /// (`"lzlm-2018"`), ignoring case.
    pub fn parse(name: &str) -> Option<Self> {
        if name.eq_ignore_ascii_case("NI") {
            return Some(Algorithm::Newton);
        }
        zd_core::catalogue(name).map(Algorithm::Zd)
    }

    /// ZD with a user formula.
    pub fn with_formula(formula: Formula) -> Self {
        Algorithm::Zd(formula)
    }

    /// Report name: `"NI"`, the catalogue tracker name (`"ZD-III"`), or the formula's name.
    pub fn name(&self) -> &'static str {
        match self {
            Algorithm::Newton => "NI",
            Algorithm::Zd(f) => CATALOGUE
                .iter()
                .find(|e| e.name == f.name() && e.formula().coefficients() == f.coefficients())
                .map_or(f.name(), |e| e.algorithm),
        }
    }

    /// The error order theory predicts: 1 for NI, `p + 1` for ZD.
    pub fn expected_order(&self) -> usize {
        match self {
            Algorithm::Newton => 1,
            Algorithm::Zd(f) => f.order() + 1,
        }
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// The effector's actual position at `x_k` (the FK the update computed).
    pub position: Vector3<f64>,
    /// `‖position part of e_k‖` at the measured `θ_k`.
    pub position_error: f64,
    /// `‖log(R_a R_dᵀ)‖` at `θ_k` (0 unless the task is a pose).
    pub orientation_error: f64,
    /// Whether damped least squares engaged.
    pub damped: bool,
    /// How many joints were clamped.
    pub clamped: usize,
}

/// Counters over the tracker's life.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerStats {
    /// Steps taken.
    pub steps: u64,
    /// Joint clamps (a step clamping two joints counts two).
    pub clamps: u64,
    /// Steps in which damping engaged.
    pub damped_steps: u64,
    /// Smallest singular value of the task Jacobian seen (serial arms;
    /// `∞` where it is not measured per step).
    pub min_sigma: f64,
}

impl TrackerStats {
    /// All counters at zero.
    pub fn new() -> Self {
        Self {
            steps: 0,
            clamps: 0,
            damped_steps: 0,
            min_sigma: f64::INFINITY,
        }
    }

    pub(crate) fn record(&mut self, clamped: usize, damped: bool, sigma: f64) {
        self.steps += 1;
        self.clamps += clamped as u64;
        self.damped_steps += u64::from(damped);
        self.min_sigma = self.min_sigma.min(sigma);
    }
}

impl Default for TrackerStats {
    fn default() -> Self {
        Self::new()
    }
}

/// What every tracker offers a runner: one real-time update and the error
/// and tip position at a given input.
pub trait Tracker {
    /// Length of the input vector (joints or legs).
    fn input_dim(&self) -> usize;
    /// Sampling gap τ.
    fn tau(&self) -> f64;
    /// Algorithm name for reports.
    fn algorithm_name(&self) -> &'static str;
    /// One update: from the desired sample at `t_k` and the measured input
    /// `x_k`, writes `x_{k+1}`.
    ///
    /// # Errors
    /// The tracker's own; the state is unchanged on error.
    fn update(&mut self, desired: &PathSample, x_k: &[f64], x_next: &mut [f64])
        -> Result<StepInfo>;
    /// `(‖p − p_d‖, ‖log(R R_dᵀ)‖)` at input `x`.
    ///
    /// # Errors
    /// Kinematics errors.
    fn error_at(&mut self, x: &[f64], desired: &PathSample) -> Result<(f64, f64)>;
    /// The effector position at input `x`.
    ///
    /// # Errors
    /// Kinematics errors.
    fn position_at(&mut self, x: &[f64]) -> Result<Vector3<f64>>;
    /// Counters so far.
    fn stats(&self) -> TrackerStats;
    /// Where the gain sits in the formula's stability analysis.
    fn gain_report(&self) -> GainReport;
    /// A note when the tracker follows its task only in the least-squares
    /// sense (fewer inputs than task rows, accepted by opt-in); `None` otherwise.
    fn least_squares_note(&self) -> Option<String> {
        None
    }
}

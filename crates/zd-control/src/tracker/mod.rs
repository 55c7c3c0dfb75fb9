//! Look-ahead trackers: NI and ZD over any formula for serial arms
//! and Stewart platforms (docs/tracking.md), one stepping law for all.

mod law;
mod orientation;
mod serial;
mod stewart;

pub use orientation::rotation_log;
pub use serial::{SerialTracker, TrackerConfig};
pub use stewart::{StewartConfig, StewartTracker};

use nalgebra::Vector3;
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

/// Where the desired path's derivative comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Derivative {
    /// The path's analytic velocity.
    #[default]
    Known,
    /// Backward differences of the formula's order (docs/formulas.md).
    Unknown,
}

/// What to do when a commanded joint value leaves its URDF limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LimitPolicy {
    /// Command it anyway.
    Ignore,
    /// Clamp it into the limits and count the clamp (the default).
    #[default]
    Clamp,
    /// Refuse the step with [`crate::ControlError::JointLimit`] (or `LegLimit`).
    Error,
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

/// How a tracker's formula and gain sit in the stability analysis: what a
/// run summary reports so that a gain at the edge of its stable range, or a
/// 0-unstable formula accepted by opt-in, is never silent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainReport {
    /// The gain `h = λτ` (0 for NI, which has none).
    pub h: f64,
    /// The stable interval of `h` that contains the gain (`None` for NI and
    /// for a gain outside every stable interval, possible only with a
    /// 0-unstable formula).
    pub stable_range: Option<(f64, f64)>,
    /// Spectral radius of the error recursion at `h` (0 for NI): how much of
    /// the error each step keeps; near 1 the error decays slowly.
    pub spectral_radius: f64,
    /// `h` lies in the top [`GainReport::EDGE_FRACTION`] of its stable
    /// interval (or above `(1 − EDGE_FRACTION)·h_max` of an interval from 0),
    /// where rounding or a slightly different τ can tip the loop into
    /// instability.
    pub edge_of_range: bool,
    /// The formula fails the root condition and was accepted only through
    /// [`zd_core::StabilityPolicy::AllowUnstable`]: its errors grow.
    pub zero_unstable: bool,
}

impl GainReport {
    /// The share of a stable interval, at its upper end, counted as its edge.
    pub const EDGE_FRACTION: f64 = 0.1;

    /// The report of NI (no gain, nothing to flag).
    pub fn newton() -> Self {
        Self {
            h: 0.0,
            stable_range: None,
            spectral_radius: 0.0,
            edge_of_range: false,
            zero_unstable: false,
        }
    }

    /// The report for `h` from a formula's analysis.
    ///
    /// # Errors
    /// As [`zd_core::Formula::spectral_radius`].
    pub fn from_analysis(analysis: &zd_core::Analysis, h: f64) -> Result<Self> {
        let range = analysis
            .stable_intervals()
            .iter()
            .find(|i| i.contains(h))
            .map(|i| (i.lo, i.hi));
        let edge = range.is_some_and(|(lo, hi)| h >= hi - Self::EDGE_FRACTION * (hi - lo));
        Ok(Self {
            h,
            stable_range: range,
            spectral_radius: analysis.formula().spectral_radius(h)?,
            edge_of_range: edge,
            zero_unstable: !analysis.zero_stable(),
        })
    }

    /// One-line cautions for a run summary (empty when there is nothing to say).
    pub fn cautions(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.zero_unstable {
            out.push(format!(
                "the formula is 0-unstable (accepted by opt-in): its errors grow; spectral radius {:.4} at h = {}",
                self.spectral_radius, self.h
            ));
        }
        if let (true, Some((lo, hi))) = (self.edge_of_range, self.stable_range) {
            out.push(format!(
                "h = {} is at the edge of its stable range ({lo:.6}, {hi:.6}): spectral radius {:.4}",
                self.h, self.spectral_radius
            ));
        }
        out
    }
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

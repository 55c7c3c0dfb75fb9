//! What a step did and what a tracker counted over its life.

use nalgebra::Vector3;

use super::{BrokenBound, HealthFlags};

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepInfo {
    /// The effector's actual position at `x_k` (the FK the update computed).
    pub position: Vector3<f64>,
    /// Its actual rotation at `x_k`.
    pub rotation: nalgebra::Matrix3<f64>,
    /// `‖position part of e_k‖` at the measured `θ_k`.
    pub position_error: f64,
    /// `‖log(R_a R_dᵀ)‖` at `θ_k` (0 unless the task is a pose).
    pub orientation_error: f64,
    /// Whether damped least squares engaged.
    pub damped: bool,
    /// How many joints were clamped.
    pub clamped: usize,
    /// Whether the motion limits changed the command.
    pub limited: bool,
    /// Whether a bound was active in the step's QP (bounds as constraints).
    pub bounded: bool,
    /// The bound that kept the step from meeting its task, when one did.
    pub broken: Option<BrokenBound>,
    /// What the tracker's watch over its own health saw at its last window
    /// (docs/real-plants.md, "No silent divergence").
    pub health: HealthFlags,
}

/// Counters over the tracker's life.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    /// Steps whose command the motion limits changed.
    pub limit_events: u64,
    /// Steps with a bound active in their QP (bounds as constraints).
    pub bound_steps: u64,
    /// Steps whose task could not be met within the bounds.
    pub broken_steps: u64,
    /// The first bound that kept a step from its task.
    pub first_broken: Option<BrokenBound>,
    /// The input the first clamp held (the clamp after the law).
    pub first_clamped: Option<usize>,
    /// Steps whose null-space objectives' step was scaled down to the
    /// joints' rate caps ([`crate::Redundancy::RATE_CAP`]).
    pub objective_capped_steps: u64,
}

impl TrackerStats {
    /// All counters at zero.
    pub fn new() -> Self {
        Self {
            steps: 0,
            clamps: 0,
            damped_steps: 0,
            min_sigma: f64::INFINITY,
            limit_events: 0,
            bound_steps: 0,
            broken_steps: 0,
            first_broken: None,
            first_clamped: None,
            objective_capped_steps: 0,
        }
    }

    pub(crate) fn record_bounds(&mut self, bounded: bool, broken: Option<BrokenBound>) {
        self.bound_steps += u64::from(bounded);
        if let Some(b) = broken {
            self.broken_steps += 1;
            self.first_broken.get_or_insert(b);
        }
    }

    pub(crate) fn record(&mut self, clamped: usize, damped: bool, sigma: f64, limited: bool) {
        self.steps += 1;
        self.limit_events += u64::from(limited);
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

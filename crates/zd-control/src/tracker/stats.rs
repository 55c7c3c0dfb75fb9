//! What a step did and what a tracker counted over its life.

use nalgebra::Vector3;

use super::{BrokenBound, HealthFlags};

/// What one step did: its status ([`StepInfo::status`]) and the details.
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
    /// The smallest distance of the collision pairs within their influence
    /// distance at `x_k` (m; `∞` when none is near, or without collision
    /// constraints; docs/collision.md).
    pub min_distance: f64,
    /// The collision pair that kept the step from meeting its task, when
    /// one did (its index in the tracker's collision model).
    pub collision: Option<usize>,
    /// The collision pair whose row shaped the step while the task was met
    /// (the arm moved around it in the task's null space), when one did.
    pub avoiding: Option<usize>,
    /// What the tracker's watch over its own health saw at its last window
    /// (docs/real-plants.md, "No silent divergence").
    pub health: HealthFlags,
}

/// What one step did, in one word: the first of these that applies, the
/// most severe first. [`StepInfo`]'s fields are its details (which flags
/// the watch raised, how many inputs were clamped, which bound held).
///
/// ```
/// use zd_control::StepStatus;
/// assert_eq!(StepStatus::Clamped(2).name(), "clamped");
/// assert!(StepStatus::Unhealthy.severity() > StepStatus::Damped.severity());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum StepStatus {
    /// Nothing changed the formula's command.
    Tracking,
    /// Damped least squares engaged near a singularity.
    Damped,
    /// A bound of the step's QP was active; the task was met.
    Bounded,
    /// A collision pair's row (its index in the collision model) was
    /// active in the step's QP; the task was met: the arm moved around it.
    Avoiding(usize),
    /// The motion limits (velocity, acceleration, jerk) changed the command.
    Limited,
    /// This many inputs were clamped at their position limits.
    Clamped(usize),
    /// A bound kept the step from meeting its task.
    Held(BrokenBound),
    /// A collision pair (its index in the collision model) kept the step
    /// from meeting its task: the arm stopped short of it.
    Collision(usize),
    /// The health watch flagged the step ([`StepInfo::health`] says why);
    /// a loop that runs away ends with [`crate::ControlError::Diverging`]
    /// instead.
    Unhealthy,
}

impl StepStatus {
    /// The words, by [`StepStatus::severity`].
    pub const NAMES: [&'static str; 9] = [
        "tracking",
        "damped",
        "bounded",
        "avoiding",
        "limited",
        "clamped",
        "held",
        "collision",
        "unhealthy",
    ];

    /// Its rank, 0 (`tracking`) to 8 (`unhealthy`): of two statuses, the
    /// higher is the one a step reports.
    pub fn severity(self) -> u8 {
        match self {
            Self::Tracking => 0,
            Self::Damped => 1,
            Self::Bounded => 2,
            Self::Avoiding(_) => 3,
            Self::Limited => 4,
            Self::Clamped(_) => 5,
            Self::Held(_) => 6,
            Self::Collision(_) => 7,
            Self::Unhealthy => 8,
        }
    }

    /// Its word: `tracking`, `damped`, `bounded`, `avoiding`, `limited`, `clamped`,
    /// `held`, `collision` or `unhealthy` (the CSV's `status` column, Python's
    /// `last_step["status"]`).
    pub fn name(self) -> &'static str {
        Self::NAMES[usize::from(self.severity())]
    }
}

impl StepInfo {
    /// The step's status: the most severe of what its fields say.
    pub fn status(&self) -> StepStatus {
        if !self.health.healthy() {
            StepStatus::Unhealthy
        } else if let Some(pair) = self.collision {
            StepStatus::Collision(pair)
        } else if let Some(b) = self.broken {
            StepStatus::Held(b)
        } else if self.clamped > 0 {
            StepStatus::Clamped(self.clamped)
        } else if self.limited {
            StepStatus::Limited
        } else if let Some(pair) = self.avoiding {
            StepStatus::Avoiding(pair)
        } else if self.bounded {
            StepStatus::Bounded
        } else if self.damped {
            StepStatus::Damped
        } else {
            StepStatus::Tracking
        }
    }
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
    /// Steps a collision pair kept from their task.
    pub collision_steps: u64,
    /// Steps a collision pair's row shaped while their task was met.
    pub avoiding_steps: u64,
    /// Steps with a collision pair within its influence distance.
    pub near_steps: u64,
    /// The smallest collision distance seen (m; `∞` if no pair came within
    /// its influence distance) and its pair.
    pub min_distance: f64,
    /// The pair of [`TrackerStats::min_distance`].
    pub min_distance_pair: Option<usize>,
    /// The first pair that kept a step from its task.
    pub first_collision: Option<usize>,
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
            collision_steps: 0,
            avoiding_steps: 0,
            near_steps: 0,
            min_distance: f64::INFINITY,
            min_distance_pair: None,
            first_collision: None,
        }
    }

    pub(crate) fn record_collision(
        &mut self,
        nearest: Option<(usize, f64)>,
        held: Option<usize>,
        avoiding: Option<usize>,
    ) {
        self.avoiding_steps += u64::from(avoiding.is_some());
        if let Some((pair, d)) = nearest {
            self.near_steps += 1;
            if d < self.min_distance {
                self.min_distance = d;
                self.min_distance_pair = Some(pair);
            }
        }
        if let Some(pair) = held {
            self.collision_steps += 1;
            self.first_collision.get_or_insert(pair);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_reports_its_most_severe_status() {
        let mut info = StepInfo {
            position: Vector3::zeros(),
            rotation: nalgebra::Matrix3::identity(),
            position_error: 0.0,
            orientation_error: 0.0,
            damped: false,
            clamped: 0,
            limited: false,
            bounded: false,
            broken: None,
            min_distance: f64::INFINITY,
            collision: None,
            avoiding: None,
            health: HealthFlags::default(),
        };
        assert_eq!(info.status(), StepStatus::Tracking);
        info.damped = true;
        assert_eq!(info.status(), StepStatus::Damped);
        info.bounded = true;
        assert_eq!(info.status(), StepStatus::Bounded);
        info.avoiding = Some(2);
        assert_eq!(info.status(), StepStatus::Avoiding(2));
        info.limited = true;
        assert_eq!(info.status(), StepStatus::Limited);
        info.clamped = 2;
        assert_eq!(info.status(), StepStatus::Clamped(2));
        let b = BrokenBound {
            input: 3,
            kind: zd_core::BoundKind::Velocity,
            upper: true,
        };
        info.broken = Some(b);
        assert_eq!(info.status(), StepStatus::Held(b));
        info.collision = Some(4);
        assert_eq!(info.status(), StepStatus::Collision(4));
        // A note leaves the step as it was; a flag makes it unhealthy.
        info.health.inexact = true;
        assert_eq!(info.status(), StepStatus::Collision(4));
        info.health.mismatch = true;
        assert_eq!(info.status(), StepStatus::Unhealthy);
        let names: Vec<&str> = [
            StepStatus::Tracking,
            StepStatus::Damped,
            StepStatus::Bounded,
            StepStatus::Avoiding(0),
            StepStatus::Limited,
            StepStatus::Clamped(1),
            StepStatus::Held(b),
            StepStatus::Collision(0),
            StepStatus::Unhealthy,
        ]
        .iter()
        .enumerate()
        .map(|(i, s)| {
            assert_eq!(usize::from(s.severity()), i);
            s.name()
        })
        .collect();
        assert_eq!(
            names,
            [
                "tracking",
                "damped",
                "bounded",
                "avoiding",
                "limited",
                "clamped",
                "held",
                "collision",
                "unhealthy"
            ]
        );
    }
}

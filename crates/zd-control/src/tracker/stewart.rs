//! The Stewart-platform tracker (docs/tracking.md): the input is the six leg lengths,
//! the actual pose is `FK(l)`, and `τ·l̇_k := J_IK(x_a,k)(τ·ẋ_d,k − h·e_k)`.

use nalgebra::Vector3;
use zd_core::StabilityPolicy;
use zd_kinematics::stewart::{FkOptions, PlatformPose, StewartData, StewartGeometry};

use super::law::{Law, LawSpec, TaskShape};
use super::{Algorithm, Derivative, GainReport, LimitPolicy, StepInfo, Tracker, TrackerStats};
use crate::error::{check_vector, ControlError, Result};
use crate::path::PathSample;

/// Settings of a [`StewartTracker`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StewartConfig {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Sampling gap τ (s).
    pub tau: f64,
    /// Gain `h = λτ` (ZD only), checked against the formula's stable range.
    pub h: f64,
    /// Desired-path derivative known or estimated.
    pub derivative: Derivative,
    /// Leg-length limit policy (applies when the geometry has limits).
    pub leg_limits: LimitPolicy,
    /// Whether a 0-unstable user formula is accepted.
    pub stability: StabilityPolicy,
    /// Tolerance and cap of the forward kinematics that measures the pose.
    pub fk: FkOptions,
}

impl StewartConfig {
    /// `h = 0.1`, derivative known, limits clamped, default FK options.
    pub fn new(algorithm: Algorithm, tau: f64) -> Self {
        Self {
            algorithm,
            tau,
            h: 0.1,
            derivative: Derivative::Known,
            leg_limits: LimitPolicy::Clamp,
            stability: StabilityPolicy::RequireZeroStable,
            fk: FkOptions::default(),
        }
    }
}

/// A look-ahead tracker for a Stewart platform: from the desired pose at
/// `t_k` and the measured leg lengths `l_k` (the pose is their forward
/// kinematics, warm-started at the last pose, or given by a sensor) it
/// computes `l_{k+1}`. Nothing allocates after construction.
///
/// # Example
/// ```
/// use zd_control::path::{CylinderRose, DesiredPath};
/// use zd_control::{Algorithm, StewartConfig, StewartTracker};
/// use zd_kinematics::stewart::{PlatformPose, StewartGeometry};
/// let config = StewartConfig::new(Algorithm::parse("ZD-III").unwrap(), 0.01);
/// let mut t = StewartTracker::new(StewartGeometry::default(), config, PlatformPose::home()).unwrap();
/// let path = CylinderRose::example2();
/// let mut legs = t.legs_at(&PlatformPose::home()).unwrap();
/// let mut next = [0.0; 6];
/// for k in 0..2000 {
///     t.step(&path.sample(k as f64 * 0.01), &legs, &mut next).unwrap();
///     legs = next;
/// }
/// let err = (t.pose().position - path.sample(19.99).position).norm();
/// assert!(err < 1e-4);
/// ```
#[derive(Clone, Debug)]
pub struct StewartTracker {
    geometry: StewartGeometry,
    config: StewartConfig,
    law: Law,
    data: StewartData,
    pose: PlatformPose,
    e: [f64; 6],
    u: [f64; 6],
    ldot: [f64; 6],
    stats: TrackerStats,
}

const SHAPE: TaskShape = TaskShape {
    position_dim: 3,
    orientation: true,
};

impl StewartTracker {
    /// A tracker whose first forward kinematics starts from `initial_pose`.
    ///
    /// # Errors
    /// As for serial trackers: a bad τ, a gain outside the formula's stable
    /// range, a 0-unstable formula without the opt-in; a non-finite pose.
    pub fn new(
        geometry: StewartGeometry,
        config: StewartConfig,
        initial_pose: PlatformPose,
    ) -> Result<Self> {
        let legs = geometry
            .leg_limits()
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |l| (l.min, l.max));
        let law = Law::new(LawSpec {
            algorithm: config.algorithm,
            shape: SHAPE,
            tau: config.tau,
            h: config.h,
            derivative: config.derivative,
            stability: config.stability,
            limits: vec![legs; 6],
            policy: config.leg_limits,
        })?;
        check_vector("initial pose position", initial_pose.position.as_slice(), 3)?;
        check_vector("initial pose rotation", initial_pose.rotation.as_slice(), 9)?;
        Ok(Self {
            geometry,
            config,
            law,
            data: StewartData::default(),
            pose: initial_pose,
            e: [0.0; 6],
            u: [0.0; 6],
            ldot: [0.0; 6],
            stats: TrackerStats::new(),
        })
    }

    /// The geometry.
    pub fn geometry(&self) -> &StewartGeometry {
        &self.geometry
    }

    /// Its settings.
    pub fn config(&self) -> &StewartConfig {
        &self.config
    }

    /// The last measured pose.
    pub fn pose(&self) -> PlatformPose {
        self.pose
    }

    /// Counters so far.
    pub fn stats(&self) -> TrackerStats {
        self.stats
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.law.reset();
        self.stats = TrackerStats::new();
    }

    /// Leg lengths of a pose (closed-form IK).
    ///
    /// # Errors
    /// Kinematics errors for a bad pose.
    pub fn legs_at(&mut self, pose: &PlatformPose) -> Result<[f64; 6]> {
        self.geometry.inverse_kinematics(pose, &mut self.data)?;
        Ok(*self.data.legs())
    }

    /// The pose of leg lengths `legs`, by forward kinematics warm-started at
    /// the last measured pose (which it does not change).
    ///
    /// # Errors
    /// [`zd_kinematics::KinematicsError::NotConverged`] (wrapped) and input errors.
    pub fn pose_of(&mut self, legs: &[f64]) -> Result<PlatformPose> {
        let legs = as_legs(legs)?;
        let (pose, _) = self.geometry.forward_kinematics_with(
            &legs,
            &self.pose,
            &mut self.data,
            self.config.fk,
        )?;
        Ok(pose)
    }

    /// One real-time update, measuring the pose by forward kinematics of `legs_k`.
    ///
    /// # Errors
    /// Input errors, forward-kinematics failure, [`ControlError::LegLimit`]
    /// under [`LimitPolicy::Error`]. The state is unchanged on error.
    pub fn step(
        &mut self,
        desired: &PathSample,
        legs_k: &[f64],
        legs_next: &mut [f64],
    ) -> Result<StepInfo> {
        let pose = self.pose_of(legs_k)?;
        // The forward kinematics left the IK Jacobian at `pose` in `self.data`.
        self.update_at(desired, legs_k, &pose, legs_next)
    }

    /// One real-time update with the pose reported by a sensor.
    ///
    /// # Errors
    /// As [`StewartTracker::step`].
    pub fn step_with_pose(
        &mut self,
        desired: &PathSample,
        legs_k: &[f64],
        pose_k: &PlatformPose,
        legs_next: &mut [f64],
    ) -> Result<StepInfo> {
        self.geometry.ik_jacobian(pose_k, &mut self.data)?;
        self.update_at(desired, legs_k, pose_k, legs_next)
    }

    /// The update from the measured pose, with `self.data` holding the IK
    /// Jacobian at `pose_k`.
    fn update_at(
        &mut self,
        desired: &PathSample,
        legs_k: &[f64],
        pose_k: &PlatformPose,
        legs_next: &mut [f64],
    ) -> Result<StepInfo> {
        let legs = as_legs(legs_k)?;
        if legs_next.len() != 6 {
            return Err(ControlError::DimensionMismatch {
                what: "legs_next",
                expected: 6,
                found: legs_next.len(),
            });
        }
        let (position_error, orientation_error) = self.law.begin(
            desired,
            &pose_k.position,
            &pose_k.rotation,
            &mut self.e,
            &mut self.u,
        )?;
        // τ·l̇_k := J_IK(x_a,k) u_k.
        let j = self.data.jacobian();
        for (r, ld) in self.ldot.iter_mut().enumerate() {
            *ld = (0..6).map(|c| j[(r, c)] * self.u[c]).sum();
        }
        let clamped = self
            .law
            .finish(&legs, &self.ldot, desired, legs_next)
            .map_err(|e| match e {
                ControlError::Core(zd_core::CoreError::LimitViolation {
                    index,
                    value,
                    min,
                    max,
                }) => ControlError::LegLimit {
                    leg: index + 1,
                    value,
                    min,
                    max,
                },
                other => other,
            })?;
        self.pose = *pose_k;
        self.stats.record(clamped, false, f64::INFINITY);
        Ok(StepInfo {
            position: pose_k.position,
            position_error,
            orientation_error,
            damped: false,
            clamped,
        })
    }
}

fn as_legs(legs: &[f64]) -> Result<[f64; 6]> {
    check_vector("legs", legs, 6)?;
    let mut l = [0.0; 6];
    l.copy_from_slice(legs);
    Ok(l)
}

impl Tracker for StewartTracker {
    fn input_dim(&self) -> usize {
        6
    }
    fn tau(&self) -> f64 {
        self.config.tau
    }
    fn algorithm_name(&self) -> &'static str {
        self.law.algorithm().name()
    }
    fn update(
        &mut self,
        desired: &PathSample,
        x_k: &[f64],
        x_next: &mut [f64],
    ) -> Result<StepInfo> {
        self.step(desired, x_k, x_next)
    }
    fn error_at(&mut self, x: &[f64], desired: &PathSample) -> Result<(f64, f64)> {
        let pose = self.pose_of(x)?;
        let mut e = [0.0; 6];
        Ok(self
            .law
            .task_error(&pose.position, &pose.rotation, desired, &mut e))
    }
    fn position_at(&mut self, x: &[f64]) -> Result<Vector3<f64>> {
        Ok(self.pose_of(x)?.position)
    }
    fn stats(&self) -> TrackerStats {
        self.stats
    }
    fn gain_report(&self) -> GainReport {
        self.law.gain_report()
    }
}

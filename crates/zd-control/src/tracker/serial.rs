//! The serial-arm tracker: `τẋ_k := J⁺ u_k` over a chain loaded from URDF.

use nalgebra::Vector3;
use zd_core::{min_norm_scratch_len, min_norm_solve, CoreError, Damping, StabilityPolicy};
use zd_kinematics::{ChainData, SerialChain, Task};

use super::law::{Law, LawSpec, TaskShape};
use super::{Algorithm, Derivative, GainReport, LimitPolicy, StepInfo, Tracker, TrackerStats};
use crate::error::{check_vector, ControlError, Result};
use crate::path::PathSample;

/// Settings of a [`SerialTracker`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerConfig {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The task space.
    pub task: Task,
    /// Sampling gap τ (s).
    pub tau: f64,
    /// Gain `h = λτ` (ZD only), checked against the formula's stable range.
    pub h: f64,
    /// Desired-path derivative known or estimated.
    pub derivative: Derivative,
    /// Joint-limit policy.
    pub joint_limits: LimitPolicy,
    /// Damped least squares near singularities, judged on the task
    /// Jacobian with its position rows divided by the chain's
    /// [`SerialChain::length_scale`] rounded to a power of two (unit-free,
    /// so the same threshold serves a finger and a crane).
    pub damping: Damping,
    /// Whether a 0-unstable user formula is accepted.
    pub stability: StabilityPolicy,
    /// Accept a task with more rows than the chain has joints (a pose task
    /// on a 5-joint arm): it is then tracked in the least-squares sense,
    /// and every run summary says so. Off by default: such a task is
    /// refused with [`ControlError::Underactuated`].
    pub underactuated: bool,
}

impl TrackerConfig {
    /// `h = 0.1`, derivative known, limits clamped, default damping.
    pub fn new(algorithm: Algorithm, task: Task, tau: f64) -> Self {
        Self {
            algorithm,
            task,
            tau,
            h: 0.1,
            derivative: Derivative::Known,
            joint_limits: LimitPolicy::Clamp,
            damping: Damping::DEFAULT,
            stability: StabilityPolicy::RequireZeroStable,
            underactuated: false,
        }
    }
}

/// A look-ahead tracker for a serial arm: during `[t_k, t_{k+1})` it computes
/// `θ_{k+1}` from the desired sample at `t_k`, the measured `θ_k` and its own
/// history. Built once; [`SerialTracker::step`] does not allocate.
///
/// # Example
/// ```
/// use zd_control::{Algorithm, SerialTracker, TrackerConfig, path::{Clover, DesiredPath}};
/// use zd_kinematics::{SerialChain, Task};
/// let arm = SerialChain::planar(&[1.0; 5]).unwrap();
/// let config = TrackerConfig::new(Algorithm::parse("ZD-III").unwrap(), Task::Planar, 0.01);
/// let mut tracker = SerialTracker::new(arm, config).unwrap();
/// let mut theta = [std::f64::consts::FRAC_PI_6; 5];
/// let start = tracker.tip_position(&theta).unwrap();
/// let path = Clover::through(start, 0.5, 10.0).unwrap();
/// let mut next = [0.0; 5];
/// for k in 0..1000 {
///     tracker.step(&path.sample(k as f64 * 0.01), &theta, &mut next).unwrap();
///     theta = next;
/// }
/// let err = (tracker.tip_position(&theta).unwrap() - path.sample(10.0).position).norm();
/// assert!(err < 1e-5);
/// ```
#[derive(Clone, Debug)]
pub struct SerialTracker {
    chain: SerialChain,
    data: ChainData,
    config: TrackerConfig,
    law: Law,
    /// `1/L` rounded to a power of two: what the position rows of `J` and
    /// `u` are scaled by before the solve.
    inv_length: f64,
    e: [f64; 6],
    u: [f64; 6],
    theta_dot: Vec<f64>,
    scratch: Vec<f64>,
    stats: TrackerStats,
}

impl SerialTracker {
    /// Builds a tracker for `chain`.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] for a bad τ or a chain without joints;
    /// [`ControlError::Underactuated`] for a task with more rows than the
    /// chain has joints, unless [`TrackerConfig::underactuated`] is set;
    /// [`zd_core::CoreError::UnstableGain`] (wrapped) when `h` is outside the
    /// formula's stable range; [`zd_core::CoreError::ZeroUnstable`] for a
    /// 0-unstable formula without the opt-in. With the opt-in
    /// ([`StabilityPolicy::AllowUnstable`]) a 0-unstable formula has no
    /// stable range, so any finite positive `h` is taken, and
    /// [`Tracker::gain_report`] (in every run summary) says so.
    pub fn new(chain: SerialChain, config: TrackerConfig) -> Result<Self> {
        let n = chain.dof();
        if n == 0 {
            return Err(ControlError::InvalidConfig {
                field: "chain",
                reason: "the chain has no actuated joints".into(),
            });
        }
        let rows = config.task.dim();
        if n < rows && !config.underactuated {
            return Err(ControlError::Underactuated {
                task: config.task.name(),
                rows,
                joints: n,
            });
        }
        let shape = TaskShape {
            position_dim: config.task.position_dim(),
            orientation: config.task == Task::Pose,
        };
        let law = Law::new(LawSpec {
            algorithm: config.algorithm,
            shape,
            tau: config.tau,
            h: config.h,
            derivative: config.derivative,
            stability: config.stability,
            limits: chain.actuated_joints().map(|j| j.limits.bounds()).collect(),
            policy: config.joint_limits,
        })?;
        Ok(Self {
            data: chain.data(),
            inv_length: inverse_length_scale(chain.length_scale()),
            law,
            e: [0.0; 6],
            u: [0.0; 6],
            theta_dot: vec![0.0; n],
            scratch: vec![0.0; min_norm_scratch_len(config.task.dim(), n)],
            stats: TrackerStats::new(),
            chain,
            config,
        })
    }

    /// The chain it tracks with.
    pub fn chain(&self) -> &SerialChain {
        &self.chain
    }

    /// Its settings.
    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }

    /// Counters so far.
    pub fn stats(&self) -> TrackerStats {
        self.stats
    }

    /// Forgets the history (the next step starts with Euler and fresh estimates).
    pub fn reset(&mut self) {
        self.law.reset();
        self.stats = TrackerStats::new();
    }

    /// Tip position `g(θ)` (uses the tracker's workspace; no allocation).
    ///
    /// # Errors
    /// As [`SerialChain::forward_kinematics`].
    pub fn tip_position(&mut self, theta: &[f64]) -> Result<Vector3<f64>> {
        self.chain.forward_kinematics(&mut self.data, theta)?;
        Ok(self.data.tip_position())
    }

    /// The task error at `θ` against a desired sample:
    /// `(‖p − p_d‖, ‖log(R R_dᵀ)‖)` (the second is 0 unless the task is a pose).
    ///
    /// # Errors
    /// As [`SerialChain::forward_kinematics`].
    pub fn task_error(&mut self, theta: &[f64], desired: &PathSample) -> Result<(f64, f64)> {
        self.chain.forward_kinematics(&mut self.data, theta)?;
        let mut e = [0.0; 6];
        Ok(self.law.task_error(
            &self.data.tip_position(),
            self.data.tip_rotation(),
            desired,
            &mut e,
        ))
    }

    /// One real-time update: from the desired sample at `t_k` and the
    /// measured `θ_k`, writes `θ_{k+1}` into `theta_next`.
    ///
    /// # Errors
    /// [`ControlError::DimensionMismatch`] / [`ControlError::NotFinite`] for
    /// bad inputs, [`ControlError::JointLimit`] under [`LimitPolicy::Error`],
    /// and solver errors. In every error case the tracker's state is unchanged.
    pub fn step(
        &mut self,
        desired: &PathSample,
        theta_k: &[f64],
        theta_next: &mut [f64],
    ) -> Result<StepInfo> {
        let n = self.chain.dof();
        let m = self.config.task.dim();
        check_vector("theta_k", theta_k, n)?;
        if theta_next.len() != n {
            return Err(ControlError::DimensionMismatch {
                what: "theta_next",
                expected: n,
                found: theta_next.len(),
            });
        }
        self.chain.compute_jacobian(&mut self.data, theta_k)?;
        let (position_error, orientation_error) = self.law.begin(
            desired,
            &self.data.tip_position(),
            self.data.tip_rotation(),
            &mut self.e,
            &mut self.u,
        )?;
        // τθ̇_k := J⁺ u_k, with the position rows of J and u divided by the
        // chain's length as a power of two (exact, so the same solution to
        // the bit when undamped; the singularity test on σ_min has no units).
        let pd = self.config.task.position_dim();
        let jac = self.data.task_jacobian_mut(self.config.task);
        let s = self.inv_length;
        jac[..pd * n].iter_mut().for_each(|v| *v *= s);
        self.u[..pd].iter_mut().for_each(|v| *v *= s);
        let jac = &*jac;
        let info = min_norm_solve(
            jac,
            m,
            n,
            &self.u[..m],
            &mut self.theta_dot,
            self.config.damping,
            &mut self.scratch,
        )?;
        let clamped = self
            .law
            .finish(theta_k, &self.theta_dot, desired, theta_next)
            .map_err(|e| self.named_limit(e))?;
        self.stats.record(clamped, info.damped(), info.sigma_min);
        Ok(StepInfo {
            position: self.data.tip_position(),
            position_error,
            orientation_error,
            damped: info.damped(),
            clamped,
        })
    }
}

/// `1/L` rounded to the nearest power of two: scaling by it is exact in
/// floating point, so an undamped solve gives the same bits as without it,
/// and the singularity test is unit-free to within a factor of √2.
fn inverse_length_scale(length: f64) -> f64 {
    let k = length.log2().round().clamp(-1000.0, 1000.0) as i32;
    2f64.powi(-k)
}

impl SerialTracker {
    /// A limit violation with the joint's name.
    fn named_limit(&self, e: ControlError) -> ControlError {
        match e {
            ControlError::Core(CoreError::LimitViolation {
                index,
                value,
                min,
                max,
            }) => ControlError::JointLimit {
                joint: self
                    .chain
                    .actuated_joints()
                    .nth(index)
                    .map_or_else(String::new, |j| j.name.clone()),
                value,
                min,
                max,
            },
            other => other,
        }
    }
}

impl Tracker for SerialTracker {
    fn input_dim(&self) -> usize {
        self.chain.dof()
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
        self.task_error(x, desired)
    }
    fn position_at(&mut self, x: &[f64]) -> Result<Vector3<f64>> {
        self.tip_position(x)
    }
    fn stats(&self) -> TrackerStats {
        self.stats
    }
    fn gain_report(&self) -> GainReport {
        self.law.gain_report()
    }
    fn least_squares_note(&self) -> Option<String> {
        let (rows, n) = (self.config.task.dim(), self.chain.dof());
        (n < rows).then(|| {
            format!(
                "least-squares tracking: the {} task has {rows} rows but the chain has {n} joints (underactuated = true)",
                self.config.task.name()
            )
        })
    }
}

//! Look-ahead trackers for serial arms: NI and ZD over any formula, one
//! stepper for all of them (SPEC §4).

mod orientation;

pub use orientation::rotation_log;

use nalgebra::{Matrix3, Vector3};
use zd_core::{
    backward_weights, min_norm_scratch_len, min_norm_solve, BackwardEstimator, Damping, Formula,
    History, StabilityPolicy, Stepper, CATALOGUE,
};
use zd_kinematics::serial::JointLimits;
use zd_kinematics::{ChainData, SerialChain, Task};

use crate::error::{check_vector, ControlError, Result};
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
    /// Backward differences of the formula's order (SPEC §2).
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
    /// Refuse the step with [`ControlError::JointLimit`].
    Error,
}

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
    /// Damped least squares near singularities.
    pub damping: Damping,
    /// Whether a 0-unstable user formula is accepted.
    pub stability: StabilityPolicy,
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
        }
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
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
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TrackerStats {
    /// Steps taken.
    pub steps: u64,
    /// Joint clamps (a step clamping two joints counts two).
    pub clamps: u64,
    /// Steps in which damping engaged.
    pub damped_steps: u64,
    /// Smallest singular value seen.
    pub min_sigma: f64,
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
    stepper: Option<Stepper<Vec<f64>>>,
    velocity: BackwardEstimator<Vec<f64>>,
    rotations: History<Vec<f64>>,
    order: usize,
    limits: Vec<JointLimits>,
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
    /// [`ControlError::InvalidConfig`] for a bad τ; [`zd_core::CoreError::UnstableGain`]
    /// (wrapped) when `h` is outside the formula's stable range;
    /// [`zd_core::CoreError::ZeroUnstable`] for a 0-unstable formula without the opt-in.
    pub fn new(chain: SerialChain, config: TrackerConfig) -> Result<Self> {
        if !config.tau.is_finite() || config.tau <= 0.0 {
            return Err(ControlError::InvalidConfig {
                field: "tau",
                reason: format!(
                    "the sampling gap must be finite and positive, got {}",
                    config.tau
                ),
            });
        }
        let n = chain.dof();
        if n == 0 {
            return Err(ControlError::InvalidConfig {
                field: "chain",
                reason: "the chain has no actuated joints".into(),
            });
        }
        let (stepper, order) = match config.algorithm {
            Algorithm::Newton => (None, 1),
            Algorithm::Zd(f) => {
                f.analyze()?.check_gain(config.h)?;
                (
                    Some(Stepper::with_policy(f, n, config.stability)?),
                    f.order().min(zd_core::MAX_BACKWARD_ORDER),
                )
            }
        };
        let m = config.task.dim();
        Ok(Self {
            data: chain.data(),
            limits: chain.joint_limits(),
            velocity: BackwardEstimator::new(config.task.position_dim(), order)?,
            rotations: History::new(9, order),
            order,
            stepper,
            e: [0.0; 6],
            u: [0.0; 6],
            theta_dot: vec![0.0; n],
            scratch: vec![0.0; min_norm_scratch_len(m, n)],
            stats: TrackerStats {
                min_sigma: f64::INFINITY,
                ..TrackerStats::default()
            },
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
        if let Some(s) = &mut self.stepper {
            s.reset();
        }
        self.velocity.clear();
        self.rotations.clear();
        self.stats = TrackerStats {
            min_sigma: f64::INFINITY,
            ..TrackerStats::default()
        };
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
        let pd = self.config.task.position_dim();
        let p = self.data.tip_position();
        let pos = (0..pd)
            .map(|i| (p[i] - desired.position[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let ori = if self.config.task == Task::Pose {
            rotation_log(&(self.data.tip_rotation() * desired.rotation.transpose())).norm()
        } else {
            0.0
        };
        Ok((pos, ori))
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
        let task = self.config.task;
        let (m, pd) = (task.dim(), task.position_dim());
        check_vector("theta_k", theta_k, n)?;
        if theta_next.len() != n {
            return Err(ControlError::DimensionMismatch {
                what: "theta_next",
                expected: n,
                found: theta_next.len(),
            });
        }
        check_sample(desired, task, self.config.derivative)?;
        self.chain.compute_jacobian(&mut self.data, theta_k)?;

        // Task error e_k = [p − p_d; log(R_a R_dᵀ)].
        let p = self.data.tip_position();
        for i in 0..pd {
            self.e[i] = p[i] - desired.position[i];
        }
        let mut orientation_error = 0.0;
        if task == Task::Pose {
            let w = rotation_log(&(self.data.tip_rotation() * desired.rotation.transpose()));
            self.e[3..6].copy_from_slice(w.as_slice());
            orientation_error = w.norm();
        }
        let position_error = self.e[..pd].iter().map(|v| v * v).sum::<f64>().sqrt();

        let jac = self.data.task_jacobian(task);
        let (tau, h) = (self.config.tau, self.config.h);
        let info = match &self.stepper {
            None => {
                // NI: θ_{k+1} = θ_k − J⁺ e_k.
                let info = min_norm_solve(
                    jac,
                    m,
                    n,
                    &self.e[..m],
                    &mut self.theta_dot,
                    self.config.damping,
                    &mut self.scratch,
                )?;
                for ((o, &t), &d) in theta_next.iter_mut().zip(theta_k).zip(&self.theta_dot) {
                    *o = t - d;
                }
                info
            }
            Some(stepper) => {
                // u_k = τ·ṙ_d,k − h·e_k;  τθ̇_k := J⁺ u_k.
                match self.config.derivative {
                    Derivative::Known => {
                        for i in 0..pd {
                            self.u[i] = tau * desired.velocity[i];
                        }
                        if task == Task::Pose {
                            for i in 0..3 {
                                self.u[3 + i] = tau * desired.angular_velocity[i];
                            }
                        }
                    }
                    Derivative::Unknown => {
                        self.velocity
                            .estimate_next(&desired.position.as_slice()[..pd], &mut self.u[..pd])?;
                        if task == Task::Pose {
                            let w =
                                estimate_tau_omega(&self.rotations, self.order, &desired.rotation)?;
                            self.u[3..6].copy_from_slice(w.as_slice());
                        }
                    }
                }
                for i in 0..m {
                    self.u[i] -= h * self.e[i];
                }
                let info = min_norm_solve(
                    jac,
                    m,
                    n,
                    &self.u[..m],
                    &mut self.theta_dot,
                    self.config.damping,
                    &mut self.scratch,
                )?;
                stepper.predict(theta_k, &self.theta_dot, theta_next)?;
                info
            }
        };
        if theta_next.iter().any(|v| !v.is_finite()) {
            return Err(ControlError::NotFinite {
                what: "theta_next",
                index: theta_next.iter().position(|v| !v.is_finite()).unwrap_or(0),
            });
        }
        // Joint limits.
        let mut clamped = 0;
        if self.config.joint_limits != LimitPolicy::Ignore {
            for (i, (q, lim)) in theta_next.iter_mut().zip(&self.limits).enumerate() {
                if lim.contains(*q) {
                    continue;
                }
                if self.config.joint_limits == LimitPolicy::Error {
                    let name = self.chain.joint_names()[i].to_string();
                    return Err(ControlError::JointLimit {
                        joint: name,
                        value: *q,
                        min: lim.lower.unwrap_or(f64::NEG_INFINITY),
                        max: lim.upper.unwrap_or(f64::INFINITY),
                    });
                }
                *q = lim.clamp(*q);
                clamped += 1;
            }
        }
        // Commit: only now does the state change.
        if let Some(stepper) = &mut self.stepper {
            stepper.commit(theta_k)?;
        }
        if self.config.derivative == Derivative::Unknown {
            self.velocity.push(&desired.position.as_slice()[..pd])?;
            if task == Task::Pose {
                self.rotations.push(desired.rotation.as_slice())?;
            }
        }
        self.stats.steps += 1;
        self.stats.clamps += clamped as u64;
        self.stats.damped_steps += u64::from(info.damped());
        self.stats.min_sigma = self.stats.min_sigma.min(info.sigma_min);
        Ok(StepInfo {
            position_error,
            orientation_error,
            damped: info.damped(),
            clamped,
        })
    }
}

/// `τ·ω_d` by backward differences on `log(R_{d,k−j} R_{d,k}ᵀ)` (the chart
/// centred on the current sample, where `d/dt log = ω`).
fn estimate_tau_omega(
    history: &History<Vec<f64>>,
    order: usize,
    current: &Matrix3<f64>,
) -> Result<Vector3<f64>> {
    let order = order.min(history.len());
    if order == 0 {
        return Ok(Vector3::zeros());
    }
    let w = backward_weights(order)?;
    let mut acc = Vector3::zeros();
    for (age, wj) in w[1..=order].iter().enumerate() {
        let Some(past) = history.get(age) else {
            break;
        };
        let past = Matrix3::from_column_slice(past);
        acc += *wj * rotation_log(&(past * current.transpose()));
    }
    Ok(acc)
}

fn check_sample(s: &PathSample, task: Task, derivative: Derivative) -> Result<()> {
    let pd = task.position_dim();
    check_vector("desired position", &s.position.as_slice()[..pd], pd)?;
    if derivative == Derivative::Known {
        check_vector("desired velocity", &s.velocity.as_slice()[..pd], pd)?;
    }
    if task == Task::Pose {
        check_vector("desired rotation", s.rotation.as_slice(), 9)?;
        if derivative == Derivative::Known {
            check_vector("desired angular velocity", s.angular_velocity.as_slice(), 3)?;
        }
    }
    Ok(())
}

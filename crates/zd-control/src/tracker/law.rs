//! The stepping law every tracker shares: the task error, the velocity term
//! (known or estimated), the formula step with its startup rule, joint or
//! leg limits, and the commit that only happens once a step has succeeded.
//!
//! A tracker supplies the map from task rates to input rates (`J⁺` for a
//! serial arm, `J_IK` for a Stewart platform); everything else is here.

use nalgebra::{Matrix3, Vector3};
use zd_core::{backward_weights, BackwardEstimator, History, MotionLimits, StabilityPolicy};

use super::{rotation_log, Algorithm, Derivative, GainReport, LimitPolicy};
use crate::error::{ControlError, Result};
use crate::path::PathSample;

/// Shape of the task: how many position coordinates, and whether the
/// orientation is tracked too.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TaskShape {
    /// 2 or 3.
    pub position_dim: usize,
    /// Pose tasks: three more rows, `log(R_a R_dᵀ)`.
    pub orientation: bool,
}

impl TaskShape {
    /// Rows of the task error.
    pub fn dim(self) -> usize {
        self.position_dim + if self.orientation { 3 } else { 0 }
    }
}

/// The task side of the one ZD law ([`zd_core::Law`]): the task error,
/// the feed-forward (known from the sample, or estimated from past samples
/// with the orientation on the log chart), and the limits with their
/// policy, for inputs of length `n`.
#[derive(Clone, Debug)]
pub(crate) struct TaskLaw {
    algorithm: Algorithm,
    shape: TaskShape,
    tau: f64,
    /// The derivative mode asked for; `None` follows the path (known when
    /// its samples say their velocity is the path's own).
    derivative: Option<Derivative>,
    /// The mode in use since the last reset (settled by the first step).
    mode: Option<Derivative>,
    /// The orientation a pose task holds when its path has none: the
    /// tool's at the first step since the last reset.
    held: Option<Matrix3<f64>>,
    /// This step's desired orientation and `τ·ω_d` (pose tasks).
    target: Matrix3<f64>,
    core: zd_core::Law,
    velocity: BackwardEstimator<Vec<f64>>,
    rotations: History<Vec<f64>>,
    /// `τ·ẋ_d` of the current step (the feed-forward), task-sized.
    feed_forward: [f64; 6],
    limits: Vec<(f64, f64)>,
    policy: LimitPolicy,
}

/// What builds a [`TaskLaw`]: the algorithm and its gain, the task, the inputs' limits.
pub(crate) struct LawSpec {
    pub algorithm: Algorithm,
    pub shape: TaskShape,
    pub tau: f64,
    pub h: f64,
    pub derivative: Option<Derivative>,
    pub stability: StabilityPolicy,
    /// `(lower, upper)` per input, ±∞ where there is none.
    pub limits: Vec<(f64, f64)>,
    pub policy: LimitPolicy,
    /// What the law knows of the plant.
    pub model: zd_core::ActuatorModel,
}

impl TaskLaw {
    /// Checks τ and (for ZD) the gain against the formula's stable range.
    pub fn new(spec: LawSpec) -> Result<Self> {
        let tau = spec.tau;
        if !tau.is_finite() || tau <= 0.0 {
            return Err(ControlError::InvalidConfig {
                field: "tau",
                reason: format!("the sampling gap must be finite and positive, got {tau}"),
            });
        }
        let n = spec.limits.len();
        let core = match spec.algorithm {
            // DIK is NI's step on the sample one step ahead.
            Algorithm::Newton | Algorithm::NextSample => zd_core::Law::newton(n)?,
            Algorithm::Zd(f) => zd_core::Law::zd(f, n, spec.h, spec.stability)?,
        }
        .with_actuator_model_at(spec.model, tau)?;
        let order = core.estimate_order();
        Ok(Self {
            algorithm: spec.algorithm,
            shape: spec.shape,
            tau,
            derivative: spec.derivative,
            mode: spec.derivative,
            held: None,
            target: Matrix3::identity(),
            velocity: BackwardEstimator::new(spec.shape.position_dim, order)?,
            rotations: History::new(9, order),
            feed_forward: [0.0; 6],
            core,
            limits: spec.limits,
            policy: spec.policy,
        })
    }

    pub fn algorithm(&self) -> &Algorithm {
        &self.algorithm
    }

    /// Steps of latency the law predicts across (0 without).
    pub fn lead(&self) -> usize {
        self.core.lead()
    }

    /// How many steps ahead of the state it steps from the law reads its
    /// desired sample: 1 for DIK (the next sample), 0 otherwise.
    pub fn sample_lead(&self) -> usize {
        usize::from(self.algorithm == Algorithm::NextSample)
    }

    /// The state the next command will act on (see
    /// [`zd_core::Law::predict_state`]).
    pub fn predict_state(&mut self, x_k: &[f64], out: &mut [f64]) -> Result<()> {
        Ok(self.core.predict_state(x_k, out)?)
    }

    /// Limits on the commands' velocity, acceleration and jerk (see
    /// [`zd_core::Law::with_motion_limits`]).
    pub fn set_motion_limits(&mut self, limits: &MotionLimits, tau: f64) -> Result<()> {
        self.core = self.core.clone().with_motion_limits(limits, tau)?;
        Ok(())
    }

    /// The bounds on the next step's rate term (see
    /// [`zd_core::Law::rate_box`]), the position limits shrunk by `margin`.
    pub fn rate_box(
        &mut self,
        x_k: &[f64],
        margin: f64,
        out: &mut [zd_core::RateBound],
    ) -> Result<()> {
        Ok(self.core.rate_box(x_k, &self.limits, margin, out)?)
    }

    /// The next step's targets as `offset + w·y` of its rate term (see
    /// [`zd_core::Law::rate_line`]).
    pub fn rate_line(&mut self, x_k: &[f64]) -> Result<(&[f64], f64)> {
        Ok(self.core.rate_line(x_k)?)
    }

    /// The first input the last step clamped (see
    /// [`zd_core::Law::clamped_input`]).
    pub fn clamped_input(&self) -> Option<usize> {
        self.core.clamped_input()
    }

    /// Leaves the inputs' limits to the step's QP: no clamp after it.
    pub fn limits_as_constraints(&mut self) {
        self.policy = LimitPolicy::Ignore;
    }

    /// Back to this limit policy (the bounds no longer constraints).
    pub fn set_limit_policy(&mut self, policy: LimitPolicy) {
        self.policy = policy;
    }

    /// Whether the motion limits changed the last command.
    pub fn limited(&self) -> bool {
        self.core.limited()
    }

    /// The servo gain as identified (see
    /// [`zd_core::Law::identified_servo_gain`]).
    pub fn servo_gain(&self) -> Option<f64> {
        self.core.identified_servo_gain()
    }

    /// The gravity a rigid-body servo's model carries, when the model is
    /// one (see [`zd_core::RigidPd::gravity`]).
    pub fn rigid_gravity(&self) -> Option<[f64; 3]> {
        match &self.core.actuator_model().second_order {
            Some(zd_core::SecondOrderModel::Rigid(r)) => Some(r.gravity),
            _ => None,
        }
    }

    /// Per input, a rigid-body servo's gains as identified online (`None`
    /// unless the model identifies them; see [`zd_core::Law::identified_gains`]).
    pub fn identified_gains(&self, n: usize) -> Option<Vec<Option<zd_core::IdentifiedGains>>> {
        match &self.core.actuator_model().second_order {
            Some(zd_core::SecondOrderModel::Rigid(r)) if r.identify.is_some() => {
                Some((0..n).map(|i| self.core.identified_gains(i)).collect())
            }
            _ => None,
        }
    }

    /// Why the rigid-body gains are not identified yet (see
    /// [`zd_core::Law::not_identified`]).
    pub fn not_identified(&self) -> Option<zd_core::NotIdentified> {
        self.core.not_identified()
    }

    /// A rigid-body servo's predicted joint velocity (see
    /// [`zd_core::Law::rigid_velocity`]).
    pub fn rigid_velocity(&mut self, x_k: &[f64]) -> Option<&[f64]> {
        self.core.rigid_velocity(x_k)
    }

    /// Whether a rigid-body servo's model follows its substeps (see
    /// [`zd_core::Law::follows_substeps`]).
    pub fn follows_substeps(&self) -> bool {
        self.core.follows_substeps()
    }

    /// Gives such a model its source of dynamics (see
    /// [`zd_core::Law::set_dynamics_source`]).
    pub fn set_dynamics_source(&mut self, source: Box<dyn zd_core::ArmDynamics>) {
        self.core.set_dynamics_source(source);
    }

    /// Whether an online estimate is overdue (see
    /// [`zd_core::Law::estimate_overdue`]).
    pub fn estimate_overdue(&self) -> bool {
        self.core.estimate_overdue()
    }

    /// The actuators' effort limits for a rigid-body model (see
    /// [`zd_core::Law::set_actuator_efforts`]).
    pub fn set_actuator_efforts(&mut self, effort: &[f64]) -> Result<()> {
        Ok(self.core.set_actuator_efforts(effort)?)
    }

    /// Whether the last command asked an actuator for more than its effort
    /// (see [`zd_core::Law::saturated`]).
    pub fn saturated(&self) -> bool {
        self.core.saturated()
    }

    /// The model's prediction of the next measurement (see
    /// [`zd_core::Law::predicted_measurement`]).
    pub fn predicted_measurement(&self) -> Option<&[f64]> {
        self.core.predicted_measurement()
    }

    /// Whether the law identifies something online (see
    /// [`zd_core::Law::identifies`]).
    pub fn identifies(&self) -> bool {
        self.core.identifies()
    }

    /// A rigid-body servo's step gain of input `i` (see
    /// [`zd_core::Law::rigid_command_gain`]).
    pub fn rigid_command_gain(&self, i: usize) -> Option<f64> {
        self.core.rigid_command_gain(i)
    }

    /// The step's measured joint velocity (see [`zd_core::Law::measure_velocity`]).
    pub fn measure_velocity(&mut self, v: &[f64]) -> Result<()> {
        Ok(self.core.measure_velocity(v)?)
    }

    /// Hands a rigid-body servo's model the arm's dynamics (see
    /// [`zd_core::Law::set_dynamics`]).
    pub fn set_dynamics(&mut self, mass: &[f64], bias: &[f64]) -> Result<()> {
        Ok(self.core.set_dynamics(mass, bias)?)
    }

    /// The smallest gain the command may divide by (see
    /// [`zd_core::Law::smallest_inverted_gain`]).
    pub fn smallest_inverted_gain(&self) -> Option<f64> {
        self.core.smallest_inverted_gain()
    }

    /// Per input, the second-order fit identified online (empty unless
    /// the model identifies one; see [`zd_core::Law::identified_servo`]).
    pub fn identified_servos(&self, n: usize) -> Vec<Option<zd_core::IdentifiedServo>> {
        match self.core.actuator_model().second_order {
            Some(zd_core::SecondOrderModel::Identified(_)) => {
                (0..n).map(|i| self.core.identified_servo(i)).collect()
            }
            _ => Vec::new(),
        }
    }

    /// Where the gain sits in the stability analysis.
    pub fn gain_report(&self) -> GainReport {
        self.core.gain_report()
    }

    /// Forgets all history.
    pub fn reset(&mut self) {
        self.core.reset();
        self.velocity.clear();
        self.rotations.clear();
        self.mode = self.derivative;
        self.held = None;
    }

    /// The derivative mode for a step on `desired`: the one in use, or (at
    /// the first step, following the path) what the sample says.
    fn mode_for(&self, desired: &PathSample) -> Derivative {
        self.mode.unwrap_or(if desired.velocity_known {
            Derivative::Known
        } else {
            Derivative::Estimated
        })
    }

    /// The orientation to track at a step whose tool is at `r`: the
    /// sample's, or the held one (`r` itself before the first step).
    fn desired_rotation(&self, desired: &PathSample, r: &Matrix3<f64>) -> Matrix3<f64> {
        match &desired.orientation {
            Some(o) => o.rotation,
            None => self.held.unwrap_or(*r),
        }
    }

    /// The first half of a step, at the measured pose `(p, r)`: checks the
    /// desired sample, writes the task error into `e` and the task-rate
    /// command `u = τ·ẋ_d − h·e` into `u` (NI: `−e`); returns the error
    /// norms. Changes nothing the next step reads.
    pub fn begin(
        &mut self,
        desired: &PathSample,
        p: &Vector3<f64>,
        r: &Matrix3<f64>,
        e: &mut [f64],
        u: &mut [f64],
    ) -> Result<(f64, f64)> {
        let mode = self.mode_for(desired);
        self.check_sample(desired, mode)?;
        self.target = self.desired_rotation(desired, r);
        let norms = task_error(self.shape, p, r, &desired.position, &self.target, e);
        let m = self.shape.dim();
        if !self.core.is_newton() {
            self.feed_forward(desired, mode)?;
        }
        self.core
            .rate(&e[..m], &self.feed_forward[..m], &mut u[..m]);
        // Finite samples so far away that their error overflows (a diverging
        // arm with sane samples stays a divergence). The error's norms
        // overflow from 1e154 on, long before the rate `u` can: a rate that
        // overflows anyway fails later, in the map or in the formula's check
        // of its input, and the tracker names the samples there.
        if !(norms.0 + norms.1).is_finite() && is_astronomical(desired) {
            return Err(too_large(desired));
        }
        Ok(norms)
    }

    /// The second half, once the tracker has mapped `u` to the input-rate
    /// term `τẋ_k`: writes `x_{k+1}` into `next` under the limit policy,
    /// and only then stores the step. Returns how many inputs were clamped;
    /// on any error nothing is stored, and a limit violation is
    /// [`zd_core::CoreError::Limit`] (the tracker names the input).
    pub fn finish(
        &mut self,
        x_k: &[f64],
        tau_xdot: &[f64],
        desired: &PathSample,
        next: &mut [f64],
    ) -> Result<usize> {
        let clamped = self
            .core
            .advance(x_k, tau_xdot, &self.limits, self.policy, next)?;
        self.commit(x_k, desired)?;
        Ok(clamped)
    }

    /// Checks a desired sample for what this law will read of it.
    fn check_sample(&self, s: &PathSample, mode: Derivative) -> Result<()> {
        let pd = self.shape.position_dim;
        let known = mode == Derivative::Known && !self.core.is_newton();
        zd_core::check_input("desired position", &s.position.as_slice()[..pd], pd)?;
        if known {
            zd_core::check_input("desired velocity", &s.velocity.as_slice()[..pd], pd)?;
        }
        if let (true, Some(o)) = (self.shape.orientation, &s.orientation) {
            check_rotation("desired rotation", &o.rotation)?;
            if known {
                zd_core::check_input("desired angular velocity", o.angular_velocity.as_slice(), 3)?;
            }
        }
        Ok(())
    }

    /// The task error `e = [p − p_d; log(R R_dᵀ)]` into `e`, returning the
    /// norms of its position and orientation parts (against the held
    /// orientation when the sample has none).
    pub fn task_error(
        &self,
        p: &Vector3<f64>,
        r: &Matrix3<f64>,
        desired: &PathSample,
        e: &mut [f64],
    ) -> (f64, f64) {
        let rd = self.desired_rotation(desired, r);
        task_error(self.shape, p, r, &desired.position, &rd, e)
    }

    /// The feed-forward `τ·ẋ_d` of this step, known or estimated.
    fn feed_forward(&mut self, desired: &PathSample, mode: Derivative) -> Result<()> {
        let pd = self.shape.position_dim;
        let ff = &mut self.feed_forward;
        match mode {
            Derivative::Known => {
                for (f, v) in ff[..pd].iter_mut().zip(desired.velocity.iter()) {
                    *f = self.tau * v;
                }
                if self.shape.orientation {
                    let omega = desired
                        .orientation
                        .map_or(Vector3::zeros(), |o| o.angular_velocity);
                    for (f, w) in ff[pd..pd + 3].iter_mut().zip(omega.iter()) {
                        *f = self.tau * w;
                    }
                }
            }
            Derivative::Estimated => {
                self.velocity
                    .estimate_next(&desired.position.as_slice()[..pd], &mut ff[..pd])?;
                if self.shape.orientation {
                    let order = self.core.estimate_order();
                    let w = estimate_tau_omega(&self.rotations, order, &self.target)?;
                    ff[pd..pd + 3].copy_from_slice(w.as_slice());
                }
            }
        }
        Ok(())
    }

    /// Stores `x_k`, the desired sample and the settled derivative mode
    /// once the step has succeeded.
    fn commit(&mut self, x_k: &[f64], desired: &PathSample) -> Result<()> {
        self.core.commit(x_k)?;
        let mode = self.mode_for(desired);
        self.mode = Some(mode);
        if self.shape.orientation && desired.orientation.is_none() {
            self.held.get_or_insert(self.target);
        }
        if !self.core.is_newton() && mode == Derivative::Estimated {
            self.velocity
                .push(&desired.position.as_slice()[..self.shape.position_dim])?;
            if self.shape.orientation {
                self.rotations.push(self.target.as_slice())?;
            }
        }
        Ok(())
    }
}

/// Whether a desired sample is beyond any robot (10¹⁵⁰ m and more): where
/// an overflow is the sample's fault, not the arm's.
pub(crate) fn is_astronomical(desired: &PathSample) -> bool {
    desired.position.amax() >= 1e150 || desired.velocity.amax() >= 1e150
}

/// The error for desired samples whose error or rate does not fit in `f64`.
pub(crate) fn too_large(desired: &PathSample) -> ControlError {
    ControlError::Path {
        reason: format!(
            "the desired samples are too large for f64: the task error or rate they ask for is not finite (desired position up to {:e} m)",
            desired.position.amax()
        ),
    }
}

/// `e = [p − p_d; log(R R_dᵀ)]` into `e`; returns the two parts' norms.
fn task_error(
    shape: TaskShape,
    p: &Vector3<f64>,
    r: &Matrix3<f64>,
    pd_desired: &Vector3<f64>,
    rd: &Matrix3<f64>,
    e: &mut [f64],
) -> (f64, f64) {
    let pd = shape.position_dim;
    for i in 0..pd {
        e[i] = p[i] - pd_desired[i];
    }
    let position = e[..pd].iter().map(|v| v * v).sum::<f64>().sqrt();
    if !shape.orientation {
        return (position, 0.0);
    }
    let w = rotation_log(&(r * rd.transpose()));
    e[pd..pd + 3].copy_from_slice(w.as_slice());
    (position, w.norm())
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

/// Largest deviation of `RᵀR` from `I`, and of `det R` from 1, that a
/// rotation given to a tracker or a platform may have: a rotation
/// normalised in `f64` is far inside, a typo or an all-zero matrix far
/// outside.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// Checks that `r` is finite and a rotation (orthonormal and `det = +1`,
/// each within [`ROTATION_TOLERANCE`]), naming it `what` in the error.
///
/// # Errors
/// [`ControlError::NotARotation`], or an input error for a non-finite entry.
#[inline]
pub fn check_rotation(what: &'static str, r: &Matrix3<f64>) -> Result<()> {
    zd_core::check_input(what, r.as_slice(), 9)?;
    let off = (r.transpose() * r - Matrix3::identity()).abs().max();
    let det = r.determinant();
    if off > ROTATION_TOLERANCE || (det - 1.0).abs() > ROTATION_TOLERANCE {
        return Err(ControlError::NotARotation {
            what,
            orthogonality: off,
            determinant: det,
        });
    }
    Ok(())
}

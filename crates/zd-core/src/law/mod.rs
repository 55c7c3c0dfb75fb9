//! The one ZD law every solver and tracker steps with (docs/formulas.md,
//! docs/tracking.md): the rate command `u = τ·ẋ_d − h·e` from an error and
//! a feed-forward, and the step `x_{k+1}` from the formula, with limits,
//! predicted first and committed only once the whole step has succeeded.
//!
//! NI (Newton iteration) is this law with Euler's formula, `h = 1` and no
//! feed-forward: `x_{k+1} = x_k − J⁺ e_k`.
//!
//! The law is the formula step (its stepper, gain, limits and motion
//! limits) with the actuator compensation composed beside it (module
//! `compensation`: history source, servo inversion, latency prediction,
//! the estimates), which the paper's law never enters.

mod actuator;
mod compensation;
mod estimate;
mod gain;
mod motion;
mod rigid;
mod rigid_estimate;
mod rigid_path;
mod second_order;
mod servo;

pub use actuator::{ActuatorModel, ServoEstimate, ServoGain, MAX_LATENCY, MAX_WINDOW};
pub use rigid::{RigidPd, RIGID_GRAVITY_MAX, RIGID_KP_RANGE, RIGID_KV_MAX};
pub use rigid_estimate::{
    IdentifiedGains, NotIdentified, RigidEstimate, RIGID_BETTER, RIGID_EXCITATION,
};
pub use rigid_path::ArmDynamics;
pub use second_order::{ArxEstimate, IdentifiedServo, SecondOrderModel};
pub use servo::{Arx, InverseVerdict, PdActuator, SampledPd, MAX_EULER_SUBSTEPS};

/// [`crate::InputError::InvalidParameter`] as the law's checks return it.
pub(crate) fn invalid<T>(what: &'static str, value: f64, reason: &'static str) -> Result<T> {
    Err(CoreError::Input(crate::InputError::InvalidParameter {
        what,
        value,
        reason,
    }))
}

/// The default gain `h = λτ` of a ZD law (the paper's): the one place it is
/// written; trackers, the solver, scenarios and Python take it from here.
pub const DEFAULT_H: f64 = 0.1;

/// The default sampling gap τ (s): 1 kHz.
pub const DEFAULT_TAU: f64 = 1e-3;

pub use gain::GainReport;

pub use motion::{command_differences, BoundKind, MotionLimits, MotionPolicy, RateBound};

use compensation::Compensation;
use motion::MotionLimiter;

use alloc::vec;
use alloc::vec::Vec;

use crate::backward::MAX_BACKWARD_ORDER;
use crate::formula::{catalogue, Formula};
use crate::stepper::{StabilityPolicy, Stepper};
use crate::{CoreError, Result};

/// Where the desired rate `τ·ẋ_d` (the feed-forward) comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Derivative {
    /// Given: the path's analytic velocity, or the problem's `f_t`.
    #[default]
    Known,
    /// Estimated from current and past samples by backward differences of
    /// the formula's order (at most [`MAX_BACKWARD_ORDER`]).
    Estimated,
}

/// What to do when a commanded input leaves its limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum LimitPolicy {
    /// Command it anyway.
    Ignore,
    /// Clamp it into the limits and count the clamp (the default).
    #[default]
    Clamp,
    /// Refuse the step with [`CoreError::Limit`].
    Error,
}

crate::named_choices!(
    Derivative,
    "derivative",
    [
        ("known", Derivative::Known),
        ("estimated", Derivative::Estimated),
        ("unknown", Derivative::Estimated),
    ]
);

crate::named_choices!(
    LimitPolicy,
    "limit policy",
    [
        ("ignore", LimitPolicy::Ignore),
        ("clamp", LimitPolicy::Clamp),
        ("error", LimitPolicy::Error),
    ]
);

/// NI, or ZD over a formula, for inputs of length `n`.
#[derive(Clone, Debug)]
pub struct Law {
    stepper: Stepper<Vec<f64>>,
    h: f64,
    newton: bool,
    gain: GainReport,
    /// The actuator compensation composed beside the formula step.
    comp: Compensation,
    /// Velocity, acceleration and jerk limits on the commands.
    motion: Option<MotionLimiter>,
    /// Whether the motion limits changed the last command.
    limited: bool,
    /// The first input the last advance clamped.
    clamped_input: Option<usize>,
    /// Zero rates and the target they give (the offset of [`Law::rate_box`]).
    zeros: Vec<f64>,
    offset: Vec<f64>,
}

impl Law {
    /// NI: Euler's formula with `h = 1` and no feed-forward.
    ///
    /// # Errors
    /// None in practice (the Euler formula is in the catalogue).
    pub fn newton(n: usize) -> Result<Self> {
        let euler = catalogue("euler").ok_or(CoreError::DesignInfeasible {
            reason: "the catalogue has no Euler formula",
        })?;
        Ok(Self::assemble(
            Stepper::with_policy(euler, n, StabilityPolicy::AllowUnstable)?,
            1.0,
            true,
            GainReport::newton(),
        ))
    }

    /// ZD over `formula` at gain `h`: the one place where the gain and
    /// 0-stability policy live. A 0-stable formula needs `h` inside a
    /// stable interval; a 0-unstable one is refused unless `policy` is
    /// [`StabilityPolicy::AllowUnstable`], and then any finite positive `h`
    /// is taken (it has no stable range) and the gain report says so.
    ///
    /// # Errors
    /// [`CoreError::ZeroUnstable`], [`CoreError::UnstableGain`],
    /// [`crate::InputError::InvalidParameter`] for a non-finite or non-positive `h`.
    pub fn zd(formula: Formula, n: usize, h: f64, policy: StabilityPolicy) -> Result<Self> {
        let analysis = formula.analyze()?;
        analysis.check_stability(policy)?;
        match analysis.check_gain(h) {
            // Accepted by opt-in above: a 0-unstable formula has no stable range.
            Err(CoreError::UnstableGain { .. } | CoreError::NoStableGain { .. })
                if !analysis.zero_stable() => {}
            other => other?,
        }
        Ok(Self::assemble(
            Stepper::with_policy(formula, n, StabilityPolicy::AllowUnstable)?,
            h,
            false,
            GainReport::from_analysis(&analysis, h)?,
        ))
    }

    fn assemble(stepper: Stepper<Vec<f64>>, h: f64, newton: bool, gain: GainReport) -> Self {
        let n = stepper.dim();
        Self {
            stepper,
            h,
            newton,
            gain,
            comp: Compensation::new(n),
            motion: None,
            limited: false,
            clamped_input: None,
            zeros: vec![0.0; n],
            offset: vec![0.0; n],
        }
    }

    /// Whether its motion limits are the constraints of a per-step QP
    /// ([`MotionPolicy::Qp`]).
    pub fn bounds_as_constraints(&self) -> bool {
        self.motion.as_ref().is_some_and(|m| m.is_qp())
    }

    /// Per input, the bounds on the rate term `τẋ_k` of the next
    /// [`Law::advance`] from `x_k` that keep its target within `limits`
    /// (`(lower, upper)`, shrunk by `margin` on each side) and its command
    /// within the motion limits, into `out`, with which limit sets each
    /// side. The target and the command are affine in `τẋ_k` (the formula
    /// and the servo inversion are); where position and motion bounds do
    /// not meet, the position bounds win. Changes nothing the next step
    /// reads.
    ///
    /// # Errors
    /// [`crate::InputError`] for wrong lengths or a non-finite `x_k`.
    pub fn rate_box(
        &mut self,
        x_k: &[f64],
        limits: &[(f64, f64)],
        margin: f64,
        out: &mut [RateBound],
    ) -> Result<()> {
        let n = self.comp.len();
        for (what, len) in [("rate bounds", out.len()), ("limits", limits.len())] {
            if len != n {
                return Err(CoreError::Input(crate::InputError::DimensionMismatch {
                    what,
                    expected: n,
                    found: len,
                }));
            }
        }
        let w = self.rate_line(x_k)?.1;
        // The τẋ interval whose targets span [a, b], with the kinds of its
        // sides (swapped for a negative weight).
        let offset = &self.offset;
        let rates = |i: usize, a: f64, b: f64, k: (BoundKind, BoundKind)| {
            let (ra, rb) = ((a - offset[i]) / w, (b - offset[i]) / w);
            if w > 0.0 {
                (ra, rb, k)
            } else {
                (rb, ra, (k.1, k.0))
            }
        };
        let position = (BoundKind::Position, BoundKind::Position);
        for (i, b) in out.iter_mut().enumerate() {
            *b = RateBound::FREE;
            let (lo, hi) = limits[i];
            let (a, c, k) = rates(i, lo + margin, hi - margin, position);
            b.meet(a, c, k);
        }
        if let Some(m) = self.motion.as_mut() {
            for (i, ((clo, chi), kinds)) in m.command_bounds(x_k).enumerate() {
                // The target the servo makes of command c.
                let target = |c: f64| self.comp.target_of(i, c, x_k[i]);
                let (a, c, k) = rates(i, target(clo), target(chi), kinds);
                out[i].meet(a, c, k);
            }
        }
        Ok(())
    }

    /// The next [`Law::advance`]'s targets from `x_k` as an affine map of
    /// its rate term `y = τẋ_k`: `target = offset + w·y` per input, as
    /// `(offset, w)`. Changes nothing the next step reads.
    ///
    /// # Errors
    /// [`crate::InputError`] for a wrong length or a non-finite `x_k`.
    pub fn rate_line(&mut self, x_k: &[f64]) -> Result<(&[f64], f64)> {
        crate::check_length("x_k", x_k, self.comp.len())?;
        self.stepper
            .predict(self.comp.base(x_k), &self.zeros, &mut self.offset)?;
        Ok((&self.offset, self.stepper.rate_weight()))
    }

    /// The same law with velocity, acceleration and jerk limits on the
    /// commands it sends, at sampling gap `tau` (docs/real-plants.md): the
    /// commands before the first are taken as the start, at rest.
    ///
    /// # Errors
    /// As [`MotionLimits::check`] for this law's inputs, and
    /// [`crate::InputError::InvalidParameter`] for a bad `tau`.
    pub fn with_motion_limits(mut self, limits: &MotionLimits, tau: f64) -> Result<Self> {
        self.motion = Some(MotionLimiter::new(limits, self.comp.len(), tau)?);
        Ok(self)
    }

    /// The first input the last [`Law::advance`] clamped into its limits
    /// (the target's input, also when the command sent differs from it).
    pub fn clamped_input(&self) -> Option<usize> {
        self.clamped_input
    }

    /// Whether the motion limits changed the command of the last
    /// [`Law::advance`].
    pub fn limited(&self) -> bool {
        self.limited
    }

    /// The same law told this much of the actuators it commands
    /// (docs/real-plants.md).
    ///
    /// # Errors
    /// As [`ActuatorModel::check`].
    pub fn with_actuator_model(self, model: ActuatorModel) -> Result<Self> {
        self.with_actuator_model_at(model, f64::NAN)
    }

    /// [`Law::with_actuator_model`] at sampling gap `tau`, which a
    /// second-order servo's parameters need ([`ActuatorModel::second_order`]).
    ///
    /// # Errors
    /// As [`ActuatorModel::check`], and
    /// [`crate::InputError::InvalidParameter`] for a known second-order
    /// servo without a finite positive `tau`.
    pub fn with_actuator_model_at(mut self, model: ActuatorModel, tau: f64) -> Result<Self> {
        self.comp.set_model(model, tau)?;
        Ok(self)
    }

    /// The servo gain the law makes up for now: the known one, or the
    /// online estimate; `None` without a servo in its model.
    pub fn servo_gain(&self) -> Option<f64> {
        self.comp.servo_gain()
    }

    /// The servo gain as identified: the known one, the accepted online
    /// estimate, or `None` (no servo in the model, or an estimate never
    /// accepted since the start or the last reset).
    pub fn identified_servo_gain(&self) -> Option<f64> {
        self.comp.identified_servo_gain()
    }

    /// A second-order model's fit of input `i`, once accepted (`None` for
    /// a known model, before any fit, or without a second-order model).
    pub fn identified_servo(&self, i: usize) -> Option<IdentifiedServo> {
        self.comp.identified_servo(i)
    }

    /// A second-order model's difference equation of input `i` as the law
    /// inverts it now.
    pub fn servo_arx(&self, i: usize) -> Option<Arx> {
        self.comp.servo_arx(i)
    }

    /// The smallest fraction of the gap per step the command may divide
    /// by: a first-order servo's known gain or its estimate's floor, a
    /// known second-order servo's smallest steady gain
    /// ([`Arx::steady_gain`]) or its identification's floor; `None`
    /// without a servo in the model. A bound on the command's gap from the
    /// measurement is that many steps of motion.
    pub fn smallest_inverted_gain(&self) -> Option<f64> {
        self.comp.smallest_inverted_gain()
    }

    /// The gains of input `i`'s rigid-body servo as identified online,
    /// once accepted (`None` before, or without such an estimate).
    pub fn identified_gains(&self, i: usize) -> Option<IdentifiedGains> {
        self.comp.identified_gains(i)
    }

    /// The actuators' effort limits (N·m or N per input, +∞ for none), for
    /// a rigid-body servo's model: a command whose PD torque at the start
    /// of its step passes one is [`Law::saturated`]. Nothing without such
    /// a model.
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] for a wrong length.
    pub fn set_actuator_efforts(&mut self, effort: &[f64]) -> Result<()> {
        self.comp.set_efforts(effort)
    }

    /// Whether the last command of a rigid-body servo's model asked an
    /// actuator for more than its effort limit: the arm will not follow
    /// it as the model predicts (false without such a model).
    pub fn saturated(&self) -> bool {
        self.comp.saturated()
    }

    /// Why the rigid-body servos' gains identified online have not been
    /// accepted yet ([`NotIdentified`]; `None` once they are, or without
    /// such an estimate).
    pub fn not_identified(&self) -> Option<NotIdentified> {
        self.comp.not_identified()
    }

    /// Whether the law's model identifies something online (a servo gain,
    /// a second-order servo, a rigid-body servo's gains).
    pub fn identifies(&self) -> bool {
        self.comp.estimate_window().is_some()
    }

    /// Whether an estimate identified online (a servo gain, a second-order
    /// servo, a rigid-body servo's gains) has gone twice its window without
    /// a fit accepted: the law still runs on its guess.
    pub fn estimate_overdue(&self) -> bool {
        self.comp.estimate_overdue()
    }

    /// Whether the law's model is a rigid-body servo, which needs the
    /// arm's dynamics each step ([`Law::set_dynamics`]).
    pub fn needs_dynamics(&self) -> bool {
        self.comp.is_rigid()
    }

    /// The joint velocity a rigid-body servo's model estimates at the state
    /// the next command acts from, at which the caller evaluates the bias
    /// forces; `None` without such a model. `x_k` is the step's
    /// measurement (the first call of a step reads it; after
    /// [`Law::predict_state`], the prediction's velocity).
    pub fn rigid_velocity(&mut self, x_k: &[f64]) -> Option<&[f64]> {
        self.comp.rigid_velocity(x_k)
    }

    /// How far input `i` moves over a step per unit of its command's gap
    /// under a rigid-body servo's model (`∂q_end,i/∂c_i` of the last
    /// command; 0 before one), or `None` without such a model: a bound on
    /// the command's gap is that many steps of motion.
    pub fn rigid_command_gain(&self, i: usize) -> Option<f64> {
        self.comp.rigid_command_gain(i)
    }

    /// The joint velocity measured at this step's `x_k`, for a rigid-body
    /// servo's model, which then takes it instead of its own estimate
    /// (give it before the step, every step).
    ///
    /// # Errors
    /// [`crate::InputError`] for a wrong length or a value that is not finite;
    /// [`crate::InputError::InvalidParameter`] without a rigid-body model.
    pub fn measure_velocity(&mut self, v: &[f64]) -> Result<()> {
        self.comp.measure_velocity(v)
    }

    /// Whether a rigid-body servo's model follows the dynamics through its
    /// substeps ([`RigidPd::follow_substeps`]) and needs their source
    /// ([`Law::set_dynamics_source`]).
    pub fn follows_substeps(&self) -> bool {
        self.comp.follows_substeps()
    }

    /// Gives a rigid-body servo's model that follows its substeps the
    /// arm's dynamics at any state (without such a model it does nothing).
    pub fn set_dynamics_source(&mut self, source: alloc::boxed::Box<dyn ArmDynamics>) {
        self.comp.set_dynamics_source(source);
    }

    /// Hands a rigid-body servo's model the arm's mass matrix `M(q)` (n × n,
    /// row-major) and bias forces `b(q, v)` (with the gravity it carries)
    /// at the state the next command acts from. Without such a model it
    /// does nothing.
    ///
    /// # Errors
    /// [`crate::InputError`] for wrong lengths or values that are not finite;
    /// [`crate::InputError::InvalidParameter`] when `M + δK_v` is singular.
    pub fn set_dynamics(&mut self, mass: &[f64], bias: &[f64]) -> Result<()> {
        self.comp.set_dynamics(mass, bias)
    }

    /// Where the law's actuator model says the input will be measured
    /// next: the target of the step last committed (`None` for the paper's
    /// law, whose prediction is its command, before the first step, and
    /// with latency in the model).
    pub fn predicted_measurement(&self) -> Option<&[f64]> {
        self.comp.predicted_measurement()
    }

    /// Steps of latency the law predicts across: a caller hands it the
    /// desired sample this many steps ahead.
    pub fn lead(&self) -> usize {
        self.comp.lead()
    }

    /// The state the next command will act on, into `out`: the measured
    /// `x_k` moved by the known servo through the commands still in flight
    /// (`x_k` itself without latency). Call it before [`Law::advance`] and
    /// step from `out`: it keeps `x_k` as the step's measurement (which an
    /// online servo estimate learns from at [`Law::commit`]) and changes
    /// nothing else.
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] for wrong lengths.
    pub fn predict_state(&mut self, x_k: &[f64], out: &mut [f64]) -> Result<()> {
        self.comp.predict_state(x_k, out)
    }

    /// What it knows of the actuators it commands.
    pub fn actuator_model(&self) -> &ActuatorModel {
        self.comp.model()
    }

    /// Whether this is NI (no feed-forward, `h = 1`).
    pub fn is_newton(&self) -> bool {
        self.newton
    }

    /// The gain `h` (1 for NI).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The formula it steps with (Euler for NI).
    pub fn formula(&self) -> &Formula {
        self.stepper.formula()
    }

    /// The backward-difference order a feed-forward estimate needs: the
    /// formula's order, at most [`MAX_BACKWARD_ORDER`] (1 for NI).
    pub fn estimate_order(&self) -> usize {
        if self.newton {
            1
        } else {
            self.formula().order().min(MAX_BACKWARD_ORDER)
        }
    }

    /// Where the gain sits in the formula's stability analysis.
    pub fn gain_report(&self) -> GainReport {
        self.gain
    }

    /// The rate command `u = τ·ẋ_d − h·e` into `u` (NI: `−e`; its
    /// feed-forward is not read). Lengths as `e`.
    pub fn rate(&self, e: &[f64], feed_forward: &[f64], u: &mut [f64]) {
        if self.newton {
            for (ui, ei) in u.iter_mut().zip(e) {
                *ui = -ei;
            }
            return;
        }
        for ((ui, ei), fi) in u.iter_mut().zip(e).zip(feed_forward) {
            *ui = fi - self.h * ei;
        }
    }

    /// `x_{k+1}` into `next` from `x_k` and the input-rate term `τẋ_k`
    /// (the formula, with Euler while its history is short), then the limit
    /// policy with `limits[i] = (lower, upper)` (±∞ where there is none).
    /// Returns how many inputs were clamped. Changes nothing the next step
    /// reads: call [`Law::commit`] once the whole step has succeeded.
    ///
    /// With [`ActuatorModel`], the formula steps from the last target
    /// instead of `x_k` (commanded history), and `next` is the command that
    /// moves a first-order servo of the known gain from `x_k` to the target
    /// (the limits apply to the target).
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] / [`crate::InputError::NotFinite`] for bad
    /// inputs, [`CoreError::Diverged`] for a non-finite result,
    /// [`CoreError::Limit`] under [`LimitPolicy::Error`].
    pub fn advance(
        &mut self,
        x_k: &[f64],
        tau_xdot: &[f64],
        limits: &[(f64, f64)],
        policy: LimitPolicy,
        next: &mut [f64],
    ) -> Result<usize> {
        if self.comp.is_ideal() {
            self.stepper.predict(x_k, tau_xdot, next)?;
            let clamped;
            (clamped, self.clamped_input) = apply_limits(policy, limits, next)?;
            self.limited = self.limit_motion(x_k, next)?;
            return Ok(clamped);
        }
        self.stepper.predict(self.comp.base(x_k), tau_xdot, next)?;
        let clamped;
        (clamped, self.clamped_input) = apply_limits(policy, limits, next)?;
        self.comp.command(x_k, next)?;
        self.limited = self.limit_motion(x_k, next)?;
        if self.limited {
            // The target is where the servo takes the limited command.
            self.comp.retarget(x_k, next);
        }
        self.comp.sent(next);
        Ok(clamped)
    }

    /// The motion limits on `command` (the step from `x_k` at the start);
    /// whether they changed it.
    fn limit_motion(&mut self, x_k: &[f64], command: &mut [f64]) -> Result<bool> {
        match self.motion.as_mut() {
            Some(m) => m.limit(x_k, command),
            None => Ok(false),
        }
    }

    /// Stores the newest past value (`x_k`, or the last target under
    /// commanded history) after [`Law::advance`], and the step's target.
    ///
    /// # Errors
    /// As [`Stepper::commit`].
    pub fn commit(&mut self, x_k: &[f64]) -> Result<()> {
        if let Some(m) = self.motion.as_mut() {
            m.commit();
        }
        if self.comp.is_ideal() {
            return self.stepper.commit(x_k);
        }
        self.stepper.commit(self.comp.base(x_k))?;
        self.comp.commit(x_k);
        Ok(())
    }

    /// Forgets the history: the next step starts again with Euler.
    pub fn reset(&mut self) {
        self.stepper.reset();
        self.comp.reset();
        if let Some(m) = self.motion.as_mut() {
            m.reset();
        }
    }
}

/// Applies a limit policy to a command; returns how many entries were
/// clamped, and the first of them.
fn apply_limits(
    policy: LimitPolicy,
    limits: &[(f64, f64)],
    command: &mut [f64],
) -> Result<(usize, Option<usize>)> {
    if policy == LimitPolicy::Ignore {
        return Ok((0, None));
    }
    let (mut clamped, mut first) = (0, None);
    for (index, (v, &(lo, hi))) in command.iter_mut().zip(limits).enumerate() {
        if *v >= lo && *v <= hi {
            continue;
        }
        if policy == LimitPolicy::Error {
            return Err(CoreError::Limit(crate::LimitViolation {
                input: crate::InputName::Index(index),
                value: *v,
                lower: lo,
                upper: hi,
                commanded: true,
            }));
        }
        *v = v.clamp(lo, hi);
        clamped += 1;
        first.get_or_insert(index);
    }
    Ok((clamped, first))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newton_is_euler_with_unit_gain_and_no_feed_forward() {
        let mut law = Law::newton(2).unwrap();
        let mut u = [0.0; 2];
        law.rate(&[0.5, -0.25], &[9.0, 9.0], &mut u);
        assert_eq!(u, [-0.5, 0.25]);
        let mut next = [0.0; 2];
        let inf = (f64::NEG_INFINITY, f64::INFINITY);
        law.advance(&[1.0, 2.0], &u, &[inf; 2], LimitPolicy::Clamp, &mut next)
            .unwrap();
        assert_eq!(next, [0.5, 2.25]);
        law.commit(&[1.0, 2.0]).unwrap();
        assert!(law.gain_report().cautions().is_empty());
    }

    #[test]
    fn limits_clamp_or_refuse() {
        let mut law = Law::zd(
            catalogue("ZD-I").unwrap(),
            2,
            0.1,
            StabilityPolicy::default(),
        )
        .unwrap();
        let limits = [(-1.0, 1.0), (f64::NEG_INFINITY, f64::INFINITY)];
        let mut next = [0.0; 2];
        let n = law
            .advance(
                &[0.9, 5.0],
                &[0.5, 5.0],
                &limits,
                LimitPolicy::Clamp,
                &mut next,
            )
            .unwrap();
        assert_eq!((n, next), (1, [1.0, 10.0]));
        let e = law
            .advance(
                &[0.9, 5.0],
                &[0.5, 5.0],
                &limits,
                LimitPolicy::Error,
                &mut next,
            )
            .unwrap_err();
        assert_eq!(
            e,
            CoreError::Limit(crate::LimitViolation {
                input: crate::InputName::Index(0),
                value: 1.4,
                lower: -1.0,
                upper: 1.0,
                commanded: true,
            })
        );
    }

    #[test]
    fn the_gain_policy_is_one_for_all() {
        let zd3 = catalogue("ZD-III").unwrap();
        assert!(matches!(
            Law::zd(zd3, 1, 0.3, StabilityPolicy::default()),
            Err(CoreError::UnstableGain { .. })
        ));
        // A 0-unstable formula by opt-in takes any finite positive gain.
        let bad = Formula::parse("1/3, 1/2, -1, 1/6").unwrap();
        assert!(Law::zd(bad, 1, 0.1, StabilityPolicy::default()).is_err());
        let law = Law::zd(bad, 1, 5.0, StabilityPolicy::AllowUnstable).unwrap();
        assert!(law.gain_report().zero_unstable);
        assert!(Law::zd(bad, 1, -1.0, StabilityPolicy::AllowUnstable).is_err());
    }
}

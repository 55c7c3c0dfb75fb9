//! The actuator compensation composed beside the formula step
//! (docs/real-plants.md, "A law that knows its plant"): where the formula's
//! past values come from (measured, or the law's own targets), the command
//! that makes a servo reach the target (a first-order gain, known or
//! estimated, or a second-order servo), and the prediction of the state a
//! command will act on across a latency. [`super::Law`] steps the formula
//! and hands this part the target; the paper's law (no model) takes no
//! detour through it.

use alloc::vec;
use alloc::vec::Vec;

use super::actuator::{ActuatorModel, ServoGain};
use super::estimate::GainEstimator;
use super::rigid::RigidState;
use super::second_order::{IdentifiedServo, SecondOrderModel, SecondOrderState};
use super::servo::Arx;
use crate::{HistorySource, Result};

/// What the law knows of its actuator, running: allocated once for `n`
/// inputs.
#[derive(Clone, Debug)]
pub(super) struct Compensation {
    model: ActuatorModel,
    /// `model.is_ideal()`, kept: the paper's law takes no detour.
    ideal: bool,
    /// The target `x*_k` of the last committed step (commanded history),
    /// valid once `has_target`.
    target: Vec<f64>,
    has_target: bool,
    /// The target of the step being taken, stored by [`Compensation::commit`].
    pending: Vec<f64>,
    /// The last `latency` commands, oldest at `head` (valid once
    /// `in_flight_set`; before, the plant holds its start).
    in_flight: Vec<Vec<f64>>,
    head: usize,
    in_flight_set: bool,
    /// The command of the step being taken.
    pending_command: Vec<f64>,
    /// The measurement handed to [`Compensation::predict_state`] this step
    /// (the law steps from the prediction), valid while `measured_pending`.
    pending_measured: Vec<f64>,
    measured_pending: bool,
    /// The online identification of the servo gain, when asked for.
    estimator: Option<GainEstimator>,
    /// A second-order servo's model running, when the law has one.
    second: Option<SecondOrderState>,
    /// The rigid-body servos' model running, when the law has one.
    rigid: Option<RigidState>,
    /// Steps committed since the start or the last reset (saturating).
    steps: usize,
}

impl Compensation {
    /// No model (the paper's law) for `n` inputs.
    pub(super) fn new(n: usize) -> Self {
        Self {
            model: ActuatorModel::default(),
            ideal: true,
            target: vec![0.0; n],
            has_target: false,
            pending: vec![0.0; n],
            in_flight: Vec::new(),
            head: 0,
            in_flight_set: false,
            pending_command: vec![0.0; n],
            pending_measured: vec![0.0; n],
            measured_pending: false,
            estimator: None,
            second: None,
            rigid: None,
            steps: 0,
        }
    }

    /// The inputs' count.
    pub(super) fn len(&self) -> usize {
        self.pending.len()
    }

    /// This model at sampling gap `tau` (which a known second-order servo
    /// needs).
    pub(super) fn set_model(&mut self, model: ActuatorModel, tau: f64) -> Result<()> {
        model.check()?;
        let n = self.len();
        self.rigid = match &model.second_order {
            Some(SecondOrderModel::Rigid(r)) => Some(RigidState::new(r, tau, n)?),
            _ => None,
        };
        self.second = match &model.second_order {
            Some(SecondOrderModel::Rigid(_)) => None,
            Some(m) => {
                let sampled = !matches!(m, SecondOrderModel::Identified(_));
                if sampled && !(tau.is_finite() && tau > 0.0) {
                    return super::invalid(
                        "tau",
                        tau,
                        "a second-order servo's model is sampled at a finite positive tau",
                    );
                }
                Some(SecondOrderState::new(m, tau, n)?)
            }
            None => None,
        };
        self.ideal = model.is_ideal();
        self.in_flight = vec![vec![0.0; n]; model.latency];
        self.estimator = match model.servo_gain {
            Some(ServoGain::Estimate(e)) => Some(GainEstimator::new(e, n)),
            _ => None,
        };
        self.model = model;
        Ok(())
    }

    /// Whether there is no model: the paper's law.
    pub(super) fn is_ideal(&self) -> bool {
        self.ideal
    }

    /// The model.
    pub(super) fn model(&self) -> &ActuatorModel {
        &self.model
    }

    /// The first-order gain inverted now (see [`super::Law::servo_gain`]).
    pub(super) fn servo_gain(&self) -> Option<f64> {
        match (&self.model.servo_gain, &self.estimator) {
            (_, Some(e)) => Some(e.gain()),
            (Some(g), None) => Some(g.initial()),
            (None, None) => None,
        }
    }

    /// The first-order gain as identified (see
    /// [`super::Law::identified_servo_gain`]).
    pub(super) fn identified_servo_gain(&self) -> Option<f64> {
        match (&self.model.servo_gain, &self.estimator) {
            (_, Some(e)) => e.identified(),
            (Some(g), None) => Some(g.initial()),
            (None, None) => None,
        }
    }

    /// A second-order fit of input `i`, once accepted.
    pub(super) fn identified_servo(&self, i: usize) -> Option<IdentifiedServo> {
        self.second.as_ref()?.identified(i)
    }

    /// A second-order servo's difference equation of input `i` now.
    pub(super) fn servo_arx(&self, i: usize) -> Option<Arx> {
        Some(self.second.as_ref()?.arx(i))
    }

    /// The smallest gain the command may divide by (see
    /// [`super::Law::smallest_inverted_gain`]).
    pub(super) fn smallest_inverted_gain(&self) -> Option<f64> {
        match (self.second.as_ref(), self.model.servo_gain) {
            (Some(s), _) => Some(s.smallest_gain()),
            (None, Some(ServoGain::Known(kp))) => Some(kp),
            (None, Some(ServoGain::Estimate(e))) => Some(e.min_gain),
            (None, None) => None,
        }
    }

    /// Steps of latency predicted across.
    pub(super) fn lead(&self) -> usize {
        self.model.latency
    }

    /// The state the next command will act on (see
    /// [`super::Law::predict_state`]).
    pub(super) fn predict_state(&mut self, x_k: &[f64], out: &mut [f64]) -> Result<()> {
        crate::check_length("x_k", x_k, self.len())?;
        crate::check_length("predicted state", out, self.len())?;
        self.pending_measured.copy_from_slice(x_k);
        self.measured_pending = true;
        out.copy_from_slice(x_k);
        let l = self.in_flight.len();
        if let Some(r) = self.rigid.as_mut() {
            let (flight, head, set) = (&self.in_flight, self.head, self.in_flight_set);
            r.predict(out, l, |j| if set { &flight[(head + j) % l] } else { x_k });
            return Ok(());
        }
        if let Some(s) = self.second.as_mut() {
            let (flight, head, set) = (&self.in_flight, self.head, self.in_flight_set);
            s.predict(out, l, |j| if set { &flight[(head + j) % l] } else { x_k });
            return Ok(());
        }
        let kp = self.servo_gain().unwrap_or(1.0);
        for j in 0..l {
            let c: &[f64] = if self.in_flight_set {
                &self.in_flight[(self.head + j) % l]
            } else {
                x_k
            };
            for (o, ci) in out.iter_mut().zip(c) {
                *o = if kp == 1.0 { *ci } else { *o + kp * (ci - *o) };
            }
        }
        Ok(())
    }

    /// The committed step's target, where the model says the input will be
    /// measured next (without latency; `None` before the first step, with
    /// latency, or without a model).
    pub(super) fn predicted_measurement(&self) -> Option<&[f64]> {
        (!self.ideal && self.has_target && self.model.latency == 0).then_some(&self.target[..])
    }

    /// The value the formula steps from: `x_k`, or the last target under
    /// commanded history.
    pub(super) fn base<'a>(&'a self, x_k: &'a [f64]) -> &'a [f64] {
        if !self.ideal && self.model.history == HistorySource::Commanded && self.has_target {
            &self.target
        } else {
            x_k
        }
    }

    /// The first-order gain the command divides by (none at 1).
    fn inverted_gain(&self) -> Option<f64> {
        self.servo_gain().filter(|&kp| kp < 1.0)
    }

    /// Where the servo takes input `i` from `x` under command `c` (the
    /// target of a command; `x + (c − x)` without a model).
    pub(super) fn target_of(&self, i: usize, c: f64, x: f64) -> f64 {
        match self.second.as_ref() {
            Some(s) => s.target_of(i, c, x),
            None => {
                let kp = self.inverted_gain().unwrap_or(1.0);
                x + kp * (c - x)
            }
        }
    }

    /// Keeps the target in `next` as the step's and turns it into the
    /// command that takes the servo there from `x_k`.
    ///
    /// # Errors
    /// [`crate::CoreError::Diverged`] for a non-finite command.
    pub(super) fn command(&mut self, x_k: &[f64], next: &mut [f64]) -> Result<()> {
        crate::check_length("x_k", x_k, self.len())?;
        self.pending.copy_from_slice(next);
        if let Some(r) = self.rigid.as_mut() {
            r.invert(x_k, next)?;
            crate::error::check_next(next)?;
        } else if let Some(s) = self.second.as_ref() {
            for (i, (c, x)) in next.iter_mut().zip(x_k).enumerate() {
                *c = s.invert(i, *c, *x);
            }
            crate::error::check_next(next)?;
        } else if let Some(kp) = self.inverted_gain() {
            for (c, x) in next.iter_mut().zip(x_k) {
                *c = x + (*c - x) / kp;
            }
            crate::error::check_next(next)?;
        }
        Ok(())
    }

    /// After limits changed the command `next`: the step's target is where
    /// the servo takes it from `x_k`.
    pub(super) fn retarget(&mut self, x_k: &[f64], next: &[f64]) {
        if let Some(r) = self.rigid.as_mut() {
            r.end(x_k, next, &mut self.pending);
            return;
        }
        for i in 0..self.pending.len() {
            self.pending[i] = self.target_of(i, next[i], x_k[i]);
        }
    }

    /// Remembers the command sent this step.
    pub(super) fn sent(&mut self, next: &[f64]) {
        self.pending_command.copy_from_slice(next);
    }

    /// Takes the step once the formula has committed its past value: the
    /// step's target, what the estimates learn from the measurement, and
    /// the commands in flight.
    pub(super) fn commit(&mut self, x_k: &[f64]) {
        self.steps = self.steps.saturating_add(1);
        self.target.copy_from_slice(&self.pending);
        self.has_target = true;
        // The estimate learns from the measurement, not from a prediction.
        let measured = if self.measured_pending {
            &self.pending_measured
        } else {
            x_k
        };
        self.measured_pending = false;
        if let Some(e) = self.estimator.as_mut() {
            e.observe(measured);
        }
        let l = self.in_flight.len();
        if l == 0 {
            if let Some(e) = self.estimator.as_mut() {
                e.arm(measured, &self.pending_command);
            }
            if let Some(s) = self.second.as_mut() {
                s.commit(measured, &self.pending_command);
            }
            if let Some(r) = self.rigid.as_mut() {
                r.commit(measured, &self.pending_command);
            }
            return;
        }
        if !self.in_flight_set {
            // Until now the plant held its start, the first state stepped from.
            self.in_flight
                .iter_mut()
                .for_each(|c| c.copy_from_slice(x_k));
            self.in_flight_set = true;
        }
        // The oldest command in flight is the one that acts from x_k.
        if let Some(e) = self.estimator.as_mut() {
            e.arm(measured, &self.in_flight[self.head]);
        }
        if let Some(s) = self.second.as_mut() {
            s.commit(measured, &self.in_flight[self.head]);
        }
        if let Some(r) = self.rigid.as_mut() {
            r.commit(measured, &self.in_flight[self.head]);
        }
        self.in_flight[self.head].copy_from_slice(&self.pending_command);
        self.head = (self.head + 1) % l;
    }

    /// Forgets the history: the targets, the commands in flight, what the
    /// estimates learnt.
    pub(super) fn reset(&mut self) {
        self.steps = 0;
        self.has_target = false;
        self.in_flight_set = false;
        self.measured_pending = false;
        self.head = 0;
        if let Some(e) = self.estimator.as_mut() {
            e.reset();
        }
        if let Some(s) = self.second.as_mut() {
            s.reset();
        }
        if let Some(r) = self.rigid.as_mut() {
            r.reset();
        }
    }

    /// A rigid-body servo's gains of input `i` as identified (see
    /// [`super::Law::identified_gains`]).
    pub(super) fn identified_gains(&self, i: usize) -> Option<super::IdentifiedGains> {
        self.rigid.as_ref()?.identified(i)
    }

    /// Hands a rigid-body model its actuators' effort limits (see
    /// [`super::Law::set_actuator_efforts`]); nothing without one.
    pub(super) fn set_efforts(&mut self, effort: &[f64]) -> Result<()> {
        if let Some(r) = self.rigid.as_mut() {
            crate::check_length("effort", effort, self.pending.len())?;
            r.set_efforts(effort);
        }
        Ok(())
    }

    /// Whether the rigid-body model's last command asked an actuator for
    /// more than its effort (see [`super::Law::saturated`]).
    pub(super) fn saturated(&self) -> bool {
        self.rigid.as_ref().is_some_and(RigidState::saturated)
    }

    /// Why the rigid-body servos' gains are not identified yet (see
    /// [`super::Law::not_identified`]).
    pub(super) fn not_identified(&self) -> Option<super::NotIdentified> {
        self.rigid.as_ref()?.not_identified()
    }

    /// The rigid-body model's joint velocity at the state the next command
    /// acts from (see [`super::Law::rigid_velocity`]).
    pub(super) fn rigid_velocity(&mut self, x_k: &[f64]) -> Option<&[f64]> {
        let r = self.rigid.as_mut()?;
        r.observe(x_k);
        Some(r.acting_velocity())
    }

    /// The step's measured joint velocity, for a rigid-body model (see
    /// [`super::Law::measure_velocity`]).
    pub(super) fn measure_velocity(&mut self, v: &[f64]) -> Result<()> {
        match self.rigid.as_mut() {
            Some(r) => r.measure_velocity(v),
            None => super::invalid(
                "joint velocity",
                f64::NAN,
                "only a rigid-body servo's model reads a measured joint velocity",
            ),
        }
    }

    /// A rigid-body model's step gain of input `i` (see
    /// [`super::Law::rigid_command_gain`]).
    pub(super) fn rigid_command_gain(&self, i: usize) -> Option<f64> {
        Some(self.rigid.as_ref()?.command_gain(i))
    }

    /// The window of the model's online estimate, `None` when it
    /// identifies nothing (see [`super::Law::identifies`]).
    pub(super) fn estimate_window(&self) -> Option<usize> {
        match (&self.model.servo_gain, &self.model.second_order) {
            (Some(ServoGain::Estimate(e)), _) => Some(e.window),
            (_, Some(SecondOrderModel::Identified(e))) => Some(e.window),
            (_, Some(SecondOrderModel::Rigid(r))) => r.identify.map(|e| e.window),
            _ => None,
        }
    }

    /// Whether an estimate identified online has gone twice its window
    /// without a fit accepted (see [`super::Law::estimate_overdue`]).
    pub(super) fn estimate_overdue(&self) -> bool {
        let Some(window) = self.estimate_window() else {
            return false;
        };
        if self.steps <= 2 * window {
            return false;
        }
        let n = self.len();
        match (&self.estimator, &self.second, &self.rigid) {
            (Some(e), _, _) => e.identified().is_none(),
            (_, Some(s), _) => (0..n).any(|i| s.identified(i).is_none()),
            (_, _, Some(r)) => (0..n).any(|i| r.identified(i).is_none()),
            _ => false,
        }
    }

    /// Whether the model is a rigid-body servo's.
    pub(super) fn is_rigid(&self) -> bool {
        self.rigid.is_some()
    }

    /// Whether the rigid-body model follows its substeps (see
    /// [`super::Law::follows_substeps`]).
    pub(super) fn follows_substeps(&self) -> bool {
        self.rigid.as_ref().is_some_and(|r| r.follows_substeps())
    }

    /// The source of the substeps' dynamics (see
    /// [`super::Law::set_dynamics_source`]).
    pub(super) fn set_dynamics_source(
        &mut self,
        source: alloc::boxed::Box<dyn super::ArmDynamics>,
    ) {
        if let Some(r) = self.rigid.as_mut() {
            r.set_source(source);
        }
    }

    /// Hands the rigid-body model the arm's dynamics (see
    /// [`super::Law::set_dynamics`]).
    pub(super) fn set_dynamics(&mut self, mass: &[f64], bias: &[f64]) -> Result<()> {
        match self.rigid.as_mut() {
            Some(r) => r.set_dynamics(mass, bias),
            None => Ok(()),
        }
    }
}

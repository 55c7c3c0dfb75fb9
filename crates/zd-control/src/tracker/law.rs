//! The stepping law every tracker shares: the task error, the velocity term
//! (known or estimated), the formula step with its startup rule, joint or
//! leg limits, and the commit that only happens once a step has succeeded.
//!
//! A tracker supplies the map from task rates to input rates (`J⁺` for a
//! serial arm, `J_IK` for a Stewart platform); everything else is here.

use nalgebra::{Matrix3, Vector3};
use zd_core::{backward_weights, BackwardEstimator, CoreError, History, StabilityPolicy, Stepper};

use super::{rotation_log, Algorithm, Derivative, GainReport, LimitPolicy};
use crate::error::{check_vector, ControlError, Result};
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

/// NI or ZD over a formula, for inputs of length `n`.
#[derive(Clone, Debug)]
pub(crate) struct Law {
    algorithm: Algorithm,
    shape: TaskShape,
    tau: f64,
    h: f64,
    derivative: Derivative,
    stepper: Option<Stepper<Vec<f64>>>,
    velocity: BackwardEstimator<Vec<f64>>,
    rotations: History<Vec<f64>>,
    order: usize,
    gain: GainReport,
}

impl Law {
    /// Checks τ and (for ZD) the gain against the formula's stable range.
    pub fn new(
        algorithm: Algorithm,
        n: usize,
        shape: TaskShape,
        tau: f64,
        h: f64,
        derivative: Derivative,
        stability: StabilityPolicy,
    ) -> Result<Self> {
        if !tau.is_finite() || tau <= 0.0 {
            return Err(ControlError::InvalidConfig {
                field: "tau",
                reason: format!("the sampling gap must be finite and positive, got {tau}"),
            });
        }
        let (stepper, order, gain) = match algorithm {
            Algorithm::Newton => (None, 1, GainReport::newton()),
            Algorithm::Zd(f) => {
                // One analysis serves both checks: the gain range and the
                // root condition (the stepper is then built without repeating it).
                let analysis = f.analyze()?;
                analysis.check_stability(stability)?;
                match analysis.check_gain(h) {
                    // A 0-unstable formula (accepted by opt-in above) has no
                    // stable range; the gain must still be a finite positive gain,
                    // which check_gain tested first.
                    Err(CoreError::UnstableGain { .. }) if !analysis.zero_stable() => {}
                    other => other?,
                }
                (
                    Some(Stepper::with_policy(f, n, StabilityPolicy::AllowUnstable)?),
                    f.order().min(zd_core::MAX_BACKWARD_ORDER),
                    GainReport::from_analysis(&analysis, h)?,
                )
            }
        };
        Ok(Self {
            algorithm,
            shape,
            tau,
            h,
            derivative,
            stepper,
            velocity: BackwardEstimator::new(shape.position_dim, order)?,
            rotations: History::new(9, order),
            order,
            gain,
        })
    }

    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// Where the gain sits in the stability analysis.
    pub fn gain_report(&self) -> GainReport {
        self.gain
    }

    /// Forgets all history.
    pub fn reset(&mut self) {
        if let Some(s) = &mut self.stepper {
            s.reset();
        }
        self.velocity.clear();
        self.rotations.clear();
    }

    /// The first half of a step, at the measured pose `(p, r)`: checks the
    /// desired sample, writes the task error into `e` and the task-rate
    /// command into `u` (see [`Law::task_rate`]); returns the error norms.
    /// Changes nothing.
    pub fn begin(
        &self,
        desired: &PathSample,
        p: &Vector3<f64>,
        r: &Matrix3<f64>,
        e: &mut [f64],
        u: &mut [f64],
    ) -> Result<(f64, f64)> {
        self.check_sample(desired)?;
        let norms = self.task_error(p, r, desired, e);
        self.task_rate(desired, e, u)?;
        Ok(norms)
    }

    /// The second half, once the tracker has mapped `u` to the input-rate
    /// term `τẋ_k`: writes `x_{k+1}` into `next`, applies the limit policy
    /// (`limits(i)` gives input `i`'s bounds, `violation` builds the error
    /// for [`LimitPolicy::Error`]), and only then stores the step. Returns
    /// how many inputs were clamped; on any error nothing is stored.
    #[allow(clippy::too_many_arguments)]
    pub fn finish(
        &mut self,
        x_k: &[f64],
        tau_xdot: &[f64],
        desired: &PathSample,
        next: &mut [f64],
        policy: LimitPolicy,
        limits: impl Fn(usize) -> (Option<f64>, Option<f64>),
        violation: impl FnOnce(usize, f64, f64, f64) -> ControlError,
    ) -> Result<usize> {
        self.predict(x_k, tau_xdot, next)?;
        let clamped = apply_limits(policy, next, limits)
            .map_err(|(i, value, min, max)| violation(i, value, min, max))?;
        self.commit(x_k, desired)?;
        Ok(clamped)
    }

    /// Checks a desired sample for what this law will read of it.
    fn check_sample(&self, s: &PathSample) -> Result<()> {
        let pd = self.shape.position_dim;
        let known = self.derivative == Derivative::Known && self.stepper.is_some();
        check_vector("desired position", &s.position.as_slice()[..pd], pd)?;
        if known {
            check_vector("desired velocity", &s.velocity.as_slice()[..pd], pd)?;
        }
        if self.shape.orientation {
            check_vector("desired rotation", s.rotation.as_slice(), 9)?;
            if known {
                check_vector("desired angular velocity", s.angular_velocity.as_slice(), 3)?;
            }
        }
        Ok(())
    }

    /// The task error `e = [p − p_d; log(R R_dᵀ)]` into `e`, returning the
    /// norms of its position and orientation parts.
    pub fn task_error(
        &self,
        p: &Vector3<f64>,
        r: &Matrix3<f64>,
        desired: &PathSample,
        e: &mut [f64],
    ) -> (f64, f64) {
        task_error(self.shape, p, r, desired, e)
    }

    /// The task-rate command `u` the input map is applied to: `−e` for NI
    /// (one Newton step), `τ·ẋ_d − h·e` for ZD with `τ·ẋ_d` known or estimated.
    fn task_rate(&self, desired: &PathSample, e: &[f64], u: &mut [f64]) -> Result<()> {
        let (pd, m) = (self.shape.position_dim, self.shape.dim());
        if self.stepper.is_none() {
            for (ui, ei) in u[..m].iter_mut().zip(e) {
                *ui = -ei;
            }
            return Ok(());
        }
        match self.derivative {
            Derivative::Known => {
                for (ui, v) in u[..pd].iter_mut().zip(desired.velocity.iter()) {
                    *ui = self.tau * v;
                }
                if self.shape.orientation {
                    for (ui, w) in u[pd..pd + 3]
                        .iter_mut()
                        .zip(desired.angular_velocity.iter())
                    {
                        *ui = self.tau * w;
                    }
                }
            }
            Derivative::Unknown => {
                self.velocity
                    .estimate_next(&desired.position.as_slice()[..pd], &mut u[..pd])?;
                if self.shape.orientation {
                    let w = estimate_tau_omega(&self.rotations, self.order, &desired.rotation)?;
                    u[pd..pd + 3].copy_from_slice(w.as_slice());
                }
            }
        }
        for (ui, ei) in u[..m].iter_mut().zip(e) {
            *ui -= self.h * ei;
        }
        Ok(())
    }

    /// `x_{k+1}` from `x_k` and the input-rate term `τẋ_k` (NI: `x_k + τẋ_k`;
    /// ZD: the formula with its startup rule). Changes nothing.
    fn predict(&self, x_k: &[f64], tau_xdot: &[f64], next: &mut [f64]) -> Result<()> {
        match &self.stepper {
            None => {
                for ((o, &x), &d) in next.iter_mut().zip(x_k).zip(tau_xdot) {
                    *o = x + d;
                }
                if let Some(index) = next.iter().position(|v| !v.is_finite()) {
                    return Err(CoreError::Diverged { index }.into());
                }
            }
            // The stepper checks its inputs and its result.
            Some(s) => {
                s.predict(x_k, tau_xdot, next)?;
            }
        }
        Ok(())
    }

    /// Stores `x_k` and the desired sample once the step has succeeded.
    fn commit(&mut self, x_k: &[f64], desired: &PathSample) -> Result<()> {
        if let Some(s) = &mut self.stepper {
            s.commit(x_k)?;
            if self.derivative == Derivative::Unknown {
                self.velocity
                    .push(&desired.position.as_slice()[..self.shape.position_dim])?;
                if self.shape.orientation {
                    self.rotations.push(desired.rotation.as_slice())?;
                }
            }
        }
        Ok(())
    }
}

/// `e = [p − p_d; log(R R_dᵀ)]` into `e`; returns the two parts' norms.
fn task_error(
    shape: TaskShape,
    p: &Vector3<f64>,
    r: &Matrix3<f64>,
    desired: &PathSample,
    e: &mut [f64],
) -> (f64, f64) {
    let pd = shape.position_dim;
    for i in 0..pd {
        e[i] = p[i] - desired.position[i];
    }
    let position = e[..pd].iter().map(|v| v * v).sum::<f64>().sqrt();
    if !shape.orientation {
        return (position, 0.0);
    }
    let w = rotation_log(&(r * desired.rotation.transpose()));
    e[pd..pd + 3].copy_from_slice(w.as_slice());
    (position, w.norm())
}

/// Applies a limit policy to a command: returns how many entries were
/// clamped, or the first violation under [`LimitPolicy::Error`] as
/// `(index, value, min, max)`.
fn apply_limits(
    policy: LimitPolicy,
    command: &mut [f64],
    limits: impl Fn(usize) -> (Option<f64>, Option<f64>),
) -> std::result::Result<usize, (usize, f64, f64, f64)> {
    if policy == LimitPolicy::Ignore {
        return Ok(0);
    }
    let mut clamped = 0;
    for (i, v) in command.iter_mut().enumerate() {
        let (lo, hi) = limits(i);
        let (lo_v, hi_v) = (lo.unwrap_or(f64::NEG_INFINITY), hi.unwrap_or(f64::INFINITY));
        if *v >= lo_v && *v <= hi_v {
            continue;
        }
        if policy == LimitPolicy::Error {
            return Err((i, *v, lo_v, hi_v));
        }
        *v = v.clamp(lo_v, hi_v);
        clamped += 1;
    }
    Ok(clamped)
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

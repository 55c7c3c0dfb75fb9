//! The stepping law every tracker shares: the task error, the velocity term
//! (known or estimated), the formula step with its startup rule, joint or
//! leg limits, and the commit that only happens once a step has succeeded.
//!
//! A tracker supplies the map from task rates to input rates (`J⁺` for a
//! serial arm, `J_IK` for a Stewart platform); everything else is here.

use nalgebra::{Matrix3, Vector3};
use zd_core::{backward_weights, BackwardEstimator, History, StabilityPolicy};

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

/// The task side of the one ZD law ([`zd_core::Law`]): the task error,
/// the feed-forward (known from the sample, or estimated from past samples
/// with the orientation on the log chart), and the limits with their
/// policy, for inputs of length `n`.
#[derive(Clone, Debug)]
pub(crate) struct Law {
    algorithm: Algorithm,
    shape: TaskShape,
    tau: f64,
    derivative: Derivative,
    core: zd_core::Law,
    velocity: BackwardEstimator<Vec<f64>>,
    rotations: History<Vec<f64>>,
    /// `τ·ẋ_d` of the current step (the feed-forward), task-sized.
    feed_forward: [f64; 6],
    limits: Vec<(f64, f64)>,
    policy: LimitPolicy,
}

/// What builds a [`Law`]: the algorithm and its gain, the task, the inputs' limits.
pub(crate) struct LawSpec {
    pub algorithm: Algorithm,
    pub shape: TaskShape,
    pub tau: f64,
    pub h: f64,
    pub derivative: Derivative,
    pub stability: StabilityPolicy,
    /// `(lower, upper)` per input, ±∞ where there is none.
    pub limits: Vec<(f64, f64)>,
    pub policy: LimitPolicy,
}

impl Law {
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
            Algorithm::Newton => zd_core::Law::newton(n)?,
            Algorithm::Zd(f) => zd_core::Law::zd(f, n, spec.h, spec.stability)?,
        };
        let order = core.estimate_order();
        Ok(Self {
            algorithm: spec.algorithm,
            shape: spec.shape,
            tau,
            derivative: spec.derivative,
            velocity: BackwardEstimator::new(spec.shape.position_dim, order)?,
            rotations: History::new(9, order),
            feed_forward: [0.0; 6],
            core,
            limits: spec.limits,
            policy: spec.policy,
        })
    }

    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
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
        self.check_sample(desired)?;
        let norms = self.task_error(p, r, desired, e);
        let m = self.shape.dim();
        if !self.core.is_newton() {
            self.feed_forward(desired)?;
        }
        self.core
            .rate(&e[..m], &self.feed_forward[..m], &mut u[..m]);
        Ok(norms)
    }

    /// The second half, once the tracker has mapped `u` to the input-rate
    /// term `τẋ_k`: writes `x_{k+1}` into `next` under the limit policy,
    /// and only then stores the step. Returns how many inputs were clamped;
    /// on any error nothing is stored, and a limit violation is
    /// [`zd_core::CoreError::LimitViolation`] (the tracker names the input).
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
    fn check_sample(&self, s: &PathSample) -> Result<()> {
        let pd = self.shape.position_dim;
        let known = self.derivative == Derivative::Known && !self.core.is_newton();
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

    /// The feed-forward `τ·ẋ_d` of this step, known or estimated.
    fn feed_forward(&mut self, desired: &PathSample) -> Result<()> {
        let pd = self.shape.position_dim;
        let ff = &mut self.feed_forward;
        match self.derivative {
            Derivative::Known => {
                for (f, v) in ff[..pd].iter_mut().zip(desired.velocity.iter()) {
                    *f = self.tau * v;
                }
                if self.shape.orientation {
                    for (f, w) in ff[pd..pd + 3]
                        .iter_mut()
                        .zip(desired.angular_velocity.iter())
                    {
                        *f = self.tau * w;
                    }
                }
            }
            Derivative::Estimated => {
                self.velocity
                    .estimate_next(&desired.position.as_slice()[..pd], &mut ff[..pd])?;
                if self.shape.orientation {
                    let order = self.core.estimate_order();
                    let w = estimate_tau_omega(&self.rotations, order, &desired.rotation)?;
                    ff[pd..pd + 3].copy_from_slice(w.as_slice());
                }
            }
        }
        Ok(())
    }

    /// Stores `x_k` and the desired sample once the step has succeeded.
    fn commit(&mut self, x_k: &[f64], desired: &PathSample) -> Result<()> {
        self.core.commit(x_k)?;
        if !self.core.is_newton() && self.derivative == Derivative::Estimated {
            self.velocity
                .push(&desired.position.as_slice()[..self.shape.position_dim])?;
            if self.shape.orientation {
                self.rotations.push(desired.rotation.as_slice())?;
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

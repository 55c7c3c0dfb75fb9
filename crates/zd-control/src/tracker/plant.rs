//! One tracker over any plant: the law (task side in `law.rs`, core in
//! `zd_core::Law`) with a [`Plant`] that says what is measured, maps task
//! rates to input rates and gives the limits. [`SerialArm`](super::SerialArm)
//! and [`StewartPlatform`](super::StewartPlatform) are the shipped plants; an
//! outside plant (a user's robot, a simulator's model) implements the trait
//! and reuses the law.

use nalgebra::{Matrix3, Vector3};
use zd_core::{ActuatorModel, CoreError, InputName, MotionLimits, StabilityPolicy};
use zd_kinematics::Task;

use super::bounds::{BoundSolver, Bounded};
use super::health::{HealthWatch, WatchConfig};
use super::law::{LawSpec, TaskLaw, TaskShape};
use super::{
    Algorithm, Derivative, GainReport, LimitPolicy, StepInfo, Tracker, TrackerReport, TrackerStats,
};
use crate::error::{ControlError, Result};
use crate::path::PathSample;

/// The effector's pose a plant measured.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Measured {
    /// Position (base frame).
    pub position: Vector3<f64>,
    /// Rotation (base frame).
    pub rotation: Matrix3<f64>,
}

/// What a plant's input map did.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MapInfo {
    /// Whether damping engaged.
    pub damped: bool,
    /// The smallest singular value it judged (unit-free; `∞` when the map
    /// is not a solve).
    pub sigma_min: f64,
    /// Whether the null-space objectives' step was scaled down to the
    /// joints' rate caps ([`crate::Redundancy::RATE_CAP`]).
    pub objectives_capped: bool,
}

/// What a tracker needs of the robot it drives.
pub trait Plant {
    /// Length of the input vector (joints, legs).
    fn input_dim(&self) -> usize;
    /// The task space.
    fn task(&self) -> Task;
    /// `(lower, upper)` per input, ±∞ where there is none.
    fn limits(&self) -> Vec<(f64, f64)>;
    /// The velocity limit per input (rad/s or m/s), +∞ where there is none
    /// (none by default).
    fn velocity_limits(&self) -> Vec<f64> {
        vec![f64::INFINITY; self.input_dim()]
    }
    /// The effort limit per input (N·m or N), +∞ where there is none (none
    /// by default): what a rigid-body servo's model checks its commands'
    /// torques against.
    fn efforts(&self) -> Vec<f64> {
        vec![f64::INFINITY; self.input_dim()]
    }
    /// The null-space objectives on, in words (none by default).
    fn objectives(&self) -> String {
        String::new()
    }
    /// Names of the input `x_k` and of the output `x_{k+1}` in messages.
    fn io_names(&self) -> (&'static str, &'static str) {
        ("x_k", "x_next")
    }
    /// Measures the effector at input `x` and readies the input map there.
    ///
    /// # Errors
    /// The plant's own (kinematics, a failed measurement).
    fn measure(&mut self, x: &[f64]) -> Result<Measured>;
    /// The effector at input `x`, without readying the map.
    ///
    /// # Errors
    /// As [`Plant::measure`].
    fn pose_at(&mut self, x: &[f64]) -> Result<Measured>;
    /// `τẋ := M u` at the last measurement (`J⁺` for an arm, `J_IK` for a
    /// platform); `u` is the task-sized rate command, which the map may
    /// rescale in place.
    ///
    /// # Errors
    /// A singular map without damping, and the like.
    fn map(&mut self, u: &mut [f64], tau_xdot: &mut [f64]) -> Result<MapInfo>;
    /// Input `index` by name, for errors and warnings (`input 3` by
    /// default; a joint's name, a leg's number).
    fn input(&self, index: usize) -> InputName {
        InputName::Index(index)
    }
    /// The step from `measured` succeeded (a plant that warm-starts its
    /// measurement keeps it). Nothing by default.
    fn accept(&mut self, measured: &Measured) {
        let _ = measured;
    }
    /// The task rows of the input map at the last measurement, row-major
    /// `task × inputs`, in the units [`Plant::map`] left `u` in: what the
    /// step's QP keeps (bounds as constraints). `None` (the default): the
    /// task takes every input, so a bound that acts breaks it.
    fn task_rows(&self) -> Option<&[f64]> {
        None
    }
    /// How many rows [`Plant::constraint_rows`] may add at most (0, the
    /// default: none; the tracker then sizes no room for them).
    fn constraint_capacity(&self) -> usize {
        0
    }
    /// Rows `a·(x_{k+1} − x_k) ≥ b` on the step's targets from input `x`
    /// (the state the law steps from) that the step's QP keeps beside its
    /// bounds: a serial arm's collision pairs within their influence
    /// distance, or within `reach` when that is farther
    /// (docs/collision.md). Returns the smallest distance among
    /// them with its tag, `None` when nothing is near. Called only when
    /// [`Plant::constraint_capacity`] is not 0.
    ///
    /// # Errors
    /// The plant's own (kinematics at `x`).
    fn constraint_rows(
        &mut self,
        x: &[f64],
        tau: f64,
        reach: f64,
        rows: &mut super::ConstraintRows,
    ) -> Result<Option<(usize, f64)>> {
        let _ = (x, tau, reach);
        rows.clear();
        Ok(None)
    }
    /// How far [`Plant::constraint_rows`] must look (its `reach`) for a
    /// step from `x` to `x_next` that moves the plant's shapes farther than
    /// its rows' band (a pair beyond the influence distance could cross it
    /// unseen); 0 when the step stays within it. 0 by default.
    fn constraint_reach(&self, x: &[f64], x_next: &[f64]) -> f64 {
        let _ = (x, x_next);
        0.0
    }
    /// After the step's QP, the rows checked at its command `x_next` (from
    /// `x`): where a row's value came out below its first-order prediction
    /// `level + a·Δx`, the plant raises that row's bound by the difference
    /// (a second-order correction). Whether a raised row is broken by the
    /// command (the QP is then solved once more). None by default.
    ///
    /// # Errors
    /// The plant's own (kinematics at `x_next`).
    fn constraint_recheck(
        &mut self,
        x: &[f64],
        x_next: &[f64],
        rows: &mut super::ConstraintRows,
    ) -> Result<bool> {
        let _ = (x, x_next, rows);
        Ok(false)
    }
    /// The two names of the row tagged `tag` (a collision pair's links or
    /// obstacles), when it has them.
    fn constraint_pair(&self, tag: usize) -> Option<(String, String)> {
        let _ = tag;
        None
    }
    /// The distance a plant's rows keep (a serial arm's `d_safe`), when it
    /// has rows.
    fn constraint_floor(&self) -> Option<f64> {
        None
    }
    /// The words for the row tagged `tag` (a collision pair: `"panda_hand"
    /// and "box"`).
    fn constraint_name(&self, tag: usize) -> String {
        match self.constraint_pair(tag) {
            Some((a, b)) => format!("{a:?} and {b:?}"),
            None => format!("constraint {tag}"),
        }
    }
    /// The world moves on to time `t` (s) before the step at `t`: a serial
    /// arm moves its obstacles along their paths. Nothing by default.
    ///
    /// # Errors
    /// As the plant's (an obstacle path's sample that is not finite).
    fn advance(&mut self, t: f64) -> Result<()> {
        let _ = t;
        Ok(())
    }
    /// The tracker forgot its history ([`ZdTracker::reset`]): a plant
    /// that keeps something from the first step forgets it too. Nothing by
    /// default.
    fn reset(&mut self) {}
    /// Whether the plant has rigid-body dynamics ([`Plant::dynamics`]), as
    /// a law whose model is a rigid-body servo needs.
    ///
    /// # Errors
    /// Why not (by default: it has none).
    fn check_dynamics(&self) -> Result<()> {
        Err(ControlError::InvalidConfig {
            field: "servo",
            reason: "a rigid-body servo needs a plant with dynamics (a URDF arm with inertials)"
                .into(),
        })
    }
    /// The mass matrix `M(x)` (inputs × inputs, row-major) and the bias
    /// forces `b(x, v)` under `gravity` (base frame) at the input `x` of
    /// the last [`Plant::measure`], for a law whose model is a rigid-body
    /// servo.
    ///
    /// # Errors
    /// As [`Plant::check_dynamics`]; the dynamics' own.
    fn dynamics(
        &mut self,
        v: &[f64],
        gravity: &[f64; 3],
        mass: &mut [f64],
        bias: &mut [f64],
    ) -> Result<()> {
        let _ = (v, gravity, mass, bias);
        self.check_dynamics()
    }
    /// The dynamics at any state under `gravity`, for a rigid-body model
    /// that follows them through its substeps
    /// ([`zd_core::RigidPd::follow_substeps`]); `None` (the default): the
    /// plant cannot give them.
    fn dynamics_source(&self, gravity: [f64; 3]) -> Option<Box<dyn zd_core::ArmDynamics>> {
        let _ = gravity;
        None
    }
}

/// What a tracker hands a rigid-body servo's model each step.
#[derive(Clone, Debug)]
struct DynamicsBuffers {
    gravity: [f64; 3],
    /// The inputs' velocity limits (the gap bound's).
    velocity_limits: Vec<f64>,
    /// The inputs' ranges (which cap the gap bound).
    ranges: Vec<(f64, f64)>,
    velocity: Vec<f64>,
    mass: Vec<f64>,
    bias: Vec<f64>,
}

/// The law's settings, whatever the plant.
///
/// ```
/// use zd_control::{Derivative, LawConfig, LimitPolicy};
/// let c = LawConfig::default().with_tau(0.002).with_derivative(Derivative::Estimated);
/// assert_eq!((c.algorithm.name(), c.tau, c.h), ("ZD-III", 0.002, 0.1));
/// assert_eq!(c.limits, LimitPolicy::Clamp);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct LawConfig {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Sampling gap τ (s).
    pub tau: f64,
    /// Gain `h = λτ` (ZD only), checked against the formula's stable range.
    pub h: f64,
    /// Desired-path derivative known or estimated; `None` (the default)
    /// follows the path: known when its samples say their velocity is the
    /// path's own ([`PathSample::velocity_known`]), estimated otherwise.
    pub derivative: Option<Derivative>,
    /// Whether a 0-unstable user formula is accepted.
    pub stability: StabilityPolicy,
    /// What to do at the inputs' limits.
    pub limits: LimitPolicy,
    /// Accept a task with more rows than the plant has inputs (least squares).
    pub underactuated: bool,
    /// What the law knows of the plant between its command and the next
    /// measurement (docs/real-plants.md; default: a plant that reaches each
    /// command).
    pub model: ActuatorModel,
    /// What the health watch is told of the task (docs/reliability.md,
    /// "The health watch").
    pub watch: WatchConfig,
}

impl Default for LawConfig {
    /// ZD-III at 1 kHz (τ = 1 ms), `h = 0.1`, the derivative following the
    /// path, 0-stable formulas only, limits clamped, no underactuated task.
    fn default() -> Self {
        Self::new(
            Algorithm::Zd(zd3()),
            zd_core::DEFAULT_TAU,
            zd_core::DEFAULT_H,
        )
    }
}

/// Checks a position margin: finite, at least 0, and less than half of
/// every finite range.
/// The step's QP for a plant's own rows alone (boxes free), when it has
/// room for some.
fn constraint_solver<P: Plant>(plant: &P) -> Option<Box<BoundSolver>> {
    let capacity = plant.constraint_capacity();
    (capacity > 0).then(|| {
        let (n, m) = (plant.input_dim(), plant.task().dim());
        Box::new(BoundSolver::new(n, m, 0.0, capacity, false))
    })
}

fn check_margin(margin: f64, limits: &[(f64, f64)], name: impl Fn(usize) -> String) -> Result<()> {
    let widths = limits.iter().map(|(lo, hi)| hi - lo);
    if let Some(i) = widths.clone().position(|w| w == 0.0) {
        return Err(ControlError::InvalidConfig {
            field: "limits.policy",
            reason: format!(
                "{} is locked (lower = upper = {}): the QP has no range to move it in; widen its limits or make it a fixed joint",
                name(i),
                limits[i].0
            ),
        });
    }
    let narrowest = widths.fold(f64::INFINITY, f64::min);
    if !margin.is_finite() || margin < 0.0 || 2.0 * margin >= narrowest {
        return Err(ControlError::InvalidConfig {
            field: "position_margin",
            reason: format!(
                "must be finite, at least 0 and under half the narrowest range ({narrowest}), got {margin}"
            ),
        });
    }
    Ok(())
}

/// The tracker's health watch: the command gap bounded per input where the
/// inputs have velocity limits (each step for a rigid-body servo, whose
/// gain per step changes with the state), the measurement compared with the
/// law's prediction of it where the law predicts no latency.
fn watch<P: Plant>(
    plant: &P,
    law: &TaskLaw,
    config: &LawConfig,
    rigid: bool,
) -> Result<HealthWatch> {
    config.watch.check()?;
    let n = plant.input_dim();
    let health = HealthWatch::new(config.tau, config.watch);
    let health = if rigid {
        health.with_gap_limit_per_step(n)
    } else {
        health.with_gap_limit(gap_limit(plant, law, config.tau))
    };
    Ok(if law.lead() == 0 {
        health.predicting(n)
    } else {
        health
    })
}

/// The bound on a command's gap per input: never wider than the input's
/// range (a command further from the measurement than the whole range is
/// never needed), and for a law that inverts a servo gain with a velocity
/// limit [`super::health::GAP_FACTOR`]`·v·τ/k_p`, `k_p` the smallest gain
/// it may invert ([`zd_core::Law::smallest_inverted_gain`]). (The paper's
/// law has no tighter bound: through a servo that sags under gravity its
/// commands stand the sag away from the arm.)
fn gap_limit<P: Plant>(plant: &P, law: &TaskLaw, tau: f64) -> Vec<f64> {
    let kp = law.smallest_inverted_gain();
    plant
        .velocity_limits()
        .iter()
        .zip(plant.limits())
        .map(|(v, range)| {
            let limit = kp.map_or(f64::INFINITY, |kp| super::health::GAP_FACTOR * v * tau / kp);
            capped_gap(limit, range)
        })
        .collect()
}

/// A gap bound no wider than the input's range.
fn capped_gap(limit: f64, (lo, hi): (f64, f64)) -> f64 {
    let width = hi - lo;
    if width.is_finite() && width > 0.0 {
        limit.min(width)
    } else {
        limit
    }
}

/// A value of the tracker's own (the rigid-body model's predicted velocity,
/// the dynamics there) that is not finite: the model's state diverged, a
/// divergence of the loop rather than a bad input.
fn model_diverged(e: ControlError) -> ControlError {
    match e {
        ControlError::Input(zd_core::InputError::NotFinite { what, .. }) => {
            ControlError::Diverging {
                error: f64::NAN,
                gap: f64::NAN,
                cause: crate::error::DivergingCause::ModelState { what },
            }
        }
        e => e,
    }
}

/// The paper's ZD-III formula, the default algorithm.
pub(crate) fn zd3() -> zd_core::Formula {
    zd_core::CATALOGUE[2].formula()
}

impl LawConfig {
    /// The algorithm at `tau` with gain `h`; the derivative following the
    /// path, 0-stable formulas only, limits clamped, no underactuated task.
    pub fn new(algorithm: Algorithm, tau: f64, h: f64) -> Self {
        Self {
            algorithm,
            tau,
            h,
            derivative: None,
            stability: StabilityPolicy::RequireZeroStable,
            limits: LimitPolicy::Clamp,
            underactuated: false,
            model: ActuatorModel::default(),
            watch: WatchConfig::default(),
        }
    }

    /// With the derivative known or estimated, whatever the path says.
    #[must_use]
    pub fn with_derivative(mut self, derivative: Derivative) -> Self {
        self.derivative = Some(derivative);
        self
    }

    /// With this derivative mode, `None` following the path.
    #[must_use]
    pub fn with_derivative_option(mut self, derivative: Option<Derivative>) -> Self {
        self.derivative = derivative;
        self
    }
}

zd_core::with_setters!(LawConfig {
    /// With this algorithm.
    with_algorithm: algorithm: Algorithm,
    /// With this sampling gap τ (s).
    with_tau: tau: f64,
    /// With this gain `h`.
    with_h: h: f64,
    /// With this stability policy.
    with_stability: stability: StabilityPolicy,
    /// With this limit policy.
    with_limits: limits: LimitPolicy,
    /// Accepting (or not) a task with more rows than inputs.
    with_underactuated: underactuated: bool,
    /// Knowing this much of the plant.
    with_model: model: ActuatorModel,
    /// With this health watch's tolerance and time to end a loop.
    with_watch: watch: WatchConfig,
});

/// The law's builder methods on a settings type with a `law: LawConfig`
/// field, each forwarded to [`LawConfig`]'s (the one builder of a law's
/// options).
macro_rules! law_setters {
    ($ty:ty) => {
        impl $ty {
            /// With this algorithm.
            #[must_use]
            pub fn with_algorithm(mut self, algorithm: Algorithm) -> Self {
                self.law = self.law.with_algorithm(algorithm);
                self
            }
            /// With this sampling gap τ (s).
            #[must_use]
            pub fn with_tau(mut self, tau: f64) -> Self {
                self.law = self.law.with_tau(tau);
                self
            }
            /// With this gain `h`.
            #[must_use]
            pub fn with_h(mut self, h: f64) -> Self {
                self.law = self.law.with_h(h);
                self
            }
            /// With the derivative known or estimated, whatever the path says.
            #[must_use]
            pub fn with_derivative(mut self, derivative: $crate::Derivative) -> Self {
                self.law = self.law.with_derivative(derivative);
                self
            }
            /// With this stability policy.
            #[must_use]
            pub fn with_stability(mut self, stability: zd_core::StabilityPolicy) -> Self {
                self.law = self.law.with_stability(stability);
                self
            }
            /// Accepting (or not) a task with more rows than inputs.
            #[must_use]
            pub fn with_underactuated(mut self, underactuated: bool) -> Self {
                self.law = self.law.with_underactuated(underactuated);
                self
            }
            /// Knowing this much of the actuator.
            #[must_use]
            pub fn with_model(mut self, model: zd_core::ActuatorModel) -> Self {
                self.law = self.law.with_model(model);
                self
            }
            /// With this health watch's tolerance and time to end a loop.
            #[must_use]
            pub fn with_watch(mut self, watch: $crate::tracker::WatchConfig) -> Self {
                self.law = self.law.with_watch(watch);
                self
            }
        }
    };
}
pub(crate) use law_setters;

/// A look-ahead tracker over a plant: during `[t_k, t_{k+1})` it computes
/// `x_{k+1}` from the desired sample at `t_k`, the measured `x_k` and its
/// own history. Built once; a step does not allocate (for the shipped plants).
#[derive(Clone, Debug)]
pub struct ZdTracker<P> {
    plant: P,
    law: TaskLaw,
    tau: f64,
    e: [f64; 6],
    u: [f64; 6],
    xdot: Vec<f64>,
    /// The state a command will act on, with latency in the law's model.
    predicted: Vec<f64>,
    stats: TrackerStats,
    health: HealthWatch,
    /// The per-step QP, with bounds as constraints (boxed: the tracker
    /// stays small for the steps that have none).
    bounds: Option<Box<BoundSolver>>,
    /// The arm's dynamics for a rigid-body servo's model, when the law has one.
    dynamics: Option<Box<DynamicsBuffers>>,
    /// Whether the law identifies its servo online (the watch then looks
    /// for a fit not accepted in time).
    identifies: bool,
    /// Whether `bounds` are the default of a tracker with null-space
    /// objectives (the joints' positions alone), which motion limits given
    /// later replace.
    default_bounds: bool,
    /// `identifies || dynamics.is_some()`, kept as one flag: the test of
    /// the two on every step costs 7 instructions an update (callgrind).
    watches_model: bool,
}

impl<P: Plant> ZdTracker<P> {
    /// A tracker for `plant`.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] for a bad τ or a plant without inputs;
    /// [`ControlError::Underactuated`] for a task with more rows than
    /// inputs without the opt-in; the gain and formula errors of
    /// [`zd_core::Law::zd`].
    pub fn with_plant(plant: P, config: LawConfig) -> Result<Self> {
        let (n, task) = (plant.input_dim(), plant.task());
        if n == 0 {
            return Err(ControlError::InvalidConfig {
                field: "chain",
                reason: "the chain has no actuated joints".into(),
            });
        }
        if n < task.dim() && !config.underactuated {
            return Err(ControlError::Underactuated {
                task: task.name(),
                rows: task.dim(),
                joints: n,
            });
        }
        let mut law = TaskLaw::new(LawSpec {
            algorithm: config.algorithm,
            shape: TaskShape {
                position_dim: task.position_dim(),
                orientation: task == Task::Pose,
            },
            tau: config.tau,
            h: config.h,
            derivative: config.derivative,
            stability: config.stability,
            limits: plant.limits(),
            policy: config.limits,
            model: config.model.clone(),
        })?;
        let identifies = law.identifies();
        let dynamics = match law.rigid_gravity() {
            Some(gravity) => {
                plant.check_dynamics()?;
                law.set_actuator_efforts(&plant.efforts())?;
                if law.follows_substeps() {
                    let source = plant.dynamics_source(gravity).ok_or_else(|| {
                        ControlError::InvalidConfig {
                            field: "servo.follow_substeps",
                            reason: "this plant cannot evaluate its dynamics along the step".into(),
                        }
                    })?;
                    law.set_dynamics_source(source);
                }
                Some(Box::new(DynamicsBuffers {
                    gravity,
                    velocity_limits: plant.velocity_limits(),
                    ranges: plant.limits(),
                    velocity: vec![0.0; n],
                    mass: vec![0.0; n * n],
                    bias: vec![0.0; n],
                }))
            }
            None => None,
        };
        // A rigid-body servo's gain per step changes with the state: its
        // gap bound is set each step (`ZdTracker::bound_rigid_gap`).
        let health = watch(&plant, &law, &config, dynamics.is_some())?;
        let bounds = constraint_solver(&plant);
        Ok(Self {
            plant,
            law,
            tau: config.tau,
            e: [0.0; 6],
            u: [0.0; 6],
            xdot: vec![0.0; n],
            predicted: vec![0.0; n],
            stats: TrackerStats::new(),
            health,
            bounds,
            default_bounds: false,
            identifies,
            watches_model: identifies || dynamics.is_some(),
            dynamics,
        })
    }

    /// The same tracker with velocity, acceleration and jerk limits on the
    /// commands it returns (docs/real-plants.md, "Command limits"); a step
    /// whose command they change says so in [`StepInfo::limited`].
    ///
    /// # Errors
    /// [`ControlError::Core`] for limits of the wrong length or not positive.
    ///
    /// Under [`zd_core::MotionPolicy::Qp`] the limits, with the inputs'
    /// position limits kept `limits.position_margin` inside, are the
    /// constraints of one small QP per step that keeps the task first
    /// (docs/redundancy.md); no clamp comes after it.
    pub fn with_motion_limits(mut self, limits: &MotionLimits) -> Result<Self> {
        if std::mem::take(&mut self.default_bounds) {
            self.bounds = constraint_solver(&self.plant);
            self.law.set_limit_policy(LimitPolicy::Clamp);
        }
        self.law.set_motion_limits(limits, self.tau)?;
        if limits.policy == zd_core::MotionPolicy::Qp {
            let margin = limits.position_margin;
            check_margin(margin, &self.plant.limits(), |i| {
                self.plant.input(i).to_string()
            })?;
            let (n, m) = (self.plant.input_dim(), self.plant.task().dim());
            let capacity = self.plant.constraint_capacity();
            self.bounds = Some(Box::new(BoundSolver::new(n, m, margin, capacity, true)));
            self.law.limits_as_constraints();
        }
        Ok(self)
    }

    /// The joints' position limits as the constraints of the step's QP, as
    /// the default of a tracker with null-space objectives (see
    /// [`crate::SerialTracker::new`]).
    pub(crate) fn with_default_bounds(self) -> Result<Self> {
        let n = self.plant.input_dim();
        let none = MotionLimits::none(n, zd_core::MotionPolicy::Qp);
        let mut t = self.with_motion_limits(&none)?;
        t.default_bounds = true;
        Ok(t)
    }

    /// Whether the step's QP is the default of a tracker with null-space
    /// objectives (the joints' positions as its constraints, no motion
    /// limits given).
    pub fn default_bounds(&self) -> bool {
        self.default_bounds
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// Counters so far.
    pub fn stats(&self) -> TrackerStats {
        self.stats
    }

    /// How far the arm's measured motion misses the law's prediction of it,
    /// systematically, as a share of the predicted motion per step (see
    /// [`super::HealthFlags::inexact`]; docs/reliability.md, "The health
    /// watch"); `None` for a law told of a latency, or before any motion.
    pub fn model_miss(&self) -> Option<f64> {
        self.health.model_miss()
    }

    /// Forgets the history (the next step starts with Euler and fresh estimates).
    pub fn reset(&mut self) {
        self.law.reset();
        self.plant.reset();
        if let Some(b) = self.bounds.as_mut() {
            b.reset();
        }
        self.stats = TrackerStats::new();
        self.health.reset();
    }

    /// The effector's pose at input `x` (uses the tracker's workspace; no
    /// allocation).
    ///
    /// # Errors
    /// As [`Plant::pose_at`].
    pub fn tip_pose(&mut self, x: &[f64]) -> Result<Measured> {
        self.plant.pose_at(x)
    }

    /// The task error at input `x` against a desired sample:
    /// `(‖p − p_d‖, ‖log(R R_dᵀ)‖)` (the second is 0 unless the task is a
    /// pose; against the held orientation when the sample has none).
    ///
    /// # Errors
    /// As [`Plant::pose_at`].
    pub fn task_error(&mut self, x: &[f64], desired: &PathSample) -> Result<(f64, f64)> {
        let (_, p, o) = self.pose_and_error(x, desired)?;
        Ok((p, o))
    }

    /// The effector's pose at input `x` and the task error there, from one
    /// forward kinematics.
    ///
    /// # Errors
    /// As [`Plant::pose_at`].
    pub fn pose_and_error(
        &mut self,
        x: &[f64],
        desired: &PathSample,
    ) -> Result<(Measured, f64, f64)> {
        let m = self.plant.pose_at(x)?;
        let mut e = [0.0; 6];
        let (p, o) = self
            .law
            .task_error(&m.position, &m.rotation, desired, &mut e);
        Ok((m, p, o))
    }

    /// One real-time update: from the desired sample at `t_k` and the
    /// measured input `x_k`, writes `x_{k+1}` into `x_next`.
    ///
    /// With a latency of `L` steps in the law's model
    /// ([`LawConfig::model`]), give the desired sample at `t_{k+L}`
    /// ([`Tracker::lead_steps`]): the law steps from the state its command
    /// will act on, predicted from `x_k` and the commands in flight. DIK
    /// ([`Algorithm::NextSample`]) reads the sample one step further ahead.
    ///
    /// # Errors
    /// [`zd_core::InputError::DimensionMismatch`] / [`zd_core::InputError::NotFinite`] for
    /// bad inputs, the plant's limit error under [`LimitPolicy::Error`], and
    /// the plant's and the law's errors. In every error case the tracker's
    /// state is unchanged.
    pub fn step(
        &mut self,
        desired: &PathSample,
        x_k: &[f64],
        x_next: &mut [f64],
    ) -> Result<StepInfo> {
        self.check_io(x_k, x_next)?;
        if self.law.lead() == 0 {
            let measured = self.plant.measure(x_k)?;
            self.update_from(desired, [x_k, x_k], &measured, x_next)
        } else {
            let mut predicted = std::mem::take(&mut self.predicted);
            let result = self.step_predicted(desired, x_k, &mut predicted, x_next);
            self.predicted = predicted;
            result
        }
    }

    /// [`ZdTracker::step`] from the state predicted across the latency.
    fn step_predicted(
        &mut self,
        desired: &PathSample,
        x_k: &[f64],
        predicted: &mut [f64],
        x_next: &mut [f64],
    ) -> Result<StepInfo> {
        self.law.predict_state(x_k, predicted)?;
        let measured = self.plant.measure(predicted)?;
        self.update_from(desired, [predicted, x_k], &measured, x_next)
    }

    /// Checks the lengths of `x_k` and `x_next` and that `x_k` is finite.
    pub(crate) fn check_io(&self, x_k: &[f64], x_next: &[f64]) -> Result<()> {
        let n = self.plant.input_dim();
        let (input, output) = self.plant.io_names();
        zd_core::check_input(input, x_k, n)?;
        Ok(zd_core::check_length(output, x_next, n)?)
    }

    /// The update from a pose already measured at `x_k` (the plant's map
    /// readied there; `x_k` and `x_next` checked), `[x_k, measurement]`: the
    /// state the law steps from (a prediction across a latency) and the
    /// input measured, from which the watch bounds the command's gap.
    pub(crate) fn update_from(
        &mut self,
        desired: &PathSample,
        [x_k, measurement]: [&[f64]; 2],
        measured: &Measured,
        x_next: &mut [f64],
    ) -> Result<StepInfo> {
        let (position_error, orientation_error) = self.law.begin(
            desired,
            &measured.position,
            &measured.rotation,
            &mut self.e,
            &mut self.u,
        )?;
        // A rate that overflows from finite but astronomical samples fails
        // in the map or in the formula's check of its input; the error then
        // names the samples (tested only on this error path).
        let astronomical = |e: ControlError| {
            if super::law::is_astronomical(desired) {
                super::law::too_large(desired)
            } else {
                e
            }
        };
        let m = self.plant.task().dim();
        let info = self
            .plant
            .map(&mut self.u[..m], &mut self.xdot)
            .map_err(astronomical)?;
        let (bounded, nearest) = if self.bounds.is_some() {
            self.bound_step(x_k).map_err(astronomical)?
        } else {
            (Bounded::default(), None)
        };
        self.hand_dynamics(x_k)?;
        let clamped = self
            .law
            .finish(x_k, &self.xdot, desired, x_next)
            .map_err(astronomical)
            .map_err(|e| self.named_inputs(e))?;
        self.plant.accept(measured);
        let limited = self.law.limited();
        self.count_step(clamped, &info, bounded, nearest);
        self.health.observe(
            position_error + orientation_error,
            measurement,
            x_next,
            self.law.predicted_measurement(),
        )?;
        Ok(StepInfo {
            position: measured.position,
            rotation: measured.rotation,
            position_error,
            orientation_error,
            damped: info.damped,
            clamped,
            limited,
            bounded: bounded.active,
            broken: bounded.broken,
            min_distance: nearest.map_or(f64::INFINITY, |(_, d)| d),
            collision: bounded.row,
            avoiding: bounded.touching,
            health: self.health.flags(),
        })
    }

    /// The step's counters and the health watch's notes of what changed
    /// its command.
    fn count_step(
        &mut self,
        clamped: usize,
        info: &MapInfo,
        bounded: Bounded,
        nearest: Option<(usize, f64)>,
    ) {
        let limited = self.law.limited();
        self.stats
            .record(clamped, info.damped, info.sigma_min, limited);
        if bounded.active {
            self.stats.record_bounds(bounded.active, bounded.broken);
        }
        if nearest.is_some() || bounded.row.is_some() {
            self.stats
                .record_collision(nearest, bounded.row, bounded.touching);
        }
        self.stats.objective_capped_steps += u64::from(info.objectives_capped);
        if clamped > 0 && self.stats.first_clamped.is_none() {
            self.stats.first_clamped = self.law.clamped_input();
        }
        if self.watches_model {
            self.watch_model();
        }
        if clamped > 0 || limited || bounded.active {
            self.health.note_limited();
        }
        if bounded.row.is_some() {
            self.health.note_constrained();
        }
    }

    /// The joint velocity measured with the next step's `x_k`, for a law
    /// whose model is a rigid-body servo: the model takes it instead of its
    /// own estimate for that step (give it before each step).
    ///
    /// # Errors
    /// [`zd_core::InputError`] for a wrong length or a value that is not
    /// finite; [`zd_core::InputError::InvalidParameter`] (wrapped) without
    /// a rigid-body model.
    pub fn measure_velocity(&mut self, v: &[f64]) -> Result<()> {
        self.law.measure_velocity(v)
    }

    /// What the watch reads of the law's model each step: a rigid-body
    /// servo's gap bound, an online estimate not accepted in time.
    fn watch_model(&mut self) {
        if self.dynamics.is_some() {
            self.bound_rigid_gap();
            if self.law.saturated() {
                self.health.note_saturated();
            }
        }
        if self.identifies {
            self.health.set_unidentified(self.law.estimate_overdue());
        }
    }

    /// A rigid-body servo's gap bound per input from this step's gain:
    /// [`super::health::GAP_FACTOR`]`·v·τ/g`, `g` how far the joint moves
    /// per unit of gap over the step, never wider than the joint's range.
    fn bound_rigid_gap(&mut self) {
        let Some(d) = self.dynamics.as_ref() else {
            return;
        };
        for (i, (v, range)) in d.velocity_limits.iter().zip(&d.ranges).enumerate() {
            let g = self.law.rigid_command_gain(i).unwrap_or(0.0);
            let limit = if v.is_finite() && g > 0.0 {
                super::health::GAP_FACTOR * v * self.tau / g
            } else {
                f64::INFINITY
            };
            self.health.set_gap_limit(i, capped_gap(limit, *range));
        }
    }

    /// Hands a rigid-body servo's model the arm's dynamics at `x_k` (the
    /// state the command acts from, which the plant has just measured) and
    /// its predicted velocity.
    fn hand_dynamics(&mut self, x_k: &[f64]) -> Result<()> {
        let Some(d) = self.dynamics.as_mut() else {
            return Ok(());
        };
        if let Some(v) = self.law.rigid_velocity(x_k) {
            d.velocity.copy_from_slice(v);
        }
        self.plant
            .dynamics(&d.velocity, &d.gravity, &mut d.mass, &mut d.bias)
            .and_then(|()| self.law.set_dynamics(&d.mass, &d.bias))
            .map_err(model_diverged)
    }

    /// A limit error with its input named by the plant (the law knows
    /// inputs by index only).
    fn named_inputs(&self, e: ControlError) -> ControlError {
        match e {
            ControlError::Limit(v) => match v.input {
                InputName::Index(i) => ControlError::Limit(v.named(self.plant.input(i))),
                _ => ControlError::Limit(v),
            },
            ControlError::Core(CoreError::MotionLimit {
                index,
                quantity,
                value,
                limit,
            }) => ControlError::MotionLimit {
                input: self.plant.input(index),
                quantity,
                value,
                limit,
            },
            other => other,
        }
    }

    /// Keeps the step's rate term within the bounds by the step's QP (when
    /// bounds are constraints).
    fn bound_step(&mut self, x_k: &[f64]) -> Result<(Bounded, Option<(usize, f64)>)> {
        let Some(b) = self.bounds.as_mut() else {
            return Ok((Bounded::default(), None));
        };
        let mut nearest = None;
        if b.rows.capacity() > 0 {
            nearest = self
                .plant
                .constraint_rows(x_k, self.tau, 0.0, &mut b.rows)?;
            if b.rows.is_empty() {
                // A step longer than the rows' band looks as far as it goes
                // (docs/collision.md, "A step longer than the band").
                b.command(self.law.rate_line(x_k)?, &self.xdot);
                let reach = self.plant.constraint_reach(x_k, &b.next);
                if reach > 0.0 {
                    nearest = self
                        .plant
                        .constraint_rows(x_k, self.tau, reach, &mut b.rows)?;
                }
            }
        }
        if b.rows.is_empty() {
            if b.boxes_on {
                self.law.rate_box(x_k, b.margin(), &mut b.boxes)?;
            } else {
                b.boxes.fill(zd_core::RateBound::FREE);
            }
            b.place_rows((&[], 0.0), x_k, &self.xdot);
            return Ok((
                b.apply(self.plant.task_rows(), &mut self.xdot, true)?,
                nearest,
            ));
        }
        b.keep_reference(&self.xdot);
        let mut bounded = solve_with_rows(b, &mut self.law, &self.plant, x_k, &mut self.xdot)?;
        // The rows are first order in the step: checked at the command, and
        // solved once more with the rows the check raised (docs/collision.md,
        // "The step's second order").
        if self.plant.constraint_recheck(x_k, &b.next, &mut b.rows)? {
            bounded = solve_with_rows(b, &mut self.law, &self.plant, x_k, &mut self.xdot)?;
        }
        Ok((bounded, nearest))
    }

    /// The step's QP resized for the plant's rows after they changed (a
    /// collision model given), its boxes and margin kept.
    pub(crate) fn refit_constraints(&mut self) {
        let capacity = self.plant.constraint_capacity();
        self.bounds = match self.bounds.take() {
            Some(b) => {
                let (n, m) = (self.plant.input_dim(), self.plant.task().dim());
                let (margin, boxes_on) = (b.margin(), b.boxes_on);
                Some(Box::new(BoundSolver::new(n, m, margin, capacity, boxes_on)))
            }
            None => constraint_solver(&self.plant),
        };
        // The trust region of a step with the plant's rows, sized here so
        // that the step does not allocate.
        if let Some(b) = self.bounds.as_mut() {
            let tau = self.tau;
            b.caps = self
                .plant
                .velocity_limits()
                .iter()
                .map(|v| v * tau)
                .collect();
        }
    }

    pub(crate) fn plant_mut(&mut self) -> &mut P {
        &mut self.plant
    }
}

/// The step's QP with the plant's rows (filled) from the kept unconstrained
/// step, into `xdot`, and its command into `b.next`: within the inputs'
/// position limits and their velocity limits (docs/collision.md, "Limits
/// in the same QP"; a step without rows is today's).
fn solve_with_rows<P: Plant>(
    b: &mut BoundSolver,
    law: &mut TaskLaw,
    plant: &P,
    x_k: &[f64],
    xdot: &mut [f64],
) -> Result<Bounded> {
    law.rate_box(x_k, b.margin(), &mut b.boxes)?;
    b.restore_reference(xdot);
    let line = law.rate_line(x_k)?;
    b.trust_region(line, x_k);
    let met = b.place_rows(line, x_k, xdot);
    let bounded = b.apply(plant.task_rows(), xdot, met)?;
    b.command(line, xdot);
    Ok(bounded)
}

impl<P: Plant> Tracker for ZdTracker<P> {
    fn input_dim(&self) -> usize {
        self.plant.input_dim()
    }
    fn tau(&self) -> f64 {
        self.tau
    }
    fn algorithm(&self) -> &Algorithm {
        self.law.algorithm()
    }
    fn step(&mut self, desired: &PathSample, x_k: &[f64], x_next: &mut [f64]) -> Result<StepInfo> {
        ZdTracker::step(self, desired, x_k, x_next)
    }
    fn pose_and_error(&mut self, x: &[f64], desired: &PathSample) -> Result<(Measured, f64, f64)> {
        ZdTracker::pose_and_error(self, x, desired)
    }
    fn lead_steps(&self) -> usize {
        ZdTracker::lead_steps(self)
    }
    fn input_limits(&self) -> Vec<(f64, f64)> {
        self.plant.limits()
    }
    fn advance(&mut self, t: f64) -> Result<()> {
        self.plant.advance(t)
    }
    fn report(&self) -> TrackerReport {
        TrackerReport {
            stats: self.stats,
            gain: self.gain_report(),
            servo_gain: self.servo_gain(),
            first_clamped: self.first_clamped(),
            bounds: self.bounds_note(),
            collision: self.collision_note(),
            min_distance_pair: self
                .stats
                .min_distance_pair
                .and_then(|p| self.plant.constraint_pair(p)),
            least_squares: self.least_squares_note(),
            objectives: self.objectives_note(),
            identified: self.identified_servos(),
        }
    }
}

impl<P: Plant> ZdTracker<P> {
    /// How many steps ahead the desired sample handed to
    /// [`ZdTracker::step`] must be: the latency in the law's model of its
    /// plant, plus one for DIK.
    pub fn lead_steps(&self) -> usize {
        self.law.lead() + self.law.sample_lead()
    }

    /// The algorithm.
    pub fn algorithm(&self) -> &Algorithm {
        self.law.algorithm()
    }

    /// The sampling gap τ.
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// Length of the input vector (joints or legs).
    pub fn input_dim(&self) -> usize {
        self.plant.input_dim()
    }

    /// The input the first clamp of its life held, in words.
    pub fn first_clamped(&self) -> Option<String> {
        self.stats
            .first_clamped
            .map(|i| self.plant.input(i).to_string())
    }

    /// Why the null-space objectives were scaled down, in words, when they
    /// were on any step.
    pub fn objectives_note(&self) -> Option<String> {
        let s = self.stats;
        (s.objective_capped_steps > 0).then(|| {
            format!(
                "on {} of {} steps the null-space objectives ({}) asked a joint for more than its velocity limit (or {} rad/s without one) and were scaled down",
                s.objective_capped_steps,
                s.steps,
                self.plant.objectives(),
                crate::Redundancy::RATE_CAP
            )
        })
    }

    /// Why the bounds held the task, in words, when they did on any step.
    pub fn bounds_note(&self) -> Option<String> {
        let s = self.stats;
        let b = s.first_broken?;
        Some(format!(
            "{} of {} steps could not meet the task within the bounds (first held by the {} {} bound of {})",
            s.broken_steps,
            s.steps,
            if b.upper { "upper" } else { "lower" },
            b.kind.name(),
            self.plant.input(b.input)
        ))
    }

    /// Why collision pairs held the task, in words, when they did on any
    /// step, and the pair that came closer than the rows keep
    /// ([`Plant::constraint_floor`], by more than 1e-6 m), when one did.
    pub fn collision_note(&self) -> Option<String> {
        let s = self.stats;
        let held = s.first_collision.map(|first| {
            format!(
                "{} of {} steps a collision pair held the task (first {}); the smallest distance reached was {:.6} m",
                s.collision_steps,
                s.steps,
                self.plant.constraint_name(first),
                s.min_distance
            )
        });
        let floor = self.plant.constraint_floor();
        let under = floor.filter(|f| s.min_distance < f - 1e-6).map(|f| {
            let pair = s
                .min_distance_pair
                .map_or_else(String::new, |p| self.plant.constraint_name(p));
            format!(
                "{pair} came to {:.6} m, under d_safe = {f} m",
                s.min_distance
            )
        });
        match (held, under) {
            (Some(h), Some(u)) => Some(format!("{h}; {u}")),
            (h, u) => h.or(u),
        }
    }

    /// Per input, a rigid-body servo's gains identified online (`None`
    /// unless the model identifies them).
    pub fn identified_gains(&self) -> Option<Vec<Option<zd_core::IdentifiedGains>>> {
        self.law.identified_gains(self.plant.input_dim())
    }

    /// Why a rigid-body servo's gains identified online are not accepted
    /// yet (`None` once they are, or without such an estimate).
    pub fn not_identified(&self) -> Option<zd_core::NotIdentified> {
        self.law.not_identified()
    }

    /// Per input, the second-order servo identified online (see
    /// [`TrackerReport::identified`]).
    pub fn identified_servos(&self) -> Vec<Option<zd_core::IdentifiedServo>> {
        self.law.identified_servos(self.plant.input_dim())
    }

    /// The servo gain the law makes up for now (see
    /// [`TrackerReport::servo_gain`]).
    pub fn servo_gain(&self) -> Option<f64> {
        self.law.servo_gain()
    }

    /// Where the gain sits in the formula's stability analysis.
    pub fn gain_report(&self) -> GainReport {
        self.law.gain_report()
    }

    /// A note when the tracker follows its task only in the least-squares
    /// sense (fewer inputs than task rows, accepted by opt-in).
    pub fn least_squares_note(&self) -> Option<String> {
        let (task, n) = (self.plant.task(), self.plant.input_dim());
        (n < task.dim()).then(|| {
            format!(
                "least-squares tracking: the {} task has {} rows but the chain has {n} joints (accepted by opt-in)",
                task.name(),
                task.dim()
            )
        })
    }
}

//! The serial-arm tracker: `τẋ_k := J⁺ u_k` over a chain loaded from URDF.

use std::sync::Arc;

use zd_core::{min_norm_scratch_len, min_norm_solve, Damping, InputName};
use zd_kinematics::{ChainData, SerialChain, Task};

use super::plant::{zd3, LawConfig, MapInfo, Measured, Plant, ZdTracker};
use super::redundancy::{manipulability_gradient, Redundancy};
use super::{Algorithm, LimitPolicy};
use crate::error::{ControlError, Result};

/// Settings of a [`SerialTracker`]: the law's options ([`LawConfig`], the
/// one builder of them, its limit policy for the joints) and the arm's own
/// ([`ArmConfig`]: task, damping, null-space objectives). Both builders'
/// methods are here too, forwarded.
///
/// ```
/// use zd_control::{Algorithm, TrackerConfig};
/// use zd_kinematics::Task;
/// let c = TrackerConfig::default()
///     .with_algorithm("ZD-II".parse::<Algorithm>().unwrap())
///     .with_task(Task::Position)
///     .with_tau(0.005);
/// assert_eq!((c.law.algorithm.name(), c.arm.task, c.law.tau, c.law.derivative), ("ZD-II", Task::Position, 0.005, None));
/// assert_eq!(c.law.h, zd_core::DEFAULT_H);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct TrackerConfig {
    /// The law's options; its `limits` policy applies to the joints.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub law: LawConfig,
    /// The arm's options, what [`SerialArm`] takes.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub arm: ArmConfig,
}

/// What a [`SerialArm`] needs of its own: the task, the damping near
/// singularities, the secondary objectives.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct ArmConfig {
    /// The task space.
    pub task: Task,
    /// Damped least squares near singularities, judged on the task
    /// Jacobian with its position rows divided by the chain's
    /// [`SerialChain::length_scale`] rounded to a power of two (unit-free,
    /// so the same threshold serves a finger and a crane).
    pub damping: Damping,
    /// Below the damping threshold, take the exact step when every joint
    /// stays within its URDF velocity limit, and damp only the steps the
    /// joints cannot take (default true; a chain with a joint without a
    /// velocity limit is always damped there). Damping gives up part of the
    /// task in its weak direction every step, and a law that corrects the
    /// fraction `h` of its error per step ends about `1/h` times further
    /// off there than one that corrects all of it (docs/redundancy.md).
    pub exact_within_limits: bool,
    /// Secondary objectives in the task's null space (posture, limit
    /// avoidance, manipulability; docs/redundancy.md). Default: none, the
    /// minimum-norm law.
    pub redundancy: Redundancy,
}

impl Default for ArmConfig {
    /// The pose task, default damping, no null-space objective.
    fn default() -> Self {
        Self::new(Task::Pose)
    }
}

impl ArmConfig {
    /// `task` with default damping and no null-space objective.
    pub fn new(task: Task) -> Self {
        Self {
            task,
            damping: Damping::DEFAULT,
            exact_within_limits: true,
            redundancy: Redundancy::NONE,
        }
    }
}

impl Default for TrackerConfig {
    /// ZD-III on the pose task at 1 kHz; the rest as [`TrackerConfig::new`].
    fn default() -> Self {
        Self::new(Algorithm::Zd(zd3()), Task::Pose, zd_core::DEFAULT_TAU)
    }
}

impl TrackerConfig {
    /// The law of [`LawConfig::new`] at `tau` with the default gain, on
    /// `task`, default damping, no null-space objective.
    pub fn new(algorithm: Algorithm, task: Task, tau: f64) -> Self {
        Self {
            law: LawConfig::new(algorithm, tau, zd_core::DEFAULT_H),
            arm: ArmConfig::new(task),
        }
    }

    /// The law's part of these settings.
    pub fn law(&self) -> LawConfig {
        self.law.clone()
    }

    /// With this joint-limit policy (the law's `limits`).
    #[must_use]
    pub fn with_joint_limits(mut self, policy: LimitPolicy) -> Self {
        self.law.limits = policy;
        self
    }

    /// With this task.
    #[must_use]
    pub fn with_task(mut self, task: Task) -> Self {
        self.arm.task = task;
        self
    }

    /// With this damping near singularities.
    #[must_use]
    pub fn with_damping(mut self, damping: Damping) -> Self {
        self.arm.damping = damping;
        self
    }

    /// With the exact step below the damping threshold when the joints can
    /// take it (`true`, the default) or always damped there (`false`).
    #[must_use]
    pub fn with_exact_within_limits(mut self, on: bool) -> Self {
        self.arm.exact_within_limits = on;
        self
    }

    /// With these secondary objectives in the task's null space.
    #[must_use]
    pub fn with_redundancy(mut self, redundancy: Redundancy) -> Self {
        self.arm.redundancy = redundancy;
        self
    }
}

super::plant::law_setters!(TrackerConfig);

zd_core::with_setters!(TrackerConfig {
    /// With these law options.
    with_law: law: LawConfig,
    /// With these arm options.
    with_arm: arm: ArmConfig,
});

/// A serial arm as a [`Plant`]: the input is the joint vector, the
/// measurement its forward kinematics, the input map `τθ̇ := J⁺u` (with the
/// position rows judged without units, damped near singularities).
#[derive(Clone, Debug)]
pub struct SerialArm {
    chain: Arc<SerialChain>,
    data: ChainData,
    config: ArmConfig,
    /// The sampling gap τ: the objectives' rates become steps `τz`.
    tau: f64,
    /// `1/L` rounded to a power of two: what the position rows of `J` and
    /// `u` are scaled by before the solve.
    inv_length: f64,
    scratch: Vec<f64>,
    /// Each joint's velocity limit times τ, when the damping may take the
    /// exact step within them (empty otherwise: a joint without a limit).
    step_limits: Vec<f64>,
    /// The undamped step tried when a step was damped.
    exact: Vec<f64>,
    /// The secondary objectives' workspace (empty when none is on).
    null: NullSpace,
    /// The collision model and its workspace, when collisions are
    /// constraints of the step (docs/collision.md).
    collision: Option<Box<ArmCollision>>,
}

/// A collision model with its workspace, and the obstacles that move
/// along paths.
#[derive(Clone, Debug)]
struct ArmCollision {
    model: zd_collision::CollisionModel,
    data: zd_collision::CollisionData,
    /// The shapes at the step's command ([`Plant::constraint_recheck`]),
    /// apart from `data` so that the step's own distances stay readable.
    check: zd_collision::CollisionData,
    /// The step's change of the joints, for the recheck.
    step: Vec<f64>,
    /// How far a shape point lies from any joint's axis at most (m): the
    /// chain's length and the farthest shape point from its frame.
    radius: f64,
    paths: Vec<ObstaclePath>,
}

/// An obstacle whose origin follows a path (its turn held).
#[derive(Clone)]
struct ObstaclePath {
    index: usize,
    path: Arc<dyn crate::path::DesiredPath>,
    rotation: nalgebra::UnitQuaternion<f64>,
}

impl std::fmt::Debug for ObstaclePath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObstaclePath")
            .field("index", &self.index)
            .field("path", &self.path.name())
            .finish_non_exhaustive()
    }
}

impl ArmCollision {
    /// Each obstacle with a path at its sample at `t`, moving with the
    /// sample's velocity.
    fn advance(&mut self, t: f64) -> Result<()> {
        for p in &self.paths {
            let s = p.path.sample(t);
            let pose = nalgebra::Isometry3::from_parts(s.position.into(), p.rotation);
            let v = s.velocity;
            self.model
                .set_obstacle_motion(p.index, &pose, [v.x, v.y, v.z], [0.0; 3])?;
        }
        Ok(())
    }
}

/// What the secondary objectives keep between and within steps.
#[derive(Clone, Debug, Default)]
struct NullSpace {
    /// Whether any objective is on (else nothing here is used).
    on: bool,
    /// Whether the manipulability objective is.
    manipulability: bool,
    /// The input of the last measurement.
    theta: Vec<f64>,
    /// The posture reference, valid once `has_reference`.
    reference: Vec<f64>,
    has_reference: bool,
    /// Whether the reference was given (kept across a reset).
    given: bool,
    limits: Vec<(f64, f64)>,
    /// Per joint, the largest rate the objectives' step may ask (its
    /// velocity limit, else [`Redundancy::RATE_CAP`]).
    caps: Vec<f64>,
    /// `τz`, the manipulability gradient, `J⁺Jτz`.
    z: Vec<f64>,
    grad: Vec<f64>,
    back: Vec<f64>,
}

impl NullSpace {
    fn new(n: usize, limits: Vec<(f64, f64)>) -> Self {
        Self {
            on: true,
            theta: vec![0.0; n],
            reference: vec![0.0; n],
            limits,
            z: vec![0.0; n],
            grad: vec![0.0; n],
            back: vec![0.0; n],
            ..Self::default()
        }
    }
}

impl SerialArm {
    /// The plant of `chain` with the arm's options `config`, sampled every
    /// `tau` seconds. The chain is shared, not copied: pass an
    /// `Arc<SerialChain>` to drive many arms (or trackers) from one model.
    pub fn new(chain: impl Into<Arc<SerialChain>>, config: ArmConfig, tau: f64) -> Self {
        let chain = chain.into();
        let null = if config.redundancy.is_active() {
            let limits = chain.actuated_joints().map(|j| j.limits.bounds()).collect();
            let caps = chain
                .joint_limits()
                .iter()
                .map(|l| l.velocity.filter(|v| v.is_finite() && *v > 0.0))
                .map(|v| v.unwrap_or(Redundancy::RATE_CAP))
                .collect();
            NullSpace {
                manipulability: config.redundancy.manipulability != 0.0,
                caps,
                ..NullSpace::new(chain.dof(), limits)
            }
        } else {
            NullSpace::default()
        };
        let step_limits = if config.exact_within_limits {
            step_limits(&chain, tau)
        } else {
            Vec::new()
        };
        Self {
            data: chain.data(),
            inv_length: inverse_length_scale(chain.length_scale()),
            scratch: vec![0.0; min_norm_scratch_len(config.task.dim(), chain.dof())],
            exact: vec![0.0; step_limits.len()],
            step_limits,
            chain,
            config,
            tau,
            null,
            collision: None,
        }
    }

    /// The collision model, when collisions are constraints of the step.
    pub fn collision_model(&self) -> Option<&zd_collision::CollisionModel> {
        self.collision.as_ref().map(|c| &c.model)
    }

    /// The near pairs of the last step, with their distances and witness
    /// points (empty without collision constraints).
    pub fn near_pairs(&self) -> &[zd_collision::NearPair] {
        self.collision.as_ref().map_or(&[], |c| c.data.near())
    }

    /// Moves obstacle `index` to `pose` (base frame) for the next steps,
    /// at rest.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] without collision constraints; as
    /// [`zd_collision::CollisionModel::set_obstacle_pose`].
    pub fn set_obstacle_pose(
        &mut self,
        index: usize,
        pose: &nalgebra::Isometry3<f64>,
    ) -> Result<()> {
        self.set_obstacle_motion(index, pose, [0.0; 3], [0.0; 3])
    }

    /// Moves obstacle `index` to `pose` (base frame) for the next step,
    /// moving with its origin's `velocity` (m/s) and `angular` velocity
    /// (rad/s): the step's rows make up for the distance its motion closes
    /// over the step (docs/collision.md, "Moving obstacles").
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] without collision constraints; as
    /// [`zd_collision::CollisionModel::set_obstacle_motion`].
    pub fn set_obstacle_motion(
        &mut self,
        index: usize,
        pose: &nalgebra::Isometry3<f64>,
        velocity: [f64; 3],
        angular: [f64; 3],
    ) -> Result<()> {
        let c = self.collision.as_mut().ok_or_else(no_collision)?;
        Ok(c.model
            .set_obstacle_motion(index, pose, velocity, angular)?)
    }

    /// The chain.
    pub fn chain(&self) -> &Arc<SerialChain> {
        &self.chain
    }
}

/// The squared norm (m²/rad²) under which a collision pair's distance
/// gradient counts as zero: no joint moves the pair apart at first order.
const MIN_COLLISION_GRADIENT: f64 = 1e-18;

fn no_collision() -> ControlError {
    ControlError::InvalidConfig {
        field: "collision",
        reason: "the tracker has no collision model (give one with with_collision)".into(),
    }
}

impl Plant for SerialArm {
    fn advance(&mut self, t: f64) -> Result<()> {
        match self.collision.as_mut() {
            Some(c) => c.advance(t),
            None => Ok(()),
        }
    }

    fn constraint_capacity(&self) -> usize {
        self.collision
            .as_ref()
            .map_or(0, |c| c.model.point_capacity())
    }

    fn constraint_rows(
        &mut self,
        x: &[f64],
        tau: f64,
        reach: f64,
        rows: &mut super::ConstraintRows,
    ) -> Result<Option<(usize, f64)>> {
        rows.clear();
        let Some(c) = self.collision.as_mut() else {
            return Ok(None);
        };
        let reach = reach.max(c.model.config().d_influence);
        c.model.update_within(&self.chain, x, &mut c.data, reach)?;
        let config = c.model.config();
        let share = config.step_share(tau);
        for (k, near) in c.data.points().iter().enumerate() {
            let a = c.data.point_gradient(k);
            // A pair the joints cannot move apart at first order (two shapes
            // whose distance no joint changes here) is no row of this step.
            if a.iter().map(|v| v * v).sum::<f64>() < MIN_COLLISION_GRADIENT {
                continue;
            }
            // Inside d_safe the pair is moved apart, at most at the approach
            // speed (a deep overlap would ask more than the joints give);
            // the obstacles' own motion over the step closes (or opens)
            // the gap by τ·drift: the joints make up for it.
            let damper = -share * (near.distance - config.d_safe);
            let b = damper.min(config.approach_speed * tau) - tau * near.drift;
            rows.push(a, b, near.pair, near.distance);
        }
        Ok(c.data.nearest().map(|n| (n.pair, n.distance)))
    }

    fn constraint_reach(&self, x: &[f64], x_next: &[f64]) -> f64 {
        let Some(c) = self.collision.as_ref() else {
            return 0.0;
        };
        // No point of a shape moves farther than R·‖Δx‖₁ (R: the chain's
        // length and the farthest shape point from its frame).
        let step: f64 = x.iter().zip(x_next).map(|(a, b)| (b - a).abs()).sum();
        let moved = c.radius * step;
        let config = c.model.config();
        if moved > config.d_influence - config.d_safe {
            config.d_safe + moved
        } else {
            0.0
        }
    }

    fn constraint_recheck(
        &mut self,
        x: &[f64],
        x_next: &[f64],
        rows: &mut super::ConstraintRows,
    ) -> Result<bool> {
        let Some(c) = self.collision.as_mut() else {
            return Ok(false);
        };
        let dx = &mut c.step;
        for ((d, a), b) in dx.iter_mut().zip(x).zip(x_next) {
            *d = b - a;
        }
        // A point's path bends by at most ½·R·‖Δx‖₁² off its first-order
        // step (R: the farthest a shape reaches from a joint's axis, here
        // the chain's length): a row with more slack than both shapes' bend
        // cannot be broken by it (docs/collision.md, "The step's second
        // order").
        let step: f64 = dx.iter().map(|v| v.abs()).sum();
        let bend = self.chain.length_scale() * step * step;
        if (0..rows.len()).all(|k| rows.slack(k, dx) > bend) {
            return Ok(false);
        }
        c.model.place(&self.chain, x_next, &mut c.check)?;
        // Measured a little beyond the prediction: a pair farther than that
        // cannot fall short of it (the rows of a long step reach beyond the
        // influence distance).
        let margin = c.model.config().d_influence;
        raise_rows(rows, dx, |pair, predicted| {
            c.model
                .distance_of(pair, &c.check, predicted.max(0.0) + margin)
        })
    }

    fn constraint_floor(&self) -> Option<f64> {
        self.collision.as_ref().map(|c| c.model.config().d_safe)
    }

    fn constraint_pair(&self, tag: usize) -> Option<(String, String)> {
        let (a, b) = self.collision.as_ref()?.model.pair_names(tag)?;
        Some((a.to_string(), b.to_string()))
    }

    fn input_dim(&self) -> usize {
        self.chain.dof()
    }
    fn task(&self) -> Task {
        self.config.task
    }
    fn limits(&self) -> Vec<(f64, f64)> {
        self.chain
            .actuated_joints()
            .map(|j| j.limits.bounds())
            .collect()
    }
    fn io_names(&self) -> (&'static str, &'static str) {
        ("theta", "theta_next")
    }
    fn velocity_limits(&self) -> Vec<f64> {
        velocity_limits(&self.chain)
    }
    fn measure(&mut self, theta: &[f64]) -> Result<Measured> {
        self.chain.compute_jacobian(&mut self.data, theta)?;
        if self.null.on {
            self.null.theta.copy_from_slice(theta);
            if !self.null.has_reference {
                self.null.reference.copy_from_slice(theta);
                self.null.has_reference = true;
            }
        }
        Ok(self.measured())
    }
    fn pose_at(&mut self, theta: &[f64]) -> Result<Measured> {
        self.chain.forward_kinematics(&mut self.data, theta)?;
        Ok(self.measured())
    }
    fn map(&mut self, u: &mut [f64], theta_dot: &mut [f64]) -> Result<MapInfo> {
        if self.null.manipulability {
            // On the unscaled Jacobian: the gradient of the log is unit-free.
            let m = self.config.task.dim();
            manipulability_gradient(self.data.jacobian(), m, &mut self.null.grad);
        }
        // τθ̇_k := J⁺ u_k, with the position rows of J and u divided by the
        // chain's length as a power of two (exact, so the same solution to
        // the bit when undamped; the singularity test on σ_min has no units).
        let (task, n) = (self.config.task, self.chain.dof());
        let pd = task.position_dim();
        let jac = self.data.task_jacobian_mut(task);
        let s = self.inv_length;
        if s != 1.0 {
            jac[..pd * n].iter_mut().for_each(|v| *v *= s);
            u[..pd].iter_mut().for_each(|v| *v *= s);
        }
        let mut info = min_norm_solve(
            jac,
            task.dim(),
            n,
            u,
            theta_dot,
            self.config.damping,
            &mut self.scratch,
        )?;
        if info.damped() && self.exact_within(u, theta_dot) {
            info.mu = 0.0;
        }
        let objectives_capped = self.null.on && self.add_null_space(theta_dot)?;
        Ok(MapInfo {
            damped: info.damped(),
            sigma_min: info.sigma_min,
            objectives_capped,
        })
    }
    fn reset(&mut self) {
        self.null.has_reference = self.null.given;
    }
    fn objectives(&self) -> String {
        self.config.redundancy.names()
    }
    fn efforts(&self) -> Vec<f64> {
        let limits = self.chain.joint_limits();
        limits
            .iter()
            .map(|l| l.effort.unwrap_or(f64::INFINITY))
            .collect()
    }
    fn task_rows(&self) -> Option<&[f64]> {
        Some(self.data.task_jacobian(self.config.task))
    }
    fn input(&self, index: usize) -> InputName {
        InputName::Joint(self.joint_name(index))
    }
    fn check_dynamics(&self) -> Result<()> {
        Ok(self.chain.check_inertia()?)
    }
    fn dynamics(
        &mut self,
        v: &[f64],
        gravity: &[f64; 3],
        mass: &mut [f64],
        bias: &mut [f64],
    ) -> Result<()> {
        // At the frames the measurement left: no second forward kinematics.
        let g = nalgebra::Vector3::from(*gravity);
        Ok(self.chain.dynamics(&mut self.data, v, &g, mass, bias)?)
    }
    fn dynamics_source(&self, gravity: [f64; 3]) -> Option<Box<dyn zd_core::ArmDynamics>> {
        Some(Box::new(ChainDynamics {
            chain: Arc::clone(&self.chain),
            data: self.chain.data(),
            gravity: gravity.into(),
        }))
    }
}

/// A chain's dynamics at any state, in a workspace of its own: what a
/// rigid-body model that follows its substeps evaluates.
#[derive(Clone, Debug)]
struct ChainDynamics {
    chain: Arc<SerialChain>,
    data: ChainData,
    gravity: nalgebra::Vector3<f64>,
}

impl zd_core::ArmDynamics for ChainDynamics {
    fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        mass: &mut [f64],
        bias: &mut [f64],
    ) -> zd_core::Result<()> {
        // The chain's inertials were checked when the tracker was built:
        // what fails here is a state (a value that is not finite).
        let kinematics = |e: zd_kinematics::KinematicsError| match e {
            zd_kinematics::KinematicsError::Input(i) => zd_core::CoreError::Input(i),
            _ => zd_core::CoreError::Input(zd_core::InputError::InvalidParameter {
                what: "arm dynamics",
                value: f64::NAN,
                reason: "the chain's dynamics failed along the step",
            }),
        };
        self.chain
            .forward_kinematics(&mut self.data, q)
            .and_then(|()| {
                self.chain
                    .dynamics(&mut self.data, v, &self.gravity, mass, bias)
            })
            .map_err(kinematics)
    }
    fn boxed_clone(&self) -> Box<dyn zd_core::ArmDynamics> {
        Box::new(self.clone())
    }
}

impl SerialArm {
    /// Replaces a damped step `theta_dot` (for the scaled `u`) by the exact
    /// one when every joint's exact step is within its velocity limit
    /// (docs/redundancy.md, "Near a singularity"), and says so. Out of
    /// line: only damped steps come here.
    #[cold]
    #[inline(never)]
    fn exact_within(&mut self, u: &[f64], theta_dot: &mut [f64]) -> bool {
        let (task, n) = (self.config.task, self.step_limits.len());
        let jac = self.data.task_jacobian(task);
        let exact = &mut self.exact;
        let taken = n > 0
            && min_norm_solve(
                jac,
                task.dim(),
                n,
                u,
                exact,
                Damping::NONE,
                &mut self.scratch,
            )
            .is_ok()
            && exact
                .iter()
                .zip(&self.step_limits)
                .all(|(x, l)| x.abs() <= *l);
        if taken {
            theta_dot.copy_from_slice(exact);
        }
        taken
    }

    /// Adds `(I − J⁺J) τz` to `τθ̇`, where `z` is what the secondary
    /// objectives ask for at the last measurement (the task Jacobian as
    /// [`Plant::map`] left it: row scaling leaves its null space as it is),
    /// scaled down whole where a joint's share would pass its rate cap;
    /// returns whether it was.
    fn add_null_space(&mut self, theta_dot: &mut [f64]) -> Result<bool> {
        let (task, n, tau) = (self.config.task, self.chain.dof(), self.tau);
        let r = self.config.redundancy;
        let ns = &mut self.null;
        ns.z.iter_mut().for_each(|v| *v = 0.0);
        r.add_rates(&ns.theta, &ns.limits, &ns.reference, &mut ns.z);
        for (z, g) in ns.z.iter_mut().zip(&ns.grad) {
            *z = tau * (*z + r.manipulability * g);
        }
        let m = task.dim();
        let jac = self.data.task_jacobian(task);
        let mut w = [0.0; 6];
        for (row, wr) in w.iter_mut().take(m).enumerate() {
            *wr = jac[row * n..(row + 1) * n]
                .iter()
                .zip(&ns.z)
                .map(|(a, b)| a * b)
                .sum();
        }
        // The projection is exact however close the task is to a
        // singularity (`J⁺J` is bounded): a damped one would leak the
        // objectives into the task. Damped only where `J` cannot be factored.
        let (w, back, scratch) = (&w[..m], &mut ns.back, &mut self.scratch);
        if min_norm_solve(jac, m, n, w, back, Damping::NONE, scratch).is_err() {
            min_norm_solve(jac, m, n, w, back, self.config.damping, scratch)?;
        }
        let scale =
            ns.z.iter()
                .zip(&ns.back)
                .zip(&ns.caps)
                .fold(1.0f64, |s, ((z, b), c)| {
                    let d = (z - b).abs();
                    if d * s > c * tau {
                        c * tau / d
                    } else {
                        s
                    }
                });
        // (Times 1 is exact: an uncapped step is added as it is.)
        for ((t, z), b) in theta_dot.iter_mut().zip(&ns.z).zip(&ns.back) {
            *t += (z - b) * scale;
        }
        Ok(scale < 1.0)
    }

    /// Returns to `reference` instead of the first input (the posture
    /// objective). A reference outside a joint's limits is refused: the
    /// objective would pull the joint against its limit for ever
    /// (docs/redundancy.md).
    fn set_posture_reference(&mut self, reference: &[f64]) -> Result<()> {
        zd_core::check_input("posture", reference, self.chain.dof())?;
        let outside = reference
            .iter()
            .zip(self.limits())
            .position(|(&r, (lo, hi))| r < lo || r > hi);
        if let Some(i) = outside {
            let (lo, hi) = self.limits()[i];
            return Err(ControlError::InvalidConfig {
                field: "posture",
                reason: format!(
                    "joint {:?} = {} is outside its limits [{lo}, {hi}]: give a posture within every joint's limits",
                    self.joint_name(i),
                    reference[i]
                ),
            });
        }
        self.null.reference.copy_from_slice(reference);
        self.null.has_reference = true;
        self.null.given = true;
        Ok(())
    }

    /// The name of actuated joint `index`.
    fn joint_name(&self, index: usize) -> String {
        self.chain
            .actuated_joints()
            .nth(index)
            .map_or_else(String::new, |j| j.name.clone())
    }

    fn measured(&self) -> Measured {
        Measured {
            position: self.data.tip_position(),
            rotation: *self.data.tip_rotation(),
        }
    }
}

/// Each joint's velocity limit (infinite where the URDF gives none).
fn velocity_limits(chain: &SerialChain) -> Vec<f64> {
    chain
        .actuated_joints()
        .map(|j| j.limits.velocity.unwrap_or(f64::INFINITY))
        .collect()
}

/// Each joint's velocity limit times `tau`, or nothing if a joint has no
/// finite positive limit (its step could not be judged).
fn step_limits(chain: &SerialChain, tau: f64) -> Vec<f64> {
    let limits: Vec<f64> = velocity_limits(chain).iter().map(|v| v * tau).collect();
    if limits.iter().all(|l| l.is_finite() && *l > 0.0) {
        limits
    } else {
        Vec::new()
    }
}

/// Each pair's rows raised by what its distance at the command (`distance`
/// of the pair's tag, measured up to past the prediction) fell short of
/// their first-order prediction
/// `level + a·Δx` (the least over its rows): a second-order correction, as
/// a sequential QP makes one. Whether a raised row is now broken by `dx`.
fn raise_rows(
    rows: &mut super::ConstraintRows,
    dx: &[f64],
    distance: impl Fn(usize, f64) -> zd_collision::Result<f64>,
) -> Result<bool> {
    let mut broken = false;
    let mut start = 0;
    while start < rows.len() {
        let tag = rows.row(start).2;
        let end = (start..rows.len())
            .find(|&k| rows.row(k).2 != tag)
            .unwrap_or(rows.len());
        let predicted = (start..end)
            .map(|k| rows.level(k) + rows.slack(k, dx) + rows.row(k).1)
            .fold(f64::INFINITY, f64::min);
        let short = predicted - distance(tag, predicted)?;
        for k in start..end {
            rows.raise(k, short);
            broken |= short > 0.0 && rows.slack(k, dx) < 0.0;
        }
        start = end;
    }
    Ok(broken)
}

/// `1/L` rounded to the nearest power of two: scaling by it is exact in
/// floating point, so an undamped solve gives the same bits as without it,
/// and the singularity test is unit-free to within a factor of √2.
fn inverse_length_scale(length: f64) -> f64 {
    let k = length.log2().round().clamp(-1000.0, 1000.0) as i32;
    2f64.powi(-k)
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
/// let config = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Planar, 0.01);
/// let mut tracker = SerialTracker::new(arm, config).unwrap();
/// let mut theta = [std::f64::consts::FRAC_PI_6; 5];
/// let start = tracker.tip_pose(&theta).unwrap().position;
/// let path = Clover::through(start, 0.5, 10.0).unwrap();
/// let mut next = [0.0; 5];
/// for k in 0..1000 {
///     tracker.step(&path.sample(k as f64 * 0.01), &theta, &mut next).unwrap();
///     theta = next;
/// }
/// let err = (tracker.tip_pose(&theta).unwrap().position - path.sample(10.0).position).norm();
/// assert!(err < 1e-5);
/// ```
pub type SerialTracker = ZdTracker<SerialArm>;

impl ZdTracker<SerialArm> {
    /// Builds a tracker for `chain`.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] for a bad τ or a chain without joints;
    /// [`ControlError::Underactuated`] for a task with more rows than the
    /// chain has joints, unless [`LawConfig::underactuated`] is set;
    /// [`zd_core::CoreError::UnstableGain`] (wrapped) when `h` is outside the
    /// formula's stable range; [`zd_core::CoreError::ZeroUnstable`] for a
    /// 0-unstable formula without the opt-in. With the opt-in
    /// ([`zd_core::StabilityPolicy::AllowUnstable`]) a 0-unstable formula has no
    /// stable range, so any finite positive `h` is taken, and
    /// [`ZdTracker::gain_report`] (in every run summary) says so.
    ///
    /// The chain is shared, not copied: one `Arc<SerialChain>` serves many
    /// trackers (a `SerialChain` is moved into a new `Arc`).
    ///
    /// With null-space objectives on and the joints' limits clamped (the
    /// default), the joints' position limits are the constraints of the
    /// step's QP instead ([`zd_core::MotionPolicy::Qp`]): a clamp after the
    /// law breaks the task where the QP lets the other joints take over
    /// (docs/redundancy.md). Motion limits given later
    /// ([`ZdTracker::with_motion_limits`]) replace that default; a chain
    /// the QP cannot take (a joint locked at one value) keeps the clamp.
    pub fn new(chain: impl Into<Arc<SerialChain>>, config: TrackerConfig) -> Result<Self> {
        config.arm.redundancy.check()?;
        let objectives =
            config.arm.redundancy.is_active() && config.law.limits == LimitPolicy::Clamp;
        let arm = SerialArm::new(chain, config.arm, config.law.tau);
        let tracker = Self::with_plant(arm, config.law)?;
        // A chain the QP cannot take (a joint locked at one value) keeps
        // the clamp.
        let locked = tracker.plant().limits().iter().any(|(lo, hi)| hi == lo);
        if objectives && !locked {
            tracker.with_default_bounds()
        } else {
            Ok(tracker)
        }
    }

    /// The chain it tracks with.
    pub fn chain(&self) -> &Arc<SerialChain> {
        &self.plant().chain
    }

    /// The same tracker keeping the arm's shapes apart from each other and
    /// from the obstacles of `model` (built for this tracker's chain): each
    /// pair within the influence distance is one row of the step's QP
    /// (docs/collision.md); a step with a pair near also stays within the
    /// joints' position limits and their URDF velocity limits (a clamp after
    /// the QP could break a row, and the damper holds for small steps).
    /// With no pair near, a step is the one without collision constraints,
    /// to the bit.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] for a model of another chain, or an
    /// influence band `d_influence − d_safe` narrower than one step's
    /// approach at the approach speed (`approach_speed · τ`).
    pub fn with_collision(mut self, model: zd_collision::CollisionModel) -> Result<Self> {
        if model.dof() != self.chain().dof() {
            return Err(ControlError::InvalidConfig {
                field: "collision",
                reason: format!(
                    "the collision model is for a chain of {} joints, the tracker's has {}",
                    model.dof(),
                    self.chain().dof()
                ),
            });
        }
        let (config, tau) = (model.config(), self.tau());
        if config.d_influence - config.d_safe < config.approach_speed * tau {
            // The damper would let a pair close its whole gap in one step,
            // which its first-order row cannot keep (docs/collision.md).
            return Err(ControlError::InvalidConfig {
                field: "collision.d_influence",
                reason: format!(
                    "d_influence − d_safe = {:e} m is less than approach_speed × τ = {:e} m: \
                     the band must be wider than one step's approach",
                    config.d_influence - config.d_safe,
                    config.approach_speed * tau
                ),
            });
        }
        let data = model.data(self.chain());
        let check = model.data(self.chain());
        let step = vec![0.0; self.chain().dof()];
        let radius = self.chain().length_scale() + model.shape_reach();
        self.plant_mut().collision = Some(Box::new(ArmCollision {
            model,
            data,
            check,
            step,
            radius,
            paths: Vec::new(),
        }));
        self.refit_constraints();
        Ok(self)
    }

    /// The same tracker with obstacle `index` of its collision model moving
    /// along `path` (its origin at the path's sample, its turn held): each
    /// step of a run ([`crate::run_closed_loop`], [`crate::Tracker::advance`])
    /// first moves it to the sample at the step's time, with the sample's
    /// velocity in the step's rows.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] without a collision model or for an
    /// index past its obstacles.
    pub fn with_obstacle_path(
        mut self,
        index: usize,
        path: Arc<dyn crate::path::DesiredPath>,
    ) -> Result<Self> {
        let c = self
            .plant_mut()
            .collision
            .as_mut()
            .ok_or_else(no_collision)?;
        let rotation = c.model.obstacle_pose(index)?.rotation;
        c.paths.retain(|p| p.index != index);
        c.paths.push(ObstaclePath {
            index,
            path,
            rotation,
        });
        c.advance(0.0)?;
        Ok(self)
    }

    /// Moves obstacle `index` of the collision model to `pose` (base
    /// frame), moving with its origin's `velocity` (m/s) and `angular`
    /// velocity (rad/s), for the next step: an obstacle along a path is
    /// given its sample's pose and velocity before each step.
    ///
    /// # Errors
    /// As [`SerialArm::set_obstacle_motion`].
    pub fn set_obstacle_motion(
        &mut self,
        index: usize,
        pose: &nalgebra::Isometry3<f64>,
        velocity: [f64; 3],
        angular: [f64; 3],
    ) -> Result<()> {
        self.plant_mut()
            .set_obstacle_motion(index, pose, velocity, angular)
    }

    /// The arm's options.
    pub fn arm_config(&self) -> &ArmConfig {
        &self.plant().config
    }

    /// The same tracker returning to `reference` under the posture
    /// objective ([`Redundancy::posture`]), instead of to the first input
    /// since the last reset.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] when no posture objective is on, or
    /// for a reference outside a joint's limits (naming the joint and its
    /// limits); [`zd_core::InputError`] for a reference of the wrong length
    /// or not finite.
    pub fn with_posture_reference(mut self, reference: &[f64]) -> Result<Self> {
        if self.arm_config().redundancy.posture == 0.0 {
            return Err(ControlError::InvalidConfig {
                field: "posture",
                reason: "a posture reference needs a posture gain above 0".into(),
            });
        }
        self.plant_mut().set_posture_reference(reference)?;
        Ok(self)
    }
}

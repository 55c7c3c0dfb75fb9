//! The PD servos of an arm's joints on its rigid body, coupled through the
//! arm's mass matrix (docs/real-plants.md, "The arm's own dynamics"): per
//! step the caller hands the law `M(q)` and the bias forces `b(q, v)`
//! ([`super::Law::set_dynamics`]); the law commands what takes the joints
//! to its target after the simulator's semi-implicit Euler substeps,
//! `(M + δKv)(v' − v) = δ(Kp(c − q) − Kv v − b)`, `q' = q + δv'`, and
//! keeps the joint velocity that model predicts.

use alloc::boxed::Box;
use alloc::vec;
use alloc::vec::Vec;

use super::rigid_estimate::{IdentifiedGains, RigidEstimate, RigidFit};
use super::rigid_path::{ArmDynamics, SubstepPath};
use crate::Result;

/// A joint PD servo on the arm's rigid body: gains per input (one value
/// for all, or one per input), the substeps of the simulator's (or the
/// drive's) integration per sampling gap, and the gravity its joints
/// carry (zero where the arm's gravity is compensated).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RigidPd {
    /// Position gains `k_p` (N·m/rad or N/m).
    pub kp: Vec<f64>,
    /// Velocity gains `k_v` (N·m·s/rad or N·s/m).
    pub kv: Vec<f64>,
    /// Semi-implicit Euler substeps per sampling gap (default 1; 1 to
    /// [`super::MAX_EULER_SUBSTEPS`]).
    pub euler_substeps: usize,
    /// The gravity the joints carry, in the arm's base frame (m/s²);
    /// `[0, 0, 0]` where it is compensated.
    pub gravity: [f64; 3],
    /// Identify the gains online, `kp` and `kv` the initial guess (`None`:
    /// they are known).
    #[cfg_attr(feature = "serde", serde(default))]
    pub identify: Option<RigidEstimate>,
    /// Follow `M` and `b` through the substeps (with more than one): each
    /// substep takes those of its own state along the motion of a first
    /// solve, and the command is solved again (`euler_substeps` more
    /// evaluations per step, given by the tracker's plant; see
    /// [`super::ArmDynamics`]). Off (the default), the substeps hold those
    /// of the step's start, which costs an order where the simulator's
    /// physics step is finer than the control step (docs/real-plants.md,
    /// "Physics substeps finer than the control step"). The online
    /// identification's own prediction holds them either way.
    #[cfg_attr(feature = "serde", serde(default))]
    pub follow_substeps: bool,
    /// The actuators' effort limits (N·m or N; one value for all inputs or
    /// one per input), against which the model checks its commands'
    /// torque (the health watch's `saturated`). `None` (the default): the
    /// plant's (a URDF's `effort`, none where it has none).
    #[cfg_attr(feature = "serde", serde(default))]
    pub effort: Option<Vec<f64>>,
}

/// The position gains a rigid-body servo's model takes (N·m/rad or N/m):
/// beyond them a guess is not a servo (a real arm's are 10 to 1e6).
pub const RIGID_KP_RANGE: (f64, f64) = (1e-3, 1e9);

/// The largest velocity gain a rigid-body servo's model takes (N·m·s/rad).
pub const RIGID_KV_MAX: f64 = 1e8;

/// The largest gravity (m/s², its norm) a rigid-body servo's model takes.
pub const RIGID_GRAVITY_MAX: f64 = 1e3;

impl RigidPd {
    /// Checks the gains (within [`RIGID_KP_RANGE`] and [`RIGID_KV_MAX`]),
    /// the substeps and the gravity (at most [`RIGID_GRAVITY_MAX`]).
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] naming the bad one.
    pub fn check(&self) -> Result<()> {
        self.check_values()?;
        if self.kp.is_empty() || self.kp.len() != self.kv.len() {
            return super::invalid(
                "servo kp count",
                self.kp.len() as f64,
                "give as many kp values as kv values: one value for all inputs or one per input",
            );
        }
        Ok(())
    }

    /// Checks every value as [`RigidPd::check`] does, but not that `kp`
    /// and `kv` have as many values (a bad value is named before the
    /// lengths).
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] naming the bad one.
    pub fn check_values(&self) -> Result<()> {
        let (lo, hi) = RIGID_KP_RANGE;
        if let Some(&k) = self.kp.iter().find(|k| !(**k >= lo && **k <= hi)) {
            return super::invalid(
                "servo kp",
                k,
                "a position gain of 1e-3 to 1e9 N·m/rad (or N/m) per joint",
            );
        }
        if let Some(&k) = self
            .kv
            .iter()
            .find(|k| !(**k >= 0.0 && **k <= RIGID_KV_MAX))
        {
            return super::invalid(
                "servo kv",
                k,
                "a velocity gain of 0 to 1e8 N·m·s/rad (or N·s/m) per joint",
            );
        }
        if self.euler_substeps == 0 || self.euler_substeps > super::MAX_EULER_SUBSTEPS as usize {
            return super::invalid(
                "servo euler_substeps",
                self.euler_substeps as f64,
                "1 to 10000 substeps",
            );
        }
        let g = libm::sqrt(self.gravity.iter().map(|g| g * g).sum::<f64>());
        if g.is_nan() || g > RIGID_GRAVITY_MAX {
            return super::invalid(
                "servo gravity",
                g,
                "a gravity of at most 1000 m/s² (Earth's is 9.81)",
            );
        }
        let effort = self.effort.as_deref().unwrap_or(&[]);
        if let Some(&e) = effort.iter().find(|e| e.is_nan() || **e <= 0.0) {
            return super::invalid(
                "servo effort",
                e,
                "a positive torque (N·m) or force (N) per joint, infinite for none",
            );
        }
        if self.effort.as_ref().is_some_and(Vec::is_empty) {
            return super::invalid(
                "servo effort",
                0.0,
                "give one value for all joints or one per joint",
            );
        }
        self.identify.as_ref().map_or(Ok(()), RigidEstimate::check)
    }
}

/// The model running: allocated once for `n` inputs.
#[derive(Clone, Debug)]
pub(super) struct RigidState {
    n: usize,
    /// The gains given (the guess, when identified) and those used now.
    kp0: Vec<f64>,
    kv0: Vec<f64>,
    kp: Vec<f64>,
    kv: Vec<f64>,
    substeps: usize,
    tau: f64,
    /// The substep `δ = τ / substeps`.
    dt: f64,
    /// `M(q)` and `b(q, v)` handed for this step, once `has_dynamics`.
    mass: Vec<f64>,
    bias: Vec<f64>,
    has_dynamics: bool,
    /// Whether the gains changed since `M + δKv` was factored (the next
    /// simulation refactors it).
    stale: bool,
    /// The joint velocity at the last measurement, and at the state the
    /// next command acts from (after a latency's prediction).
    v: Vec<f64>,
    v_act: Vec<f64>,
    /// The actuators' effort limits (N·m or N; +∞ for none), whether they
    /// were given with the model (the plant's then do not replace them),
    /// and whether the last command asks one for more at the start of its
    /// step.
    effort: Vec<f64>,
    effort_given: bool,
    saturated: bool,
    /// The model's prediction of the next measurement and the velocity
    /// there, once `predicted`: the measurement corrects the velocity.
    x_next: Vec<f64>,
    v_next: Vec<f64>,
    predicted: bool,
    /// Whether this step's measurement has corrected the velocity.
    observed: bool,
    /// Whether this step's joint velocity was measured (into `v`).
    velocity_given: bool,
    /// The gains identified online, when asked for.
    estimator: Option<RigidFit>,
    /// The substeps' own dynamics, when followed
    /// ([`RigidPd::follow_substeps`], once a source is given).
    path: Option<SubstepPath>,
    follow: bool,
    /// The step's target, kept across the two solves of a followed path.
    target: Vec<f64>,
    /// `(M + δKv)` factored, the end's sensitivity to the command, and
    /// their workspaces.
    lhs: Vec<f64>,
    sens: Vec<f64>,
    sens_v: Vec<f64>,
    work: Vec<f64>,
    pivots: Vec<usize>,
    sens_pivots: Vec<usize>,
    q: Vec<f64>,
    qv: Vec<f64>,
    base: Vec<f64>,
    /// The estimator's simulation: `M + δKv(θ̂)` factored, and the
    /// sensitivities of position and velocity to `θ` (n × 2n).
    est_lhs: Vec<f64>,
    est_pivots: Vec<usize>,
    est_kv: Vec<f64>,
    est_v: Vec<f64>,
    est_dq: Vec<f64>,
    est_dv: Vec<f64>,
    est_col: Vec<f64>,
    /// The inverses of `M + δKv` (the law's and the estimate's) and the
    /// sensitivities' forcing (n × n, n × 2n).
    inv: Vec<f64>,
    rhs: Vec<f64>,
    est_inv: Vec<f64>,
    est_rhs: Vec<f64>,
}

impl RigidState {
    /// The model for `n` inputs at sampling gap `tau`.
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] for gains neither one nor one per input.
    pub(super) fn new(model: &RigidPd, tau: f64, n: usize) -> Result<Self> {
        let per_input = |v: &[f64], what: &'static str| -> Result<Vec<f64>> {
            match v.len() {
                1 => Ok(vec![v[0]; n]),
                len if len == n => Ok(v.to_vec()),
                len => Err(crate::InputError::DimensionMismatch {
                    what,
                    expected: n,
                    found: len,
                }
                .into()),
            }
        };
        let (kp, kv) = (
            per_input(&model.kp, "servo kp")?,
            per_input(&model.kv, "servo kv")?,
        );
        let z = || vec![0.0; n];
        Ok(Self {
            n,
            kp0: kp.clone(),
            kv0: kv.clone(),
            kp,
            kv,
            substeps: model.euler_substeps,
            tau,
            dt: tau / model.euler_substeps as f64,
            mass: vec![0.0; n * n],
            bias: z(),
            has_dynamics: false,
            stale: false,
            v: z(),
            v_act: z(),
            effort: match &model.effort {
                Some(e) => per_input(e, "servo effort")?,
                None => vec![f64::INFINITY; n],
            },
            effort_given: model.effort.is_some(),
            saturated: false,
            x_next: z(),
            v_next: z(),
            predicted: false,
            observed: false,
            velocity_given: false,
            estimator: model.identify.map(|e| RigidFit::new(e, n)),
            path: None,
            follow: model.follow_substeps && model.euler_substeps > 1,
            target: z(),
            lhs: vec![0.0; n * n],
            sens: vec![0.0; n * n],
            sens_v: vec![0.0; n * n],
            work: vec![0.0; n * n],
            pivots: vec![0; n],
            sens_pivots: vec![0; n],
            q: z(),
            qv: z(),
            base: z(),
            est_lhs: vec![0.0; n * n],
            est_pivots: vec![0; n],
            est_kv: z(),
            est_v: z(),
            est_dq: vec![0.0; 2 * n * n],
            est_dv: vec![0.0; 2 * n * n],
            est_col: z(),
            inv: vec![0.0; n * n],
            rhs: vec![0.0; n * n],
            est_inv: vec![0.0; n * n],
            est_rhs: vec![0.0; 2 * n * n],
        })
    }

    /// How far joint `i` moves over a step per unit of its command's gap,
    /// `∂q_end,i/∂c_i` of the last inversion (0 before one).
    pub(super) fn command_gain(&self, i: usize) -> f64 {
        self.sens.get(i * self.n + i).copied().unwrap_or(0.0)
    }

    /// The joint velocity at the state the next command acts from.
    pub(super) fn acting_velocity(&self) -> &[f64] {
        &self.v_act
    }

    /// The gains of joint `i` as identified, once accepted.
    pub(super) fn identified(&self, i: usize) -> Option<IdentifiedGains> {
        self.estimator
            .as_ref()?
            .identified(i, self.kp0[i], self.kv0[i])
    }

    /// Why no fit has been accepted yet (`None` once one has, or without an
    /// estimate).
    pub(super) fn not_identified(&self) -> Option<super::NotIdentified> {
        self.estimator.as_ref()?.not_identified()
    }

    /// Moves `x` (the measurement) through the `latency` commands still in
    /// flight (`command(j)`, oldest first) with the last dynamics handed;
    /// the velocity there becomes the acting one.
    pub(super) fn predict<'a>(
        &mut self,
        x: &mut [f64],
        latency: usize,
        command: impl Fn(usize) -> &'a [f64],
    ) {
        self.observe(x);
        let mut v = core::mem::take(&mut self.v_act);
        v.copy_from_slice(&self.v);
        if self.has_dynamics {
            for j in 0..latency {
                self.simulate(x, &mut v, command(j));
            }
        }
        self.v_act = v;
    }

    /// Takes `M(q)` (n × n, row-major) and `b(q, v)` for this step.
    pub(super) fn set_dynamics(&mut self, mass: &[f64], bias: &[f64]) -> Result<()> {
        crate::check_input("mass matrix", mass, self.n * self.n)?;
        crate::check_input("bias forces", bias, self.n)?;
        self.mass.copy_from_slice(mass);
        self.bias.copy_from_slice(bias);
        if !factor(
            &mut self.lhs,
            &self.mass,
            &self.kv,
            self.dt,
            &mut self.pivots,
        ) {
            return super::invalid("mass matrix", 0.0, "M + dt·Kv is singular");
        }
        self.has_dynamics = true;
        self.stale = false;
        if let Some(p) = self.path.as_mut() {
            p.ready = false;
        }
        Ok(())
    }

    /// Whether the model follows the dynamics through its substeps and
    /// waits for their source ([`RigidState::set_source`]).
    pub(super) fn follows_substeps(&self) -> bool {
        self.follow
    }

    /// The source of the substeps' dynamics (see
    /// [`RigidPd::follow_substeps`]); nothing unless the model follows them.
    pub(super) fn set_source(&mut self, source: Box<dyn ArmDynamics>) {
        if self.follow {
            self.path = Some(SubstepPath::new(source, self.n, self.substeps));
        }
    }

    /// Refactors `M + δKv` if the gains changed since (the last `M` handed).
    fn refactor(&mut self) {
        if self.stale {
            let (lhs, pivots) = (&mut self.lhs, &mut self.pivots);
            self.has_dynamics = factor(lhs, &self.mass, &self.kv, self.dt, pivots);
            self.stale = false;
        }
    }

    /// Simulates the substeps from `(x, v)` under `command` into `x`, `v`.
    /// Substep `j` uses its own dynamics once a followed path is ready
    /// (and records its starting state while a first solve's motion is
    /// traced), those of the step's start otherwise.
    fn simulate(&mut self, x: &mut [f64], v: &mut [f64], command: &[f64]) {
        self.refactor();
        let (n, dt) = (self.n, self.dt);
        for j in 0..self.substeps {
            if let Some(p) = self.path.as_mut().filter(|p| p.recording) {
                p.record(j, x, v);
            }
            let (lhs, bias, pivots) = match self.path.as_ref().filter(|p| p.ready) {
                Some(p) => p.system(j),
                None => (&self.lhs[..], &self.bias[..], &self.pivots[..]),
            };
            for i in 0..n {
                self.q[i] = dt * (self.kp[i] * (command[i] - x[i]) - self.kv[i] * v[i] - bias[i]);
            }
            lu_solve(lhs, n, pivots, &mut self.q);
            for i in 0..n {
                v[i] += self.q[i];
                x[i] += dt * v[i];
            }
        }
    }

    /// Where the joints go from `x` (with the model's velocity) under
    /// `command`, into `out`.
    pub(super) fn end(&mut self, x: &[f64], command: &[f64], out: &mut [f64]) {
        if !self.has_dynamics {
            out.copy_from_slice(command);
            return;
        }
        out.copy_from_slice(x);
        let mut v = core::mem::take(&mut self.qv);
        v.copy_from_slice(&self.v_act);
        self.simulate(out, &mut v, command);
        self.qv = v;
    }

    /// Turns the target in `next` into the command that takes the joints
    /// there from `x_k`: the end is affine in the command, so one solve
    /// with its sensitivity `∂q_end/∂c`.
    pub(super) fn invert(&mut self, x_k: &[f64], next: &mut [f64]) -> Result<()> {
        if !self.has_dynamics {
            return Ok(());
        }
        if self.substeps == 1 {
            self.invert_one(x_k, next);
        } else {
            self.invert_substeps(x_k, next)?;
        }
        self.saturated = self.asks_beyond_effort(x_k, next);
        Ok(())
    }

    /// The plant's effort limits (+∞ entries: none), unless the model was
    /// given its own.
    pub(super) fn set_efforts(&mut self, effort: &[f64]) {
        if !self.effort_given {
            self.effort.copy_from_slice(effort);
        }
    }

    /// Whether the last command asked an actuator for more than its effort.
    pub(super) fn saturated(&self) -> bool {
        self.saturated
    }

    /// Whether the PD torque `k_p (c − x) − k_v v` at the start of the step
    /// passes an actuator's effort limit.
    fn asks_beyond_effort(&self, x_k: &[f64], command: &[f64]) -> bool {
        (0..self.n).any(|i| {
            let torque = self.kp[i] * (command[i] - x_k[i]) - self.kv[i] * self.v_act[i];
            torque.abs() > self.effort[i]
        })
    }

    /// [`RigidState::invert`] through several substeps: the end is affine
    /// in the command, solved with its sensitivity; on a followed path,
    /// solved again with each substep's dynamics along the first solve's
    /// motion.
    fn invert_substeps(&mut self, x_k: &[f64], next: &mut [f64]) -> Result<()> {
        if self.path.is_none() {
            return self.solve_substeps(x_k, next);
        }
        self.target.copy_from_slice(next);
        self.solve_substeps(x_k, next)?;
        let mut end = core::mem::take(&mut self.base);
        if let Some(p) = self.path.as_mut() {
            p.recording = true;
        }
        self.end(x_k, next, &mut end);
        self.base = end;
        let (kv, dt) = (&self.kv, self.dt);
        if let Some(p) = self.path.as_mut() {
            p.recording = false;
            p.evaluate(kv, dt)?;
        }
        next.copy_from_slice(&self.target);
        self.solve_substeps(x_k, next)
    }

    /// One solve of [`RigidState::invert_substeps`].
    fn solve_substeps(&mut self, x_k: &[f64], next: &mut [f64]) -> Result<()> {
        let n = self.n;
        // The end under the command x_k.
        let mut base = core::mem::take(&mut self.base);
        self.end(x_k, x_k, &mut base);
        self.sensitivity();
        for i in 0..n {
            next[i] -= base[i];
        }
        self.base = base;
        self.work.copy_from_slice(&self.sens);
        if !lu_in_place(&mut self.work, n, &mut self.sens_pivots) {
            return super::invalid("servo", 0.0, "the end does not depend on the command");
        }
        lu_solve(&self.work, n, &self.sens_pivots, next);
        for (c, x) in next.iter_mut().zip(x_k) {
            *c += x;
        }
        Ok(())
    }

    /// The inversion in closed form for one substep `δ = τ`: with
    /// `v' = (x* − x)/δ`, `c = x + K_p⁻¹(A(v' − v)/δ + K_v v + b)`,
    /// `A = M + δK_v` (no solve). The step gain per joint is taken as
    /// `δ² k_p / A_ii` (a lower bound of `∂x'_i/∂c_i`).
    fn invert_one(&mut self, x_k: &[f64], next: &mut [f64]) {
        let (n, dt) = (self.n, self.dt);
        for i in 0..n {
            self.q[i] = ((next[i] - x_k[i]) / dt - self.v_act[i]) / dt;
        }
        for i in 0..n {
            let row = &self.mass[i * n..(i + 1) * n];
            let a_dv: f64 = row.iter().zip(&self.q).map(|(m, d)| m * d).sum::<f64>()
                + dt * self.kv[i] * self.q[i];
            let force = a_dv + self.kv[i] * self.v_act[i] + self.bias[i];
            next[i] = x_k[i] + force / self.kp[i];
            self.sens[i * n + i] = dt * dt * self.kp[i] / (row[i] + dt * self.kv[i]);
        }
    }

    /// `∂q_end/∂c` into `sens`: `S_v ← S_v + A⁻¹δ(Kp(I − S_q) − Kv S_v)`,
    /// `S_q ← S_q + δ S_v`, from zero, per substep.
    fn sensitivity(&mut self) {
        let (n, dt) = (self.n, self.dt);
        self.sens.iter_mut().for_each(|s| *s = 0.0);
        self.sens_v.iter_mut().for_each(|s| *s = 0.0);
        let on_path = self.path.as_ref().is_some_and(|p| p.ready);
        if !on_path {
            inverse(&self.lhs, n, &self.pivots, &mut self.inv, &mut self.q);
        }
        for j in 0..self.substeps {
            for i in 0..n {
                for col in 0..n {
                    let eye = if i == col { 1.0 } else { 0.0 };
                    let (sq, sv) = (self.sens[i * n + col], self.sens_v[i * n + col]);
                    self.rhs[i * n + col] = dt * (self.kp[i] * (eye - sq) - self.kv[i] * sv);
                }
            }
            let inv = match self.path.as_ref().filter(|p| p.ready) {
                Some(p) => p.inverse(j),
                None => &self.inv[..],
            };
            multiply_add(inv, &self.rhs, n, n, &mut self.sens_v);
            for (s, sv) in self.sens.iter_mut().zip(&self.sens_v) {
                *s += dt * sv;
            }
        }
    }

    /// The step's measurement `x_k`, once: the velocity there is the
    /// predicted one corrected by the measurement (exact for one Euler
    /// substep, where `x_k = x_{k−1} + τ v_k`), and the gains learn from it.
    pub(super) fn observe(&mut self, x_k: &[f64]) {
        if self.observed || !(self.predicted || self.velocity_given) {
            return;
        }
        if !self.velocity_given {
            let predicted = self.v_next.iter().zip(&self.x_next);
            for ((v, (vn, xn)), x) in self.v.iter_mut().zip(predicted).zip(x_k) {
                *v = vn + (x - xn) / self.tau;
            }
        }
        self.v_act.copy_from_slice(&self.v);
        if self.predicted {
            self.learn(x_k);
        }
        self.observed = true;
    }

    /// The step's joint velocity, measured: the model takes it instead of
    /// its own estimate (which, over several Euler substeps, the positions
    /// alone do not give exactly).
    pub(super) fn measure_velocity(&mut self, v: &[f64]) -> Result<()> {
        crate::check_input("joint velocity", v, self.n)?;
        self.v.copy_from_slice(v);
        self.v_act.copy_from_slice(v);
        self.velocity_given = true;
        Ok(())
    }

    /// After the step from measurement `x_k` under the acting `command`:
    /// the prediction of the next measurement (and the estimate's).
    pub(super) fn commit(&mut self, x_k: &[f64], command: &[f64]) {
        if !self.has_dynamics {
            return;
        }
        self.observe(x_k);
        if let Some(mut est) = self.estimator.take() {
            self.predict_estimate(&mut est, x_k, command);
            self.estimator = Some(est);
        }
        self.x_next.copy_from_slice(x_k);
        let (mut x, mut v) = (
            core::mem::take(&mut self.x_next),
            core::mem::take(&mut self.v_next),
        );
        v.copy_from_slice(&self.v);
        self.simulate(&mut x, &mut v, command);
        (self.x_next, self.v_next) = (x, v);
        if let Some(p) = self.path.as_mut() {
            // The next step's latency prediction holds its start's dynamics.
            p.ready = false;
        }
        self.predicted = true;
        self.observed = false;
        self.velocity_given = false;
    }

    /// The estimator's step: the measurement corrects the gains, and the
    /// law takes them as its trust allows (from the next dynamics handed).
    fn learn(&mut self, x_k: &[f64]) {
        let Some(est) = self.estimator.as_mut() else {
            return;
        };
        est.observe(x_k, &mut self.est_col);
        let n = self.n;
        for i in 0..n {
            self.kp[i] = self.kp0[i] * est.used(i);
            self.kv[i] = self.kv0[i] * est.used(n + i);
        }
        // M + δKv with these gains: factored by the next simulation, or by
        // the next dynamics handed.
        self.stale = true;
    }

    /// The estimate's prediction of the next measurement from `(x_k, v)`
    /// under `command`, with `∂x/∂θ` (kp's relative to the guess, then
    /// kv's), through the substeps.
    fn predict_estimate(&mut self, est: &mut RigidFit, x_k: &[f64], command: &[f64]) {
        let (n, dt) = (self.n, self.dt);
        let m = 2 * n;
        for i in 0..n {
            self.est_kv[i] = self.kv0[i] * est.theta[n + i];
        }
        est.predicted = factor(
            &mut self.est_lhs,
            &self.mass,
            &self.est_kv,
            dt,
            &mut self.est_pivots,
        );
        if !est.predicted {
            return;
        }
        inverse(
            &self.est_lhs,
            n,
            &self.est_pivots,
            &mut self.est_inv,
            &mut self.est_col,
        );
        let (x, v) = (&mut est.prediction, &mut self.est_v);
        x.copy_from_slice(x_k);
        v.copy_from_slice(&self.v);
        self.est_dq.iter_mut().for_each(|d| *d = 0.0);
        self.est_dv.iter_mut().for_each(|d| *d = 0.0);
        for _ in 0..self.substeps {
            // The substep's velocity change.
            for i in 0..n {
                let kp = self.kp0[i] * est.theta[i];
                self.q[i] = dt * (kp * (command[i] - x[i]) - self.est_kv[i] * v[i] - self.bias[i]);
            }
            lu_solve(&self.est_lhs, n, &self.est_pivots, &mut self.q);
            // Its sensitivity to every parameter at once: A⁻¹ times the
            // forcing's, column by parameter.
            for i in 0..n {
                let kp = self.kp0[i] * est.theta[i];
                let row = &mut self.est_rhs[i * m..(i + 1) * m];
                let (dq, dv) = (
                    &self.est_dq[i * m..(i + 1) * m],
                    &self.est_dv[i * m..(i + 1) * m],
                );
                for ((r, q), w) in row.iter_mut().zip(dq).zip(dv) {
                    *r = dt * (-kp * q - self.est_kv[i] * w);
                }
                row[i] += dt * self.kp0[i] * (command[i] - x[i]);
                row[n + i] -= dt * self.kv0[i] * (v[i] + self.q[i]);
            }
            multiply_add(&self.est_inv, &self.est_rhs, n, m, &mut self.est_dv);
            for (q, w) in self.est_dq.iter_mut().zip(&self.est_dv) {
                *q += dt * w;
            }
            for i in 0..n {
                v[i] += self.q[i];
                x[i] += dt * v[i];
            }
        }
        est.sens.copy_from_slice(&self.est_dq);
    }

    /// Forgets the velocity, the dynamics and what was learnt (the arm at rest).
    pub(super) fn reset(&mut self) {
        self.v.iter_mut().for_each(|v| *v = 0.0);
        self.v_act.iter_mut().for_each(|v| *v = 0.0);
        self.has_dynamics = false;
        self.predicted = false;
        self.observed = false;
        self.velocity_given = false;
        if let Some(e) = self.estimator.as_mut() {
            e.reset();
            self.kp.copy_from_slice(&self.kp0);
            self.kv.copy_from_slice(&self.kv0);
        }
    }
}

/// The inverse of the matrix whose factors [`lu_in_place`] left in `lu`,
/// row-major into `inv` (`col` is scratch of length n).
pub(super) fn inverse(lu: &[f64], n: usize, pivots: &[usize], inv: &mut [f64], col: &mut [f64]) {
    for j in 0..n {
        col.iter_mut()
            .enumerate()
            .for_each(|(i, c)| *c = if i == j { 1.0 } else { 0.0 });
        lu_solve(lu, n, pivots, col);
        for (i, c) in col.iter().enumerate() {
            inv[i * n + j] = *c;
        }
    }
}

/// `out += a · b` for `a` n × n and `b`, `out` n × m, row-major.
fn multiply_add(a: &[f64], b: &[f64], n: usize, m: usize, out: &mut [f64]) {
    for (a_row, out_row) in a.chunks_exact(n).zip(out.chunks_exact_mut(m)) {
        for (w, b_row) in a_row.iter().zip(b.chunks_exact(m)) {
            for (o, x) in out_row.iter_mut().zip(b_row) {
                *o += w * x;
            }
        }
    }
}

/// Factors `M + δ·diag(kv)` into `lhs`; false when singular.
pub(super) fn factor(
    lhs: &mut [f64],
    mass: &[f64],
    kv: &[f64],
    dt: f64,
    pivots: &mut [usize],
) -> bool {
    let n = kv.len();
    lhs.copy_from_slice(mass);
    for (i, k) in kv.iter().enumerate() {
        lhs[i * n + i] += dt * k;
    }
    lu_in_place(lhs, n, pivots)
}

/// LU with partial pivoting of the n × n row-major `a` in place; false
/// when a pivot vanishes.
fn lu_in_place(a: &mut [f64], n: usize, pivots: &mut [usize]) -> bool {
    let a = &mut a[..n * n];
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for k in 0..n {
        let (mut p, mut best) = (k, a[k * n + k].abs());
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > best {
                (p, best) = (i, v);
            }
        }
        pivots[k] = p;
        if best.is_nan() || best <= 1e-14 * scale {
            return false;
        }
        if p != k {
            let (top, bottom) = a.split_at_mut(p * n);
            top[k * n..(k + 1) * n].swap_with_slice(&mut bottom[..n]);
        }
        let (upper, lower) = a.split_at_mut((k + 1) * n);
        let pivot_row = &upper[k * n..];
        let inv = 1.0 / pivot_row[k];
        for row in lower.chunks_exact_mut(n) {
            let f = row[k] * inv;
            row[k] = f;
            for (x, u) in row[k + 1..].iter_mut().zip(&pivot_row[k + 1..]) {
                *x -= f * u;
            }
        }
    }
    true
}

/// Solves `a x = b` in place with the factors of [`lu_in_place`].
pub(super) fn lu_solve(a: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
    let (a, b) = (&a[..n * n], &mut b[..n]);
    for (k, &p) in pivots.iter().enumerate().take(n) {
        b.swap(k, p);
    }
    for i in 1..n {
        let row = &a[i * n..i * n + i];
        let s: f64 = row.iter().zip(&b[..i]).map(|(l, x)| l * x).sum();
        b[i] -= s;
    }
    for k in (0..n).rev() {
        let row = &a[k * n..(k + 1) * n];
        let s: f64 = row[k + 1..]
            .iter()
            .zip(&b[k + 1..])
            .map(|(u, x)| u * x)
            .sum();
        b[k] = (b[k] - s) / row[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_systems_that_need_pivoting() {
        // A zero leading pivot, and a 3 x 3 with rows swapped twice.
        for (a, x) in [
            (vec![0.0, 2.0, 3.0, 1.0], vec![1.0, -2.0]),
            (
                vec![1e-3, 4.0, 1.0, 2.0, 1.0, 5.0, 8.0, -1.0, 0.5],
                vec![0.5, -1.5, 2.0],
            ),
        ] {
            let n = x.len();
            let mut b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect();
            let (mut f, mut p) = (a.clone(), vec![0; n]);
            assert!(lu_in_place(&mut f, n, &mut p));
            lu_solve(&f, n, &p, &mut b);
            for (got, want) in b.iter().zip(&x) {
                assert!((got - want).abs() < 1e-13, "{b:?} vs {x:?}");
            }
        }
        assert!(!lu_in_place(&mut [1.0, 2.0, 2.0, 4.0], 2, &mut [0; 2]));
    }

    #[test]
    fn effort_limits_given_with_the_model_replace_the_plant_s() {
        let model = |effort: Option<Vec<f64>>| RigidPd {
            kp: vec![100.0],
            kv: vec![10.0],
            euler_substeps: 1,
            gravity: [0.0; 3],
            identify: None,
            follow_substeps: false,
            effort,
        };
        // A target 0.1 rad away within 1 ms asks for far more than 5 N·m.
        let saturated = |effort: Option<Vec<f64>>, plant: [f64; 2]| {
            let mut s = RigidState::new(&model(effort), 1e-3, 2).unwrap();
            s.set_efforts(&plant);
            s.set_dynamics(&[1.0, 0.0, 0.0, 1.0], &[0.0, 0.0]).unwrap();
            let mut c = [0.1, 0.0];
            s.invert(&[0.0, 0.0], &mut c).unwrap();
            s.saturated()
        };
        let none = [f64::INFINITY; 2];
        assert!(!saturated(None, none));
        assert!(saturated(None, [5.0, 5.0]));
        assert!(saturated(Some(vec![5.0]), none));
        assert!(
            !saturated(Some(vec![1e9, 1e9]), [5.0, 5.0]),
            "the model's own replace the plant's"
        );
        for bad in [vec![0.0], vec![-1.0], vec![f64::NAN], vec![]] {
            assert!(model(Some(bad.clone())).check().is_err(), "{bad:?}");
        }
        assert!(model(Some(vec![f64::INFINITY])).check().is_ok());
        assert!(RigidState::new(&model(Some(vec![1.0, 2.0, 3.0])), 1e-3, 2).is_err());
    }

    #[test]
    fn the_command_takes_the_model_to_its_target_through_the_substeps() {
        let model = RigidPd {
            kp: vec![900.0, 400.0],
            kv: vec![90.0, 40.0],
            euler_substeps: 3,
            gravity: [0.0; 3],
            identify: None,
            follow_substeps: false,
            effort: None,
        };
        model.check().unwrap();
        let mut s = RigidState::new(&model, 3e-3, 2).unwrap();
        s.set_dynamics(&[0.8, 0.3, 0.3, 0.5], &[0.4, -0.2]).unwrap();
        let x = [0.1, -0.2];
        let mut c = [0.102, -0.199];
        s.invert(&x, &mut c).unwrap();
        let mut end = [0.0; 2];
        s.end(&x, &c, &mut end);
        assert!(
            (end[0] - 0.102).abs() < 1e-15 && (end[1] + 0.199).abs() < 1e-15,
            "{end:?}"
        );
        // One substep: the closed form, the same end.
        let one = RigidPd {
            euler_substeps: 1,
            ..model.clone()
        };
        let mut s = RigidState::new(&one, 1e-3, 2).unwrap();
        s.set_dynamics(&[0.8, 0.3, 0.3, 0.5], &[0.4, -0.2]).unwrap();
        s.v_act.copy_from_slice(&[0.3, -0.1]);
        let mut c = [0.1004, -0.2003];
        s.invert(&x, &mut c).unwrap();
        s.end(&x, &c, &mut end);
        assert!(
            (end[0] - 0.1004).abs() < 1e-15 && (end[1] + 0.2003).abs() < 1e-15,
            "{end:?}"
        );
        let bad = RigidPd {
            euler_substeps: 0,
            ..model
        };
        assert!(bad.check().is_err());
    }
}

//! The PD servos of an arm's joints on its rigid body, coupled through the
//! arm's mass matrix (docs/real-plants.md, "The arm's own dynamics"): per
//! step the caller hands the law `M(q)` and the bias forces `b(q, v)`
//! ([`super::Law::set_dynamics`]); the law commands what takes the joints
//! to its target after the simulator's semi-implicit Euler substeps,
//! `(M + δKv)(v' − v) = δ(Kp(c − q) − Kv v − b)`, `q' = q + δv'`, and
//! keeps the joint velocity that model predicts.

use alloc::vec;
use alloc::vec::Vec;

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
    /// Semi-implicit Euler substeps per sampling gap (default 1).
    pub euler_substeps: usize,
    /// The gravity the joints carry, in the arm's base frame (m/s²);
    /// `[0, 0, 0]` where it is compensated.
    pub gravity: [f64; 3],
}

impl RigidPd {
    /// Checks the gains and the substeps.
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] naming the bad one.
    pub fn check(&self) -> Result<()> {
        if self.kp.is_empty() || self.kp.len() != self.kv.len() {
            return super::invalid(
                "servo kp",
                self.kp.len() as f64,
                "give kp and kv alike: one value for all inputs or one per input",
            );
        }
        if let Some(&k) = self.kp.iter().find(|k| !(k.is_finite() && **k > 0.0)) {
            return super::invalid("servo kp", k, "must be finite and positive");
        }
        if let Some(&k) = self.kv.iter().find(|k| !(k.is_finite() && **k >= 0.0)) {
            return super::invalid("servo kv", k, "must be finite and not negative");
        }
        if self.euler_substeps == 0 || self.euler_substeps > 10_000 {
            return super::invalid(
                "servo euler_substeps",
                self.euler_substeps as f64,
                "1 to 10000 substeps",
            );
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return super::invalid("servo gravity", f64::NAN, "must be finite");
        }
        Ok(())
    }
}

/// The model running: allocated once for `n` inputs.
#[derive(Clone, Debug)]
pub(super) struct RigidState {
    n: usize,
    kp: Vec<f64>,
    kv: Vec<f64>,
    substeps: usize,
    /// The substep `δ = τ / substeps`.
    dt: f64,
    /// `b(q, v)` handed for this step, once `has_dynamics`.
    bias: Vec<f64>,
    has_dynamics: bool,
    /// The joint velocity the model predicts at the last measurement, and
    /// at the state the next command acts from (after a latency's
    /// prediction).
    v: Vec<f64>,
    v_act: Vec<f64>,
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
        Ok(Self {
            n,
            kp: per_input(&model.kp, "servo kp")?,
            kv: per_input(&model.kv, "servo kv")?,
            substeps: model.euler_substeps,
            dt: tau / model.euler_substeps as f64,
            bias: vec![0.0; n],
            has_dynamics: false,
            v: vec![0.0; n],
            v_act: vec![0.0; n],
            lhs: vec![0.0; n * n],
            sens: vec![0.0; n * n],
            sens_v: vec![0.0; n * n],
            work: vec![0.0; n * n],
            pivots: vec![0; n],
            sens_pivots: vec![0; n],
            q: vec![0.0; n],
            qv: vec![0.0; n],
            base: vec![0.0; n],
        })
    }

    /// The joint velocity at the state the next command acts from.
    pub(super) fn acting_velocity(&self) -> &[f64] {
        &self.v_act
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
        self.bias.copy_from_slice(bias);
        let dt = self.dt;
        for (i, row) in self.lhs.chunks_exact_mut(self.n).enumerate() {
            row.copy_from_slice(&mass[i * self.n..(i + 1) * self.n]);
            row[i] += dt * self.kv[i];
        }
        if !lu_in_place(&mut self.lhs, self.n, &mut self.pivots) {
            return super::invalid("mass matrix", 0.0, "M + dt·Kv is singular");
        }
        self.has_dynamics = true;
        Ok(())
    }

    /// Simulates the substeps from `(x, v)` under `command` into `x`, `v`.
    fn simulate(&mut self, x: &mut [f64], v: &mut [f64], command: &[f64]) {
        let (n, dt) = (self.n, self.dt);
        for _ in 0..self.substeps {
            for i in 0..n {
                self.q[i] =
                    dt * (self.kp[i] * (command[i] - x[i]) - self.kv[i] * v[i] - self.bias[i]);
            }
            lu_solve(&self.lhs, n, &self.pivots, &mut self.q);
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

    /// `∂q_end/∂c` into `sens`: `S_v ← S_v + A⁻¹δ(Kp(I − S_q) − Kv S_v)`,
    /// `S_q ← S_q + δ S_v`, from zero, per substep.
    fn sensitivity(&mut self) {
        let (n, dt) = (self.n, self.dt);
        self.sens.iter_mut().for_each(|s| *s = 0.0);
        self.sens_v.iter_mut().for_each(|s| *s = 0.0);
        for _ in 0..self.substeps {
            for col in 0..n {
                for i in 0..n {
                    let eye = if i == col { 1.0 } else { 0.0 };
                    let (sq, sv) = (self.sens[i * n + col], self.sens_v[i * n + col]);
                    self.q[i] = dt * (self.kp[i] * (eye - sq) - self.kv[i] * sv);
                }
                lu_solve(&self.lhs, n, &self.pivots, &mut self.q);
                for i in 0..n {
                    self.sens_v[i * n + col] += self.q[i];
                    self.sens[i * n + col] += dt * self.sens_v[i * n + col];
                }
            }
        }
    }

    /// After the step from measurement `x_k` under the acting `command`:
    /// the velocity the model predicts at the next measurement.
    pub(super) fn commit(&mut self, x_k: &[f64], command: &[f64]) {
        if !self.has_dynamics {
            return;
        }
        let mut x = core::mem::take(&mut self.work);
        x[..self.n].copy_from_slice(x_k);
        let mut v = core::mem::take(&mut self.qv);
        v.copy_from_slice(&self.v);
        self.simulate(&mut x[..self.n], &mut v, command);
        self.v.copy_from_slice(&v);
        self.v_act.copy_from_slice(&v);
        self.qv = v;
        self.work = x;
    }

    /// Forgets the velocity and the dynamics (the arm at rest).
    pub(super) fn reset(&mut self) {
        self.v.iter_mut().for_each(|v| *v = 0.0);
        self.v_act.iter_mut().for_each(|v| *v = 0.0);
        self.has_dynamics = false;
    }
}

/// LU with partial pivoting of the n × n row-major `a` in place; false
/// when a pivot vanishes.
fn lu_in_place(a: &mut [f64], n: usize, pivots: &mut [usize]) -> bool {
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
            .unwrap_or(k);
        pivots[k] = p;
        let pivot = a[p * n + k].abs();
        if pivot.is_nan() || pivot <= 1e-14 * scale {
            return false;
        }
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
        }
        for i in k + 1..n {
            let f = a[i * n + k] / a[k * n + k];
            a[i * n + k] = f;
            for c in k + 1..n {
                a[i * n + c] -= f * a[k * n + c];
            }
        }
    }
    true
}

/// Solves `a x = b` in place with the factors of [`lu_in_place`].
fn lu_solve(a: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
    for (k, &p) in pivots.iter().enumerate().take(n) {
        b.swap(k, p);
    }
    for k in 0..n {
        for i in k + 1..n {
            b[i] -= a[i * n + k] * b[k];
        }
    }
    for k in (0..n).rev() {
        for c in k + 1..n {
            b[k] -= a[k * n + c] * b[c];
        }
        b[k] /= a[k * n + k];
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
    fn the_command_takes_the_model_to_its_target_through_the_substeps() {
        let model = RigidPd {
            kp: vec![900.0, 400.0],
            kv: vec![90.0, 40.0],
            euler_substeps: 3,
            gravity: [0.0; 3],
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
        let bad = RigidPd {
            euler_substeps: 0,
            ..model
        };
        assert!(bad.check().is_err());
    }
}

//! Secondary objectives of a redundant arm, in the task's null space
//! (docs/redundancy.md): a posture to return to, distance from the joint
//! limits, distance from singularities. Each asks for a joint velocity
//! `z(θ)`; the arm adds `τ·(I − J⁺J) z` to the task's `τθ̇ = J⁺u`, so the
//! task rate `J τθ̇ = u` is the unconstrained law's and the task error keeps
//! the formula's order, while the joints follow a smooth flow that does not
//! drift. With every objective off (the default) nothing is added: the law
//! is the paper's to the bit.
//!
//! Another objective is another term of [`Redundancy::add_rates`]; the law
//! and the plant's map do not change.

use crate::error::{ControlError, Result};

/// The secondary objectives and their gains; every gain 0 (the default) is
/// the plain minimum-norm law.
///
/// ```
/// use zd_control::Redundancy;
/// let r = Redundancy::default().with_posture(1.0).with_limit_avoidance(2.0, 0.1);
/// assert!(r.is_active() && r.manipulability == 0.0);
/// assert!(!Redundancy::default().is_active());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct Redundancy {
    /// Return to a reference configuration (the first input since the
    /// last reset unless one is given, [`crate::SerialTracker::with_posture_reference`]):
    /// `z = −λ_p (θ − θ_ref)`, with `λ_p` in 1/s (0: off).
    pub posture: f64,
    /// Stay away from the joint limits: within `limit_margin` of a limit
    /// the joint is pushed back with `λ_l · m · φ(d/m)`, where `d` is how
    /// far inside the margin it is, `m` the margin and `φ(x) = e^{−1/x}`
    /// (smooth, 0 outside the margin). `λ_l` in 1/s (0: off).
    pub limit_avoidance: f64,
    /// The margin of [`Redundancy::limit_avoidance`], as a fraction of
    /// each joint's range, in `(0, 0.5]` (default 0.1).
    pub limit_margin: f64,
    /// Stay away from singularities: `z = λ_m ∇ log √det(J Jᵀ)` over the
    /// task rows (unit-free: the same for metres or millimetres), `λ_m` in
    /// rad/s (0: off).
    pub manipulability: f64,
}

impl Default for Redundancy {
    /// Every objective off (margin 0.1 for when limit avoidance is turned on).
    fn default() -> Self {
        Self::NONE
    }
}

impl Redundancy {
    /// The posture gain a scenario or a Python call gets when it turns the
    /// posture on without one (1/s).
    pub const DEFAULT_POSTURE_GAIN: f64 = 1.0;
    /// The same for limit avoidance (1/s).
    pub const DEFAULT_LIMIT_GAIN: f64 = 1.0;
    /// The default margin of limit avoidance (a fraction of each range).
    pub const DEFAULT_LIMIT_MARGIN: f64 = 0.1;
    /// The same for manipulability (rad/s).
    pub const DEFAULT_MANIPULABILITY_GAIN: f64 = 0.1;
    /// The largest rate (rad/s or m/s) the objectives' null-space step may
    /// ask of a joint without a velocity limit; a joint with one is held to
    /// its limit. The gradient of `log det` grows without bound at a
    /// singularity: a step beyond the cap is scaled down whole (it stays in
    /// the null space), and the step says so.
    pub const RATE_CAP: f64 = 1.0;

    /// No secondary objective: the minimum-norm law.
    pub const NONE: Self = Self {
        posture: 0.0,
        limit_avoidance: 0.0,
        limit_margin: Self::DEFAULT_LIMIT_MARGIN,
        manipulability: 0.0,
    };

    /// With the posture objective at gain `gain` (1/s).
    #[must_use]
    pub fn with_posture(mut self, gain: f64) -> Self {
        self.posture = gain;
        self
    }

    /// With limit avoidance at gain `gain` (1/s) within `margin` (a
    /// fraction of each joint's range).
    #[must_use]
    pub fn with_limit_avoidance(mut self, gain: f64, margin: f64) -> Self {
        self.limit_avoidance = gain;
        self.limit_margin = margin;
        self
    }

    /// With the manipulability objective at gain `gain` (rad/s).
    #[must_use]
    pub fn with_manipulability(mut self, gain: f64) -> Self {
        self.manipulability = gain;
        self
    }

    /// The objectives on, in words (`"posture, manipulability"`).
    pub fn names(&self) -> String {
        let on = [
            (self.posture != 0.0, "posture"),
            (self.limit_avoidance != 0.0, "limit avoidance"),
            (self.manipulability != 0.0, "manipulability"),
        ];
        let names: Vec<&str> = on.iter().filter(|(o, _)| *o).map(|(_, n)| *n).collect();
        names.join(", ")
    }

    /// Whether any objective is on.
    pub fn is_active(&self) -> bool {
        self.posture != 0.0 || self.limit_avoidance != 0.0 || self.manipulability != 0.0
    }

    /// Checks every gain is finite and at least 0, and the margin in `(0, 0.5]`.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] naming the field.
    pub fn check(&self) -> Result<()> {
        for (field, v) in [
            ("posture_gain", self.posture),
            ("limit_gain", self.limit_avoidance),
            ("manipulability_gain", self.manipulability),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(ControlError::InvalidConfig {
                    field,
                    reason: format!("must be finite and at least 0, got {v}"),
                });
            }
        }
        let m = self.limit_margin;
        if !(m > 0.0 && m <= 0.5) {
            return Err(ControlError::InvalidConfig {
                field: "limit_margin",
                reason: format!("must be in (0, 0.5] (a fraction of each joint's range), got {m}"),
            });
        }
        Ok(())
    }

    /// The objectives from their options as a scenario's `[redundancy]`
    /// table and Python's keyword arguments give them: an objective turned
    /// on without a gain takes its default, a gain or margin without its
    /// objective is refused.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] naming the option (`posture_gain`, …).
    pub fn from_options(o: &RedundancyOptions) -> Result<Self> {
        let unused = |field: &'static str, needs: &str| ControlError::InvalidConfig {
            field,
            reason: format!("needs {needs}"),
        };
        let mut r = Self::NONE;
        match (o.posture, o.posture_gain) {
            (true, g) => r = r.with_posture(g.unwrap_or(Self::DEFAULT_POSTURE_GAIN)),
            (false, Some(_)) => return Err(unused("posture_gain", "posture")),
            (false, None) => {}
        }
        if o.limit_avoidance {
            r = r.with_limit_avoidance(
                o.limit_gain.unwrap_or(Self::DEFAULT_LIMIT_GAIN),
                o.limit_margin.unwrap_or(Self::DEFAULT_LIMIT_MARGIN),
            );
        } else if o.limit_gain.is_some() || o.limit_margin.is_some() {
            let field = if o.limit_gain.is_some() {
                "limit_gain"
            } else {
                "limit_margin"
            };
            return Err(unused(field, "limit_avoidance"));
        }
        if o.manipulability {
            let g = o.manipulability_gain;
            r = r.with_manipulability(g.unwrap_or(Self::DEFAULT_MANIPULABILITY_GAIN));
        } else if o.manipulability_gain.is_some() {
            return Err(unused("manipulability_gain", "manipulability"));
        }
        r.check()?;
        Ok(r)
    }

    /// Adds the posture and limit terms of `z(θ)` (1/s) at `theta` into
    /// `z`, for joints with `limits` and the posture `reference`.
    pub(crate) fn add_rates(
        &self,
        theta: &[f64],
        limits: &[(f64, f64)],
        reference: &[f64],
        z: &mut [f64],
    ) {
        if self.posture != 0.0 {
            for ((zi, t), r) in z.iter_mut().zip(theta).zip(reference) {
                *zi -= self.posture * (t - r);
            }
        }
        if self.limit_avoidance != 0.0 {
            for ((zi, &t), &(lo, hi)) in z.iter_mut().zip(theta).zip(limits) {
                *zi += self.limit_avoidance * limit_push(t, lo, hi, self.limit_margin);
            }
        }
    }
}

/// Which objectives are on and the gains given, as a scenario or a
/// Python call says them ([`Redundancy::from_options`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RedundancyOptions {
    /// The posture objective (its reference is the caller's to give).
    pub posture: bool,
    /// Its gain (1/s), default [`Redundancy::DEFAULT_POSTURE_GAIN`].
    pub posture_gain: Option<f64>,
    /// Limit avoidance.
    pub limit_avoidance: bool,
    /// Its margin, default [`Redundancy::DEFAULT_LIMIT_MARGIN`].
    pub limit_margin: Option<f64>,
    /// Its gain (1/s), default [`Redundancy::DEFAULT_LIMIT_GAIN`].
    pub limit_gain: Option<f64>,
    /// The manipulability objective.
    pub manipulability: bool,
    /// Its gain (rad/s), default [`Redundancy::DEFAULT_MANIPULABILITY_GAIN`].
    pub manipulability_gain: Option<f64>,
}

/// The push away from the limits `[lo, hi]` at `t`, within a margin of
/// `fraction` of the range: `m·(φ(d_lo/m) − φ(d_hi/m))`, 0 for an
/// unlimited joint or one well inside.
fn limit_push(t: f64, lo: f64, hi: f64, fraction: f64) -> f64 {
    let range = hi - lo;
    if !range.is_finite() || range <= 0.0 {
        return 0.0;
    }
    let m = fraction * range;
    m * (bump((lo + m - t) / m) - bump((t - (hi - m)) / m))
}

/// `e^{−1/x}` for `x > 0`, 0 otherwise: smooth everywhere, so the joint
/// flow it adds is as smooth as the formula's order needs.
fn bump(x: f64) -> f64 {
    if x > 0.0 {
        (-1.0 / x).exp()
    } else {
        0.0
    }
}

/// The gradient of `log √det(J_t J_tᵀ)` over the joints, into `grad`, for
/// the geometric Jacobian `jac` (row-major 6 × n, rows vx vy vz ωx ωy ωz,
/// linear velocity at the tip) whose task rows are its first `m`. The
/// Jacobian's derivative comes from the Jacobian itself: for `i ≤ j`,
/// `∂J_j/∂θ_i = [ω_i × v_j; ω_i × ω_j]`, for `i > j`, `[ω_j × v_i; 0]`
/// (`ω = 0` for a prismatic joint). A mimic joint's column sums several
/// joints, for which this is approximate. Returns false (and leaves `grad`
/// at 0) when `J_t J_tᵀ` is singular.
pub(crate) fn manipulability_gradient(jac: &[f64], m: usize, grad: &mut [f64]) -> bool {
    use nalgebra::{Matrix6, Vector3};
    let n = grad.len();
    grad.iter_mut().for_each(|g| *g = 0.0);
    let col = |j: usize| -> (Vector3<f64>, Vector3<f64>) {
        let at = |r: usize| jac[r * n + j];
        (
            Vector3::new(at(0), at(1), at(2)),
            Vector3::new(at(3), at(4), at(5)),
        )
    };
    // A = J_t J_tᵀ padded with the identity to 6 × 6 (its inverse holds A⁻¹).
    let mut a = Matrix6::<f64>::identity();
    for r in 0..m {
        for c in 0..m {
            a[(r, c)] = (0..n).map(|k| jac[r * n + k] * jac[c * n + k]).sum::<f64>();
        }
    }
    let Some(chol) = a.cholesky() else {
        return false;
    };
    let a_inv = chol.inverse();
    for (i, g) in grad.iter_mut().enumerate() {
        let (vi, wi) = col(i);
        // tr(A⁻¹ ∂J_t Jᵀ_t) = Σ_j (∂J_j)ᵀ A⁻¹ J_j over the task rows.
        let mut acc = 0.0;
        for j in 0..n {
            let (vj, wj) = col(j);
            let (dv, dw) = if i <= j {
                (wi.cross(&vj), wi.cross(&wj))
            } else {
                (wj.cross(&vi), Vector3::zeros())
            };
            let d = [dv.x, dv.y, dv.z, dw.x, dw.y, dw.z];
            for r in 0..m {
                for c in 0..m {
                    acc += d[r] * a_inv[(r, c)] * jac[c * n + j];
                }
            }
        }
        *g = acc;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_push_is_zero_inside_and_grows_toward_each_limit() {
        assert_eq!(limit_push(0.0, -1.0, 1.0, 0.1), 0.0);
        assert_eq!(limit_push(0.79, -1.0, 1.0, 0.1), 0.0);
        let near_hi = limit_push(0.95, -1.0, 1.0, 0.1);
        let at_hi = limit_push(1.0, -1.0, 1.0, 0.1);
        assert!(near_hi < 0.0 && at_hi < near_hi, "{near_hi} {at_hi}");
        approx::assert_relative_eq!(at_hi, -0.2 * (-1.0f64).exp(), epsilon = 1e-15);
        approx::assert_relative_eq!(limit_push(-0.95, -1.0, 1.0, 0.1), -near_hi);
        assert_eq!(limit_push(5.0, f64::NEG_INFINITY, f64::INFINITY, 0.1), 0.0);
    }

    /// `log √det(J_t J_tᵀ)` of `chain` at `q` over the first `m` rows.
    fn log_manipulability(chain: &zd_kinematics::SerialChain, q: &[f64], m: usize) -> f64 {
        let mut data = chain.data();
        chain.compute_jacobian(&mut data, q).unwrap();
        let j = data.jacobian_matrix().rows(0, m).into_owned();
        0.5 * (&j * j.transpose()).determinant().ln()
    }

    #[test]
    fn the_manipulability_gradient_matches_finite_differences() {
        let panda = zd_kinematics::samples::panda().unwrap();
        let planar = zd_kinematics::SerialChain::planar(&[1.0, 0.7, 0.5, 0.3]).unwrap();
        let cases = [
            (&panda, vec![0.3, -0.5, 0.2, -2.0, 0.4, 1.2, 0.6], 3),
            (&panda, vec![0.3, -0.5, 0.2, -2.0, 0.4, 1.2, 0.6], 6),
            (&planar, vec![0.4, 0.3, -0.2, 0.5], 2),
        ];
        for (chain, q, m) in cases {
            let mut data = chain.data();
            chain.compute_jacobian(&mut data, &q).unwrap();
            let mut grad = vec![0.0; q.len()];
            assert!(manipulability_gradient(data.jacobian(), m, &mut grad));
            for i in 0..q.len() {
                let (mut up, mut down) = (q.clone(), q.clone());
                up[i] += 1e-6;
                down[i] -= 1e-6;
                let fd = (log_manipulability(chain, &up, m) - log_manipulability(chain, &down, m))
                    / 2e-6;
                assert!(
                    (grad[i] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "m {m} joint {i}: {} vs {fd}",
                    grad[i]
                );
            }
        }
    }

    #[test]
    fn bad_gains_and_margins_are_named() {
        let e = Redundancy::default()
            .with_posture(-1.0)
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("posture_gain"), "{e}");
        let e = Redundancy::default()
            .with_limit_avoidance(1.0, 0.7)
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("limit_margin"), "{e}");
        let unused = RedundancyOptions {
            limit_gain: Some(1.0),
            ..RedundancyOptions::default()
        };
        let e = Redundancy::from_options(&unused).unwrap_err().to_string();
        assert!(
            e.contains("limit_gain") && e.contains("needs limit_avoidance"),
            "{e}"
        );
        let on = RedundancyOptions {
            posture: true,
            manipulability: true,
            ..RedundancyOptions::default()
        };
        let r = Redundancy::from_options(&on).unwrap();
        assert_eq!((r.posture, r.manipulability), (1.0, 0.1));
        let e = Redundancy::default()
            .with_manipulability(f64::NAN)
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("manipulability_gain"), "{e}");
        assert!(Redundancy::default().check().is_ok());
    }
}

//! The generic ZD solver for time-varying nonlinear systems `f(x, t) = 0` (docs/formulas.md).

use alloc::vec;
use alloc::vec::Vec;

use nalgebra::Dyn;

use crate::backward::BackwardEstimator;
use crate::error::check_finite;
use crate::formula::Formula;
use crate::law::{Derivative, Law, LimitPolicy};
use crate::linalg::{min_norm_scratch_len, min_norm_solve, Damping, SolveInfo};
use crate::stepper::StabilityPolicy;
use crate::{CoreError, Result};

/// The Jacobian `H = ∂f/∂x` that [`Problem::evaluate`] writes: an `m × n`
/// nalgebra matrix view. Index it as `jac[(i, j)]` (row `i`, column `j`) or
/// copy a matrix into it with `jac.copy_from(&h)`; its storage order is the
/// solver's business, so no layout can be mistaken for another.
pub type JacobianMut<'a> = nalgebra::MatrixViewMut<'a, f64, Dyn, Dyn, Dyn, Dyn>;

/// A time-varying system `f(x, t) = 0`, `f: Rⁿ × R → Rᵐ`, as the ZD solver sees it.
pub trait Problem {
    /// `(m, n)`: length of `f` and of `x`.
    fn dims(&self) -> (usize, usize);

    /// Writes `f(x, t)` into `f` (length m) and `H = ∂f/∂x` into the
    /// `m × n` view `jac`.
    fn evaluate(&mut self, x: &[f64], t: f64, f: &mut [f64], jac: &mut JacobianMut<'_>);

    /// Writes `f_t = ∂f/∂t` at `(x, t)` into `ft` and returns true, or returns
    /// false when the problem does not know it (the default).
    fn time_derivative(&mut self, x: &[f64], t: f64, ft: &mut [f64]) -> bool {
        let _ = (x, t, ft);
        false
    }
}

/// Settings of a [`ZdSolver`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct SolverConfig {
    /// Sampling gap `τ > 0`.
    pub tau: f64,
    /// Gain `h = λτ`, checked against the formula's stable range.
    pub h: f64,
    /// Where `f_t` comes from: [`Problem::time_derivative`] (known), or
    /// estimated with backward differences of the formula's order,
    /// `τ·f_t ≈ ∇_p f_k − H_k ∇_p x_k` (the total derivative of `f` along the
    /// computed trajectory minus its `x`-part), from `f` and `x` at current
    /// and past instants.
    pub derivative: Derivative,
    /// Damped least squares near singular `H`.
    pub damping: Damping,
    /// Whether a 0-unstable formula is accepted.
    pub stability: StabilityPolicy,
}

impl Default for SolverConfig {
    /// `τ = 1 ms`, `h = 0.1` ([`crate::DEFAULT_TAU`], [`crate::DEFAULT_H`]);
    /// the rest as [`SolverConfig::new`].
    fn default() -> Self {
        Self::new(crate::DEFAULT_TAU, crate::DEFAULT_H)
    }
}

impl SolverConfig {
    /// `τ`, `h`, derivative known, default damping, 0-stable formulas only.
    pub fn new(tau: f64, h: f64) -> Self {
        Self {
            tau,
            h,
            derivative: Derivative::Known,
            damping: Damping::DEFAULT,
            stability: StabilityPolicy::RequireZeroStable,
        }
    }
}

crate::with_setters!(SolverConfig {
    /// With this sampling gap `τ`.
    with_tau: tau: f64,
    /// With this gain `h`.
    with_h: h: f64,
    /// With `f_t` known or estimated.
    with_derivative: derivative: Derivative,
    /// With this damping near singular `H`.
    with_damping: damping: Damping,
    /// With this stability policy.
    with_stability: stability: StabilityPolicy,
});

/// Discrete-time ZD for `f(x_{k+1}, t_{k+1}) = 0`: during `[t_k, t_{k+1})`
/// it predicts `x_{k+1}` from
/// `τẋ_k := −H⁺(x_k, t_k)(h·f(x_k, t_k) + τ·f_t(x_k, t_k))` and the formula.
///
/// All buffers are allocated in [`ZdSolver::new`]; [`ZdSolver::step`] does not allocate.
///
/// # Example
/// ```
/// use zd_core::{catalogue, JacobianMut, Problem, SolverConfig, ZdSolver};
/// /// f(x, t) = x − sin t: the solution is x*(t) = sin t.
/// struct Sine;
/// impl Problem for Sine {
///     fn dims(&self) -> (usize, usize) { (1, 1) }
///     fn evaluate(&mut self, x: &[f64], t: f64, f: &mut [f64], jac: &mut JacobianMut<'_>) {
///         f[0] = x[0] - t.sin();
///         jac[(0, 0)] = 1.0;
///     }
///     fn time_derivative(&mut self, _x: &[f64], t: f64, ft: &mut [f64]) -> bool {
///         ft[0] = -t.cos();
///         true
///     }
/// }
/// let tau = 0.01;
/// let mut solver = ZdSolver::new(catalogue("ZD-III").unwrap(), &Sine, SolverConfig::new(tau, 0.1)).unwrap();
/// let (mut x, mut next) = ([0.0], [0.0]);
/// for k in 0..2000 {
///     solver.step(&mut Sine, &x, k as f64 * tau, &mut next).unwrap();
///     x = next;
/// }
/// assert!((x[0] - (2000.0 * tau).sin()).abs() < 1e-7);
/// ```
#[derive(Clone, Debug)]
pub struct ZdSolver {
    config: SolverConfig,
    m: usize,
    n: usize,
    law: Law,
    f_history: BackwardEstimator<Vec<f64>>,
    x_history: BackwardEstimator<Vec<f64>>,
    f: Vec<f64>,
    jac: Vec<f64>,
    /// The feed-forward `−τ·f_t` (known or estimated).
    rhs: Vec<f64>,
    /// The rate command `u = −τ·f_t − h·f`.
    u: Vec<f64>,
    xdot: Vec<f64>,
    dx: Vec<f64>,
    scratch: Vec<f64>,
    last: Option<SolveInfo>,
    /// `H` at the previous step, for the coupling check.
    jac_prev: Vec<f64>,
    /// Steps since the last reset.
    taken: usize,
    /// The formula's stability margin at `h`, and what one unit of
    /// `‖ΔH‖/σ_min` costs of it (1, or the backward weights' sum in
    /// estimated mode).
    margin: f64,
    coupling_weight: f64,
    /// Consecutive steps whose coupling reached the margin.
    over: usize,
    /// faer's kernels for large systems (feature `faer`, from
    /// [`crate::DENSE_CROSSOVER`] rows).
    #[cfg(feature = "faer")]
    dense: Option<crate::DenseWorkspace>,
}

/// The row-major `m × n` buffer `data` as a matrix view.
fn row_major(data: &mut [f64], m: usize, n: usize) -> JacobianMut<'_> {
    // Row i, column j at i·n + j: a row stride of n, a column stride of 1.
    JacobianMut::from_slice_with_strides_generic(data, Dyn(m), Dyn(n), Dyn(n), Dyn(1))
}

/// Consecutive steps over the stability margin that end a run with
/// [`CoreError::Uncertified`]: a transient (the state moving fast toward the
/// solution, `H` with it) passes; a Jacobian that keeps changing too fast
/// does not.
pub const UNCERTIFIED_STEPS: usize = 50;

impl ZdSolver {
    /// A solver for `problem`'s dimensions with `formula`.
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] for a bad `τ`, [`CoreError::UnstableGain`]
    /// for `h` outside the formula's stable range, [`CoreError::ZeroUnstable`]
    /// for a 0-unstable formula without the opt-in (with it, any finite
    /// positive `h`: the policy of [`Law::zd`]).
    pub fn new<P: Problem + ?Sized>(
        formula: Formula,
        problem: &P,
        config: SolverConfig,
    ) -> Result<Self> {
        if !config.tau.is_finite() || config.tau <= 0.0 {
            return Err(CoreError::Input(crate::InputError::InvalidParameter {
                what: "tau",
                value: config.tau,
                reason: "the sampling gap must be finite and positive",
            }));
        }
        let (m, n) = problem.dims();
        let law = Law::zd(formula, n, config.h, config.stability)?;
        let order = law.estimate_order();
        let coupling_weight = match config.derivative {
            Derivative::Known => 1.0,
            // The estimate ∇f − H∇x carries Σ_j w_j (H_{k−j} − H_k)(x_{k−j} − x_k):
            // each past state's coefficient moves by up to 2j|w_j| ‖ΔH‖/σ_min.
            Derivative::Estimated => {
                let w = crate::backward::backward_weights(order)?;
                1.0 + w
                    .iter()
                    .enumerate()
                    .map(|(j, wj)| 2.0 * j as f64 * wj.abs())
                    .sum::<f64>()
            }
        };
        Ok(Self {
            config,
            m,
            n,
            law,
            f_history: BackwardEstimator::new(m, order)?,
            x_history: BackwardEstimator::new(n, order)?,
            f: vec![0.0; m],
            jac: vec![0.0; m * n],
            rhs: vec![0.0; m],
            u: vec![0.0; m],
            xdot: vec![0.0; n],
            dx: vec![0.0; n],
            scratch: vec![0.0; min_norm_scratch_len(m, n)],
            last: None,
            jac_prev: vec![0.0; m * n],
            taken: 0,
            margin: formula.stability_margin(config.h)?,
            coupling_weight,
            over: 0,
            #[cfg(feature = "faer")]
            dense: (m.min(n) >= crate::DENSE_CROSSOVER).then(|| crate::DenseWorkspace::new(m, n)),
        })
    }

    /// The solver's settings.
    pub fn config(&self) -> &SolverConfig {
        &self.config
    }

    /// What the last minimum-norm solve found (damping, `σ_min`).
    pub fn last_solve(&self) -> Option<SolveInfo> {
        self.last
    }

    /// The residual `f(x_k, t_k)` evaluated by the last step.
    pub fn residual(&self) -> &[f64] {
        &self.f
    }

    /// Forgets all history (next step starts with Euler).
    pub fn reset(&mut self) {
        self.law.reset();
        self.f_history.clear();
        self.x_history.clear();
        self.taken = 0;
        self.over = 0;
    }

    /// Predicts `x_{k+1}` from `x_k` at `t_k`, writing it into `x_next`.
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] / [`crate::InputError::NotFinite`] for bad
    /// `x_k` or for non-finite `f`, `H` or `f_t` from the problem;
    /// [`CoreError::MissingTimeDerivative`]; [`CoreError::Singular`];
    /// [`CoreError::Uncertified`] when `H` changed since the last step by
    /// more than the formula's stability margin at `h` covers (a step that
    /// would otherwise diverge silently); [`CoreError::Diverged`] for a
    /// non-finite next state. In every error case the solver's history is
    /// unchanged.
    pub fn step<P: Problem + ?Sized>(
        &mut self,
        problem: &mut P,
        x_k: &[f64],
        t_k: f64,
        x_next: &mut [f64],
    ) -> Result<()> {
        crate::check_input("x_k", x_k, self.n)?;
        if !t_k.is_finite() {
            return Err(CoreError::Input(crate::InputError::NotFinite {
                what: "t_k",
                index: 0,
            }));
        }
        problem.evaluate(
            x_k,
            t_k,
            &mut self.f,
            &mut row_major(&mut self.jac, self.m, self.n),
        );
        check_finite("f", &self.f)?;
        check_finite("jacobian", &self.jac)?;
        // The law's feed-forward τ·ẋ_d is −τ·f_t here: the error is f, and
        // the rate the input map takes is u = −τ·f_t − h·f.
        let tau = self.config.tau;
        match self.config.derivative {
            Derivative::Known => {
                if !problem.time_derivative(x_k, t_k, &mut self.rhs) {
                    return Err(CoreError::MissingTimeDerivative);
                }
                check_finite("f_t", &self.rhs)?;
                self.rhs.iter_mut().for_each(|r| *r = -(tau * *r));
            }
            Derivative::Estimated => {
                // Estimates as if f_k and x_k were stored; they are stored
                // only once the step has succeeded.
                self.f_history.estimate_next(&self.f, &mut self.rhs)?;
                self.x_history.estimate_next(x_k, &mut self.dx)?;
                for (i, r) in self.rhs.iter_mut().enumerate() {
                    let h_dx: f64 = (0..self.n)
                        .map(|j| self.jac[i * self.n + j] * self.dx[j])
                        .sum();
                    *r = h_dx - *r;
                }
            }
        }
        self.law.rate(&self.f, &self.rhs, &mut self.u);
        self.solve_and_step(x_k, x_next)?;
        if self.config.derivative == Derivative::Estimated {
            self.f_history.push(&self.f)?;
            self.x_history.push(x_k)?;
        }
        Ok(())
    }

    /// `τẋ_k = H⁺u`, then the law's step; stores nothing on error.
    fn solve_and_step(&mut self, x_k: &[f64], x_next: &mut [f64]) -> Result<()> {
        let info = self.solve()?;
        let over = self.check_coupling(&info)?;
        self.law
            .advance(x_k, &self.xdot, &[], LimitPolicy::Ignore, x_next)?;
        self.law.commit(x_k)?;
        self.last = Some(info);
        self.jac_prev.copy_from_slice(&self.jac);
        self.taken = self.taken.saturating_add(1);
        self.over = over;
        Ok(())
    }

    /// `τẋ_k = H⁺u` into `xdot`: faer's kernels for a large system (feature
    /// `faer`), the slice loops otherwise.
    fn solve(&mut self) -> Result<SolveInfo> {
        #[cfg(feature = "faer")]
        if let Some(dense) = &mut self.dense {
            return crate::min_norm_solve_dense(
                &self.jac,
                &self.u,
                &mut self.xdot,
                self.config.damping,
                dense,
            );
        }
        min_norm_solve(
            &self.jac,
            self.m,
            self.n,
            &self.u,
            &mut self.xdot,
            self.config.damping,
            &mut self.scratch,
        )
    }

    /// The count of consecutive steps whose Jacobian changed faster than
    /// the formula's stability margin at `h` covers (frozen-coefficient
    /// argument of [`Formula::stability_margin`]); an error once it passes
    /// [`UNCERTIFIED_STEPS`].
    fn check_coupling(&self, info: &SolveInfo) -> Result<usize> {
        if self.taken == 0 || info.sigma_min <= 0.0 {
            return Ok(0);
        }
        let change = self
            .jac
            .iter()
            .zip(&self.jac_prev)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>();
        let coupling = self.coupling_weight * libm::sqrt(change) / info.sigma_min;
        if coupling < self.margin {
            return Ok(0);
        }
        if self.over >= UNCERTIFIED_STEPS {
            return Err(CoreError::Uncertified {
                coupling,
                margin: self.margin,
            });
        }
        Ok(self.over + 1)
    }
}

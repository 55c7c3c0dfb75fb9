//! The one generic stepper: any formula, any vector length, no allocation per step.

use crate::error::check_len;
use crate::formula::{Formula, MAX_INSTANTS};
use crate::history::History;
use crate::Result;

/// Whether a stepper accepts a formula that fails the root condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum StabilityPolicy {
    /// Refuse 0-unstable formulas with [`CoreError::ZeroUnstable`](crate::CoreError::ZeroUnstable) (the default).
    #[default]
    RequireZeroStable,
    /// Step with any consistent formula, stable or not (for experiments).
    AllowUnstable,
}

/// Which rule a step used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum StepRule {
    /// Euler forward, while the history is too short for the formula (docs/formulas.md).
    Startup,
    /// The formula itself.
    Formula,
}

/// Computes `x_{k+1} = ( τẋ_k − a_1 x_k − … − a_{N-1} x_{k+2-N} ) / a_0` from
/// the current value, its derivative estimate and the values it has seen.
///
/// Until the stepper has seen `N − 2` past values it uses Euler forward
/// (the startup rule of docs/formulas.md). A step with a bad input returns an error
/// and leaves the stepper as it was.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use zd_core::{catalogue, Stepper};
/// // Integrate ẋ = cos t with ZD-III's formula: x tracks sin t.
/// let tau = 0.01;
/// let mut s = Stepper::new(catalogue("ZD-III").unwrap(), 1).unwrap();
/// let (mut x, mut next) = ([0.0], [0.0]);
/// for k in 0..100 {
///     let t = k as f64 * tau;
///     s.step(&x, &[tau * t.cos()], &mut next).unwrap();
///     x = next;
/// }
/// assert_relative_eq!(x[0], 1.0f64.sin(), epsilon = 1e-3);
/// ```
#[derive(Clone, Debug)]
pub struct Stepper<S> {
    formula: Formula,
    weights: [f64; MAX_INSTANTS],
    past: History<S>,
}

impl<S: AsRef<[f64]> + AsMut<[f64]>> Stepper<S> {
    /// Storage length a stepper for `formula` and vectors of length `dim` needs.
    pub fn storage_len(formula: &Formula, dim: usize) -> usize {
        dim * (formula.instants() - 2)
    }

    /// A stepper using caller-provided storage (for `no_std` without `alloc`).
    ///
    /// # Errors
    /// [`CoreError::ZeroUnstable`](crate::CoreError::ZeroUnstable) for a 0-unstable formula under
    /// [`StabilityPolicy::RequireZeroStable`]; [`crate::InputError::DimensionMismatch`](crate::InputError::DimensionMismatch)
    /// for short storage; analysis errors.
    pub fn with_storage(
        formula: Formula,
        dim: usize,
        storage: S,
        policy: StabilityPolicy,
    ) -> Result<Self> {
        if policy == StabilityPolicy::RequireZeroStable {
            formula.analyze()?.check_stability(policy)?;
        }
        Ok(Self {
            formula,
            weights: formula.solve_weights(),
            past: History::with_storage(storage, dim, formula.instants() - 2)?,
        })
    }

    /// The formula it steps with.
    pub fn formula(&self) -> &Formula {
        &self.formula
    }

    /// Length of the vectors it steps.
    pub fn dim(&self) -> usize {
        self.past.dim()
    }

    /// Whether the next step uses the formula (history full) rather than Euler.
    pub fn is_warm(&self) -> bool {
        self.past.len() + 2 >= self.formula.instants()
    }

    /// What the next step's `x_{k+1}` moves by per unit of `τẋ_k`: the
    /// formula's weight on it, or 1 while the step is Euler's.
    pub fn rate_weight(&self) -> f64 {
        if self.is_warm() {
            self.weights[0]
        } else {
            1.0
        }
    }

    /// Forgets the history: the next step starts again with Euler.
    pub fn reset(&mut self) {
        self.past.clear();
    }

    /// One step: writes `x_{k+1}` into `x_next` from `x_k` and `τ·ẋ_k`, then
    /// remembers `x_k` ([`predict`](Self::predict) followed by [`commit`](Self::commit)).
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`](crate::InputError::DimensionMismatch) or [`crate::InputError::NotFinite`](crate::InputError::NotFinite) naming the
    /// argument; also `NotFinite` for `x_next` if the result overflowed. In
    /// every error case the stepper's history is unchanged.
    pub fn step(&mut self, x_k: &[f64], tau_xdot: &[f64], x_next: &mut [f64]) -> Result<StepRule> {
        let rule = self.predict(x_k, tau_xdot, x_next)?;
        self.commit(x_k)?;
        Ok(rule)
    }

    /// Writes `x_{k+1}` into `x_next` without changing the stepper, so a
    /// caller can still reject the result (e.g. a joint limit) and keep the
    /// history as it was.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn predict(&self, x_k: &[f64], tau_xdot: &[f64], x_next: &mut [f64]) -> Result<StepRule> {
        let dim = self.past.dim();
        crate::check_input("x_k", x_k, dim)?;
        crate::check_input("tau_xdot", tau_xdot, dim)?;
        check_len("x_next", x_next, dim)?;
        let rule = if self.is_warm() {
            // One pass over the entries with the number of past values fixed
            // at compile time for the usual formula lengths.
            let (past, w) = (&self.past, &self.weights);
            match self.formula.instants() - 2 {
                0 => combine_fixed::<S, 0>(past, w, x_k, tau_xdot, x_next),
                1 => combine_fixed::<S, 1>(past, w, x_k, tau_xdot, x_next),
                2 => combine_fixed::<S, 2>(past, w, x_k, tau_xdot, x_next),
                3 => combine_fixed::<S, 3>(past, w, x_k, tau_xdot, x_next),
                4 => combine_fixed::<S, 4>(past, w, x_k, tau_xdot, x_next),
                5 => combine_fixed::<S, 5>(past, w, x_k, tau_xdot, x_next),
                6 => combine_fixed::<S, 6>(past, w, x_k, tau_xdot, x_next),
                p => {
                    self.past.combine(&self.weights[2..2 + p], x_next)?;
                    let (w0, w1) = (self.weights[0], self.weights[1]);
                    for ((o, &x), &d) in x_next.iter_mut().zip(x_k).zip(tau_xdot) {
                        *o += w1 * x + w0 * d;
                    }
                }
            }
            StepRule::Formula
        } else {
            for ((o, &x), &d) in x_next.iter_mut().zip(x_k).zip(tau_xdot) {
                *o = x + d;
            }
            StepRule::Startup
        };
        crate::error::check_next(x_next)?;
        Ok(rule)
    }

    /// Remembers `x_k` as the newest past value (after a [`predict`](Self::predict)).
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`](crate::InputError::DimensionMismatch) or [`crate::InputError::NotFinite`](crate::InputError::NotFinite); nothing is stored then.
    pub fn commit(&mut self, x_k: &[f64]) -> Result<()> {
        self.past.push(x_k)
    }
}

/// `out = w₁x + w₀·τẋ + Σ_{j<P} w_{2+j}·(j-th most recent value)`, the
/// history holding at least `P` values of the right length.
#[inline]
fn combine_fixed<S: AsRef<[f64]> + AsMut<[f64]>, const P: usize>(
    past: &History<S>,
    w: &[f64; MAX_INSTANTS],
    x: &[f64],
    tau_xdot: &[f64],
    out: &mut [f64],
) {
    let values: [&[f64]; P] = core::array::from_fn(|age| past.get(age).unwrap_or_default());
    let wp: [f64; P] = core::array::from_fn(|j| w[2 + j]);
    let (w0, w1) = (w[0], w[1]);
    for ((o, &xi), &di) in out.iter_mut().zip(x).zip(tau_xdot) {
        *o = w1 * xi + w0 * di;
    }
    // Pass by pass (no index checks), the same sums in the same order.
    for (wj, v) in wp.iter().zip(values) {
        for (o, &vi) in out.iter_mut().zip(v) {
            *o += wj * vi;
        }
    }
}

#[cfg(feature = "alloc")]
impl Stepper<alloc::vec::Vec<f64>> {
    /// A stepper owning its history (allocated once, here), refusing
    /// 0-unstable formulas.
    ///
    /// # Errors
    /// [`CoreError::ZeroUnstable`](crate::CoreError::ZeroUnstable) for a 0-unstable formula.
    pub fn new(formula: Formula, dim: usize) -> Result<Self> {
        Self::with_policy(formula, dim, StabilityPolicy::RequireZeroStable)
    }

    /// A stepper owning its history, with an explicit stability policy.
    ///
    /// # Errors
    /// [`CoreError::ZeroUnstable`](crate::CoreError::ZeroUnstable) for a 0-unstable formula under
    /// [`StabilityPolicy::RequireZeroStable`].
    pub fn with_policy(formula: Formula, dim: usize, policy: StabilityPolicy) -> Result<Self> {
        let len = dim * (formula.instants() - 2);
        Self::with_storage(formula, dim, alloc::vec![0.0; len], policy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{catalogue, CoreError};

    #[test]
    fn startup_rule_then_formula() {
        let f = catalogue("ZD-III").unwrap();
        let mut s = Stepper::new(f, 1).unwrap();
        let mut out = [0.0];
        // k = 0, 1, 2 use Euler (N − 2 = 3 past values needed).
        for k in 0..3 {
            assert_eq!(
                s.step(&[k as f64], &[1.0], &mut out).unwrap(),
                StepRule::Startup
            );
            assert_eq!(out, [k as f64 + 1.0]);
        }
        assert_eq!(s.step(&[3.0], &[1.0], &mut out).unwrap(), StepRule::Formula);
        // x = t is reproduced exactly: 9/4·1 − 3/8 + 3/4·2 + 5/8·1 − 0 = 4.
        assert!((out[0] - 4.0).abs() < 1e-14);
    }

    #[test]
    fn bad_input_leaves_state_unchanged() {
        let mut s = Stepper::new(catalogue("ZD-II").unwrap(), 2).unwrap();
        let mut out = [0.0; 2];
        s.step(&[0.0, 0.0], &[1.0, 1.0], &mut out).unwrap();
        assert!(matches!(
            s.step(&[f64::NAN, 0.0], &[1.0, 1.0], &mut out),
            Err(CoreError::Input(crate::InputError::NotFinite {
                what: "x_k",
                index: 0
            }))
        ));
        assert!(matches!(
            s.step(&[0.0], &[1.0, 1.0], &mut out),
            Err(CoreError::Input(crate::InputError::DimensionMismatch {
                what: "x_k",
                ..
            }))
        ));
        assert!(matches!(
            s.step(&[0.0, 0.0], &[1.0, f64::INFINITY], &mut out),
            Err(CoreError::Input(crate::InputError::NotFinite {
                what: "tau_xdot",
                index: 1
            }))
        ));
        // Still only one past value: the next step is still Euler.
        assert_eq!(
            s.step(&[1.0, 1.0], &[1.0, 1.0], &mut out).unwrap(),
            StepRule::Startup
        );
        assert_eq!(
            s.step(&[2.0, 2.0], &[1.0, 1.0], &mut out).unwrap(),
            StepRule::Formula
        );
    }

    #[test]
    fn zero_unstable_formula_needs_opt_in() {
        let f = Formula::parse("1/3, 1/2, -1, 1/6").unwrap();
        assert!(matches!(
            Stepper::new(f, 1),
            Err(CoreError::ZeroUnstable { .. })
        ));
        assert!(Stepper::with_policy(f, 1, StabilityPolicy::AllowUnstable).is_ok());
    }

    #[test]
    fn long_formulas_take_the_general_combination() {
        // x_{k+1} = x_{k-8} + 9·τẋ_k: ten instants, eight past values (beyond
        // the fixed-size cases); x = t is reproduced exactly.
        let f = Formula::parse("1/9, 0, 0, 0, 0, 0, 0, 0, 0, -1/9").unwrap();
        let mut s = Stepper::with_policy(f, 2, StabilityPolicy::AllowUnstable).unwrap();
        let mut out = [0.0; 2];
        for k in 0..20 {
            let rule = s
                .step(&[k as f64, -(k as f64)], &[1.0, -1.0], &mut out)
                .unwrap();
            assert_eq!(rule == StepRule::Formula, k >= 8, "k = {k}");
            assert_eq!(out, [k as f64 + 1.0, -(k as f64) - 1.0], "k = {k}");
        }
    }

    #[test]
    fn no_std_storage_works() {
        let f = catalogue("ZD-II").unwrap();
        let mut buf = [0.0; 4];
        let mut s =
            Stepper::with_storage(f, 2, &mut buf[..], StabilityPolicy::RequireZeroStable).unwrap();
        let mut out = [0.0; 2];
        s.step(&[0.0, 1.0], &[0.5, 0.5], &mut out).unwrap();
        assert_eq!(out, [0.5, 1.5]);
        let mut short = [0.0; 3];
        assert!(
            Stepper::with_storage(f, 2, &mut short[..], StabilityPolicy::RequireZeroStable)
                .is_err()
        );
    }
}

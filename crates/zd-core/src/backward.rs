//! Backward differences for derivatives that are not available (docs/formulas.md).
//!
//! `τ·ṙ_k ≈ Σ_j b_j r_{k−j}`, from current and past samples only.

use crate::history::History;
use crate::{CoreError, Result};

/// Highest order of backward difference provided.
pub const MAX_BACKWARD_ORDER: usize = 4;

/// Exact backward-difference coefficients, `(numerators, denominator)` of
/// `b_0 … b_order` for orders 1 to 4 (BDF differentiation weights).
pub const BACKWARD_COEFFICIENTS: [(&[i128], i128); MAX_BACKWARD_ORDER] = [
    (&[1, -1], 1),
    (&[3, -4, 1], 2),
    (&[11, -18, 9, -2], 6),
    (&[25, -48, 36, -16, 3], 12),
];

/// The weights `b_0 … b_order` of the backward difference of `order` as `f64`.
///
/// # Errors
/// [`CoreError::BackwardOrder`] unless `1 ≤ order ≤ 4`.
///
/// # Example
/// ```
/// let b = zd_core::backward_weights(2).unwrap();
/// assert_eq!(&b[..3], &[1.5, -2.0, 0.5]);
/// ```
pub fn backward_weights(order: usize) -> Result<[f64; MAX_BACKWARD_ORDER + 1]> {
    if !(1..=MAX_BACKWARD_ORDER).contains(&order) {
        return Err(CoreError::BackwardOrder { order });
    }
    let (nums, den) = BACKWARD_COEFFICIENTS[order - 1];
    let mut w = [0.0; MAX_BACKWARD_ORDER + 1];
    for (wi, &n) in w.iter_mut().zip(nums) {
        *wi = n as f64 / den as f64;
    }
    Ok(w)
}

/// Estimates `τ·ṙ_k` from the samples pushed so far, with the backward
/// difference of the requested order, or the highest order the history
/// allows while it is short (0 at the first sample).
///
/// Storage is caller-chosen as for [`History`]; nothing allocates after construction.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// let tau = 0.01;
/// let mut d = zd_core::BackwardEstimator::new(1, 3).unwrap();
/// let mut est = [0.0];
/// for k in 0..5 {
///     let t = k as f64 * tau;
///     d.push(&[t * t]).unwrap();
///     d.estimate(&mut est).unwrap();
/// }
/// // d(t²)/dt at t = 0.04 is 0.08; third order is exact for a quadratic.
/// assert_relative_eq!(est[0] / tau, 0.08, epsilon = 1e-10);
/// ```
#[derive(Clone, Debug)]
pub struct BackwardEstimator<S> {
    order: usize,
    history: History<S>,
}

impl<S: AsRef<[f64]> + AsMut<[f64]>> BackwardEstimator<S> {
    /// Storage length for vectors of length `dim` and difference `order`.
    pub const fn storage_len(dim: usize, order: usize) -> usize {
        dim * (order + 1)
    }

    /// Wraps `storage` (at least [`Self::storage_len`] long).
    ///
    /// # Errors
    /// [`CoreError::BackwardOrder`] or [`crate::InputError::DimensionMismatch`].
    pub fn with_storage(storage: S, dim: usize, order: usize) -> Result<Self> {
        if !(1..=MAX_BACKWARD_ORDER).contains(&order) {
            return Err(CoreError::BackwardOrder { order });
        }
        Ok(Self {
            order,
            history: History::with_storage(storage, dim, order + 1)?,
        })
    }

    /// The order used once the history is full.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The order the next [`estimate`](Self::estimate) will use (0 = no estimate yet).
    pub fn current_order(&self) -> usize {
        self.history.len().saturating_sub(1).min(self.order)
    }

    /// Stores the sample `r_k`.
    ///
    /// # Errors
    /// As [`History::push`]; a bad sample changes nothing.
    pub fn push(&mut self, sample: &[f64]) -> Result<()> {
        self.history.push(sample)
    }

    /// Writes `τ·ṙ_k` (an estimate) into `out`.
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] when `out` has the wrong length.
    pub fn estimate(&self, out: &mut [f64]) -> Result<()> {
        let order = self.current_order();
        if order == 0 {
            crate::error::check_len("backward estimate", out, self.history.dim())?;
            out.iter_mut().for_each(|o| *o = 0.0);
            return Ok(());
        }
        let w = backward_weights(order)?;
        self.history.combine(&w[..=order], out)
    }

    /// Writes the estimate `τ·ṙ_k` that [`estimate`](Self::estimate) would
    /// give after pushing `newest` as `r_k`, without storing it.
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`] or [`crate::InputError::NotFinite`].
    pub fn estimate_next(&self, newest: &[f64], out: &mut [f64]) -> Result<()> {
        let dim = self.history.dim();
        crate::check_input("backward sample", newest, dim)?;
        crate::error::check_len("backward estimate", out, dim)?;
        let order = self.history.len().min(self.order);
        if order == 0 {
            out.iter_mut().for_each(|o| *o = 0.0);
            return Ok(());
        }
        let w = backward_weights(order)?;
        self.history.combine(&w[1..=order], out)?;
        for (o, &r) in out.iter_mut().zip(newest) {
            *o += w[0] * r;
        }
        Ok(())
    }

    /// Forgets all samples.
    pub fn clear(&mut self) {
        self.history.clear();
    }
}

#[cfg(feature = "alloc")]
impl BackwardEstimator<alloc::vec::Vec<f64>> {
    /// An estimator owning its storage (allocated once, here).
    ///
    /// # Errors
    /// [`CoreError::BackwardOrder`] unless `1 ≤ order ≤ 4`.
    pub fn new(dim: usize, order: usize) -> Result<Self> {
        if !(1..=MAX_BACKWARD_ORDER).contains(&order) {
            return Err(CoreError::BackwardOrder { order });
        }
        Ok(Self {
            order,
            history: History::new(dim, order + 1),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rational;

    /// Exact moment conditions: Σ b_j (−j)^m / m! = δ_{m,1} for m ≤ order,
    /// and the next moment is non-zero (so the order is exactly `order`).
    #[test]
    fn each_backward_difference_has_its_order_exactly() {
        for (k, (nums, den)) in BACKWARD_COEFFICIENTS.iter().enumerate() {
            let order = k + 1;
            assert_eq!(nums.len(), order + 1);
            for m in 0..=order + 1 {
                let mut sum = Rational::from_integer(0);
                for (j, &n) in nums.iter().enumerate() {
                    let term = crate::rational::power_over_factorial(-(j as i128), m).unwrap();
                    sum += Rational::new(n, *den) * term;
                }
                let expected = if m == 1 { 1 } else { 0 };
                if m <= order {
                    assert_eq!(
                        sum,
                        Rational::from_integer(expected),
                        "order {order}, moment {m}"
                    );
                } else {
                    assert_ne!(
                        sum,
                        Rational::from_integer(0),
                        "order {order} is higher than claimed"
                    );
                }
            }
        }
    }

    /// Measured: the error of each order falls as τ^order on a smooth signal.
    #[test]
    fn measured_orders_on_sine() {
        for order in 1..=4 {
            let err = |tau: f64| {
                let mut d = BackwardEstimator::new(1, order).unwrap();
                let t0 = 0.7;
                for j in (0..=order).rev() {
                    d.push(&[libm::sin(t0 - j as f64 * tau)]).unwrap();
                }
                let mut e = [0.0];
                d.estimate(&mut e).unwrap();
                (e[0] / tau - libm::cos(t0)).abs()
            };
            let slope = libm::log(err(0.02) / err(0.01)) / libm::log(2.0);
            assert!(
                (slope - order as f64).abs() < 0.1,
                "order {order}: slope {slope}"
            );
        }
    }

    #[test]
    fn startup_uses_the_highest_available_order() {
        let mut d = BackwardEstimator::new(1, 3).unwrap();
        let mut e = [1.0];
        d.estimate(&mut e).unwrap();
        assert_eq!(e, [0.0]);
        d.push(&[1.0]).unwrap();
        assert_eq!(d.current_order(), 0);
        d.push(&[3.0]).unwrap();
        assert_eq!(d.current_order(), 1);
        d.estimate(&mut e).unwrap();
        assert_eq!(e, [2.0]);
        // Peeking at the next estimate equals pushing then estimating.
        let mut peek = [0.0];
        d.estimate_next(&[6.0], &mut peek).unwrap();
        d.push(&[6.0]).unwrap();
        d.estimate(&mut e).unwrap();
        assert_eq!(peek, e);
        assert!(BackwardEstimator::new(1, 5).is_err());
        assert!(BackwardEstimator::new(1, 0).is_err());
    }
}

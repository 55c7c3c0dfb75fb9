//! The noise gain of a formula's law (docs/formulas.md, "Noise gain"): the
//! stationary RMS tracking error per RMS of white measurement noise, for
//! the scalar test problem `n = 1, J = 1, r = 0` on an ideal plant, as the
//! H2 norm of the closed-loop recursion from the noise to the true state.

use super::{Analysis, Formula, MAX_INSTANTS};
use crate::{CoreError, Result};

/// Where the formula's current and past values come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum HistorySource {
    /// The measured inputs `x_k, x_{k−1}, …` (the paper's law; exact on an
    /// ideal plant).
    #[default]
    Measured,
    /// The law's own targets `x*_k, x*_{k−1}, …` (what it asked the plant
    /// to reach at those instants): a plant that falls short is not
    /// stepped from, which adds integral action. The feedback term
    /// `h·e_k` and the input map still see the measurement.
    Commanded,
}

/// Largest state of the recursion: `N − 1` past true values and `N − 2`
/// past noise values.
const DIM: usize = 2 * MAX_INSTANTS - 3;

/// Doubling steps of the Lyapunov sum: `2^64` terms, beyond any decay a
/// stable recursion in `f64` can have.
const DOUBLINGS: usize = 64;

impl Formula {
    /// The noise gain at `h`: `√(Var θ / σ²)` in steady state for the law
    /// `θ_{k+1} = (τẋ_k − a_1 x_k − … − a_{N−1} x_{k+2−N}) / a_0` with
    /// `τẋ_k = −h·y_k`, measurements `y_k = θ_k + w_k`, white `w` of
    /// variance `σ²`, and the formula's values `x` the measurements
    /// (`Measured`: every past value and the feedback see the noise) or the
    /// true states the ideal plant reached (`Commanded`: only the feedback
    /// `h·y_k` sees it). Computed exactly, as the H2 norm of the recursion
    /// from `w` to `θ` (the discrete Lyapunov sum by doubling).
    ///
    /// # Errors
    /// [`CoreError::UnstableGain`] / [`CoreError::NoStableGain`] when the
    /// recursion is not stable at `h` (the variance is unbounded), and the
    /// errors of [`Formula::spectral_radius`].
    ///
    /// ```
    /// use zd_core::{catalogue, HistorySource};
    /// let euler = catalogue("euler").unwrap();
    /// // NI is Euler at h = 1: it reaches r = 0 in one step whatever it measured.
    /// assert_eq!(euler.noise_gain(1.0, HistorySource::Measured).unwrap(), 0.0);
    /// // Euler at h from its measurements: θ_{k+1} = (1 − h)(θ_k + w_k),
    /// // gain (1 − h)/√(1 − (1 − h)²); from its own targets:
    /// // θ_{k+1} = (1 − h)θ_k − h·w_k, gain h/√(1 − (1 − h)²).
    /// let root = (1.0 - 0.81f64).sqrt();
    /// let g = euler.noise_gain(0.1, HistorySource::Measured).unwrap();
    /// assert!((g - 0.9 / root).abs() < 1e-14);
    /// let g = euler.noise_gain(0.1, HistorySource::Commanded).unwrap();
    /// assert!((g - 0.1 / root).abs() < 1e-14);
    /// ```
    pub fn noise_gain(&self, h: f64, history: HistorySource) -> Result<f64> {
        self.analyze()?.noise_gain(h, history)
    }
}

impl Analysis {
    /// [`Formula::noise_gain`] of the analysed formula, from its stable
    /// gain range.
    ///
    /// # Errors
    /// As [`Formula::noise_gain`].
    pub fn noise_gain(&self, h: f64, history: HistorySource) -> Result<f64> {
        self.check_gain(h)?;
        let f = self.formula();
        let mut c = [0.0; MAX_INSTANTS];
        for (i, ci) in c.iter_mut().enumerate().take(f.instants()) {
            *ci = f.coefficient_f64(i);
        }
        noise_gain_of(&c[..f.instants()], h, history)
    }
}

/// The noise gain of the law over coefficients `a_0 … a_{N−1}` (given in
/// `f64`) at `h`, for a caller that has checked the recursion is stable
/// there (a formula family's search, or [`Analysis::noise_gain`]).
///
/// # Errors
/// [`CoreError::Diverged`] when the Lyapunov sum is not finite.
pub(crate) fn noise_gain_of(coeffs: &[f64], h: f64, history: HistorySource) -> Result<f64> {
    let (a, b, d) = noise_recursion(coeffs, h, history);
    Ok(libm::sqrt(lyapunov_sum(&a, &b, d)?))
}

/// The recursion `s_{k+1} = A s_k + B w_k` with the state
/// `s_k = [θ_k, …, θ_{k+2−N}, w_{k−1}, …, w_{k+2−N}]` and its size.
fn noise_recursion(
    coeffs: &[f64],
    h: f64,
    history: HistorySource,
) -> ([[f64; DIM]; DIM], [f64; DIM], usize) {
    let n = coeffs.len();
    let (past, d) = (n - 1, 2 * n - 3);
    let a0 = coeffs[0];
    // c_i: the weight of x_{k+1−i}; the feedback −h·y_k joins a_1.
    let c = |i: usize| coeffs[i] + if i == 1 { h } else { 0.0 };
    let mut a = [[0.0; DIM]; DIM];
    let mut b = [0.0; DIM];
    for i in 1..=past {
        a[0][i - 1] = -c(i) / a0;
    }
    match history {
        HistorySource::Measured => {
            b[0] = -c(1) / a0;
            for i in 2..=past {
                // w_{k+1−i} sits at index past + i − 2.
                a[0][past + i - 2] = -c(i) / a0;
            }
        }
        HistorySource::Commanded => b[0] = -h / a0,
    }
    // Shift the past values down by one.
    for i in 1..past {
        a[i][i - 1] = 1.0;
    }
    if past >= 2 {
        b[past] = 1.0; // w_k becomes the newest past noise value
        for j in 1..past - 1 {
            a[past + j][past + j - 1] = 1.0;
        }
    }
    (a, b, d)
}

/// `P_00` of `P = Σ_{j≥0} A^j B Bᵀ (Aᵀ)^j` by doubling:
/// `P ← P + A P Aᵀ`, `A ← A²`.
fn lyapunov_sum(a: &[[f64; DIM]; DIM], b: &[f64; DIM], d: usize) -> Result<f64> {
    let mut p = [[0.0; DIM]; DIM];
    for i in 0..d {
        for j in 0..d {
            p[i][j] = b[i] * b[j];
        }
    }
    let mut a = *a;
    for _ in 0..DOUBLINGS {
        let apat = mul(&mul(&a, &p, d), &transpose(&a, d), d);
        for i in 0..d {
            for j in 0..d {
                p[i][j] += apat[i][j];
            }
        }
        a = mul(&a, &a, d);
        let size = (0..d)
            .flat_map(|i| a[i][..d].iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        if size < 1e-300 || !size.is_finite() {
            break;
        }
    }
    if !p[0][0].is_finite() {
        return Err(CoreError::Diverged { index: 0 });
    }
    Ok(p[0][0])
}

fn mul(x: &[[f64; DIM]; DIM], y: &[[f64; DIM]; DIM], d: usize) -> [[f64; DIM]; DIM] {
    let mut out = [[0.0; DIM]; DIM];
    for i in 0..d {
        for k in 0..d {
            let xik = x[i][k];
            if xik != 0.0 {
                for j in 0..d {
                    out[i][j] += xik * y[k][j];
                }
            }
        }
    }
    out
}

fn transpose(x: &[[f64; DIM]; DIM], d: usize) -> [[f64; DIM]; DIM] {
    let mut out = [[0.0; DIM]; DIM];
    for i in 0..d {
        for j in 0..d {
            out[j][i] = x[i][j];
        }
    }
    out
}

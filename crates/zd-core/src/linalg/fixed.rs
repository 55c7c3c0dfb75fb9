//! The minimum-norm solve for a wide `K × n` Jacobian with `K ≤ 6` known at
//! compile time: the Gram matrix, its Cholesky factor and the inverse
//! iteration live in `[[f64; K]; K]` arrays the compiler unrolls, and the
//! triangular solves multiply by stored reciprocal pivots instead of
//! dividing. Same algorithm and results (up to rounding) as the general
//! path in [`super`], tested against it, except that for `K = 2` the
//! smallest eigenvalue of the Gram matrix is exact (closed form) instead
//! of an inverse-iteration estimate.

// Index loops over the fixed size read as the formulas and unroll fully.
#![allow(clippy::needless_range_loop)]

use super::{Damping, SolveInfo};
use crate::{CoreError, Result};

/// `out = Jᵀ(JJᵀ + μ²I)⁻¹ v` for a row-major `K × n` `jac` (`K ≤ n`),
/// lengths already checked; `warm` is the `K`-long warm-start vector of the
/// smallest singular direction.
pub(super) fn solve_wide<const K: usize>(
    jac: &[f64],
    n: usize,
    v: &[f64],
    out: &mut [f64],
    damping: Damping,
    warm: &mut [f64],
) -> Result<SolveInfo> {
    let rows: [&[f64]; K] = core::array::from_fn(|r| &jac[r * n..(r + 1) * n]);
    let mut gram = [[0.0f64; K]; K];
    for c in 0..n {
        let col: [f64; K] = core::array::from_fn(|r| rows[r][c]);
        for r in 0..K {
            for s in 0..=r {
                gram[r][s] += col[r] * col[s];
            }
        }
    }
    let scale = (0..K).fold(0.0f64, |s, i| s.max(gram[i][i]));
    let mut l = gram;
    let mut inv = [0.0f64; K];
    let mut sigma_min = 0.0;
    let factored = cholesky(&mut l, &mut inv, 1e-14 * scale.max(f64::MIN_POSITIVE));
    if factored {
        let lambda = if K == 2 {
            // Closed form: λ_min = det / λ_max, with det = (l₀₀ l₁₁)² from the
            // factor (no cancellation near a singularity).
            let (a, b, d) = (gram[0][0], gram[1][0], gram[1][1]);
            let half = 0.5 * (a - d);
            let lambda_max = 0.5 * (a + d) + libm::sqrt(half * half + b * b);
            let det = l[0][0] * l[1][1];
            det * det / lambda_max
        } else {
            smallest_eigenvalue(&l, &inv, warm)
        };
        sigma_min = libm::sqrt(lambda);
    }
    let mu2 = damping.mu_squared(sigma_min);
    if mu2 > 0.0 || !factored {
        if mu2 <= 0.0 {
            return Err(CoreError::Singular);
        }
        l = gram;
        for (i, row) in l.iter_mut().enumerate() {
            row[i] += mu2;
        }
        if !cholesky(&mut l, &mut inv, 0.0) {
            return Err(CoreError::Singular);
        }
    }
    let mut y: [f64; K] = core::array::from_fn(|i| v[i]);
    solve(&l, &inv, &mut y);
    for (c, o) in out.iter_mut().enumerate().take(n) {
        let mut s = 0.0;
        for r in 0..K {
            s += rows[r][c] * y[r];
        }
        *o = s;
    }
    Ok(SolveInfo {
        sigma_min,
        mu: libm::sqrt(mu2),
    })
}

/// Cholesky of the lower triangle of `a` in place; `inv` gets the
/// reciprocal pivots. False if a pivot is `≤ min_pivot` (or NaN).
#[inline(always)]
fn cholesky<const K: usize>(a: &mut [[f64; K]; K], inv: &mut [f64; K], min_pivot: f64) -> bool {
    for j in 0..K {
        let mut d = a[j][j];
        for p in 0..j {
            d -= a[j][p] * a[j][p];
        }
        if d.is_nan() || d <= min_pivot {
            return false;
        }
        let d = libm::sqrt(d);
        a[j][j] = d;
        inv[j] = 1.0 / d;
        for i in j + 1..K {
            let mut s = a[i][j];
            for p in 0..j {
                s -= a[i][p] * a[j][p];
            }
            a[i][j] = s * inv[j];
        }
    }
    true
}

/// Solves `LLᵀ x = b` in place.
#[inline(always)]
fn solve<const K: usize>(l: &[[f64; K]; K], inv: &[f64; K], b: &mut [f64; K]) {
    for i in 0..K {
        let mut s = b[i];
        for p in 0..i {
            s -= l[i][p] * b[p];
        }
        b[i] = s * inv[i];
    }
    for i in (0..K).rev() {
        let mut s = b[i];
        for p in i + 1..K {
            s -= l[p][i] * b[p];
        }
        b[i] = s * inv[i];
    }
}

/// Smallest eigenvalue of `LLᵀ` by inverse iteration from the warm vector
/// (one iteration when warm, up to eight from a cold start), as in
/// [`super::smallest_eigenvalue`].
fn smallest_eigenvalue<const K: usize>(l: &[[f64; K]; K], inv: &[f64; K], warm: &mut [f64]) -> f64 {
    let mut w: [f64; K] = core::array::from_fn(|i| warm[i]);
    let mut norm = libm::sqrt(w.iter().map(|x| x * x).sum::<f64>());
    let mut iterations = 1;
    if !norm.is_finite() || norm <= 0.0 {
        iterations = 8;
        w = core::array::from_fn(|i| 1.0 + 0.1 * i as f64);
        norm = libm::sqrt(w.iter().map(|x| x * x).sum::<f64>());
    }
    let r = 1.0 / norm;
    w.iter_mut().for_each(|x| *x *= r);
    let mut lambda = f64::INFINITY;
    for _ in 0..iterations {
        let mut z = w;
        solve(l, inv, &mut z);
        let zn = libm::sqrt(z.iter().map(|x| x * x).sum::<f64>());
        if !zn.is_finite() || zn <= 0.0 {
            warm[..K].copy_from_slice(&w);
            return 0.0;
        }
        let next = 1.0 / zn;
        for (wi, zi) in w.iter_mut().zip(z) {
            *wi = zi * next;
        }
        let converged = (lambda - next).abs() <= 1e-3 * next;
        lambda = next;
        if converged {
            break;
        }
    }
    warm[..K].copy_from_slice(&w);
    lambda
}

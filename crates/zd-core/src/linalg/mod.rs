//! Minimum-norm solves `J⁺ v` for small dense Jacobians, with damped least
//! squares that engages only near singularities (docs/formulas.md, docs/tracking.md).
//!
//! Matrices are row-major slices. All scratch memory is caller-provided, so
//! the solve never allocates.

use crate::error::check_len;
use crate::{CoreError, Result};

#[cfg(feature = "faer")]
mod dense;
mod fixed;

#[cfg(feature = "faer")]
pub use dense::{min_norm_solve_dense, DenseWorkspace, DENSE_CROSSOVER};

/// Damped-least-squares policy.
///
/// With `σ_min` the smallest singular value of `J`, the solve uses
/// `Jᵀ(JJᵀ + μ²I)⁻¹` with `μ² = μ_max² (1 − (σ_min/threshold)²)` when
/// `σ_min < threshold`, and the exact pseudo-inverse (`μ = 0`) otherwise, so
/// regular configurations keep the algorithms' order.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Damping {
    /// `σ_min` below which damping engages.
    pub threshold: f64,
    /// The damping `μ` reached at `σ_min = 0`.
    pub max_damping: f64,
}

impl Damping {
    /// The default policy: threshold `5e-2`, `μ_max = 5e-2` (units of `J`).
    ///
    /// Example 1's arm keeps `σ_min ≈ 1.3` and the Panda near its ready pose
    /// well above 0.05, so regular runs use the exact pseudo-inverse.
    pub const DEFAULT: Self = Self {
        threshold: 5e-2,
        max_damping: 5e-2,
    };

    /// No damping: a singular `J` is an error ([`CoreError::Singular`]).
    pub const NONE: Self = Self {
        threshold: 0.0,
        max_damping: 0.0,
    };

    /// The `μ²` used at a given `σ_min`.
    pub fn mu_squared(&self, sigma_min: f64) -> f64 {
        if sigma_min >= self.threshold || self.threshold <= 0.0 {
            0.0
        } else {
            let r = sigma_min / self.threshold;
            self.max_damping * self.max_damping * (1.0 - r * r)
        }
    }
}

impl Default for Damping {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What a minimum-norm solve found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveInfo {
    /// Estimate of the smallest singular value of `J` (inverse iteration).
    pub sigma_min: f64,
    /// The damping `μ` used (0 for the exact pseudo-inverse).
    pub mu: f64,
}

impl SolveInfo {
    /// Whether damping was applied.
    pub fn damped(&self) -> bool {
        self.mu > 0.0
    }
}

/// Scratch length for [`min_norm_solve`] with an `m × n` Jacobian.
pub const fn min_norm_scratch_len(m: usize, n: usize) -> usize {
    let k = if m < n { m } else { n };
    let big = if m > n { m } else { n };
    k * k + big + 2 * k
}

/// Solves `out = J⁺ v` (minimum norm for `m ≤ n`, least squares for `m > n`)
/// for a row-major `m × n` matrix `J`, damped near singularities.
///
/// `scratch` has [`min_norm_scratch_len`]`(m, n)` entries; its last
/// `min(m, n)` entries carry the smallest singular vector estimate from call
/// to call (warm start): keep the same scratch for a sequence of solves.
///
/// # Errors
/// [`crate::InputError::DimensionMismatch`] for wrong lengths; [`CoreError::Singular`]
/// when `J` is rank-deficient and `damping` is [`Damping::NONE`].
///
/// # Example
/// ```
/// use zd_core::{min_norm_scratch_len, min_norm_solve, Damping};
/// let j = [1.0, 0.0, 1.0]; // 1 × 3
/// let mut out = [0.0; 3];
/// let mut scratch = vec![0.0; min_norm_scratch_len(1, 3)];
/// min_norm_solve(&j, 1, 3, &[2.0], &mut out, Damping::DEFAULT, &mut scratch).unwrap();
/// approx::assert_relative_eq!(&out[..], &[1.0, 0.0, 1.0][..], epsilon = 1e-15);
/// ```
pub fn min_norm_solve(
    jac: &[f64],
    m: usize,
    n: usize,
    v: &[f64],
    out: &mut [f64],
    damping: Damping,
    scratch: &mut [f64],
) -> Result<SolveInfo> {
    check_len("jacobian", jac, m * n)?;
    check_len("right-hand side", v, m)?;
    check_len("solution", out, n)?;
    check_len("scratch", scratch, min_norm_scratch_len(m, n))?;
    if m <= n {
        // Task sizes up to 6 rows: the same solve with the size fixed at
        // compile time (the warm vector stays in the same scratch slot).
        let warm = &mut scratch[m * m + n + m..];
        match m {
            1 => return fixed::solve_wide::<1>(jac, n, v, out, damping, warm),
            2 => return fixed::solve_wide::<2>(jac, n, v, out, damping, warm),
            3 => return fixed::solve_wide::<3>(jac, n, v, out, damping, warm),
            4 => return fixed::solve_wide::<4>(jac, n, v, out, damping, warm),
            5 => return fixed::solve_wide::<5>(jac, n, v, out, damping, warm),
            6 => return fixed::solve_wide::<6>(jac, n, v, out, damping, warm),
            _ => {}
        }
    }
    solve_general(jac, (m, n), v, out, damping, scratch, &mut SliceKernel)
}

/// The two dense kernels of the general solve: the Gram matrix
/// `JJᵀ + μ²I` (wide) or `JᵀJ + μ²I` (tall) into full symmetric row-major
/// storage, and its Cholesky factor in place (the lower triangle becomes
/// `L`). [`SliceKernel`] loops over slices; the `faer` feature adds a
/// blocked, vectorised one for large systems.
pub(crate) trait Kernel {
    /// `a = JJᵀ + μ²I` (wide) or `JᵀJ + μ²I` (tall).
    fn gram(&mut self, jac: &[f64], m: usize, n: usize, wide: bool, a: &mut [f64], mu2: f64);
    /// `A = LLᵀ` in place; false if a pivot `L_jj²` is `≤ min_pivot`.
    fn cholesky(&mut self, a: &mut [f64], k: usize, min_pivot: f64) -> bool;
}

/// The slice loops: fastest for small systems, no dependencies, `no_std`.
pub(crate) struct SliceKernel;

impl Kernel for SliceKernel {
    fn gram(&mut self, jac: &[f64], m: usize, n: usize, wide: bool, a: &mut [f64], mu2: f64) {
        gram(jac, m, n, wide, a, mu2);
    }
    fn cholesky(&mut self, a: &mut [f64], k: usize, min_pivot: f64) -> bool {
        cholesky_in_place(a, k, min_pivot)
    }
}

/// The solve for any size `(m, n)` (lengths checked by the caller).
pub(crate) fn solve_general(
    jac: &[f64],
    (m, n): (usize, usize),
    v: &[f64],
    out: &mut [f64],
    damping: Damping,
    scratch: &mut [f64],
    kernel: &mut impl Kernel,
) -> Result<SolveInfo> {
    let k = m.min(n);
    let wide = m <= n;
    let (a, rest) = scratch.split_at_mut(k * k);
    let (y, rest) = rest.split_at_mut(m.max(n));
    let (z, w) = rest.split_at_mut(k);
    // Gram matrix: JJᵀ (wide) or JᵀJ (tall).
    kernel.gram(jac, m, n, wide, a, 0.0);
    let scale = (0..k).fold(0.0f64, |s, i| s.max(a[i * k + i]));
    // Right-hand side in the Gram space.
    if wide {
        y[..m].copy_from_slice(v);
    } else {
        for c in 0..n {
            y[c] = (0..m).map(|i| jac[i * n + c] * v[i]).sum();
        }
    }
    // Keep an undamped copy of the Gram diagonal to re-damp if needed.
    let mut sigma_min = 0.0;
    let factored = kernel.cholesky(a, k, 1e-14 * scale.max(f64::MIN_POSITIVE));
    if factored {
        sigma_min = libm::sqrt(smallest_eigenvalue(a, k, z, w));
    }
    let mu2 = damping.mu_squared(sigma_min);
    if mu2 > 0.0 || !factored {
        if mu2 <= 0.0 {
            return Err(CoreError::Singular);
        }
        // Rebuild the Gram matrix, damp, refactor.
        kernel.gram(jac, m, n, wide, a, mu2);
        if !kernel.cholesky(a, k, 0.0) {
            return Err(CoreError::Singular);
        }
    }
    cholesky_solve(a, k, &mut y[..k]);
    if wide {
        for (c, o) in out.iter_mut().enumerate() {
            *o = (0..m).map(|r| jac[r * n + c] * y[r]).sum();
        }
    } else {
        out.copy_from_slice(&y[..n]);
    }
    Ok(SolveInfo {
        sigma_min,
        mu: libm::sqrt(mu2),
    })
}

/// `a = JJᵀ + μ²I` (wide) or `JᵀJ + μ²I` (tall), full symmetric storage.
fn gram(jac: &[f64], m: usize, n: usize, wide: bool, a: &mut [f64], mu2: f64) {
    let k = m.min(n);
    for r in 0..k {
        for c in 0..=r {
            let s: f64 = if wide {
                let (row_r, row_c) = (&jac[r * n..(r + 1) * n], &jac[c * n..(c + 1) * n]);
                row_r.iter().zip(row_c).map(|(x, y)| x * y).sum()
            } else {
                jac.chunks_exact(n).map(|row| row[r] * row[c]).sum()
            };
            a[r * k + c] = s;
            a[c * k + r] = s;
        }
        a[r * k + r] += mu2;
    }
}

/// In-place Cholesky `A = LLᵀ` of a row-major `k × k` SPD matrix; the lower
/// triangle becomes `L`. Returns false if a pivot is `≤ min_pivot`.
pub(crate) fn cholesky_in_place(a: &mut [f64], k: usize, min_pivot: f64) -> bool {
    for j in 0..k {
        let mut d = a[j * k + j];
        for p in 0..j {
            d -= a[j * k + p] * a[j * k + p];
        }
        if d.is_nan() || d <= min_pivot {
            return false;
        }
        let d = libm::sqrt(d);
        a[j * k + j] = d;
        for i in j + 1..k {
            let mut s = a[i * k + j];
            for p in 0..j {
                s -= a[i * k + p] * a[j * k + p];
            }
            a[i * k + j] = s / d;
        }
    }
    true
}

/// Solves `LLᵀ x = b` in place.
pub(crate) fn cholesky_solve(l: &[f64], k: usize, b: &mut [f64]) {
    for i in 0..k {
        let mut s = b[i];
        for p in 0..i {
            s -= l[i * k + p] * b[p];
        }
        b[i] = s / l[i * k + i];
    }
    for i in (0..k).rev() {
        let mut s = b[i];
        for p in i + 1..k {
            s -= l[p * k + i] * b[p];
        }
        b[i] = s / l[i * k + i];
    }
}

/// Smallest eigenvalue of `LLᵀ` by inverse iteration from the warm vector
/// `w` (updated in place; `z` is scratch). The estimate is an upper bound
/// that tightens with each iteration.
fn smallest_eigenvalue(l: &[f64], k: usize, z: &mut [f64], w: &mut [f64]) -> f64 {
    let mut norm = libm::sqrt(w.iter().map(|x| x * x).sum::<f64>());
    // A warm vector (from the previous solve of a nearby matrix) needs one
    // iteration; a cold one gets up to eight.
    let mut iterations = 1;
    if !norm.is_finite() || norm <= 0.0 {
        iterations = 8;
        for (i, wi) in w.iter_mut().enumerate() {
            *wi = 1.0 + 0.1 * i as f64;
        }
        norm = libm::sqrt(w.iter().map(|x| x * x).sum::<f64>());
    }
    w.iter_mut().for_each(|x| *x /= norm);
    let mut lambda = f64::INFINITY;
    for _ in 0..iterations {
        z.copy_from_slice(w);
        cholesky_solve(l, k, z);
        let zn = libm::sqrt(z.iter().map(|x| x * x).sum::<f64>());
        if !zn.is_finite() || zn <= 0.0 {
            return 0.0;
        }
        let next = 1.0 / zn;
        for (wi, zi) in w.iter_mut().zip(z.iter()) {
            *wi = zi / zn;
        }
        let converged = (lambda - next).abs() <= 1e-3 * next;
        lambda = next;
        if converged {
            break;
        }
    }
    lambda
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn solve(
        j: &[f64],
        m: usize,
        n: usize,
        v: &[f64],
        d: Damping,
    ) -> Result<(Vec<f64>, SolveInfo)> {
        let mut out = vec![0.0; n];
        let mut s = vec![0.0; min_norm_scratch_len(m, n)];
        let info = min_norm_solve(j, m, n, v, &mut out, d, &mut s)?;
        Ok((out, info))
    }

    #[test]
    fn square_wide_and_tall_systems() {
        // Square: exact inverse.
        let (x, info) = solve(&[2.0, 1.0, 1.0, 3.0], 2, 2, &[3.0, 5.0], Damping::DEFAULT).unwrap();
        assert_relative_eq!(x[0], 0.8, epsilon = 1e-14);
        assert_relative_eq!(x[1], 1.4, epsilon = 1e-14);
        assert!(!info.damped());
        // Eigenvalues of JJᵀ = [[5,5],[5,10]]: (15 ± √125)/2.
        // Two rows: σ_min in closed form, exact to rounding.
        assert_relative_eq!(
            info.sigma_min,
            ((15.0 - 125f64.sqrt()) / 2.0).sqrt(),
            max_relative = 1e-14
        );
        // Wide: minimum norm solution is orthogonal to the null space.
        let (x, _) = solve(
            &[1.0, 1.0, 0.0, 0.0, 1.0, 1.0],
            2,
            3,
            &[1.0, 1.0],
            Damping::NONE,
        )
        .unwrap();
        assert_relative_eq!(x[0] + x[1], 1.0, epsilon = 1e-14);
        assert_relative_eq!(x[1] + x[2], 1.0, epsilon = 1e-14);
        assert_relative_eq!(x[0] - x[1] + x[2], 0.0, epsilon = 1e-14);
        // Tall: least squares.
        let (x, _) = solve(&[1.0, 1.0, 1.0], 3, 1, &[1.0, 2.0, 6.0], Damping::NONE).unwrap();
        assert_relative_eq!(x[0], 3.0, epsilon = 1e-14);
    }

    #[test]
    fn singular_matrix_is_damped_or_refused() {
        let j = [1.0, 2.0, 2.0, 4.0];
        assert_eq!(
            solve(&j, 2, 2, &[1.0, 1.0], Damping::NONE).unwrap_err(),
            CoreError::Singular
        );
        let (x, info) = solve(&j, 2, 2, &[1.0, 2.0], Damping::DEFAULT).unwrap();
        assert!(info.damped());
        assert_relative_eq!(info.mu, Damping::DEFAULT.max_damping, epsilon = 1e-6);
        assert!(x.iter().all(|v| v.is_finite()));
        // Consistent right-hand side: J x ≈ v.
        assert_relative_eq!(x[0] + 2.0 * x[1], 1.0, epsilon = 1e-3);
    }

    #[test]
    fn near_singular_matrix_gets_graded_damping() {
        let eps = 1e-3;
        let j = [1.0, 0.0, 0.0, eps];
        let (_, info) = solve(&j, 2, 2, &[1.0, 1.0], Damping::DEFAULT).unwrap();
        assert_relative_eq!(info.sigma_min, eps, epsilon = 1e-9);
        let expected = Damping::DEFAULT.mu_squared(eps).sqrt();
        assert_relative_eq!(info.mu, expected, epsilon = 1e-9);
    }

    /// Seeded values in `[-1, 1)`.
    fn seeded(seed: u64, len: usize) -> Vec<f64> {
        let mut rng = crate::rng::SplitMix(seed);
        (0..len).map(|_| 2.0 * rng.next_f64() - 1.0).collect()
    }

    #[test]
    fn fixed_size_solves_match_the_general_path() {
        let mut damped = 0;
        for m in 1..=6 {
            for n in m..m + 4 {
                for case in 0..20u64 {
                    let mut j = seeded(1000 * m as u64 + 10 * n as u64 + case, m * n);
                    // Every fourth case nearly rank-deficient: row 0 ≈ row m−1 scaled.
                    if case % 4 == 3 && m > 1 {
                        for c in 0..n {
                            j[(m - 1) * n + c] = 0.5 * j[c] + 1e-4 * j[(m - 1) * n + c];
                        }
                    }
                    let v = seeded(7 + case, m);
                    let len = min_norm_scratch_len(m, n);
                    let (mut s1, mut s2) = (vec![0.0; len], vec![0.0; len]);
                    let (mut x1, mut x2) = (vec![0.0; n], vec![0.0; n]);
                    // Two solves each, so the warm start is exercised too.
                    for _ in 0..2 {
                        let a = min_norm_solve(&j, m, n, &v, &mut x1, Damping::DEFAULT, &mut s1)
                            .unwrap();
                        let b = solve_general(
                            &j,
                            (m, n),
                            &v,
                            &mut x2,
                            Damping::DEFAULT,
                            &mut s2,
                            &mut SliceKernel,
                        )
                        .unwrap();
                        // Two rows: exact σ_min against the general path's
                        // inverse-iteration estimate (an upper bound, up to the
                        // rounding of an ill-conditioned Gram matrix).
                        if m == 2 {
                            assert!(
                                a.sigma_min <= b.sigma_min * (1.0 + 1e-6),
                                "{} vs {}",
                                a.sigma_min,
                                b.sigma_min
                            );
                            assert_relative_eq!(a.sigma_min, b.sigma_min, max_relative = 1e-2);
                        } else {
                            assert_relative_eq!(a.sigma_min, b.sigma_min, epsilon = 1e-10);
                        }
                        if m != 2 {
                            assert_relative_eq!(a.mu, b.mu, epsilon = 1e-12);
                        }
                        let scale = x2.iter().fold(1.0f64, |s, x| s.max(x.abs()));
                        for (p, q) in x1.iter().zip(&x2) {
                            assert!((p - q).abs() <= 1e-10 * scale, "m {m} n {n}: {p} vs {q}");
                        }
                        damped += usize::from(a.damped());
                    }
                }
            }
        }
        assert!(damped > 0, "no damped case was exercised");
        // An exactly singular 3 × 4 matrix without damping is refused by both.
        let j = [1.0, 2.0, 3.0, 4.0, 2.0, 4.0, 6.0, 8.0, 0.0, 1.0, 0.0, 1.0];
        let mut s = vec![0.0; min_norm_scratch_len(3, 4)];
        let mut x = [0.0; 4];
        let r = min_norm_solve(&j, 3, 4, &[1.0; 3], &mut x, Damping::NONE, &mut s);
        assert_eq!(r.unwrap_err(), CoreError::Singular);
        let r = solve_general(
            &j,
            (3, 4),
            &[1.0; 3],
            &mut x,
            Damping::NONE,
            &mut s,
            &mut SliceKernel,
        );
        assert_eq!(r.unwrap_err(), CoreError::Singular);
    }
}

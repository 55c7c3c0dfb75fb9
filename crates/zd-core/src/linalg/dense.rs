//! Large dense solves through faer (feature `faer`): the same minimum-norm
//! solve as [`super::min_norm_solve`] (Gram matrix, Cholesky, inverse
//! iteration for `σ_min`, damping only near singularities), with the Gram
//! product and the factorisation blocked and vectorised by faer, on one
//! thread. It wins from [`DENSE_CROSSOVER`] rows up (docs/performance.md);
//! [`crate::ZdSolver`] takes it there by itself.

use alloc::vec;
use alloc::vec::Vec;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

use super::{min_norm_scratch_len, solve_general, Damping, Kernel, SolveInfo};
use crate::error::check_len;
use crate::Result;

/// The smallest `min(m, n)` from which faer's kernels beat the slice loops
/// (measured by the `linalg` benchmark of zd-bench, docs/performance.md).
pub const DENSE_CROSSOVER: usize = 48;

/// The working memory of solves of one size `m × n`, allocated once: the
/// Gram matrix, the right-hand side and the warm-started singular vector
/// (as for the slice solve), and faer's stack.
#[derive(Debug)]
pub struct DenseWorkspace {
    dims: (usize, usize),
    scratch: Vec<f64>,
    faer: FaerKernel,
}

/// faer's stack for the factorisation.
struct FaerKernel {
    stack: MemBuffer,
}

impl core::fmt::Debug for FaerKernel {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("FaerKernel")
    }
}

impl DenseWorkspace {
    /// The workspace for an `m × n` Jacobian.
    pub fn new(m: usize, n: usize) -> Self {
        let req = cholesky_in_place_scratch::<f64>(m.min(n), Par::Seq, Default::default());
        Self {
            dims: (m, n),
            scratch: vec![0.0; min_norm_scratch_len(m, n)],
            faer: FaerKernel {
                stack: MemBuffer::new(req),
            },
        }
    }

    /// The size it serves.
    pub fn dims(&self) -> (usize, usize) {
        self.dims
    }
}

impl Clone for DenseWorkspace {
    fn clone(&self) -> Self {
        let mut copy = Self::new(self.dims.0, self.dims.1);
        copy.scratch.copy_from_slice(&self.scratch);
        copy
    }
}

impl Kernel for FaerKernel {
    fn gram(&mut self, jac: &[f64], m: usize, n: usize, wide: bool, a: &mut [f64], mu2: f64) {
        let k = m.min(n);
        let j = MatRef::from_row_major_slice(jac, m, n);
        let mut dst = MatMut::from_row_major_slice_mut(a, k, k);
        // JJᵀ (wide) or JᵀJ (tall).
        let (lhs, rhs) = if wide {
            (j, j.transpose())
        } else {
            (j.transpose(), j)
        };
        matmul(dst.as_mut(), Accum::Replace, lhs, rhs, 1.0, Par::Seq);
        for i in 0..k {
            dst[(i, i)] += mu2;
        }
    }

    fn cholesky(&mut self, a: &mut [f64], k: usize, min_pivot: f64) -> bool {
        let view = MatMut::from_row_major_slice_mut(&mut *a, k, k);
        let stack = MemStack::new(&mut self.stack);
        if cholesky_in_place(
            view,
            Default::default(),
            Par::Seq,
            stack,
            Default::default(),
        )
        .is_err()
        {
            return false;
        }
        (0..k).all(|j| {
            let d = a[j * k + j] * a[j * k + j];
            d.is_finite() && d > min_pivot
        })
    }
}

/// [`super::min_norm_solve`] through faer's kernels, for large systems:
/// `out = J⁺ v` for the row-major `m × n` matrix `J` of the workspace's size.
///
/// # Errors
/// As [`super::min_norm_solve`] (a `jac` of another size than the
/// workspace's is a [`crate::InputError::DimensionMismatch`]).
pub fn min_norm_solve_dense(
    jac: &[f64],
    v: &[f64],
    out: &mut [f64],
    damping: Damping,
    workspace: &mut DenseWorkspace,
) -> Result<SolveInfo> {
    let (m, n) = workspace.dims;
    check_len("jacobian", jac, m * n)?;
    check_len("right-hand side", v, m)?;
    check_len("solution", out, n)?;
    let DenseWorkspace { scratch, faer, .. } = workspace;
    solve_general(jac, (m, n), v, out, damping, scratch, faer)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{min_norm_solve, SplitMix};

    #[test]
    fn faer_and_slices_solve_alike_wide_tall_and_damped() {
        let mut rng = SplitMix(11);
        for &(m, n) in &[(60, 60), (50, 80), (90, 55), (64, 64)] {
            let mut jac: Vec<f64> = (0..m * n).map(|_| rng.next_f64() - 0.5).collect();
            for i in 0..m.min(n) {
                jac[i * n + i] += 3.0;
            }
            let v: Vec<f64> = (0..m).map(|_| rng.next_f64()).collect();
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            let mut s = vec![0.0; min_norm_scratch_len(m, n)];
            let slice = min_norm_solve(&jac, m, n, &v, &mut a, Damping::DEFAULT, &mut s).unwrap();
            let mut ws = DenseWorkspace::new(m, n);
            let dense = min_norm_solve_dense(&jac, &v, &mut b, Damping::DEFAULT, &mut ws).unwrap();
            let diff = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(diff < 1e-12, "{m}×{n}: {diff}");
            assert!((slice.sigma_min - dense.sigma_min).abs() < 1e-9 * slice.sigma_min);
        }
        // Rank-deficient: both damp, and agree.
        let (m, n) = (50, 50);
        let mut jac = vec![0.0; m * n];
        for i in 0..m - 1 {
            jac[i * n + i] = 1.0;
        }
        let v = vec![1.0; m];
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        let mut s = vec![0.0; min_norm_scratch_len(m, n)];
        let slice = min_norm_solve(&jac, m, n, &v, &mut a, Damping::DEFAULT, &mut s).unwrap();
        let mut ws = DenseWorkspace::new(m, n);
        let dense = min_norm_solve_dense(&jac, &v, &mut b, Damping::DEFAULT, &mut ws).unwrap();
        assert!(slice.damped() && dense.damped());
        let diff = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(diff < 1e-10, "{diff}");
    }
}

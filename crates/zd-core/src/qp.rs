//! A small dense quadratic program in the form every tracking step with
//! bounds needs (docs/redundancy.md, "Bounds as constraints"):
//!
//! ```text
//! minimise ½‖v − v₀‖²   subject to   E v = e,   G v ≥ g
//! ```
//!
//! solved exactly by the dual active-set method of Goldfarb and Idnani
//! (1983), the method of `quadprog` and, in its dual form, of DAQP: it
//! starts from the unconstrained minimum `v₀` and adds the most violated
//! constraint at a time, dropping one whose multiplier would turn negative,
//! so every iterate is dual feasible and the last is the optimum. The
//! Hessian is the identity, so each iteration is a projection onto the
//! active normals' complement, from a Cholesky factor of their Gram matrix.
//! Built once for its sizes; a solve does not allocate.
//!
//! It warm-starts from the active set of the last solve: when that set is
//! still optimal (primal and dual feasible), one factorisation settles the
//! step.

use alloc::vec;
use alloc::vec::Vec;

use crate::{CoreError, InputError, Result};

/// A problem for [`DenseQp::solve`]: row-major constraint matrices.
#[derive(Clone, Copy, Debug)]
pub struct QpProblem<'a> {
    /// The unconstrained minimiser `v₀` (length `n`).
    pub v0: &'a [f64],
    /// `E`, row-major `m × n` (may be empty).
    pub eq: &'a [f64],
    /// `e` (length `m`).
    pub eq_rhs: &'a [f64],
    /// `G`, row-major `p × n` (may be empty); a row with `g = −∞` is never active.
    pub ineq: &'a [f64],
    /// `g` (length `p`).
    pub ineq_rhs: &'a [f64],
}

/// What a solve did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QpInfo {
    /// Constraints added or dropped (0 when the warm start held or `v₀`
    /// was feasible).
    pub iterations: usize,
    /// Inequalities active at the optimum.
    pub active: usize,
    /// Whether the last solve's active set was optimal as it stood.
    pub warm: bool,
}

/// The solver's workspace for up to `n` variables, `m` equalities and `p`
/// inequalities.
#[derive(Clone, Debug)]
pub struct DenseQp {
    n: usize,
    m: usize,
    p: usize,
    /// Active constraints: equality `i < m`, inequality `m + j`.
    active: Vec<usize>,
    /// Their multipliers.
    mu: Vec<f64>,
    /// The active inequalities of the last solve (warm start).
    last: Vec<usize>,
    /// Cholesky factor of the active normals' Gram matrix, `k × k` in an
    /// `(n + m) × (n + m)` buffer.
    chol: Vec<f64>,
    z: Vec<f64>,
    r: Vec<f64>,
    tmp: Vec<f64>,
}

/// Relative size under which a slack or a multiplier counts as zero.
const EPS: f64 = 1e-12;

/// Relative size (of a squared norm) under which a constraint's normal
/// counts as spanned by the active ones: a projection shorter than 10⁻⁴ of
/// the normal would take a step of 10⁸ times its slack, which only rounding
/// makes finite.
const DEPENDENT: f64 = 1e-8;

/// The relative error of a product `row·v` over an active set as close to
/// dependent as [`DEPENDENT`] allows: rounding (10⁻¹⁶) times the Gram
/// matrix's condition (up to 10⁸), with a margin of ten.
const ROUNDING: f64 = 1e-7;

impl DenseQp {
    /// A workspace for problems of `n` variables, `m` equalities and `p`
    /// inequalities.
    pub fn new(n: usize, m: usize, p: usize) -> Self {
        let k = n + m;
        Self {
            n,
            m,
            p,
            active: Vec::with_capacity(k + 1),
            mu: Vec::with_capacity(k + 1),
            last: Vec::with_capacity(k + 1),
            chol: vec![0.0; k * k],
            z: vec![0.0; n],
            r: vec![0.0; k + 1],
            tmp: vec![0.0; k + 1],
        }
    }

    /// Forgets the warm start.
    pub fn reset(&mut self) {
        self.last.clear();
    }

    /// Solves `problem` into `v`.
    ///
    /// # Errors
    /// [`InputError::DimensionMismatch`] for wrong sizes;
    /// [`CoreError::Singular`] for dependent equalities;
    /// [`CoreError::QpInfeasible`] when no `v` meets every constraint.
    pub fn solve(&mut self, problem: &QpProblem<'_>, v: &mut [f64]) -> Result<QpInfo> {
        self.check(problem, v)?;
        if self.try_warm(problem, v) && self.verified(problem, v) {
            let active = self.active.len() - self.m_of(problem);
            return Ok(QpInfo {
                iterations: 0,
                active,
                warm: true,
            });
        }
        self.equalities(problem, v)?;
        let iterations = self.inequalities(problem, v)?;
        if !self.verified(problem, v) {
            self.last.clear();
            return Err(CoreError::QpInfeasible {
                reason: "the active constraints are numerically dependent",
            });
        }
        self.last.clear();
        let m = self.m_of(problem);
        self.last.extend(self.active.iter().filter(|&&c| c >= m));
        Ok(QpInfo {
            iterations,
            active: self.last.len(),
            warm: false,
        })
    }

    /// Whether `v` meets every constraint, to `10⁻⁹` of its right-hand side
    /// and [`ROUNDING`] of the terms `Σ|row_i v_i|` its product sums (not
    /// of `‖row‖·‖v‖`: a relaxed problem's large slack variables would widen
    /// the tolerance of rows they take no part in): an
    /// active set that rounding made singular can give a `v` that does
    /// not, and that is never returned as a solution.
    fn verified(&self, problem: &QpProblem<'_>, v: &[f64]) -> bool {
        let (m, p) = (problem.eq_rhs.len(), problem.ineq_rhs.len());
        (0..m + p).all(|c| {
            let (row, rhs) = Self::row(problem, c);
            let r = dot(row, v) - rhs;
            let terms: f64 = row.iter().zip(v).map(|(a, b)| libm::fabs(a * b)).sum();
            let tol = 1e-9 * (1e-3 + rhs.abs()) + ROUNDING * terms;
            if c < m {
                r.abs() <= tol
            } else {
                r >= -tol
            }
        })
    }

    fn m_of(&self, problem: &QpProblem<'_>) -> usize {
        problem.eq_rhs.len()
    }

    fn check(&self, problem: &QpProblem<'_>, v: &[f64]) -> Result<()> {
        let n = problem.v0.len();
        let (m, p) = (problem.eq_rhs.len(), problem.ineq_rhs.len());
        let fits = |what, found: usize, expected: usize| {
            if found == expected {
                Ok(())
            } else {
                Err(CoreError::Input(InputError::DimensionMismatch {
                    what,
                    expected,
                    found,
                }))
            }
        };
        fits("qp variables", n.min(self.n), n)?;
        fits("qp equalities", m.min(self.m), m)?;
        fits("qp inequalities", p.min(self.p), p)?;
        fits("qp solution", v.len(), n)?;
        fits("qp equality matrix", problem.eq.len(), m * n)?;
        fits("qp inequality matrix", problem.ineq.len(), p * n)
    }

    /// Row `c` of the constraints (equalities first) and its right-hand side.
    fn row<'a>(problem: &QpProblem<'a>, c: usize) -> (&'a [f64], f64) {
        let (n, m) = (problem.v0.len(), problem.eq_rhs.len());
        if c < m {
            (&problem.eq[c * n..(c + 1) * n], problem.eq_rhs[c])
        } else {
            let j = c - m;
            (&problem.ineq[j * n..(j + 1) * n], problem.ineq_rhs[j])
        }
    }

    /// The last solve's active set, if it is optimal for this problem.
    fn try_warm(&mut self, problem: &QpProblem<'_>, v: &mut [f64]) -> bool {
        let (m, p) = (problem.eq_rhs.len(), problem.ineq_rhs.len());
        self.active.clear();
        self.active.extend(0..m);
        // A problem with fewer rows than the last (a plant's rows come and
        // go) keeps only the rows it has; a wrong guess is caught below.
        let kept = self.last.iter().copied().filter(|&c| c >= m && c < m + p);
        self.active.extend(kept);
        if !self.factor(problem) {
            return false;
        }
        self.solve_active(problem, v);
        let dual = self
            .active
            .iter()
            .zip(&self.mu)
            .all(|(&c, &u)| c < m || u >= -EPS);
        dual && self.most_violated(problem, v).is_none()
    }

    /// `v = v₀ + N μ` with `Nᵀv` equal to the active right-hand sides.
    fn solve_active(&mut self, problem: &QpProblem<'_>, v: &mut [f64]) {
        let k = self.active.len();
        for (a, &c) in self.active.iter().enumerate() {
            let (row, rhs) = Self::row(problem, c);
            self.tmp[a] = rhs - dot(row, problem.v0);
        }
        self.chol_solve(k);
        self.mu.clear();
        self.mu.extend_from_slice(&self.tmp[..k]);
        v.copy_from_slice(problem.v0);
        for (a, &c) in self.active.iter().enumerate() {
            let (row, _) = Self::row(problem, c);
            axpy(self.mu[a], row, v);
        }
    }

    /// The equality-constrained minimum (every equality active).
    fn equalities(&mut self, problem: &QpProblem<'_>, v: &mut [f64]) -> Result<()> {
        self.active.clear();
        self.active.extend(0..problem.eq_rhs.len());
        if !self.factor(problem) {
            return Err(CoreError::Singular);
        }
        self.solve_active(problem, v);
        Ok(())
    }

    /// Goldfarb–Idnani over the inequalities from the equality-constrained
    /// minimum; returns how many constraints it added or dropped.
    fn inequalities(&mut self, problem: &QpProblem<'_>, v: &mut [f64]) -> Result<usize> {
        let m = problem.eq_rhs.len();
        let cap = 4 * (problem.v0.len() + problem.ineq_rhs.len() + 1);
        let mut iterations = 0;
        while let Some((p, mut slack)) = self.most_violated(problem, v) {
            let mut mu_p = 0.0;
            loop {
                iterations += 1;
                if iterations > cap {
                    return Err(CoreError::QpInfeasible {
                        reason: "the active-set iteration did not settle",
                    });
                }
                let (row, _) = Self::row(problem, p);
                let ztn = self.direction(problem, row);
                let scale = dot(row, row);
                let room = self.active.len() < problem.v0.len();
                let full = (room && ztn > DEPENDENT * scale).then(|| -slack / ztn);
                let partial = self.blocking(m);
                let t = match (full, partial) {
                    (None, None) => {
                        return Err(CoreError::QpInfeasible {
                            reason: "the constraints admit no solution",
                        })
                    }
                    (Some(f), Some((_, b))) => f.min(b),
                    (Some(f), None) => f,
                    (None, Some((_, b))) => b,
                };
                if full.is_some() {
                    axpy(t, &self.z[..v.len()], v);
                }
                for (u, r) in self.mu.iter_mut().zip(&self.r) {
                    *u -= t * r;
                }
                mu_p += t;
                slack += t * ztn;
                if full == Some(t) {
                    self.active.push(p);
                    self.mu.push(mu_p);
                    if !self.factor(problem) {
                        return Err(CoreError::Singular);
                    }
                    break;
                }
                let (drop, _) = partial.unwrap_or((0, 0.0));
                self.active.remove(drop);
                self.mu.remove(drop);
                if !self.factor(problem) {
                    return Err(CoreError::Singular);
                }
            }
        }
        Ok(iterations)
    }

    /// The active inequality whose multiplier reaches 0 first along `r`,
    /// and the step that takes it there.
    fn blocking(&self, m: usize) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (a, (&c, (&u, &r))) in self
            .active
            .iter()
            .zip(self.mu.iter().zip(&self.r))
            .enumerate()
        {
            if c >= m && r > EPS {
                let t = u.max(0.0) / r;
                if best.is_none_or(|(_, b)| t < b) {
                    best = Some((a, t));
                }
            }
        }
        best
    }

    /// The most violated inactive inequality and its (negative) slack.
    fn most_violated(&self, problem: &QpProblem<'_>, v: &[f64]) -> Option<(usize, f64)> {
        let m = problem.eq_rhs.len();
        let mut worst: Option<(usize, f64)> = None;
        for j in 0..problem.ineq_rhs.len() {
            let c = m + j;
            if self.active.contains(&c) {
                continue;
            }
            let (row, rhs) = Self::row(problem, c);
            let slack = dot(row, v) - rhs;
            let tol = EPS * (1.0 + rhs.abs());
            if slack < -tol && worst.is_none_or(|(_, s)| slack < s) {
                worst = Some((c, slack));
            }
        }
        worst
    }

    /// `r = (NᵀN)⁻¹Nᵀq` and `z = q − N r` (the part of `q` no active
    /// normal spans); returns `zᵀq`.
    fn direction(&mut self, problem: &QpProblem<'_>, q: &[f64]) -> f64 {
        let k = self.active.len();
        for (a, &c) in self.active.iter().enumerate() {
            self.tmp[a] = dot(Self::row(problem, c).0, q);
        }
        self.chol_solve(k);
        self.r[..k].copy_from_slice(&self.tmp[..k]);
        let z = &mut self.z[..q.len()];
        z.copy_from_slice(q);
        for (a, &c) in self.active.iter().enumerate() {
            axpy(-self.r[a], Self::row(problem, c).0, z);
        }
        dot(z, q)
    }

    /// Cholesky factor of the active normals' Gram matrix; false when they
    /// are dependent.
    fn factor(&mut self, problem: &QpProblem<'_>) -> bool {
        let k = self.active.len();
        let s = self.n + self.m;
        if k > s {
            return false;
        }
        for a in 0..k {
            for b in 0..=a {
                let g = dot(
                    Self::row(problem, self.active[a]).0,
                    Self::row(problem, self.active[b]).0,
                );
                self.chol[a * s + b] = g;
            }
        }
        for a in 0..k {
            let scale = self.chol[a * s + a];
            for b in 0..=a {
                let mut x = self.chol[a * s + b];
                for c in 0..b {
                    x -= self.chol[a * s + c] * self.chol[b * s + c];
                }
                if a == b {
                    if x <= DEPENDENT * scale.max(f64::MIN_POSITIVE) {
                        return false;
                    }
                    self.chol[a * s + a] = libm::sqrt(x);
                } else {
                    self.chol[a * s + b] = x / self.chol[b * s + b];
                }
            }
        }
        true
    }

    /// `tmp[..k] := (L Lᵀ)⁻¹ tmp[..k]`.
    fn chol_solve(&mut self, k: usize) {
        let s = self.n + self.m;
        for a in 0..k {
            let mut x = self.tmp[a];
            for c in 0..a {
                x -= self.chol[a * s + c] * self.tmp[c];
            }
            self.tmp[a] = x / self.chol[a * s + a];
        }
        for a in (0..k).rev() {
            let mut x = self.tmp[a];
            for c in a + 1..k {
                x -= self.chol[c * s + a] * self.tmp[c];
            }
            self.tmp[a] = x / self.chol[a * s + a];
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// The largest violation of the optimality conditions of `problem` at `v`
/// with multipliers: `‖v − v₀ − Eᵀλ − Gᵀμ‖∞`, primal infeasibility, `μ`'s
/// negative part and complementarity `|μ_j (G v − g)_j|` (for tests and
/// for comparing solvers). `lambda` has `m` entries, `mu` `p`.
pub fn kkt_residual(problem: &QpProblem<'_>, v: &[f64], lambda: &[f64], mu: &[f64]) -> f64 {
    let n = problem.v0.len();
    let mut worst = 0.0f64;
    let mut grad: Vec<f64> = v.iter().zip(problem.v0).map(|(a, b)| a - b).collect();
    for (i, &l) in lambda.iter().enumerate() {
        axpy(-l, &problem.eq[i * n..(i + 1) * n], &mut grad);
        worst = worst.max((dot(&problem.eq[i * n..(i + 1) * n], v) - problem.eq_rhs[i]).abs());
    }
    for (j, &u) in mu.iter().enumerate() {
        let row = &problem.ineq[j * n..(j + 1) * n];
        axpy(-u, row, &mut grad);
        let slack = dot(row, v) - problem.ineq_rhs[j];
        worst = worst.max((-slack).max(0.0)).max((-u).max(0.0));
        if slack.is_finite() {
            worst = worst.max((u * slack).abs());
        }
    }
    grad.iter().fold(worst, |w, g| w.max(g.abs()))
}

impl DenseQp {
    /// The multipliers of the last solve: `λ` per equality into `lambda`
    /// (length `m` of the problem) and `μ ≥ 0` per inequality into `mu`
    /// (length `p`), 0 for the inactive ones.
    pub fn multipliers(&self, problem: &QpProblem<'_>, lambda: &mut [f64], mu: &mut [f64]) {
        let m = problem.eq_rhs.len();
        lambda.iter_mut().for_each(|x| *x = 0.0);
        mu.iter_mut().for_each(|x| *x = 0.0);
        for (&c, &u) in self.active.iter().zip(&self.mu) {
            if c < m {
                lambda[c] = u;
            } else {
                mu[c - m] = u;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_and_a_plane() {
        // min ½‖v − (2, 2)‖² s.t. v₁ + v₂ = 1, v₁ ≤ 0.25 → (0.25, 0.75).
        let problem = QpProblem {
            v0: &[2.0, 2.0],
            eq: &[1.0, 1.0],
            eq_rhs: &[1.0],
            ineq: &[-1.0, 0.0],
            ineq_rhs: &[-0.25],
        };
        let mut qp = DenseQp::new(2, 1, 1);
        let mut v = [0.0; 2];
        let info = qp.solve(&problem, &mut v).unwrap();
        assert!(
            (v[0] - 0.25).abs() < 1e-15 && (v[1] - 0.75).abs() < 1e-15,
            "{v:?}"
        );
        assert_eq!((info.active, info.warm), (1, false));
        let (mut l, mut m) = ([0.0], [0.0]);
        qp.multipliers(&problem, &mut l, &mut m);
        assert!(kkt_residual(&problem, &v, &l, &m) < 1e-14);
        // The same problem again: the warm start settles it at once.
        let again = qp.solve(&problem, &mut v).unwrap();
        assert!(again.warm && again.iterations == 0);
    }

    #[test]
    fn a_warm_start_from_a_problem_with_more_rows_keeps_the_rows_there_are() {
        // Three rows, the last active; then the same QP with one row and
        // then with none and no equality: each solved afresh where the
        // warm start does not hold (it used to index past the rows).
        let mut qp = DenseQp::new(2, 1, 3);
        let mut v = [0.0; 2];
        let three = QpProblem {
            v0: &[2.0, 2.0],
            eq: &[1.0, 1.0],
            eq_rhs: &[1.0],
            ineq: &[1.0, 0.0, 0.0, 1.0, -1.0, 0.0],
            ineq_rhs: &[-5.0, -5.0, -0.25],
        };
        qp.solve(&three, &mut v).unwrap();
        assert!((v[0] - 0.25).abs() < 1e-15, "{v:?}");
        let one = QpProblem {
            ineq: &[1.0, 0.0],
            ineq_rhs: &[-5.0],
            ..three
        };
        qp.solve(&one, &mut v).unwrap();
        assert!(
            (v[0] - 0.5).abs() < 1e-15 && (v[1] - 0.5).abs() < 1e-15,
            "{v:?}"
        );
        qp.solve(&three, &mut v).unwrap();
        let free = QpProblem {
            eq: &[],
            eq_rhs: &[],
            ineq: &[1.0, 0.0],
            ineq_rhs: &[-5.0],
            ..three
        };
        qp.solve(&free, &mut v).unwrap();
        assert_eq!(v, [2.0, 2.0]);
    }

    #[test]
    fn infeasible_and_malformed_problems_are_errors() {
        let problem = QpProblem {
            v0: &[0.0],
            eq: &[],
            eq_rhs: &[],
            ineq: &[1.0, -1.0],
            ineq_rhs: &[1.0, 0.0], // v ≥ 1 and v ≤ 0
        };
        let mut qp = DenseQp::new(1, 0, 2);
        let mut v = [0.0];
        assert!(matches!(
            qp.solve(&problem, &mut v),
            Err(CoreError::QpInfeasible { .. })
        ));
        let short = QpProblem {
            ineq: &[1.0],
            ..problem
        };
        assert!(matches!(qp.solve(&short, &mut v), Err(CoreError::Input(_))));
    }
}

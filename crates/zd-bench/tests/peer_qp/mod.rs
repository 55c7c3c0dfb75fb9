//! clarabel on a [`zd_bench::QpCase`], for the QP peer test and benchmark.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use zd_bench::QpCase;

/// clarabel's status and solution of `case`: `P = I`, `q = −v₀`,
/// `[E; −G] v + s = [e; −g]`, `s` in the zero cone then the nonnegative one.
pub fn solve(case: &QpCase) -> (SolverStatus, Vec<f64>) {
    let n = case.n;
    let (m, p) = (case.eq_rhs.len(), case.ineq_rhs.len());
    let rows: Vec<Vec<f64>> = (0..m)
        .map(|r| case.eq[r * n..(r + 1) * n].to_vec())
        .chain((0..p).map(|r| case.ineq[r * n..(r + 1) * n].iter().map(|x| -x).collect()))
        .collect();
    let a = CscMatrix::from(&rows);
    let b: Vec<f64> = case
        .eq_rhs
        .iter()
        .copied()
        .chain(case.ineq_rhs.iter().map(|g| -g))
        .collect();
    let q: Vec<f64> = case.v0.iter().map(|x| -x).collect();
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        ..DefaultSettings::default()
    };
    let cones = [ZeroConeT(m), NonnegativeConeT(p)];
    let mut solver =
        DefaultSolver::new(&CscMatrix::identity(n), &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    (solver.solution.status, solver.solution.x.clone())
}

/// clarabel's solution, which must be one.
#[allow(dead_code)] // the benchmark times `solve` only
pub fn solution(case: &QpCase) -> Vec<f64> {
    let (status, x) = solve(case);
    assert!(
        matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved),
        "{status:?}"
    );
    x
}

/// Whether clarabel finds `case` primal infeasible.
#[allow(dead_code)] // the benchmark times `solve` only
pub fn infeasible(case: &QpCase) -> bool {
    matches!(
        solve(case).0,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
    )
}

//! zd-core's dense active-set QP (`zd_core::qp`) against the clarabel crate's
//! interior-point solver on seeded random problems of a tracking step's
//! shape: `min ½‖v − v₀‖²` subject to `E v = e` (3 or 6 task rows) and a
//! box on 7 or 8 joints that the unconstrained minimum breaks.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use zd_core::qp::{kkt_residual, DenseQp, QpProblem};
use zd_core::SplitMix;

/// A feasible random problem: `E` random, a point inside the box defines
/// `e`, and `v₀` lies outside the box on some joints.
struct Random {
    n: usize,
    v0: Vec<f64>,
    eq: Vec<f64>,
    eq_rhs: Vec<f64>,
    ineq: Vec<f64>,
    ineq_rhs: Vec<f64>,
}

impl Random {
    fn new(rng: &mut SplitMix, n: usize, m: usize) -> Self {
        let eq: Vec<f64> = (0..m * n).map(|_| rng.next_signed()).collect();
        let (lo, hi): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|_| {
                let c = 0.5 * rng.next_signed();
                let w = 0.05 + 0.5 * rng.next_f64();
                (c - w, c + w)
            })
            .unzip();
        let inside: Vec<f64> = (0..n)
            .map(|i| lo[i] + (hi[i] - lo[i]) * rng.next_f64())
            .collect();
        let eq_rhs = (0..m)
            .map(|r| (0..n).map(|c| eq[r * n + c] * inside[c]).sum())
            .collect();
        let v0 = (0..n).map(|_| 1.5 * rng.next_signed()).collect();
        let mut ineq = vec![0.0; 2 * n * n];
        let mut ineq_rhs = vec![0.0; 2 * n];
        for i in 0..n {
            ineq[(2 * i) * n + i] = 1.0; // v_i ≥ lo_i
            ineq_rhs[2 * i] = lo[i];
            ineq[(2 * i + 1) * n + i] = -1.0; // −v_i ≥ −hi_i
            ineq_rhs[2 * i + 1] = -hi[i];
        }
        Self {
            n,
            v0,
            eq,
            eq_rhs,
            ineq,
            ineq_rhs,
        }
    }

    fn problem(&self) -> QpProblem<'_> {
        QpProblem {
            v0: &self.v0,
            eq: &self.eq,
            eq_rhs: &self.eq_rhs,
            ineq: &self.ineq,
            ineq_rhs: &self.ineq_rhs,
        }
    }

    /// clarabel's solution: `P = I`, `q = −v₀`, `[E; −G] v + s = [e; −g]`.
    fn clarabel(&self) -> Vec<f64> {
        let n = self.n;
        let (m, p) = (self.eq_rhs.len(), self.ineq_rhs.len());
        let rows: Vec<Vec<f64>> = (0..m)
            .map(|r| self.eq[r * n..(r + 1) * n].to_vec())
            .chain((0..p).map(|r| self.ineq[r * n..(r + 1) * n].iter().map(|x| -x).collect()))
            .collect();
        let a = CscMatrix::from(&rows);
        let b: Vec<f64> = self
            .eq_rhs
            .iter()
            .copied()
            .chain(self.ineq_rhs.iter().map(|g| -g))
            .collect();
        let q: Vec<f64> = self.v0.iter().map(|x| -x).collect();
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
        assert!(
            matches!(
                solver.solution.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            ),
            "{:?}",
            solver.solution.status
        );
        solver.solution.x.clone()
    }
}

#[test]
fn the_active_set_solution_meets_kkt_and_matches_clarabel() {
    let mut rng = SplitMix(0x5eed_2026);
    let mut active = 0;
    for case in 0..400 {
        let (n, m) = [(7, 3), (7, 6), (8, 3), (8, 6)][case % 4];
        let r = Random::new(&mut rng, n, m);
        let problem = r.problem();
        let mut qp = DenseQp::new(n, m, 2 * n);
        let mut v = vec![0.0; n];
        let info = qp.solve(&problem, &mut v).unwrap();
        active += info.active;
        let (mut lambda, mut mu) = (vec![0.0; m], vec![0.0; 2 * n]);
        qp.multipliers(&problem, &mut lambda, &mut mu);
        let kkt = kkt_residual(&problem, &v, &lambda, &mu);
        assert!(kkt <= 1e-9, "case {case}: KKT residual {kkt:e}");
        let peer = r.clarabel();
        let gap = v
            .iter()
            .zip(&peer)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-6, "case {case}: {v:?} vs clarabel {peer:?}");
    }
    // The problems do exercise the box: about one bound in four is active.
    assert!(active > 400, "{active} active bounds over 400 problems");
}

//! zd-core's dense active-set QP (`zd_core::qp`) against the clarabel crate's
//! interior-point solver on seeded random problems of a tracking step's
//! shape (`zd_bench::QpCase`): `min ½‖v − v₀‖²` subject to `E v = e` (3 or
//! 6 task rows) and a box on 7 or 8 joints that the unconstrained minimum
//! breaks.

mod peer_qp;

use zd_bench::QpCase;
use zd_core::qp::{kkt_residual, DenseQp};
use zd_core::SplitMix;

#[test]
fn the_active_set_solution_meets_kkt_and_matches_clarabel() {
    let mut rng = SplitMix(0x5eed_2026);
    let mut active = 0;
    for case in 0..400 {
        let (n, m) = [(7, 3), (7, 6), (8, 3), (8, 6)][case % 4];
        let r = QpCase::new(&mut rng, n, m);
        let problem = r.problem();
        let mut qp = DenseQp::new(n, m, 2 * n);
        let mut v = vec![0.0; n];
        let info = qp.solve(&problem, &mut v).unwrap();
        active += info.active;
        let (mut lambda, mut mu) = (vec![0.0; m], vec![0.0; 2 * n]);
        qp.multipliers(&problem, &mut lambda, &mut mu);
        let kkt = kkt_residual(&problem, &v, &lambda, &mu);
        assert!(kkt <= 1e-9, "case {case}: KKT residual {kkt:e}");
        let peer = peer_qp::solution(&r);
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

#[test]
fn problems_without_a_solution_are_refused_as_clarabel_refuses_them() {
    // The task's right-hand side moved off a point inside the box: some
    // problems are feasible, some are not. An answer is always feasible; a
    // refusal is always one clarabel agrees with.
    let mut rng = SplitMix(0x0bad_2026);
    let (mut solved, mut refused) = (0, 0);
    for case in 0..300 {
        let (n, m) = [(7, 3), (7, 6)][case % 2];
        let mut r = QpCase::new(&mut rng, n, m);
        for e in &mut r.eq_rhs {
            *e += 0.5 * rng.next_signed();
        }
        let problem = r.problem();
        let mut qp = DenseQp::new(n, m, 2 * n);
        let mut v = vec![0.0; n];
        match qp.solve(&problem, &mut v) {
            Ok(_) => {
                solved += 1;
                let (mut lambda, mut mu) = (vec![0.0; m], vec![0.0; 2 * n]);
                qp.multipliers(&problem, &mut lambda, &mut mu);
                let kkt = kkt_residual(&problem, &v, &lambda, &mu);
                assert!(kkt <= 1e-9, "case {case}: KKT residual {kkt:e}");
            }
            Err(e) => {
                refused += 1;
                assert!(
                    matches!(e, zd_core::CoreError::QpInfeasible { .. }),
                    "case {case}: {e}"
                );
                assert!(
                    peer_qp::infeasible(&r),
                    "case {case}: clarabel solved what was refused"
                );
            }
        }
    }
    assert!(
        solved > 20 && refused > 20,
        "{solved} solved, {refused} refused"
    );
}

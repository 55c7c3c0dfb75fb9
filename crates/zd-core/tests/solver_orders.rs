//! The generic ZD solver's measured error orders are p + 1 (SPEC §3).

use zd_core::convergence::{cubic_steady_state_error, loglog_slope, CubicProblem};
use zd_core::{catalogue, CoreError, DerivativeMode, SolverConfig, ZdSolver};

#[test]
fn solver_orders_are_two_three_four() {
    let taus = [0.04, 0.02, 0.01, 0.005];
    for mode in [DerivativeMode::Known, DerivativeMode::Estimated] {
        for (name, expected) in [("ZD-I", 2.0), ("ZD-II", 3.0), ("ZD-III", 4.0)] {
            let errors: Vec<f64> = taus
                .iter()
                .map(|&tau| {
                    let mut config = SolverConfig::new(tau, 0.1);
                    config.derivative = mode;
                    cubic_steady_state_error(catalogue(name).unwrap(), config, 20.0).unwrap()
                })
                .collect();
            let slope = loglog_slope(&taus, &errors, 0.0).unwrap();
            assert!(
                (slope - expected).abs() < 0.15,
                "{name} {mode:?}: slope {slope:.3}, errors {errors:?}"
            );
        }
    }
}

#[test]
fn unstable_gain_is_refused_with_the_range() {
    let problem = CubicProblem {
        known_derivative: true,
    };
    let f = catalogue("ZD-III").unwrap();
    let msg = ZdSolver::new(f, &problem, SolverConfig::new(0.01, 0.3))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("0.3") && msg.contains("0.280776"), "{msg}");
    assert!(ZdSolver::new(f, &problem, SolverConfig::new(0.0, 0.1)).is_err());
    assert!(ZdSolver::new(f, &problem, SolverConfig::new(f64::NAN, 0.1)).is_err());
}

#[test]
fn known_mode_without_derivative_is_a_typed_error() {
    let mut problem = CubicProblem {
        known_derivative: false,
    };
    let mut solver = ZdSolver::new(
        catalogue("ZD-I").unwrap(),
        &problem,
        SolverConfig::new(0.01, 0.1),
    )
    .unwrap();
    let mut next = [0.0; 3];
    assert_eq!(
        solver
            .step(&mut problem, &[0.0; 3], 0.0, &mut next)
            .unwrap_err(),
        CoreError::MissingTimeDerivative
    );
}

#[test]
fn formula_precision_is_measured_as_p() {
    for (name, p) in [("euler", 1.0), ("taylor-zhang", 2.0), ("lzlm-2018", 3.0)] {
        let f = catalogue(name).unwrap();
        let taus = [0.04, 0.02, 0.01, 0.005];
        let errors = taus.map(|tau| {
            zd_core::convergence::derivative_error(
                &f,
                |t| t.sin() + (0.5 * t).exp(),
                |t| t.cos() + 0.5 * (0.5 * t).exp(),
                1.0,
                tau,
            )
        });
        let slope = loglog_slope(&taus, &errors, 0.0).unwrap();
        assert!((slope - p).abs() < 0.1, "{name}: {slope}");
    }
}

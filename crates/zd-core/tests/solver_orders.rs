//! The generic ZD solver's measured error orders are p + 1 (docs/formulas.md).

use zd_core::convergence::{cubic_steady_state_error, loglog_slope, CubicProblem};
use zd_core::{catalogue, CoreError, Derivative, SolverConfig, ZdSolver};

#[test]
fn solver_orders_are_two_three_four() {
    let taus = [0.04, 0.02, 0.01, 0.005];
    for mode in [Derivative::Known, Derivative::Estimated] {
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

/// `f(x, t) = A(t) x − b(t)` with `A(t) = 2·Rot(t)`, a Jacobian that turns
/// a full circle every 2π s: differencing `f` along the computed trajectory
/// fed the state back through `A`'s change and diverged at τ = 0.1 s inside
/// the formula's gain range. The estimate in time alone must not.
struct Turning;

impl zd_core::Problem for Turning {
    fn dims(&self) -> (usize, usize) {
        (2, 2)
    }
    fn evaluate(&mut self, x: &[f64], t: f64, f: &mut [f64], jac: &mut zd_core::JacobianMut<'_>) {
        let (s, c) = t.sin_cos();
        let a = [2.0 * c, -2.0 * s, 2.0 * s, 2.0 * c];
        let b = [(0.5 * t).sin(), (0.3 * t).cos()];
        f[0] = a[0] * x[0] + a[1] * x[1] - b[0];
        f[1] = a[2] * x[0] + a[3] * x[1] - b[1];
        jac.copy_from(&zd_core::nalgebra::Matrix2::from_row_slice(&a));
    }
    fn time_derivative(&mut self, x: &[f64], t: f64, ft: &mut [f64]) -> bool {
        let (s, c) = t.sin_cos();
        ft[0] = -2.0 * s * x[0] - 2.0 * c * x[1] - 0.5 * (0.5 * t).cos();
        ft[1] = 2.0 * c * x[0] - 2.0 * s * x[1] + 0.3 * (0.3 * t).sin();
        true
    }
}

#[test]
fn a_jacobian_that_turns_too_fast_is_refused_not_diverged() {
    let run = |name: &str, tau: f64, mode: Derivative| -> Result<[f64; 4], CoreError> {
        let mut config = SolverConfig::new(tau, 0.1);
        config.derivative = mode;
        let mut solver = ZdSolver::new(catalogue(name).unwrap(), &Turning, config)?;
        let (mut x, mut next) = ([0.0, 0.0], [0.0, 0.0]);
        let steps = (40.0 / tau) as usize;
        // The largest residual in each quarter of the run.
        let mut quarters = [0.0f64; 4];
        for k in 0..steps {
            solver.step(&mut Turning, &x, k as f64 * tau, &mut next)?;
            let r = solver.residual();
            let q = &mut quarters[4 * k / steps];
            *q = q.max((r[0] * r[0] + r[1] * r[1]).sqrt());
            x = next;
        }
        Ok(quarters)
    };
    // τ = 0.1 s: the Jacobian turns 0.1 rad a step, more than ZD-III's
    // margin at h = 0.1 covers: a typed error, not a growing residual.
    for mode in [Derivative::Known, Derivative::Estimated] {
        let e = run("ZD-III", 0.1, mode).unwrap_err();
        assert!(matches!(e, CoreError::Uncertified { .. }), "{mode:?}: {e}");
    }
    // Small enough a step, and every run that is not refused settles.
    for (name, tau, mode) in [
        ("ZD-I", 0.01, Derivative::Known),
        ("ZD-III", 0.01, Derivative::Known),
        ("ZD-III", 0.002, Derivative::Estimated),
    ] {
        let q = run(name, tau, mode).unwrap_or_else(|e| panic!("{name} {tau} {mode:?}: {e}"));
        assert!(
            q[3] < 1e-2 && q[3] <= 2.0 * q[1],
            "{name} {tau} {mode:?}: {q:?}"
        );
    }
}

/// The gain policy is the law's, shared with the trackers: a 0-unstable
/// formula accepted by opt-in takes any finite positive gain.
#[test]
fn the_solver_takes_the_laws_gain_policy() {
    let problem = CubicProblem {
        known_derivative: true,
    };
    let unstable = zd_core::Formula::parse("1/3, 1/2, -1, 1/6").unwrap();
    let mut config = SolverConfig::new(0.01, 0.1);
    assert!(matches!(
        ZdSolver::new(unstable, &problem, config),
        Err(CoreError::ZeroUnstable { .. })
    ));
    config.stability = zd_core::StabilityPolicy::AllowUnstable;
    assert!(ZdSolver::new(unstable, &problem, config).is_ok());
    config.h = -1.0;
    assert!(matches!(
        ZdSolver::new(unstable, &problem, config),
        Err(CoreError::Input(
            zd_core::InputError::InvalidParameter { .. }
        ))
    ));
}

/// `f(x, t) = A(t) x − b(t)` with `n = 64` (above the dense crossover, so
/// faer's kernels solve it when the `faer` feature is on): `A(t)` is a
/// dominant diagonal `8 + sin(t + i)` plus a coupling `0.1 cos(t)` between
/// neighbours, `b_i(t) = sin(t + 0.1 i)`.
struct Chain64;

impl Chain64 {
    const N: usize = 64;
    fn a(t: f64) -> zd_core::nalgebra::DMatrix<f64> {
        let n = Self::N;
        zd_core::nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                8.0 + (t + i as f64).sin()
            } else if i.abs_diff(j) == 1 {
                0.1 * t.cos()
            } else {
                0.0
            }
        })
    }
    fn b(t: f64) -> zd_core::nalgebra::DVector<f64> {
        zd_core::nalgebra::DVector::from_fn(Self::N, |i, _| (t + 0.1 * i as f64).sin())
    }
}

impl zd_core::Problem for Chain64 {
    fn dims(&self) -> (usize, usize) {
        (Self::N, Self::N)
    }
    fn evaluate(&mut self, x: &[f64], t: f64, f: &mut [f64], jac: &mut zd_core::JacobianMut<'_>) {
        let a = Self::a(t);
        let r = &a * zd_core::nalgebra::DVector::from_column_slice(x) - Self::b(t);
        f.copy_from_slice(r.as_slice());
        jac.copy_from(&a);
    }
    fn time_derivative(&mut self, x: &[f64], t: f64, ft: &mut [f64]) -> bool {
        let n = Self::N;
        let da = zd_core::nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                (t + i as f64).cos()
            } else if i.abs_diff(j) == 1 {
                -0.1 * t.sin()
            } else {
                0.0
            }
        });
        let db = zd_core::nalgebra::DVector::from_fn(n, |i, _| (t + 0.1 * i as f64).cos());
        let r = da * zd_core::nalgebra::DVector::from_column_slice(x) - db;
        ft.copy_from_slice(r.as_slice());
        true
    }
}

#[test]
fn a_large_system_is_solved_with_the_order_of_its_formula() {
    let run = |tau: f64| {
        let f = zd_core::catalogue("ZD-III").unwrap();
        let mut solver = ZdSolver::new(f, &Chain64, SolverConfig::new(tau, 0.1)).unwrap();
        let (mut x, mut next) = (vec![0.0; Chain64::N], vec![0.0; Chain64::N]);
        let steps = (4.0 / tau).round() as usize;
        for k in 0..steps {
            solver
                .step(&mut Chain64, &x, k as f64 * tau, &mut next)
                .unwrap();
            std::mem::swap(&mut x, &mut next);
        }
        let t = steps as f64 * tau;
        let exact = Chain64::a(t).lu().solve(&Chain64::b(t)).unwrap();
        (zd_core::nalgebra::DVector::from_column_slice(&x) - exact).amax()
    };
    let taus = [0.01, 0.005, 0.0025];
    let errors: Vec<f64> = taus.iter().map(|&t| run(t)).collect();
    let slope = loglog_slope(&taus, &errors, 1e-14).unwrap();
    assert!(errors[2] < 1e-8, "{errors:?}");
    eprintln!("large system: {errors:?}, slope {slope:.2}");
    assert!(slope > 3.5, "slope {slope}: {errors:?}");
}

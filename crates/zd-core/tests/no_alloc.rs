//! The stepper and the solver do not allocate per step (counting global allocator).

use zd_core::convergence::CubicProblem as Cubic;
use zd_core::{catalogue, BackwardEstimator, Derivative, SolverConfig, Stepper, ZdSolver};

#[global_allocator]
static GLOBAL: zd_testkit::CountingAllocator = zd_testkit::CountingAllocator;

#[test]
fn steps_do_not_allocate() {
    let mut stepper = Stepper::new(catalogue("ZD-III").unwrap(), 4).unwrap();
    let mut bd = BackwardEstimator::new(4, 3).unwrap();
    let mut known = Cubic {
        known_derivative: true,
    };
    let mut estimated = Cubic {
        known_derivative: false,
    };
    let mut solver_k = ZdSolver::new(
        catalogue("ZD-III").unwrap(),
        &known,
        SolverConfig::new(0.01, 0.1),
    )
    .unwrap();
    let mut config = SolverConfig::new(0.01, 0.1);
    config.derivative = Derivative::Estimated;
    let mut solver_e = ZdSolver::new(catalogue("ZD-III").unwrap(), &estimated, config).unwrap();
    let (mut x, mut next, mut est) = ([0.1; 4], [0.0; 4], [0.0; 4]);
    let (mut y, mut ynext, mut z, mut znext) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);

    let before = zd_testkit::allocations();
    for k in 0..10_000 {
        let t = k as f64 * 0.01;
        stepper.step(&x, &[0.01; 4], &mut next).unwrap();
        x = next;
        bd.push(&x).unwrap();
        bd.estimate(&mut est).unwrap();
        solver_k.step(&mut known, &y, t, &mut ynext).unwrap();
        y = ynext;
        solver_e.step(&mut estimated, &z, t, &mut znext).unwrap();
        z = znext;
    }
    let after = zd_testkit::allocations();
    assert_eq!(after - before, 0, "allocations during 10 000 steps");
    assert!(y.iter().chain(&z).all(|v| v.is_finite()));
}

//! The generic ZD solver on a time-varying linear system
//! `A(t) x = b(t)`, whose solution `x*(t) = A(t)⁻¹ b(t)` moves: the error
//! after the transient falls as O(τ⁴) with ZD-III (O(τ^{p+1}) in general).
//!
//! `cargo run -p zd-core --example time_varying_linear`

use zd_core::nalgebra::{Matrix3, Vector3};
use zd_core::{catalogue, JacobianMut, Problem, SolverConfig, ZdSolver};

/// `A(t) = [[4 + sin t, cos t, 0], [cos t, 3, sin 2t], [0, sin 2t, 5 + cos t]]`,
/// `b(t) = [sin t, cos 2t, 1]`: `f(x, t) = A(t) x − b(t)`.
struct Linear;

impl Linear {
    fn a(t: f64) -> Matrix3<f64> {
        let (s, c, s2) = (t.sin(), t.cos(), (2.0 * t).sin());
        Matrix3::new(4.0 + s, c, 0.0, c, 3.0, s2, 0.0, s2, 5.0 + c)
    }
    fn b(t: f64) -> Vector3<f64> {
        Vector3::new(t.sin(), (2.0 * t).cos(), 1.0)
    }
    fn solution(t: f64) -> Vector3<f64> {
        Self::a(t)
            .lu()
            .solve(&Self::b(t))
            .expect("A(t) is invertible")
    }
}

impl Problem for Linear {
    fn dims(&self) -> (usize, usize) {
        (3, 3)
    }
    fn evaluate(&mut self, x: &[f64], t: f64, f: &mut [f64], jac: &mut JacobianMut<'_>) {
        let a = Self::a(t);
        let r = a * Vector3::from_column_slice(x) - Self::b(t);
        f.copy_from_slice(r.as_slice());
        jac.copy_from(&a); // H = ∂f/∂x = A(t), any layout
    }
    fn time_derivative(&mut self, x: &[f64], t: f64, ft: &mut [f64]) -> bool {
        let (s, c, c2) = (t.sin(), t.cos(), (2.0 * t).cos());
        let da = Matrix3::new(c, -s, 0.0, -s, 0.0, 2.0 * c2, 0.0, 2.0 * c2, -s);
        let db = Vector3::new(c, -2.0 * (2.0 * t).sin(), 0.0);
        let r = da * Vector3::from_column_slice(x) - db;
        ft.copy_from_slice(r.as_slice());
        true
    }
}

/// The largest error `‖x_k − x*(t_k)‖` over the second half of `[0, 10 s]`.
fn steady_state_error(tau: f64) -> Result<f64, zd_core::CoreError> {
    let mut solver = ZdSolver::new(
        catalogue("ZD-III").unwrap(),
        &Linear,
        SolverConfig::new(tau, 0.1),
    )?;
    let steps = (10.0 / tau).round() as usize;
    let (mut x, mut next) = ([0.0; 3], [0.0; 3]);
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        solver.step(&mut Linear, &x, k as f64 * tau, &mut next)?;
        x = next;
        let t = (k + 1) as f64 * tau;
        if k >= steps / 2 {
            worst = worst.max((Vector3::from(x) - Linear::solution(t)).norm());
        }
    }
    Ok(worst)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let taus = [0.01, 0.005, 0.0025];
    let errors: Vec<f64> = taus
        .iter()
        .map(|&t| steady_state_error(t))
        .collect::<Result<_, _>>()?;
    for (tau, e) in taus.iter().zip(&errors) {
        println!("tau = {tau:<5} steady-state error {e:.3e}");
    }
    let slope = zd_core::convergence::loglog_slope(&taus, &errors, 1e-14).ok_or("no slope")?;
    println!("log-log slope {slope:.2} (ZD-III: 4)");
    if (slope - 4.0).abs() > 0.3 {
        return Err(format!("slope {slope:.2} is not 4").into());
    }
    Ok(())
}

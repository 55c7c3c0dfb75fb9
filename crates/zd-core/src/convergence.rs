//! Measuring convergence orders from data: the log–log slope of errors
//! against step sizes, the measured derivative precision of a formula, and
//! the cubic test problem of docs/formulas.md with a known solution.

use crate::formula::Formula;

/// Least-squares slope of `log errors` against `log taus`, over the pairs
/// whose error is finite and at least `floor` (values at rounding level are
/// left out). `None` with fewer than two such pairs.
///
/// # Example
/// ```
/// let taus = [0.1, 0.05, 0.025];
/// let errors = taus.map(|t: f64| 3.0 * t.powi(4));
/// let slope = zd_core::convergence::loglog_slope(&taus, &errors, 0.0).unwrap();
/// assert!((slope - 4.0).abs() < 1e-12);
/// ```
pub fn loglog_slope(taus: &[f64], errors: &[f64], floor: f64) -> Option<f64> {
    let mut n = 0.0;
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for (&t, &e) in taus.iter().zip(errors) {
        if !(e.is_finite() && e > 0.0 && e >= floor && t > 0.0 && t.is_finite()) {
            continue;
        }
        let (x, y) = (libm::log(t), libm::log(e));
        n += 1.0;
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    if n < 2.0 {
        return None;
    }
    let denom = n * sxx - sx * sx;
    if denom.abs() < 1e-300 {
        return None;
    }
    Some((n * sxy - sx * sy) / denom)
}

/// The derivative error `|Σ a_i x(t₀ + s_i τ)/τ − ẋ(t₀)|`, `s_i = 1 − i`, of a
/// formula on a function with known derivative.
pub fn derivative_error(
    formula: &Formula,
    x: impl Fn(f64) -> f64,
    xdot: impl Fn(f64) -> f64,
    t0: f64,
    tau: f64,
) -> f64 {
    let sum: f64 = (0..formula.instants())
        .map(|i| formula.coefficient_f64(i) * x(t0 + (1.0 - i as f64) * tau))
        .sum();
    (sum / tau - xdot(t0)).abs()
}

/// The test problem of docs/formulas.md, `f(x, t) = (x − x*(t)) + 0.1 (x − x*(t))³`
/// elementwise, with the known solution
/// `x*(t) = (sin t, 2 cos(t/2), 0.5 sin(0.7t) + 0.2 cos t)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CubicProblem {
    /// Whether [`crate::Problem::time_derivative`] provides `f_t`.
    pub known_derivative: bool,
}

impl CubicProblem {
    /// The known solution `x*(t)`.
    pub fn solution(t: f64) -> [f64; 3] {
        [
            libm::sin(t),
            2.0 * libm::cos(0.5 * t),
            0.5 * libm::sin(0.7 * t) + 0.2 * libm::cos(t),
        ]
    }

    /// `ẋ*(t)`.
    pub fn solution_rate(t: f64) -> [f64; 3] {
        [
            libm::cos(t),
            -libm::sin(0.5 * t),
            0.35 * libm::cos(0.7 * t) - 0.2 * libm::sin(t),
        ]
    }
}

#[cfg(feature = "alloc")]
impl crate::Problem for CubicProblem {
    fn dims(&self) -> (usize, usize) {
        (3, 3)
    }

    fn evaluate(&mut self, x: &[f64], t: f64, f: &mut [f64], jac: &mut crate::JacobianMut<'_>) {
        let s = Self::solution(t);
        jac.fill(0.0);
        for i in 0..3 {
            let e = x[i] - s[i];
            f[i] = e + 0.1 * e * e * e;
            jac[(i, i)] = 1.0 + 0.3 * e * e;
        }
    }

    fn time_derivative(&mut self, x: &[f64], t: f64, ft: &mut [f64]) -> bool {
        if !self.known_derivative {
            return false;
        }
        let (s, sd) = (Self::solution(t), Self::solution_rate(t));
        for i in 0..3 {
            let e = x[i] - s[i];
            ft[i] = -sd[i] * (1.0 + 0.3 * e * e);
        }
        true
    }
}

/// Runs the ZD solver on [`CubicProblem`] for `duration` seconds from
/// `x*(0) + 0.1` and returns the maximal steady-state error
/// `max_{k ≥ K/2} ‖x_{k+1} − x*(t_{k+1})‖₂`.
///
/// # Errors
/// As [`crate::ZdSolver::new`] and [`crate::ZdSolver::step`].
#[cfg(feature = "alloc")]
pub fn cubic_steady_state_error(
    formula: Formula,
    config: crate::SolverConfig,
    duration: f64,
) -> crate::Result<f64> {
    let mut problem = CubicProblem {
        known_derivative: config.derivative == crate::Derivative::Known,
    };
    let mut solver = crate::ZdSolver::new(formula, &problem, config)?;
    let steps = libm::round(duration / config.tau) as usize;
    let mut x = CubicProblem::solution(0.0).map(|v| v + 0.1);
    let mut next = [0.0; 3];
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        solver.step(&mut problem, &x, k as f64 * config.tau, &mut next)?;
        x = next;
        if k >= steps / 2 {
            let s = CubicProblem::solution((k + 1) as f64 * config.tau);
            let e2: f64 = (0..3).map(|i| (x[i] - s[i]) * (x[i] - s[i])).sum();
            worst = worst.max(libm::sqrt(e2));
        }
    }
    Ok(worst)
}

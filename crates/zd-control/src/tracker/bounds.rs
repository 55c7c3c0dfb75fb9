//! Bounds as constraints (docs/redundancy.md): under
//! [`zd_core::MotionPolicy::Qp`] each step keeps the task first and the
//! inputs' position, velocity, acceleration and jerk bounds as hard bounds
//! on the command by one small quadratic program on the rate term
//! `y = τẋ_k`:
//!
//! ```text
//! minimise ½‖y − y_ref‖²   subject to   J y = J y_ref,   lo ≤ y ≤ hi
//! ```
//!
//! where `y_ref` is the unconstrained law's step (its secondary objectives
//! included) and the box comes from [`zd_core::Law::rate_box`]. A step whose
//! `y_ref` is inside the box takes no QP, so it is the unconstrained law's
//! to the bit. When no command within the bounds meets the task, the task
//! is relaxed — `½‖y − y_ref‖² + ½ρ‖J y − J y_ref‖²`, `ρ = 10⁸` — to the
//! closest feasible command, and the step says which bound broke it.

use zd_core::qp::{DenseQp, QpProblem};
use zd_core::{BoundKind, CoreError, RateBound};

use crate::error::Result;

/// The weight of the task's miss when no command within the bounds meets
/// it, as `√ρ`.
const RELAXED_WEIGHT_SQRT: f64 = 1e4;

/// A bound that kept a step from meeting its task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BrokenBound {
    /// The input.
    pub input: usize,
    /// The limit.
    pub kind: BoundKind,
    /// Its upper side (else its lower).
    pub upper: bool,
}

/// What the bounds did to a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Bounded {
    /// A bound was active: the QP changed the step.
    pub active: bool,
    /// The task could not be met within the bounds: this bound held it.
    pub broken: Option<BrokenBound>,
}

/// The per-step QP's workspace for `n` inputs and `m` task rows.
#[derive(Clone, Debug)]
pub(crate) struct BoundSolver {
    n: usize,
    m: usize,
    margin: f64,
    pub boxes: Vec<RateBound>,
    qp: DenseQp,
    relaxed: DenseQp,
    /// `±e_i` rows (2n × n), and the same padded for the relaxed variables.
    ineq: Vec<f64>,
    ineq_relaxed: Vec<f64>,
    ineq_rhs: Vec<f64>,
    eq_relaxed: Vec<f64>,
    eq_rhs: Vec<f64>,
    v0: Vec<f64>,
    v0_relaxed: Vec<f64>,
    out: Vec<f64>,
    out_relaxed: Vec<f64>,
    lambda: Vec<f64>,
    mu: Vec<f64>,
}

impl BoundSolver {
    /// For `n` inputs, `m` task rows, targets kept `margin` inside the
    /// position limits.
    pub fn new(n: usize, m: usize, margin: f64) -> Self {
        let r = n + m;
        let mut ineq = vec![0.0; 2 * n * n];
        let mut ineq_relaxed = vec![0.0; 2 * n * r];
        for i in 0..n {
            ineq[2 * i * n + i] = 1.0;
            ineq[(2 * i + 1) * n + i] = -1.0;
            ineq_relaxed[2 * i * r + i] = 1.0;
            ineq_relaxed[(2 * i + 1) * r + i] = -1.0;
        }
        Self {
            n,
            m,
            margin,
            boxes: vec![RateBound::FREE; n],
            qp: DenseQp::new(n, m, 2 * n),
            relaxed: DenseQp::new(r, m, 2 * n),
            ineq,
            ineq_relaxed,
            ineq_rhs: vec![0.0; 2 * n],
            eq_relaxed: vec![0.0; m * r],
            eq_rhs: vec![0.0; m],
            v0: vec![0.0; n],
            v0_relaxed: vec![0.0; r],
            out: vec![0.0; n],
            out_relaxed: vec![0.0; r],
            lambda: vec![0.0; m],
            mu: vec![0.0; 2 * n],
        }
    }

    /// How far inside its position limits each target stays.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// Forgets the warm starts.
    pub fn reset(&mut self) {
        self.qp.reset();
        self.relaxed.reset();
    }

    /// Keeps `y` (the unconstrained step `y_ref` on entry) within
    /// [`BoundSolver::boxes`], meeting the task `J y = J y_ref` of the
    /// `m × n` rows `task` (`None`: a plant whose task takes every input,
    /// so any bound breaks it and `y` is clamped).
    pub fn apply(&mut self, task: Option<&[f64]>, y: &mut [f64]) -> Result<Bounded> {
        if y.iter().zip(&self.boxes).all(|(v, b)| b.contains(*v)) {
            // Within rounding of every box: onto it exactly.
            self.snap(y);
            return Ok(Bounded::default());
        }
        for (i, b) in self.boxes.iter().enumerate() {
            self.ineq_rhs[2 * i] = b.lo;
            self.ineq_rhs[2 * i + 1] = -b.hi;
        }
        let Some(jac) = task else {
            return Ok(self.clamp(y));
        };
        let n = self.n;
        self.v0.copy_from_slice(y);
        for (r, e) in self.eq_rhs.iter_mut().enumerate() {
            *e = dot(&jac[r * n..(r + 1) * n], y);
        }
        let problem = QpProblem {
            v0: &self.v0,
            eq: jac,
            eq_rhs: &self.eq_rhs,
            ineq: &self.ineq,
            ineq_rhs: &self.ineq_rhs,
        };
        match self.qp.solve(&problem, &mut self.out) {
            Ok(_) => {
                y.copy_from_slice(&self.out);
                self.snap(y);
                Ok(Bounded {
                    active: true,
                    broken: None,
                })
            }
            Err(CoreError::QpInfeasible { .. } | CoreError::Singular) => self.relax(jac, y),
            Err(e) => Err(e.into()),
        }
    }

    /// The closest feasible step when no step within the bounds meets the
    /// task, and the bound that held it most.
    fn relax(&mut self, jac: &[f64], y: &mut [f64]) -> Result<Bounded> {
        let (n, m, r) = (self.n, self.m, self.n + self.m);
        for row in 0..m {
            let dst = &mut self.eq_relaxed[row * r..(row + 1) * r];
            dst[..n].copy_from_slice(&jac[row * n..(row + 1) * n]);
            dst[n..].iter_mut().for_each(|v| *v = 0.0);
            dst[n + row] = -1.0 / RELAXED_WEIGHT_SQRT;
        }
        self.v0_relaxed[..n].copy_from_slice(y);
        self.v0_relaxed[n..].iter_mut().for_each(|v| *v = 0.0);
        let problem = QpProblem {
            v0: &self.v0_relaxed,
            eq: &self.eq_relaxed,
            eq_rhs: &self.eq_rhs,
            ineq: &self.ineq_relaxed,
            ineq_rhs: &self.ineq_rhs,
        };
        if self.relaxed.solve(&problem, &mut self.out_relaxed).is_err() {
            return Ok(self.clamp(y));
        }
        y.copy_from_slice(&self.out_relaxed[..n]);
        self.snap(y);
        let miss = (0..m)
            .map(|row| (dot(&jac[row * n..(row + 1) * n], y) - self.eq_rhs[row]).abs())
            .fold(0.0, f64::max);
        let scale = self.eq_rhs.iter().fold(0.0f64, |a, e| a.max(e.abs()));
        if miss <= 1e-9 * (1e-3 + scale) {
            // The task was met after all (a rank-deficient task row set).
            return Ok(Bounded {
                active: true,
                broken: None,
            });
        }
        self.relaxed
            .multipliers(&problem, &mut self.lambda, &mut self.mu);
        let (j, _) =
            self.mu.iter().enumerate().fold(
                (0, 0.0),
                |best, (j, &u)| if u > best.1 { (j, u) } else { best },
            );
        Ok(Bounded {
            active: true,
            broken: Some(self.broken(j / 2, j % 2 == 1)),
        })
    }

    /// The QP's solution exactly into its boxes: the solver meets an
    /// inequality within its tolerance (1e-9 rad seen on a joint), the
    /// joints' limits are met to the bit (a solution inside is unchanged).
    fn snap(&self, y: &mut [f64]) {
        for (v, b) in y.iter_mut().zip(&self.boxes) {
            if *v < b.lo || *v > b.hi {
                *v = v.clamp(b.lo, b.hi);
            }
        }
    }

    /// Each input into its box; the first clamped one named.
    fn clamp(&self, y: &mut [f64]) -> Bounded {
        let mut broken = None;
        for (i, (v, b)) in y.iter_mut().zip(&self.boxes).enumerate() {
            if !b.contains(*v) {
                let upper = *v > b.hi;
                *v = v.clamp(b.lo, b.hi);
                broken.get_or_insert(self.broken(i, upper));
            }
        }
        Bounded {
            active: broken.is_some(),
            broken,
        }
    }

    fn broken(&self, input: usize, upper: bool) -> BrokenBound {
        let b = &self.boxes[input];
        BrokenBound {
            input,
            kind: if upper { b.hi_kind } else { b.lo_kind },
            upper,
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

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
//! is relaxed — `½‖y − y_ref‖² + ½ρ‖J y − J y_ref‖²`, `ρ = 10⁸` (`10⁴` with a plant's rows, where
//! `10⁸` leaves the problem too close to dependent to solve) — to the
//! closest feasible command, and the step says which bound broke it.
//!
//! A plant may add rows of its own, `a·(x_{k+1} − x_k) ≥ b` on the step's
//! targets ([`ConstraintRows`]: the collision pairs' velocity dampers,
//! docs/collision.md); they join the box as `G y ≥ g` rows of the same QP,
//! and a step that meets them all at `y_ref` takes no QP either.

use zd_core::qp::{DenseQp, QpProblem};
use zd_core::{BoundKind, CoreError, RateBound};

use crate::error::Result;

/// The weight of the task's miss when no command within the bounds meets
/// it, as `√ρ`.
const RELAXED_WEIGHT_SQRT: f64 = 1e4;

/// The same with a plant's rows: every input's bound and the rows active
/// leave the task's rows only the slack's `1/√ρ`, a Gram matrix of
/// condition ρ, which at `10⁸` is at the solver's dependence threshold
/// (docs/collision.md, "An active set near dependence").
const RELAXED_WEIGHT_SQRT_WITH_ROWS: f64 = 1e2;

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
    /// The task could not be met within a plant's row: this row's tag.
    pub row: Option<usize>,
    /// The task was met with a plant's row active: the tag of the row
    /// with the largest multiplier.
    pub touching: Option<usize>,
}

/// Rows `a·(x_{k+1} − x_k) ≥ b` on the change of the step's targets that a
/// plant adds to the step's QP ([`crate::Plant::constraint_rows`]), each
/// with a tag the plant names it by (a collision pair's index) and the
/// value whose change `a·Δx` bounds (a contact point's distance): the
/// plant checks that prediction at the step's command
/// ([`crate::Plant::constraint_recheck`]), and a step the rows halt names
/// the nearest. Sized once; filling it does not allocate.
#[derive(Clone, Debug)]
pub struct ConstraintRows {
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    tags: Vec<usize>,
    levels: Vec<f64>,
    len: usize,
}

impl ConstraintRows {
    /// Room for `capacity` rows over `n` inputs.
    pub fn new(n: usize, capacity: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * capacity],
            b: vec![0.0; capacity],
            tags: vec![0; capacity],
            levels: vec![0.0; capacity],
            len: 0,
        }
    }

    /// No rows.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Adds the row `a·Δx ≥ b` tagged `tag`, on a value measured as
    /// `level` at the step's start; `false` (and nothing added) when the
    /// rows are full or `a` has the wrong length.
    pub fn push(&mut self, a: &[f64], b: f64, tag: usize, level: f64) -> bool {
        if self.len == self.b.len() || a.len() != self.n {
            return false;
        }
        let k = self.len;
        self.a[k * self.n..(k + 1) * self.n].copy_from_slice(a);
        self.b[k] = b;
        self.tags[k] = tag;
        self.levels[k] = level;
        self.len += 1;
        true
    }

    /// Row `k`'s measured value at the step's start (its `level`).
    pub fn level(&self, k: usize) -> f64 {
        self.levels[k]
    }

    /// Row `k`'s bound raised by `by` (≥ 0; a smaller one is ignored).
    pub fn raise(&mut self, k: usize, by: f64) {
        if by > 0.0 {
            self.b[k] += by;
        }
    }

    /// Row `k`'s `a·Δx − b` at the change `dx` (< 0: the row is broken).
    pub fn slack(&self, k: usize, dx: &[f64]) -> f64 {
        let (a, b, _) = self.row(k);
        dot(a, dx) - b
    }

    /// How many rows there are.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// How many rows fit.
    pub fn capacity(&self) -> usize {
        self.b.len()
    }

    /// Row `k`: its coefficients, its bound and its tag.
    pub fn row(&self, k: usize) -> (&[f64], f64, usize) {
        (
            &self.a[k * self.n..(k + 1) * self.n],
            self.b[k],
            self.tags[k],
        )
    }
}

/// The per-step QP's workspace for `n` inputs and `m` task rows.
#[derive(Clone, Debug)]
pub(crate) struct BoundSolver {
    n: usize,
    m: usize,
    margin: f64,
    /// Whether the inputs' limits are boxes of this QP (else the boxes are
    /// free and only the plant's rows bound the step).
    pub boxes_on: bool,
    pub boxes: Vec<RateBound>,
    /// The plant's rows, filled before each [`BoundSolver::apply`].
    pub rows: ConstraintRows,
    /// The rows in force this step (after the `2n` box rows).
    extra: usize,
    /// Each input's largest step (its velocity limit times τ; ∞ where it
    /// has none), the box a step with a plant's rows stays in (set when
    /// the plant's rows are sized, so that no step allocates).
    pub caps: Vec<f64>,
    /// The unconstrained step `y_ref`, kept for a second solve.
    y_ref: Vec<f64>,
    /// The step's targets `offset + w·y` ([`BoundSolver::command`]).
    pub next: Vec<f64>,
    /// The rate term that holds every target where it is (`x_k`): the
    /// step when the plant's rows cannot be met at all.
    halt: Vec<f64>,
    qp: DenseQp,
    relaxed: DenseQp,
    /// `±e_i` rows (2n × n) and room for the plant's rows after them, and
    /// the same padded for the relaxed variables.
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
    /// position limits (`boxes_on`; else the boxes are free), and room for
    /// `capacity` rows of the plant's.
    pub fn new(n: usize, m: usize, margin: f64, capacity: usize, boxes_on: bool) -> Self {
        let (r, p) = (n + m, 2 * n + capacity);
        let mut ineq = vec![0.0; p * n];
        let mut ineq_relaxed = vec![0.0; p * r];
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
            boxes_on,
            boxes: vec![RateBound::FREE; n],
            rows: ConstraintRows::new(n, capacity),
            extra: 0,
            caps: Vec::new(),
            y_ref: vec![0.0; n],
            next: vec![0.0; n],
            halt: vec![0.0; n],
            qp: DenseQp::new(n, m, p),
            relaxed: DenseQp::new(r, m, p),
            ineq,
            ineq_relaxed,
            ineq_rhs: vec![0.0; p],
            eq_relaxed: vec![0.0; m * r],
            eq_rhs: vec![0.0; m],
            v0: vec![0.0; n],
            v0_relaxed: vec![0.0; r],
            out: vec![0.0; n],
            out_relaxed: vec![0.0; r],
            lambda: vec![0.0; m],
            mu: vec![0.0; p],
        }
    }

    /// The plant's rows as rows of `y`, the targets being `offset + w·y`
    /// from `x_k`: `(w a)·y ≥ b − a·(offset − x_k)`; whether `y` meets them.
    pub fn place_rows(&mut self, (offset, w): (&[f64], f64), x_k: &[f64], y: &[f64]) -> bool {
        let (n, r) = (self.n, self.n + self.m);
        self.extra = self.rows.len();
        for ((h, o), x) in self.halt.iter_mut().zip(offset).zip(x_k) {
            *h = (x - o) / w;
        }
        let mut met = true;
        for k in 0..self.extra {
            let (a, b, _) = self.rows.row(k);
            let row = 2 * n + k;
            let shift: f64 = a
                .iter()
                .zip(offset.iter().zip(x_k))
                .map(|(a, (o, x))| a * (o - x))
                .sum();
            let dst = &mut self.ineq[row * n..(row + 1) * n];
            let relaxed = &mut self.ineq_relaxed[row * r..(row + 1) * r];
            for (i, v) in a.iter().enumerate() {
                dst[i] = w * v;
                relaxed[i] = w * v;
            }
            self.ineq_rhs[row] = b - shift;
            met &= dot(dst, y) >= self.ineq_rhs[row];
        }
        met
    }

    /// Each box met with the step's trust region: the targets `offset + w·y`
    /// within [`BoundSolver::caps`] of `x_k` (a plant's rows are first
    /// order, so a step with them stays small; a velocity bound).
    pub fn trust_region(&mut self, (offset, w): (&[f64], f64), x_k: &[f64]) {
        let kinds = (zd_core::BoundKind::Velocity, zd_core::BoundKind::Velocity);
        for (i, b) in self.boxes.iter_mut().enumerate() {
            let c = self.caps[i];
            let (lo, hi) = ((x_k[i] - c - offset[i]) / w, (x_k[i] + c - offset[i]) / w);
            let (lo, hi) = if w > 0.0 { (lo, hi) } else { (hi, lo) };
            b.meet(lo, hi, kinds);
        }
    }

    /// Keeps `y` as the unconstrained step for [`BoundSolver::restore_reference`].
    pub fn keep_reference(&mut self, y: &[f64]) {
        self.y_ref.copy_from_slice(y);
    }

    /// `y` set back to the kept unconstrained step.
    pub fn restore_reference(&self, y: &mut [f64]) {
        y.copy_from_slice(&self.y_ref);
    }

    /// The targets `offset + w·y` of the rate term `y`, into `next`.
    pub fn command(&mut self, (offset, w): (&[f64], f64), y: &[f64]) {
        for ((t, o), v) in self.next.iter_mut().zip(offset).zip(y) {
            *t = o + w * v;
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
    pub fn apply(
        &mut self,
        task: Option<&[f64]>,
        y: &mut [f64],
        rows_met: bool,
    ) -> Result<Bounded> {
        if rows_met && y.iter().zip(&self.boxes).all(|(v, b)| b.contains(*v)) {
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
        let (n, p) = (self.n, 2 * self.n + self.extra);
        self.v0.copy_from_slice(y);
        for (r, e) in self.eq_rhs.iter_mut().enumerate() {
            *e = dot(&jac[r * n..(r + 1) * n], y);
        }
        let problem = QpProblem {
            v0: &self.v0,
            eq: jac,
            eq_rhs: &self.eq_rhs,
            ineq: &self.ineq[..p * n],
            ineq_rhs: &self.ineq_rhs[..p],
        };
        match self.qp.solve(&problem, &mut self.out) {
            Ok(_) => {
                y.copy_from_slice(&self.out);
                self.snap(y);
                let mu = &mut self.mu[..p];
                self.qp.multipliers(&problem, &mut self.lambda, mu);
                Ok(Bounded {
                    active: true,
                    touching: self.strongest_row(),
                    ..Bounded::default()
                })
            }
            Err(CoreError::QpInfeasible { .. } | CoreError::Singular) => self.relax(jac, y),
            Err(e) => Err(e.into()),
        }
    }

    /// The closest feasible step when no step within the bounds meets the
    /// task, and the bound that held it most.
    fn relax(&mut self, jac: &[f64], y: &mut [f64]) -> Result<Bounded> {
        let (n, m) = (self.n, self.m);
        let p = 2 * n + self.extra;
        self.v0_relaxed[..n].copy_from_slice(y);
        self.v0_relaxed[n..].iter_mut().for_each(|v| *v = 0.0);
        if !self.solve_relaxed(jac) {
            return Ok(self.nearest_or_halt(y));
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
                touching: self.strongest_row(),
                ..Bounded::default()
            });
        }
        let (j, _) =
            self.mu[..p].iter().enumerate().fold(
                (0, 0.0),
                |best, (j, &u)| if u > best.1 { (j, u) } else { best },
            );
        if j >= 2 * n {
            return Ok(Bounded {
                active: true,
                row: Some(self.rows.row(j - 2 * n).2),
                ..Bounded::default()
            });
        }
        Ok(Bounded {
            active: true,
            broken: Some(self.broken(j / 2, j % 2 == 1)),
            ..Bounded::default()
        })
    }

    /// The relaxed problem solved into `out_relaxed`, its multipliers in
    /// `mu`; whether the solver answered. Without a plant's rows the
    /// fallback is then the clamp, the nearest step within the boxes, which
    /// keeps more of the task than a weaker weight would (pybullet's Panda
    /// under Franka's jerk limits, ZD-III: 2.7e-2 m against 8.0e-2 m over
    /// 4 s); with rows the weight is [`RELAXED_WEIGHT_SQRT_WITH_ROWS`].
    fn solve_relaxed(&mut self, jac: &[f64]) -> bool {
        let (n, m, r) = (self.n, self.m, self.n + self.m);
        let p = 2 * n + self.extra;
        let weight = if self.extra == 0 {
            RELAXED_WEIGHT_SQRT
        } else {
            RELAXED_WEIGHT_SQRT_WITH_ROWS
        };
        for row in 0..m {
            let dst = &mut self.eq_relaxed[row * r..(row + 1) * r];
            dst[..n].copy_from_slice(&jac[row * n..(row + 1) * n]);
            dst[n..].iter_mut().for_each(|v| *v = 0.0);
            dst[n + row] = -1.0 / weight;
        }
        let problem = QpProblem {
            v0: &self.v0_relaxed,
            eq: &self.eq_relaxed,
            eq_rhs: &self.eq_rhs,
            ineq: &self.ineq_relaxed[..p * r],
            ineq_rhs: &self.ineq_rhs[..p],
        };
        let solved = self.relaxed.solve(&problem, &mut self.out_relaxed).is_ok();
        if solved {
            let mu = &mut self.mu[..p];
            self.relaxed.multipliers(&problem, &mut self.lambda, mu);
        }
        solved
    }

    /// The tag of the plant's row with the largest multiplier of the last
    /// solve (in `mu`), if any is active.
    fn strongest_row(&self) -> Option<usize> {
        let p = 2 * self.n + self.extra;
        let (j, u) = self.mu[2 * self.n..p]
            .iter()
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (j, &u)| if u > best.1 { (j, u) } else { best },
            );
        (u > 0.0).then(|| self.rows.row(j).2)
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

    /// When the task-weighted relaxation fails (its slack rows are nearly
    /// dependent for a task that takes every input): with the plant's rows,
    /// the step within every bound and row nearest `y_ref` in the inputs,
    /// else every target held where it is (rows that contradict each other
    /// or the boxes), the first row named; without rows, the clamp.
    fn nearest_or_halt(&mut self, y: &mut [f64]) -> Bounded {
        if self.extra == 0 {
            return self.clamp(y);
        }
        let (n, p) = (self.n, 2 * self.n + self.extra);
        let problem = QpProblem {
            v0: &self.v0,
            eq: &[],
            eq_rhs: &[],
            ineq: &self.ineq[..p * n],
            ineq_rhs: &self.ineq_rhs[..p],
        };
        let row = Some(self.rows.row(self.nearest_row()).2);
        if self.qp.solve(&problem, &mut self.out).is_ok() {
            y.copy_from_slice(&self.out);
            self.snap(y);
            return Bounded {
                active: true,
                row,
                ..Bounded::default()
            };
        }
        y.copy_from_slice(&self.halt);
        self.snap(y);
        Bounded {
            active: true,
            row,
            ..Bounded::default()
        }
    }

    /// The plant's row with the smallest measured level (the nearest
    /// contact point), which names a step its rows halted.
    fn nearest_row(&self) -> usize {
        (0..self.extra).fold(0, |best, k| {
            if self.rows.level(k) < self.rows.level(best) {
                k
            } else {
                best
            }
        })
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
            ..Bounded::default()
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

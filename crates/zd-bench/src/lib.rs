#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

/// `count` joint configurations of length `n` in `[-1, 1)`, from a fixed
/// seed (a 64-bit linear congruential generator), so every run benchmarks
/// the same inputs.
pub fn seeded_configurations(n: usize, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..count)
        .map(|_| (0..n).map(|_| next()).collect())
        .collect()
}

/// A random problem of a tracking step's shape for `zd_core::qp`
/// (`min ½‖v − v₀‖²` subject to `E v = e` and a box): `E` random, a point
/// inside the box defines `e`, and `v₀` lies outside the box on some
/// entries. The QP peer test and the QP benchmark share it.
#[derive(Clone, Debug)]
pub struct QpCase {
    /// Variables.
    pub n: usize,
    /// The unconstrained minimiser.
    pub v0: Vec<f64>,
    /// `E`, row-major.
    pub eq: Vec<f64>,
    /// `e`.
    pub eq_rhs: Vec<f64>,
    /// The box as `±e_i` rows, row-major.
    pub ineq: Vec<f64>,
    /// Their right-hand sides.
    pub ineq_rhs: Vec<f64>,
}

impl QpCase {
    /// One case of `n` variables and `m` equalities from `rng`.
    pub fn new(rng: &mut zd_core::SplitMix, n: usize, m: usize) -> Self {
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

    /// The problem, borrowed.
    pub fn problem(&self) -> zd_core::qp::QpProblem<'_> {
        zd_core::qp::QpProblem {
            v0: &self.v0,
            eq: &self.eq,
            eq_rhs: &self.eq_rhs,
            ineq: &self.ineq,
            ineq_rhs: &self.ineq_rhs,
        }
    }
}

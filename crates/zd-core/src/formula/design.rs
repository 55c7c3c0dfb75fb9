//! Designing new one-step-ahead formulas, beyond the paper's catalogue.
//!
//! All `N`-instant formulas of derivative precision at least `p` satisfy the
//! `p + 1` linear moment conditions `M_0 = 0`, `M_1 = 1`, `M_2 = … = M_p = 0`.
//! With the first `p + 1` coefficients solved from them (a Vandermonde
//! system, exactly, in rationals), the last `d = N − p − 1` coefficients are
//! free: the family is `a = a* + Σ_k t_k e_k` with an exact rational basis.
//! [`design`] searches the free parameters for 0-stable members that
//! maximise an objective, rounds the winner to small-denominator fractions
//! and re-checks it exactly.

use alloc::vec;
use alloc::vec::Vec;

use num_traits::{One, Zero};

use super::analysis::CharPoly;
use super::noise::noise_gain_of;
use super::HistorySource;
use super::{Formula, MAX_INSTANTS};
use crate::rational::{self, Rational};
use crate::{CoreError, Result};

/// What the search maximises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// The width `h_max` of the stable gain range `(0, h_max)`.
    GainRange,
    /// `1 − ρ_min`, with `ρ_min` the smallest spectral radius reachable for some `h`.
    Radius,
    /// The smallest noise gain ([`Formula::noise_gain`]) at the request's
    /// `h` and history source, among members stable at that `h`.
    NoiseGain,
}

impl Objective {
    /// `gain-range`, `radius` or `noise-gain`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "gain-range" => Some(Objective::GainRange),
            "radius" => Some(Objective::Radius),
            "noise-gain" => Some(Objective::NoiseGain),
            _ => None,
        }
    }

    /// The name [`Objective::parse`] accepts.
    pub fn name(self) -> &'static str {
        match self {
            Objective::GainRange => "gain-range",
            Objective::Radius => "radius",
            Objective::NoiseGain => "noise-gain",
        }
    }

    /// Whether a smaller value is better (the noise gain); the search
    /// maximises the score `1/(1 + g)` then.
    pub fn minimizes(self) -> bool {
        self == Objective::NoiseGain
    }

    /// The score the search maximises for an objective value.
    fn score_of(self, value: f64) -> f64 {
        if self.minimizes() {
            1.0 / (1.0 + value)
        } else {
            value
        }
    }

    /// The objective value of a score.
    fn value_of(self, score: f64) -> f64 {
        if self.minimizes() {
            1.0 / score - 1.0
        } else {
            score
        }
    }
}

/// The affine family of all `N`-instant formulas of precision at least `p`.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    /// `N`.
    pub instants: usize,
    /// `p`.
    pub order: usize,
    /// `a*`: the member with every free coefficient zero.
    pub particular: Vec<Rational>,
    /// `e_k`: the member direction of free coefficient `a_{p+1+k}`.
    pub basis: Vec<Vec<Rational>>,
}

impl Family {
    /// The family of `instants`-instant formulas of precision at least `order`.
    ///
    /// # Errors
    /// [`CoreError::DesignInfeasible`] unless `1 ≤ order < instants ≤ MAX_INSTANTS`;
    /// [`CoreError::Overflow`].
    pub fn new(instants: usize, order: usize) -> Result<Self> {
        if !(2..=MAX_INSTANTS).contains(&instants) {
            return Err(CoreError::DesignInfeasible {
                reason: "the number of instants must be between 2 and 12",
            });
        }
        if order == 0 || order >= instants {
            return Err(CoreError::DesignInfeasible {
                reason: "precision p needs at least p + 1 instants (and p >= 1)",
            });
        }
        let k = order + 1; // equations and solved coefficients
                           // V[j][i] = s_i^j / j!, s_i = 1 − i; rows j = 0..=p over all N columns.
        let mut v = vec![vec![Rational::zero(); instants]; k];
        for (j, row) in v.iter_mut().enumerate() {
            for (i, cell) in row.iter_mut().enumerate() {
                *cell = rational::power_over_factorial(1 - i as i128, j)?;
            }
        }
        let mut rhs = vec![Rational::zero(); k];
        rhs[1] = Rational::one();
        let particular_head = solve(&v, k, &rhs)?;
        let mut particular = vec![Rational::zero(); instants];
        particular[..k].copy_from_slice(&particular_head);
        let mut basis = Vec::new();
        for free in k..instants {
            // V_A a_A = −V[:, free].
            let col: Vec<Rational> = v.iter().map(|row| -row[free]).collect();
            let head = solve(&v, k, &col)?;
            let mut e = vec![Rational::zero(); instants];
            e[..k].copy_from_slice(&head);
            e[free] = Rational::one();
            basis.push(e);
        }
        Ok(Self {
            instants,
            order,
            particular,
            basis,
        })
    }

    /// Number of free parameters `d = N − p − 1`.
    pub fn dimension(&self) -> usize {
        self.basis.len()
    }

    /// The member at exact parameters `t`.
    ///
    /// # Errors
    /// [`crate::InputError::DimensionMismatch`], [`CoreError::Overflow`], or the
    /// formula's own validation (e.g. `a_0 = 0` at this member).
    pub fn member(&self, t: &[Rational]) -> Result<Formula> {
        if t.len() != self.dimension() {
            return Err(CoreError::Input(crate::InputError::DimensionMismatch {
                what: "family parameters",
                expected: self.dimension(),
                found: t.len(),
            }));
        }
        let mut a = self.particular.clone();
        for (tk, e) in t.iter().zip(&self.basis) {
            for (ai, ei) in a.iter_mut().zip(e) {
                *ai = rational::add(*ai, rational::mul(*tk, *ei)?)?;
            }
        }
        Formula::new(&a)
    }

    /// The member's coefficients at float parameters `t`.
    pub fn member_f64(&self, t: &[f64]) -> [f64; MAX_INSTANTS] {
        let mut a = [0.0; MAX_INSTANTS];
        for (i, ai) in a.iter_mut().enumerate().take(self.instants) {
            *ai = rational::to_f64(self.particular[i])
                + t.iter()
                    .zip(&self.basis)
                    .map(|(tk, e)| tk * rational::to_f64(e[i]))
                    .sum::<f64>();
        }
        a
    }

    /// Float evaluation of a member: `(zero_stable, max parasitic modulus,
    /// h_max of the range from 0 or 0, ρ_min or 1)`.
    ///
    /// # Errors
    /// Root-finding failures.
    pub fn evaluate(&self, t: &[f64], with_radius: bool) -> Result<MemberStats> {
        self.evaluate_for(t, with_radius, None)
    }

    /// [`Family::evaluate`], and with `noise = Some((h, history))` the
    /// member's noise gain there (∞ when the law is not stable at `h`).
    ///
    /// # Errors
    /// Root-finding failures.
    pub fn evaluate_for(
        &self,
        t: &[f64],
        with_radius: bool,
        noise: Option<(f64, HistorySource)>,
    ) -> Result<MemberStats> {
        let a = self.member_f64(t);
        let cp = CharPoly::new(&a[..self.instants]);
        if a[0] == 0.0 || !a[0].is_finite() {
            return Ok(MemberStats::infeasible());
        }
        let q = cp.deflated();
        let v = cp.verdict(&q[..self.instants - 1])?;
        let range = cp.gain_range_from_zero()?;
        let rho_min = match (with_radius, range) {
            (true, Some(r)) => cp.minimise_radius(r)?.1,
            _ => 1.0,
        };
        let noise_gain = match noise {
            Some((h, history)) if cp.spectral_radius(h)? < 1.0 - 1e-9 => {
                noise_gain_of(&a[..self.instants], h, history).unwrap_or(f64::INFINITY)
            }
            _ => f64::INFINITY,
        };
        Ok(MemberStats {
            zero_stable: v.zero_stable,
            max_parasitic_modulus: v.max_parasitic_modulus,
            h_max: range.map_or(0.0, |r| r.hi),
            rho_min,
            noise_gain,
        })
    }
}

/// Float statistics of one family member.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemberStats {
    /// The root condition holds.
    pub zero_stable: bool,
    /// Largest parasitic root modulus.
    pub max_parasitic_modulus: f64,
    /// Upper end of the stable gain range starting at 0 (0 if none).
    pub h_max: f64,
    /// Smallest reachable spectral radius (1 if not computed or none).
    pub rho_min: f64,
    /// Noise gain at the asked `h` (∞ if not asked for or unstable there).
    pub noise_gain: f64,
}

impl MemberStats {
    fn infeasible() -> Self {
        Self {
            zero_stable: false,
            max_parasitic_modulus: f64::INFINITY,
            h_max: 0.0,
            rho_min: 1.0,
            noise_gain: f64::INFINITY,
        }
    }

    /// The objective for acceptable members; below −10 otherwise, rising
    /// as the parasitic roots come inside the bound (so a local search can
    /// climb into the 0-stable region).
    fn score(&self, objective: Objective, max_parasitic: f64) -> f64 {
        let excess = self.max_parasitic_modulus - max_parasitic;
        if !self.max_parasitic_modulus.is_finite() {
            return -1e6;
        }
        let unusable = if objective == Objective::NoiseGain {
            !self.noise_gain.is_finite()
        } else {
            self.h_max <= 0.0
        };
        if !self.zero_stable || excess > 0.0 || unusable {
            return -10.0 - excess.max(0.0) - if unusable { 1.0 } else { 0.0 };
        }
        objective.score_of(match objective {
            Objective::GainRange => self.h_max,
            Objective::Radius => 1.0 - self.rho_min,
            Objective::NoiseGain => self.noise_gain,
        })
    }
}

/// A design request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignRequest {
    /// `N`.
    pub instants: usize,
    /// `p`.
    pub order: usize,
    /// What to maximise.
    pub objective: Objective,
    /// Seed of the search (the result is deterministic for a given seed).
    pub seed: u64,
    /// Members with a parasitic root of modulus above this are not accepted
    /// (default 0.99: strictly inside the circle, away from weak stability).
    pub max_parasitic: f64,
    /// Random starting samples of the free parameters.
    pub samples: usize,
    /// Largest common denominator tried when rounding the winner.
    pub max_denominator: i128,
    /// The gain at which [`Objective::NoiseGain`] is judged (default 0.1).
    pub h: f64,
    /// The history source [`Objective::NoiseGain`] is judged with.
    pub history: HistorySource,
}

impl DesignRequest {
    /// A request with the default search budget.
    pub fn new(instants: usize, order: usize, objective: Objective, seed: u64) -> Self {
        Self {
            instants,
            order,
            objective,
            seed,
            max_parasitic: 0.99,
            samples: 3000,
            max_denominator: 400,
            h: 0.1,
            history: HistorySource::Measured,
        }
    }
}

/// The outcome of [`design`].
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// The rounded formula, re-checked exactly.
    pub formula: Formula,
    /// Its free parameters (exact).
    pub parameters: Vec<Rational>,
    /// The objective of the rounded formula (from its exact coefficients):
    /// `h_max`, `1 − ρ_min` or the noise gain.
    pub objective_value: f64,
    /// The best objective the float search reached (same units).
    pub search_value: f64,
    /// Objective evaluations made.
    pub evaluations: usize,
}

/// Searches the family for the best 0-stable member, rounds it to
/// small-denominator fractions and re-checks it exactly.
///
/// The search samples each free parameter uniformly in `±3/‖e_k‖∞` (seeded),
/// then refines the six best starts with a shrinking compass search (a
/// penalty below −10 guides it into the 0-stable region). Rounding
/// tries common denominators `1, 2, …, max_denominator` and keeps the first
/// whose exact formula is 0-stable, satisfies the parasitic bound and
/// reaches at least 99.5 % of the searched objective.
///
/// # Errors
/// [`CoreError::DesignInfeasible`] for a precision the instants cannot have,
/// or when no acceptable member is found — never a made-up formula.
pub fn design(req: &DesignRequest) -> Result<Design> {
    let family = Family::new(req.instants, req.order)?;
    if !(req.max_parasitic > 0.0 && req.max_parasitic <= 1.0) {
        return Err(CoreError::Input(crate::InputError::InvalidParameter {
            what: "max_parasitic",
            value: req.max_parasitic,
            reason: "must lie in (0, 1]",
        }));
    }
    let radius = req.objective == Objective::Radius;
    let noise = if req.objective == Objective::NoiseGain {
        if !(req.h.is_finite() && req.h > 0.0) {
            return Err(CoreError::Input(crate::InputError::InvalidParameter {
                what: "h",
                value: req.h,
                reason: "the noise gain is judged at a finite positive gain",
            }));
        }
        Some((req.h, req.history))
    } else {
        None
    };
    let mut evaluations = 0usize;
    let (best, best_t) = {
        let mut score = |t: &[f64]| -> Result<f64> {
            evaluations += 1;
            Ok(family
                .evaluate_for(t, radius, noise)?
                .score(req.objective, req.max_parasitic))
        };
        search(&family, req, &mut score)?
    };
    if best <= -10.0 {
        return Err(CoreError::DesignInfeasible {
            reason: if noise.is_some() {
                "no 0-stable member stable at the asked h was found (within the parasitic-root bound)"
            } else {
                "no 0-stable member with a stable gain range was found (within the parasitic-root bound)"
            },
        });
    }
    round_exactly(&family, req, &best_t, best, evaluations)
}

/// A score of the family's parameters (higher is better).
type Score<'a> = dyn FnMut(&[f64]) -> Result<f64> + 'a;

/// The best parameters found: seeded global sampling, then a compass
/// search from the six best samples.
fn search(family: &Family, req: &DesignRequest, score: &mut Score<'_>) -> Result<(f64, Vec<f64>)> {
    let d = family.dimension();
    let mut best_t = vec![0.0; d];
    let mut best = score(&best_t)?;
    if d == 0 {
        return Ok((best, best_t));
    }
    // Natural scale of each free parameter: its basis direction has
    // entries up to ‖e_k‖∞, so t_k of about 3/‖e_k‖∞ already changes the
    // coefficients by O(1).
    let scale: Vec<f64> = family
        .basis
        .iter()
        .map(|e| {
            3.0 / e
                .iter()
                .fold(0.0f64, |m, r| m.max(rational::to_f64(*r).abs()))
                .max(1.0)
        })
        .collect();
    // Seeded global sampling.
    let mut rng = crate::rng::SplitMix(req.seed ^ 0x5EED_0FF0_4D1A);
    let mut starts: Vec<(f64, Vec<f64>)> = Vec::new();
    for _ in 0..req.samples.max(1) {
        let t: Vec<f64> = scale
            .iter()
            .map(|s| s * (2.0 * rng.next_f64() - 1.0))
            .collect();
        let s = score(&t)?;
        starts.push((s, t));
    }
    starts.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap_or(core::cmp::Ordering::Equal));
    starts.truncate(6);
    for (s0, t0) in starts {
        let (s, t) = compass(score, s0, t0, &scale)?;
        if s > best {
            best = s;
            best_t = t;
        }
    }
    Ok((best, best_t))
}

/// Compass search from `(s, t)`, with a budget of 4000 sweeps.
fn compass(
    score: &mut Score<'_>,
    mut s: f64,
    mut t: Vec<f64>,
    scale: &[f64],
) -> Result<(f64, Vec<f64>)> {
    let mut step = 0.05;
    let mut moves = 0;
    while step > 1e-7 && moves < 4000 {
        let mut improved = false;
        for k in 0..t.len() {
            for dir in [1.0, -1.0] {
                let mut c = t.clone();
                c[k] += dir * step * scale[k];
                let sc = score(&c)?;
                if sc > s {
                    s = sc;
                    t = c;
                    improved = true;
                }
            }
        }
        moves += 1;
        if !improved {
            step *= 0.5;
        }
    }
    Ok((s, t))
}

/// Rounds the searched parameters to a common denominator and re-checks
/// exactly: the first denominator within 0.5 % of the searched objective
/// wins; failing that, the best rounding within 10 %.
fn round_exactly(
    family: &Family,
    req: &DesignRequest,
    best_t: &[f64],
    best: f64,
    evaluations: usize,
) -> Result<Design> {
    let mut fallback: Option<Design> = None;
    for den in 1..=req.max_denominator.max(1) {
        let t: Vec<Rational> = best_t
            .iter()
            .map(|&x| Rational::new(libm::round(x * den as f64) as i128, den))
            .collect();
        let Ok(formula) = family.member(&t) else {
            continue;
        };
        let Ok(a) = formula.analyze() else { continue };
        if !a.zero_stable() || a.max_parasitic_modulus() > req.max_parasitic {
            continue;
        }
        let Some(value) = exact_value(&a, req) else {
            continue;
        };
        let score = req.objective.score_of(value);
        let candidate = Design {
            formula,
            parameters: t,
            objective_value: value,
            search_value: req.objective.value_of(best),
            evaluations,
        };
        if score >= best - 0.005 * best.abs() {
            return Ok(candidate);
        }
        let better = |f: &Design| score > req.objective.score_of(f.objective_value);
        if score >= 0.9 * best && fallback.as_ref().is_none_or(better) {
            fallback = Some(candidate);
        }
    }
    fallback.ok_or(CoreError::DesignInfeasible {
        reason: "the best member found has no small-denominator rounding that keeps its objective",
    })
}

/// The objective of an exactly analysed member, or `None` when it has no
/// stable gain range from 0 (no stable `h` for the noise gain).
fn exact_value(a: &super::Analysis, req: &DesignRequest) -> Option<f64> {
    match req.objective {
        Objective::NoiseGain => a.noise_gain(req.h, req.history).ok(),
        objective => {
            let range = a.gain_range().filter(|r| r.lo == 0.0)?;
            Some(match objective {
                Objective::Radius => 1.0 - a.best_gain().map_or(1.0, |b| b.1),
                _ => range.hi,
            })
        }
    }
}

/// Exact Gaussian elimination on the leading `k × k` block of `v` (rows
/// `0..k`, columns `0..k`), right-hand side `rhs`.
fn solve(v: &[Vec<Rational>], k: usize, rhs: &[Rational]) -> Result<Vec<Rational>> {
    let mut m: Vec<Vec<Rational>> = (0..k)
        .map(|r| {
            let mut row = v[r][..k].to_vec();
            row.push(rhs[r]);
            row
        })
        .collect();
    for col in 0..k {
        let pivot = (col..k)
            .find(|&r| !m[r][col].is_zero())
            .ok_or(CoreError::Singular)?;
        m.swap(col, pivot);
        let p = m[col][col];
        for cell in m[col][col..].iter_mut() {
            *cell = rational::div(*cell, p)?;
        }
        let pivot_row = m[col].clone();
        for (r, row) in m.iter_mut().enumerate() {
            if r != col && !row[col].is_zero() {
                let f = row[col];
                for (cell, &pv) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                    *cell = rational::add(*cell, -rational::mul(f, pv)?)?;
                }
            }
        }
    }
    Ok(m.into_iter().map(|row| row[k]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalogue;

    #[test]
    fn family_contains_the_catalogue() {
        // Unique 2-instant order-1 formula: Euler.
        let f = Family::new(2, 1).unwrap();
        assert_eq!(f.dimension(), 0);
        assert_eq!(
            f.member(&[]).unwrap().coefficients(),
            catalogue("euler").unwrap().coefficients()
        );
        // 5 instants, order 3: one free parameter a_4; the 2018 formula is t = 2/18.
        let f5 = Family::new(5, 3).unwrap();
        assert_eq!(f5.dimension(), 1);
        let m = f5.member(&[Rational::new(1, 9)]).unwrap();
        assert_eq!(
            m.coefficients(),
            catalogue("lzlm-2018").unwrap().coefficients()
        );
        // 4 instants, order 2: Taylor–Zhang is a member (a_3 = −1/2).
        let f4 = Family::new(4, 2).unwrap();
        let tz = f4.member(&[Rational::new(-1, 2)]).unwrap();
        assert_eq!(
            tz.coefficients(),
            catalogue("taylor-zhang").unwrap().coefficients()
        );
        // Every basis member keeps the order.
        for (n, p) in [(5, 3), (6, 3), (7, 4), (8, 4)] {
            let fam = Family::new(n, p).unwrap();
            let t: Vec<Rational> = (0..fam.dimension())
                .map(|k| Rational::new(k as i128 + 1, 7))
                .collect();
            assert!(fam.member(&t).unwrap().order() >= p);
        }
    }

    #[test]
    fn impossible_requests_are_refused() {
        assert!(matches!(
            Family::new(4, 4),
            Err(CoreError::DesignInfeasible { .. })
        ));
        assert!(matches!(
            Family::new(13, 3),
            Err(CoreError::DesignInfeasible { .. })
        ));
        assert!(matches!(
            Family::new(5, 0),
            Err(CoreError::DesignInfeasible { .. })
        ));
        // 3 instants cannot be 0-stable at order 2 (docs/formulas.md: 2–3 instants reach O(τ) only).
        let r = design(&DesignRequest::new(3, 2, Objective::GainRange, 1));
        assert!(
            matches!(r, Err(CoreError::DesignInfeasible { .. })),
            "{r:?}"
        );
    }
}

#[cfg(test)]
mod search_tests {
    use super::*;
    use crate::catalogue;

    /// The 5-instant O(τ³) family, `a = a* + t·(1, −4, 6, −4, 1)`, has
    /// `Q(η) = (1/3 + t)η³ + (5/6 − 3t)η² + (−1/6 + 3t)η − t`. It leaves
    /// 0-stability where `Q(−1) = 2/3 − 8t = 0` (t = 1/12) and where a complex
    /// pair reaches the circle, `q0² − q0 q2 + q1 q3 − q3² = 1/6 − t = 0`
    /// (t = 1/6): the 0-stable interval is exactly (1/12, 1/6).
    #[test]
    fn five_instant_family_is_zero_stable_on_exactly_one_twelfth_to_one_sixth() {
        let fam = Family::new(5, 3).unwrap();
        let basis: Vec<Rational> = fam.basis[0].clone();
        assert_eq!(
            basis,
            [1, -4, 6, -4, 1].map(Rational::from_integer).to_vec()
        );
        let eps = 1e-6;
        for (t, stable) in [
            (1.0 / 12.0 - eps, false),
            (1.0 / 12.0 + eps, true),
            (0.125, true),
            (1.0 / 6.0 - eps, true),
            (1.0 / 6.0 + eps, false),
        ] {
            let s = fam.evaluate(&[t], false).unwrap();
            assert_eq!(
                s.zero_stable, stable,
                "t = {t}: max parasitic {}",
                s.max_parasitic_modulus
            );
        }
        // And the exact member at an interior rational point is 0-stable.
        assert!(fam
            .member(&[Rational::new(1, 8)])
            .unwrap()
            .analyze()
            .unwrap()
            .zero_stable());
        // The search stays inside the interval and finds the widest range, 1/3.
        let d = design(&DesignRequest::new(5, 3, Objective::GainRange, 1)).unwrap();
        let t = rational::to_f64(d.parameters[0]);
        assert!(t > 1.0 / 12.0 && t < 1.0 / 6.0, "{t}");
        assert!(
            (d.objective_value - 1.0 / 3.0).abs() < 1e-9,
            "{}",
            d.objective_value
        );
    }

    #[test]
    fn the_search_is_deterministic_and_reproduces_the_catalogue() {
        for (name, n, p, seed, max_parasitic) in [
            ("zd-wide5", 5, 3, 1, 0.99),
            ("zd-wide6", 6, 3, 2, 0.95),
            ("zd-o4-8", 8, 4, 1, 0.95),
        ] {
            let mut req = DesignRequest::new(n, p, Objective::GainRange, seed);
            req.max_parasitic = max_parasitic;
            let a = design(&req).unwrap();
            let b = design(&req).unwrap();
            assert_eq!(a, b, "{name}: same seed, same result");
            assert_eq!(
                a.formula.coefficients(),
                catalogue(name).unwrap().coefficients(),
                "{name}: provenance"
            );
        }
    }

    #[test]
    fn unstable_only_families_are_refused() {
        // 4 instants, order 3: the unique formula (1/3, 1/2, −1, 1/6) is 0-unstable.
        let e = design(&DesignRequest::new(4, 3, Objective::GainRange, 1)).unwrap_err();
        assert!(matches!(e, CoreError::DesignInfeasible { .. }), "{e}");
        // The radius objective works too.
        let r = design(&DesignRequest::new(5, 3, Objective::Radius, 3)).unwrap();
        let best = r.formula.analyze().unwrap().best_gain().unwrap().1;
        assert!((1.0 - best - r.objective_value).abs() < 1e-12);
        assert!(
            best < 0.9284,
            "better than the 2018 formula's 0.9284: {best}"
        );
    }

    #[test]
    fn noise_gain_design_keeps_the_order_and_beats_the_2018_formula() {
        let zd3 = catalogue("lzlm-2018").unwrap();
        let reference = zd3.noise_gain(0.1, HistorySource::Measured).unwrap();
        let mut req = DesignRequest::new(6, 3, Objective::NoiseGain, 1);
        req.samples = 300;
        let d = design(&req).unwrap();
        assert!(d.formula.order() >= 3);
        // The reported value is the exact formula's own noise gain.
        let own = d.formula.noise_gain(0.1, HistorySource::Measured).unwrap();
        assert_eq!(d.objective_value, own);
        assert!(own < 0.6 * reference, "{own} vs ZD-III's {reference}");
        // Commanded history is judged as asked.
        req.history = HistorySource::Commanded;
        let c = design(&req).unwrap();
        let own = c.formula.noise_gain(0.1, HistorySource::Commanded).unwrap();
        assert_eq!(c.objective_value, own);
        assert!(own < zd3.noise_gain(0.1, HistorySource::Commanded).unwrap());
        // A gain it cannot judge at is refused.
        req.h = -1.0;
        assert!(matches!(
            design(&req),
            Err(CoreError::Input(crate::InputError::InvalidParameter {
                what: "h",
                ..
            }))
        ));
    }
}

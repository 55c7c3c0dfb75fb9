//! Root analysis of a formula: characteristic roots, 0-stability, the stable
//! gain range of its ZD error recursion, and the best gain (docs/formulas.md).

use num_complex::Complex64;
use num_traits::Zero;

use super::{Formula, MAX_INSTANTS};
use crate::poly;
use crate::rational::{self, Rational};
use crate::{CoreError, Result};

/// A root whose modulus is within this distance of 1 counts as lying on the
/// unit circle in the 0-stability verdict.
pub const UNIT_CIRCLE_TOLERANCE: f64 = 1e-8;

/// Ends of stable gain intervals are located to about this absolute precision
/// (bisection in the boundary-locus angle down to rounding level).
pub const GAIN_RANGE_TOLERANCE: f64 = 1e-12;

/// Roots closer than this are taken as one multiple root (a root of
/// multiplicity `m` is only found to about `ε^(1/m)`).
const MULTIPLE_ROOT_DISTANCE: f64 = 1e-5;

/// Number of samples of the boundary locus on `ω ∈ [0, π]`.
const LOCUS_SAMPLES: usize = 4096;

/// Most stable intervals reported.
const MAX_INTERVALS: usize = 16;

/// An open interval `(lo, hi)` of gains `h = λτ` for which the ZD error
/// recursion of a formula is asymptotically stable.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GainInterval {
    /// Lower end (exclusive).
    pub lo: f64,
    /// Upper end (exclusive).
    pub hi: f64,
}

impl GainInterval {
    /// Whether `h` lies strictly inside.
    pub fn contains(&self, h: f64) -> bool {
        h > self.lo && h < self.hi
    }
}

/// The analysis of one formula: its characteristic roots, the root-condition
/// verdict and its stable gain range.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// let a = zd_core::catalogue("lzlm-2018").unwrap().analyze().unwrap();
/// assert!(a.zero_stable());
/// let range = a.gain_range().unwrap();
/// assert_relative_eq!(range.hi, (17f64.sqrt() - 3.0) / 4.0, epsilon = 1e-12);
/// assert_relative_eq!(a.max_parasitic_modulus(), 0.9025, epsilon = 1e-4);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Analysis {
    formula: Formula,
    roots: [Complex64; MAX_INSTANTS],
    n_roots: usize,
    zero_stable: bool,
    max_parasitic_modulus: f64,
    intervals: [GainInterval; MAX_INTERVALS],
    n_intervals: usize,
    best: Option<(f64, f64)>,
}

impl Analysis {
    /// The analysed formula.
    pub fn formula(&self) -> &Formula {
        &self.formula
    }

    /// All roots of the characteristic polynomial `P(η)`: first the
    /// consistency root `η = 1` (exact), then the parasitic roots by
    /// decreasing modulus.
    pub fn roots(&self) -> &[Complex64] {
        &self.roots[..self.n_roots]
    }

    /// The parasitic roots (all roots but `η = 1`).
    pub fn parasitic_roots(&self) -> &[Complex64] {
        &self.roots[1..self.n_roots]
    }

    /// Largest parasitic root modulus (0 for a two-instant formula).
    pub fn max_parasitic_modulus(&self) -> f64 {
        self.max_parasitic_modulus
    }

    /// The root condition: every root in `|η| ≤ 1`, those on the circle simple
    /// (to [`UNIT_CIRCLE_TOLERANCE`]).
    pub fn zero_stable(&self) -> bool {
        self.zero_stable
    }

    /// All open intervals of `h > 0` on which the ZD recursion
    /// `a_0 e_{k+1} + (a_1 + h) e_k + a_2 e_{k-1} + … = 0` is stable.
    pub fn stable_intervals(&self) -> &[GainInterval] {
        &self.intervals[..self.n_intervals]
    }

    /// The stable gain range: the stable interval that starts at 0 if there
    /// is one, else the first stable interval; `None` when no `h > 0` is stable.
    pub fn gain_range(&self) -> Option<GainInterval> {
        let all = self.stable_intervals();
        all.iter()
            .find(|i| i.lo == 0.0)
            .or_else(|| all.first())
            .copied()
    }

    /// The gain in the stable range that minimises the spectral radius, and
    /// that radius: `(h_best, ρ_best)`.
    pub fn best_gain(&self) -> Option<(f64, f64)> {
        self.best
    }

    /// Checks the root condition unless `policy` allows 0-unstable formulas.
    ///
    /// # Errors
    /// [`CoreError::ZeroUnstable`] under [`crate::StabilityPolicy::RequireZeroStable`].
    pub fn check_stability(&self, policy: crate::StabilityPolicy) -> Result<()> {
        if policy == crate::StabilityPolicy::RequireZeroStable && !self.zero_stable {
            return Err(CoreError::ZeroUnstable {
                max_parasitic_modulus: self.max_parasitic_modulus,
            });
        }
        Ok(())
    }

    /// Checks that `h` lies strictly inside a stable interval.
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] for a non-finite or non-positive `h`,
    /// [`CoreError::UnstableGain`] naming the stable range otherwise, or
    /// [`CoreError::NoStableGain`] when there is none.
    pub fn check_gain(&self, h: f64) -> Result<()> {
        if !h.is_finite() || h <= 0.0 {
            return Err(CoreError::Input(crate::InputError::InvalidParameter {
                what: "h",
                value: h,
                reason: "the gain h = λτ must be finite and positive",
            }));
        }
        if self.stable_intervals().iter().any(|i| i.contains(h)) {
            return Ok(());
        }
        let formula = *self.formula.label();
        Err(match self.gain_range() {
            Some(range) => CoreError::UnstableGain {
                h,
                hi: range.hi,
                formula,
            },
            None => CoreError::NoStableGain { h, formula },
        })
    }
}

impl Formula {
    /// Analyses the formula: roots, 0-stability, stable gain range, best gain.
    ///
    /// # Errors
    /// [`CoreError::Overflow`] if the exact deflation overflows,
    /// [`CoreError::RootsNotConverged`] if a root search fails.
    pub fn analyze(&self) -> Result<Analysis> {
        let n = self.instants();
        // Exact deflation of the consistency root: P(η) = (η − 1) Q(η).
        let mut qf = [0.0; MAX_INSTANTS];
        let mut acc = Rational::zero();
        for (f, &a) in qf.iter_mut().zip(&self.coefficients()[..n - 1]) {
            acc = rational::add(acc, a)?;
            *f = rational::to_f64(acc);
        }
        let p = self.characteristic_polynomial();
        CharPoly::new(&p[..n]).analysis(*self, &qf[..n - 1])
    }

    /// Spectral radius of the ZD error recursion at gain `h`: the largest
    /// root modulus of `P(η) + h·η^{N-2}`.
    ///
    /// # Errors
    /// [`crate::InputError::NotFinite`] for a non-finite `h`.
    pub fn spectral_radius(&self, h: f64) -> Result<f64> {
        let p = self.characteristic_polynomial();
        CharPoly::new(&p[..self.instants()]).spectral_radius(h)
    }

    /// The stability margin at gain `h`: `min_{|η|=1} |P(η) + h·η^{N-2}|`,
    /// the distance from `h` to the boundary locus. Any change of the error
    /// recursion's coefficients whose absolute values sum to less than it
    /// moves no root across the unit circle (Rouché), so a recursion
    /// stable at `h` stays stable. Sampled at 4096 points of the upper half
    /// circle and reduced by 2 % for the sampling.
    ///
    /// # Errors
    /// [`crate::InputError::NotFinite`] for a non-finite `h`.
    pub fn stability_margin(&self, h: f64) -> Result<f64> {
        if !h.is_finite() {
            return Err(CoreError::Input(crate::InputError::NotFinite {
                what: "h",
                index: 0,
            }));
        }
        let full = self.characteristic_polynomial();
        let p = &full[..self.instants()];
        let shift = (self.instants() - 2) as f64;
        const SAMPLES: usize = 4096;
        let mut least = f64::INFINITY;
        for i in 0..=SAMPLES {
            let w = core::f64::consts::PI * i as f64 / SAMPLES as f64;
            let eta = Complex64::from_polar(1.0, w);
            let v = poly::eval(p, eta) + h * Complex64::from_polar(1.0, shift * w);
            least = least.min(v.norm());
        }
        Ok(0.98 * least)
    }
}

/// A characteristic polynomial in `f64`, highest degree first: the numeric
/// part of the analysis, shared by exact formulas and the design search.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CharPoly {
    p: [f64; MAX_INSTANTS],
    n: usize,
}

/// What the numeric analysis of a polynomial found.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RootVerdict {
    pub roots: [Complex64; MAX_INSTANTS],
    pub n_roots: usize,
    pub zero_stable: bool,
    pub max_parasitic_modulus: f64,
}

impl CharPoly {
    /// `coeffs` = `a_0 … a_{N-1}` (at most [`MAX_INSTANTS`]).
    pub fn new(coeffs: &[f64]) -> Self {
        let mut p = [0.0; MAX_INSTANTS];
        p[..coeffs.len()].copy_from_slice(coeffs);
        Self { p, n: coeffs.len() }
    }

    fn coeffs(&self) -> &[f64] {
        &self.p[..self.n]
    }

    /// Roots and the root condition, given the deflated `Q` with `P = (η − 1)Q`.
    pub fn verdict(&self, q: &[f64]) -> Result<RootVerdict> {
        let mut roots = [Complex64::new(0.0, 0.0); MAX_INSTANTS];
        roots[0] = Complex64::new(1.0, 0.0);
        let found = poly::roots(q, &mut roots[1..])?;
        let n_roots = found + 1;
        let max_parasitic_modulus = roots[1..n_roots]
            .iter()
            .fold(0.0f64, |m, z| m.max(z.norm()));
        Ok(RootVerdict {
            zero_stable: root_condition(&roots[..n_roots]),
            roots,
            n_roots,
            max_parasitic_modulus,
        })
    }

    /// `Q` with `P = (η − 1)Q` by synthetic division in `f64`.
    #[cfg(feature = "alloc")]
    pub fn deflated(&self) -> [f64; MAX_INSTANTS] {
        let mut q = [0.0; MAX_INSTANTS];
        let mut acc = 0.0;
        for (qi, &a) in q.iter_mut().zip(&self.p[..self.n - 1]) {
            acc += a;
            *qi = acc;
        }
        q
    }

    fn analysis(&self, formula: Formula, q: &[f64]) -> Result<Analysis> {
        let v = self.verdict(q)?;
        let mut analysis = Analysis {
            formula,
            roots: v.roots,
            n_roots: v.n_roots,
            zero_stable: v.zero_stable,
            max_parasitic_modulus: v.max_parasitic_modulus,
            intervals: [GainInterval { lo: 0.0, hi: 0.0 }; MAX_INTERVALS],
            n_intervals: 0,
            best: None,
        };
        let (intervals, count) = self.stable_intervals()?;
        for i in &intervals[..count] {
            push_interval(&mut analysis, *i);
        }
        if let Some(range) = analysis.gain_range() {
            analysis.best = Some(self.minimise_radius(range)?);
        }
        Ok(analysis)
    }

    /// Largest root modulus of `P(η) + h·η^{N-2}`.
    pub fn spectral_radius(&self, h: f64) -> Result<f64> {
        if !h.is_finite() {
            return Err(CoreError::Input(crate::InputError::NotFinite {
                what: "h",
                index: 0,
            }));
        }
        let mut p = self.p;
        p[1] += h;
        poly::spectral_radius(&p[..self.n])
    }

    /// Boundary locus: `P(e^{iω}) + h e^{i(N-2)ω} = 0` puts a root on the unit
    /// circle, so stability can only change at the real positive values of
    /// `h(ω) = −P(e^{iω}) e^{−i(N−2)ω}`. Between consecutive such values the
    /// verdict is constant and is read off the spectral radius at a midpoint.
    pub fn stable_intervals(&self) -> Result<([GainInterval; MAX_INTERVALS], usize)> {
        let (mut critical, n_crit) = self.critical_gains();
        let crit = &mut critical[..n_crit];
        crit.sort_unstable_by(|a, b| a.partial_cmp(b).unwrap_or(core::cmp::Ordering::Equal));
        self.intervals_between(crit)
    }

    /// The positive real values of the boundary locus `h(ω)`, `ω ∈ (0, π]`:
    /// sign changes of `Im h` found on a grid and refined by bisection.
    fn critical_gains(&self) -> ([f64; 4 * MAX_INSTANTS + 2], usize) {
        let p = self.coeffs();
        let shift = (self.n - 2) as f64;
        let locus = |w: f64| -> Complex64 {
            -poly::eval(p, Complex64::from_polar(1.0, w)) * Complex64::from_polar(1.0, -shift * w)
        };
        let mut critical = [0.0f64; 4 * MAX_INSTANTS + 2];
        let mut n_crit = 0;
        let mut push = |h: f64, crit: &mut [f64]| {
            if h > GAIN_RANGE_TOLERANCE && h.is_finite() && n_crit < crit.len() {
                crit[n_crit] = h;
                n_crit += 1;
            }
        };
        let pi = core::f64::consts::PI;
        let step = pi / LOCUS_SAMPLES as f64;
        // e^{iω} and e^{-i(N-2)ω} advance by constant rotations between samples.
        let (rot, rot_shift) = (
            Complex64::from_polar(1.0, step),
            Complex64::from_polar(1.0, -shift * step),
        );
        let (mut z, mut zs) = (rot, rot_shift);
        let mut w_prev = step;
        let mut im_prev = locus(w_prev).im;
        for j in 2..=LOCUS_SAMPLES {
            z *= rot;
            zs *= rot_shift;
            if j % 256 == 0 {
                // Re-anchor against accumulated rounding.
                z = Complex64::from_polar(1.0, j as f64 * step);
                zs = Complex64::from_polar(1.0, -shift * j as f64 * step);
            }
            if j == LOCUS_SAMPLES {
                // Im h(π) = 0 exactly for a real polynomial.
                push(locus(pi).re, &mut critical);
                break;
            }
            let w = j as f64 * step;
            let im = (-poly::eval(p, z) * zs).im;
            if im == 0.0 {
                push(locus(w).re, &mut critical);
            } else if im_prev != 0.0 && (im < 0.0) != (im_prev < 0.0) {
                push(locus(bisect(&locus, w_prev, w, im_prev)).re, &mut critical);
            }
            w_prev = w;
            im_prev = im;
        }
        (critical, n_crit)
    }

    /// The stable intervals between consecutive critical gains (sorted),
    /// each verdict read off the spectral radius at a midpoint.
    fn intervals_between(&self, crit: &[f64]) -> Result<([GainInterval; MAX_INTERVALS], usize)> {
        let mut out = [GainInterval { lo: 0.0, hi: 0.0 }; MAX_INTERVALS];
        let mut count = 0;
        let mut lo = 0.0;
        let mut current: Option<GainInterval> = None;
        for i in 0..=crit.len() {
            let hi = crit.get(i).copied().unwrap_or(f64::INFINITY);
            if hi - lo <= GAIN_RANGE_TOLERANCE * hi.max(1.0) {
                continue;
            }
            let probe = if hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                2.0 * lo + 1.0
            };
            let stable = self.spectral_radius(probe)? < 1.0;
            match (&mut current, stable) {
                (Some(c), true) => c.hi = hi,
                (None, true) => current = Some(GainInterval { lo, hi }),
                (Some(c), false) => {
                    if count < MAX_INTERVALS {
                        out[count] = *c;
                        count += 1;
                    }
                    current = None;
                }
                (None, false) => {}
            }
            lo = hi;
        }
        if let Some(c) = current {
            if count < MAX_INTERVALS {
                out[count] = c;
                count += 1;
            }
        }
        Ok((out, count))
    }

    /// The stable interval that starts at 0, if any.
    #[cfg(feature = "alloc")]
    pub fn gain_range_from_zero(&self) -> Result<Option<GainInterval>> {
        let (intervals, count) = self.stable_intervals()?;
        Ok(intervals[..count].iter().find(|i| i.lo == 0.0).copied())
    }

    /// Minimises the spectral radius over a stable interval: a coarse scan,
    /// then golden-section refinement around the best sample.
    pub fn minimise_radius(&self, range: GainInterval) -> Result<(f64, f64)> {
        let hi = if range.hi.is_finite() {
            range.hi
        } else {
            range.lo + 10.0
        };
        const SAMPLES: usize = 400;
        let width = hi - range.lo;
        let at = |i: usize| range.lo + width * (i as f64) / (SAMPLES as f64);
        let mut best = (at(1), self.spectral_radius(at(1))?);
        let mut best_i = 1;
        for i in 2..SAMPLES {
            let rho = self.spectral_radius(at(i))?;
            if rho < best.1 {
                best = (at(i), rho);
                best_i = i;
            }
        }
        let (mut a, mut b) = (at(best_i - 1), at(best_i + 1));
        let g = 0.5 * (libm::sqrt(5.0) - 1.0);
        let mut c = b - g * (b - a);
        let mut d = a + g * (b - a);
        let (mut fc, mut fd) = (self.spectral_radius(c)?, self.spectral_radius(d)?);
        for _ in 0..80 {
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - g * (b - a);
                fc = self.spectral_radius(c)?;
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + g * (b - a);
                fd = self.spectral_radius(d)?;
            }
        }
        let h = 0.5 * (a + b);
        let rho = self.spectral_radius(h)?;
        Ok(if rho < best.1 { (h, rho) } else { best })
    }
}

fn push_interval(out: &mut Analysis, interval: GainInterval) {
    if out.n_intervals < MAX_INTERVALS {
        out.intervals[out.n_intervals] = interval;
        out.n_intervals += 1;
    }
}

/// Root condition on numerically computed roots.
fn root_condition(roots: &[Complex64]) -> bool {
    roots.iter().enumerate().all(|(i, z)| {
        let r = z.norm();
        if r > 1.0 + UNIT_CIRCLE_TOLERANCE {
            return false;
        }
        if r < 1.0 - UNIT_CIRCLE_TOLERANCE {
            return true;
        }
        // On the circle: must be simple.
        roots
            .iter()
            .enumerate()
            .all(|(j, w)| j == i || (z - w).norm() > MULTIPLE_ROOT_DISTANCE)
    })
}

/// The zero of `Im locus` in `[a, b]` where it changes sign (`fa` its value
/// at `a`), by bisection to the last bit (at most 200 halvings).
fn bisect(locus: &impl Fn(f64) -> Complex64, mut a: f64, mut b: f64, mut fa: f64) -> f64 {
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = locus(m).im;
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalogue;
    use approx::assert_relative_eq;

    #[test]
    fn euler_gain_range_is_zero_to_two() {
        let a = catalogue("euler").unwrap().analyze().unwrap();
        assert!(a.zero_stable());
        assert_eq!(a.parasitic_roots().len(), 0);
        let r = a.gain_range().unwrap();
        assert_eq!(r.lo, 0.0);
        assert_relative_eq!(r.hi, 2.0, epsilon = 1e-12);
        let (h, rho) = a.best_gain().unwrap();
        assert_relative_eq!(h, 1.0, epsilon = 1e-6);
        assert!(rho < 1e-6);
    }

    #[test]
    fn taylor_zhang_matches_spec() {
        let a = catalogue("taylor-zhang").unwrap().analyze().unwrap();
        assert!(a.zero_stable());
        for z in a.parasitic_roots() {
            assert_relative_eq!(z.norm(), 0.5f64.sqrt(), epsilon = 1e-12);
        }
        let r = a.gain_range().unwrap();
        assert_relative_eq!(r.hi, 1.0, epsilon = 1e-12);
    }

    #[test]
    fn lzlm_2018_matches_spec() {
        let f = catalogue("lzlm-2018").unwrap();
        let a = f.analyze().unwrap();
        assert!(a.zero_stable());
        let m: [f64; 3] = [
            a.parasitic_roots()[0].norm(),
            a.parasitic_roots()[1].norm(),
            a.parasitic_roots()[2].norm(),
        ];
        assert_relative_eq!(m[0], 0.9025, epsilon = 1e-4);
        assert_relative_eq!(m[1], 0.9025, epsilon = 1e-4);
        assert_relative_eq!(m[2], 0.3069, epsilon = 1e-4);
        // Each parasitic root solves 8η³ + 9η² + 3η − 2 = 0.
        for z in a.parasitic_roots() {
            let r = poly::eval(&[8.0, 9.0, 3.0, -2.0], *z);
            assert!(r.norm() < 1e-12, "{z}");
        }
        let r = a.gain_range().unwrap();
        assert_eq!(r.lo, 0.0);
        assert_relative_eq!(r.hi, (17f64.sqrt() - 3.0) / 4.0, epsilon = 1e-12);
        assert_eq!(a.stable_intervals().len(), 1);
        assert_relative_eq!(f.spectral_radius(0.1).unwrap(), 0.937, epsilon = 1e-3);
        let (h, rho) = a.best_gain().unwrap();
        assert_relative_eq!(h, 0.074, epsilon = 2e-3);
        assert_relative_eq!(rho, 0.928, epsilon = 1e-3);
        assert!(a.check_gain(0.1).is_ok());
        assert!(matches!(
            a.check_gain(0.3),
            Err(CoreError::UnstableGain { .. })
        ));
        assert!(matches!(
            a.check_gain(f64::NAN),
            Err(CoreError::Input(crate::InputError::InvalidParameter { .. }))
        ));
        assert!(matches!(
            a.check_gain(-0.1),
            Err(CoreError::Input(crate::InputError::InvalidParameter { .. }))
        ));
    }

    /// The project's own formulas: order, exact error constant, 0-stability,
    /// and the stable range's end checked exactly where the crossing root is
    /// η = −1 (then `h_max = −P(−1)(−1)^{N−2}`, a rational).
    #[test]
    fn designed_formulas_have_their_claimed_properties() {
        for (name, order, constant, h_max) in [
            ("zd-wide5", 3, Rational::new(3, 16), Rational::new(1, 3)),
            ("zd-wide6", 3, Rational::new(47, 108), Rational::new(4, 3)),
            ("zd-o4-8", 4, Rational::new(77, 240), Rational::new(4, 9)),
        ] {
            let f = catalogue(name).unwrap();
            assert_eq!((f.order(), f.error_constant()), (order, constant), "{name}");
            let a = f.analyze().unwrap();
            assert!(a.zero_stable(), "{name}");
            assert!(
                a.max_parasitic_modulus() < 0.95,
                "{name}: {}",
                a.max_parasitic_modulus()
            );
            // P(−1) exactly.
            let n = f.instants();
            let mut p_minus_one = Rational::zero();
            for (i, c) in f.coefficients().iter().enumerate() {
                let sign = if (n - 1 - i).is_multiple_of(2) { 1 } else { -1 };
                p_minus_one += *c * Rational::from_integer(sign);
            }
            let sign = if (n - 2).is_multiple_of(2) { 1 } else { -1 };
            assert_eq!(
                -p_minus_one * Rational::from_integer(sign),
                h_max,
                "{name}: exact crossing at -1"
            );
            let r = a.gain_range().unwrap();
            assert_eq!(r.lo, 0.0);
            assert_relative_eq!(r.hi, rational::to_f64(h_max), epsilon = 1e-12);
        }
        // The 5-instant design beats the 2018 formula on every count.
        let (new, old) = (
            catalogue("zd-wide5").unwrap(),
            catalogue("lzlm-2018").unwrap(),
        );
        let (an, ao) = (new.analyze().unwrap(), old.analyze().unwrap());
        assert!(new.error_constant() < old.error_constant());
        assert!(an.max_parasitic_modulus() < ao.max_parasitic_modulus());
        assert!(an.gain_range().unwrap().hi > ao.gain_range().unwrap().hi);
        assert!(an.best_gain().unwrap().1 < ao.best_gain().unwrap().1);
    }

    #[test]
    fn zero_unstable_formula_is_recognised() {
        // The 3-instant formula of highest order, (3/2, -2, 1/2) shifted one
        // step ahead: x_{k+1} - ... ; its parasitic root is outside.
        let f = Formula::parse("1/2, 0, -1/2").unwrap(); // central difference
        let a = f.analyze().unwrap();
        // P(η) = (η² − 1)/2: roots ±1, simple: weakly stable, no h > 0 stable.
        assert!(a.zero_stable());
        assert!(a.gain_range().is_none());
        let g = Formula::parse("1/3, 1/2, -1, 1/6").unwrap();
        let b = g.analyze().unwrap();
        assert_eq!(g.order(), 3);
        assert!(!b.zero_stable());
        assert!(b.max_parasitic_modulus() > 1.0);
    }
}

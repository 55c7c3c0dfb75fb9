//! One-step-ahead discretization formulas as exact data (docs/formulas.md).
//!
//! A formula with `N` instants approximates the derivative at `t_k` from the
//! next value and past values:
//!
//! ```text
//! τ·ẋ_k ≈ a_0·x_{k+1} + a_1·x_k + … + a_{N-1}·x_{k+2-N}
//! ```
//!
//! [`Formula`] holds the exact coefficients, validated on construction, with
//! its derivative precision and leading error constant. [`Formula::analyze`]
//! adds the root analysis (0-stability, stable gain range).

mod analysis;
mod catalogue;
#[cfg(feature = "alloc")]
pub mod design;
mod name;
mod noise;
#[cfg(feature = "serde")]
mod serde_impl;

pub use analysis::{Analysis, GainInterval, GAIN_RANGE_TOLERANCE, UNIT_CIRCLE_TOLERANCE};
pub use catalogue::{catalogue, CatalogueEntry, CATALOGUE};
pub use name::{FormulaName, MAX_NAME_LEN};
pub use noise::HistorySource;

use core::fmt;

use num_traits::{One, Zero};

use crate::rational::{self, Rational};
use crate::{CoreError, Result};

/// Largest number of instants a [`Formula`] may have.
pub const MAX_INSTANTS: usize = 12;

/// Highest moment index computed when determining a formula's order.
const MAX_MOMENT: usize = MAX_INSTANTS + 1;

/// A validated one-step-ahead discretization formula with exact coefficients.
///
/// It is `Copy` and holds no heap memory, so it works in `no_std` builds.
/// A formula built from coefficients that match a catalogue entry takes
/// that entry's name and reference; any other is named `"user"` until
/// [`Formula::with_name`] names it.
///
/// # Example
/// ```
/// use zd_core::{Formula, Rational};
/// let f = Formula::parse("8/18, 1/18, -6/18, -5/18, 2/18").unwrap();
/// assert_eq!(f.instants(), 5);
/// assert_eq!(f.order(), 3);
/// assert_eq!(f.error_constant(), Rational::new(7, 36));
/// assert_eq!(f.name(), "lzlm-2018"); // the paper's ZD-III formula
/// assert_eq!(f.to_string(), "lzlm-2018 (4/9, 1/18, -1/3, -5/18, 1/9)");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Formula {
    name: FormulaName,
    reference: &'static str,
    len: usize,
    coeffs: [Rational; MAX_INSTANTS],
    order: usize,
    error_constant: Rational,
}

impl Formula {
    /// Builds a formula from exact coefficients `a_0 … a_{N-1}`, named
    /// after the catalogue entry with the same coefficients if there is one.
    ///
    /// # Errors
    /// [`CoreError::TooFewInstants`], [`CoreError::TooManyInstants`],
    /// [`CoreError::LeadingCoefficientZero`], [`CoreError::Inconsistent`]
    /// (`M_0 ≠ 0` or `M_1 ≠ 1`), or [`CoreError::Overflow`] when the exact
    /// moments do not fit 128-bit fractions.
    pub fn new(coefficients: &[Rational]) -> Result<Self> {
        let formula = Self::unnamed(coefficients)?;
        Ok(match CATALOGUE.iter().find(|e| e.matches(coefficients)) {
            Some(entry) => formula.named_as(entry),
            None => formula,
        })
    }

    /// [`Formula::new`] without the catalogue lookup (which builds the
    /// catalogue's own formulas).
    fn unnamed(coefficients: &[Rational]) -> Result<Self> {
        let len = coefficients.len();
        if len < 2 {
            return Err(CoreError::TooFewInstants { instants: len });
        }
        if len > MAX_INSTANTS {
            return Err(CoreError::TooManyInstants {
                instants: len,
                max: MAX_INSTANTS,
            });
        }
        if coefficients[0].is_zero() {
            return Err(CoreError::LeadingCoefficientZero);
        }
        let mut coeffs = [Rational::zero(); MAX_INSTANTS];
        coeffs[..len].copy_from_slice(coefficients);
        let m0 = moment(coefficients, 0)?;
        let m1 = moment(coefficients, 1)?;
        if !m0.is_zero() || !m1.is_one() {
            return Err(CoreError::Inconsistent { m0, m1 });
        }
        let mut order = 1;
        let mut error_constant = moment(coefficients, 2)?;
        while error_constant.is_zero() && order + 1 < MAX_MOMENT {
            order += 1;
            error_constant = moment(coefficients, order + 1)?;
        }
        Ok(Self {
            name: USER,
            reference: "user-supplied coefficients",
            len,
            coeffs,
            order,
            error_constant,
        })
    }

    /// Builds a formula from integer numerators over one common denominator.
    ///
    /// # Errors
    /// [`CoreError::ZeroDenominator`] when `denominator == 0`, otherwise as [`Formula::new`].
    ///
    /// # Example
    /// ```
    /// let tz = zd_core::Formula::from_integers(&[2, -3, 2, -1], 2).unwrap();
    /// assert_eq!(tz.order(), 2);
    /// ```
    pub fn from_integers(numerators: &[i128], denominator: i128) -> Result<Self> {
        if denominator == 0 {
            return Err(CoreError::ZeroDenominator { index: 0 });
        }
        if numerators.len() > MAX_INSTANTS {
            return Err(CoreError::TooManyInstants {
                instants: numerators.len(),
                max: MAX_INSTANTS,
            });
        }
        let mut coeffs = [Rational::zero(); MAX_INSTANTS];
        for (c, &n) in coeffs.iter_mut().zip(numerators) {
            *c = Rational::new(n, denominator);
        }
        Self::new(&coeffs[..numerators.len()])
    }

    /// Parses comma- (or whitespace-) separated coefficients, each an integer,
    /// a fraction `p/q` or an exact decimal: `"8/18,1/18,-6/18,-5/18,2/18"`.
    ///
    /// # Errors
    /// [`CoreError::ParseCoefficient`] naming the bad entry, otherwise as [`Formula::new`].
    pub fn parse(text: &str) -> Result<Self> {
        let mut coeffs = [Rational::zero(); MAX_INSTANTS];
        let mut len = 0;
        for (index, item) in text
            .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .enumerate()
        {
            if index >= MAX_INSTANTS {
                // Count them all, so that the message says what was given.
                let given = text
                    .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
                    .filter(|s| !s.is_empty())
                    .count();
                return Err(CoreError::TooManyInstants {
                    instants: given,
                    max: MAX_INSTANTS,
                });
            }
            coeffs[index] = rational::parse_rational(item, index)?;
            len = index + 1;
        }
        Self::new(&coeffs[..len])
    }

    /// The same formula under another name (1 to [`MAX_NAME_LEN`] bytes).
    ///
    /// # Errors
    /// [`CoreError::NameTooLong`].
    pub fn with_name(mut self, name: &str) -> Result<Self> {
        self.name = FormulaName::new(name)?;
        Ok(self)
    }

    /// The same formula with another literature reference or provenance.
    #[must_use]
    pub fn with_reference(mut self, reference: &'static str) -> Self {
        self.reference = reference;
        self
    }

    /// The catalogue entry's name and reference.
    fn named_as(mut self, entry: &CatalogueEntry) -> Self {
        // Catalogue names are short literals, checked by a unit test.
        if let Ok(name) = FormulaName::new(entry.name) {
            self.name = name;
        }
        self.reference = entry.reference;
        self
    }

    /// Short name (`"lzlm-2018"`, or `"user"` for a formula that is not in
    /// the catalogue and was not named).
    pub fn name(&self) -> &str {
        self.name.as_str()
    }

    /// The name as a `Copy` value (what errors carry).
    pub fn label(&self) -> &FormulaName {
        &self.name
    }

    /// Literature reference or provenance.
    pub fn reference(&self) -> &'static str {
        self.reference
    }

    /// Number of instants `N` (coefficients).
    pub fn instants(&self) -> usize {
        self.len
    }

    /// The exact coefficients `a_0 … a_{N-1}`.
    pub fn coefficients(&self) -> &[Rational] {
        &self.coeffs[..self.len]
    }

    /// Coefficient `a_i` as the nearest `f64`.
    pub fn coefficient_f64(&self, i: usize) -> f64 {
        rational::to_f64(self.coeffs[i])
    }

    /// Derivative precision `p`: the formula's derivative error is `O(τ^p)`.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Leading error constant `M_{p+1}`: the derivative error is
    /// `M_{p+1}·τ^p·x^{(p+1)} + O(τ^{p+1})`.
    pub fn error_constant(&self) -> Rational {
        self.error_constant
    }

    /// The exact moment `M_j = Σ a_i s_i^j / j!`, `s_i = 1 − i`.
    ///
    /// # Errors
    /// [`CoreError::Overflow`] when it does not fit 128-bit fractions.
    pub fn moment(&self, j: usize) -> Result<Rational> {
        moment(self.coefficients(), j)
    }

    /// Coefficients of the characteristic polynomial
    /// `P(η) = a_0 η^{N-1} + a_1 η^{N-2} + … + a_{N-1}`, highest degree first,
    /// as `f64`.
    pub fn characteristic_polynomial(&self) -> [f64; MAX_INSTANTS] {
        let mut p = [0.0; MAX_INSTANTS];
        for (i, c) in p.iter_mut().enumerate().take(self.len) {
            *c = self.coefficient_f64(i);
        }
        p
    }

    /// The one-step-ahead solve weights: `x_{k+1} = w_0·τẋ_k + w_1·x_k + … + w_{N-1}·x_{k+2-N}`,
    /// with `w_0 = 1/a_0` and `w_i = −a_i/a_0`, each rounded once from its exact value.
    pub fn solve_weights(&self) -> [f64; MAX_INSTANTS] {
        let a0 = self.coeffs[0];
        let mut w = [0.0; MAX_INSTANTS];
        let exact_or_float = |num: Rational| {
            rational::div(num, a0)
                .map(rational::to_f64)
                .unwrap_or_else(|_| rational::to_f64(num) / rational::to_f64(a0))
        };
        w[0] = exact_or_float(Rational::one());
        for (i, wi) in w.iter_mut().enumerate().take(self.len).skip(1) {
            *wi = -exact_or_float(self.coeffs[i]);
        }
        w
    }
}

/// The name of formulas that are not in the catalogue.
const USER: FormulaName = match FormulaName::from_literal("user") {
    Some(name) => name,
    None => panic!("the name \"user\" fits"),
};

/// `name (a_0, a_1, …)` with the coefficients as reduced fractions.
impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (", self.name)?;
        for (i, c) in self.coefficients().iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{c}")?;
        }
        f.write_str(")")
    }
}

/// `M_j = Σ a_i (1 − i)^j / j!`, exactly.
fn moment(coeffs: &[Rational], j: usize) -> Result<Rational> {
    let mut sum = Rational::zero();
    for (i, &a) in coeffs.iter().enumerate() {
        let term = rational::power_over_factorial(1 - i as i128, j)?;
        sum = rational::add(sum, rational::mul(a, term)?)?;
    }
    Ok(sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn construction_validates() {
        assert_eq!(
            Formula::from_integers(&[1], 1),
            Err(CoreError::TooFewInstants { instants: 1 })
        );
        assert_eq!(
            Formula::from_integers(&[0, 1], 1),
            Err(CoreError::LeadingCoefficientZero)
        );
        assert_eq!(
            Formula::from_integers(&[1, -1], 0),
            Err(CoreError::ZeroDenominator { index: 0 })
        );
        assert_eq!(
            Formula::from_integers(&[1, 1], 1),
            Err(CoreError::Inconsistent {
                m0: Rational::from_integer(2),
                m1: Rational::from_integer(1)
            })
        );
        // Consistent in M_0 but M_1 = 2.
        assert!(matches!(
            Formula::from_integers(&[2, -2], 1),
            Err(CoreError::Inconsistent { .. })
        ));
        assert!(matches!(
            Formula::parse(""),
            Err(CoreError::TooFewInstants { instants: 0 })
        ));
        assert!(matches!(
            Formula::parse("1,-1,x"),
            Err(CoreError::ParseCoefficient { index: 2, .. })
        ));
        assert!(matches!(
            Formula::parse("1,2,3,4,5,6,7,8,9,10,11,12,13"),
            Err(CoreError::TooManyInstants { .. })
        ));
    }

    #[test]
    fn orders_and_error_constants_of_the_catalogue_are_exact() {
        let euler = Formula::from_integers(&[1, -1], 1).unwrap();
        assert_eq!(
            (euler.order(), euler.error_constant()),
            (1, Rational::new(1, 2))
        );
        let tz = Formula::parse("1, -3/2, 1, -1/2").unwrap();
        assert_eq!((tz.order(), tz.error_constant()), (2, Rational::new(2, 3)));
        let new = Formula::from_integers(&[8, 1, -6, -5, 2], 18).unwrap();
        assert_eq!(
            (new.order(), new.error_constant()),
            (3, Rational::new(7, 36))
        );
    }

    #[test]
    fn solve_weights_match_spec_zd_iii() {
        let new = Formula::from_integers(&[8, 1, -6, -5, 2], 18).unwrap();
        let w = new.solve_weights();
        assert_eq!(&w[..5], &[2.25, -0.125, 0.75, 0.625, -0.25]);
    }

    #[test]
    fn overflow_is_an_error_not_a_panic() {
        let big = i128::MAX / 3;
        let r = Formula::new(&[
            Rational::new(big, 7),
            Rational::new(-big, 7),
            Rational::new(1, big),
        ]);
        assert!(r.is_err());
    }
}

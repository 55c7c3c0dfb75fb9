//! The catalogue of named formulas, as exact data with their references.

use super::Formula;
use crate::Rational;

/// One catalogue formula: exact integer numerators over a common denominator,
/// with its names and literature reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CatalogueEntry {
    /// Short name used on the command line (`zd formula analyze --name …`).
    pub name: &'static str,
    /// Name of the ZD tracking algorithm built on it (`"ZD-III"`).
    pub algorithm: &'static str,
    /// Literature reference or provenance.
    pub reference: &'static str,
    /// Numerators of `a_0 … a_{N-1}`.
    pub numerators: &'static [i128],
    /// Their common denominator.
    pub denominator: i128,
}

impl CatalogueEntry {
    /// The validated formula.
    pub fn formula(&self) -> Formula {
        // The catalogue is checked by a unit test, so this cannot fail.
        match Formula::from_integers(self.numerators, self.denominator) {
            Ok(f) => f,
            Err(_) => unreachable!("catalogue entry {} is invalid", self.name),
        }
    }

    /// Whether `coefficients` are exactly this entry's.
    pub fn matches(&self, coefficients: &[Rational]) -> bool {
        coefficients.len() == self.numerators.len()
            && coefficients
                .iter()
                .zip(self.numerators)
                .all(|(c, &n)| *c == Rational::new(n, self.denominator))
    }
}

/// Every catalogue formula: the paper's three, then the project's own designs.
pub const CATALOGUE: &[CatalogueEntry] = &[
    CatalogueEntry {
        name: "euler",
        algorithm: "ZD-I",
        reference:
            "Euler forward difference; e.g. Mathews & Fink, Numerical Methods Using MATLAB (2005)",
        numerators: &[1, -1],
        denominator: 1,
    },
    CatalogueEntry {
        name: "taylor-zhang",
        algorithm: "ZD-II",
        reference: "Zhang, Jin, Guo, Yin, Chou, J. Comput. Appl. Math. 273 (2014) 29-40",
        numerators: &[2, -3, 2, -1],
        denominator: 2,
    },
    CatalogueEntry {
        name: "lzlm-2018",
        algorithm: "ZD-III",
        reference: "Li, Zhang, Li, Mao, IEEE Trans. Ind. Informat. 14(8) (2018), eq. (16)",
        numerators: &[8, 1, -6, -5, 2],
        denominator: 18,
    },
    CatalogueEntry {
        name: "zd-wide5",
        algorithm: "ZD-III-W5",
        reference: "designed in zd: zd formula design --instants 5 --order 3 --objective gain-range --seed 1 --max-parasitic 0.99; the 5-instant O(tau^3) member with the widest stable gain range (0, 1/3)",
        numerators: &[21, 4, -18, -12, 5],
        denominator: 48,
    },
    CatalogueEntry {
        name: "zd-wide6",
        algorithm: "ZD-III-W6",
        reference: "designed in zd: zd formula design --instants 6 --order 3 --objective gain-range --seed 2 --max-parasitic 0.95; a 6-instant O(tau^3) formula with stable gain range (0, 4/3)",
        numerators: &[32, -24, 10, -17, -6, 5],
        denominator: 54,
    },
    CatalogueEntry {
        name: "zd-o4-8",
        algorithm: "ZD-IV",
        reference: "designed in zd: zd formula design --instants 8 --order 4 --objective gain-range --seed 1 --max-parasitic 0.95; an 8-instant O(tau^4) formula with stable gain range (0, 4/9)",
        numerators: &[120, 25, -72, -111, 16, 27, 0, -5],
        denominator: 288,
    },
];

/// Looks a catalogue formula up by its name or its algorithm's name,
/// ignoring case (`"lzlm-2018"`, `"ZD-III"`, `"zd-iii"`).
///
/// # Example
/// ```
/// let f = zd_core::catalogue("ZD-III").unwrap();
/// assert_eq!(f.name(), "lzlm-2018");
/// assert!(zd_core::catalogue("no-such").is_none());
/// ```
pub fn catalogue(name: &str) -> Option<Formula> {
    CATALOGUE
        .iter()
        .find(|e| e.name.eq_ignore_ascii_case(name) || e.algorithm.eq_ignore_ascii_case(name))
        .map(CatalogueEntry::formula)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_is_valid_and_unique() {
        for (i, e) in CATALOGUE.iter().enumerate() {
            let f = Formula::from_integers(e.numerators, e.denominator).unwrap();
            assert_eq!((f.name(), f.reference()), (e.name, e.reference));
            assert!(e.matches(f.coefficients()));
            for other in &CATALOGUE[i + 1..] {
                assert_ne!(e.name, other.name);
                assert_ne!(e.algorithm, other.algorithm);
            }
        }
        assert_eq!(catalogue("zd-ii").unwrap().name(), "taylor-zhang");
        assert_eq!(catalogue("EULER").unwrap().instants(), 2);
    }
}

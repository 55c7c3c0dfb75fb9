//! The tracking algorithms: NI, or ZD over a formula.

use zd_core::{Formula, CATALOGUE};

/// A tracking algorithm.
// A formula is a few hundred bytes of exact data; the enum is a `Copy`
// configuration value built once, so boxing it would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Algorithm {
    /// Newton iteration, the conventional method: `θ_{k+1} = θ_k − J⁺(g(θ_k) − r_d,k)`; error O(τ).
    Newton,
    /// Zeroing dynamics discretized by a formula of precision `p`; error O(τ^{p+1}).
    Zd(Formula),
}

impl Algorithm {
    /// `"NI"`, a catalogue tracker (`"ZD-III"`) or a catalogue formula name
    /// (`"lzlm-2018"`), ignoring case.
    pub fn parse(name: &str) -> Option<Self> {
        if name.eq_ignore_ascii_case("NI") {
            return Some(Algorithm::Newton);
        }
        zd_core::catalogue(name).map(Algorithm::Zd)
    }

    /// ZD with a user formula.
    pub fn with_formula(formula: Formula) -> Self {
        Algorithm::Zd(formula)
    }

    /// Report name: `"NI"`, the catalogue tracker name (`"ZD-III"`), or the formula's name.
    pub fn name(&self) -> &'static str {
        match self {
            Algorithm::Newton => "NI",
            Algorithm::Zd(f) => CATALOGUE
                .iter()
                .find(|e| e.name == f.name() && e.formula().coefficients() == f.coefficients())
                .map_or(f.name(), |e| e.algorithm),
        }
    }

    /// The error order theory predicts: 1 for NI, `p + 1` for ZD.
    pub fn expected_order(&self) -> usize {
        match self {
            Algorithm::Newton => 1,
            Algorithm::Zd(f) => f.order() + 1,
        }
    }
}

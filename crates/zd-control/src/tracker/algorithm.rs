//! The tracking algorithms: NI, the next-sample baseline (DIK), or ZD over
//! a formula.

use std::fmt;
use std::str::FromStr;

use zd_core::{CoreError, Formula, UnknownName, CATALOGUE};

/// A tracking algorithm.
///
/// It reads from its name, ignoring case: `"NI"`, `"DIK"` (alias
/// `"next-sample"`), a catalogue tracker
/// (`"ZD-III"`) or a catalogue formula (`"lzlm-2018"`); or from a
/// formula's coefficients, comma-separated (`"8/18, 1/18, -6/18, -5/18,
/// 2/18"`, see [`Formula::parse`]). Its [`Display`](fmt::Display) is
/// [`Algorithm::name`].
///
/// ```
/// use zd_control::Algorithm;
/// let zd3: Algorithm = "zd-iii".parse().unwrap();
/// assert_eq!(zd3.to_string(), "ZD-III");
/// assert_eq!(zd3.expected_order(), 4);
/// let e = "ZD-9".parse::<Algorithm>().unwrap_err().to_string();
/// assert!(e.starts_with("unknown algorithm \"ZD-9\": expected one of NI, DIK, ZD-I, ZD-II, ZD-III"));
/// let lzlm: Algorithm = "8/18, 1/18, -6/18, -5/18, 2/18".parse().unwrap();
/// assert_eq!(lzlm.name(), "ZD-III");
/// assert!("1/2, x".parse::<Algorithm>().is_err());
/// ```
// A formula is a few hundred bytes of exact data; the enum is a `Copy`
// configuration value built once, so boxing it would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Algorithm {
    /// Newton iteration, the conventional method: `θ_{k+1} = θ_k − J⁺(g(θ_k) − r_d,k)`; error O(τ).
    Newton,
    /// Differential inverse kinematics toward the next sample, the
    /// resolved-rate loop most libraries run (mink, pink, Drake's
    /// differential IK): `θ_{k+1} = θ_k + J⁺(θ_k)(r_d(t_{k+1}) − g(θ_k))`,
    /// the whole error corrected each step; error O(τ²), the linearization
    /// remainder (docs/tracking.md, "The next-sample baseline"). It reads
    /// the desired sample one step ahead ([`crate::Tracker::lead_steps`]).
    NextSample,
    /// Zeroing dynamics discretized by a formula of precision `p`; error O(τ^{p+1}).
    Zd(Formula),
}

impl Algorithm {
    /// ZD with a user formula.
    pub fn with_formula(formula: Formula) -> Self {
        Algorithm::Zd(formula)
    }

    /// Report name: `"NI"`, the catalogue tracker name (`"ZD-III"`), or the formula's name.
    pub fn name(&self) -> &str {
        match self {
            Algorithm::Newton => "NI",
            Algorithm::NextSample => "DIK",
            Algorithm::Zd(f) => CATALOGUE
                .iter()
                .find(|e| e.name == f.name() && e.matches(f.coefficients()))
                .map_or(f.name(), |e| e.algorithm),
        }
    }

    /// The formula of ZD over a formula that is not the catalogue's (a
    /// user's, reported under the formula's own name); `None` for NI, DIK
    /// and the catalogue's trackers.
    pub fn user_formula(&self) -> Option<&Formula> {
        match self {
            Algorithm::Zd(f) if self.name() == f.name() => Some(f),
            _ => None,
        }
    }

    /// The error order theory predicts: 1 for NI, 2 for DIK, `p + 1` for ZD.
    pub fn expected_order(&self) -> usize {
        match self {
            Algorithm::Newton => 1,
            Algorithm::NextSample => 2,
            Algorithm::Zd(f) => f.order() + 1,
        }
    }
}

/// `NI`, `DIK` (or `next-sample`), a catalogue tracker name or a catalogue
/// formula name, ignoring case.
/// Why a text is not an algorithm: an unknown name, or coefficients that
/// are not a formula.
#[derive(Clone, Debug, PartialEq)]
pub enum ParseAlgorithmError {
    /// No algorithm of that name (the error lists the names).
    Unknown(UnknownName),
    /// Coefficients that [`Formula::parse`] refused.
    Formula {
        /// The text as given.
        text: String,
        /// Why.
        error: CoreError,
    },
}

impl fmt::Display for ParseAlgorithmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParseAlgorithmError::Unknown(e) => e.fmt(f),
            ParseAlgorithmError::Formula { text, error } => write!(f, "{text:?}: {error}"),
        }
    }
}

impl std::error::Error for ParseAlgorithmError {}

impl FromStr for Algorithm {
    type Err = ParseAlgorithmError;
    fn from_str(text: &str) -> Result<Self, ParseAlgorithmError> {
        if text.contains(',') {
            return Formula::parse(text).map(Algorithm::Zd).map_err(|error| {
                ParseAlgorithmError::Formula {
                    text: text.to_string(),
                    error,
                }
            });
        }
        let name = text.trim();
        if name.eq_ignore_ascii_case("NI") {
            return Ok(Algorithm::Newton);
        }
        if name.eq_ignore_ascii_case("DIK") || name.eq_ignore_ascii_case("next-sample") {
            return Ok(Algorithm::NextSample);
        }
        zd_core::catalogue(name).map(Algorithm::Zd).ok_or_else(|| {
            ParseAlgorithmError::Unknown(UnknownName {
                what: "algorithm",
                given: name.into(),
                valid: ["NI", "DIK"]
                    .into_iter()
                    .chain(CATALOGUE.iter().map(|e| e.algorithm))
                    .chain(CATALOGUE.iter().map(|e| e.name))
                    .collect(),
            })
        })
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Serde (feature `serde`): NI and catalogue algorithms as their names
/// (`"ZD-III"`), a user formula as the formula itself.
#[cfg(feature = "serde")]
mod serde_impl {
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use zd_core::Formula;

    use super::Algorithm;

    // A transient value of one (de)serialization, like the `Algorithm` it
    // stands for: boxing the formula would buy nothing.
    #[allow(clippy::large_enum_variant)]
    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Name(String),
        Formula(Formula),
    }

    impl Serialize for Algorithm {
        fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            match self.user_formula() {
                Some(f) => Repr::Formula(*f),
                None => Repr::Name(self.name().into()),
            }
            .serialize(serializer)
        }
    }

    impl<'de> Deserialize<'de> for Algorithm {
        fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
            match Repr::deserialize(deserializer)? {
                Repr::Name(name) => name.parse().map_err(D::Error::custom),
                Repr::Formula(f) => Ok(Algorithm::Zd(f)),
            }
        }
    }
}

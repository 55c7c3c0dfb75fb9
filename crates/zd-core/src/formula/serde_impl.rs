//! Serde for formulas and analyses (feature `serde`).
//!
//! A formula is written as its name and exact coefficients as fraction
//! strings (`{"name": "lzlm-2018", "coefficients": ["4/9", …]}`) and read
//! back through [`Formula::new`], so a deserialized formula is validated
//! like any other. An analysis is written with its roots and stable
//! intervals; reading one re-analyses its formula (the rest is derived).

use alloc::string::{String, ToString};
use alloc::vec::Vec;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{Analysis, Formula, GainInterval};
use crate::rational::parse_rational;

#[derive(Serialize, Deserialize)]
struct FormulaRepr {
    name: String,
    coefficients: Vec<String>,
    #[serde(default, skip_deserializing)]
    order: usize,
}

impl Serialize for Formula {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        FormulaRepr {
            name: self.name().into(),
            coefficients: self
                .coefficients()
                .iter()
                .map(ToString::to_string)
                .collect(),
            order: self.order(),
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Formula {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let repr = FormulaRepr::deserialize(deserializer)?;
        let mut coeffs = Vec::with_capacity(repr.coefficients.len());
        for (i, text) in repr.coefficients.iter().enumerate() {
            coeffs.push(parse_rational(text, i).map_err(D::Error::custom)?);
        }
        let formula = Formula::new(&coeffs).map_err(D::Error::custom)?;
        if formula.name() == repr.name {
            Ok(formula)
        } else {
            formula.with_name(&repr.name).map_err(D::Error::custom)
        }
    }
}

#[derive(Serialize)]
struct AnalysisRepr<'a> {
    formula: &'a Formula,
    roots: Vec<[f64; 2]>,
    zero_stable: bool,
    max_parasitic_modulus: f64,
    stable_intervals: &'a [GainInterval],
    best_gain: Option<(f64, f64)>,
}

#[derive(Deserialize)]
struct AnalysisInput {
    formula: Formula,
}

impl Serialize for Analysis {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        AnalysisRepr {
            formula: self.formula(),
            roots: self.roots().iter().map(|z| [z.re, z.im]).collect(),
            zero_stable: self.zero_stable(),
            max_parasitic_modulus: self.max_parasitic_modulus(),
            stable_intervals: self.stable_intervals(),
            best_gain: self.best_gain(),
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Analysis {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let input = AnalysisInput::deserialize(deserializer)?;
        input.formula.analyze().map_err(D::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use crate::{catalogue, Formula};

    #[test]
    fn formulas_round_trip_exactly_and_are_validated_on_the_way_in() {
        let f = catalogue("ZD-III").unwrap();
        let json = serde_json::to_string(&f).unwrap();
        assert_eq!(
            json,
            r#"{"name":"lzlm-2018","coefficients":["4/9","1/18","-1/3","-5/18","1/9"],"order":3}"#
        );
        assert_eq!(serde_json::from_str::<Formula>(&json).unwrap(), f);
        let mine = Formula::parse("1, -1").unwrap().with_name("mine").unwrap();
        let back: Formula =
            serde_json::from_str(r#"{"name":"mine","coefficients":["1","-1"]}"#).unwrap();
        assert_eq!(back, mine);
        let bad = serde_json::from_str::<Formula>(r#"{"name":"x","coefficients":["1","1"]}"#);
        assert!(bad.unwrap_err().to_string().contains("not consistent"));
    }

    #[test]
    fn analyses_serialize_their_numbers_and_read_back_by_reanalysis() {
        let a = catalogue("ZD-III").unwrap().analyze().unwrap();
        let value = serde_json::to_value(a).unwrap();
        let hi = value["stable_intervals"][0]["hi"].as_f64().unwrap();
        assert_eq!(hi, a.gain_range().unwrap().hi);
        assert_eq!(value["roots"].as_array().unwrap().len(), 4);
        let back: crate::Analysis = serde_json::from_value(value).unwrap();
        assert_eq!(back, a);
    }
}

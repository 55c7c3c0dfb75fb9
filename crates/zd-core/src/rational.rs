//! Exact rational numbers for formula coefficients: parsing and checked arithmetic.

use num_traits::{CheckedAdd, CheckedDiv, CheckedMul, Zero};

use crate::{CoreError, Result};

/// An exact fraction with 128-bit numerator and denominator, always reduced.
pub type Rational = num_rational::Ratio<i128>;

/// Builds `num/den` exactly.
///
/// # Errors
/// [`CoreError::ZeroDenominator`] (with index 0) when `den == 0`.
pub fn ratio(num: i128, den: i128) -> Result<Rational> {
    if den == 0 {
        return Err(CoreError::ZeroDenominator { index: 0 });
    }
    Ok(Rational::new(num, den))
}

/// An exact fraction as `f64`: correctly rounded when numerator and
/// denominator are below 2⁵³ (every catalogue coefficient), otherwise within
/// two roundings.
pub fn to_f64(r: Rational) -> f64 {
    *r.numer() as f64 / *r.denom() as f64
}

/// `a + b`, or [`CoreError::Overflow`].
pub(crate) fn add(a: Rational, b: Rational) -> Result<Rational> {
    a.checked_add(&b).ok_or(CoreError::Overflow)
}

/// `a · b`, or [`CoreError::Overflow`].
pub(crate) fn mul(a: Rational, b: Rational) -> Result<Rational> {
    a.checked_mul(&b).ok_or(CoreError::Overflow)
}

/// `a / b`, or [`CoreError::Overflow`] (also for `b = 0`).
/// `s^j / j!` exactly: the term of a Taylor moment at the offset `s`.
///
/// # Errors
/// [`CoreError::Overflow`] when the power or the factorial overflows.
pub(crate) fn power_over_factorial(s: i128, j: usize) -> Result<Rational> {
    let (mut power, mut factorial) = (1i128, 1i128);
    for k in 1..=j as i128 {
        power = power.checked_mul(s).ok_or(CoreError::Overflow)?;
        factorial = factorial.checked_mul(k).ok_or(CoreError::Overflow)?;
    }
    Ok(Rational::new(power, factorial))
}

pub(crate) fn div(a: Rational, b: Rational) -> Result<Rational> {
    if b.is_zero() {
        return Err(CoreError::Overflow);
    }
    a.checked_div(&b).ok_or(CoreError::Overflow)
}

/// Parses one exact number: an integer (`-3`), a fraction (`8/18`, `-5/18`)
/// or a decimal (`0.125`, `-1.5e-2`). Decimals are read exactly
/// (`0.1` is `1/10`, not the nearest `f64`).
///
/// `index` is only used to label errors.
///
/// # Errors
/// [`CoreError::ParseCoefficient`] naming what is wrong,
/// [`CoreError::ZeroDenominator`], or [`CoreError::Overflow`].
pub fn parse_rational(text: &str, index: usize) -> Result<Rational> {
    let text = text.trim();
    let bad = |reason| CoreError::ParseCoefficient { index, reason };
    if text.is_empty() {
        return Err(bad("empty"));
    }
    if let Some((num, den)) = text.split_once('/') {
        let num = parse_decimal(num.trim()).map_err(bad)?;
        let den = parse_decimal(den.trim()).map_err(bad)?;
        if den.is_zero() {
            return Err(CoreError::ZeroDenominator { index });
        }
        return div(num, den);
    }
    parse_decimal(text).map_err(bad)
}

/// Parses `[-+]digits[.digits][e[-+]digits]` exactly.
fn parse_decimal(text: &str) -> core::result::Result<Rational, &'static str> {
    if !text
        .bytes()
        .all(|c| c.is_ascii_digit() || matches!(c, b'+' | b'-' | b'.' | b'e' | b'E'))
    {
        return Err("unexpected character (use integers, decimals or a/b)");
    }
    let (mantissa, exponent) = match text.find(['e', 'E']) {
        Some(at) => {
            let exp: i32 = text[at + 1..].parse().map_err(|_| "malformed exponent")?;
            (&text[..at], exp)
        }
        None => (text, 0),
    };
    let (negative, digits) = match mantissa.as_bytes().first() {
        Some(b'-') => (true, &mantissa[1..]),
        Some(b'+') => (false, &mantissa[1..]),
        _ => (false, mantissa),
    };
    let (int_part, frac_part) = digits.split_once('.').unwrap_or((digits, ""));
    if int_part.is_empty() && frac_part.is_empty() {
        return Err("no digits");
    }
    let mut num: i128 = 0;
    for c in int_part.bytes().chain(frac_part.bytes()) {
        if !c.is_ascii_digit() {
            return Err("unexpected character (use integers, decimals or a/b)");
        }
        num = num
            .checked_mul(10)
            .and_then(|n| n.checked_add(i128::from(c - b'0')))
            .ok_or("too many digits")?;
    }
    let scale = exponent - frac_part.len() as i32;
    if !(-36..=36).contains(&scale) {
        return Err("exponent out of range");
    }
    let pow = 10i128.pow(scale.unsigned_abs());
    let value = if scale >= 0 {
        Rational::from_integer(num.checked_mul(pow).ok_or("too large")?)
    } else {
        Rational::new(num, pow)
    };
    Ok(if negative { -value } else { value })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_fractions_integers_and_decimals_exactly() {
        assert_eq!(parse_rational("8/18", 0).unwrap(), Rational::new(4, 9));
        assert_eq!(parse_rational(" -5/18 ", 0).unwrap(), Rational::new(-5, 18));
        assert_eq!(parse_rational("-3", 0).unwrap(), Rational::from_integer(-3));
        assert_eq!(parse_rational("0.1", 0).unwrap(), Rational::new(1, 10));
        assert_eq!(
            parse_rational("-1.5e-2", 0).unwrap(),
            Rational::new(-3, 200)
        );
        assert_eq!(
            parse_rational("2.5E1", 0).unwrap(),
            Rational::from_integer(25)
        );
        assert_eq!(parse_rational(".5", 0).unwrap(), Rational::new(1, 2));
        assert_eq!(
            parse_rational("1/0.5", 0).unwrap(),
            Rational::from_integer(2)
        );
    }

    #[test]
    fn rejects_garbage_with_typed_errors() {
        for bad in [
            "", "abc", "1/", "/2", "1.2.3", "nan", "inf", "1e", "--1", "1e999",
        ] {
            assert!(
                matches!(
                    parse_rational(bad, 3),
                    Err(CoreError::ParseCoefficient { index: 3, .. })
                ),
                "{bad:?} gave {:?}",
                parse_rational(bad, 3)
            );
        }
        assert_eq!(
            parse_rational("1/0", 2),
            Err(CoreError::ZeroDenominator { index: 2 })
        );
        assert!(parse_rational("99999999999999999999999999999999999999999", 0).is_err());
    }
}

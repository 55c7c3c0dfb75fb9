//! A formula's name, held inline so that a [`super::Formula`] stays `Copy`
//! and heap-free (`no_std`) while taking any name a user gives it.

use core::fmt;
use core::ops::Deref;

use crate::{CoreError, Result};

/// Longest name a formula takes, in bytes of UTF-8.
pub const MAX_NAME_LEN: usize = 32;

/// A formula's short name: a string of at most [`MAX_NAME_LEN`] bytes,
/// stored inline. It dereferences to `&str`.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct FormulaName {
    bytes: [u8; MAX_NAME_LEN],
    len: u8,
}

impl FormulaName {
    /// The name `text`.
    ///
    /// # Errors
    /// [`CoreError::NameTooLong`] when `text` is empty or longer than
    /// [`MAX_NAME_LEN`] bytes.
    pub fn new(text: &str) -> Result<Self> {
        Self::from_literal(text).ok_or(CoreError::NameTooLong {
            len: text.len(),
            max: MAX_NAME_LEN,
        })
    }

    /// The name `text` in a constant, `None` when it does not fit.
    pub const fn from_literal(text: &str) -> Option<Self> {
        let src = text.as_bytes();
        if src.is_empty() || src.len() > MAX_NAME_LEN {
            return None;
        }
        let mut bytes = [0; MAX_NAME_LEN];
        let mut i = 0;
        while i < src.len() {
            bytes[i] = src[i];
            i += 1;
        }
        Some(Self {
            bytes,
            len: src.len() as u8,
        })
    }

    /// The name as a string slice.
    pub fn as_str(&self) -> &str {
        // Built from a whole `&str`, so the bytes are valid UTF-8.
        core::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or("")
    }
}

impl Deref for FormulaName {
    type Target = str;
    fn deref(&self) -> &str {
        self.as_str()
    }
}

impl PartialEq<str> for FormulaName {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

impl PartialEq<&str> for FormulaName {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl fmt::Display for FormulaName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for FormulaName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_long_ones_are_refused() {
        let n = FormulaName::new("my-formula-ü").unwrap();
        assert_eq!(n.as_str(), "my-formula-ü");
        assert_eq!(n, "my-formula-ü");
        assert_eq!(
            FormulaName::new(&"x".repeat(33)),
            Err(CoreError::NameTooLong { len: 33, max: 32 })
        );
        assert!(FormulaName::new("").is_err());
    }
}

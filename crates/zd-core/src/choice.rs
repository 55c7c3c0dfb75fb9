//! Named choices read from text (`"estimated".parse::<Derivative>()`): one
//! case-insensitive lookup and one error, which lists the valid names, for
//! every such enum of the workspace.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// A name that is none of a type's valid names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// What was being named (`"derivative"`).
    pub what: &'static str,
    /// The text given.
    pub given: String,
    /// The names accepted.
    pub valid: Vec<&'static str>,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} \"{}\": expected one of ",
            self.what, self.given
        )?;
        for (i, name) in self.valid.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(name)?;
        }
        Ok(())
    }
}

#[cfg(feature = "std")]
impl std::error::Error for UnknownName {}

/// The value named `text` among `choices` (`(name, value)` pairs), ignoring
/// case and surrounding spaces.
///
/// # Errors
/// [`UnknownName`] listing the names of `choices`.
///
/// # Example
/// ```
/// let v = zd_core::parse_choice("colour", " Red ", &[("red", 1), ("green", 2)]).unwrap();
/// assert_eq!(v, 1);
/// let e = zd_core::parse_choice("colour", "blue", &[("red", 1), ("green", 2)]).unwrap_err();
/// assert_eq!(e.to_string(), "unknown colour \"blue\": expected one of red, green");
/// ```
pub fn parse_choice<T: Copy>(
    what: &'static str,
    text: &str,
    choices: &[(&'static str, T)],
) -> Result<T, UnknownName> {
    let text = text.trim();
    choices
        .iter()
        .find(|(name, _)| name.eq_ignore_ascii_case(text))
        .map(|&(_, value)| value)
        .ok_or_else(|| UnknownName {
            what,
            given: text.into(),
            valid: choices.iter().map(|&(name, _)| name).collect(),
        })
}

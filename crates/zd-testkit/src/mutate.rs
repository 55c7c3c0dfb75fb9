//! Seeded text mutation for the fuzz tests of the loaders (URDF, scenario
//! TOML): edits that delete, duplicate or replace spans, or splice in
//! fragments the parser meets in practice. The property-test versions of the
//! fuzz targets draw edit lists from [`edits`] with a fixed seed
//! ([`crate::seeded_runner`]).

use proptest::prelude::*;

/// One edit of a text (positions and lengths are reduced modulo the text).
#[derive(Debug, Clone)]
pub enum Edit {
    /// Delete up to 63 characters from a position.
    Delete(usize, usize),
    /// Duplicate up to 63 characters in place.
    Duplicate(usize, usize),
    /// Insert a fragment.
    Insert(usize, &'static str),
    /// Replace up to 15 characters by a fragment.
    Replace(usize, usize, &'static str),
}

/// `text` with `edits` applied in order.
pub fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for e in edits {
        let len = s.len().max(1);
        match *e {
            Edit::Delete(a, n) => {
                let a = (a % len).min(s.len());
                let b = (a + n % 64).min(s.len());
                s.drain(a..b);
            }
            Edit::Duplicate(a, n) => {
                let a = (a % len).min(s.len());
                let b = (a + n % 64).min(s.len());
                let piece: Vec<char> = s[a..b].to_vec();
                s.splice(b..b, piece);
            }
            Edit::Insert(a, f) => {
                let at = (a % len).min(s.len());
                s.splice(at..at, f.chars());
            }
            Edit::Replace(a, n, f) => {
                let a = (a % len).min(s.len());
                let b = (a + n % 16).min(s.len());
                s.splice(a..b, f.chars());
            }
        }
    }
    s.into_iter().collect()
}

/// A strategy for one to three edits using `fragments`.
pub fn edits(fragments: &'static [&'static str]) -> impl Strategy<Value = Vec<Edit>> {
    let one = prop_oneof![
        (any::<usize>(), any::<usize>()).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, n)| Edit::Duplicate(a, n)),
        (any::<usize>(), prop::sample::select(fragments)).prop_map(|(a, f)| Edit::Insert(a, f)),
        (
            any::<usize>(),
            any::<usize>(),
            prop::sample::select(fragments)
        )
            .prop_map(|(a, n, f)| Edit::Replace(a, n, f)),
    ];
    prop::collection::vec(one, 1..4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_apply_as_described() {
        let t = "abcdef";
        assert_eq!(apply(t, &[Edit::Delete(1, 2)]), "adef");
        assert_eq!(apply(t, &[Edit::Duplicate(0, 2)]), "ababcdef");
        assert_eq!(apply(t, &[Edit::Insert(9, "X")]), "abcXdef");
        assert_eq!(apply(t, &[Edit::Replace(4, 100, "Z")]), "abcdZ");
        assert_eq!(apply("", &[Edit::Delete(3, 3), Edit::Insert(5, "q")]), "q");
    }
}

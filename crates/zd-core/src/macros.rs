//! Two small code generators the workspace's crates share, so that each
//! settings struct and each named choice is written the same way once.

/// For each `doc, method: field: Type`, a `#[must_use]` builder method of
/// `$ty` that returns the settings with `field` set. Used by the settings
/// of zd-core and zd-control.
#[doc(hidden)]
#[macro_export]
macro_rules! with_setters {
    ($ty:ty { $($(#[$doc:meta])* $method:ident: $field:ident: $t:ty),* $(,)? }) => {
        impl $ty {
            $(
                $(#[$doc])*
                #[must_use]
                pub fn $method(mut self, value: $t) -> Self {
                    self.$field = value;
                    self
                }
            )*
        }
    };
}

/// A choice read from its name: `NAMES` (each value with the names
/// `str::parse` accepts, its own first), `name()`, `FromStr` (ignoring
/// case, [`crate::UnknownName`] listing the names) and `Display`. The type
/// must be `Copy + PartialEq`, and every value must be in the table.
#[doc(hidden)]
#[macro_export]
macro_rules! named_choices {
    ($ty:ty, $what:literal, [$(($name:literal, $value:expr)),+ $(,)?]) => {
        impl $ty {
            /// Each value with the names [`str::parse`] accepts (its own first).
            pub const NAMES: &'static [(&'static str, Self)] = &[$(($name, $value)),+];

            /// Its name, as [`str::parse`] reads it and `Display` prints it.
            pub fn name(self) -> &'static str {
                Self::NAMES
                    .iter()
                    .find(|(_, v)| *v == self)
                    .map_or("", |(n, _)| n)
            }
        }

        impl ::core::str::FromStr for $ty {
            type Err = $crate::UnknownName;
            fn from_str(text: &str) -> ::core::result::Result<Self, Self::Err> {
                $crate::parse_choice($what, text, Self::NAMES)
            }
        }

        impl ::core::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::core::fmt::Formatter<'_>) -> ::core::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

//! Serde for the path types (feature `serde`): each is written as its
//! [`PathSpec`], the one written form of a path, and read back through the
//! same typed reader a scenario's `[path]` table uses, so that what is read
//! is validated like what is built.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::spec::{PathOrigin, PathSpec};
use super::{CylinderRose, Line, Lissajous, Ring, RingCurve, Waypoints};
use crate::error::Result;

/// Serialize and Deserialize of `$ty` (kind `$kind`) through [`PathSpec`]
/// and its reader `$read`.
macro_rules! through_spec {
    ([$($generics:tt)*] $ty:ty, $kind:expr, $read:expr) => {
        impl<$($generics)*> Serialize for $ty {
            fn serialize<S: Serializer>(&self, serializer: S) -> core::result::Result<S::Ok, S::Error> {
                PathSpec::from(self).serialize(serializer)
            }
        }

        impl<'de, $($generics)*> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> core::result::Result<Self, D::Error> {
                let mut spec = PathSpec::deserialize(deserializer)?;
                let kind: &str = $kind;
                if spec.kind.is_empty() {
                    spec.kind = kind.into();
                } else if spec.kind != kind {
                    return Err(D::Error::custom(format!(
                        "path.kind: {:?} where a {kind:?} path is read",
                        spec.kind
                    )));
                }
                let read: fn(&PathSpec) -> Result<Self> = $read;
                read(&spec).map_err(D::Error::custom)
            }
        }
    };
}

through_spec!([C: RingCurve] Ring<C>, C::NAME, |s| s.ring::<C>(PathOrigin::none()));
through_spec!([] Lissajous, "lissajous", |s| s.lissajous(PathOrigin::none()));
through_spec!([] Line, "line", |s| s.line(PathOrigin::none()));
through_spec!([] Waypoints, "waypoints", |s| s.waypoints(PathOrigin::none()));
through_spec!([] CylinderRose, "cylinder-rose", PathSpec::rose);

//! The one written form of a geometry: what a scenario's `[geometry]`
//! table, a geometry file, a Python dict and the serde form of
//! [`StewartGeometry`] all hold, read through one check.

use nalgebra::Vector3;

use super::StewartGeometry;
use crate::error::{KinematicsError, Result};

/// A geometry as plain numbers: `base_anchors` and `platform_anchors` (six
/// `[x, y, z]` each, m, in the base and platform frames; one left out is
/// the paper's) and `leg_limits` (`[min, max]`, m). [`GeometrySpec::build`]
/// checks it; errors name the key (`base_anchors[2]: needs [x, y, z], got 2
/// values`).
///
/// ```
/// use zd_kinematics::stewart::{GeometrySpec, StewartGeometry};
/// let spec = GeometrySpec { leg_limits: Some(vec![0.9, 1.6]), ..GeometrySpec::default() };
/// let g = spec.build().unwrap();
/// assert_eq!(g.base_anchors(), StewartGeometry::default().base_anchors());
/// let short = GeometrySpec { base_anchors: Some(vec![vec![0.0; 3]; 2]), ..GeometrySpec::default() };
/// assert_eq!(short.build().unwrap_err().to_string(), "base_anchors: needs 6 anchors, got 2");
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct GeometrySpec {
    /// Six base anchors `[x, y, z]` (base frame, m).
    #[cfg_attr(feature = "serde", serde(default, alias = "base"))]
    pub base_anchors: Option<Vec<Vec<f64>>>,
    /// Six platform anchors `[x, y, z]` (platform frame, m).
    #[cfg_attr(feature = "serde", serde(default, alias = "platform"))]
    pub platform_anchors: Option<Vec<Vec<f64>>>,
    /// `[min, max]` leg length (m).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub leg_limits: Option<Vec<f64>>,
}

impl GeometrySpec {
    /// The geometry these numbers describe.
    ///
    /// # Errors
    /// [`KinematicsError::Geometry`] naming the key: a wrong count of
    /// anchors or coordinates, a value that is not finite, anchors on one
    /// line, leg limits that are not `0 <= min < max`.
    pub fn build(&self) -> Result<StewartGeometry> {
        let paper = StewartGeometry::default();
        let base = anchors("base_anchors", &self.base_anchors, paper.base_anchors())?;
        let platform = anchors(
            "platform_anchors",
            &self.platform_anchors,
            paper.platform_anchors(),
        )?;
        let g = StewartGeometry::new(base, platform).map_err(|e| invalid("anchors", e))?;
        match self.leg_limits.as_deref() {
            None => Ok(g),
            Some(&[min, max]) => g
                .with_leg_limits(min, max)
                .map_err(|e| invalid("leg_limits", e)),
            Some(l) => Err(invalid(
                "leg_limits",
                format!("needs [min, max], got {} values", l.len()),
            )),
        }
    }
}

impl From<&StewartGeometry> for GeometrySpec {
    fn from(g: &StewartGeometry) -> Self {
        let list =
            |set: &[Vector3<f64>; 6]| Some(set.iter().map(|a| a.as_slice().to_vec()).collect());
        Self {
            base_anchors: list(g.base_anchors()),
            platform_anchors: list(g.platform_anchors()),
            leg_limits: g.leg_limits().map(|l| vec![l.min, l.max]),
        }
    }
}

impl From<StewartGeometry> for GeometrySpec {
    fn from(g: StewartGeometry) -> Self {
        Self::from(&g)
    }
}

impl TryFrom<GeometrySpec> for StewartGeometry {
    type Error = KinematicsError;
    fn try_from(spec: GeometrySpec) -> Result<Self> {
        spec.build()
    }
}

/// Six anchors from `given`, or `fallback` when none is given.
fn anchors(
    key: &str,
    given: &Option<Vec<Vec<f64>>>,
    fallback: &[Vector3<f64>; 6],
) -> Result<[Vector3<f64>; 6]> {
    let Some(given) = given else {
        return Ok(*fallback);
    };
    if given.len() != 6 {
        return Err(invalid(
            key,
            format!("needs 6 anchors, got {}", given.len()),
        ));
    }
    let mut out = [Vector3::zeros(); 6];
    for (i, (a, o)) in given.iter().zip(&mut out).enumerate() {
        let at = || format!("{key}[{i}]");
        let &[x, y, z] = a.as_slice() else {
            return Err(invalid(
                at(),
                format!("needs [x, y, z], got {} values", a.len()),
            ));
        };
        if a.iter().any(|v| !v.is_finite()) {
            return Err(invalid(at(), "not finite"));
        }
        *o = Vector3::new(x, y, z);
    }
    Ok(out)
}

fn invalid(key: impl Into<String>, reason: impl ToString) -> KinematicsError {
    KinematicsError::Geometry {
        key: key.into(),
        reason: reason.to_string(),
    }
}

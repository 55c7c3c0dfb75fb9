//! The one written form of a path: what a scenario's `[path]` table holds
//! and what every path type's serde form is, built through one reader.

use std::path::Path;

use nalgebra::Vector3;

use super::{CylinderRose, DesiredPath, Line, Lissajous, Ring, RingCurve, Waypoints};
use crate::error::{ControlError, Result};

/// The kinds of path a [`PathSpec`] can describe.
pub const PATH_KINDS: &str = "circle, clover, lissajous, line, waypoints, cylinder-rose";

/// A path as plain numbers, its `kind` and that kind's keys. Read by
/// [`PathSpec::curve`] (any kind) or by the typed readers the path types'
/// serde forms use; errors name the key (`path.radius: required for kind =
/// "circle"`).
///
/// ```
/// use zd_control::path::{DesiredPath, PathOrigin, PathSpec};
/// let spec = PathSpec { kind: "circle".into(), radius: Some(0.05), period: Some(4.0), ..PathSpec::default() };
/// let start = nalgebra::Vector3::new(0.3, 0.0, 0.5);
/// let path = spec.curve(PathOrigin::at(start)).unwrap();
/// assert!((path.sample(0.0).position - start).norm() < 1e-15);
/// let e = PathSpec { period: None, ..spec }.curve(PathOrigin::at(start)).err().unwrap();
/// assert_eq!(e.to_string(), "path.period: required for kind = \"circle\"");
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct PathSpec {
    /// `circle`, `clover`, `lissajous`, `line`, `waypoints` or
    /// `cylinder-rose` (a path type's own serde form may leave it out).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "String::is_empty"))]
    pub kind: String,
    /// Circle, clover and cylinder-rose size (m).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub radius: Option<f64>,
    /// Period of circle, clover, Lissajous (s).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub period: Option<f64>,
    /// Centre `[x, y]` or `[x, y, z]`; absent: chosen so that r_d(0) is the
    /// origin's start.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub center: Option<Vec<f64>>,
    /// Lissajous amplitudes `[a_x, a_y]` (m).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub amplitude: Option<Vec<f64>>,
    /// Lissajous frequencies `[f_x, f_y]` (per period).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub frequency: Option<Vec<f64>>,
    /// Lissajous phase of x (rad), default 0.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub phase: Option<f64>,
    /// Line start point; absent: the origin's start.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub start: Option<Vec<f64>>,
    /// Line end point.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub end: Option<Vec<f64>>,
    /// Line travel time (s).
    #[cfg_attr(
        feature = "serde",
        serde(alias = "duration", skip_serializing_if = "Option::is_none")
    )]
    pub time: Option<f64>,
    /// Waypoints CSV file (`t,x,y[,z]` rows), relative to the origin's folder.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub file: Option<String>,
    /// Waypoints given in place of a file: their times (s) ...
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub times: Option<Vec<f64>>,
    /// ... and their points `[x, y, z]`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub points: Option<Vec<Vec<f64>>>,
    /// Waypoints given in place: 2 when z is not part of the path, default 3.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub dimension: Option<usize>,
    /// Cylinder rose: angular speed ω (rad/s), default 0.6.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub speed: Option<f64>,
    /// Cylinder rose: petal factor k, default 2.5.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub petals: Option<f64>,
    /// Cylinder rose: base height z₀ (m), default 1.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub height: Option<f64>,
    /// Pose tasks: held orientation as roll, pitch, yaw (rad); default: the
    /// tip's start orientation (read by the scenario, not by the curve).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub rpy: Option<Vec<f64>>,
}

/// What a written path is anchored to.
#[derive(Clone, Copy, Debug)]
pub struct PathOrigin<'a> {
    /// The tip's start: a curve without `center` passes through it, a line
    /// without `start` begins at it. `None`: both must be given.
    pub start: Option<Vector3<f64>>,
    /// A planar task: points may be `[x, y]`, and the start's z is dropped.
    pub planar: bool,
    /// The folder a waypoints `file` is relative to.
    pub dir: &'a Path,
}

impl PathOrigin<'static> {
    /// Through `start`, 3-D, files relative to the working folder.
    pub fn at(start: Vector3<f64>) -> Self {
        Self {
            start: Some(start),
            ..Self::none()
        }
    }

    /// No start: centres and line starts must be written.
    pub fn none() -> Self {
        Self {
            start: None,
            planar: false,
            dir: Path::new(""),
        }
    }
}

impl PathSpec {
    /// The curve of any kind this describes.
    ///
    /// # Errors
    /// [`ControlError::PathKey`] naming a missing or malformed key or an
    /// unknown kind; the path's own errors for values out of its domain.
    pub fn curve(&self, origin: PathOrigin<'_>) -> Result<Box<dyn DesiredPath>> {
        self.only_own_keys()?;
        Ok(match self.kind.as_str() {
            "circle" => Box::new(self.ring::<super::CircleCurve>(origin)?),
            "clover" => Box::new(self.ring::<super::CloverCurve>(origin)?),
            "lissajous" => Box::new(self.lissajous(origin)?),
            "line" => Box::new(self.line(origin)?),
            "waypoints" => Box::new(self.waypoints(origin)?),
            "cylinder-rose" => Box::new(self.rose()?),
            "" => return Err(key("kind", format!("required, one of {PATH_KINDS}"))),
            other => return Err(key("kind", format!("{other:?} is not one of {PATH_KINDS}"))),
        })
    }

    /// The keys given, by name (`kind` and `rpy`, which every kind takes,
    /// left out).
    fn given_keys(&self) -> [(&'static str, bool); 16] {
        [
            ("radius", self.radius.is_some()),
            ("period", self.period.is_some()),
            ("center", self.center.is_some()),
            ("amplitude", self.amplitude.is_some()),
            ("frequency", self.frequency.is_some()),
            ("phase", self.phase.is_some()),
            ("start", self.start.is_some()),
            ("end", self.end.is_some()),
            ("time", self.time.is_some()),
            ("file", self.file.is_some()),
            ("times", self.times.is_some()),
            ("points", self.points.is_some()),
            ("dimension", self.dimension.is_some()),
            ("speed", self.speed.is_some()),
            ("petals", self.petals.is_some()),
            ("height", self.height.is_some()),
        ]
    }

    /// A key the kind does not read is refused, naming the keys it does:
    /// `path.amplitude: not a key of kind = "circle" (its keys: radius,
    /// period, center)`.
    fn only_own_keys(&self) -> Result<()> {
        let own: &[&str] = match self.kind.as_str() {
            "circle" | "clover" => &["radius", "period", "center"],
            "lissajous" => &["amplitude", "frequency", "phase", "period", "center"],
            "line" => &["start", "end", "time"],
            "waypoints" => &["file", "times", "points", "dimension"],
            "cylinder-rose" => &["speed", "radius", "petals", "height"],
            _ => return Ok(()),
        };
        match self
            .given_keys()
            .iter()
            .find(|(k, given)| *given && !own.contains(k))
        {
            Some((k, _)) => Err(key(
                k,
                format!(
                    "not a key of kind = {:?} (its keys: {}, and rpy for a pose task)",
                    self.kind,
                    own.join(", ")
                ),
            )),
            None => Ok(()),
        }
    }

    /// A circle or clover (`C`).
    ///
    /// # Errors
    /// As [`PathSpec::curve`].
    pub fn ring<C: RingCurve>(&self, origin: PathOrigin<'_>) -> Result<Ring<C>> {
        let (r, t) = (
            self.need("radius", self.radius)?,
            self.need("period", self.period)?,
        );
        match self.center(origin)? {
            Some(c) => Ring::new(c, r, t),
            None => Ring::through(self.start_of(origin, "center")?, r, t),
        }
    }

    /// A Lissajous figure.
    ///
    /// # Errors
    /// As [`PathSpec::curve`].
    pub fn lissajous(&self, origin: PathOrigin<'_>) -> Result<Lissajous> {
        let a = self.pair("amplitude", &self.amplitude)?;
        let f = self.pair("frequency", &self.frequency)?;
        let (phase, t) = (self.phase.unwrap_or(0.0), self.need("period", self.period)?);
        match self.center(origin)? {
            Some(c) => Lissajous::new(c, a, f, phase, t),
            None => Lissajous::through(self.start_of(origin, "center")?, a, f, phase, t),
        }
    }

    /// A straight line with quintic timing.
    ///
    /// # Errors
    /// As [`PathSpec::curve`].
    pub fn line(&self, origin: PathOrigin<'_>) -> Result<Line> {
        let start = match &self.start {
            Some(s) => point("start", s, origin.planar)?,
            None => self.start_of(origin, "start")?,
        };
        let end = self
            .end
            .as_deref()
            .ok_or_else(|| self.required("end"))
            .and_then(|e| point("end", e, origin.planar))?;
        Line::new(start, end, self.need("time", self.time)?)
    }

    /// Waypoints, from `file` or from `times` and `points`.
    ///
    /// # Errors
    /// As [`PathSpec::curve`]; the file's errors name it and its line.
    pub fn waypoints(&self, origin: PathOrigin<'_>) -> Result<Waypoints> {
        self.only_own_keys()?;
        match (&self.file, &self.times, &self.points) {
            (Some(file), None, None) => Waypoints::from_csv_file(&origin.dir.join(file)),
            (None, Some(times), Some(points)) => {
                let dimension = self.dimension.unwrap_or(3);
                if !(2..=3).contains(&dimension) {
                    return Err(key("dimension", format!("{dimension} is neither 2 nor 3")));
                }
                let points = points
                    .iter()
                    .enumerate()
                    .map(|(i, p)| point(&format!("points[{i}]"), p, dimension == 2))
                    .collect::<Result<Vec<_>>>()?;
                Waypoints::with_dimension(times.clone(), points, dimension)
            }
            (None, None, None) => Err(key(
                "file",
                "give either file or times and points for kind = \"waypoints\"",
            )),
            (Some(_), _, _) => Err(key(
                "file",
                "give either file or times and points for kind = \"waypoints\", not both",
            )),
            (None, None, Some(_)) => {
                Err(key("times", "required with points: one time (s) per point"))
            }
            (None, Some(_), None) => Err(key("points", "required with times: one point per time")),
        }
    }

    /// The cylinder rose of Example 2 (docs/tracking.md), its defaults for
    /// the keys left out.
    ///
    /// # Errors
    /// As [`PathSpec::curve`].
    pub fn rose(&self) -> Result<CylinderRose> {
        CylinderRose::new(
            self.speed.unwrap_or(0.6),
            self.radius.unwrap_or(0.2),
            self.petals.unwrap_or(2.5),
            self.height.unwrap_or(1.0),
        )
    }

    /// The written centre, if any.
    fn center(&self, origin: PathOrigin<'_>) -> Result<Option<Vector3<f64>>> {
        self.center
            .as_deref()
            .map(|c| point("center", c, origin.planar))
            .transpose()
    }

    /// The origin's start (its z dropped for a planar task), which `field`
    /// stands in for.
    fn start_of(&self, origin: PathOrigin<'_>, field: &str) -> Result<Vector3<f64>> {
        let start = origin.start.ok_or_else(|| self.required(field))?;
        Ok(if origin.planar {
            Vector3::new(start.x, start.y, 0.0)
        } else {
            start
        })
    }

    fn need(&self, field: &str, v: Option<f64>) -> Result<f64> {
        v.ok_or_else(|| self.required(field))
    }

    fn pair(&self, field: &str, v: &Option<Vec<f64>>) -> Result<[f64; 2]> {
        match v.as_deref() {
            Some(&[a, b]) => Ok([a, b]),
            Some(v) => Err(key(field, format!("needs 2 values, got {}", v.len()))),
            None => Err(self.required(field)),
        }
    }

    fn required(&self, field: &str) -> ControlError {
        match self.kind.as_str() {
            "" => key(field, "required"),
            kind => key(field, format!("required for kind = {kind:?}")),
        }
    }
}

/// A point of 3 values (2 or 3 for a planar task, z = 0 when left out).
fn point(field: &str, v: &[f64], planar: bool) -> Result<Vector3<f64>> {
    let z = match (v, planar) {
        (&[_, _, z], _) => z,
        (&[_, _], true) => 0.0,
        _ => {
            let want = if planar { "2 or 3" } else { "3" };
            return Err(key(field, format!("needs {want} values, got {}", v.len())));
        }
    };
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(key(&format!("{field}[{i}]"), "not finite"));
    }
    Ok(Vector3::new(v[0], v[1], z))
}

fn key(field: &str, reason: impl Into<String>) -> ControlError {
    ControlError::PathKey {
        key: field.into(),
        reason: reason.into(),
    }
}

impl<C: RingCurve> From<&Ring<C>> for PathSpec {
    fn from(r: &Ring<C>) -> Self {
        Self {
            kind: C::NAME.into(),
            center: Some(r.center.as_slice().to_vec()),
            radius: Some(r.radius),
            period: Some(r.period),
            ..Self::default()
        }
    }
}

impl From<&Lissajous> for PathSpec {
    fn from(l: &Lissajous) -> Self {
        Self {
            kind: "lissajous".into(),
            center: Some(l.center.as_slice().to_vec()),
            amplitude: Some(l.amplitude.to_vec()),
            frequency: Some(l.frequency.to_vec()),
            phase: Some(l.phase),
            period: Some(l.period),
            ..Self::default()
        }
    }
}

impl From<&Line> for PathSpec {
    fn from(l: &Line) -> Self {
        Self {
            kind: "line".into(),
            start: Some(l.start.as_slice().to_vec()),
            end: Some(l.end.as_slice().to_vec()),
            time: Some(l.duration),
            ..Self::default()
        }
    }
}

impl From<&Waypoints> for PathSpec {
    fn from(w: &Waypoints) -> Self {
        Self {
            kind: "waypoints".into(),
            times: Some(w.times.clone()),
            points: Some(w.points.iter().map(|p| p.as_slice().to_vec()).collect()),
            dimension: Some(w.dimension),
            ..Self::default()
        }
    }
}

impl From<&CylinderRose> for PathSpec {
    fn from(c: &CylinderRose) -> Self {
        Self {
            kind: "cylinder-rose".into(),
            speed: Some(c.speed),
            radius: Some(c.radius),
            petals: Some(c.petals),
            height: Some(c.height),
            ..Self::default()
        }
    }
}

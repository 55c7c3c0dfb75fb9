//! A path through time-stamped waypoints (natural cubic spline).

use nalgebra::Vector3;

use super::{DesiredPath, PathSample};
use crate::{ControlError, Result};

/// A natural cubic spline through `(t_i, p_i)`, held at the end points
/// outside `[t_0, t_last]`. Its velocity is the spline's derivative, but
/// [`DesiredPath::velocity_known`] is false: a path made from samples is
/// tracked with the derivative estimated, unless the user says otherwise.
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoints {
    pub(super) times: Vec<f64>,
    pub(super) points: Vec<Vector3<f64>>,
    /// Second derivatives at the knots.
    pub(super) m: Vec<Vector3<f64>>,
    /// 2 for `t,x,y` rows, 3 for `t,x,y,z`.
    pub(super) dimension: usize,
}

impl Waypoints {
    /// A spline through the given waypoints (3-D).
    ///
    /// # Errors
    /// [`ControlError::Path`] for fewer than two points, non-finite values or
    /// times that do not strictly increase (naming the waypoint, from 1).
    pub fn new(times: Vec<f64>, points: Vec<Vector3<f64>>) -> Result<Self> {
        Self::with_dimension(times, points, 3)
    }

    /// As [`Waypoints::new`], for a path of `dimension` 2 (the points' z is
    /// not part of it) or 3.
    ///
    /// # Errors
    /// As [`Waypoints::new`].
    pub(crate) fn with_dimension(
        times: Vec<f64>,
        points: Vec<Vector3<f64>>,
        dimension: usize,
    ) -> Result<Self> {
        if times.len() != points.len() {
            return Err(ControlError::Path {
                reason: format!("{} times but {} points", times.len(), points.len()),
            });
        }
        let labels: Vec<String> = (1..=times.len()).map(|i| format!("waypoint {i}")).collect();
        Self::checked(times, points, dimension, &labels)
    }

    /// Parses CSV rows `t,x,y` or `t,x,y,z`, every row with the same number
    /// of columns (an optional header line, `#` comments and blank lines are
    /// skipped). Errors name the line of the text, counted from 1 with every
    /// line included.
    ///
    /// # Errors
    /// [`ControlError::Path`] naming the line of a malformed row, a row whose
    /// column count differs from the first row's, or as [`Waypoints::new`].
    pub fn from_csv(text: &str) -> Result<Self> {
        let (mut times, mut points, mut labels) = (Vec::new(), Vec::new(), Vec::new());
        let mut columns: Option<(usize, usize)> = None;
        // Only the first row that is not blank or a comment may be a header.
        let mut first = true;
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let may_be_header = std::mem::replace(&mut first, false);
            let Some(values) = parse_row(line, n + 1, may_be_header)? else {
                continue;
            };
            match columns {
                None => columns = Some((values.len(), n + 1)),
                Some((c, first)) if c != values.len() => {
                    return Err(ControlError::Path {
                        reason: format!(
                            "CSV line {}: {} columns, but line {first} has {c}; every row needs the same columns",
                            n + 1,
                            values.len()
                        ),
                    })
                }
                Some(_) => {}
            }
            times.push(values[0]);
            points.push(Vector3::new(
                values[1],
                values[2],
                values.get(3).copied().unwrap_or(0.0),
            ));
            labels.push(format!("CSV line {}", n + 1));
        }
        let dimension = columns.map_or(3, |(c, _)| c - 1);
        Self::checked(times, points, dimension, &labels)
    }

    /// Reads [`Waypoints::from_csv`] from a file.
    ///
    /// # Errors
    /// [`ControlError::Path`] when the file cannot be read or is larger than
    /// [`zd_core::FileCap::WAYPOINTS`] (256 MiB), else as [`Waypoints::from_csv`].
    pub fn from_csv_file(path: &std::path::Path) -> Result<Self> {
        let shown = path.display().to_string().escape_debug().to_string();
        let text = zd_core::read_text(path, zd_core::FileCap::WAYPOINTS).map_err(|e| {
            ControlError::Path {
                reason: e.to_string(),
            }
        })?;
        Self::from_csv(&text).map_err(|e| match e {
            ControlError::Path { reason } => ControlError::Path {
                reason: format!("{shown}: {reason}"),
            },
            other => other,
        })
    }

    /// Time of the first and last waypoint.
    pub fn time_range(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    /// 2 when the rows gave `t,x,y` (z is 0), 3 for `t,x,y,z`.
    pub fn dimension(&self) -> usize {
        self.dimension
    }

    /// Validates the rows (`labels` name them in messages) and builds the spline.
    fn checked(
        times: Vec<f64>,
        points: Vec<Vector3<f64>>,
        dimension: usize,
        labels: &[String],
    ) -> Result<Self> {
        let bad = |reason: String| ControlError::Path { reason };
        if times.len() < 2 {
            return Err(bad(format!(
                "waypoints need at least 2 rows, got {}",
                times.len()
            )));
        }
        for (i, (t, p)) in times.iter().zip(&points).enumerate() {
            if !t.is_finite() || p.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!("{} has a non-finite value", labels[i])));
            }
            if i > 0 && *t <= times[i - 1] {
                return Err(bad(format!(
                    "{}: time {t} does not increase (previous {})",
                    labels[i],
                    times[i - 1]
                )));
            }
        }
        let m = natural_spline_moments(&times, &points);
        Ok(Self {
            times,
            points,
            m,
            dimension,
        })
    }
}

/// One CSV row as numbers; `Ok(None)` for a header (allowed as the first row).
fn parse_row(line: &str, number: usize, may_be_header: bool) -> Result<Option<Vec<f64>>> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    let parsed: std::result::Result<Vec<f64>, _> =
        fields.iter().map(|f| f.parse::<f64>()).collect();
    let values = match parsed {
        Ok(v) => v,
        Err(_) if may_be_header && fields.iter().any(|f| f.chars().any(char::is_alphabetic)) => {
            return Ok(None)
        }
        Err(_) => {
            return Err(ControlError::Path {
                reason: format!("CSV line {number}: expected numbers t,x,y[,z], got {line:?}"),
            })
        }
    };
    if values.len() != 3 && values.len() != 4 {
        return Err(ControlError::Path {
            reason: format!(
                "CSV line {number}: expected 3 or 4 columns (t,x,y[,z]), got {}",
                values.len()
            ),
        });
    }
    Ok(Some(values))
}

/// Second derivatives of the natural cubic spline (Thomas algorithm).
fn natural_spline_moments(t: &[f64], p: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = t.len();
    let mut m = vec![Vector3::zeros(); n];
    if n < 3 {
        return m;
    }
    let mut c = vec![0.0; n];
    let mut d = vec![Vector3::zeros(); n];
    for i in 1..n - 1 {
        let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        let a = h0;
        let b = 2.0 * (h0 + h1);
        let cc = h1;
        let rhs = 6.0 * ((p[i + 1] - p[i]) / h1 - (p[i] - p[i - 1]) / h0);
        let denom = b - a * c[i - 1];
        c[i] = cc / denom;
        d[i] = (rhs - a * d[i - 1]) / denom;
    }
    for i in (1..n - 1).rev() {
        m[i] = d[i] - c[i] * m[i + 1];
    }
    m
}

impl DesiredPath for Waypoints {
    fn sample(&self, t: f64) -> PathSample {
        let (t0, t1) = self.time_range();
        if t <= t0 {
            return PathSample::translational(self.points[0], Vector3::zeros())
                .with_velocity_unknown();
        }
        if t >= t1 {
            return PathSample::translational(self.points[self.points.len() - 1], Vector3::zeros())
                .with_velocity_unknown();
        }
        let i = self
            .times
            .partition_point(|&x| x <= t)
            .saturating_sub(1)
            .min(self.times.len() - 2);
        let h = self.times[i + 1] - self.times[i];
        let (a, b) = ((self.times[i + 1] - t) / h, (t - self.times[i]) / h);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let (p0, p1) = (self.points[i], self.points[i + 1]);
        let pos = a * p0 + b * p1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6.0);
        let vel = (p1 - p0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * (h / 6.0);
        PathSample::translational(pos, vel).with_velocity_unknown()
    }
    fn name(&self) -> &str {
        "waypoints"
    }
    fn velocity_known(&self) -> bool {
        false
    }
    /// The diagonal of the waypoints' bounding box.
    fn size(&self) -> Option<f64> {
        let (lo, hi) = self.points.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        Some(super::diagonal(&lo, &hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn spline_interpolates_and_differentiates() {
        let w = Waypoints::from_csv("t,x,y,z\n0,0,0,0\n1,1,2,0\n# comment\n2,0,3,1\n3.5,-1,1,1\n")
            .unwrap();
        assert!(!w.velocity_known());
        assert_relative_eq!(
            w.sample(1.0).position,
            Vector3::new(1.0, 2.0, 0.0),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            w.sample(3.5).position,
            Vector3::new(-1.0, 1.0, 1.0),
            epsilon = 1e-14
        );
        super::super::tests::check_velocity(&w, &[0.3, 1.2, 2.9]);
        // Reproduces a straight line exactly.
        let l = Waypoints::from_csv("0,0,0\n1,1,1\n2,2,2\n").unwrap();
        assert_relative_eq!(
            l.sample(1.5).position,
            Vector3::new(1.5, 1.5, 0.0),
            epsilon = 1e-14
        );
    }

    #[test]
    fn malformed_csv_names_the_line() {
        let e = Waypoints::from_csv("0,0,0\n1,x,1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2"), "{e}");
        let e = Waypoints::from_csv("0,0,0\n1,1\n").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("columns"), "{e}");
        let e = Waypoints::from_csv("0,0,0\n0,1,1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("does not increase"), "{e}");
        assert!(Waypoints::from_csv("0,0,0\n").is_err());
        assert!(Waypoints::from_csv("0,0,0\n1,nan,0\n").is_err());
        assert!(Waypoints::from_csv("").is_err());
    }

    #[test]
    fn rows_keep_one_shape_and_errors_count_every_line() {
        // A row without z after rows with it: named by its line (comments count).
        let e = Waypoints::from_csv("t,x,y,z\n# c\n0,0,0,0\n1,1,1\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("CSV line 4") && e.contains("line 3 has 4"),
            "{e}"
        );
        // Time errors name the line, not the row index.
        let e = Waypoints::from_csv("t,x,y\n\n0,0,0\n# c\n0,1,1\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("CSV line 5") && e.contains("does not increase"),
            "{e}"
        );
        let e = Waypoints::from_csv("0,0,0\n1,inf,0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("CSV line 2"), "{e}");
        assert_eq!(
            Waypoints::from_csv("0,0,0\n1,1,1\n").unwrap().dimension(),
            2
        );
        let w = Waypoints::from_csv("0,0,0,0\n1,3,4,12\n").unwrap();
        assert_eq!(w.dimension(), 3);
        assert_relative_eq!(w.size().unwrap(), 13.0);
    }

    /// /dev/zero has no end: read to the waypoint CSV's cap of 256 MiB and
    /// refused, not read until memory runs out.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_csv_without_end_is_refused_at_its_cap() {
        let e = Waypoints::from_csv_file(std::path::Path::new("/dev/zero")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "path: /dev/zero is larger than the 256 MiB a waypoint CSV may be"
        );
    }
}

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
    times: Vec<f64>,
    points: Vec<Vector3<f64>>,
    /// Second derivatives at the knots.
    m: Vec<Vector3<f64>>,
}

impl Waypoints {
    /// A spline through the given waypoints.
    ///
    /// # Errors
    /// [`ControlError::Path`] for fewer than two points, non-finite values or
    /// times that do not strictly increase (naming the index).
    pub fn new(times: Vec<f64>, points: Vec<Vector3<f64>>) -> Result<Self> {
        let bad = |reason: String| ControlError::Path { reason };
        if times.len() != points.len() {
            return Err(bad(format!(
                "{} times but {} points",
                times.len(),
                points.len()
            )));
        }
        if times.len() < 2 {
            return Err(bad("waypoints need at least 2 rows".into()));
        }
        for (i, (t, p)) in times.iter().zip(&points).enumerate() {
            if !t.is_finite() || p.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!("waypoint {} has a non-finite value", i + 1)));
            }
            if i > 0 && *t <= times[i - 1] {
                return Err(bad(format!(
                    "waypoint {}: time {t} does not increase (previous {})",
                    i + 1,
                    times[i - 1]
                )));
            }
        }
        let m = natural_spline_moments(&times, &points);
        Ok(Self { times, points, m })
    }

    /// Parses CSV rows `t,x,y[,z]` (an optional header line, `#` comments and
    /// blank lines are skipped).
    ///
    /// # Errors
    /// [`ControlError::Path`] naming the line of a malformed row, else as [`Waypoints::new`].
    pub fn from_csv(text: &str) -> Result<Self> {
        let mut times = Vec::new();
        let mut points = Vec::new();
        let mut header_seen = false;
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let parsed: std::result::Result<Vec<f64>, _> =
                fields.iter().map(|f| f.parse::<f64>()).collect();
            let values = match parsed {
                Ok(v) => v,
                Err(_)
                    if times.is_empty()
                        && !header_seen
                        && fields.iter().any(|f| f.chars().any(char::is_alphabetic)) =>
                {
                    header_seen = true;
                    continue;
                }
                Err(_) => {
                    return Err(ControlError::Path {
                        reason: format!(
                            "CSV line {}: expected numbers t,x,y[,z], got {line:?}",
                            n + 1
                        ),
                    })
                }
            };
            if values.len() != 3 && values.len() != 4 {
                return Err(ControlError::Path {
                    reason: format!(
                        "CSV line {}: expected 3 or 4 columns (t,x,y[,z]), got {}",
                        n + 1,
                        values.len()
                    ),
                });
            }
            times.push(values[0]);
            points.push(Vector3::new(
                values[1],
                values[2],
                values.get(3).copied().unwrap_or(0.0),
            ));
        }
        Self::new(times, points)
    }

    /// Reads [`Waypoints::from_csv`] from a file.
    ///
    /// # Errors
    /// [`ControlError::Path`] when the file cannot be read, else as [`Waypoints::from_csv`].
    pub fn from_csv_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| ControlError::Path {
            reason: format!(
                "cannot read {}: {e}",
                path.display().to_string().escape_debug()
            ),
        })?;
        Self::from_csv(&text)
    }

    /// Time of the first and last waypoint.
    pub fn time_range(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }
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
            return PathSample::translational(self.points[0], Vector3::zeros());
        }
        if t >= t1 {
            return PathSample::translational(self.points[self.points.len() - 1], Vector3::zeros());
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
        PathSample::translational(pos, vel)
    }
    fn name(&self) -> &str {
        "waypoints"
    }
    fn velocity_known(&self) -> bool {
        false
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
}

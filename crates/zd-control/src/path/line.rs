//! A straight line with smooth quintic timing.

use nalgebra::Vector3;

use super::{check_positive_param, check_vec3, DesiredPath, PathSample};
use crate::Result;

/// From `start` to `end` in `duration` seconds with the quintic timing
/// `σ(u) = 10u³ − 15u⁴ + 6u⁵` (zero velocity and acceleration at both ends),
/// held at `end` afterwards and at `start` before `t = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub(super) start: Vector3<f64>,
    pub(super) end: Vector3<f64>,
    pub(super) duration: f64,
}

impl Line {
    /// A line from `start` to `end`.
    ///
    /// # Errors
    /// [`crate::ControlError::Path`] for non-finite ends or a non-positive duration.
    pub fn new(start: Vector3<f64>, end: Vector3<f64>, duration: f64) -> Result<Self> {
        check_vec3("start", &start)?;
        check_vec3("end", &end)?;
        check_positive_param("duration", duration)?;
        Ok(Self {
            start,
            end,
            duration,
        })
    }
}

impl DesiredPath for Line {
    fn sample(&self, t: f64) -> PathSample {
        let u = (t / self.duration).clamp(0.0, 1.0);
        let sigma = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let dsigma = if (0.0..=1.0).contains(&(t / self.duration)) {
            30.0 * u * u * (1.0 - u) * (1.0 - u) / self.duration
        } else {
            0.0
        };
        let d = self.end - self.start;
        PathSample::translational(self.start + sigma * d, dsigma * d)
    }
    fn name(&self) -> &str {
        "line"
    }
    /// The line's length.
    fn size(&self) -> Option<f64> {
        Some((self.end - self.start).norm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn quintic_line_ends_at_rest() {
        let l = Line::new(Vector3::zeros(), Vector3::new(1.0, 2.0, 3.0), 2.0).unwrap();
        assert_relative_eq!(l.sample(0.0).position, Vector3::zeros());
        assert_relative_eq!(l.sample(2.0).position, Vector3::new(1.0, 2.0, 3.0));
        assert_relative_eq!(
            l.sample(1.0).position,
            Vector3::new(0.5, 1.0, 1.5),
            epsilon = 1e-15
        );
        assert_eq!(l.sample(0.0).velocity, Vector3::zeros());
        assert_relative_eq!(l.sample(2.0).velocity, Vector3::zeros(), epsilon = 1e-15);
        assert_eq!(l.sample(5.0).position, Vector3::new(1.0, 2.0, 3.0));
        super::super::tests::check_velocity(&l, &[0.3, 1.0, 1.7]);
        assert!(Line::new(Vector3::zeros(), Vector3::zeros(), -1.0).is_err());
    }
}

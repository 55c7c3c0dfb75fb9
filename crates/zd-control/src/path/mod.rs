//! Desired paths: a trait and a library (circle, four-leaf clover,
//! Lissajous, straight line with quintic timing, waypoints from CSV, the
//! cylinder rose of Example 2), each
//! with its analytic velocity, plus a fixed orientation for pose tasks.

mod cylinder;
mod line;
mod periodic;
mod waypoints;

pub use cylinder::CylinderRose;
pub use line::Line;
pub use periodic::{Circle, CircleCurve, Clover, CloverCurve, Lissajous, Ring, RingCurve};
pub use waypoints::Waypoints;

use nalgebra::{Matrix3, Vector3};

/// One sample of a desired path at time `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSample {
    /// Desired position (base frame; planar tasks use x and y).
    pub position: Vector3<f64>,
    /// Its time derivative.
    pub velocity: Vector3<f64>,
    /// Desired orientation (pose tasks).
    pub rotation: Matrix3<f64>,
    /// Desired angular velocity in the base frame (pose tasks).
    pub angular_velocity: Vector3<f64>,
}

impl PathSample {
    /// A sample at `position` moving with `velocity`, orientation identity and at rest.
    pub fn translational(position: Vector3<f64>, velocity: Vector3<f64>) -> Self {
        Self {
            position,
            velocity,
            rotation: Matrix3::identity(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

/// A desired path `t ↦ (position, velocity, orientation, angular velocity)`.
///
/// Implementations must be cheap and must not allocate: trackers sample
/// them once per control step.
pub trait DesiredPath: Send + Sync {
    /// The sample at time `t` (s).
    fn sample(&self, t: f64) -> PathSample;

    /// A short name for reports.
    fn name(&self) -> &str;

    /// Whether [`PathSample::velocity`] is meaningful. Paths built from
    /// samples (waypoints) say no: trackers estimate the derivative.
    fn velocity_known(&self) -> bool {
        true
    }

    /// The path's size in metres, for the default tracking tolerance (1 %
    /// of it): a circle's or clover's radius, a Lissajous figure's larger
    /// amplitude, a line's length, the diagonal of the waypoints' bounding
    /// box. `None` (the default) lets a run measure the bounding-box
    /// diagonal of the positions it samples.
    fn size(&self) -> Option<f64> {
        None
    }

    /// The shortest period of the path's motion in seconds, if it repeats
    /// (a Lissajous figure's faster axis): a sampling gap must be well
    /// below it, or the samples alias.
    fn period(&self) -> Option<f64> {
        None
    }
}

/// A path with its orientation held at a fixed rotation (pose tasks).
#[derive(Clone, Debug, PartialEq)]
pub struct FixedOrientation<P> {
    /// The translational path.
    pub path: P,
    /// The held orientation.
    pub rotation: Matrix3<f64>,
}

impl<P: DesiredPath> DesiredPath for FixedOrientation<P> {
    fn sample(&self, t: f64) -> PathSample {
        PathSample {
            rotation: self.rotation,
            angular_velocity: Vector3::zeros(),
            ..self.path.sample(t)
        }
    }
    fn name(&self) -> &str {
        self.path.name()
    }
    fn velocity_known(&self) -> bool {
        self.path.velocity_known()
    }
    fn size(&self) -> Option<f64> {
        self.path.size()
    }
    fn period(&self) -> Option<f64> {
        self.path.period()
    }
}

impl<P: DesiredPath + ?Sized> DesiredPath for Box<P> {
    fn sample(&self, t: f64) -> PathSample {
        (**self).sample(t)
    }
    fn name(&self) -> &str {
        (**self).name()
    }
    fn velocity_known(&self) -> bool {
        (**self).velocity_known()
    }
    fn size(&self) -> Option<f64> {
        (**self).size()
    }
    fn period(&self) -> Option<f64> {
        (**self).period()
    }
}

pub(crate) fn check_finite_param(field: &'static str, v: f64) -> crate::Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(crate::ControlError::Path {
            reason: format!("{field} is not finite"),
        })
    }
}

pub(crate) fn check_positive_param(field: &'static str, v: f64) -> crate::Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(crate::ControlError::Path {
            reason: format!("{field} = {v} must be finite and positive"),
        })
    }
}

pub(crate) fn check_vec3(field: &'static str, v: &Vector3<f64>) -> crate::Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(crate::ControlError::Path {
            reason: format!("{field} is not finite"),
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Central-difference check of a path's velocity at several times.
    pub fn check_velocity(path: &dyn DesiredPath, times: &[f64]) {
        let h = 1e-6;
        for &t in times {
            let s = path.sample(t);
            let fd = (path.sample(t + h).position - path.sample(t - h).position) / (2.0 * h);
            let tol = 1e-7 * (1.0 + s.velocity.norm());
            assert!(
                (fd - s.velocity).norm() < tol,
                "{} at t = {t}: {fd} vs {}",
                path.name(),
                s.velocity
            );
        }
    }
}

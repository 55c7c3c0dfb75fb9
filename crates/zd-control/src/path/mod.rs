//! Desired paths: a trait and a library (circle, four-leaf clover,
//! Lissajous, straight line with quintic timing, waypoints from CSV, the
//! cylinder rose of Example 2), each
//! with its analytic velocity, plus a fixed orientation for pose tasks.

/// The path's metadata (name, whether its velocity is its own, size,
/// period) of a wrapper, from the path it wraps in its `path` field.
macro_rules! delegate_to_wrapped_path {
    () => {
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
    };
}

mod cylinder;
mod line;
mod periodic;
mod ramp;
#[cfg(feature = "serde")]
mod serde_repr;
mod spec;
mod waypoints;

pub use cylinder::CylinderRose;
pub use line::Line;
pub use periodic::{Circle, CircleCurve, Clover, CloverCurve, Lissajous, Ring, RingCurve};
pub use ramp::{StartRamp, StartWarp};
pub use spec::{PathOrigin, PathSpec, PATH_KINDS};
pub use waypoints::Waypoints;

use nalgebra::{Matrix3, Vector3};

/// One sample of a desired path at time `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PathSample {
    /// Desired position (base frame; planar tasks use x and y).
    pub position: Vector3<f64>,
    /// Its time derivative (for a path built from samples, the
    /// interpolant's).
    pub velocity: Vector3<f64>,
    /// Whether `velocity` is the path's own: false for paths built from
    /// samples, whose trackers (by default) estimate the derivative from
    /// the positions instead, as the formula's order needs.
    pub velocity_known: bool,
    /// Desired orientation (pose tasks). `None` for a path without one: a
    /// pose task then holds the orientation the tool had at its first step
    /// (never a silent turn to the identity).
    pub orientation: Option<Orientation>,
}

/// A desired orientation and its rate.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Orientation {
    /// Rotation (base frame); a tracker refuses a matrix that is not a
    /// rotation.
    pub rotation: Matrix3<f64>,
    /// Angular velocity in the base frame.
    pub angular_velocity: Vector3<f64>,
}

impl PathSample {
    /// A sample at `position` moving with `velocity` (known), without an
    /// orientation.
    pub fn translational(position: Vector3<f64>, velocity: Vector3<f64>) -> Self {
        Self {
            position,
            velocity,
            velocity_known: true,
            orientation: None,
        }
    }

    /// The same sample with this orientation and angular velocity.
    #[must_use]
    pub fn with_orientation(
        mut self,
        rotation: Matrix3<f64>,
        angular_velocity: Vector3<f64>,
    ) -> Self {
        self.orientation = Some(Orientation {
            rotation,
            angular_velocity,
        });
        self
    }

    /// The same sample with its velocity marked as not the path's own.
    #[must_use]
    pub fn with_velocity_unknown(mut self) -> Self {
        self.velocity_known = false;
        self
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

    /// Whether [`PathSample::velocity`] is the path's own (as its samples'
    /// [`PathSample::velocity_known`] say). Paths built from samples
    /// (waypoints) say no: trackers estimate the derivative.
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
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FixedOrientation<P> {
    /// The translational path.
    pub path: P,
    /// The held orientation.
    pub rotation: Matrix3<f64>,
}

impl<P: DesiredPath> DesiredPath for FixedOrientation<P> {
    fn sample(&self, t: f64) -> PathSample {
        self.path
            .sample(t)
            .with_orientation(self.rotation, Vector3::zeros())
    }
    delegate_to_wrapped_path!();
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

/// The diagonal of the box from `lo` to `hi`, computed without overflow
/// (`∞` only when a side itself is beyond `f64`).
pub(crate) fn diagonal(lo: &Vector3<f64>, hi: &Vector3<f64>) -> f64 {
    let d = hi - lo;
    let m = d.amax();
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    m * (d / m).norm()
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

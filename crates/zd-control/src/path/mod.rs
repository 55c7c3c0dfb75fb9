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
        fn lap(&self) -> Option<f64> {
            self.path.lap()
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

    /// The path's whole period in seconds: the shortest time after which
    /// every part of its motion repeats together (a Lissajous figure's
    /// common period of its two axes, the cylinder rose's closed lap), over
    /// which a run measures its cycle drift (docs/redundancy.md). `None`
    /// (the default) for a path that does not repeat, or whose parts have
    /// no common period ([`common_period`]): then no drift is measured.
    fn lap(&self) -> Option<f64> {
        None
    }
}

/// The largest denominator [`common_period`] tries for the ratio of two
/// periods.
pub const MAX_PERIOD_DENOMINATOR: u64 = 1000;

/// The least common multiple of the periods `a` and `b` (s): `q·long =
/// p·short` for the ratio of the longer to the shorter, `long/short = p/q`
/// in lowest terms with `q ≤` [`MAX_PERIOD_DENOMINATOR`], within `1e-9`
/// relative. `None` when no such ratio exists (the motions never repeat
/// together) or a period is not finite and positive.
pub fn common_period(a: f64, b: f64) -> Option<f64> {
    if !(a.is_finite() && a > 0.0 && b.is_finite() && b > 0.0) {
        return None;
    }
    let (long, short) = if a >= b { (a, b) } else { (b, a) };
    let (p, q) = rational(long / short, MAX_PERIOD_DENOMINATOR, 1e-9)?;
    // Both products are the common period; their mean halves the rounding.
    Some(0.5 * (q as f64 * long + p as f64 * short))
}

/// The first convergent `p/q` of `x > 0`'s continued fraction within `rel`
/// of `x` with `q ≤ max_q` (lowest terms, as convergents are).
fn rational(x: f64, max_q: u64, rel: f64) -> Option<(u64, u64)> {
    let (mut p0, mut q0, mut p1, mut q1) = (0u64, 1u64, 1u64, 0u64);
    let mut r = x;
    for _ in 0..64 {
        let a = r.floor();
        if a > 1e15 {
            return None;
        }
        let a = a as u64;
        let (p2, q2) = (a.checked_mul(p1)? + p0, a.checked_mul(q1)? + q0);
        if q2 > max_q {
            return None;
        }
        if (p2 as f64 / q2 as f64 - x).abs() <= rel * x {
            return Some((p2, q2));
        }
        (p0, q0, p1, q1) = (p1, q1, p2, q2);
        let frac = r - a as f64;
        if frac == 0.0 {
            return None;
        }
        r = 1.0 / frac;
    }
    None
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
    fn lap(&self) -> Option<f64> {
        (**self).lap()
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

    #[test]
    fn the_common_period_is_the_least_common_multiple() {
        assert_eq!(common_period(2.0, 1.0), Some(2.0));
        assert_eq!(common_period(1.0, 2.0), Some(2.0));
        // 3 s and 2 s: together after 6 s.
        assert!((common_period(3.0, 2.0).unwrap() - 6.0).abs() < 1e-12);
        // Periods 1/3 and 1/7 of a second: together after 1 s.
        assert!((common_period(1.0 / 3.0, 1.0 / 7.0).unwrap() - 1.0).abs() < 1e-12);
        // A ratio of 1001/1000 is found; 1002/1001 is past the denominator bound.
        assert!((common_period(1.0, 1000.0 / 1001.0).unwrap() - 1000.0).abs() < 1e-9);
        assert_eq!(common_period(1.0, 1001.0 / 1002.0), None);
        // A long period of 1001 short ones: the denominator is 1.
        assert!((common_period(1.0 / 1001.0, 1.0).unwrap() - 1.0).abs() < 1e-12);
        // No common period: √2 : 1, π : 1.
        assert_eq!(common_period(2f64.sqrt(), 1.0), None);
        assert_eq!(common_period(std::f64::consts::PI, 1.0), None);
        assert_eq!(common_period(f64::NAN, 1.0), None);
        assert_eq!(common_period(0.0, 1.0), None);
    }
}

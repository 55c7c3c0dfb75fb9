//! Periodic paths in a plane parallel to the base xy-plane.

use std::f64::consts::TAU;
use std::marker::PhantomData;

use nalgebra::Vector3;

use super::{check_positive_param, check_vec3, DesiredPath, PathSample};
use crate::Result;

/// The curve a [`Ring`] path draws: its offset from the centre and its
/// velocity at phase `s`, for radius `r` and angular rate `w`.
pub trait RingCurve: Clone + core::fmt::Debug + PartialEq + Send + Sync {
    /// The path's name in reports.
    const NAME: &'static str;
    /// `(offset, velocity)` at phase `s = w·t`.
    fn at(r: f64, w: f64, s: f64) -> (Vector3<f64>, Vector3<f64>);
}

/// A closed curve about a centre in a plane parallel to the base xy-plane,
/// of size `radius`, drawn once every `period`: the circle and the clover.
#[derive(Clone, Debug, PartialEq)]
pub struct Ring<C> {
    pub(super) center: Vector3<f64>,
    pub(super) radius: f64,
    pub(super) period: f64,
    pub(super) curve: PhantomData<C>,
}

impl<C: RingCurve> Ring<C> {
    /// The curve about `center`.
    ///
    /// # Errors
    /// [`crate::ControlError::Path`] for a non-finite centre or a non-positive radius or period.
    pub fn new(center: Vector3<f64>, radius: f64, period: f64) -> Result<Self> {
        check_vec3("center", &center)?;
        check_positive_param("radius", radius)?;
        check_positive_param("period", period)?;
        Ok(Self {
            center,
            radius,
            period,
            curve: PhantomData,
        })
    }

    /// The curve of `radius` and `period` that passes through `start` at
    /// `t = 0` (both curves are at `c + radius·x̂` then, so the centre is
    /// `start − radius·x̂`).
    ///
    /// # Errors
    /// As [`Ring::new`].
    pub fn through(start: Vector3<f64>, radius: f64, period: f64) -> Result<Self> {
        // The radius first: a bad radius must be named, not the centre made from it.
        check_positive_param("radius", radius)?;
        Self::new(start - Vector3::new(radius, 0.0, 0.0), radius, period)
    }
}

impl<C: RingCurve> DesiredPath for Ring<C> {
    fn sample(&self, t: f64) -> PathSample {
        let w = TAU / self.period;
        let (offset, velocity) = C::at(self.radius, w, w * t);
        PathSample::translational(self.center + offset, velocity)
    }
    fn name(&self) -> &str {
        C::NAME
    }
    fn size(&self) -> Option<f64> {
        Some(self.radius)
    }
    fn period(&self) -> Option<f64> {
        Some(self.period)
    }
    fn lap(&self) -> Option<f64> {
        Some(self.period)
    }
}

/// The circle's curve: `radius·[cos s, sin s, 0]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CircleCurve;

impl RingCurve for CircleCurve {
    const NAME: &'static str = "circle";
    fn at(r: f64, w: f64, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (s, c) = s.sin_cos();
        (
            r * Vector3::new(c, s, 0.0),
            r * w * Vector3::new(-s, c, 0.0),
        )
    }
}

/// The four-leaf clover's curve: `radius·cos(2s)·[cos s, sin s, 0]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CloverCurve;

impl RingCurve for CloverCurve {
    const NAME: &'static str = "clover";
    fn at(r: f64, w: f64, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (ss, cs) = s.sin_cos();
        let (s2, c2) = (2.0 * s).sin_cos();
        (
            r * c2 * Vector3::new(cs, ss, 0.0),
            r * w * Vector3::new(-2.0 * s2 * cs - c2 * ss, -2.0 * s2 * ss + c2 * cs, 0.0),
        )
    }
}

/// `c + radius·[cos s, sin s, 0]`, `s = 2πt/period`.
pub type Circle = Ring<CircleCurve>;

/// The four-leaf clover of Example 1:
/// `c + radius·cos(2s)·[cos s, sin s, 0]`, `s = 2πt/period`.
pub type Clover = Ring<CloverCurve>;

/// `c + [a_x sin(f_x s + φ), a_y sin(f_y s), 0]`, `s = 2πt/period`.
#[derive(Clone, Debug, PartialEq)]
pub struct Lissajous {
    pub(super) center: Vector3<f64>,
    pub(super) amplitude: [f64; 2],
    pub(super) frequency: [f64; 2],
    pub(super) phase: f64,
    pub(super) period: f64,
}

impl Lissajous {
    /// A Lissajous figure about `center`.
    ///
    /// # Errors
    /// [`crate::ControlError::Path`] for non-finite or non-positive parameters.
    pub fn new(
        center: Vector3<f64>,
        amplitude: [f64; 2],
        frequency: [f64; 2],
        phase: f64,
        period: f64,
    ) -> Result<Self> {
        check_vec3("center", &center)?;
        check_positive_param("amplitude x", amplitude[0])?;
        check_positive_param("amplitude y", amplitude[1])?;
        check_positive_param("frequency x", frequency[0])?;
        check_positive_param("frequency y", frequency[1])?;
        super::check_finite_param("phase", phase)?;
        check_positive_param("period", period)?;
        Ok(Self {
            center,
            amplitude,
            frequency,
            phase,
            period,
        })
    }

    /// The figure with its value at `t = 0` equal to `start`.
    ///
    /// # Errors
    /// As [`Lissajous::new`].
    pub fn through(
        start: Vector3<f64>,
        amplitude: [f64; 2],
        frequency: [f64; 2],
        phase: f64,
        period: f64,
    ) -> Result<Self> {
        check_positive_param("amplitude x", amplitude[0])?;
        super::check_finite_param("phase", phase)?;
        let offset = Vector3::new(amplitude[0] * phase.sin(), 0.0, 0.0);
        Self::new(start - offset, amplitude, frequency, phase, period)
    }
}

impl DesiredPath for Lissajous {
    fn sample(&self, t: f64) -> PathSample {
        let w = TAU / self.period;
        let s = w * t;
        let (ax, ay) = (self.amplitude[0], self.amplitude[1]);
        let (fx, fy) = (self.frequency[0], self.frequency[1]);
        let (sx, cx) = (fx * s + self.phase).sin_cos();
        let (sy, cy) = (fy * s).sin_cos();
        PathSample::translational(
            self.center + Vector3::new(ax * sx, ay * sy, 0.0),
            w * Vector3::new(ax * fx * cx, ay * fy * cy, 0.0),
        )
    }
    fn name(&self) -> &str {
        "lissajous"
    }
    /// The larger amplitude.
    fn size(&self) -> Option<f64> {
        Some(self.amplitude[0].max(self.amplitude[1]))
    }
    /// The faster axis's period, `period / max(f_x, f_y)`.
    fn period(&self) -> Option<f64> {
        Some(self.period / self.frequency[0].max(self.frequency[1]))
    }
    /// The common period of the axes, the least common multiple of
    /// `period/f_x` and `period/f_y` (`period` for frequencies [1, 2]);
    /// `None` when the frequencies' ratio is not a fraction with a
    /// denominator of at most [`super::MAX_PERIOD_DENOMINATOR`].
    fn lap(&self) -> Option<f64> {
        let [fx, fy] = self.frequency;
        super::common_period(self.period / fx, self.period / fy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn velocities_match_finite_differences() {
        let c = Vector3::new(0.1, -0.2, 0.3);
        let times = [0.0, 0.7, 2.3, 5.1, 9.9];
        super::super::tests::check_velocity(&Circle::new(c, 0.5, 10.0).unwrap(), &times);
        super::super::tests::check_velocity(&Clover::new(c, 0.5, 10.0).unwrap(), &times);
        super::super::tests::check_velocity(
            &Lissajous::new(c, [0.3, 0.2], [1.0, 2.0], 0.4, 8.0).unwrap(),
            &times,
        );
    }

    #[test]
    fn through_passes_through_the_start() {
        let start = Vector3::new(1.0, 2.0, 0.5);
        assert_relative_eq!(
            Circle::through(start, 0.3, 5.0)
                .unwrap()
                .sample(0.0)
                .position,
            start
        );
        assert_relative_eq!(
            Clover::through(start, 0.5, 10.0)
                .unwrap()
                .sample(0.0)
                .position,
            start
        );
        assert_relative_eq!(
            Lissajous::through(start, [0.3, 0.2], [1.0, 2.0], 0.4, 8.0)
                .unwrap()
                .sample(0.0)
                .position,
            start,
            epsilon = 1e-15
        );
    }

    /// The whole figure's period, checked by sampling: the figure is back
    /// where it started after it, and not after the faster axis's period.
    #[test]
    fn the_lissajous_lap_is_the_axes_common_period() {
        let c = Vector3::zeros();
        let f = |fx: f64, fy: f64| Lissajous::new(c, [0.3, 0.2], [fx, fy], 0.4, 8.0).unwrap();
        let back = |p: &Lissajous, after: f64| {
            (p.sample(1.3 + after).position - p.sample(1.3).position).norm()
        };
        let one_two = f(1.0, 2.0);
        assert_eq!(one_two.period(), Some(4.0));
        assert_relative_eq!(one_two.lap().unwrap(), 8.0, epsilon = 1e-12);
        assert!(back(&one_two, 4.0) > 0.1);
        assert!(back(&one_two, 8.0) < 1e-14);
        // 3 : 2 repeats after 8 s too; 2 : 4 after 4 s; 0.3 : 0.7 after 80 s.
        assert_relative_eq!(f(3.0, 2.0).lap().unwrap(), 8.0, epsilon = 1e-12);
        assert_relative_eq!(f(2.0, 4.0).lap().unwrap(), 4.0, epsilon = 1e-12);
        let slow = f(0.3, 0.7);
        assert_relative_eq!(slow.lap().unwrap(), 80.0, epsilon = 1e-9);
        assert!(back(&slow, 80.0) < 1e-12);
        // √2 : 1 never repeats whole.
        assert_eq!(f(2f64.sqrt(), 1.0).lap(), None);
        assert_eq!(f(2f64.sqrt(), 1.0).period(), Some(8.0 / 2f64.sqrt()));
    }

    #[test]
    fn bad_parameters_are_errors() {
        let c = Vector3::zeros();
        assert!(Circle::new(c, -1.0, 1.0).is_err());
        assert!(Clover::new(c, 1.0, 0.0).is_err());
        assert!(Clover::new(Vector3::new(f64::NAN, 0.0, 0.0), 1.0, 1.0).is_err());
        assert!(Lissajous::new(c, [1.0, 1.0], [1.0, f64::INFINITY], 0.0, 1.0).is_err());
    }
}

//! A smooth start from rest (docs/real-plants.md, "A smooth start"): the
//! path's own time `σ(t)` runs at the rate `σ̇ = r(t/T)`, with
//! `r(u) = 10u³ − 15u⁴ + 6u⁵` rising from 0 to 1 over the ramp `T` with
//! zero first and second derivatives at both ends, so the desired speed,
//! acceleration and jerk all start at 0. After the ramp `σ = t − T/2`: the
//! path runs at its own speed, half a ramp behind.

use super::{DesiredPath, PathSample};
use crate::error::{ControlError, Result};

/// The time warp of a start from rest over a ramp of `T` seconds: `σ(t)`
/// and its rate `σ̇(t) = r(t/T)`. [`StartRamp`] applies it to a path; a
/// caller that samples its own path (the Python package) applies it to the
/// times it samples at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartWarp {
    ramp: f64,
}

impl StartWarp {
    /// A ramp of `ramp` s (0: none, `σ(t) = t`).
    ///
    /// # Errors
    /// [`ControlError::Path`] for a ramp that is negative or not finite.
    pub fn new(ramp: f64) -> Result<Self> {
        if !(ramp.is_finite() && ramp >= 0.0) {
            return Err(ControlError::Path {
                reason: format!("start_ramp = {ramp} s: expected a finite time of at least 0"),
            });
        }
        Ok(Self { ramp })
    }

    /// The ramp's length (s).
    pub fn ramp(&self) -> f64 {
        self.ramp
    }

    /// The warped time `σ(t)` and its rate `σ̇(t)`.
    pub fn warp(&self, t: f64) -> (f64, f64) {
        let big_t = self.ramp;
        if t >= big_t {
            return (t - 0.5 * big_t, 1.0);
        }
        if t <= 0.0 {
            return (t, 0.0);
        }
        let u = t / big_t;
        let (u3, u4, u5) = (u * u * u, u * u * u * u, u * u * u * u * u);
        let rate = 10.0 * u3 - 15.0 * u4 + 6.0 * u5;
        // ∫ r = T (u⁴·10/4 − u⁵·15/5 + u⁶·6/6).
        let sigma = big_t * (2.5 * u4 - 3.0 * u5 + u5 * u);
        (sigma, rate)
    }
}

/// `path` started from rest over `ramp` seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct StartRamp<P> {
    path: P,
    warp: StartWarp,
}

impl<P: DesiredPath> StartRamp<P> {
    /// `path`, its time warped to start from rest over `ramp` s (0: none).
    ///
    /// # Errors
    /// [`ControlError::Path`] for a ramp that is negative or not finite.
    pub fn new(path: P, ramp: f64) -> Result<Self> {
        Ok(Self {
            path,
            warp: StartWarp::new(ramp)?,
        })
    }

    /// The ramp's length (s).
    pub fn ramp(&self) -> f64 {
        self.warp.ramp()
    }

    /// The warped time `σ(t)` and its rate `σ̇(t)` ([`StartWarp::warp`]).
    pub fn warp(&self, t: f64) -> (f64, f64) {
        self.warp.warp(t)
    }
}

impl<P: DesiredPath> DesiredPath for StartRamp<P> {
    fn sample(&self, t: f64) -> PathSample {
        let (sigma, rate) = self.warp(t);
        let mut s = self.path.sample(sigma);
        s.velocity *= rate;
        if let Some(o) = &mut s.orientation {
            o.angular_velocity *= rate;
        }
        s
    }
    delegate_to_wrapped_path!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::Circle;
    use nalgebra::Vector3;

    #[test]
    fn the_warp_starts_at_rest_and_joins_the_path_smoothly() {
        let circle = Circle::new(Vector3::zeros(), 0.05, 4.0).unwrap();
        let r = StartRamp::new(circle, 0.5).unwrap();
        assert_eq!(r.warp(0.0), (0.0, 0.0));
        let (s, v) = r.warp(0.5);
        assert!((s - 0.25).abs() < 1e-15 && (v - 1.0).abs() < 1e-15);
        assert_eq!(r.warp(1.0), (0.75, 1.0));
        // σ̇ is the derivative of σ (central differences).
        for t in [0.05, 0.2, 0.31, 0.49] {
            let d = (r.warp(t + 1e-6).0 - r.warp(t - 1e-6).0) / 2e-6;
            assert!((d - r.warp(t).1).abs() < 1e-8, "{t}");
        }
        let start = r.sample(0.0);
        assert_eq!(start.velocity, Vector3::zeros());
        let later = r.sample(2.0);
        let c = Circle::new(Vector3::zeros(), 0.05, 4.0)
            .unwrap()
            .sample(1.75);
        assert_eq!((later.position, later.velocity), (c.position, c.velocity));
        assert!(StartRamp::new(c_circle(), -1.0).is_err());
        assert!(StartRamp::new(c_circle(), f64::NAN).is_err());
        assert_eq!(StartWarp::new(0.5).unwrap().warp(0.2), r.warp(0.2));
        // No ramp: the path's own time.
        assert_eq!(StartWarp::new(0.0).unwrap().warp(0.3), (0.3, 1.0));
    }

    fn c_circle() -> Circle {
        Circle::new(Vector3::zeros(), 0.05, 4.0).unwrap()
    }
}

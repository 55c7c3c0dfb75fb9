//! The desired path of Example 2, in cylindrical coordinates.

use nalgebra::{Matrix3, Vector3};

use super::{check_finite_param, check_positive_param, DesiredPath, PathSample};
use crate::Result;

/// `ε = ωt`, `r = a − (a sin kε)²`, `z = (r sin kε)² + z₀`,
/// `p_d = (r cos ε, r sin ε, z)`; orientation identity. Example 2 is
/// `ω = 0.6`, `a = 0.2`, `k = 2.5`, `z₀ = 1`: one closed lap in `2π/ω`.
#[derive(Clone, Debug, PartialEq)]
pub struct CylinderRose {
    pub(super) speed: f64,
    pub(super) radius: f64,
    pub(super) petals: f64,
    pub(super) height: f64,
}

impl CylinderRose {
    /// A rose with angular speed `speed` (rad/s), radius `radius`, petal
    /// factor `petals` and base height `height`.
    ///
    /// # Errors
    /// [`crate::ControlError::Path`] for non-finite or non-positive parameters.
    pub fn new(speed: f64, radius: f64, petals: f64, height: f64) -> Result<Self> {
        check_positive_param("speed", speed)?;
        check_positive_param("radius", radius)?;
        check_positive_param("petals", petals)?;
        check_finite_param("height", height)?;
        Ok(Self {
            speed,
            radius,
            petals,
            height,
        })
    }

    /// Example 2's path: `ω = 0.6`, `a = 0.2`, `k = 2.5`, `z₀ = 1`.
    pub fn example2() -> Self {
        Self {
            speed: 0.6,
            radius: 0.2,
            petals: 2.5,
            height: 1.0,
        }
    }

    /// Time of one turn about the axis, `2π/ω`: a closed lap when `2k` is
    /// a whole number (Example 2's `k = 2.5`); [`DesiredPath::lap`] gives
    /// the closed lap for any `k`.
    pub fn lap_time(&self) -> f64 {
        std::f64::consts::TAU / self.speed
    }
}

impl DesiredPath for CylinderRose {
    fn sample(&self, t: f64) -> PathSample {
        let (w, a, k) = (self.speed, self.radius, self.petals);
        let e = w * t;
        let (se, ce) = e.sin_cos();
        let (sk, ck) = (k * e).sin_cos();
        let r = a - (a * sk).powi(2);
        let dr = -2.0 * a * a * sk * ck * k; // dr/dε
        let z = (r * sk).powi(2) + self.height;
        let dz = 2.0 * (r * sk) * (dr * sk + r * k * ck); // dz/dε
                                                          // The platform holds the home orientation, R_d = I (the paper's Example 2).
        PathSample::translational(
            Vector3::new(r * ce, r * se, z),
            w * Vector3::new(dr * ce - r * se, dr * se + r * ce, dz),
        )
        .with_orientation(Matrix3::identity(), Vector3::zeros())
    }
    fn name(&self) -> &str {
        "cylinder-rose"
    }
    fn size(&self) -> Option<f64> {
        Some(self.radius)
    }
    /// One petal, `2π/(kω)`.
    fn period(&self) -> Option<f64> {
        Some(self.lap_time() / self.petals)
    }
    /// The closed lap: `r` and `z` repeat with `sin²(kε)`, every
    /// `π/(kω)`, the angle every `2π/ω`; their least common multiple
    /// ([`super::common_period`]), `2π/ω` for Example 2.
    fn lap(&self) -> Option<f64> {
        let turn = self.lap_time();
        super::common_period(turn, turn / (2.0 * self.petals))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn example2_path_matches_its_definition() {
        let p = CylinderRose::example2();
        assert_relative_eq!(p.sample(0.0).position, Vector3::new(0.2, 0.0, 1.0));
        assert_relative_eq!(p.lap_time(), std::f64::consts::TAU / 0.6);
        let t: f64 = 1.3;
        let eps: f64 = 0.6 * t;
        let r = 0.2 - (0.2 * (2.5 * eps).sin()).powi(2);
        let z = (r * (2.5 * eps).sin()).powi(2) + 1.0;
        assert_relative_eq!(
            p.sample(t).position,
            Vector3::new(r * eps.cos(), r * eps.sin(), z),
            epsilon = 1e-15
        );
        // Closed after one lap.
        assert_relative_eq!(
            p.sample(p.lap_time()).position,
            p.sample(0.0).position,
            epsilon = 1e-14
        );
        super::super::tests::check_velocity(&p, &[0.0, 0.4, 3.3, 7.7, 10.0]);
        assert!(CylinderRose::new(0.6, -0.2, 2.5, 1.0).is_err());
    }

    #[test]
    fn the_lap_is_a_closed_lap_not_a_petal() {
        let p = CylinderRose::example2();
        let lap = p.lap().unwrap();
        assert_relative_eq!(lap, std::f64::consts::TAU / 0.6, epsilon = 1e-12);
        let back = |p: &CylinderRose, after: f64| {
            (p.sample(2.1 + after).position - p.sample(2.1).position).norm()
        };
        assert!(back(&p, lap) < 1e-14);
        assert!(back(&p, p.period().unwrap()) > 0.05);
        // k = 0.3: sin²(kε) repeats every 10π/3 of ε, the angle every 2π; together every 10π.
        let slow = CylinderRose::new(0.6, 0.2, 0.3, 1.0).unwrap();
        assert_relative_eq!(slow.lap().unwrap(), 5.0 * p.lap_time(), epsilon = 1e-9);
        assert!(back(&slow, slow.lap().unwrap()) < 1e-13);
        assert!(back(&slow, slow.lap_time()) > 1e-3);
        // An irrational petal factor never closes.
        assert_eq!(
            CylinderRose::new(0.6, 0.2, 2f64.sqrt(), 1.0).unwrap().lap(),
            None
        );
    }
}

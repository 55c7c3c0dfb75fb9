//! Geometry, poses and the preallocated workspace.

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3};

use crate::error::{KinematicsError, Result};

/// Allowed leg lengths (the same for all six legs).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LegLimits {
    /// Shortest leg (m).
    pub min: f64,
    /// Longest leg (m).
    pub max: f64,
}

/// Where the six legs attach: base anchors `a_i` in the base frame and
/// platform anchors `b_i` in the platform frame; leg `i` joins `a_i` to `b_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "super::GeometrySpec", into = "super::GeometrySpec")
)]
pub struct StewartGeometry {
    pub(crate) base: [Vector3<f64>; 6],
    pub(crate) platform: [Vector3<f64>; 6],
    pub(crate) limits: Option<LegLimits>,
}

impl Default for StewartGeometry {
    /// The paper's geometry (docs/tracking.md): base anchors on radius 0.8 m at 15°, 105°, 135°,
    /// 225°, 255°, 345°; platform anchors on radius 0.5 m at 45°, 75°, 165°,
    /// 195°, 285°, 315°; all at z = 0 of their frames; no leg limits.
    fn default() -> Self {
        let ring = |r: f64, deg: [f64; 6]| {
            deg.map(|d: f64| Vector3::new(r * d.to_radians().cos(), r * d.to_radians().sin(), 0.0))
        };
        Self {
            base: ring(0.8, [15.0, 105.0, 135.0, 225.0, 255.0, 345.0]),
            platform: ring(0.5, [45.0, 75.0, 165.0, 195.0, 285.0, 315.0]),
            limits: None,
        }
    }
}

impl StewartGeometry {
    /// A geometry from six base and six platform anchors.
    ///
    /// # Errors
    /// [`zd_core::InputError::NotFinite`] naming the anchor, or
    /// [`zd_core::InputError::InvalidParameter`] when the anchors of either frame
    /// do not span a plane (all on one line: the platform could not be held).
    pub fn new(base: [Vector3<f64>; 6], platform: [Vector3<f64>; 6]) -> Result<Self> {
        for (what, set) in [("base anchor", &base), ("platform anchor", &platform)] {
            for (i, a) in set.iter().enumerate() {
                if a.iter().any(|v| !v.is_finite()) {
                    return Err(KinematicsError::Input(zd_core::InputError::NotFinite {
                        what,
                        index: i,
                    }));
                }
            }
            // Spread: the anchors' covariance must have rank ≥ 2.
            let mean = set.iter().sum::<Vector3<f64>>() / 6.0;
            let cov = set.iter().fold(Matrix3::zeros(), |c, a| {
                c + (a - mean) * (a - mean).transpose()
            });
            let eig = cov.symmetric_eigenvalues();
            let mut e = [eig[0], eig[1], eig[2]];
            e.sort_by(|a, b| b.partial_cmp(a).unwrap_or(std::cmp::Ordering::Equal));
            if e[1] <= 1e-12 * e[0].max(1e-300) {
                return Err(KinematicsError::Input(
                    zd_core::InputError::InvalidParameter {
                        what: if what == "base anchor" {
                            "base anchors"
                        } else {
                            "platform anchors"
                        },
                        value: e[1],
                        reason: "the six anchors lie on one line",
                    },
                ));
            }
        }
        Ok(Self {
            base,
            platform,
            limits: None,
        })
    }

    /// The same geometry with leg-length limits.
    ///
    /// # Errors
    /// [`zd_core::InputError::InvalidParameter`] unless `0 ≤ min < max`, both finite.
    pub fn with_leg_limits(mut self, min: f64, max: f64) -> Result<Self> {
        if !(min.is_finite() && max.is_finite() && min >= 0.0 && min < max) {
            return Err(KinematicsError::Input(
                zd_core::InputError::InvalidParameter {
                    what: "leg limits",
                    value: min,
                    reason: "need finite 0 <= min < max",
                },
            ));
        }
        self.limits = Some(LegLimits { min, max });
        Ok(self)
    }

    /// Base anchors `a_i` (base frame).
    pub fn base_anchors(&self) -> &[Vector3<f64>; 6] {
        &self.base
    }

    /// Platform anchors `b_i` (platform frame).
    pub fn platform_anchors(&self) -> &[Vector3<f64>; 6] {
        &self.platform
    }

    /// Leg-length limits, if any.
    pub fn leg_limits(&self) -> Option<LegLimits> {
        self.limits
    }
}

/// A platform pose: position `p` and rotation `R` (platform to base).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlatformPose {
    /// Position of the platform frame's origin in the base frame (m).
    pub position: Vector3<f64>,
    /// Rotation from the platform frame to the base frame.
    pub rotation: Matrix3<f64>,
}

impl PlatformPose {
    /// The home pose (docs/tracking.md): `p = (0, 0, 1)`, `R = I`.
    pub fn home() -> Self {
        Self {
            position: Vector3::new(0.0, 0.0, 1.0),
            rotation: Matrix3::identity(),
        }
    }

    /// A pose from a position and roll, pitch, yaw (rad; `R = Rz·Ry·Rx`).
    ///
    /// # Errors
    /// [`zd_core::InputError::NotFinite`] for a non-finite value.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Result<Self> {
        zd_core::check_input("pose", &[xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]], 6)?;
        Ok(Self {
            position: Vector3::from(xyz),
            rotation: *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix(),
        })
    }

    /// The pose written as `[x, y, z]` (no rotation) or
    /// `[x, y, z, roll, pitch, yaw]` (m, rad): the one reading of a pose
    /// that the command line and scenario files share.
    ///
    /// # Errors
    /// [`KinematicsError::PoseValues`] for another count,
    /// [`zd_core::InputError::NotFinite`] for a non-finite value.
    pub fn from_values(v: &[f64]) -> Result<Self> {
        match *v {
            [x, y, z] => Self::from_xyz_rpy([x, y, z], [0.0; 3]),
            [x, y, z, r, p, w] => Self::from_xyz_rpy([x, y, z], [r, p, w]),
            _ => Err(KinematicsError::PoseValues { found: v.len() }),
        }
    }

    /// Roll, pitch, yaw of the rotation.
    pub fn rpy(&self) -> [f64; 3] {
        let (r, p, y) = Rotation3::from_matrix_unchecked(self.rotation).euler_angles();
        [r, p, y]
    }
}

/// Workspace of the Stewart algorithms: leg lengths, unit leg vectors and the
/// IK Jacobian. Fixed-size; nothing in it ever allocates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StewartData {
    pub(crate) legs: [f64; 6],
    pub(crate) units: [Vector3<f64>; 6],
    pub(crate) jacobian: Matrix6<f64>,
}

impl Default for StewartData {
    fn default() -> Self {
        Self {
            legs: [0.0; 6],
            units: [Vector3::zeros(); 6],
            jacobian: Matrix6::zeros(),
        }
    }
}

impl StewartData {
    /// Leg lengths `l_i` from the last IK.
    pub fn legs(&self) -> &[f64; 6] {
        &self.legs
    }

    /// Unit leg vectors `n_i` from the last IK.
    pub fn unit_vectors(&self) -> &[Vector3<f64>; 6] {
        &self.units
    }

    /// IK Jacobian from the last [`StewartGeometry::ik_jacobian`]: row `i` is
    /// `[n_iᵀ, ((R b_i) × n_i)ᵀ]`, so `l̇ = J [v; ω]` with ω in the base frame.
    pub fn jacobian(&self) -> &Matrix6<f64> {
        &self.jacobian
    }

    /// Smallest singular value of the IK Jacobian (conditioning: near 0 the
    /// platform is near a singular pose).
    pub fn smallest_singular_value(&self) -> f64 {
        let jtj = self.jacobian.transpose() * self.jacobian;
        let eig = jtj.symmetric_eigenvalues();
        eig.iter()
            .fold(f64::INFINITY, |m, &v| m.min(v))
            .max(0.0)
            .sqrt()
    }
}

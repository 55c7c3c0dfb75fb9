//! A rigid transform as a rotation matrix and a translation: the
//! representation the kinematics loops compose (cheaper than quaternions here).

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// `x ↦ r·x + p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation.
    pub p: Vector3<f64>,
}

impl Frame {
    /// The identity.
    pub fn identity() -> Self {
        Self {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }

    /// From URDF `xyz` and `rpy` (fixed-axis roll about x, pitch about y,
    /// yaw about z: `R = Rz(yaw)·Ry(pitch)·Rx(roll)`).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self {
            r: *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix(),
            p: Vector3::from(xyz),
        }
    }

    /// From an isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        Self {
            r: *iso.rotation.to_rotation_matrix().matrix(),
            p: iso.translation.vector,
        }
    }

    /// As an isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rot = Rotation3::from_matrix_unchecked(self.r);
        Isometry3::from_parts(
            Translation3::from(self.p),
            UnitQuaternion::from_rotation_matrix(&rot),
        )
    }

    /// `self ∘ other`.
    #[inline]
    pub fn compose(&self, other: &Frame) -> Frame {
        Frame {
            r: self.r * other.r,
            p: self.p + self.r * other.p,
        }
    }
}

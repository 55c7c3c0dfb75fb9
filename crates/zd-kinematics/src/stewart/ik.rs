//! Closed-form inverse kinematics and the IK Jacobian.

use super::{PlatformPose, StewartData, StewartGeometry};
use crate::error::{KinematicsError, Result};

impl StewartGeometry {
    /// Leg lengths `l_i = ‖p + R b_i − a_i‖` and unit vectors `n_i` for a pose.
    ///
    /// # Errors
    /// [`zd_core::InputError::NotFinite`] for a non-finite pose;
    /// [`zd_core::InputError::InvalidParameter`] when a leg has zero length (its
    /// direction is undefined).
    pub fn inverse_kinematics(&self, pose: &PlatformPose, data: &mut StewartData) -> Result<()> {
        check_pose(pose)?;
        for i in 0..6 {
            let d = pose.position + pose.rotation * self.platform[i] - self.base[i];
            let l = d.norm();
            if l <= 1e-12 {
                return Err(KinematicsError::Input(
                    zd_core::InputError::InvalidParameter {
                        what: "leg length",
                        value: l,
                        reason: "a leg has zero length at this pose",
                    },
                ));
            }
            data.legs[i] = l;
            data.units[i] = d / l;
        }
        Ok(())
    }

    /// IK and the IK Jacobian: row `i` = `[n_iᵀ, ((R b_i) × n_i)ᵀ]`.
    ///
    /// # Errors
    /// As [`StewartGeometry::inverse_kinematics`].
    pub fn ik_jacobian(&self, pose: &PlatformPose, data: &mut StewartData) -> Result<()> {
        self.inverse_kinematics(pose, data)?;
        for i in 0..6 {
            let n = data.units[i];
            let m = (pose.rotation * self.platform[i]).cross(&n);
            for c in 0..3 {
                data.jacobian[(i, c)] = n[c];
                data.jacobian[(i, 3 + c)] = m[c];
            }
        }
        Ok(())
    }
}

pub(crate) fn check_pose(pose: &PlatformPose) -> Result<()> {
    let p = &pose.position;
    zd_core::check_input("pose position", p.as_slice(), 3)?;
    Ok(zd_core::check_input(
        "pose rotation",
        pose.rotation.as_slice(),
        9,
    )?)
}

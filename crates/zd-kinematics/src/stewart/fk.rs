//! Forward kinematics by Newton's method on `IK(x) = l`.

use nalgebra::{Rotation3, Vector3, Vector6};

use super::ik::check_pose;
use super::{PlatformPose, StewartData, StewartGeometry};
use crate::error::{KinematicsError, Result};

/// Tolerance and iteration cap of the forward kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FkOptions {
    /// Converged when every leg residual `|IK(x)_i − l_i|` is at most this (m).
    pub tolerance: f64,
    /// Iterations allowed before [`KinematicsError::NotConverged`].
    pub max_iterations: usize,
}

impl Default for FkOptions {
    /// Tolerance 1e-13 m, at most 50 iterations.
    fn default() -> Self {
        Self {
            tolerance: 1e-13,
            max_iterations: 50,
        }
    }
}

/// How a forward-kinematics solve went.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FkReport {
    /// Newton iterations made.
    pub iterations: usize,
    /// Largest leg residual at the returned pose (m).
    pub residual: f64,
}

impl StewartGeometry {
    /// Forward kinematics with [`FkOptions::default`].
    ///
    /// # Errors
    /// As [`StewartGeometry::forward_kinematics_with`].
    pub fn forward_kinematics(
        &self,
        legs: &[f64; 6],
        guess: &PlatformPose,
        data: &mut StewartData,
    ) -> Result<(PlatformPose, FkReport)> {
        self.forward_kinematics_with(legs, guess, data, FkOptions::default())
    }

    /// The pose whose leg lengths are `legs`, by Newton's method from `guess`
    /// (warm-start it at the last pose): `x ← x ⊕ δ`, `J δ = l − IK(x)`, with
    /// the rotation updated as `R ← exp(δω) R`. Steps are limited to 0.2 m /
    /// 0.5 rad so a far guess cannot jump to a mirror solution.
    ///
    /// # Errors
    /// [`zd_core::InputError::NotFinite`] / [`zd_core::InputError::InvalidParameter`]
    /// for bad legs or options; [`KinematicsError::NotConverged`] with the
    /// iteration count and residual when the tolerance is not met within the
    /// cap (unreachable legs, a singular pose). It never returns a pose it
    /// did not converge to, and always ends within `max_iterations`.
    ///
    /// On success `data` holds the IK and IK Jacobian at the returned pose,
    /// so a caller needs not evaluate them again.
    pub fn forward_kinematics_with(
        &self,
        legs: &[f64; 6],
        guess: &PlatformPose,
        data: &mut StewartData,
        options: FkOptions,
    ) -> Result<(PlatformPose, FkReport)> {
        zd_core::check_input("legs", legs, 6)?;
        if let Some(i) = legs.iter().position(|&l| l <= 0.0) {
            return Err(KinematicsError::Input(
                zd_core::InputError::InvalidParameter {
                    what: "leg length",
                    value: legs[i],
                    reason: "leg lengths must be positive",
                },
            ));
        }
        if !(options.tolerance.is_finite() && options.tolerance > 0.0)
            || options.max_iterations == 0
        {
            return Err(KinematicsError::Input(
                zd_core::InputError::InvalidParameter {
                    what: "fk tolerance",
                    value: options.tolerance,
                    reason: "need a finite positive tolerance and at least one iteration",
                },
            ));
        }
        check_pose(guess)?;
        let mut pose = *guess;
        // Start from an orthonormal R, so rounding drift cannot build up over
        // a run of warm-started solves (each solve multiplies in only a few
        // exact rotations after this).
        let start = Rotation3::from_matrix_unchecked(pose.rotation);
        pose.rotation = Rotation3::from_matrix_eps(&pose.rotation, 1e-15, 4, start).into_inner();
        let mut residual = f64::INFINITY;
        for iteration in 0..=options.max_iterations {
            self.ik_jacobian(&pose, data)?;
            let r = Vector6::from_fn(|i, _| legs[i] - data.legs[i]);
            residual = r.amax();
            if !residual.is_finite() {
                break;
            }
            if residual <= options.tolerance {
                return Ok((
                    pose,
                    FkReport {
                        iterations: iteration,
                        residual,
                    },
                ));
            }
            if iteration == options.max_iterations {
                break;
            }
            let Some(step) = data.jacobian.lu().solve(&r) else {
                break;
            };
            if step.iter().any(|v| !v.is_finite()) {
                break;
            }
            let (mut dp, mut dw) = (
                Vector3::new(step[0], step[1], step[2]),
                Vector3::new(step[3], step[4], step[5]),
            );
            let (np, nw) = (dp.norm(), dw.norm());
            if np > 0.2 {
                dp *= 0.2 / np;
            }
            if nw > 0.5 {
                dw *= 0.5 / nw;
            }
            pose.position += dp;
            pose.rotation = Rotation3::from_scaled_axis(dw).matrix() * pose.rotation;
        }
        Err(KinematicsError::NotConverged {
            iterations: options.max_iterations,
            residual,
        })
    }
}

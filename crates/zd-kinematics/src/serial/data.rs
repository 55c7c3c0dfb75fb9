//! The preallocated workspace of a chain.

use nalgebra::{Isometry3, Matrix3, Matrix6xX, Vector3};

use super::dynamics::DynamicsScratch;
use super::{SerialChain, Task};
use crate::error::{KinematicsError, Result};
use crate::frame::Frame;

/// Everything the algorithms write: joint frames, joint axes, the tip pose
/// and the 6 × n Jacobian. Built once by [`SerialChain::data`]; reused
/// without allocation.
#[derive(Clone, Debug)]
pub struct ChainData {
    pub(crate) frames: Vec<Frame>,
    pub(crate) axes: Vec<Vector3<f64>>,
    pub(crate) tip: Frame,
    /// Row-major 6 × n.
    pub(crate) jacobian: Vec<f64>,
    /// What the dynamics write.
    pub(crate) dynamics: DynamicsScratch,
    /// Whether a forward kinematics has filled `frames` and `axes`.
    pub(crate) has_kinematics: bool,
    n: usize,
}

impl ChainData {
    pub(crate) fn new(chain: &SerialChain) -> Self {
        Self {
            frames: vec![Frame::identity(); chain.joints.len()],
            axes: vec![Vector3::zeros(); chain.joints.len()],
            tip: Frame::identity(),
            jacobian: vec![0.0; 6 * chain.dof()],
            dynamics: DynamicsScratch::new(chain.joints.len()),
            has_kinematics: false,
            n: chain.dof(),
        }
    }

    pub(crate) fn check_shape(&self, chain: &SerialChain) -> Result<()> {
        if self.frames.len() != chain.joints.len() || self.n != chain.dof() {
            return Err(KinematicsError::Input(
                zd_core::InputError::DimensionMismatch {
                    what: "chain data (made for another chain)",
                    expected: chain.joints.len(),
                    found: self.frames.len(),
                },
            ));
        }
        Ok(())
    }

    /// Tip position in the base frame.
    pub fn tip_position(&self) -> Vector3<f64> {
        self.tip.p
    }

    /// Tip rotation matrix (tip frame to base frame).
    pub fn tip_rotation(&self) -> &Matrix3<f64> {
        &self.tip.r
    }

    /// Tip pose as an isometry.
    pub fn tip_isometry(&self) -> Isometry3<f64> {
        self.tip.to_isometry()
    }

    /// World pose of the frame of movable joint `j` after its motion.
    pub fn joint_isometry(&self, j: usize) -> Option<Isometry3<f64>> {
        self.frames.get(j).map(Frame::to_isometry)
    }

    /// World pose of link `i` of [`SerialChain::links`].
    pub fn link_isometry(&self, chain: &SerialChain, i: usize) -> Option<Isometry3<f64>> {
        let link = chain.links.get(i)?;
        let before = match link.after_joint {
            Some(j) => *self.frames.get(j)?,
            None => Frame::identity(),
        };
        Some(before.compose(&link.frame).to_isometry())
    }

    /// The 6 × n geometric Jacobian, row-major (rows vx, vy, vz, ωx, ωy, ωz).
    pub fn jacobian(&self) -> &[f64] {
        &self.jacobian
    }

    /// The task Jacobian, row-major `task.dim() × n`: the first rows of the
    /// geometric Jacobian (no copy).
    pub fn task_jacobian(&self, task: Task) -> &[f64] {
        &self.jacobian[..task.dim() * self.n]
    }

    /// The task Jacobian, writable: for a caller that rescales rows before
    /// its own solve (the next [`SerialChain::compute_jacobian`] overwrites it).
    pub fn task_jacobian_mut(&mut self, task: Task) -> &mut [f64] {
        &mut self.jacobian[..task.dim() * self.n]
    }

    /// Task position of the tip: `(x, y)` or `(x, y, z)` into `out`.
    pub fn task_position(&self, task: Task, out: &mut [f64]) {
        for (o, v) in out
            .iter_mut()
            .zip(self.tip.p.iter())
            .take(task.position_dim())
        {
            *o = *v;
        }
    }

    /// The Jacobian as an nalgebra matrix (allocates; for inspection).
    pub fn jacobian_matrix(&self) -> Matrix6xX<f64> {
        Matrix6xX::from_fn(self.n, |r, c| self.jacobian[r * self.n + c])
    }
}

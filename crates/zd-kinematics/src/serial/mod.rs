//! Serial chains: an immutable [`SerialChain`] model, loaded from URDF or
//! built in code, and a [`ChainData`] workspace the algorithms write into.
//!
//! ```
//! use zd_kinematics::serial::{ChainSpec, SerialChain};
//! use zd_kinematics::samples;
//! let chain = SerialChain::from_urdf_str(samples::PANDA_URDF, &ChainSpec::default()).unwrap();
//! assert_eq!(chain.dof(), 7);
//! let mut data = chain.data();
//! chain.compute_jacobian(&mut data, &[0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]).unwrap();
//! let tip = data.tip_isometry();
//! assert!(tip.translation.vector.norm() > 0.3);
//! ```

mod data;
mod dynamics;
#[cfg(test)]
mod fast_path_tests;
mod joint;
mod model;
mod planar;
mod urdf;

pub use data::ChainData;
pub use dynamics::{BodyInertia, STANDARD_GRAVITY};
pub use joint::{ChainJoint, JointKind, JointLimits};
pub use model::{ChainLink, SerialChain};
pub use urdf::ChainSpec;

/// The task a tracker controls, and the rows of the geometric Jacobian it uses.
///
/// It reads from its name, ignoring case: `"Pose".parse::<Task>()`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Task {
    /// Tip `(x, y)` in the base frame (Jacobian rows 0–1).
    Planar,
    /// Tip `(x, y, z)` in the base frame (rows 0–2).
    Position,
    /// Tip position and orientation (all six rows; linear first).
    Pose,
}

impl Task {
    /// Number of task coordinates (Jacobian rows): 2, 3 or 6.
    pub fn dim(self) -> usize {
        match self {
            Task::Planar => 2,
            Task::Position => 3,
            Task::Pose => 6,
        }
    }

    /// Number of position coordinates (2 or 3).
    pub fn position_dim(self) -> usize {
        match self {
            Task::Planar => 2,
            Task::Position | Task::Pose => 3,
        }
    }
}

zd_core::named_choices!(
    Task,
    "task",
    [
        ("planar", Task::Planar),
        ("position", Task::Position),
        ("pose", Task::Pose),
    ]
);

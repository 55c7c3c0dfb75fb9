//! Sample models: the planar arm of SPEC Example 1 and the URDF files
//! shipped in `robots/`.

use crate::error::Result;
use crate::serial::{ChainSpec, SerialChain};

/// `robots/planar5.urdf`: the 5-link planar arm of Example 1 (links 1 m,
/// revolute joints about z limited to ±π).
pub const PLANAR5_URDF: &str = include_str!("../robots/planar5.urdf");

/// `robots/panda.urdf`: the 7-DOF Franka Emika Panda from its published
/// modified-DH parameters and joint limits (see the file's header comment),
/// from `panda_link0` to the tool centre point `panda_hand_tcp`.
pub const PANDA_URDF: &str = include_str!("../robots/panda.urdf");

/// The planar `n`-link arm with links of `length` m, built in code.
///
/// # Errors
/// As [`SerialChain::planar`].
pub fn planar_arm(n: usize, length: f64) -> Result<SerialChain> {
    SerialChain::planar(&vec![length; n])
}

/// The Panda from [`PANDA_URDF`], base `panda_link0`, tip `panda_hand_tcp`.
///
/// # Errors
/// None in practice (the file is tested); the `Result` keeps the loader's type.
pub fn panda() -> Result<SerialChain> {
    SerialChain::from_urdf_str(PANDA_URDF, &ChainSpec::default())
}

/// A regular, non-singular configuration of the Panda inside its limits.
pub const PANDA_READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

//! Sample models: the planar arm of the paper's Example 1 and the URDF files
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

/// URDF text of an `n`-joint spatial arm for scaling studies: revolute
/// joints whose axes cycle z, y, x, links of 0.3/n·3 m along alternating
/// directions, so every task map is regular at small non-zero angles.
pub fn spatial_arm_urdf(n: usize) -> String {
    use std::fmt::Write;
    let mut s = String::from("<robot name=\"spatial\">\n<link name=\"l0\"/>\n");
    let len = 3.0 / n.max(1) as f64;
    for i in 1..=n {
        let axis = ["0 0 1", "0 1 0", "1 0 0"][(i - 1) % 3];
        let xyz = if i == 1 {
            "0 0 0.1".to_string()
        } else if i % 2 == 0 {
            format!("{len} 0 0")
        } else {
            format!("0 0 {len}")
        };
        let _ = write!(
            s,
            "<link name=\"l{i}\"/>\n<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{xyz}\" rpy=\"0 0 0\"/><axis xyz=\"{axis}\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>\n",
            i - 1
        );
    }
    let _ = write!(
        s,
        "<link name=\"tip\"/>\n<joint name=\"tip_joint\" type=\"fixed\"><parent link=\"l{n}\"/><child link=\"tip\"/><origin xyz=\"{len} 0 0\"/></joint>\n</robot>\n"
    );
    s
}

/// The arm of [`spatial_arm_urdf`], loaded.
///
/// # Errors
/// None in practice for `n ≥ 1`; the `Result` keeps the loader's type.
pub fn spatial_arm(n: usize) -> Result<SerialChain> {
    SerialChain::from_urdf_str(&spatial_arm_urdf(n), &ChainSpec::default())
}

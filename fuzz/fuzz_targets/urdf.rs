//! Any text into the URDF loader: a typed error or a chain whose FK at 0 is finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use zd_kinematics::{ChainSpec, SerialChain};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(chain) = SerialChain::from_urdf_str(text, &ChainSpec::default()) {
        let mut d = chain.data();
        chain
            .compute_jacobian(&mut d, &vec![0.0; chain.dof()])
            .expect("a loaded chain evaluates at q = 0");
        assert!(d.tip_position().iter().all(|v| v.is_finite()));
    }
});

//! Any text as a formula: a typed error, or a formula whose analysis ends
//! (in a result or a typed error) and whose stepper steps finitely.
#![no_main]

use libfuzzer_sys::fuzz_target;
use zd_core::{Formula, StabilityPolicy, Stepper};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(f) = Formula::parse(text) else {
        return;
    };
    let _ = f.analyze();
    let mut s = Stepper::with_policy(f, 1, StabilityPolicy::AllowUnstable).unwrap();
    let mut out = [0.0];
    for k in 0..8 {
        let _ = s.step(&[k as f64 * 1e-3], &[1e-3], &mut out);
    }
});

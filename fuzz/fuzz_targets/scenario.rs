//! Any text as a scenario file (files it names resolve against `scenarios/`):
//! a one-line error or a scenario whose trackers build.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use zd_scenario::scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/fuzz.toml");
    match Scenario::parse(text, &file) {
        Ok(s) => assert!(!s.taus.is_empty() && s.duration > 0.0),
        Err(e) => assert!(!format!("{e:#}").contains('\n')),
    }
});

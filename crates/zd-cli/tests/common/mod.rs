//! What the `zd` command tests share: running the binary, reading its JSON,
//! finding the shipped files.

// Each test file uses some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `zd` with `args`.
pub fn zd(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_zd"))
        .args(args)
        .output()
        .expect("run zd")
}

/// Runs `zd` with `args`, which must succeed, and parses its JSON output.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = zd(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Path of a shipped robot (`crates/zd-kinematics/robots/NAME`).
pub fn robot(name: &str) -> String {
    format!(
        "{}/../zd-kinematics/robots/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

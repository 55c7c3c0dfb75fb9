//! `cargo xtask fuzz <target> [--time SECONDS]`: runs a cargo-fuzz target of
//! `fuzz/` with the shipped files as its seed corpus.
//!
//! The fuzz crate is its own workspace (cargo-fuzz's flags stay out of the
//! main build); this runs it without a sanitizer, which the stable toolchain
//! allows. New corpus entries go to `fuzz/target/corpus/<target>`, findings
//! to `fuzz/artifacts/<target>`.

use std::path::Path;
use std::process::Command;

use anyhow::{bail, Context, Result};

/// The targets and the folders of shipped files they start from.
const TARGETS: &[(&str, &[&str])] = &[
    (
        "urdf",
        &[
            "crates/zd-kinematics/robots",
            "crates/zd-kinematics/tests/fixtures",
        ],
    ),
    ("scenario", &["scenarios"]),
    ("formula", &["fuzz/corpus/formula"]),
];

/// `cargo xtask fuzz <target> [--time SECONDS]`.
pub fn main(args: &[String]) -> Result<bool> {
    let names: Vec<&str> = TARGETS.iter().map(|t| t.0).collect();
    let Some(target) = args.first() else {
        bail!("fuzz needs a target: one of {}", names.join(", "));
    };
    let Some((_, seeds)) = TARGETS.iter().find(|t| t.0 == target) else {
        bail!(
            "unknown fuzz target {target:?} (targets: {})",
            names.join(", ")
        );
    };
    let mut time = 60u64;
    let mut it = args[1..].iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--time" => {
                let v = it.next().context("--time needs a number of seconds")?;
                time = v
                    .parse()
                    .with_context(|| format!("--time {v:?}: not a whole number of seconds"))?;
            }
            other => bail!("unknown option {other:?} for fuzz (options: --time SECONDS)"),
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let probe = Command::new(&cargo).args(["fuzz", "--version"]).output();
    if !probe.is_ok_and(|o| o.status.success()) {
        bail!("cargo-fuzz is not installed; install it with `cargo install cargo-fuzz`");
    }
    let corpus = root.join("fuzz/target/corpus").join(target);
    std::fs::create_dir_all(&corpus).with_context(|| corpus.display().to_string())?;
    let mut cmd = Command::new(&cargo);
    cmd.current_dir(root.join("fuzz"))
        .args(["fuzz", "run", "--sanitizer", "none", target])
        .arg(&corpus);
    for s in *seeds {
        cmd.arg(root.join(s));
    }
    cmd.args(["--", &format!("-max_total_time={time}"), "-timeout=5"]);
    let status = cmd.status().context("running cargo fuzz")?;
    Ok(status.success())
}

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
/// Options of `cargo xtask fuzz`.
#[derive(Clone, Debug, clap::Args)]
pub struct Options {
    /// The target: urdf, scenario or formula.
    pub target: String,
    /// How long to fuzz, in seconds.
    #[arg(long, default_value_t = 60)]
    pub time: u64,
}

pub fn main(opts: &Options) -> Result<bool> {
    let names: Vec<&str> = TARGETS.iter().map(|t| t.0).collect();
    let target = &opts.target;
    let Some((_, seeds)) = TARGETS.iter().find(|t| t.0 == target) else {
        bail!(
            "unknown fuzz target {target:?} (targets: {})",
            names.join(", ")
        );
    };
    let time = opts.time;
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
    let status = crate::progress::run_child(
        &mut cmd,
        &format!("fuzz {target} ({time} s):"),
        crate::progress::Stream::Stderr,
        |line| line.starts_with('#'),
    )
    .context("running cargo fuzz")?;
    Ok(status.success())
}

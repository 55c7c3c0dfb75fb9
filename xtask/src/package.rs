//! `cargo xtask package`: the library crates as a registry receives them.
//!
//! 1. `cargo package` of the publishable crates, in dependency order, with
//!    cargo's verification build (each packaged crate built against the
//!    others' packages through cargo's local overlay, not the workspace);
//! 2. each `.crate` unpacked into `target/package-check/`;
//! 3. inside each unpacked package, its tests built (and, unless
//!    `--no-run`, run) with all its features, the other unpacked packages
//!    standing in for the registry through a `[patch]` table. No upload.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

/// The publishable crates, each after the crates it depends on.
const CRATES: &[&str] = &[
    "zd-testkit",
    "zd-core",
    "zd-kinematics",
    "zd-collision",
    "zd-control",
];

/// Options of `cargo xtask package`.
#[derive(Clone, Debug, clap::Args)]
pub struct Options {
    /// Build the unpacked packages' tests without running them.
    #[arg(long)]
    pub no_run: bool,
    /// Package a work tree with uncommitted changes.
    #[arg(long)]
    pub allow_dirty: bool,
}

pub fn main(opts: &Options) -> Result<bool> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .context("xtask has no parent folder")?
        .to_path_buf();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let version = env!("CARGO_PKG_VERSION");
    forget_stale_overlays(version)?;
    let mut package = Command::new(&cargo);
    package.current_dir(&root).args(["package", "--locked"]);
    if opts.allow_dirty {
        package.arg("--allow-dirty");
    }
    for name in CRATES {
        package.args(["-p", name]);
    }
    if !run(&mut package)? {
        return Ok(false);
    }
    let check = root.join("target/package-check");
    let unpacked = unpack_all(&root.join("target/package"), &check, version)?;
    let patches = patch_flags(&unpacked);
    let mut ok = true;
    for (name, dir) in CRATES.iter().zip(&unpacked) {
        eprintln!("== {name}: tests of the unpacked package");
        let mut test = Command::new(&cargo);
        test.current_dir(dir)
            .env("CARGO_TARGET_DIR", check.join("target"))
            // The workspace's test profile: optimised numerics (a package
            // carries no profile of its own).
            .env("CARGO_PROFILE_DEV_OPT_LEVEL", "2")
            .args(["test", "--all-features"])
            .args(&patches);
        if opts.no_run {
            test.arg("--no-run");
        }
        ok &= run(&mut test)?;
    }
    Ok(ok)
}

/// Removes the copies of these crates that an earlier `cargo package` left
/// extracted in cargo's registry cache. Its verification build reads the
/// packages through a local registry overlay at the same path every run,
/// and cargo takes an extracted copy of the same name and version as it
/// finds it: without this, the packages of an earlier commit are what the
/// others are built against (the check then fails on an item added since,
/// or, worse, passes against old code).
fn forget_stale_overlays(version: &str) -> Result<()> {
    let home = match std::env::var_os("CARGO_HOME") {
        Some(h) => PathBuf::from(h),
        None => match std::env::var_os("HOME") {
            Some(h) => PathBuf::from(h).join(".cargo"),
            None => return Ok(()),
        },
    };
    let Ok(sources) = std::fs::read_dir(home.join("registry/src")) else {
        return Ok(());
    };
    for source in sources.flatten() {
        for name in CRATES {
            let stale = source.path().join(format!("{name}-{version}"));
            if stale.is_dir() {
                std::fs::remove_dir_all(&stale).with_context(|| stale.display().to_string())?;
                eprintln!("removed the stale extracted package {}", stale.display());
            }
        }
    }
    Ok(())
}

/// Unpacks `<name>-<version>.crate` of every crate from `from` into `into`,
/// returning the package folders in [`CRATES`] order.
fn unpack_all(from: &Path, into: &Path, version: &str) -> Result<Vec<PathBuf>> {
    if into.exists() {
        for name in CRATES {
            let old = into.join(format!("{name}-{version}"));
            if old.exists() {
                std::fs::remove_dir_all(&old).with_context(|| old.display().to_string())?;
            }
        }
    }
    std::fs::create_dir_all(into).with_context(|| into.display().to_string())?;
    let mut dirs = Vec::new();
    for name in CRATES {
        let file = from.join(format!("{name}-{version}.crate"));
        if !file.is_file() {
            bail!("{}: cargo package wrote no such file", file.display());
        }
        let mut tar = Command::new("tar");
        tar.arg("-xzf").arg(&file).arg("-C").arg(into);
        if !run(&mut tar)? {
            bail!("{}: could not be unpacked", file.display());
        }
        dirs.push(into.join(format!("{name}-{version}")));
    }
    Ok(dirs)
}

/// `--config patch.crates-io.<name>.path="<dir>"` for every unpacked crate.
fn patch_flags(dirs: &[PathBuf]) -> Vec<String> {
    CRATES
        .iter()
        .zip(dirs)
        .flat_map(|(name, dir)| {
            [
                "--config".to_string(),
                format!(
                    "patch.crates-io.{name}.path={:?}",
                    dir.display().to_string()
                ),
            ]
        })
        .collect()
}

/// Runs `cmd`, echoing it; whether it succeeded.
fn run(cmd: &mut Command) -> Result<bool> {
    eprintln!("$ {cmd:?}");
    let status = cmd
        .status()
        .with_context(|| format!("could not start {:?}", cmd.get_program()))?;
    Ok(status.success())
}

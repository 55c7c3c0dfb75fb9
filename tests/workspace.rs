//! Workspace-level checks: the two set-up commands the README promises are
//! the ones CI runs, and every crate has the README its docs include.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

#[test]
fn readme_commands_are_what_ci_runs() {
    let readme = read("README.md");
    let ci = read(".ci/run");
    assert!(
        readme.contains("cargo xtask verify-order"),
        "README names the main job"
    );
    let test_cmd = "cargo test --workspace";
    assert!(readme.contains(test_cmd), "README names the test command");
    assert!(
        ci.contains(test_cmd),
        ".ci/run runs the README's test command"
    );
    for check in [
        "cargo fmt --all --check",
        "cargo clippy --workspace --all-targets",
        "-D warnings",
        "--no-default-features",
    ] {
        assert!(ci.contains(check), ".ci/run runs {check}");
    }
    // The third command, for Python users, is what CI installs and tests.
    assert!(
        readme.contains("python -m pip install ./crates/zd-py"),
        "README names the Python install"
    );
    for check in [
        "-m pip install",
        "./crates/zd-py",
        "-m pytest -q crates/zd-py/tests",
    ] {
        assert!(ci.contains(check), ".ci/run runs {check}");
    }
    let alias = read(".cargo/config.toml");
    assert!(
        alias.contains("xtask = \"run --package xtask"),
        "cargo xtask alias"
    );
}

#[test]
fn every_crate_has_a_readme_included_as_docs() {
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        let readme = dir.join("README.md");
        assert!(readme.exists(), "{} has a README", dir.display());
        let lib = dir.join("src/lib.rs");
        if lib.exists() {
            let text = std::fs::read_to_string(&lib).unwrap();
            assert!(
                text.contains("include_str!(\"../README.md\")"),
                "{} includes its README as crate docs",
                lib.display()
            );
        }
    }
}

#[test]
fn no_registry_host_names_in_the_repository() {
    // The project names packages, never the hosts they come from.
    let forbidden = [
        concat!("crates", ".io/"),
        concat!("index.", "crates"),
        concat!("static.", "crates"),
    ];
    let mut stack = vec![root()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if name == "target"
                || name == "node_modules"
                || name.starts_with('.') && name != ".ci" && name != ".cargo"
            {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else if let Ok(text) = std::fs::read_to_string(&path) {
                if name == "Cargo.lock" {
                    continue;
                }
                for f in forbidden {
                    assert!(
                        !text.contains(f),
                        "{} names a registry host",
                        path.display()
                    );
                }
            }
        }
    }
}

/// The repository's own docs define what the code computes: nothing cites
/// the working reference that readers of the repository do not have.
#[test]
fn nothing_cites_a_document_the_reader_lacks() {
    let needle = ["SP", "EC"].concat();
    let mut stack = vec![root()];
    let mut bad = Vec::new();
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                if !name.starts_with('.') && name != "target" && name != "node_modules" {
                    stack.push(path);
                }
                continue;
            }
            let Ok(text) = std::fs::read_to_string(&path) else {
                continue;
            };
            for (i, line) in text.lines().enumerate() {
                let cited = line.match_indices(&needle).any(|(at, _)| {
                    let before = line[..at].chars().next_back();
                    let after = line[at + needle.len()..].chars().next();
                    !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
                        && !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
                });
                if cited {
                    bad.push(format!("{}:{}", path.display(), i + 1));
                }
            }
        }
    }
    assert!(bad.is_empty(), "cites the working reference: {bad:?}");
}
